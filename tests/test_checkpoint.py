"""Long runs never lose work: checkpoints, exact resume after SIGKILL and SIGINT, corrupted
checkpoints, checkpoints of another case."""
import json
import random
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

from conftest import SMALL, read_frame, run_cli

# the small notched plate at 1 mm: ~14k particles, a few seconds, bonds break while it runs
CASE = (SMALL.replace("spacing = 0.002", "spacing = 0.001").replace("end = 4.0e-5", "end = 2.0e-4")
        .replace("frame_every = 2.0e-5", "frame_every = 2.0e-5\ncheckpoint_every = 1.0e-5"))


def final_frame(out):
    return read_frame(out, -1)


def start(case, out, *extra):
    return subprocess.Popen([sys.executable, "-m", "icepd", "run", str(case), "--out", str(out), "--quiet", *extra],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def wait_for_checkpoints(out, n, proc, timeout=120):
    t0 = time.time()
    while time.time() - t0 < timeout:
        if len(list((out / "checkpoints").glob("ckpt_*.json"))) >= n:
            return
        if proc.poll() is not None:
            pytest.fail(f"run ended before {n} checkpoints: {proc.stderr.read()}")
        time.sleep(0.02)
    pytest.fail("no checkpoint appeared")


def interrupted(case, out, checkpoints, sig=signal.SIGTERM):
    """Start a run, wait for `checkpoints` checkpoints, send `sig`; returns the finished process."""
    p = start(case, out)
    wait_for_checkpoints(out, checkpoints, p)
    assert p.poll() is None
    p.send_signal(sig)
    p.wait(timeout=60)
    return p


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    d = tmp_path_factory.mktemp("ref")
    case = d / "case.toml"
    case.write_text(CASE)
    out = d / "run"
    assert run_cli("run", case, "--out", out, "--quiet")[0] == 0
    return case, out


def assert_resumes_bit_identical(case, tmp_path):
    """Run `case` through; run it again, stopped after two checkpoints and resumed: the same run."""
    ref = tmp_path / "ref"
    assert run_cli("run", case, "--out", ref, "--quiet")[0] == 0
    out = tmp_path / "run"
    interrupted(case, out, 2)
    assert run_cli("run", case, "--out", out, "--quiet", "--resume")[0] == 0
    assert_same_run(ref, out)


def assert_same_run(a, b):
    assert (a / "history.csv").read_bytes() == (b / "history.csv").read_bytes()
    fa, xa = final_frame(a)
    fb, xb = final_frame(b)
    assert fa == fb and xa.keys() == xb.keys()
    for k in xa:
        assert np.array_equal(xa[k], xb[k]), k
    assert json.loads((b / "summary.json").read_text())["status"] == "completed"


def test_kill9_then_resume_is_bit_identical(reference, tmp_path):
    case, ref = reference
    out = tmp_path / "run"
    p = start(case, out)
    wait_for_checkpoints(out, 1, p)
    time.sleep(random.uniform(0.0, 0.8))
    assert p.poll() is None, "the run should still be going when it is killed"
    p.send_signal(signal.SIGKILL)
    p.wait(timeout=30)
    s = json.loads((out / "summary.json").read_text())
    assert s["status"] == "running"  # a killed run never looks complete
    r = subprocess.run([sys.executable, "-m", "icepd", "run", str(case), "--out", str(out), "--quiet", "--resume"],
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    assert_same_run(ref, out)
    assert len(list((out / "checkpoints").glob("ckpt_*.npz"))) <= 2


def test_kill9_then_resume_is_bit_identical_lps(tmp_path):
    case = tmp_path / "lps.toml"
    case.write_text(CASE.replace('model = "pmb"', 'model = "lps"\npoissons_ratio = 0.33'))
    ref = tmp_path / "ref"
    assert run_cli("run", case, "--out", ref, "--quiet")[0] == 0
    out = tmp_path / "run"
    p = start(case, out)
    wait_for_checkpoints(out, 1, p)
    time.sleep(random.uniform(0.0, 0.5))
    assert p.poll() is None, "the run should still be going when it is killed"
    p.send_signal(signal.SIGKILL)
    p.wait(timeout=30)
    assert run_cli("run", case, "--out", out, "--quiet", "--resume")[0] == 0
    assert_same_run(ref, out)


def test_sigint_checkpoints_and_resume_completes(reference, tmp_path):
    case, ref = reference
    out = tmp_path / "run"
    p = interrupted(case, out, 2, signal.SIGINT)
    assert p.returncode == 130, p.stderr.read()
    s = json.loads((out / "summary.json").read_text())
    assert s["status"] == "interrupted" and "--resume" in s["message"]
    # the state it stopped in is the last frame (the resume removes it again: assert_same_run)
    import re
    import xml.etree.ElementTree as ET
    last = list(ET.parse(out / "frames" / "frames.pvd").getroot().iter("DataSet"))[-1]
    t_stop = float(re.search(r"\(t = ([0-9.e+-]+) s\)", s["message"]).group(1))
    assert float(last.get("timestep")) == pytest.approx(t_stop, rel=1e-5)
    assert run_cli("run", case, "--out", out, "--quiet", "--resume")[0] == 0
    assert_same_run(ref, out)


def test_truncated_checkpoint_falls_back(reference, tmp_path):
    case, ref = reference
    out = tmp_path / "run"
    p = interrupted(case, out, 2)
    assert p.returncode == 130
    newest = sorted((out / "checkpoints").glob("ckpt_*.npz"))[-1]
    newest.write_bytes(newest.read_bytes()[: newest.stat().st_size // 2])
    rc, so, err = run_cli("run", case, "--out", out, "--quiet", "--resume")
    assert rc == 0
    assert "corrupted" in err and newest.name in err
    assert_same_run(ref, out)


def test_checkpoint_of_another_case_is_refused(reference, tmp_path):
    case, ref = reference
    out = tmp_path / "run"
    interrupted(case, out, 1)
    other = tmp_path / "other.toml"
    other.write_text(CASE.replace("fracture_energy = 10.0", "fracture_energy = 12.0"))
    rc, so, err = run_cli("run", other, "--out", out, "--quiet", "--resume")
    assert rc == 2 and "another case" in err and len(err.strip().splitlines()) == 1


def test_a_new_title_still_resumes(reference, tmp_path):
    """The title is shown in plots and the summary only, so a resume with another title goes on
    (it was refused as another case); checkpoints written before the title was left out of the
    fingerprint still resume."""
    from icepd.run import checkpoint
    from icepd.case import load as load_case
    case, ref = reference
    out = tmp_path / "run"
    assert interrupted(case, out, 1).returncode == 130
    renamed = tmp_path / "renamed.toml"
    renamed.write_text(CASE.replace('title = "small"', 'title = "renamed"'))
    new, *_, old = checkpoint.accepted(load_case(renamed))  # newest form first, the title form last
    assert new == checkpoint.fingerprint(load_case(case)) and old != checkpoint.fingerprint(load_case(case), True)
    # the older form, as an earlier icepd wrote it for the original title
    for mp in (out / "checkpoints").glob("ckpt_*.json"):
        meta = json.loads(mp.read_text())
        mp.write_text(json.dumps(dict(meta, case=checkpoint.fingerprint(load_case(case), with_title=True))))
    rc, so, err = run_cli("run", case, "--out", out, "--quiet", "--resume")
    assert rc == 0, err
    assert_same_run(ref, out)
    out2 = tmp_path / "run2"
    assert interrupted(case, out2, 1).returncode == 130
    rc, so, err = run_cli("run", renamed, "--out", out2, "--quiet", "--resume")
    assert rc == 0, err
    assert (out2 / "history.csv").read_bytes() == (ref / "history.csv").read_bytes()
    assert json.loads((out2 / "summary.json").read_text())["title"] == "renamed"


def test_checkpoints_of_other_file_contents_or_versions_are_refused(tmp_path):
    """The fingerprint covers the contents of a table file the case reads (same TOML, other numbers:
    another case), and a checkpoint of another icepd version is refused; each in one line."""
    (tmp_path / "f.csv").write_text("t,factor\n0,0\n1e-5,1\n1,1\n")
    case = tmp_path / "table.toml"
    case.write_text(CASE.replace("half_sine = { duration = 2.0e-5 }", 'table = "f.csv"'))
    out = tmp_path / "run"
    assert interrupted(case, out, 1).returncode == 130
    (tmp_path / "f.csv").write_text("t,factor\n0,0\n1e-5,2\n1,2\n")
    rc, so, err = run_cli("run", case, "--out", out, "--quiet", "--resume")
    assert rc == 2 and "another case" in err and len(err.strip().splitlines()) == 1, err
    (tmp_path / "f.csv").write_text("t,factor\n0,0\n1e-5,1\n1,1\n")
    for mp in (out / "checkpoints").glob("ckpt_*.json"):
        mp.write_text(json.dumps(dict(json.loads(mp.read_text()), icepd_version="0.0.1")))
    rc, so, err = run_cli("run", case, "--out", out, "--quiet", "--resume")
    assert rc == 2 and "written by icepd 0.0.1" in err and len(err.strip().splitlines()) == 1, err


def test_resume_without_checkpoint_is_a_clear_error(small_case, tmp_path):
    rc, so, err = run_cli("run", small_case, "--out", tmp_path / "nothing", "--quiet", "--resume")
    assert rc == 2 and "no valid checkpoint" in err


def test_resume_to_a_later_end_extends_a_finished_run(reference, tmp_path):
    """time.end may change on --resume (case-format.md): a finished run resumed with a later end
    goes on from its newest checkpoint and ends as a run made to that end at once (an outside
    probe saw 'already complete; nothing to resume'); an end before the finished run's, or before
    the checkpoint of a cut-off one, is refused with one line naming time.end."""
    import shutil
    case, ref = reference
    out = tmp_path / "run"
    shutil.copytree(ref, out)
    longer = tmp_path / "longer.toml"
    longer.write_text(CASE.replace("end = 2.0e-4", "end = 3.0e-4"))
    direct = tmp_path / "direct"
    assert run_cli("run", longer, "--out", direct, "--quiet")[0] == 0
    rc, so, err = run_cli("run", longer, "--out", out, "--quiet", "--resume")
    assert rc == 0 and "nothing to resume" not in so, err
    assert_same_run(direct, out)
    shorter = tmp_path / "shorter.toml"
    shorter.write_text(CASE.replace("end = 2.0e-4", "end = 5.0e-5"))
    rc, _, err = run_cli("run", shorter, "--out", out, "--quiet", "--resume")
    assert rc == 2 and " time.end: " in err and len(err.strip().splitlines()) == 1, err
    # a cut-off run whose newest checkpoint lies past the shorter end
    s = json.loads((out / "summary.json").read_text())
    (out / "summary.json").write_text(json.dumps(dict(s, status="interrupted")))
    rc, _, err = run_cli("run", shorter, "--out", out, "--quiet", "--resume")
    assert rc == 2 and " time.end: " in err and "before the checkpoint" in err, err
    assert json.loads((out / "summary.json").read_text())["status"] == "interrupted"  # left as it was
