"""Gravity, water and far-field springs (docs/theory.md §13b): closed forms on small floes, and the
case keys' one-line errors."""
import math

import numpy as np
import pytest

from icepd.case import from_dict
from icepd.run import run

from conftest import run_cli

RHO_I, RHO_W, G = 900.0, 1025.0, 9.81


def floe(base=-0.8, end=2.5, water=None, loads=(), boundaries=(), size=4.0, spacing=0.5):
    """A 1 m floe `size` square with its base at z = `base`, in still water at z = 0."""
    return from_dict({
        "title": "floe", "time": {"end": end}, "output": {"history_every": 0.01},
        "materials": {"ice": {"model": "pmb", "density": RHO_I, "youngs_modulus": 5.0e9, "critical_stretch": 0.01}},
        "bodies": {"floe": {"material": "ice", "spacing": spacing, "horizon": 3.015,
                            "shape": {"box": {"min": [0.0, 0.0, base], "max": [size, size, base + 1.0]}}}},
        "gravity": {"acceleration": [0.0, 0.0, -G]}, "water": dict(water or {}),
        "loads": [dict(x, body="floe") for x in loads], "boundaries": [dict(x, body="floe") for x in boundaries]})


def test_a_floe_placed_high_heaves_about_its_draught_at_the_hydrostatic_period():
    """Without drag and added mass: mean uz = -(0.878 - 0.8) m, amplitude equal to it, period
    2π sqrt(ρ_i h/(ρ_w g)) = 1.880 s (the column's cube fractions add up exactly, forces/water.rs)."""
    h = run(floe(water={"drag_coefficient": 0.0, "added_mass": 0.0}), None, progress=False).history
    t, uz = h["time"], h["floe.mean_uz"]
    rest = -(RHO_I / RHO_W - 0.8)
    assert uz.min() == pytest.approx(2 * rest, rel=0.01)
    assert uz.max() == pytest.approx(0.0, abs=1e-3)
    low = t[np.argmin(uz)]  # the first trough is half a period in
    assert 2 * low == pytest.approx(2 * math.pi * math.sqrt(RHO_I / (RHO_W * G)), rel=0.02)
    # the submerged volume is the column's: 16 m² times the draught at the trough
    assert h["floe.submerged_volume"].max() == pytest.approx(16 * (0.8 - 2 * rest), rel=0.01)


def test_added_mass_lengthens_the_heave_period():
    h = run(floe(water={"drag_coefficient": 0.0, "added_mass": 1.0}), None, progress=False).history
    low = h["time"][np.argmin(h["floe.mean_uz"])]
    # the top layer's added mass follows its wet fraction: the bottom layer is always wet, so the
    # mean effective mass is ρ_i h + C_a ρ_w d0 = 2 ρ_i h
    assert 2 * low == pytest.approx(2 * math.pi * math.sqrt(2 * RHO_I / (RHO_W * G)), rel=0.03)


