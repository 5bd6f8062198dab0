"""A deformable structure through the whole stack (Wang et al.'s (2018) setting in miniature): an ice block
pressing a steel plate held along three strips — the line load, the largest-displacement column,
exact resume, and the new keys' errors."""
import json

import numpy as np
import pytest

from conftest import run_cli
from icepd.case import from_dict
from icepd.outputs.history import read
from icepd.outputs.line_load import read as read_lines

CASE = """
[time]
end = 2.0e-5
[output]
history_every = 1.0e-6
checkpoint_every = 1.0e-5
fields = ["damage", "displacement", "contact_force"]
max_displacement = ["plate", { name = "span", body = "plate", region = { box = { min = [-1.0, -0.02, -1.0], max = [1.0, 0.0, 1.0] } } }]
line_load = { body = "plate", axis = "y", component = "x", bins = 12 }
[materials.ice]
model = "pmb"
density = 900.0
youngs_modulus = 7.0e9
critical_stretch = 5.0e-4
[materials.steel]
model = "pmb"
density = 7800.0
youngs_modulus = 210.0e9
critical_stretch = 0.01
[bodies.ice]
material = "ice"
spacing = 2.0e-3
horizon = 3.015
velocity = [2.0, 0.0, 0.0]
shape = { box = { min = [-0.02, -0.02, -0.008], max = [0.0, 0.02, 0.008] } }
[bodies.plate]
material = "steel"
spacing = 2.0e-3
horizon = 3.015
shape = { box = { min = [0.0, -0.03, -0.01], max = [0.006, 0.03, 0.01] } }
[[boundaries]]
body = "plate"
region = { box = { min = [-1.0, -0.022, -1.0], max = [1.0, -0.018, 1.0] } }
fixed = ["x", "y", "z"]
[[boundaries]]
body = "plate"
region = { box = { min = [-1.0, -0.002, -1.0], max = [1.0, 0.002, 1.0] } }
fixed = ["x", "y", "z"]
[[boundaries]]
body = "plate"
region = { box = { min = [-1.0, 0.018, -1.0], max = [1.0, 0.022, 1.0] } }
fixed = ["x", "y", "z"]
[contact]
reference_factor = 1.0
"""


def write(tmp_path, text=CASE):
    p = tmp_path / "plate.toml"
    p.write_text(text)
    return p


def test_line_load_sums_to_the_plate_force(tmp_path):
    """Each profile integrates (Σ q · bin width) to the history's plate.contact_fx, and the plate's
    largest |u| column is the one measured on the final state."""
    from icepd import run
    from icepd.case import load

    out = tmp_path / "run"
    res = run(load(write(tmp_path)), out, progress=False)
    h = read(out / "history.csv")
    times, pos, prof = read_lines(out / "line_load.csv")
    assert len(times) == len(h["time"]) and prof.shape == (len(h["time"]), 12)
    assert np.allclose(times, h["time"], rtol=1e-12)
    width = pos[1] - pos[0]
    assert width == pytest.approx(0.06 / 12)
    assert h["plate.contact_fx"].max() > 100.0  # the ice pressed on the plate
    assert np.allclose(prof.sum(axis=1) * width, h["plate.contact_fx"], rtol=1e-9, atol=1e-9)
    m = res.model
    u = m.sim.displacements()[m.mask("plate")]
    assert h["plate.max_displacement"][-1] == np.sqrt((u ** 2).sum(axis=1)).max()
    assert h["plate.max_displacement"][-1] > 0.0
    x0 = m.sim.reference_positions()[m.mask("plate")]
    in_span = (x0[:, 1] >= -0.02) & (x0[:, 1] <= 0.0)
    assert h["span.max_displacement"][-1] == np.sqrt((u[in_span] ** 2).sum(axis=1)).max()
    assert 0.0 < h["span.max_displacement"][-1] <= h["plate.max_displacement"][-1]
    assert (out / "plots" / "line_load.png").stat().st_size > 10_000


def test_touching_bodies_meet_at_once_with_reference_factor_one(tmp_path):
    a = run_cli("run", write(tmp_path), "--out", tmp_path / "one", "--quiet")
    b = run_cli("run", write(tmp_path, CASE.replace("reference_factor = 1.0", "reference_factor = 0.9")),
                "--out", tmp_path / "nine", "--quiet")
    assert a[0] == 0 and b[0] == 0
    one, nine = read(tmp_path / "one" / "history.csv"), read(tmp_path / "nine" / "history.csv")
    assert one["plate.contact_fx"][1] > 0.0
    # at 2 m/s the ice closes a tenth of the 2 mm spacing in 1e-4 s, after this run's 2e-5 s
    assert np.all(nine["plate.contact_fx"] == 0.0)


