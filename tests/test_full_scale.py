"""Full-scale ice–structure tools: hull and propeller generators, floating ice, fragment analysis
and `icepd sweep`."""
import json
import math

import numpy as np
import pytest

from conftest import run_cli
from icepd.case import geometry, meshes
from icepd.outputs.history import read


@pytest.mark.parametrize("stem,entrance,flare", [(22.0, 30.0, 45.0), (35.0, 20.0, 0.0), (15.0, 40.0, 60.0)])
def test_hull_is_closed_and_has_its_dimensions_and_stem_angle(stem, entrance, flare):
    v, t = geometry.hull(173.3, 34.0, 11.0, 17.2, stem, entrance, flare)
    v, t = meshes.check(v, t, "hull")  # closed, consistent, outward (raises otherwise)
    lo, hi = v.min(axis=0), v.max(axis=0)
    assert hi[1] - lo[1] == pytest.approx(34.0, rel=1e-9)
    assert lo[2] == pytest.approx(-11.0) and hi[2] == pytest.approx(6.2)
    # waterline length: stem at x = 0, transom at x = -173.3
    assert lo[0] == pytest.approx(-173.3)
    stem_pts = v[np.abs(v[:, 1]) < 1e-9]
    slope = np.polyfit(stem_pts[:, 2], stem_pts[:, 0], 1)[0]  # dx/dz along the stem line
    assert math.degrees(math.atan(1.0 / slope)) == pytest.approx(stem, abs=1e-6)
    # entrance half-angle at the waterline stem, from the first station aft of it
    wl = v[(np.abs(v[:, 2]) < 1e-9) & (v[:, 1] > 0)]
    first = wl[np.argmax(wl[:, 0])]
    assert math.degrees(math.atan2(first[1], -first[0])) == pytest.approx(entrance, abs=1.0)


def test_propeller_is_closed_and_spans_its_diameter():
    v, t = geometry.propeller(4.12, 1.24, 0.76, blades=4, area_ratio=0.6, skew=10.0)
    v, t = meshes.check(v, t, "propeller")
    r = np.hypot(v[:, 1], v[:, 2])
    assert r.max() == pytest.approx(2.06, rel=2e-2)
    assert r.max() <= 2.06 * (1 + 1e-9) + 0.05  # the tip section's thickness only
    # four identical blades: the surface is symmetric under a quarter turn about x
    turned = v @ np.array([[1, 0, 0], [0, 0, 1], [0, -1, 0]]).T
    d = np.sqrt(((turned[:, None, :] - v[None, :, :]) ** 2).sum(axis=2)).min(axis=1)
    assert d.max() < 1e-9


def test_blade_sections_follow_the_pitch():
    """Mid-chord of each section's face and back, on the helix of pitch P: axial advance per radian = P/2π."""
    D, P = 4.0, 0.8
    v, t = geometry.propeller(D, 1.0, P, blades=4, skew=0.0, radial=8, chordwise=9)  # rings of blade 0 first
    cw = 9
    for k in range(8):
        ring = v[k * 2 * cw:(k + 1) * 2 * cw]
        face_le, face_te = ring[0], ring[cw - 1]
        back_le, back_te = ring[-1], ring[cw]
        le, te = (face_le + back_le) / 2, (face_te + back_te) / 2
        dphi = math.atan2(te[2], te[1]) - math.atan2(le[2], le[1])
        assert (te[0] - le[0]) / dphi == pytest.approx(P * D / (2 * math.pi), rel=1e-6)


GEN_CASE = """
[time]
end = 1.0e-3
[materials.ice]
model = "pmb"
density = 900.0
youngs_modulus = 5.0e9
fracture_energy = 33.0
[bodies.sheet]
material = "ice"
spacing = 0.5
horizon = 3.015
shape = { box = { min = [0.0, -5.0, -0.9], max = [5.0, 5.0, 0.1] } }
[structures.s]
SHAPE
"""


