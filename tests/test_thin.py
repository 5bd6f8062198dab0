"""Thin bodies (docs/theory.md §6b): the layer count and plate moduli that `icepd check` reports, the
refusals, and a short cantilever against Timoshenko's beam."""
import json

import numpy as np
import pytest
from conftest import run_cli

from icepd.run import run
from icepd.validation.thin import (THICK, _largest_stretch, _static_failure_moment, cantilever_case, four_point_case,
                                  timoshenko_cantilever)


def _plate(tmp_path, thickness, extra="", model="pmb"):
    p = tmp_path / "plate.toml"
    nu = "poissons_ratio = 0.3" if model == "lps" else ""
    p.write_text(f"""
[time]
end = 1e-6
[materials.steel]
{nu}
model = "{model}"
density = 7800.0
youngs_modulus = 210.0e9
critical_stretch = 0.01
[bodies.plate]
material = "steel"
spacing = 0.004
horizon = 3.015
shape = {{ box = {{ min = [0, 0, 0], max = [0.1, 0.08, {thickness}] }} }}
{extra}
""")
    return p


def _check(path):
    return run_cli("check", path, "--json")


def test_check_reports_layers_and_plate_moduli(tmp_path):
    rc, out, _ = _check(_plate(tmp_path, 0.012))
    body = json.loads(out)["bodies"]["plate"]
    assert rc == 0 and body["layers"] == 3
    # the homogenised 3-layer plate without correction: 0.7774 membrane, 0.4972 bending (an
    # independent numpy implementation of the same homogenisation gave these)
    assert body["plate_moduli"] == pytest.approx([0.7774, 0.4972], abs=2e-4)
    rc, out, _ = _check(_plate(tmp_path, 0.012, "thin = true"))
    assert json.loads(out)["bodies"]["plate"]["plate_moduli"] == pytest.approx([1.0, 1.0], abs=1e-9)
    rc, out, _ = _check(_plate(tmp_path, 0.08))  # 20 layers: thicker than the correction's 16
    body = json.loads(out)["bodies"]["plate"]
    assert body["layers"] == 17 and body["plate_moduli"] is None


def test_check_text_says_how_a_thin_body_bends(tmp_path):
    rc, out, _ = run_cli("check", _plate(tmp_path, 0.012))
    assert "3 layers through its thinnest dimension" in out and "thin = true corrects that" in out


@pytest.mark.parametrize("extra,model,key", [("thin = true", "lps", "bodies.plate.thin")])
def test_thin_refusals(tmp_path, extra, model, key):
    rc, out, err = _check(_plate(tmp_path, 0.012, extra, model))
    assert rc == 2 and key in err and len(err.strip().splitlines()) == 1


def test_thin_refused_for_points_bodies(tmp_path):
    pts = tmp_path / "p.csv"
    pts.write_text("x,y,z,volume\n0,0,0,1e-9\n0.001,0,0,1e-9\n")
    p = _plate(tmp_path, 0.012, "thin = true")
    p.write_text(p.read_text().replace('shape = { box = { min = [0, 0, 0], max = [0.1, 0.08, 0.012] } }',
                                       'shape = { points = "p.csv" }'))
    rc, out, err = _check(p)
    assert rc == 2 and "bodies.plate.thin" in err and len(err.strip().splitlines()) == 1


def _tip(layers, correction, at_face=False):
    # 72 mm from the clamp: first mode ~0.5 ms, the load ramped over 3 ms and held to 4.5 ms
    case = cantilever_case(layers, correction, length=0.072, load=100.0, ramp=3.0e-3, end=4.5e-3, at_face=at_face)
    h = run(case, None, threads=1, progress=False).history
    return float(np.mean(h["tip.max_displacement"][h["time"] >= 3.4e-3]))


def test_thin_cantilever_bends_like_a_beam():
    # a stubby beam (L/h = 6) against Timoshenko with the arm from the clamp face: the lattice's
    # clamp line and shear add about 9% here, 4% at L/h = 10 (docs/validation.md thin_cantilever)
    sp = THICK / 3
    ref = timoshenko_cantilever(100.0, 0.072 - 0.5 * sp, 0.036)
    thin, off = _tip(3, "thin") / ref, _tip(3, "off") / ref
    assert 0.97 < thin < 1.12, thin
    assert off > 1.6, off  # the uncorrected 3-layer beam is about twice as soft


