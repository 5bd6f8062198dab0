"""What a run says about its structures (docs/case-format.md "Run folder"): their pose in history.csv,
their surfaces in the frames and the plots, force against displacement, and the cone and wedge shapes."""
import json
import math

import numpy as np
import pytest

from conftest import run_cli
from icepd.case import geometry
from icepd.case import load
from icepd.outputs.frames import read_frames
from icepd.run import run

WEDGE = """
title = "block into a wedge"
[time]
end = 3.0e-4
[output]
history_every = 1.0e-5
frame_every = 1.0e-4
[materials.ice]
model = "pmb"
density = 900.0
youngs_modulus = 1.0e9
critical_stretch = 0.05
[bodies.block]
material = "ice"
spacing = 0.005
horizon = 3.015
shape = { box = { min = [0.0, 0.0, 0.03], max = [0.04, 0.04, 0.07] } }
velocity = [20.0, 0.0, 0.0]
[structures.ramp]
shape = { wedge = { base = [BASE, 0.02, 0.0], facing = [-1, 0, 0], width = 0.2, angle = ANGLE, height = 0.2 } }
"""


def _wedge_run(tmp_path, angle):
    p = tmp_path / f"wedge{angle}.toml"
    # the slope 2 mm ahead of the block's front face at its bottom (z = 0.03)
    base = 0.042 - 0.03 / math.tan(math.radians(angle))
    p.write_text(WEDGE.replace("ANGLE", str(angle)).replace("BASE", repr(base)))
    run(load(p), tmp_path / f"w{angle}", progress=False)
    return np.genfromtxt(tmp_path / f"w{angle}" / "history.csv", delimiter=",", names=True, deletechars="")


@pytest.mark.parametrize("angle", [30.0, 45.0])
def test_a_frictionless_slope_pushes_along_its_normal(tmp_path, angle):
    """A block thrown at a frictionless wedge: the contact force on the slope is along its normal,
    so the impulse has |Fz|/|Fx| = cot(angle) (to rounding: the block touches only the slope)."""
    h = _wedge_run(tmp_path, angle)
    jx, jz = h["ramp.mean_fx"].sum(), h["ramp.mean_fz"].sum()
    assert jx > 0 and jz < 0  # pushed forward and down
    assert -jz / jx == pytest.approx(1 / math.tan(math.radians(angle)), rel=1e-6)


def test_cone_and_wedge_meshes():
    """Volumes of the generated surfaces against their closed forms: a full cone, a frustum, a wedge."""
    def volume(v, t):
        a, b, c = v[t[:, 0]], v[t[:, 1]], v[t[:, 2]]
        return np.einsum("ij,ij->i", a, np.cross(b, c)).sum() / 6

    v, t = geometry.cone([0, 0, 0], [0, 0, 1], 2.0, 45.0)
    assert volume(v, t) == pytest.approx(math.pi * 4 * 2 / 3, rel=1e-3) and v[:, 2].max() == pytest.approx(2.0)
    v, t = geometry.cone([1, 2, 3], [0, 0, -1], 2.0, 45.0, height=1.0)  # downward-breaking frustum
    assert volume(v, t) == pytest.approx(math.pi * (4 + 2 + 1) / 3, rel=1e-3) and v[:, 2].min() == pytest.approx(2.0)
    v, t = geometry.wedge([0, 0, 0], [0, 0, 1], [-1, 0, 0], 4.0, 30.0, 1.0)
    assert volume(v, t) == pytest.approx(0.5 * 4.0 * 1.0 / math.tan(math.radians(30)), rel=1e-12)
    assert v[:, 0].min() == 0 and v[:, 0].max() == pytest.approx(1 / math.tan(math.radians(30)))


@pytest.mark.parametrize("shape, key, reason", [
    ("{ cone = { base = [0, 0, 0], axis = [0, 0, 1], radius = 1.0, angle = 0.785 } }", "shape.cone.angle", "radians?"),
    ("{ cone = { base = [0, 0, 0], axis = [0, 0, 0], radius = 1.0, angle = 45 } }", "shape.cone.axis", "zero vector"),
    ("{ cone = { base = [0, 0, 0], axis = [0, 0, 1], angle = 45 } }", "shape.cone", "radius"),
    ("{ cone = { base = [0, 0, 0], axis = [0, 0, 1], radius = 1.0, angle = 45, height = 1.0 } }", "shape.cone.height",
     "at or above the apex"),
    ("{ wedge = { base = [0, 0, 0], up = [0, 0, 0], facing = [1, 0, 0], width = 1, angle = 30, height = 1 } }",
     "shape.wedge.up", "zero vector"),
    ("{ wedge = { base = [0, 0, 0], facing = [0, 0, 1], width = 1, angle = 30, height = 1 } }", "shape.wedge.facing",
     "parallel to up"),
    ("{ wedge = { base = [0, 0, 0], facing = [1, 0, 0], width = 1, angle = 95, height = 1 } }", "shape.wedge.angle",
     "1 <= angle < 90"),
    ("{ wedge = { base = [0, 0, 0], facing = [1, 0, 0], width = 1, angle = 30, height = 1, slope = 2 } }",
     "shape.wedge.slope", "unknown key"),
])
def test_cone_and_wedge_errors_are_one_line(tmp_path, shape, key, reason):
    p = tmp_path / "bad.toml"
    p.write_text(WEDGE.replace("ANGLE", "45").replace("BASE", "0.0").replace(
        '{ wedge = { base = [0.0, 0.02, 0.0], facing = [-1, 0, 0], width = 0.2, angle = 45, height = 0.2 } }', shape))
    rc, out, err = run_cli("check", p, "--no-probe")
    assert rc == 2 and err.count("\n") == 1 and f"structures.ramp.{key}" in err and reason in err, err