@pytest.mark.parametrize("shape,key,reason", [
    ("shape = { hull = { length = 20.0, beam = 4.0, draught = 3.0, depth = 2.0, translate = [-1, 0, 0] } }",
     "structures.s.shape.hull", "0 < draught < depth"),
    ("shape = { hull = { length = 20.0, beam = 4.0, draught = 3.0, stem_angle = 95.0, translate = [-1, 0, 0] } }",
     "structures.s.shape.hull", "stem_angle"),
    ("shape = { hull = { length = 20.0, draught = 3.0 } }", "structures.s.shape.hull.beam", "is required"),
    ("shape = { hull = { length = 40.0, beam = 8.0, draught = 6.0, stem_angle = 5.0, translate = [-1, 0, 0] } }",
     "structures.s.shape.hull", "keel"),
    ("shape = { propeller = { diameter = 2.0, hub_diameter = 0.5, pitch_ratio = 0.8, blades = 2.5, "
     "translate = [-3, 0, 0] } }", "structures.s.shape.propeller.blades", "whole number"),
    ("shape = { propeller = { diameter = 2.0, hub_diameter = 0.5, pitch = 0.8 } }",
     "structures.s.shape.propeller.pitch", "unknown key"),
])
def test_generated_shapes_give_one_line_errors(tmp_path, shape, key, reason):
    p = tmp_path / "c.toml"
    p.write_text(GEN_CASE.replace("SHAPE", shape))
    rc, out, err = run_cli("check", p)
    assert rc == 2 and err.count("\n") == 1
    assert f"c.toml: {key}:" in err and reason in err


def test_propeller_pivot_defaults_to_its_axis_for_odd_blade_counts(tmp_path):
    from icepd.case import load

    p = tmp_path / "c.toml"
    p.write_text(GEN_CASE.replace("SHAPE", "shape = { propeller = { diameter = 2.0, hub_diameter = 0.6, "
                                              "pitch_ratio = 0.8, blades = 3, translate = [-2.0, 0.5, 0.25] } }"))
    assert load(p).structures["s"].pivot == [-2.0, 0.5, 0.25]


def test_overlapping_blades_are_refused():
    with pytest.raises(ValueError, match="overlap"):
        geometry.propeller(4.0, 1.0, 0.8, blades=6, area_ratio=1.4)


def test_generated_hull_loads_as_a_structure(tmp_path):
    p = tmp_path / "c.toml"
    p.write_text(GEN_CASE.replace("SHAPE", "shape = { hull = { length = 20.0, beam = 4.0, draught = 3.0, "
                                              "translate = [-0.5, 0, 0] } }\nvelocity = [2.0, 0, 0]"))
    rc, out, err = run_cli("run", p, "--out", tmp_path / "run", "--quiet")
    assert rc == 0, err
    h = read(tmp_path / "run" / "history.csv")
    assert "s.fx" in h and "s.mz" in h


FLOAT = """
[time]
end = 0.5
[output]
history_every = 2.0e-3
max_displacement = ["sheet"]
[materials.ice]
model = "pmb"
density = 900.0
youngs_modulus = 1.0e7
critical_stretch = 1.0
[bodies.sheet]
material = "ice"
spacing = 0.05
horizon = 3.015
shape = { box = { min = [0.0, 0.0, -0.09], max = [0.5, 0.5, 0.01] } }
velocity = [0.0, 0.0, -0.01]
floating = FLOAT
"""


def test_floating_sheet_heaves_at_the_hydrostatic_frequency(tmp_path):
    """A free floating sheet pushed down at v0 heaves as u = −(v0/ω) sin ωt, ω = sqrt(ρ_w g/(ρ_i H))."""
    p = tmp_path / "f.toml"
    p.write_text(FLOAT.replace("FLOAT", "{ water_density = 1025.0, gravity = 9.81 }"))
    rc, out, err = run_cli("run", p, "--out", tmp_path / "run", "--quiet")
    assert rc == 0, err
    h = read(tmp_path / "run" / "history.csv")
    t, u = h["time"], h["sheet.max_displacement"]
    w = math.sqrt(1025.0 * 9.81 / (900.0 * 0.1))
    assert u.max() == pytest.approx(0.01 / w, rel=0.02)
    # |u| peaks at a quarter and three quarters of the period and is zero at half of it
    i = int(np.argmax(np.where(t < math.pi / w, u, 0.0)))
    assert t[i] == pytest.approx(0.5 * math.pi / w, rel=0.03)
    back = i + int(np.argmin(u[i:]))
    assert t[back] == pytest.approx(math.pi / w, rel=0.03) and u[back] < 0.02 * u.max()
    assert t[int(np.argmax(np.where(t > math.pi / w, u, 0.0)))] == pytest.approx(1.5 * math.pi / w, rel=0.03)


def test_without_floating_the_sheet_keeps_sinking(tmp_path):
    p = tmp_path / "f.toml"
    p.write_text(FLOAT.replace("FLOAT", "false"))
    rc, out, err = run_cli("run", p, "--out", tmp_path / "run", "--quiet")
    assert rc == 0, err
    h = read(tmp_path / "run" / "history.csv")
    assert h["sheet.max_displacement"][-1] == pytest.approx(0.01 * 0.5, rel=0.02)