def test_a_clamp_held_at_its_face_bends_the_beam_from_there():
    # docs/theory.md §6d: held at the particles, the 3-layer stubby beam is as soft as one half a
    # spacing longer, ((72 mm)/(70 mm))³ = 1.088 in its bending; held at the face (the bonds into the
    # clamp stiffened by their share inside it) it comes within 5% of Timoshenko from the face
    # (0.971 measured; the correction, exact for uniform strain, moves the clamp a little past it)
    sp = THICK / 3
    ref = timoshenko_cantilever(100.0, 0.072 - 0.5 * sp, 0.036)
    face, particles = _tip(3, "thin", at_face=True) / ref, _tip(3, "thin") / ref
    assert 0.95 < face < 1.03, face
    assert particles / face > 1.08, (particles, face)


_CLAMP = """
[[boundaries]]
body = "plate"
region = {{ box = {{ min = [-1, -1, -1], max = [0.008, 1, 1] }} }}
{motion}
at_face = true
"""


@pytest.mark.parametrize("motion,model", [('fixed = ["x", "z"]', "pmb"), ("spring = { stiffness = 1e9 }", "pmb"),
                                          ('fixed = ["x", "y", "z"]', "lps"), ("velocity = { z = 1.0 }", "pmb")])
def test_at_face_refusals_name_the_key(tmp_path, motion, model):
    # a face needs every component held; the stiffened bonds are PMB bonds
    rc, out, err = _check(_plate(tmp_path, 0.012, _CLAMP.format(motion=motion), model))
    assert rc == 2 and "boundaries[0].at_face" in err and len(err.strip().splitlines()) == 1, err


def test_check_says_where_a_thin_body_is_clamped(tmp_path):
    held = _CLAMP.format(motion='fixed = ["x", "y", "z"]')
    rc, out, _ = run_cli("check", _plate(tmp_path, 0.012, "thin = true" + held.replace("at_face = true", "")))
    assert rc == 0 and "boundaries[0] holds it at its particles' centres, 2 mm behind" in out
    rc, face, _ = run_cli("check", _plate(tmp_path, 0.012, "thin = true" + held))
    assert rc == 0 and "holds it at its particles" not in face
    rc, js, _ = _check(_plate(tmp_path, 0.012, "thin = true" + held.replace("at_face = true", "")))
    assert json.loads(js)["bodies"]["plate"]["held_at_particles"] == ["boundaries[0]"]
    # the face bonds are stiffer, so the stable step is shorter
    dt = [float(next(ln for ln in o.splitlines() if ln.startswith("stable dt")).split()[2]) for o in (out, face)]
    assert dt[1] < 0.95 * dt[0], dt


def test_largest_stretch_of_a_lattice_under_uniform_strain():
    # every bond of a block stretched 1e-3 along y and 3e-3 along z: the largest is 3e-3 (bonds along
    # z); a bond beyond the horizon would raise nothing, one left out would lower nothing here
    g = np.stack(np.meshgrid(*[np.arange(5) * 0.01] * 3, indexing="ij"), -1).reshape(-1, 3) + 0.005
    y = g * [1.0, 1.001, 1.003]
    s, where = _largest_stretch(g, y, 0.01, 0.03015)
    assert s == pytest.approx(3e-3, rel=1e-9)
    y[62, 1] += 1e-4  # one particle moved along y: the largest bond is then one of its own
    s, where = _largest_stretch(g, y, 0.01, 0.03015)
    assert s > 3e-3 and abs(where - g[62, 1]) <= 0.005 + 1e-12


def test_two_layer_beam_breaks_at_its_flexural_strength_in_four_point_bending():
    # docs/validation.md thin_flexure: the first bond break at 1.014 of σ_f b h²/6 (beside a load column)
    case, y_load, _ = four_point_case(2, steps=400)
    moment, before, ratio, where = _static_failure_moment(case)
    ref = 0.5e6 * 0.036 * THICK ** 2 / 6
    assert 0.98 < moment / ref < 1.05, moment / ref
    # the step before had its largest stretch just below s0, beside a load column
    assert before == pytest.approx(moment - 1 / 400) and 0.98 < ratio <= 1.0 and abs(where) <= y_load + 1e-9


def test_flexural_strength_sets_the_outer_bonds_stretch(tmp_path):
    # s0 = (σ_f/E)(1 − 1/n): 0.5 MPa on steel's 210 GPa at 3 layers
    p = _plate(tmp_path, 0.012, "thin = true")
    p.write_text(p.read_text().replace("critical_stretch = 0.01", "flexural_strength = 0.5e6"))
    rc, out, err = _check(p)
    assert rc == 0, err
    assert json.loads(out)["bodies"]["plate"]["critical_stretch"] == pytest.approx(0.5e6 / 210e9 * 2 / 3, rel=1e-12)