def test_resume_gives_the_same_line_load(tmp_path):
    """Resuming from the mid-run checkpoint redoes the later profiles bit for bit."""
    from icepd import run
    from icepd.case import load

    case = load(write(tmp_path))
    out = tmp_path / "run"
    run(case, out, progress=False)
    straight = (out / "line_load.csv").read_bytes()
    assert len(list((out / "checkpoints").glob("*.json"))) >= 1
    before = json.loads(sorted((out / "checkpoints").glob("*.json"))[-1].read_text())["wall_seconds"]
    assert before > 0
    run(case, out, progress=False, resume=True)
    assert (out / "line_load.csv").read_bytes() == straight
    s = json.loads((out / "summary.json").read_text())
    assert s["status"] == "completed" and s["wall_seconds"] > before  # earlier segments counted


def test_resume_with_other_bins_is_refused(tmp_path):
    """The fingerprint leaves [output] free, but line_load.csv of other bins cannot be continued."""
    from icepd import run
    from icepd.case import load
    from icepd.errors import CaseError

    out = tmp_path / "run"
    run(load(write(tmp_path)), out, progress=False)
    other = load(write(tmp_path, CASE.replace("bins = 12", "bins = 6")))
    with pytest.raises(CaseError, match="other bins"):
        run(other, out, progress=False, resume=True)
    gone = load(write(tmp_path, CASE.replace('line_load = { body = "plate", axis = "y", component = "x", bins = 12 }', "")))
    run(gone, out, progress=False, resume=True)
    assert not (out / "line_load.csv").exists()


LINE = 'line_load = { body = "plate", axis = "y", component = "x", bins = 12 }'
MAXD = 'max_displacement = ["plate",'


@pytest.mark.parametrize("old,new,key,reason", [
    ('component = "x", ', "", "output.line_load.component", "is required"),
    ('body = "plate", axis', 'body = "hull", axis', "output.line_load.body", "no body named 'hull'"),
    ("bins = 12", "bins = 2.5", "output.line_load.bins", "whole number"),
    (LINE, "line_load = 3", "output.line_load", "must be a table"),
    (MAXD, 'max_displacement = ["deck",', "output.max_displacement[0]", "no body named 'deck'"),
    (MAXD, "max_displacement = [3,", "output.max_displacement[0]", "must be a string"),
    ('name = "span"', 'name = "plate"', "output.max_displacement[1]", "used twice"),
    ('name = "span", body', 'name = "span", body = "plate", tilt = 1, bodyx', "output.max_displacement[1].tilt",
     "unknown key"),
    ("reference_factor = 1.0", "reference_factor = 1.5", "contact.reference_factor", "at most 1"),
])
def test_new_keys_give_one_line_errors(tmp_path, old, new, key, reason):
    assert old in CASE
    rc, _, err = run_cli("check", write(tmp_path, CASE.replace(old, new, 1)))
    assert rc == 2
    line = err.strip().splitlines()[-1]
    assert len(err.strip().splitlines()) == 1 and "plate.toml" in line and key in line and reason in line, err


def test_empty_watch_region_is_a_clear_error(tmp_path):
    old = "min = [-1.0, -0.02, -1.0], max = [1.0, 0.0, 1.0]"
    assert old in CASE  # a slab between two particle columns (centres at odd millimetres)
    case = write(tmp_path, CASE.replace(old, "min = [-1.0, -0.0205, -1.0], max = [1.0, -0.0195, 1.0]"))
    rc, _, err = run_cli("run", case, "--out", tmp_path / "run", "--quiet")
    assert rc == 2 and "output.max_displacement[1].region" in err and "selects no particle" in err, err
    assert not (tmp_path / "run").exists()


def test_line_load_needs_another_body(tmp_path):
    one_body = "\n".join(ln for ln in CASE.split("[bodies.plate]")[0].splitlines()
                          if not ln.startswith("max_displacement")).replace('body = "plate"', 'body = "ice"')
    from icepd.errors import CaseError
    from icepd.case.toml import tomllib

    with pytest.raises(CaseError, match="at least two bodies"):
        from_dict(tomllib.loads(one_body), tmp_path / "x.toml")