def test_a_floe_at_its_draught_stays_there_and_drag_damps_a_heave():
    h = run(floe(base=-RHO_I / RHO_W), None, progress=False).history
    assert np.abs(h["floe.mean_uz"]).max() < 1e-4  # 0.01% of the thickness
    damped = run(floe(end=6.0), None, progress=False).history["floe.mean_uz"]
    free = run(floe(end=6.0, water={"drag_coefficient": 0.0}), None, progress=False).history["floe.mean_uz"]
    late = slice(len(free) // 2, None)
    assert np.ptp(damped[late]) < 0.95 * np.ptp(free[late])  # ~4% per cycle: ½ ρ_w C_d v² is small at 0.2 m/s


def test_a_pulled_floe_reaches_the_quadratic_drag_terminal_speed():
    """F = ½ ρ_w C_d A v², A = width × draught of the front face."""
    f, cd = 4000.0, 1.05
    base = -RHO_I / RHO_W
    h = run(floe(base=base, end=30.0, loads=[{"region": {"box": {"min": [-1, -1, -2], "max": [5, 5, 2]}},
                                              "force": [f, 0.0, 0.0]}]), None, progress=False).history
    v_t = math.sqrt(2 * f / (RHO_W * cd * 4.0 * -base))
    assert h["floe.mean_vx"][-1] == pytest.approx(v_t, rel=0.03)


def test_a_current_carries_a_floe_along():
    """From rest in a current U: (m + m_a) dv/dt = ½ ρ_w C_d A (U - v)², so v = U s/(1 + s) with
    s = t/τ, τ = (m + m_a)/(½ ρ_w C_d A U)."""
    u, d, cd, ca = 0.5, RHO_I / RHO_W, 1.05, 0.5
    h = run(floe(base=-d, end=8.0, water={"current": [u, 0.0, 0.0]}), None, progress=False).history
    mass = RHO_I * 16.0 + ca * RHO_W * 16.0 * d
    s = 8.0 / (mass / (0.5 * RHO_W * cd * 4.0 * d * u))
    assert h["floe.mean_vx"][-1] == pytest.approx(u * s / (1 + s), rel=0.02)
    assert abs(h["floe.mean_vy"][-1]) < 1e-9


def test_a_spring_edge_holds_a_pulled_floe_at_the_spring_extension():
    """A floe in still water pulled by F, held by springs of stiffness k on a region of volume V:
    it settles where k u V = F, and the spring's reaction in history.csv is -F."""
    k, f = 1.0e6, 2.0e4
    region = {"box": {"min": [-1, -1, -2], "max": [0.6, 5, 2]}}  # the first column of 8 x 2 particles
    h = run(floe(base=-RHO_I / RHO_W, end=6.0, loads=[{"region": {"box": {"min": [3.4, -1, -2], "max": [5, 5, 2]}},
                                                       "force": [f, 0.0, 0.0]}],
                 boundaries=[{"name": "far", "region": region, "spring": {"stiffness": [k, 0.0, 0.0],
                                                                         "damping": [1e5, 0.0, 0.0]}}]),
            None, progress=False).history
    assert h["far.fx"][-1] == pytest.approx(-f, rel=0.02)
    # rigid translation: the held column's extension is F/(k V) (stretch of the floe itself ~1e-6 m)
    assert h["floe.mean_ux"][-1] == pytest.approx(f / (k * 16 * 0.125), rel=0.05)


BASE = """
[time]
end = 1.0
[materials.ice]
model = "pmb"
density = 900.0
youngs_modulus = 5.0e9
critical_stretch = 0.01
[bodies.floe]
material = "ice"
spacing = 0.5
horizon = 3.015
shape = { box = { min = [0.0, 0.0, -0.8], max = [4.0, 4.0, 0.2] } }
"""


def test_check_reports_where_a_floe_floats_at_rest(tmp_path):
    p = tmp_path / "floe.toml"
    p.write_text(BASE + "[gravity]\nacceleration = [0.0, 0.0, -9.81]\n[water]\n")
    rc, out, err = run_cli("check", str(p))
    assert rc == 0, err
    assert "floats at rest 0.07805 m lower than placed" in out


@pytest.mark.parametrize("extra,key,reason", [
    ("[water]\n", "water", "needs [gravity]"),
    ("[gravity]\nacceleration = [1.0, 0.0, -9.81]\n[water]\n", "gravity.acceleration", "must point down"),
    ("[gravity]\n", "gravity.acceleration", "is required"),
    ("[gravity]\nacceleration = [0.0, 0.0, -9.81]\n[water]\nbodies = [\"ice\"]\n", "water.bodies[0]", "no body named"),
    ("[gravity]\nacceleration = [0.0, 0.0, -9.81]\n[water]\ndrag_coefficient = -1\n", "water.drag_coefficient", ""),
    ("[gravity]\nacceleration = [0.0, 0.0, -9.81]\n[water]\nadded_mass = 50\n", "water.added_mass", "unreasonably"),
    ("[gravity]\nacceleration = [0.0, 0.0, -9.81]\n[water]\nwaves = 1\n", "water.waves", "unknown key"),
    ("[[boundaries]]\nbody = \"floe\"\nregion = { box = { min = [-1, -1, -1], max = [1, 5, 1] } }\n"
     "spring = { stiffness = 1e6 }\nfixed = [\"x\"]\n", "boundaries[0].fixed", "prescribes no motion"),
    ("[[boundaries]]\nbody = \"floe\"\nregion = { box = { min = [-1, -1, -1], max = [1, 5, 1] } }\n"
     "spring = { stiffness = -1e6 }\n", "boundaries[0].spring.stiffness", "negative"),
    ("[[boundaries]]\nbody = \"floe\"\nregion = { box = { min = [-1, -1, -1], max = [1, 5, 1] } }\n"
     "spring = { }\n", "boundaries[0].spring", "needs stiffness"),
])
def test_water_gravity_and_spring_errors_are_one_line(tmp_path, extra, key, reason):
    p = tmp_path / "bad.toml"
    p.write_text(BASE + extra)
    rc, out, err = run_cli("check", str(p))
    assert rc == 2
    assert err.count("\n") == 1 and f"bad.toml: {key}:" in err and reason in err, err


def test_gravity_with_the_old_floating_key_is_refused(tmp_path):
    p = tmp_path / "bad.toml"
    p.write_text(BASE.replace('max = [4.0, 4.0, 0.2] } }', 'max = [4.0, 4.0, 0.2] } }\nfloating = true')
                 + "[gravity]\nacceleration = [0.0, 0.0, -9.81]\n")
    rc, out, err = run_cli("check", str(p))
    assert rc == 2 and "bodies.floe.floating" in err and "carries its own gravity" in err, err


def test_gravity_alone_drops_a_body_at_g():
    """No water: every particle falls ½ g t² (no bond stretches in free fall)."""
    raw = floe(base=5.0, end=0.5).raw
    raw.pop("water")
    raw["output"]["max_displacement"] = ["floe"]
    h = run(from_dict(raw), None, progress=False).history
    assert h["floe.max_displacement"][-1] == pytest.approx(0.5 * G * h["time"][-1] ** 2, rel=1e-6)
    assert h["strain_energy"].max() < 1e-9 * h["kinetic_energy"][-1]  # the lattice's f32 lengths: ~3e-5 J at rest


def test_water_histories_are_bit_identical_on_one_and_two_threads():
    case = floe(end=0.5, water={"current": [0.3, 0.1, 0.0]},
                loads=[{"region": {"box": {"min": [-1, -1, -2], "max": [0.6, 5, 2]}}, "force": [500.0, 0.0, 0.0]}])
    a = run(case, None, threads=1, progress=False).history
    b = run(case, None, threads=2, progress=False).history
    assert all(np.array_equal(a[c], b[c]) for c in a)


def test_a_floating_run_resumes_bit_identical(tmp_path):
    """Water, gravity and spring edges hold no state of their own: a run stopped after two
    checkpoints and resumed gives the uninterrupted run's history and final frame, bit for bit."""
    from test_checkpoint import assert_resumes_bit_identical

    text = (BASE.replace("end = 1.0", "end = 2.0\n[output]\nhistory_every = 0.02\nframe_every = 0.5\n"
                                      "checkpoint_every = 0.25")
            .replace("spacing = 0.5", "spacing = 0.25")
            + "[gravity]\nacceleration = [0.0, 0.0, -9.81]\n[water]\ncurrent = [0.3, 0.0, 0.0]\n"
            + "[[boundaries]]\nname = \"edge\"\nbody = \"floe\"\nregion = { box = { min = [-1, -1, -2], max = [0.3, 5, 2] } }\n"
            + "spring = { stiffness = [1e6, 1e6, 0.0], damping = [1e5, 1e5, 0.0] }\n")
    case = tmp_path / "floe.toml"
    case.write_text(text)
    assert_resumes_bit_identical(case, tmp_path)


def test_kelvin_kei_of_the_floating_plate_check_matches_the_tables():
    """kei(0) = −π/4; Abramowitz & Stegun Table 9.12: kei(1) = −0.494995, kei(2) = −0.202400."""
    from icepd.validation.water import kei

    assert kei(0.0) == pytest.approx(-math.pi / 4, rel=1e-12)
    assert kei(1.0) == pytest.approx(-0.494995, abs=1e-6)
    assert kei(2.0) == pytest.approx(-0.202400, abs=1e-6)


def test_ice_cone_sheet_touches_the_cone_without_starting_inside():
    # the validation's sheet (docs/validation.md "ice_cone") is placed touching the cone: accepted
    # as it is, refused once the cone is moved a tenth of a spacing closer
    import copy

    from icepd.case import CaseError, from_dict
    from icepd.estimate import check_report
    from icepd.validation.cone import cone_case

    for h in (0.3, 0.4):
        case = cone_case(h)
        assert check_report(case, probe_model=False)["particles"] > 30_000
        raw = copy.deepcopy(case.raw)
        raw["structures"]["cone"]["shape"]["cone"]["base"][0] -= 0.1 * h / 3
        with pytest.raises(CaseError, match="structures.cone.shape"):
            check_report(from_dict(raw, case.path), probe_model=False)


def test_icebreaker_water_sheet_edges_are_its_outermost_columns_at_any_length_and_layers():
    # the validation's sheet (docs/validation.md "icebreaker_water") is lengthened and coarsened:
    # each far-field spring region holds exactly the outermost column of particles through the
    # thickness, along the whole edge
    from icepd.model import build, inside
    from icepd.validation.level_ice import level_ice_case

    for layers, length in ((2, 120.0), (3, 24.0)):
        case = level_ice_case(2.0, 2.572, end=1.0, layers=layers, length=length)
        x = build(case, threads=1).sim.reference_positions()
        sp = 2.0 / layers
        assert x[:, 0].max() == pytest.approx(length - sp / 2)
        along = {"port_edge": (1, x[:, 1].max()), "starboard_edge": (1, x[:, 1].min()), "far_edge": (0, x[:, 0].max())}
        for b in case.boundaries:
            axis, edge = along[b.name]
            sel = inside(b.region, x)
            assert np.array_equal(sel, np.isclose(x[:, axis], edge)), b.name