def _first_tensile_break(layers, rule):
    """The nominal strain at the first bond break of a free ice strip 12 mm thick, `layers` layers,
    pulled along its length by its end columns (relaxed statically, 300 load steps)."""
    from icepd.case import from_dict
    from icepd.model import build
    from icepd.validation.structures import EXAMPLES
    from icepd.validation.thin import ICE, _box

    sp, half, sf = THICK / layers, 0.06, 0.5e6
    span = 2 * half - sp  # between the end columns' centres
    pull = 1.5 * sf / ICE["youngs_modulus"] * span
    band = lambda y: _box([-1, y - 0.5 * sp, -1], [1, y + 0.5 * sp, 1])
    raw = {"title": "tension", "time": {"end": 1.0},
           "solver": {"kind": "dynamic_relaxation", "load_steps": 300, "tolerance": 1e-4},
           "output": {"history_every": 1.0},
           "materials": {"ice": dict(ICE, flexural_strength=sf, flexural_failure=rule)},
           "bodies": {"b": {"material": "ice", "spacing": sp, "horizon": 3.015, "thin": True,
                            "shape": _box([0, -half, 0], [THICK, half, 0.036])}},
           "boundaries": [{"body": "b", "region": band(-half + 0.5 * sp), "fixed": ["y"]},
                          {"body": "b", "region": band(half - 0.5 * sp), "velocity": {"y": pull}}]}
    m = build(from_dict(raw, EXAMPLES / "thin.toml"), 1)
    while m.sim.step < m.steps:
        m.sim.advance(1)
        if m.sim.damage().max() > 0:
            return m.sim.step / m.steps * pull / span
    return float("inf")


def test_flexural_strength_held_at_the_face_keeps_bending_and_raises_tension():
    # docs/theory.md §6b: with flexural_failure = "surface" every bond holds to σ_f/E, the outermost
    # layer's on the stretch extrapolated to the face. Four-point bending breaks at the same load step
    # as with the outer-layer rule (the outer fibre at σ_f either way); a strip in tension breaks at
    # 1/(1 − 1/n) = 2 times the outer-layer rule's strain at two layers (measured 1.98, 300 load steps)
    for rule in ("outer_layer", "surface"):
        case, _, _ = four_point_case(2, steps=400)
        raw = dict(case.raw, materials={"ice": dict(case.raw["materials"]["ice"], flexural_failure=rule)})
        from icepd.case import from_dict
        moment, _, _, _ = _static_failure_moment(from_dict(raw, case.path))
        assert 0.98 < moment / (0.5e6 * 0.036 * THICK ** 2 / 6) < 1.05, (rule, moment)
    ratio = _first_tensile_break(2, "surface") / _first_tensile_break(2, "outer_layer")
    assert ratio == pytest.approx(2.0, rel=0.04), ratio


def test_flexural_strength_held_at_the_face_is_thread_independent():
    # the restoring pass after the kernels decides each bond from both slots alike: a 2-layer beam
    # bent past its strength gives bit-identical histories on 1 and 2 threads
    from icepd.case import from_dict
    from icepd.validation.thin import flexure_case

    case = flexure_case(2, moment=2.0, end=0.04)
    raw = dict(case.raw, materials={"ice": dict(case.raw["materials"]["ice"], flexural_failure="surface")})
    case = from_dict(raw, case.path)
    a = run(case, None, threads=1, progress=False).history
    b = run(case, None, threads=2, progress=False).history
    for k in a:
        assert np.array_equal(a[k], b[k]), k
    assert a["broken_bond_fraction"][-1] > 1e-3


def test_flexural_strength_held_at_the_face_in_check(tmp_path):
    # icepd check: tensile strength σ_f at any layer count (0.5 MPa at 3 layers, not 2/3 of it)
    p = _plate(tmp_path, 0.012, "thin = true")
    p.write_text(p.read_text().replace("critical_stretch = 0.01",
                                       'flexural_strength = 0.5e6\nflexural_failure = "surface"'))
    rc, out, err = _check(p)
    assert rc == 0, err
    st = json.loads(out)["bodies"]["plate"]["strength"]
    assert st["tensile"] == pytest.approx(0.5e6, rel=1e-12) and st["flexural"] == 0.5e6


