"""Dynamic relaxation and explicit damping from a case file ([solver], docs/case-format.md,
docs/theory.md §16): one history row per converged load step whose clamp balances the load, a
bit-identical resume, a step that does not converge ending with exit 3 and the converged rows kept,
and one-line refusals of solver keys."""
import json

import numpy as np
import pytest

from conftest import run_cli
from test_checkpoint import assert_resumes_bit_identical

CANTILEVER = """
title = "cantilever, tip load"
[time]
end = 1.0
[solver]
kind = "dynamic_relaxation"
load_steps = 4
tolerance = 1e-4
[output]
checkpoint_every = 0.25
fields = ["damage", "displacement"]
max_displacement = [{ name = "tip", body = "beam", region = { box = { min = [0.18, -0.01, -0.01], max = [0.21, 0.04, 0.04] } } }]
[materials.ice]
model = "pmb"
density = 900.0
youngs_modulus = 9.0e9
critical_stretch = 1.0
[bodies.beam]
material = "ice"
spacing = 0.01
horizon = 3.015
shape = { box = { min = [0.0, 0.0, 0.0], max = [0.2, 0.03, 0.03] } }
[[boundaries]]
name = "clamp"
body = "beam"
region = { box = { min = [-0.01, -0.01, -0.01], max = [0.02, 0.04, 0.04] } }
fixed = ["x", "y", "z"]
[[loads]]
name = "tip"
body = "beam"
region = { box = { min = [0.18, -0.01, -0.01], max = [0.21, 0.04, 0.04] } }
force = [0.0, 0.0, -100.0]
time = { ramp = { duration = 1.0 } }
"""


def _history(out):
    lines = (out / "history.csv").read_text().splitlines()
    return lines[0].split(","), np.array([[float(x) for x in line.split(",")] for line in lines[1:]])


def test_one_row_per_load_step_and_the_clamp_balances_the_load(tmp_path):
    case = tmp_path / "c.toml"
    case.write_text(CANTILEVER)
    rc, _, err = run_cli("run", case, "--out", tmp_path / "run", "--quiet")
    assert rc == 0, err
    cols, h = _history(tmp_path / "run")
    assert list(h[:, cols.index("step")]) == [0, 1, 2, 3, 4]
    assert np.allclose(h[:, 0], [0, 0.25, 0.5, 0.75, 1.0])
    # Σ|f V| ≤ tolerance × load bounds the net force: the reaction is the ramped load to 1e-4
    fz, load = h[1:, cols.index("clamp.fz")], 100.0 * h[1:, 0]
    assert np.all(np.abs(fz - load) <= 2e-4 * load), fz
    assert np.all(h[1:, cols.index("solver.residual")] <= 1e-4)
    # the first step relaxes from rest; the later ones start from the carried-on load path
    its = h[1:, cols.index("solver.iterations")]
    assert its[0] > 10 and np.all(its >= 0) and its[1:].sum() < its[0], its
    # linear elastic: the tip deflection is proportional to the load
    tip = h[1:, cols.index("tip.max_displacement")]
    assert np.allclose(tip / tip[-1], h[1:, 0], rtol=2e-3), tip
    s = json.loads((tmp_path / "run" / "summary.json").read_text())
    assert s["status"] == "completed" and s["solver"]["kind"] == "dynamic_relaxation"
    assert s["solver"]["iterations"] == h[:, cols.index("solver.iterations")].sum()
    # each iteration is one bond pass: the rate counts them, not the load steps
    wall = s["bonds"] * s["solver"]["iterations"] / s["bond_updates_per_second"]
    assert 0 < wall <= s["wall_seconds"], (wall, s["wall_seconds"])
    # the written-back case runs again to the same history
    rc, _, err = run_cli("run", tmp_path / "run" / "case.toml", "--out", tmp_path / "again", "--quiet")
    assert rc == 0, err
    assert (tmp_path / "again" / "history.csv").read_bytes() == (tmp_path / "run" / "history.csv").read_bytes()


def test_a_relaxed_run_resumes_bit_identically(tmp_path):
    case = tmp_path / "c.toml"
    case.write_text(CANTILEVER.replace("load_steps = 4", "load_steps = 12").replace("checkpoint_every = 0.25",
                                                                                    "checkpoint_every = 0.0834"))
    assert_resumes_bit_identical(case, tmp_path)


def test_a_step_that_does_not_converge_ends_with_exit_3_and_keeps_the_converged_ones(tmp_path):
    # no load for steps 1 and 2 (converged at once: the body is at rest), then the whole load at once,
    # which a relaxation from rest cannot balance in 50 iterations
    case = tmp_path / "c.toml"
    (tmp_path / "step.csv").write_text("t,factor\n0,0\n0.5,0\n0.51,1\n1,1\n")
    case.write_text(CANTILEVER.replace("tolerance = 1e-4", "tolerance = 1e-4\nmax_iterations = 50")
                    .replace("time = { ramp = { duration = 1.0 } }", 'time = { table = "step.csv" }'))
    rc, _, err = run_cli("run", case, "--out", tmp_path / "run", "--quiet")
    assert rc == 3, err
    assert err.count("\n") == 1 and "load step 3" in err and "did not converge" in err, err
    assert "the run keeps load step 2" in err and "tolerance 1.0e-4" in err, err
    cols, h = _history(tmp_path / "run")
    s = json.loads((tmp_path / "run" / "summary.json").read_text())
    assert s["status"] == "failed" and "did not converge" in s["message"]
    assert list(h[:, cols.index("step")]) == [0, 1, 2] and s["steps"] == 2
    assert np.all(h[1:, cols.index("solver.residual")] <= 1e-4)
    # the last frame is the state of step 2: at rest, undeformed
    from conftest import read_frame
    _, x = read_frame(tmp_path / "run", -1)
    assert np.abs(x["displacement"]).max() < 1e-9


