"""Rigid structures through the whole stack: mesh checks, history columns, mesh against primitive,
thread independence and exact resume with contact."""
import json

import numpy as np
import pytest
import trimesh

from conftest import run_cli
from icepd.outputs.history import read

IMPACT = """
[time]
end = 4.0e-5
[output]
history_every = 1.0e-6
frame_every = 2.0e-5
checkpoint_every = 1.0e-5
[materials.ice]
model = "pmb"
density = 900.0
youngs_modulus = 1.8e9
fracture_energy = 11.14
[bodies.ice]
material = "ice"
spacing = 1.0e-3
horizon = 3.015
shape = { cylinder = { base = [0.0, 0.0, 0.0005], axis = [0, 0, 1], radius = 0.006, length = 0.02 } }
velocity = [3.0, 0.0, -60.0]
[structures.plate]
SHAPE
friction = 0.3
"""
PLANE = "shape = { plane = { point = [0.0, 0.0, 0.0], normal = [0.0, 0.0, 1.0] } }"
BOX = "shape = { box = { min = [-0.02, -0.02, -0.01], max = [0.02, 0.02, 0.0] } }"
MESH = "shape = { mesh = { file = 'plate.stl', scale = 0.5, translate = [0.0, 0.0, -0.005] } }"


def write(tmp_path, shape, name="case.toml"):
    p = tmp_path / name
    p.write_text(IMPACT.replace("SHAPE", shape))
    trimesh.creation.box(extents=[0.08, 0.08, 0.02]).export(tmp_path / "plate.stl")
    return p


def run(case, out, *extra):
    rc, so, err = run_cli("run", case, "--out", out, "--quiet", *extra)
    assert rc == 0, err
    return read(out / "history.csv")


def test_structure_columns_and_impulse(tmp_path):
    h = run(write(tmp_path, PLANE), tmp_path / "run")
    for c in ("fx", "fy", "fz", "mx", "my", "mz"):
        assert f"plate.{c}" in h
    assert h["plate.fz"].min() < -1e3  # the ice presses the plate down
    assert h["plate.fx"].max() > 0  # friction drags the plate along the sliding direction +x
    s = json.loads((tmp_path / "run" / "summary.json").read_text())
    assert s["peaks"]["plate.fz"] == pytest.approx(-h["plate.fz"].min())


def test_mesh_plate_matches_box_primitive(tmp_path):
    """A closed STL box (read through trimesh, scaled, translated) acts as the box primitive."""
    a = run(write(tmp_path, BOX), tmp_path / "box")
    b = run(write(tmp_path, MESH), tmp_path / "mesh")
    scale = np.abs(a["plate.fz"]).max()
    for c in ("fx", "fy", "fz"):
        assert np.allclose(a[f"plate.{c}"], b[f"plate.{c}"], rtol=0, atol=1e-5 * scale), c  # rounding differs slightly, then fracture amplifies it


def test_threads_give_identical_history_with_contact(tmp_path):
    case = write(tmp_path, PLANE)
    one = tmp_path / "one"
    two = tmp_path / "two"
    assert run_cli("run", case, "--out", one, "--quiet", "--threads", "1")[0] == 0
    assert run_cli("run", case, "--out", two, "--quiet", "--threads", "2")[0] == 0
    assert (one / "history.csv").read_bytes() == (two / "history.csv").read_bytes()


def test_resume_with_contact_is_bit_identical(tmp_path):
    """The state mid-impact (contact lists, structure pose and impulses) set into a fresh model on
    another thread count goes on exactly as the model it came from (the run-folder path, kill -9
    and --resume, is covered in test_checkpoint.py)."""
    from icepd.case import load
    from icepd.model import build

    case = write(tmp_path, PLANE)
    c = load(case)
    m = build(c, 2)
    half = m.steps // 2
    m.sim.advance(half)
    state = m.sim.get_state()
    m2 = build(c, 1)
    m2.sim.set_state(state)
    m2.sim.advance(m.steps - half)
    m.sim.advance(m.steps - half)
    assert np.array_equal(m.sim.positions(), m2.sim.positions())
    assert m.sim.structure_resultants() == m2.sim.structure_resultants()
    assert any(abs(x) > 0 for r in m.sim.structure_resultants() for x in r), "the sphere should touch the plate"


