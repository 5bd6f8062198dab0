"""`icepd geometry` from the command line, and the sweep's statistics of a history column."""
import json
import os

import numpy as np
import pytest
import trimesh

from conftest import run_cli
from icepd.sweep import statistic


def test_geometry_writes_a_closed_propeller_and_its_picture(tmp_path):
    out, pic = tmp_path / "prop.stl", tmp_path / "prop.png"
    rc, so, err = run_cli("geometry", "propeller", "--diameter", "4.12", "--hub_diameter", "1.24",
                          "--pitch_ratio", "0.7", "--blades", "4", "--out", out, "--picture", pic)
    assert rc == 0, err
    m = trimesh.load(out, force="mesh")
    assert m.is_watertight and m.is_winding_consistent and m.volume > 0
    # the blade tips reach the diameter: the extent across the axis (x) is D, to the blade edge thickness
    lo, hi = m.bounds
    assert max(hi[1] - lo[1], hi[2] - lo[2]) == pytest.approx(4.12, rel=0.02)
    assert pic.is_file() and pic.stat().st_size > 10_000


def test_geometry_refuses_impossible_parameters_in_one_line(tmp_path):
    # a hub wider than the propeller
    rc, so, err = run_cli("geometry", "propeller", "--diameter", "1.0", "--hub_diameter", "2.0",
                          "--pitch_ratio", "0.7", "--out", tmp_path / "p.stl")
    assert rc == 2 and len(err.strip().splitlines()) == 1 and err.startswith("error: propeller:"), err
    assert not (tmp_path / "p.stl").exists()


def test_statistics_against_numpy():
    t = np.linspace(0.0, 1.0, 11)
    y = np.array([0.0, -3.0, 1.0, 2.0, -1.0, 4.0, 0.5, -2.0, 1.5, 0.0, 1.0])
    w = (0.25, 0.75)  # t = 0.3 .. 0.7
    inside = y[3:8]
    assert statistic(t, y, "mean", w) == pytest.approx(inside.mean())
    assert statistic(t, y, "max", w) == 4.0 and statistic(t, y, "min", w) == -2.0
    assert statistic(t, y, "peak", None) == 4.0 and statistic(t, -y, "peak", None) == 4.0
    assert statistic(t, y, "final", w) == -2.0 and statistic(t, y, "final", None) == 1.0
    assert statistic(t, y, "rms", w) == pytest.approx(np.sqrt(np.mean(inside ** 2)))
    assert np.isnan(statistic(t, y, "mean", (2.0, 3.0)))  # a window past the run: no value


def test_validate_writes_where_the_command_line_says(tmp_path, monkeypatch):
    """`icepd validate --output FILE --runs DIR`: the markdown, its JSON store and figures go beside
    FILE, the runs into DIR, nothing into the working directory's docs/ or runs/ (a registered case
    that writes a run folder and a figure stands in for the real ones)."""
    from icepd import validate

    def case(quick=False, threads=0):
        (validate.runs_dir() / "probe").mkdir(parents=True)
        validate.figure("figures/probe.png").write_bytes(b"png")
        return "setup", [validate.Check("one", 1.0, 1.0, 0.01, "itself")], "", {"figure": "figures/probe.png"}
    validate._load_cases()
    monkeypatch.setitem(validate.REGISTRY, "probe", ("a probe", case))
    monkeypatch.chdir(tmp_path)
    rc, _, err = run_cli("validate", "probe", "--output", tmp_path / "out" / "v.md", "--runs", tmp_path / "r")
    assert rc == 0, err
    assert (tmp_path / "r" / "probe").is_dir() and (tmp_path / "out" / "figures" / "probe.png").is_file()
    assert "## probe" in (tmp_path / "out" / "v.md").read_text() and (tmp_path / "out" / "v.json").is_file()
    assert not (tmp_path / "docs").exists() and not (tmp_path / "runs").exists()


def test_validate_keeps_finished_cases_when_a_later_one_fails(tmp_path, monkeypatch):
    """The store and the markdown are written after each case: a later case that raises leaves the
    finished ones written (they were written only at the end, so one failing case lost the runs
    before it)."""
    from icepd import validate

    def good(quick=False, threads=0):
        return "setup", [validate.Check("one", 1.0, 1.0, 0.01, "itself")], "", {}

    def bad(quick=False, threads=0):
        raise RuntimeError("deliberate")
    validate._load_cases()
    monkeypatch.setitem(validate.REGISTRY, "good", ("good", good))
    monkeypatch.setitem(validate.REGISTRY, "bad", ("bad", bad))
    out = tmp_path / "v.md"
    with pytest.raises(RuntimeError, match="deliberate"):
        validate.validate(["good", "bad"], out=out, runs=tmp_path / "r", stream=open(os.devnull, "w"))
    assert "good/full" in json.loads(out.with_suffix(".json").read_text())
    assert "## good" in out.read_text()


def test_validate_without_the_examples_is_one_line(tmp_path, monkeypatch):
    """Run from outside the repository with a non-editable install, `icepd validate` found no
    examples/ and ended in a FileNotFoundError traceback midway; now it refuses at once."""
    from icepd.validation import structures as validation_structures
    monkeypatch.setattr(validation_structures, "EXAMPLES", tmp_path / "nowhere")
    rc, _, err = run_cli("validate", "critical_stretch", "--quick", "--output", tmp_path / "v.md")
    assert rc == 2 and len(err.strip().splitlines()) == 1 and "examples/" in err, err
    assert not (tmp_path / "v.md").exists()


@pytest.mark.parametrize("args, says", [
    (["eidi_resolved", "--quick"], "eidi_resolved has no quick variant"),
    (["no_such_case"], "no validation case 'no_such_case'"),
])
def test_validate_refuses_a_case_it_cannot_run_before_running_any(tmp_path, args, says):
    """`icepd validate --quick` of every case ended in a ValueError traceback at eidi_resolved (it has no
    quick variant) after an hour of runs, and an unknown name in a KeyError traceback."""
    rc, _, err = run_cli("validate", "critical_stretch", *args, "--output", tmp_path / "v.md")
    assert rc == 2 and len(err.strip().splitlines()) == 1 and says in err, err
    assert not (tmp_path / "v.md").exists()


def test_validate_quick_of_all_cases_leaves_out_those_without_a_quick_variant():
    from icepd import validate
    validate._load_cases()
    every = validate._names(None, quick=True)
    assert "eidi_resolved" not in every and "critical_stretch" in every
    assert "eidi_resolved" in validate._names(None, quick=False)
