"""Interfaces through the whole stack: case errors, history and frame outputs, pictures at chosen
times, threads and exact resume with interface bonds."""
import numpy as np
import pytest

from conftest import run_cli
from icepd.outputs.history import read

LAYER = """
title = "adhered layer"
[time]
end = 3.0e-5
[output]
history_every = 1.0e-6
frame_every = 1.5e-5
fields = ["damage", "detachment", "strain_energy_density", "contact_force"]
pictures_at = [1.0e-5]
[materials.ice]
model = "pmb"
density = 900.0
youngs_modulus = 9.0e9
fracture_energy = 1.0
[materials.al]
model = "pmb"
density = 2700.0
youngs_modulus = 70.0e9
critical_stretch = 1.0
[bodies.ice]
material = "ice"
spacing = 1.0e-3
horizon = 3.015
shape = { box = { min = [0.0, 0.0, 0.002], max = [0.008, 0.008, 0.005] } }
[bodies.skin]
material = "al"
spacing = 1.0e-3
horizon = 3.015
shape = { box = { min = [0.0, 0.0, 0.0], max = [0.008, 0.008, 0.002] } }
[[interfaces]]
name = "adhesion"
bodies = ["ice", "skin"]
normal = [0.0, 0.0, 1.0]
tensile_fracture_energy = 1.0
shear_fracture_energy = 0.5
[[loads]]
name = "kick"
body = "skin"
region = { box = { min = [-1, -1, -1], max = [1, 1, 1] } }
force = [0.0, 0.0, -3000.0]
time = { half_sine = { duration = 1.0e-5 } }
"""


def write(tmp_path, text=LAYER, name="layer.toml"):
    p = tmp_path / name
    p.write_text(text)
    return p


def test_stripping_rate_pictures_and_fields(tmp_path):
    import meshio

    out = tmp_path / "run"
    rc, so, err = run_cli("run", write(tmp_path), "--out", out, "--quiet")
    assert rc == 0, err
    h = read(out / "history.csv")
    s = h["adhesion.stripping_rate"]
    assert s[0] == 0.0 and s[-1] > 0.5 and np.all(np.diff(s) >= 0), "the kick pulls the skin off the ice"
    # short-range forces between the bodies: equal and opposite (none act while the layer is bonded)
    for c in ("fx", "fy", "fz"):
        a, b = h[f"ice.contact_{c}"], h[f"skin.contact_{c}"]
        assert np.allclose(a, -b, rtol=1e-9, atol=1e-9 * max(1.0, np.abs(a).max()))
    for name in ("adhesion_detachment.png", "ice_damage.png", "ice_damage_t000.0100ms.png",
                 "adhesion_detachment_t000.0100ms.png"):
        assert (out / "plots" / name).stat().st_size > 5000, name
    last = sorted((out / "frames").glob("*.vtu"))[-1]
    d = meshio.read(last).point_data
    assert d["detachment"].max() == 1.0 and "strain_energy_density" in d
    assert d["contact_force"].shape == (len(d["damage"]), 3)
    import json
    summary = json.loads((out / "summary.json").read_text())
    # vertical bonds of 1, 2, 3 spacings across 2 skin and 3 ice layers: 5 per column, 64 columns
    assert summary["interfaces"]["adhesion"]["tensile_bonds"] == 5 * 64


def test_threads_and_resume_are_exact(tmp_path):
    from icepd.case import load
    from icepd.model import build

    case = write(tmp_path)
    a, b = tmp_path / "a", tmp_path / "b"
    for out, t in ((a, "1"), (b, "2")):
        rc, _, err = run_cli("run", case, "--out", out, "--quiet", "--threads", t)
        assert rc == 0, err
    assert (a / "history.csv").read_bytes() == (b / "history.csv").read_bytes()
    c = load(case)
    m, m2 = build(c, 2), build(c, 1)
    half = m.steps // 2
    m.sim.advance(half)
    m2.sim.set_state(m.sim.get_state())
    m.sim.advance(m.steps - half)
    m2.sim.advance(m.steps - half)
    assert np.array_equal(m.sim.positions(), m2.sim.positions())
    assert np.array_equal(m.sim.detachment(0), m2.sim.detachment(0))


