"""ensure_run (long validation runs): a finished run of the same case is reused, a cut-off one is
resumed from its checkpoint, a finished run of another case is redone."""
import json

from conftest import SMALL
from icepd.case import from_dict, load
from icepd.run import ensure_run


def test_reuse_resume_and_redo(tmp_path):
    p = tmp_path / "small.toml"
    p.write_text(SMALL.replace("frame_every = 2.0e-5", "frame_every = 2.0e-5\ncheckpoint_every = 1.0e-5"))
    case = load(p)
    out = tmp_path / "run"
    s1 = ensure_run(case, out, progress=False)
    assert s1["status"] == "completed"
    stamp = (out / "history.csv").stat().st_mtime_ns
    s2 = ensure_run(case, out, progress=False)  # the same case: nothing is run again
    assert (out / "history.csv").stat().st_mtime_ns == stamp and s2 == s1
    ref = (out / "history.csv").read_bytes()
    # cut off: the summary says "interrupted", a checkpoint is there; the run resumes and ends identically
    s = json.loads((out / "summary.json").read_text())
    s["status"] = "interrupted"
    (out / "summary.json").write_text(json.dumps(s))
    s3 = ensure_run(case, out, progress=False)
    assert s3["status"] == "completed" and (out / "history.csv").read_bytes() == ref
    # a run made by another build of icepd (same version, other code) is not taken for this one's,
    # completed or cut off
    s = json.loads((out / "summary.json").read_text())
    s["icepd_build"] = "another"
    (out / "summary.json").write_text(json.dumps(s))
    for m in (out / "checkpoints").glob("ckpt_*.json"):
        m.write_text(json.dumps(dict(json.loads(m.read_text()), icepd_build="another")))
    stamp = (out / "history.csv").stat().st_mtime_ns
    s5 = ensure_run(case, out, progress=False)
    assert (out / "history.csv").stat().st_mtime_ns != stamp and s5["icepd_build"] == s1["icepd_build"] != "another"
    assert s5["steps"] == s1["steps"] and (out / "history.csv").read_bytes() == ref
    # another case (a different modulus) in the same folder is run afresh
    raw = dict(case.raw)
    raw["materials"] = {"ice": dict(case.raw["materials"]["ice"], youngs_modulus=8.0e9)}
    other = from_dict(raw, p)
    s4 = ensure_run(other, out, progress=False)
    assert s4["status"] == "completed" and s4["fingerprint"] != s1["fingerprint"]
    assert (out / "history.csv").read_bytes() != ref


def test_resume_refuses_other_history_columns(tmp_path):
    """A run folder whose history.csv has other columns (another icepd) is not appended to."""
    import pytest

    from icepd.errors import CaseError
    from icepd.run import run

    p = tmp_path / "small.toml"
    p.write_text(SMALL.replace("frame_every = 2.0e-5", "frame_every = 2.0e-5\ncheckpoint_every = 1.0e-5"))
    case = load(p)
    out = tmp_path / "run"
    run(case, out, progress=False)
    text = (out / "history.csv").read_text().split("\n", 1)
    (out / "history.csv").write_text(text[0] + ",extra\n" + text[1])
    with pytest.raises(CaseError, match="other columns"):
        run(case, out, progress=False, resume=True)
    # ensure_run, finding the run cut off, starts afresh instead of resuming
    summary = json.loads((out / "summary.json").read_text())
    (out / "summary.json").write_text(json.dumps(dict(summary, status="interrupted")))
    s = ensure_run(case, out, progress=False)
    assert s["status"] == "completed" and "extra" not in (out / "history.csv").read_text().split("\n", 1)[0]


def test_build_leaves_out_the_validation_cases():
    """The build that ensure_run compares hashes the files that make a run (the driver, case loading,
    outputs), not the validation cases, which only build cases and read runs."""
    from pathlib import Path

    import icepd
    from icepd.run.checkpoint import build_files

    root = Path(icepd.__file__).parent
    names = {f.relative_to(root).as_posix() for f in build_files(root)}
    assert {"run/driver.py", "run/checkpoint.py", "case/__init__.py", "validate.py"} <= names
    assert not any(n.startswith("validation/") for n in names)
    assert "validation/level_ice.py" in {f.relative_to(root).as_posix() for f in root.rglob("*.py")}
