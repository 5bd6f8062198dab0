"""End-to-end: a case in, a complete run folder out (case-format.md "Run folder")."""
import json
import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest
import vtk
from vtk.util.numpy_support import vtk_to_numpy

from conftest import read_frame, run_cli
from icepd.outputs.history import read


def test_run_writes_complete_folder(small_case, tmp_path):
    out = tmp_path / "run"
    rc, so, se = run_cli("run", small_case, "--out", out, "--quiet")
    assert rc == 0, se
    for p in ("case.toml", "history.csv", "summary.json", "frames/frames.pvd", "plots/history.png",
              "plots/damage_top.png", "plots/damage_side.png"):
        assert (out / p).is_file(), p
    s = json.loads((out / "summary.json").read_text())
    assert s["status"] == "completed"
    for k in ("message", "particles", "bonds", "steps", "dt", "end_time", "wall_seconds",
              "bond_updates_per_second", "peaks", "bodies", "icepd_version"):
        assert k in s, k
    assert s["bodies"]["plate"]["particles"] == s["particles"]
    assert s["bodies"]["plate"]["horizon"] == pytest.approx(3.015 * 0.002)
    h = read(out / "history.csv")
    cols = list(h)
    assert cols[:6] == ["time", "step", "kinetic_energy", "strain_energy", "broken_bond_fraction", "damage_mean"]
    assert "top.fx" in cols and "bottom.fz" in cols and "push.fx" not in cols
    assert h["time"][-1] >= 4.0e-5 - s["dt"]
    assert s["peaks"]["top.fy"] == pytest.approx(np.abs(h["top.fy"]).max())
    # the resolved case carries the automatic dt
    from icepd.case.toml import tomllib
    resolved = tomllib.loads((out / "case.toml").read_text())
    assert resolved["time"]["dt"] == pytest.approx(s["dt"])


def test_frames_read_back_with_vtk(small_case, tmp_path):
    out = tmp_path / "run"
    assert run_cli("run", small_case, "--out", out, "--quiet")[0] == 0
    pvd = ET.parse(out / "frames" / "frames.pvd").getroot()
    files = [d.get("file") for d in pvd.iter("DataSet")]
    times = [float(d.get("timestep")) for d in pvd.iter("DataSet")]
    assert len(files) >= 3 and times == sorted(times)
    s = json.loads((out / "summary.json").read_text())
    r = vtk.vtkXMLUnstructuredGridReader()
    r.SetFileName(str(out / "frames" / files[-1]))
    r.Update()
    g = r.GetOutput()
    assert g.GetNumberOfPoints() == s["particles"]
    pd = g.GetPointData()
    names = {pd.GetArrayName(i) for i in range(pd.GetNumberOfArrays())}
    assert {"damage", "displacement", "velocity", "body"} <= names
    d = vtk_to_numpy(pd.GetArray("damage"))
    assert d.min() >= 0 and d.max() <= 1
    assert vtk_to_numpy(pd.GetArray("displacement")).shape == (s["particles"], 3)
    # points are current positions = reference + displacement (first frame has zero displacement)
    r0 = vtk.vtkXMLUnstructuredGridReader()
    r0.SetFileName(str(out / "frames" / files[0]))
    r0.Update()
    assert np.abs(vtk_to_numpy(r0.GetOutput().GetPointData().GetArray("displacement"))).max() == 0.0


def test_threads_give_bit_identical_history(small_case, tmp_path):
    outs = []
    for t in (1, 2):
        out = tmp_path / f"run{t}"
        assert run_cli("run", small_case, "--out", out, "--threads", t, "--quiet")[0] == 0
        outs.append((out / "history.csv").read_bytes())
    assert outs[0] == outs[1]
    assert len(outs[0].splitlines()) > 10