def test_thin_body_meets_a_3d_body_through_an_interface_and_contact(tmp_path):
    # a 3-layer thin skin bonded to a 3-D ice block on top, with short-range contact on: builds and
    # runs, the skin's layer count is reported, and the interface holds bonds
    p = tmp_path / "skin.toml"
    p.write_text("""
[time]
end = 2e-5
[contact]
short_range = true
[materials.al]
model = "pmb"
density = 2700.0
youngs_modulus = 70.0e9
critical_stretch = 0.01
[materials.ice]
model = "pmb"
density = 900.0
youngs_modulus = 9.0e9
critical_stretch = 1e-3
[bodies.skin]
material = "al"
spacing = 0.001
horizon = 3.015
thin = true
shape = { box = { min = [0, 0, 0], max = [0.03, 0.03, 0.003] } }
[bodies.ice]
material = "ice"
spacing = 0.001
horizon = 3.015
thin = true
velocity = [0, 0, -1.0]
shape = { box = { min = [0, 0, 0.003], max = [0.03, 0.03, 0.008] } }
[[interfaces]]
name = "bond"
bodies = ["ice", "skin"]
normal = [0, 0, 1]
tensile_fracture_energy = 1.0
shear_fracture_energy = 0.5
""")
    rc, out, err = _check(p)
    assert rc == 0, err
    rep = json.loads(out)
    assert rep["bodies"]["skin"]["layers"] == 3 and rep["bodies"]["ice"]["layers"] == 5
    assert rep["interfaces"]["bond"]["tensile_bonds"] > 0
    rc, out, err = run_cli("run", p, "--out", tmp_path / "run", "--quiet")
    assert rc == 0, err


def test_one_and_two_layer_thin_plates_report_bending_pairs(tmp_path):
    # docs/theory.md §6c: one weight per layer sets the membrane modulus, the bending pairs add the
    # bending the bonds lack (reported in the uniaxial measure: 8/9 of sqrt(1.2) at one layer)
    for thickness, layers, bending in ((0.004, 1, 8 / 9 * 1.2 ** 0.5), (0.008, 2, None)):
        rc, out, _ = _check(_plate(tmp_path, thickness, "thin = true"))
        body = json.loads(out)["bodies"]["plate"]
        assert rc == 0 and body["layers"] == layers
        assert body["plate_moduli"][0] == pytest.approx(1.0, abs=1e-9)
        if bending is not None:
            assert body["plate_moduli"][1] == pytest.approx(bending, abs=1e-9)
        else:
            assert 0.97 < body["plate_moduli"][1] < 1.0
        # without thin the same plate has none (one layer) or a third (two) of the bending
        rc, out, _ = _check(_plate(tmp_path, thickness))
        assert json.loads(out)["bodies"]["plate"]["plate_moduli"][1] < 0.4
    rc, out, _ = run_cli("check", _plate(tmp_path, 0.004, "thin = true"))
    assert "bending pairs" in out and "membrane tension" in out
    # two layers: the strength limit of docs/theory.md §6c (thin_flexure's end couples)
    rc, out, _ = run_cli("check", _plate(tmp_path, 0.008, "thin = true"))
    assert "bending pairs" in out and "forces along its plane breaks it early" in out


def test_flexural_strength_refused_on_one_layer(tmp_path):
    p = _plate(tmp_path, 0.004, "thin = true")
    p.write_text(p.read_text().replace("critical_stretch = 0.01", "flexural_strength = 0.5e6"))
    rc, out, err = _check(p)
    assert rc == 2 and len(err.strip().splitlines()) == 1, err
    assert "bodies.plate:" in err and "at least 2 layers" in err, err


def _sheet_case(thin):
    # a one-layer 12 mm steel plate 480 mm square (a/h = 40), simply supported, under 10 kPa
    from icepd.validation.thin import ss_plate_case

    return ss_plate_case(1, "thin" if thin else "off", 0.48)


def test_one_layer_thin_plate_bends_like_kirchhoff_and_runs_thread_independent():
    # Navier's centre deflection at a/h = 40 is 1.059x (the plate's edges soften it within a
    # horizon, docs/theory.md §6c); without thin the single layer has no bending stiffness at all
    from icepd.validation.thin import E, NU, navier_square, plate_time

    aw, _ = navier_square(NU)
    d = E * THICK ** 3 / (12 * (1 - NU ** 2))
    w_ref = aw * 1.0e4 * 0.48 ** 4 / d
    off = run(_sheet_case(False), None, threads=2, progress=False).history
    assert float(np.mean(off["c.max_displacement"][off["time"] >= 6.5e-3 * plate_time(0.48)])) > 10 * w_ref
    h1 = run(_sheet_case(True), None, threads=1, progress=False).history
    h2 = run(_sheet_case(True), None, threads=2, progress=False).history
    assert h1.keys() == h2.keys() and all(np.array_equal(h1[k], h2[k]) for k in h1)
    w = float(np.mean(h1["c.max_displacement"][h1["time"] >= 6.5e-3 * plate_time(0.48)]))
    assert 1.0 < w / w_ref < 1.1, w / w_ref