def test_floating_needs_water_denser_than_the_body(tmp_path):
    p = tmp_path / "f.toml"
    p.write_text(FLOAT.replace("FLOAT", "{ water_density = 800.0 }"))
    rc, out, err = run_cli("check", p)
    assert rc == 2 and "bodies.sheet.floating.water_density" in err and "float" in err


SPLIT = """
[time]
end = 1.0e-5
[materials.ice]
model = "pmb"
density = 900.0
youngs_modulus = 1.0e9
critical_stretch = 1.0e-3
[bodies.bar]
material = "ice"
spacing = 1.0e-3
horizon = 3.015
shape = { box = { min = [0.0, 0.0, 0.0], max = [0.03, 0.006, 0.004] } }
holes = [{ box = { min = [0.012, -1.0, -1.0], max = [0.016, 1.0, 1.0] } }]
"""


def test_fragments_count_the_pieces_a_gap_wider_than_the_horizon_leaves(tmp_path):
    p = tmp_path / "s.toml"
    p.write_text(SPLIT)
    rc, out, err = run_cli("run", p, "--out", tmp_path / "run", "--quiet")
    assert rc == 0, err
    rows = np.genfromtxt(tmp_path / "run" / "fragments.csv", delimiter=",", names=True, dtype=None, encoding=None)
    assert len(rows) == 2
    # the two pieces: 12 and 14 of the 30 cells along x, 6 x 4 cells across, largest first
    assert list(rows["particles"]) == [14 * 24, 12 * 24]
    assert rows["mass"][0] == pytest.approx(14 * 24 * 1e-9 * 900.0)
    s = json.loads((tmp_path / "run" / "summary.json").read_text())["fragments"]["bar"]
    assert s["pieces"] == 2 and s["largest_mass_share"] == pytest.approx(14 / 26)
    assert (tmp_path / "run" / "plots" / "fragments.png").stat().st_size > 1000


SWEEP = """
[time]
end = 2.0e-5
[output]
history_every = 1.0e-6
[materials.ice]
model = "pmb"
density = 900.0
youngs_modulus = 1.0e9
critical_stretch = 1.0
[bodies.bar]
material = "ice"
spacing = 1.0e-3
horizon = 3.015
shape = { box = { min = [0.0, 0.0, 0.0], max = [0.02, 0.004, 0.004] } }
[[boundaries]]
name = "grip"
body = "bar"
region = { box = { min = [-1.0, -1.0, -1.0], max = [0.003, 1.0, 1.0] } }
fixed = ["x", "y", "z"]
[[loads]]
body = "bar"
region = { box = { min = [0.017, -1.0, -1.0], max = [1.0, 1.0, 1.0] } }
force = [10.0, 0.0, 0.0]
"""


def test_sweep_runs_each_value_tabulates_and_reuses_finished_variants(tmp_path):
    p = tmp_path / "bar.toml"
    p.write_text(SWEEP)
    out = tmp_path / "sw"
    args = ("sweep", p, "--set", "loads[0].force[0]=10.0,20.0", "--quantity", "grip.fx:final",
            "--quantity", "grip.fx:peak", "--out", out, "--quiet")
    rc, stdout, err = run_cli(*args)
    assert rc == 0, err
    lines = (out / "sweep.csv").read_text().splitlines()
    assert lines[0] == "loads[0].force[0],folder,status,grip.fx:final,grip.fx:peak,wall_seconds"
    assert all(x.split(",")[2] == "completed" for x in lines[1:])
    a, b = [float(x.split(",")[4]) for x in lines[1:]]
    assert b == pytest.approx(2 * a, rel=5e-3)  # small strain: twice the load, twice the reaction (to 0.5%)
    first = (out / "force[0]=10.0" / "summary.json").stat().st_mtime_ns
    rc, stdout, err = run_cli(*args)
    assert rc == 0
    assert (out / "force[0]=10.0" / "summary.json").stat().st_mtime_ns == first  # reused, not rerun
    assert (out / "sweep.png").stat().st_size > 1000


def test_a_failing_variant_is_tabulated_and_the_others_still_run(tmp_path):
    """A load that makes one variant unstable: that row says so (no statistics), the other variant
    runs and is tabulated, and the sweep exits 3 with one line naming the failed variant."""
    p = tmp_path / "bar.toml"
    p.write_text(SWEEP)
    out = tmp_path / "sw"
    rc, stdout, err = run_cli("sweep", p, "--set", "loads[0].force[0]=10.0,1.0e12", "--quantity", "grip.fx:final",
                              "--out", out, "--quiet")
    assert rc == 3, err
    assert err.count("\n") == 1 and "variant force[0]=1000000000000.0" in err, err
    rows = {r["folder"]: r for r in __import__("json").loads((out / "sweep.json").read_text())["rows"]}
    good, bad = rows["force[0]=10.0"], rows["force[0]=1000000000000.0"]
    assert good["status"] == "completed" and good["grip.fx:final"] < 0
    assert bad["status"].startswith("unstable") and bad["grip.fx:final"] is None
    assert (out / "sweep.png").stat().st_size > 1000


