"""`icepd check` warnings (docs/case-format.md "icepd check"): each set-up mistake is named by its key,
printed with exit 0, and made an error (exit 2, one line) by --strict; a sound case has none. Also
the masses, strengths and the probe's run-time estimate it prints."""
import json

import pytest

from conftest import EXAMPLES, run_cli

TPB = (EXAMPLES / "three_point_bending.toml").read_text()


def _check(tmp_path, text, *args):
    p = tmp_path / "case.toml"
    p.write_text(text)
    return run_cli("check", p, "--no-probe", *args)


FLOE = """
title = "floe against a cone"
[time]
end = 0.2
[materials.ice]
model = "pmb"
density = 900.0
youngs_modulus = 5.0e9
flexural_strength = 0.5e6
[bodies.floe]
material = "ice"
spacing = SPACING
horizon = 3.015
shape = { box = { min = [0.0, -1.5, -0.3], max = [4.0, 1.5, 0.0] } }
velocity = [0.5, 0.0, 0.0]
[structures.cone]
shape = { cone = { base = [5.5, 0.0, -1.0], axis = [0, 0, 1], radius = 2.0, angle = 45, height = 1.6 } }
"""


@pytest.mark.parametrize("text, key, words", [
    # an indenter that slides past the beam's end 0.6 mm away, its whole travel
    (TPB.replace("base = [0.325, -0.01, 0.08229]", "base = [0.663, -0.01, 0.06]"), "structures.indenter.velocity",
     "never touches"),
    # a units slip: E in kPa
    (TPB.replace("youngs_modulus = 6.83e9", "youngs_modulus = 6.83e6"), "materials.ice.youngs_modulus",
     "range known for ice"),
    (TPB.replace("density = 900.0", "density = 90.0"), "materials.ice.density", "unit slip"),
    (TPB.replace('model = "pmb"', 'model = "lps"\npoissons_ratio = 0.48'), "materials.ice.poissons_ratio",
     "range of ice"),
    # a floe three layers thick against a cone (0.1 m through 0.3 m) bends 0.4x too soft
    (FLOE.replace("SPACING", "0.1"), "bodies.floe.thin", "thin = true corrects"),
    # thin = true is pmb-only: an lps floe is told what it can do instead
    (FLOE.replace("SPACING", "0.1").replace('model = "pmb"', 'model = "lps"\npoissons_ratio = 0.3'),
     "bodies.floe.thin", "is for pmb bodies only; more layers"),
    # two layers bend at a third of the continuum's stiffness
    (FLOE.replace("SPACING", "0.15"), "bodies.floe.thin", "breaks into particles instead of bending"),
    # 0.3 m of ice at 0.18 m: the lattice rounds it to two cells, 0.36 m (+20%)
    (FLOE.replace("SPACING", "0.18"), "bodies.floe.spacing", "holds 2 cells there, 0.36 m from -0.3 m (+20%)"),
])
def test_set_up_mistakes_warn_and_strict_refuses(tmp_path, text, key, words):
    rc, out, err = _check(tmp_path, text)
    assert rc == 0, err
    lines = [x for x in out.splitlines() if x.startswith("warning:")]
    assert any(f": {key}: " in x and words in x for x in lines), out
    rc, out, err = _check(tmp_path, text, "--strict")
    assert rc == 2 and err.count("\n") == 1 and key in err and "--strict" in err, err


def test_wall_time_beyond_the_stated_limit_warns(tmp_path):
    rc, out, err = _check(tmp_path, TPB, "--wall-limit", "10s")
    assert rc == 0 and "warning:" in out and ": time.end: " in out and "10 s stated" in out, out
    rc, out, err = _check(tmp_path, TPB, "--wall-limit", "ten")
    assert rc == 2 and "--wall-limit" in err and "positive time" in err, err


def test_a_sound_case_has_no_warning_and_reports_mass_and_strength(tmp_path):
    rc, out, err = _check(tmp_path, TPB, "--strict")
    assert rc == 0 and "warning" not in out, out
    assert "mass 2.867 kg" in out and "tensile 2.664 MPa" in out, out  # 900 x 0.65 x 0.07², 6.83e9 x 3.9e-4
    rc, out, err = _check(tmp_path, FLOE.replace("SPACING", "0.05").replace("horizon = 3.015", "horizon = 3.015\nthin = true"),
                          "--json")
    rep = json.loads(out)
    b = rep["bodies"]["floe"]
    assert b["layers"] == 6 and b["mass"] == pytest.approx(900 * 4 * 3 * 0.3, rel=1e-12)
    # a flexural strength is honoured as given; the tensile one is what s0 = (σ_f/E)(1 − 1/6) gives
    assert b["strength"]["flexural"] == 0.5e6 and b["strength"]["tensile"] == pytest.approx(0.5e6 * 5 / 6, rel=1e-12)
    assert rep["warnings"] == [] and rep["estimate"] is None and "--no-probe" in rep["estimate_basis"]


def test_the_probe_times_the_model_itself(tmp_path, small_case):
    """The estimate is the probe's parts added up, for the rows, frames and checkpoints the run then
    writes (counted against a run of the case)."""
    import numpy as np

    text = small_case.read_text().replace("[output]", "[output]\ncheckpoint_every = 1.5e-5")
    small_case.write_text(text)
    rc, out, err = run_cli("check", small_case, "--json")
    rep = json.loads(out)
    e = rep["estimate"]
    assert rc == 0 and rep["estimate_basis"] == "probe" and e["steps_timed"] > 0 and e["step_seconds"] > 0
    o = e["outputs"]
    parts = (e["build_seconds"] + e["first_step_seconds"] + (rep["steps"] - 1) * e["step_seconds"]
             + e["row_seconds"] + (o["rows"] - 1) * e["next_row_seconds"]
             + e["frame_seconds"] + (o["frames"] - 1) * e["next_frame_seconds"] + e["plots_seconds"]
             + e["checkpoint_seconds"] + (o["checkpoints"] - 1) * e["next_checkpoint_seconds"])
    assert rep["run_seconds_estimate"] == pytest.approx(parts, rel=1e-12)
    rc, _, err = run_cli("run", small_case, "--out", tmp_path / "run", "--quiet")
    assert rc == 0, err
    rows = np.genfromtxt(tmp_path / "run" / "history.csv", delimiter=",", names=True)
    frames = list((tmp_path / "run" / "frames").glob("frame_*.vtu"))
    meta = json.loads(sorted((tmp_path / "run" / "checkpoints").glob("ckpt_*.json"))[-1].read_text())
    # checkpoints keep the newest two: the last one's step says how many strides were written
    stride = round(1.5e-5 / rep["dt"])
    assert (len(rows), len(frames), meta["step"] // stride) == (o["rows"], o["frames"], o["checkpoints"])