def test_instability_exits_3_and_keeps_history(tmp_path):
    case = tmp_path / "blowup.toml"
    case.write_text("""
[time]
end = 1.0e-4
[output]
history_every = 1.0e-6
[materials.ice]
model = "pmb"
density = 900.0
youngs_modulus = 7.0e9
critical_stretch = 1.0
[bodies.b]
material = "ice"
spacing = 0.002
horizon = 3.015
shape = { box = { min = [0, 0, 0], max = [0.02, 0.02, 0.02] } }
[[loads]]
body = "b"
region = { sphere = { center = [0.01, 0.01, 0.01], radius = 0.003 } }
force = [1.0e12, 0.0, 0.0]
""")
    out = tmp_path / "run"
    proc = subprocess.run([sys.executable, "-m", "icepd", "run", str(case), "--out", str(out), "--quiet"],
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 3, proc.stderr
    assert "Traceback" not in proc.stderr
    assert "unstable at step" in proc.stderr
    s = json.loads((out / "summary.json").read_text())
    assert s["status"] == "failed" and "unstable" in s["message"]
    h = read(out / "history.csv")
    assert len(h["time"]) >= 1
    assert (out / "plots" / "history.png").is_file()
    # no frame_every (final frame only): the state it failed in is written as that frame
    import xml.etree.ElementTree as ET
    sets = list(ET.parse(out / "frames" / "frames.pvd").getroot().iter("DataSet"))
    assert len(sets) == 1 and (out / "frames" / sets[0].get("file")).is_file()
    assert float(sets[0].get("timestep")) > 0


def test_non_empty_out_is_refused(small_case, tmp_path):
    out = tmp_path / "run"
    out.mkdir()
    (out / "keep.txt").write_text("x")
    rc, _, err = run_cli("run", small_case, "--out", out, "--quiet")
    assert rc == 2 and "not empty" in err and len(err.strip().splitlines()) == 1


def test_overwrite_with_a_refused_case_leaves_nothing_complete(small_case, tmp_path):
    """--overwrite asked for the previous run to go: a refused case (exit 2) must not leave it
    looking like the new case's run (case-format.md); files that are not a run's stay."""
    out = tmp_path / "run"
    assert run_cli("run", small_case, "--out", out, "--quiet")[0] == 0
    (out / "notes.txt").write_text("mine")
    bad = tmp_path / "bad.toml"
    bad.write_text(small_case.read_text().replace("density = 900.0", "density = -1"))
    rc, _, err = run_cli("run", bad, "--out", out, "--overwrite", "--quiet")
    assert rc == 2 and len(err.strip().splitlines()) == 1
    assert sorted(p.name for p in out.iterdir()) == ["notes.txt"]


def test_resolved_case_reruns_identically(small_case, tmp_path):
    """DIR/case.toml writes the defaults in (ν, horizon, velocities, contact switches) and, run
    again, gives the same history bit for bit."""
    from icepd.case.toml import tomllib
    a, b = tmp_path / "a", tmp_path / "b"
    text = Path(small_case).read_text()
    assert "horizon = 3.015\n" in text
    case = tmp_path / "no_horizon.toml"
    case.write_text(text.replace("horizon = 3.015\n", ""))  # the default, written in
    assert run_cli("run", case, "--out", a, "--quiet")[0] == 0
    resolved = tomllib.loads((a / "case.toml").read_text())
    assert resolved["materials"]["ice"]["poissons_ratio"] == 0.25
    assert resolved["bodies"]["plate"]["velocity"] == [0.0, 0.0, 0.0]
    assert resolved["bodies"]["plate"]["horizon"] == 3.015
    assert resolved["contact"] == {"short_range": True, "short_range_factor": 15.0, "reference_factor": 0.9,
                                   "restitution": 1.0, "friction": 0.0}
    rc, _, err = run_cli("run", a / "case.toml", "--out", b, "--quiet")
    assert rc == 0, err
    assert (a / "history.csv").read_bytes() == (b / "history.csv").read_bytes()


def test_resolved_case_with_files_reruns_from_elsewhere(tmp_path):
    """DIR/case.toml names the table file the case names from the run folder (an outside probe: it
    kept the case's relative path, so it could not be run); run from another working directory
    it gives the same history."""
    from conftest import SMALL
    from icepd.case.toml import tomllib
    (tmp_path / "cases" / "tab").mkdir(parents=True)
    (tmp_path / "cases" / "tab" / "f.csv").write_text("t,factor\n0,0\n1e-5,1\n2e-5,0\n")
    case = tmp_path / "cases" / "tab.toml"
    case.write_text(SMALL.replace("half_sine = { duration = 2.0e-5 }", 'table = "tab/f.csv"'))
    a, b = tmp_path / "runs" / "a", tmp_path / "b"
    assert run_cli("run", case, "--out", a, "--quiet")[0] == 0
    named = tomllib.loads((a / "case.toml").read_text())["loads"][0]["time"]["table"]
    assert named == "../../cases/tab/f.csv"
    import os
    import icepd
    env = dict(os.environ, PYTHONPATH=str(Path(icepd.__file__).resolve().parents[1]))  # the icepd under test
    proc = subprocess.run([sys.executable, "-m", "icepd", "run", str(a / "case.toml"), "--out", str(b), "--quiet"],
                          capture_output=True, text=True, timeout=120, cwd="/", env=env)
    assert proc.returncode == 0, proc.stderr
    assert (a / "history.csv").read_bytes() == (b / "history.csv").read_bytes()


def test_check_json_keys(small_case):
    rc, so, se = run_cli("check", small_case, "--json")
    assert rc == 0, se
    rep = json.loads(so)
    for k in ("particles", "bonds", "memory_bytes", "stable_dt", "dt", "steps", "bodies"):
        assert k in rep
    assert rep["dt"] == pytest.approx(0.7 * rep["stable_dt"])
    # check's counts are those of the built model
    from icepd import build, load_case
    m = build(load_case(small_case))
    assert rep["particles"] == m.sim.particles and rep["bonds"] == m.sim.bonds
    assert rep["stable_dt"] == pytest.approx(m.sim.stable_dt, rel=1e-12)


def test_python_api_history_arrays(small_case):
    import icepd
    res = icepd.run(icepd.load_case(small_case), progress=False)
    assert res.summary["status"] == "completed"
    assert isinstance(res.history["time"], np.ndarray) and len(res.history["time"]) > 5
    assert res.history["kinetic_energy"].max() > 0


def test_two_bodies_two_materials(tmp_path):
    """Bodies of different materials, models and spacings in one case: each keeps its own family
    (no bonds across bodies), the summary reports each, frames carry the body id."""
    case = tmp_path / "two.toml"
    case.write_text("""
[time]
end = 2.0e-5
[output]
history_every = 2.0e-6
[materials.ice]
model = "pmb"
density = 900.0
youngs_modulus = 7.0e9
fracture_energy = 10.0
[materials.stiff]
model = "lps"
density = 2700.0
youngs_modulus = 70.0e9
poissons_ratio = 0.33
critical_stretch = 0.01
[bodies.ice]
material = "ice"
spacing = 0.002
horizon = 3.015
shape = { box = { min = [0.0, 0.0, 0.004], max = [0.04, 0.04, 0.012] } }
velocity = [0.0, 0.0, -5.0]
[bodies.plate]
material = "stiff"
spacing = 0.001
horizon = 3.015
shape = { cylinder = { base = [0.02, 0.02, 0.0], axis = [0, 0, 1], radius = 0.015, length = 0.004 } }
[[boundaries]]
name = "clamp"
body = "plate"
region = { cylinder = { base = [0.02, 0.02, -1.0], axis = [0, 0, 1], radius = 1.0, length = 1.0015 } }
fixed = ["x", "y", "z"]
""")
    out = tmp_path / "run"
    rc, so, err = run_cli("run", case, "--out", out, "--quiet")
    assert rc == 0, err
    s = json.loads((out / "summary.json").read_text())
    b = s["bodies"]
    assert b["ice"]["particles"] == 20 * 20 * 4
    assert b["plate"]["model"] == "lps" and b["ice"]["model"] == "pmb"
    assert b["ice"]["bonds"] + b["plate"]["bonds"] == s["bonds"]
    # the stiffer, finer plate sets the time step
    from icepd import build, load_case
    m = build(load_case(case))
    ids = m.sim.body_ids()
    assert set(np.unique(ids)) == {0, 1} and (ids == 0).sum() == 1600
    h = read(out / "history.csv")
    assert "clamp.fz" in h and np.all(np.isfinite(h["kinetic_energy"]))
    # a body moving freely at 5 m/s keeps its momentum (nothing touches it: no contact yet)
    assert h["kinetic_energy"][-1] == pytest.approx(h["kinetic_energy"][0], rel=1e-6)


@pytest.mark.parametrize("edit,shows", [
    (lambda s: s.replace("fracture_energy = 10.0", "fracture_energy = 10.0\nfailure = 'energy'"), "w_c = "),
    (lambda s: s.replace('model = "pmb"', 'model = "lps"\npoissons_ratio = 0.33'), "s0 = "),
    (lambda s: s, "s0 = "),
])
def test_check_text_for_every_failure_model(tmp_path, edit, shows):
    from conftest import SMALL

    p = tmp_path / "case.toml"
    p.write_text(edit(SMALL))
    rc, so, se = run_cli("check", p)
    assert rc == 0 and "Traceback" not in se, se
    assert shows in so, so


def test_frame_zero_holds_the_initial_forces(tmp_path):
    """Frame 0's force field is the initial state's (an outside probe found it all zeros): a free
    block under a constant 9 N load spread over its 1000 particles (1 mm³ each) feels 9e6 N/m³."""
    p = tmp_path / "load.toml"
    p.write_text("""
[time]
end = 2.0e-6
[output]
frame_every = 1.0e-6
fields = ["force"]
[materials.ice]
model = "pmb"
density = 900.0
youngs_modulus = 7.0e9
critical_stretch = 1.0
[bodies.block]
material = "ice"
spacing = 0.001
horizon = 3.015
shape = { box = { min = [0, 0, 0], max = [0.01, 0.01, 0.01] } }
[[loads]]
body = "block"
region = { box = { min = [-1, -1, -1], max = [1, 1, 1] } }
force = [9.0, 0.0, 0.0]
""")
    out = tmp_path / "run"
    assert run_cli("run", p, "--out", out, "--quiet")[0] == 0
    f = read_frame(out, 0)[1]["force"]
    assert f.shape == (1000, 3)
    # the bond forces of the undeformed lattice are not quite zero (lengths are kept in f32,
    # docs/performance.md "Design notes" item 4: ~1e4 N/m³ per particle) but cancel between the two ends of each bond
    assert f[:, 0].mean() == pytest.approx(9.0e6, rel=1e-6)
    assert np.allclose(f[:, 0], 9.0e6, rtol=0.02) and np.abs(f[:, 1:]).max() < 0.02 * 9.0e6