@pytest.mark.parametrize("edit,key", [
    (lambda s: s.replace('bodies = ["ice", "skin"]', 'bodies = ["ice", "hull"]'), "interfaces[0].bodies[1]"),
    (lambda s: s.replace('bodies = ["ice", "skin"]', 'bodies = ["ice", "ice"]'), "interfaces[0].bodies"),
    (lambda s: s.replace('bodies = ["ice", "skin"]', 'bodies = "ice"'), "interfaces[0].bodies"),
    (lambda s: s.replace("shear_fracture_energy = 0.5", ""), "interfaces[0]"),
    (lambda s: s.replace("shear_fracture_energy = 0.5", "shear_fracture_energy = 0.5\nshear_critical_stretch = 1e-4"),
     "interfaces[0]"),
    (lambda s: s.replace("tensile_fracture_energy = 1.0", "tensile_fracture_energy = -1.0"),
     "interfaces[0].tensile_fracture_energy"),
    (lambda s: s.replace("tensile_fracture_energy = 1.0", "tensile_fracture_energy = 0.2"), "interfaces[0]"),
    (lambda s: s.replace("normal = [0.0, 0.0, 1.0]", "normal = [0.0, 0.0, 0.0]"), "interfaces[0].normal"),
    (lambda s: s.replace('name = "adhesion"', 'name = "kick"'), "interfaces[0].name"),
    (lambda s: s.replace('name = "adhesion"', 'name = "adhesion"\ncolour = 1'), "interfaces[0].colour"),
    (lambda s: s.replace("normal = [0.0, 0.0, 1.0]", 'normal = [0.0, 0.0, 1.0]\nshear_calibration = "half"'),
     "interfaces[0].shear_calibration"),
    (lambda s: s.replace("max = [0.008, 0.008, 0.005] }", "max = [0.008, 0.008, 0.005] }").replace(
        "min = [0.0, 0.0, 0.002]", "min = [0.05, 0.0, 0.002]").replace("max = [0.008, 0.008, 0.005]",
                                                                     "max = [0.058, 0.008, 0.005]"),
     "interfaces[0]"),
    (lambda s: s.replace("pictures_at = [1.0e-5]", "pictures_at = [1.0]"), "output.pictures_at"),
])
def test_bad_interface_is_one_line_error(tmp_path, edit, key):
    rc, so, err = run_cli("check", write(tmp_path, edit(LAYER)))
    assert rc == 2, (so, err)
    line = err.strip()
    assert "\n" not in line and "Traceback" not in line and key in line, line


def test_contact_force_field_sums_to_the_body_force(tmp_path):
    """Two ice balls collide: the frame field contact_force, times particle volume, sums over a body
    to that body's contact force in history.csv, and the two bodies' forces are opposite."""
    import meshio

    text = """
[time]
end = 6.0e-5
[output]
history_every = 5.0e-6
frame_every = 5.0e-6
fields = ["contact_force"]
[materials.ice]
model = "pmb"
density = 900.0
youngs_modulus = 1.8e9
critical_stretch = 1.0
[bodies.a]
material = "ice"
spacing = 1.0e-3
horizon = 3.015
shape = { sphere = { center = [-0.0045, 0.0, 0.0], radius = 0.004 } }
velocity = [20.0, 0.0, 0.0]
[bodies.b]
material = "ice"
spacing = 1.0e-3
horizon = 3.015
shape = { sphere = { center = [0.0045, 0.0005, 0.0], radius = 0.004 } }
velocity = [-20.0, 0.0, 0.0]
"""
    out = tmp_path / "run"
    rc, _, err = run_cli("run", write(tmp_path, text, "balls.toml"), "--out", out, "--quiet")
    assert rc == 0, err
    h = read(out / "history.csv")
    assert np.abs(h["a.contact_fx"]).max() > 1.0, "the balls never touched"
    assert np.allclose(h["a.contact_fx"], -h["b.contact_fx"], atol=1e-9 * np.abs(h["a.contact_fx"]).max())
    frames = sorted((out / "frames").glob("*.vtu"))
    assert len(frames) == len(h["time"])  # one frame per history row
    k = int(np.argmax(np.abs(h["a.contact_fx"])))  # in mid-contact
    m = meshio.read(frames[k])
    body, f = m.point_data["body"], m.point_data["contact_force"]
    for b, name in enumerate("ab"):
        total = (f[body == b] * 1.0e-9).sum(axis=0)
        assert np.allclose(total, [h[f"{name}.contact_f{c}"][k] for c in "xyz"], rtol=1e-6, atol=1e-6), name
