"""time.stop: a run ends once a history column has fallen below a share of its peak (a test
machine's break detection), at the first history row where it has, with a summary that says so."""
import json
import xml.etree.ElementTree as ET

import numpy as np
import pytest

from conftest import SMALL, run_cli
from icepd.case import CaseError, load
from icepd.outputs.history import read

# the notched plate pulled apart: the pull's reaction rises to ~760 N and falls as the crack runs
LONG = SMALL.replace("end = 4.0e-5", "end = 1.0e-4")


def _case(tmp_path, stop, name="c.toml"):
    text = LONG.replace("end = 1.0e-4", "end = 1.0e-4\nstop = " + stop)
    p = tmp_path / name
    p.write_text(text)
    return p


@pytest.mark.parametrize("after", [None, 6.0e-5])
def test_the_run_stops_at_the_first_row_below_the_share_of_the_peak(tmp_path, after):
    stop = '{ column = "top.fy", below = 0.2' + (f", after = {after}" if after else "") + " }"
    rc, _, err = run_cli("run", _case(tmp_path, stop), "--out", tmp_path / "run", "--quiet")
    assert rc == 0, err
    s = json.loads((tmp_path / "run" / "summary.json").read_text())
    h = read(tmp_path / "run" / "history.csv")
    t, f = h["time"], np.abs(h["top.fy"])
    peak = np.maximum.accumulate(f)
    due = (f < 0.2 * peak) & (t >= (after or 0.0))
    assert due[-1] and not due[:-1].any(), (t[-1], f[-1], peak[-1])
    assert s["status"] == "completed" and "stopped (time.stop)" in s["message"], s["message"]
    assert s["end_time"] == pytest.approx(t[-1]) and t[-1] < 0.9e-4
    st = s["stopped"]
    assert (st["column"], st["below"]) == ("top.fy", 0.2)
    assert st["value"] == pytest.approx(f[-1]) and st["peak"] == pytest.approx(f.max())
    assert st["step"] == s["steps"] == h["step"][-1]
    # the state it stopped in is the last frame
    pvd = ET.parse(tmp_path / "run" / "frames" / "frames.pvd").getroot()
    times = [float(d.get("timestep")) for d in pvd.iter("DataSet")]
    assert max(times) == pytest.approx(t[-1], rel=1e-9), times


def test_ensure_run_takes_a_stopped_run_as_finished(tmp_path):
    from icepd.run.driver import ensure_run

    case = load(_case(tmp_path, '{ column = "top.fy", below = 0.2 }'))
    first = ensure_run(case, tmp_path / "run", threads=1, progress=False)
    again = ensure_run(case, tmp_path / "run", threads=1, progress=False)
    assert "stopped" in first and again == first


@pytest.mark.parametrize("stop,key,says", [
    ('{ column = "pull.fy", below = 0.1 }', "time.stop.column", "no history column 'pull.fy'"),
    ('{ column = "nothing", below = 0.1 }', "time.stop.column", "have: kinetic_energy"),
    ('{ column = "top.fy", below = 1.0 }', "time.stop.below", "must be below 1"),
    ('{ column = "top.fy", below = 0.0 }', "time.stop.below", ""),
    ('{ column = "top.fy", below = 0.1, after = 2.0e-4 }', "time.stop.after", "not before time.end"),
    ('{ column = "top.fy" }', "time.stop.below", ""),
    ('{ column = "top.fy", below = 0.1, when = 1 }', "time.stop.when", "unknown key"),
])
def test_bad_stop_is_a_one_line_error(tmp_path, stop, key, says):
    path = _case(tmp_path, stop)
    with pytest.raises(CaseError) as e:
        load(path)
    assert e.value.key == key and says in str(e.value), str(e.value)
    rc, _, err = run_cli("run", path, "--out", tmp_path / "run", "--quiet")
    assert rc == 2 and len(err.strip().splitlines()) == 1 and key in err, err


def test_a_stopped_run_resumes_without_the_stop_to_the_same_history(tmp_path):
    """time.stop is not part of the case's identity: the stopped run, resumed from its last checkpoint
    with the stop taken out, ends as the run that never had it, bit for bit."""
    with_ckpt = LONG.replace("frame_every = 2.0e-5", "frame_every = 2.0e-5\ncheckpoint_every = 1.0e-5")
    stopped, plain = tmp_path / "stopped.toml", tmp_path / "plain.toml"
    stopped.write_text(with_ckpt.replace("end = 1.0e-4", 'end = 1.0e-4\nstop = { column = "top.fy", below = 0.2 }'))
    plain.write_text(with_ckpt)
    assert run_cli("run", stopped, "--out", tmp_path / "a", "--quiet")[0] == 0
    assert "stopped" in json.loads((tmp_path / "a" / "summary.json").read_text())
    rc, _, err = run_cli("run", plain, "--out", tmp_path / "a", "--resume", "--quiet")
    assert rc == 0, err
    assert run_cli("run", plain, "--out", tmp_path / "b", "--quiet")[0] == 0
    assert (tmp_path / "a" / "history.csv").read_bytes() == (tmp_path / "b" / "history.csv").read_bytes()
    assert "stopped" not in json.loads((tmp_path / "a" / "summary.json").read_text())


def test_check_shows_the_stop(tmp_path):
    path = _case(tmp_path, '{ column = "top.fy", below = 0.2, after = 1.0e-5 }')
    rc, so, err = run_cli("check", path, "--json", "--no-probe")
    assert rc == 0, err
    assert json.loads(so)["stop"] == {"column": "top.fy", "below": 0.2, "after": 1.0e-5}
    rc, so, err = run_cli("check", path, "--no-probe")
    assert rc == 0 and "when |top.fy| falls below 0.2 of its peak, from t = 1e-05 s" in so, so


def test_the_cli_says_it_stopped_and_a_resume_finds_it_complete(tmp_path):
    path = _case(tmp_path, '{ column = "top.fy", below = 0.2 }')
    rc, so, err = run_cli("run", path, "--out", tmp_path / "run")
    assert rc == 0, err
    assert "stopped (time.stop) as |top.fy| fell to" in so and "of its peak" in so and ", at t = " in so, so
    rc, so, err = run_cli("run", path, "--out", tmp_path / "run", "--resume")
    assert rc == 0 and "already complete" in so, so + err