@pytest.mark.parametrize("extra,needle", [
    (("--set", "materials.ice.youngs_modulus=-1.0"), "materials.ice.youngs_modulus: must be positive"),
    (("--set", "loads[3].force[0]=1.0"), "has no item [3]"),
    (("--set", "time.end=1e-5,2e-5", "--set", "time.dt=1e-7", "--zip"), "--zip needs the same number"),
    (("--set", "time.end"), "expected KEY=V1,V2"),
    (("--set", "boundaries.name=\"a\""), "looked up in a list"),
    # an outside probe: these ran a variant first, or merged two variants into one folder
    (("--set", "time.end=1e-5,2e-5", "--quantity", "nothere:mean"), "no history column 'nothere'"),
    (("--set", 'title="a/b","a_b"'), "both make the folder 'title=a_b'"),
    (("--set", "time.end=1e-5,2e-5", "--set", "time.end=3e-5"), "--set time.end: given more than once"),
    (("--set", "bodies.nope.spacing=1e-3"), "bodies.nope.spacing: the case has no body 'nope'"),
])
def test_sweep_errors_are_one_line(tmp_path, extra, needle):
    p = tmp_path / "bar.toml"
    p.write_text(SWEEP)
    rc, out, err = run_cli("sweep", p, *extra, "--out", tmp_path / "sw", "--quiet")
    assert rc == 2 and err.count("\n") == 1 and needle in err, err
    assert not (tmp_path / "sw").exists(), "refused before any variant ran"


IMPULSE = """
[time]
end = 6.0e-5
[output]
history_every = 3.0e-6
[materials.ice]
model = "pmb"
density = 900.0
youngs_modulus = 1.8e9
fracture_energy = 11.14
[bodies.ice]
material = "ice"
spacing = 1.0e-3
horizon = 3.015
shape = { cylinder = { base = [0.0, 0.0, 0.0005], axis = [0, 0, 1], radius = 0.004, length = 0.01 } }
velocity = [0.0, 0.0, -40.0]
[structures.plate]
shape = { plane = { point = [0.0, 0.0, 0.0], normal = [0.0, 0.0, 1.0] } }
"""


def test_mean_structure_forces_integrate_to_the_impulse_the_ice_lost(tmp_path):
    """Σ mean_fz Δt over the rows = the ice's momentum change (the plate is the only external force),
    while the sampled fz misses most of the intermittent contact."""
    import icepd

    p = tmp_path / "i.toml"
    p.write_text(IMPULSE)
    res = icepd.run(icepd.load_case(p), out=tmp_path / "run", threads=1, progress=False)
    h = read(tmp_path / "run" / "history.csv")
    sim = res.model.sim
    m = sim.volumes() * 900.0
    lost = float((m * (sim.velocities()[:, 2] - (-40.0))).sum())  # upward momentum gained by the ice
    impulse = float((h["plate.mean_fz"][1:] * np.diff(h["time"])).sum())
    assert lost > 0
    assert -impulse == pytest.approx(lost, rel=1e-3)  # the ice pushes the plate down


def test_resume_from_a_checkpoint_between_rows_keeps_the_mean_loads_exact(tmp_path):
    """A checkpoint that falls between history rows carries the partial impulse: the resumed history,
    mean_ columns included, is bit-identical to the straight run's."""
    import icepd

    text = IMPULSE.replace("history_every = 3.0e-6", "history_every = 3.0e-6\ncheckpoint_every = 2.0e-5")  # step 59, rows every 9
    straight, cut = tmp_path / "a.toml", tmp_path / "b.toml"
    straight.write_text(text)
    cut.write_text(text.replace("end = 6.0e-5", "end = 2.5e-5"))
    icepd.run(icepd.load_case(straight), out=tmp_path / "a", threads=1, progress=False)
    icepd.run(icepd.load_case(cut), out=tmp_path / "b", threads=1, progress=False)
    icepd.run(icepd.load_case(straight), out=tmp_path / "b", threads=2, progress=False, resume=True)
    a, b = (tmp_path / "a" / "history.csv").read_text(), (tmp_path / "b" / "history.csv").read_text()
    assert "plate.mean_fz" in a.splitlines()[0]
    assert a == b