@pytest.mark.parametrize("defect,message", [
    ("open", "is not closed"),
    ("garbage", "holds no triangles"),
])
def test_bad_mesh_is_one_line_error(tmp_path, defect, message):
    case = write(tmp_path, MESH)
    m = trimesh.creation.box(extents=[0.08, 0.08, 0.02])
    if defect == "open":
        m = trimesh.Trimesh(m.vertices, m.faces[:-1], process=False)
        m.export(tmp_path / "plate.stl")
    else:
        (tmp_path / "plate.stl").write_text("solid nonsense\n not a facet\n")
    rc, so, err = run_cli("run", case, "--out", tmp_path / "run", "--quiet")
    assert rc == 2
    lines = err.strip().splitlines()
    assert len(lines) == 1 and "structures.plate.shape.mesh.file" in lines[0] and message in lines[0], err
    assert not (tmp_path / "run").exists()


def test_inward_mesh_is_turned_out_with_a_warning(tmp_path):
    """A closed mesh wound inward throughout has one meaning: it is reversed (the same solid as the
    outward file, positive volume) and `icepd check` says so under the mesh's key."""
    from icepd.case import load

    case = write(tmp_path, MESH)
    m = trimesh.creation.box(extents=[0.08, 0.08, 0.02])
    m.export(tmp_path / "plate.stl")
    rc, so, err = run_cli("check", case, "--json")
    assert rc == 0, err
    assert not [w for w in json.loads(so)["warnings"] if w["key"].startswith("structures.plate")]
    v0, t0 = load(case).structures["plate"].shape.points
    m.invert()
    m.export(tmp_path / "plate.stl")
    rc, so, err = run_cli("check", case, "--json")
    assert rc == 0, err
    warned = [w for w in json.loads(so)["warnings"] if w["key"] == "structures.plate.shape.mesh.file"]
    assert len(warned) == 1 and "wind inward" in warned[0]["message"], so
    v1, t1 = load(case).structures["plate"].shape.points
    volume = trimesh.Trimesh(v0, t0, process=False).volume
    assert volume > 0 and trimesh.Trimesh(v1, t1, process=False).volume == pytest.approx(volume, rel=1e-9)
    assert np.allclose(np.sort(v0, axis=0), np.sort(v1, axis=0))


def test_check_reports_the_contact_time_step(tmp_path):
    """`icepd check` and `icepd run` agree on dt when a structure's penalty springs shorten it."""
    case = write(tmp_path, PLANE)
    rc, so, err = run_cli("check", case, "--json")
    assert rc == 0, err
    dt_check = json.loads(so)["dt"]
    run(case, tmp_path / "run")
    assert json.loads((tmp_path / "run" / "summary.json").read_text())["dt"] == pytest.approx(dt_check, rel=1e-12)


SLIDE = """
[time]
end = 6.0e-3
DT
[output]
history_every = 2.0e-4
[materials.ice]
model = "pmb"
density = 900.0
youngs_modulus = 6.83e9
critical_stretch = 0.05
[contact]
short_range = false
[bodies.blk]
material = "ice"
spacing = 0.005
horizon = 3.015
shape = { box = { min = [0.0, 0.0, 0.0], max = [0.04, 0.04, 0.04] } }
[[boundaries]]
name = "bot"
body = "blk"
region = { box = { min = [-1, -1, -1], max = [1, 1, 0.005] } }
fixed = ["x", "y", "z"]
[structures.pad]
shape = { box = { min = [-0.01, -0.01, 0.0402], max = [0.02, 0.05, 0.06] } }
velocity = [0.05, 0.0, -0.1]
friction = 0.3
"""


def test_friction_is_coulomb_on_a_held_block(tmp_path):
    """A pad pressed onto a block whose base is fixed and dragged across it: the particles under it
    are held back by their bonds and slide, so the pad feels |F_x| = μ F_z up to the few contacts
    that stick or sit on the pad's edges (within 10%), whatever the time step (seen by an outside
    probe: friction had been capped at m |v_t|/Δt, 0.02-0.05 F_z and changing with dt)."""
    ratios = []
    for dt in ("", "dt = 4.0e-7"):
        p = tmp_path / f"slide{len(ratios)}.toml"
        p.write_text(SLIDE.replace("DT", dt))
        h = run(p, tmp_path / f"out{len(ratios)}")
        assert h["pad.fz"][-1] > 1e4  # pressed well in
        ratios.append(-h["pad.fx"][-1] / h["pad.fz"][-1])
    assert all(0.27 <= r <= 0.3 + 1e-9 for r in ratios), ratios
    assert abs(ratios[0] - ratios[1]) < 0.01 * ratios[0], ratios