@pytest.mark.parametrize("edit, key", [
    ('kind = "dynamic_relaxation"', None),
    ('kind = "implicit"', "solver.kind"),
    ('kind = "explicit"\nload_steps = 3', "solver.load_steps"),
    ('kind = "dynamic_relaxation"\nviscous_damping = 10.0', "solver.viscous_damping"),
    ('kind = "dynamic_relaxation"\ntolerance = 1.5', "solver.tolerance"),
    ('kind = "dynamic_relaxation"\nload_steps = 0', "solver.load_steps"),
    ('kind = "dynamic_relaxation"\nmax_iterations = 2.5', "solver.max_iterations"),
    ('kind = "explicit"\nlocal_damping = 1.0', "solver.local_damping"),
    ('kind = "explicit"\nviscous_damping = -1.0', "solver.viscous_damping"),
    ('kind = "dynamic_relaxation"\n[time]\nend = 1.0\ndt = 1e-6', "time.dt"),
])
def test_bad_solver_keys_are_one_line_errors(tmp_path, edit, key):
    base = CANTILEVER.split("[solver]")[0].replace("[time]\nend = 1.0\n", "") if "[time]" in edit else \
        CANTILEVER.split("[solver]")[0]
    rest = CANTILEVER.split("[solver]")[1].split("[output]")[1]
    case = tmp_path / "c.toml"
    case.write_text(base + "[solver]\n" + edit + "\n[output]" + rest)
    rc, out, err = run_cli("check", case)
    if key is None:
        assert rc == 0, err
        assert "dynamic relaxation: 100 load steps" in out and "per iteration" in out
        return
    assert rc == 2, (rc, out, err)
    assert err.count("\n") == 1 and key in err and "c.toml" in err, err


@pytest.mark.parametrize("extra, what", [
    ("[bodies.beam.velocity]", "initial velocity"),
    ("rate", "strain rate"),
    ("water", "[water]"),
    ("constraint", "constraint"),
])
def test_relaxation_refuses_what_has_no_static_meaning(tmp_path, extra, what):
    text = CANTILEVER
    if extra.startswith("[bodies"):
        text = text.replace('horizon = 3.015\n', 'horizon = 3.015\nvelocity = [0.0, 0.0, 1.0]\n')
    elif extra == "rate":
        text = text.replace("critical_stretch = 1.0", "critical_stretch = 1.0\ncompressive_strength = 8.9e6\n"
                                                      "compressive_strength_rate = { exponent = 0.15 }")
    elif extra == "water":
        text += '\n[gravity]\nacceleration = [0.0, 0.0, -9.81]\n[water]\nlevel = 0.02\n'
    else:
        text += ('\n[structures.plate]\nshape = { box = { min = [0.1, -0.01, 0.031], max = [0.12, 0.04, 0.05] } }\n'
                 'contact_stiffness = "constraint"\n')
    case = tmp_path / "c.toml"
    case.write_text(text)
    for cmd in (("check", case), ("run", case, "--out", tmp_path / "run", "--quiet")):
        rc, _, err = run_cli(*cmd)
        assert rc == 2 and err.count("\n") == 1 and "solver.kind" in err and what in err, err
    assert not (tmp_path / "run" / "summary.json").exists()


def test_explicit_damping_brings_a_tip_loaded_cantilever_to_the_relaxed_deflection(tmp_path):
    """The same cantilever run explicitly with viscous damping settles where the relaxation does."""
    relaxed = tmp_path / "dr.toml"
    relaxed.write_text(CANTILEVER.replace("load_steps = 4", "load_steps = 1").replace(
        "time = { ramp = { duration = 1.0 } }", ""))
    assert run_cli("run", relaxed, "--out", tmp_path / "dr", "--quiet")[0] == 0
    cols, h = _history(tmp_path / "dr")
    u_dr = h[-1, cols.index("tip.max_displacement")]
    # lowest bending mode from the relaxed stiffness F/δ and the Rayleigh mass 33/140 of the clamped
    # span's (about 1900 rad/s): α = 2ω critically damps it, 40/ω brings it to rest
    explicit = tmp_path / "ex.toml"
    omega = float(np.sqrt(100.0 / u_dr / (33 / 140 * 900.0 * 0.18 * 0.03 * 0.03)))
    explicit.write_text(CANTILEVER.replace(
        'kind = "dynamic_relaxation"\nload_steps = 4\ntolerance = 1e-4', f'viscous_damping = {2 * omega}').replace(
        "end = 1.0", f"end = {40 / omega}").replace("checkpoint_every = 0.25", "history_every = 1e-4").replace(
        "time = { ramp = { duration = 1.0 } }", ""))
    rc, _, err = run_cli("run", explicit, "--out", tmp_path / "ex", "--quiet")
    assert rc == 0, err
    cols, h = _history(tmp_path / "ex")
    u = h[:, cols.index("tip.max_displacement")]
    assert abs(u[-1] / u_dr - 1) < 0.01, (u[-1], u_dr)
    assert h[-1, cols.index("kinetic_energy")] < 1e-6 * h[-1, cols.index("strain_energy")]


def test_the_static_example_is_the_validation_set_up():
    """examples/three_point_bending_static.toml is what `icepd validate three_point_bending_relaxed` runs."""
    from icepd.case.toml import tomllib
    from icepd.validation.structures import EXAMPLES, relaxed_bending_case

    raw = tomllib.loads((EXAMPLES / "three_point_bending_static.toml").read_text())
    raw.pop("output", None)
    raw.pop("title", None)
    want = relaxed_bending_case(False)
    want.pop("title", None)
    assert raw == want