def test_history_frames_plots_and_summary_of_moving_things(tmp_path):
    """A rotating, translating box against a block held by a moving boundary: history.csv carries
    the box's position, displacement, velocity, angle and angular velocity and the boundary's
    displacement (each its closed form); the frames hold the box at that pose; force_displacement.png
    is drawn; summary.json has signed extremes, each body's mass and strength."""
    case = """
title = "moving things"
[time]
end = 2.0e-4
[output]
history_every = 2.0e-5
frame_every = 1.0e-4
[materials.ice]
model = "pmb"
density = 900.0
youngs_modulus = 5.0e9
critical_stretch = 0.001
[bodies.block]
material = "ice"
spacing = 0.005
horizon = 3.015
shape = { box = { min = [0.0, 0.0, 0.0], max = [0.05, 0.05, 0.05] } }
[[boundaries]]
name = "foot"
body = "block"
region = { box = { min = [-1, -1, -1], max = [1, 1, 0.005] } }
velocity = { z = -0.5 }
time = { ramp = { duration = 1.0e-4 } }
[structures.paddle]
shape = { box = { min = [0.06, 0.0, 0.0], max = [0.08, 0.05, 0.05] } }
velocity = [-20.0, 0.0, 0.0]
angular_velocity = [0.0, 0.0, 50.0]
"""
    p = tmp_path / "m.toml"
    p.write_text(case)
    run(load(p), tmp_path / "m", progress=False)
    h = np.genfromtxt(tmp_path / "m" / "history.csv", delimiter=",", names=True, deletechars="")
    t = h["time"]
    assert np.allclose(h["paddle.ux"], -20.0 * t, rtol=1e-12, atol=1e-15)
    assert np.allclose(h["paddle.x"], 0.07 - 20.0 * t, rtol=1e-12)  # the pivot: the box's centre
    assert np.allclose(h["paddle.vx"], -20.0) and np.allclose(h["paddle.omega_z"], 50.0)
    assert np.allclose(h["paddle.angle_z"], 50.0 * t, rtol=1e-12, atol=1e-15)
    ramp = np.where(t < 1e-4, t * t / 2e-4, t - 0.5e-4)  # ∫ of the ramp factor
    assert np.allclose(h["foot.uz"], -0.5 * ramp, rtol=1e-9, atol=1e-15) and np.all(h["foot.ux"] == 0)
    last = read_frames(tmp_path / "m")[-1]
    pts = last.structures["paddle"]["points"]
    # the box's corners turned by the angle about its moved centre: its centre is where history says
    assert pts.mean(axis=0)[0] == pytest.approx(h["paddle.x"][-1], abs=1e-12)
    a = 50.0 * last.time
    half = np.array([0.01, 0.025])
    corner = abs(math.cos(a) * half[0]) + abs(math.sin(a) * half[1])
    assert pts[:, 0].max() - h["paddle.x"][-1] == pytest.approx(corner, rel=1e-9)
    assert (tmp_path / "m" / "plots" / "force_displacement.png").stat().st_size > 10_000
    s = json.loads((tmp_path / "m" / "summary.json").read_text())
    assert "time" not in s["peaks"] and "step" not in s["peaks"]
    fz = h["foot.fz"]
    ext = s["extremes"]["foot.fz"]
    k = int(np.argmax(np.abs(fz)))
    assert ext["peak"] == fz[k] and ext["peak_time"] == t[k] and s["peaks"]["foot.fz"] == abs(fz[k])
    assert ext["min"] == fz.min() and ext["max"] == fz.max()
    body = s["bodies"]["block"]
    assert body["mass"] == pytest.approx(900.0 * 0.05 ** 3, rel=1e-12)
    assert body["strength"]["tensile"] == pytest.approx(5.0e9 * 0.001, rel=1e-12)
    assert body["strength"]["compressive"] == pytest.approx(4 * 5.0e9 * 0.001, rel=1e-12)  # lateral splitting
    assert body["layers"] == 10 and body["strength"]["flexural"] == pytest.approx(5.0e6 / 0.9, rel=1e-12)