@pytest.mark.parametrize("second,message", [
    ("overlapping", "start inside structure"),
    ("nested", "start inside structure"),
    ("cavity", "encloses a negative volume"),
])
def test_mesh_of_several_parts_is_their_union(tmp_path, second, message):
    """A mesh of several closed parts is the union of their solids (an outside probe found ice
    placed inside one of two intersecting or nested cubes accepted: the inside test followed the
    nearest part's normal); a part wound inward (a cavity) is refused."""
    case = write(tmp_path, MESH)
    plate = trimesh.creation.box(extents=[0.08, 0.08, 0.02])
    if second == "overlapping":  # a block rising from the plate around the ice's foot
        extra = trimesh.creation.box(extents=[0.03, 0.03, 0.02], transform=trimesh.transformations.translation_matrix([0, 0, 0.01]))
    elif second == "nested":  # a big box around the whole ice cylinder, the plate inside it
        extra = trimesh.creation.box(extents=[0.1, 0.1, 0.1])
    else:  # a void inside the plate
        extra = trimesh.creation.box(extents=[0.02, 0.02, 0.01])
        extra.invert()
    trimesh.util.concatenate([plate, extra]).export(tmp_path / "plate.stl")
    rc, so, err = run_cli("check", case)
    assert rc == 2 and message in err and len(err.strip().splitlines()) == 1, err



REST = """
[time]
end = 0.05
dt = 1.0e-5
[output]
history_every = 1.0e-3
max_displacement = ["blk"]
[materials.ice]
model = "pmb"
density = 900.0
youngs_modulus = 6.83e9
critical_stretch = 0.05
[contact]
short_range = false
[bodies.blk]
material = "ice"
spacing = 0.01
horizon = 3.015
shape = { box = { min = [0.0, 0.0, 0.0], max = [0.01, 0.01, 0.01] } }
[[loads]]
body = "blk"
region = { box = { min = [-1, -1, -1], max = [1, 1, 1] } }
force = [0.0, 0.0, -1.0]
time = { ramp = { duration = 0.02 } }
[[loads]]
body = "blk"
region = { box = { min = [-1, -1, -1], max = [1, 1, 1] } }
force = [0.3, 0.0, 0.0]
time = { table = "drive.csv" }
[structures.floor]
shape = { plane = { point = [0.0, 0.0, 0.0], normal = [0.0, 0.0, 1.0] } }
friction = 0.2
contact_stiffness = 1.0e4
"""


@pytest.mark.parametrize("static", [None, 0.5])
def test_static_friction_holds_a_particle_that_kinetic_friction_lets_slide(tmp_path, static):
    """One 0.9 g particle pressed onto a floor by N = 1 N (ramped over 20 ms, slowly against the
    contact spring's 1.9 ms period) and then driven sideways by up to 0.3 N (ramped from 20 to 40 ms,
    held to 50 ms). With μ = 0.2 alone it holds until the drive passes μ N (33.3 ms), then slides
    under (drive − μ N)/m: the displacement integrated below. With μ_s = 0.5 it never moves along x."""
    (tmp_path / "drive.csv").write_text("t,factor\n0,0\n0.02,0\n0.04,1\n")
    p = tmp_path / "rest.toml"
    p.write_text(REST + (f"static_friction = {static}\n" if static is not None else ""))
    h = run(p, tmp_path / "out")
    t = np.linspace(0.0, 0.05, 50001)
    drive = 0.3 * np.clip((t - 0.02) / 0.02, 0.0, 1.0)
    acc = np.where(drive > 0.2, (drive - 0.2) / 9e-4, 0.0)
    v = np.concatenate([[0.0], np.cumsum((acc[1:] + acc[:-1]) / 2 * np.diff(t))])
    slid = float(np.sum((v[1:] + v[:-1]) / 2 * np.diff(t)))  # 10.08 mm
    assert h["floor.fz"][-1] == pytest.approx(-1.0, rel=0.02)  # the normal load, through contact
    if static is None:
        assert h["blk.max_displacement"][-1] == pytest.approx(slid, rel=0.02)
        assert h["floor.fx"][-1] == pytest.approx(0.2, rel=0.02)  # μ F_n drags the floor along +x
    else:
        assert h["blk.max_displacement"][-1] < 1.2e-4  # the normal penetration N/k = 1e-4 m only
        assert h["floor.fx"][-1] == pytest.approx(0.3, rel=0.02)  # the floor holds the whole drive
