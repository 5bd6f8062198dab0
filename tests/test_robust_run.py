"""Runs that nothing a user or the machine does can crash or corrupt (issue 31): the engine neither
aborts on far-flung particles nor lets a panic through, impossible set-ups are refused at check,
one run writes a folder at a time, history rows are whole, resumes are checked against the folder,
a full disk or a deleted folder ends the run in one line (exit 4), an interrupt at start-up is quiet."""
import importlib
import json
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from conftest import SMALL, run_cli

ICEPD = [sys.executable, "-m", "icepd"]

# SMALL, long enough (about 5,000 steps) that a second process finds the first still running
LONG = SMALL.replace("end = 4.0e-5", "end = 2.0e-3").replace("history_every = 2.0e-6", "history_every = 2.0e-5") \
    .replace("frame_every = 2.0e-5", "frame_every = 2.0e-4\ncheckpoint_every = 2.0e-4")


def case_file(tmp_path, text, name="case.toml"):
    p = tmp_path / name
    p.write_text(text)
    return p


def icepd(*args, timeout=600):
    return subprocess.run([*ICEPD, *map(str, args)], capture_output=True, text=True, timeout=timeout)


def wait_for(cond, timeout=120):
    t0 = time.time()
    while not cond():
        if time.time() - t0 > timeout:
            raise AssertionError("timed out")
        time.sleep(0.05)


def whole(path):
    """Every history row has the header's number of columns, all numbers."""
    lines = Path(path).read_text().splitlines(keepends=True)
    n = len(lines[0].split(","))
    for line in lines[1:]:
        assert line.endswith("\n") and len(line.split(",")) == n, line
        [float(x) for x in line.split(",")]
    return len(lines) - 1


# --- the engine ---------------------------------------------------------------------------------

def test_a_point_far_away_sizes_no_grid(tmp_path):
    """A points body with one point at 1e29 m beside a block, short-range contact on: the cell grids
    over their bounding box were sized from it (an index panic, or an allocation abort)."""
    pts = [(0.2 + i * 0.002, j * 0.002, k * 0.002, 8e-9) for i in range(6) for j in range(6) for k in range(6)]
    pts.append((1e29, 0.0, 0.0, 8e-9))
    np.savetxt(tmp_path / "pts.csv", np.array(pts), delimiter=",", header="x,y,z,volume", comments="")
    case = case_file(tmp_path, """
[time]
end = 2.0e-6
[materials.ice]
model = "pmb"
density = 900.0
youngs_modulus = 7.0e9
fracture_energy = 10.0
[bodies.a]
material = "ice"
spacing = 0.002
horizon = 3.015
shape = { box = { min = [0.0, 0.0, 0.0], max = [0.02, 0.02, 0.02] } }
[bodies.b]
material = "ice"
spacing = 0.002
horizon = 3.015
shape = { points = "pts.csv" }
[contact]
short_range = true
""")
    r = icepd("run", case, "--out", tmp_path / "run", "--quiet")
    assert r.returncode == 0, r.stderr
    assert json.loads((tmp_path / "run" / "summary.json").read_text())["status"] == "completed"


def test_an_engine_panic_is_one_line(capfd):
    """A panic on an engine thread reaches Python as one exception line, and nothing is printed."""
    from icepd import _core

    with pytest.raises(ValueError, match=r"^internal engine error \(deliberate test panic at .*\); this is a bug"):
        _core._panic_for_test(2)
    assert capfd.readouterr().err == ""


# --- limits at check ----------------------------------------------------------------------------

WALL = """
[[structures.wall]]
"""


@pytest.mark.parametrize("what,edit,key", [
    ("a body at the speed of light", lambda s: s.replace('material = "ice"\nspacing',
                                                         'material = "ice"\nvelocity = [2.998e8, 0, 0]\nspacing'),
     "bodies.plate.velocity"),
    ("a boundary whose table factor is 1e29", lambda s: s.replace("time = { ramp = { duration = 5.0e-6 } }",
                                                                  'time = { table = "f.csv" }'),
     "boundaries[0].velocity"),
    ("a structure at -1e29 m/s", lambda s: s + """
[structures.wall]
shape = { plane = { point = [0.0, 0.1, 0.0], normal = [0.0, -1.0, 0.0] } }
velocity = [0.0, -1.0e29, 0.0]
""", "structures.wall.velocity"),
])
def test_impossible_speeds_are_refused(tmp_path, what, edit, key):
    (tmp_path / "f.csv").write_text("t,factor\n0,0\n1e-5,1e29\n")
    case = case_file(tmp_path, edit(SMALL))
    for cmd in ("check", "run"):
        rc, _, err = run_cli(cmd, case, *(["--out", tmp_path / "run", "--quiet"] if cmd == "run" else []))
        assert rc == 2 and len(err.strip().splitlines()) == 1, (what, err)
        assert f"case.toml: {key}: moves at" in err and "wave speed" in err, (what, err)
    assert not (tmp_path / "run").exists()


def test_a_structure_that_jumps_past_a_body_in_one_step_is_refused(tmp_path):
    """Single particles take any time.dt: at 100 m/s and dt = 1 ms a plane moves 0.1 m a step, past
    the particle (contact radius 1 mm) between two contact evaluations."""
    (tmp_path / "one.csv").write_text("x,y,z,volume\n0,0,0,8e-9\n")
    case = case_file(tmp_path, """
[time]
end = 0.01
dt = 1.0e-3
[materials.ice]
model = "pmb"
density = 900.0
youngs_modulus = 7.0e9
fracture_energy = 10.0
[bodies.p]
material = "ice"
spacing = 0.002
horizon = 3.015
shape = { points = "one.csv" }
[structures.wall]
shape = { plane = { point = [0.5, 0.0, 0.0], normal = [-1.0, 0.0, 0.0] } }
velocity = [-100.0, 0.0, 0.0]
""")
    rc, _, err = run_cli("check", case)
    assert rc == 2 and "structures.wall.velocity: moves up to 0.1 m in one step" in err and "contact radius" in err


def test_the_memory_guard_counts_every_body(tmp_path):
    """Two bodies that each fit the memory available but not together are refused before any
    lattice is made (each was checked alone)."""
    from icepd.model import PEAK_BYTES_PER_PARTICLE, available_memory

    avail = available_memory()
    if avail is None:
        pytest.skip("no MemAvailable on this system")
    n = int((0.6 * avail / PEAK_BYTES_PER_PARTICLE) ** (1 / 3))  # cells per edge: 60% of memory each
    case = case_file(tmp_path, f"""
[time]
end = 1.0e-6
[materials.ice]
model = "pmb"
density = 900.0
youngs_modulus = 7.0e9
fracture_energy = 10.0
[bodies.a]
material = "ice"
spacing = 1.0
horizon = 3.015
shape = {{ box = {{ min = [0.0, 0.0, 0.0], max = [{n}.0, {n}.0, {n}.0] }} }}
[bodies.b]
material = "ice"
spacing = 1.0
horizon = 3.015
shape = {{ box = {{ min = [{2 * n}.0, 0.0, 0.0], max = [{3 * n}.0, {n}.0, {n}.0] }} }}
""")
    t0 = time.perf_counter()
    rc, _, err = run_cli("check", case)
    assert rc == 2 and "case.toml: bodies: 2 bodies, about" in err and "GiB available" in err, err
    assert time.perf_counter() - t0 < 30  # refused from the shapes, not after generating lattices


# --- one writer, whole rows, checked resumes ----------------------------------------------------

def interrupted_run(tmp_path, name="run", checkpoints=2, sig=signal.SIGINT):
    """LONG run into `name`, stopped by `sig` once `checkpoints` checkpoints are written (and by
    SIGINT, the interrupt's own); returns the case and the folder."""
    case = case_file(tmp_path, LONG)
    out = tmp_path / name
    p = subprocess.Popen([*ICEPD, "run", str(case), "--out", str(out), "--quiet"], stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, text=True)
    seen = set()  # the checkpoints written so far (only the newest two are kept)

    def written():
        seen.update(f.name for f in (out / "checkpoints").glob("ckpt_*.json"))
        return len(seen) >= checkpoints
    wait_for(written)
    p.send_signal(sig)
    _, err = p.communicate(timeout=120)
    assert p.returncode == (130 if sig == signal.SIGINT else -sig), err
    return case, out


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    """An uninterrupted run of LONG."""
    tmp = tmp_path_factory.mktemp("reference")
    case = case_file(tmp, LONG)
    r = icepd("run", case, "--out", tmp / "ref", "--quiet")
    assert r.returncode == 0, r.stderr
    return tmp / "ref"


def test_two_resumes_at_once(tmp_path, reference):
    """Two resumes started together into one folder: one refused in one line naming the holder's
    PID, the other continues to the same history as an uninterrupted run."""
    case, out = interrupted_run(tmp_path)
    ps = [subprocess.Popen([*ICEPD, "run", str(case), "--out", str(out), "--quiet", "--resume"],
                           stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True) for _ in range(2)]
    res = [(p.wait(timeout=300), p.stderr.read()) for p in ps]
    assert sorted(rc for rc, _ in res) == [0, 2], res
    err = next(e for rc, e in res if rc == 2)
    assert len(err.strip().splitlines()) == 1 and "being written by another icepd run (PID " in err, err
    assert (out / "history.csv").read_bytes() == (reference / "history.csv").read_bytes()
    assert not (out / ".icepd.lock").exists()


def test_history_cut_short_resumes_from_an_earlier_checkpoint(tmp_path, reference):
    """history.csv cut below the newest checkpoint's rows: the resume goes back to the checkpoint
    before (no gap: the same history as an uninterrupted run); cut below every checkpoint's: refused."""
    case, out = interrupted_run(tmp_path, checkpoints=2)
    metas = sorted((out / "checkpoints").glob("ckpt_*.json"))
    rows = [json.loads(m.read_text())["history_rows"] for m in metas]
    assert len(rows) == 2 and rows[0] < rows[1]
    keep = out.with_name("kept")
    shutil.copytree(out, keep)
    lines = (out / "history.csv").read_text().splitlines(keepends=True)
    (out / "history.csv").write_text("".join(lines[:1 + rows[1] - 1]) + lines[rows[1]][:7])  # a torn row too
    r = icepd("run", case, "--out", out, "--quiet", "--resume")
    assert r.returncode == 0 and "trying the previous one" in r.stderr, r.stderr
    assert (out / "history.csv").read_bytes() == (reference / "history.csv").read_bytes()
    (keep / "history.csv").write_text("".join(lines[:1 + rows[0] - 1]))
    r = icepd("run", case, "--out", keep, "--quiet", "--resume")
    *warnings, refusal = r.stderr.strip().splitlines()  # a warning per checkpoint tried, then one error
    assert r.returncode == 2 and len(warnings) == 2 and all(w.startswith("warning: ") for w in warnings), r.stderr
    assert refusal.startswith("error: case.toml: no checkpoint in") and "that history.csv (" in refusal
    assert json.loads((keep / "summary.json").read_text())["status"] == "interrupted"


def test_a_resume_with_a_frame_missing_goes_back_to_a_checkpoint_that_has_it(tmp_path, reference):
    """Killed after its third checkpoint; the newest one's last frame deleted: the resume goes back to
    the checkpoint before it, which did not have that frame yet."""
    case, out = interrupted_run(tmp_path, checkpoints=3, sig=signal.SIGKILL)
    metas = sorted((out / "checkpoints").glob("ckpt_*.json"))
    new, old = (json.loads(m.read_text())["frames"] for m in (metas[-1], metas[-2]))
    last = new[-1][1]
    assert last not in [f for _, f in old]
    (out / "frames" / last).unlink()
    r = icepd("run", case, "--out", out, "--quiet", "--resume")
    assert r.returncode == 0 and f"frame {last} is missing" in r.stderr, r.stderr
    assert (out / "history.csv").read_bytes() == (reference / "history.csv").read_bytes()


# --- the machine: a full disk, a deleted folder -------------------------------------------------

@pytest.fixture
def tiny_disk(tmp_path):
    """A tmpfs of a given size (root only), unmounted after the test."""
    mounts = []

    def make(size):
        d = tmp_path / f"disk{len(mounts)}"
        d.mkdir()
        r = subprocess.run(["mount", "-t", "tmpfs", "-o", f"size={size}", "tmpfs", str(d)], capture_output=True)
        if r.returncode:
            pytest.skip(f"cannot mount a tmpfs here: {r.stderr.decode().strip()}")
        mounts.append(d)
        return d
    yield make
    for d in mounts:
        subprocess.run(["umount", "-l", str(d)])


def folder_bytes(folder, skip=("plots",)):
    return sum(f.stat().st_size for f in Path(folder).rglob("*") if f.is_file() and f.parts[-2] not in skip)


def test_a_full_disk_ends_the_run_in_one_line_and_resumes_identically(tmp_path, tiny_disk, reference):
    """A run folder on a tmpfs too small for the whole run: exit 4 in one line, no torn row, the
    summary says why, and the folder copied to a larger disk resumes to the uninterrupted history."""
    reserve = getattr(importlib.import_module("icepd.run.driver"), "RESERVE_BYTES", 1 << 18)
    size = reserve + int(0.5 * folder_bytes(reference))  # the reserve, and half the outputs
    disk = tiny_disk(size)
    case = case_file(tmp_path, LONG)
    r = icepd("run", case, "--out", disk / "run", "--quiet")
    assert r.returncode == 4, r.stderr
    assert len(r.stderr.strip().splitlines()) == 1 and r.stderr.startswith("failed: no space left"), r.stderr
    s = json.loads((disk / "run" / "summary.json").read_text())
    assert s["status"] == "failed" and s["message"].startswith("no space left"), s
    rows = whole(disk / "run" / "history.csv")
    assert 0 < rows < whole(reference / "history.csv")
    assert list((disk / "run" / "checkpoints").glob("ckpt_*.json"))
    big = tmp_path / "big"
    shutil.copytree(disk / "run", big)
    r = icepd("run", case, "--out", big, "--quiet", "--resume")
    assert r.returncode == 0, r.stderr
    assert (big / "history.csv").read_bytes() == (reference / "history.csv").read_bytes()


def test_an_appender_never_leaves_a_torn_record(tiny_disk):
    from icepd.run.atomic import Appender

    disk = tiny_disk("64k")
    a = Appender(disk / "rows.csv")
    a.write("a,b\n")
    (disk / "filler").write_bytes(b"\0" * (64 * 1024 - 8192))  # the rest of the disk but for a page or so
    with pytest.raises(OSError):
        for _ in range(10**4):
            a.write("1.0,2.0" * 100 + "\n")
    (disk / "filler").unlink()  # room again: the next record follows the last whole one, no hole
    a.write("3.0\n")
    a.close()
    text = (disk / "rows.csv").read_text()
    assert text.startswith("a,b\n") and text.endswith("\n3.0\n") and "\0" not in text
    assert all(line == "1.0,2.0" * 100 for line in text.splitlines()[1:-1])


def test_a_folder_deleted_mid_run_fails_the_run(tmp_path):
    case = case_file(tmp_path, LONG)
    out = tmp_path / "run"
    p = subprocess.Popen([*ICEPD, "run", str(case), "--out", str(out), "--quiet"], stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, text=True)
    wait_for(lambda: (out / "history.csv").is_file() and len((out / "history.csv").read_text().splitlines()) > 3)
    shutil.rmtree(out)
    _, err = p.communicate(timeout=300)
    assert p.returncode == 4 and err.startswith(f"failed: the run folder {out} was deleted"), err
    assert not (out / "summary.json").exists() or json.loads((out / "summary.json").read_text())["status"] == "failed"


def test_a_folder_deleted_during_the_final_plots_fails_the_run(tmp_path, monkeypatch):
    runner = importlib.import_module("icepd.run.driver")  # the module (icepd.run is the function)
    plots = runner.write_all

    def delete_then_plot(folder, *a, **k):
        shutil.rmtree(Path(folder).parent)
        return plots(folder, *a, **k)  # which makes the folder again, for the plots
    monkeypatch.setattr(runner, "write_all", delete_then_plot)
    case = case_file(tmp_path, SMALL)
    rc, _, err = run_cli("run", case, "--out", tmp_path / "run", "--quiet")
    assert rc == 4 and "was deleted during the run" in err, err
    s = json.loads((tmp_path / "run" / "summary.json").read_text())
    assert s["status"] == "failed" and "deleted" in s["message"]


# --- start-up -----------------------------------------------------------------------------------

def _sigint_as_at_a_terminal():
    """In the child: SIGINT to its default, as a shell gives a program it starts in the foreground
    (a test suite started in the background inherits it ignored, and so would every child)."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def test_an_interrupt_while_starting_is_quiet(small_case):
    """SIGINT while the command loads its libraries: exit 130, "interrupted", no traceback."""
    seen = []
    for delay in (0.1, 0.2, 0.3, 0.45, 0.6):
        p = subprocess.Popen([*ICEPD, "check", str(small_case)], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                             text=True, preexec_fn=_sigint_as_at_a_terminal)
        time.sleep(delay)
        p.send_signal(signal.SIGINT)
        _, err = p.communicate(timeout=60)
        if "init_import_site" in err:  # so early that Python itself was still starting: not icepd's to answer
            continue
        assert "Traceback" not in err and p.returncode in (130, -signal.SIGINT, 0), (delay, p.returncode, err)
        seen.append((p.returncode, err))
    assert (130, "interrupted\n") in seen, seen


# --- what a checkpoint belongs to ---------------------------------------------------------------

def test_a_changed_mesh_or_structure_table_refuses_the_resume(tmp_path):
    """The fingerprint covers every file a case reads: a structure's STL and its time table too (a
    resume with either changed was accepted and mixed two set-ups in one history)."""
    import trimesh

    def cube(scale):
        trimesh.creation.box(extents=[0.01 * scale] * 3).apply_translation([0.03, 0.02, 0.05]) \
            .export(str(tmp_path / "cube.stl"))
    cube(1.0)
    (tmp_path / "push.csv").write_text("t,factor\n0,1\n1,1\n")
    text = SMALL.replace("end = 4.0e-5", "end = 2.0e-5\n").replace("frame_every = 2.0e-5",
                                                                "frame_every = 2.0e-5\ncheckpoint_every = 1.0e-5") + """
[structures.cube]
shape = { mesh = { file = "cube.stl" } }
velocity = [0.0, 0.0, -1.0]
time = { table = "push.csv" }
"""
    case = case_file(tmp_path, text)
    out = tmp_path / "run"
    rc, _, err = run_cli("run", case, "--out", out, "--quiet")
    assert rc == 0, err
    later = case_file(tmp_path, text.replace("end = 2.0e-5", "end = 3.0e-5"))
    for change, undo in ((lambda: cube(1.01), lambda: cube(1.0)),
                         (lambda: (tmp_path / "push.csv").write_text("t,factor\n0,1\n1,0.5\n"),
                          lambda: (tmp_path / "push.csv").write_text("t,factor\n0,1\n1,1\n"))):
        change()
        rc, _, err = run_cli("run", later, "--out", out, "--quiet", "--resume")
        assert rc == 2 and "belongs to another case" in err, err
        undo()
    rc, _, err = run_cli("run", later, "--out", out, "--quiet", "--resume")  # unchanged: it goes on
    assert rc == 0, err


# --- found by a review: the edges of the above ----------------------------------------------------

def test_overwrite_with_a_refused_case_leaves_a_held_folder_alone(tmp_path, reference):
    """A refused case with --overwrite clears the previous run's outputs, but not those of a run that
    holds the folder (it deleted them, and the running one then failed)."""
    case = case_file(tmp_path, LONG)
    bad = case_file(tmp_path, LONG.replace("density = 900.0", "density = -1.0"), "bad.toml")
    out = tmp_path / "run"
    p = subprocess.Popen([*ICEPD, "run", str(case), "--out", str(out), "--quiet"], stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, text=True)
    wait_for(lambda: (out / "history.csv").is_file() and len((out / "history.csv").read_text().splitlines()) > 3)
    rc, _, err = run_cli("run", bad, "--out", out, "--overwrite", "--quiet")
    assert rc == 2 and "materials.ice.density" in err, err
    _, err = p.communicate(timeout=300)
    assert p.returncode == 0, err
    assert (out / "history.csv").read_bytes() == (reference / "history.csv").read_bytes()


def test_a_completed_run_whose_summary_cannot_be_written_exits_4(tmp_path, monkeypatch):
    """The last summary is the run's record: a full disk there is exit 4, not "completed" over a
    summary that still says "running"."""
    import errno

    runner = importlib.import_module("icepd.run.driver")
    write = runner.write_json

    def full_at_the_end(path, obj):
        if obj.get("status") == "completed":
            raise OSError(errno.ENOSPC, "No space left on device")
        return write(path, obj)
    monkeypatch.setattr(runner, "write_json", full_at_the_end)
    rc, _, err = run_cli("run", case_file(tmp_path, SMALL), "--out", tmp_path / "run", "--quiet")
    assert rc == 4 and err.startswith("failed: no space left") and len(err.strip().splitlines()) == 1, err


def test_a_full_disk_before_the_lock_is_one_line(tmp_path, tiny_disk):
    disk = tiny_disk("1m")
    (disk / "run").mkdir()
    subprocess.run(["dd", "if=/dev/zero", f"of={disk / 'fill'}", "bs=64k"], capture_output=True)  # until full
    r = icepd("run", case_file(tmp_path, SMALL), "--out", disk / "run", "--quiet")
    assert r.returncode == 4 and len(r.stderr.strip().splitlines()) == 1, r.stderr
    assert "no space left" in r.stderr and "before any checkpoint" in r.stderr and "start afresh" in r.stderr
    assert not (disk / "run" / ".icepd.lock").exists()


def test_a_corrupted_summary_does_not_stop_a_resume(tmp_path, reference):
    case, out = interrupted_run(tmp_path)
    (out / "summary.json").write_text("{bad")
    r = icepd("run", case, "--out", out, "--quiet", "--resume")
    assert r.returncode == 0 and "Traceback" not in r.stderr, r.stderr
    assert (out / "history.csv").read_bytes() == (reference / "history.csv").read_bytes()


def test_another_program_importing_icepd_keeps_its_interrupt_handling(tmp_path):
    """Only the icepd command answers Ctrl-C while it loads; `python -m anything` that imports icepd
    keeps Python's own handler (it got one that exits at once, skipping the program's finally)."""
    (tmp_path / "mtool").mkdir()
    (tmp_path / "mtool" / "__init__.py").write_text("")
    (tmp_path / "mtool" / "__main__.py").write_text(
        "import signal\nimport icepd\nprint(signal.getsignal(signal.SIGINT) is signal.default_int_handler)\n")
    r = subprocess.run([sys.executable, "-m", "mtool"], capture_output=True, text=True, cwd=tmp_path, timeout=120,
                       preexec_fn=_sigint_as_at_a_terminal)
    assert r.stdout.strip() == "True", (r.stdout, r.stderr)


def test_more_history_rows_than_memory_holds_are_refused(tmp_path):
    """History rows stay in memory until the run ends: a row every nanosecond of a 1000 s run (2e9
    rows) was accepted and would have run out of memory long before its end."""
    text = SMALL.replace("end = 4.0e-5", "end = 1.0e3").replace("history_every = 2.0e-6", "history_every = 1.0e-9")
    rc, _, err = run_cli("check", case_file(tmp_path, text))
    assert rc == 2 and "output.history_every: 1e-09 s gives" in err and "GiB available" in err, err


def test_the_wall_clock_checkpoint_trigger(tmp_path, reference):
    """Without checkpoint_every, output.checkpoint_wall_seconds alone writes checkpoints as the run
    goes (here every 0.2 s of wall-clock time); killed after two, the run resumes to the same
    history as the uninterrupted one."""
    text = LONG.replace("checkpoint_every = 2.0e-4", "checkpoint_wall_seconds = 0.2")
    case = case_file(tmp_path, text)
    out = tmp_path / "run"
    p = subprocess.Popen([*ICEPD, "run", str(case), "--out", str(out), "--quiet"], stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, text=True)
    wait_for(lambda: len(list((out / "checkpoints").glob("ckpt_*.json"))) >= 2 if (out / "checkpoints").is_dir()
             else False)
    p.kill()
    p.communicate(timeout=60)
    steps = [json.loads(m.read_text())["step"] for m in (out / "checkpoints").glob("ckpt_*.json")]
    assert len(steps) == 2 and all(0 < s < 4900 for s in steps), steps
    r = icepd("run", case, "--out", out, "--quiet", "--resume")
    assert r.returncode == 0, r.stderr
    assert (out / "history.csv").read_bytes() == (reference / "history.csv").read_bytes()


def test_a_run_without_a_folder_passes_its_picture_times(tmp_path):
    """`icepd.run(case)` with no run folder and `output.pictures_at` never ended: the picture due at
    a step was kept (nothing to draw it into), so the loop advanced 0 steps forever (a review found it
    on the build before and after the model redesign)."""
    import signal

    from icepd.case import from_dict
    from icepd.run import run
    raw = {"time": {"end": 2.0e-6}, "output": {"pictures_at": [1.0e-6]},
           "materials": {"ice": {"model": "pmb", "density": 900.0, "youngs_modulus": 9e9, "critical_stretch": 0.01}},
           "bodies": {"b": {"material": "ice", "spacing": 1e-3, "horizon": 3.015,
                            "shape": {"box": {"min": [0, 0, 0], "max": [0.004, 0.004, 0.004]}}}}}
    signal.signal(signal.SIGALRM, lambda *_: (_ for _ in ()).throw(TimeoutError("the run did not end")))
    signal.alarm(60)
    try:
        res = run(from_dict(raw, tmp_path / "c.toml"), None, threads=1, progress=False)
    finally:
        signal.alarm(0)
    assert res.model.sim.step == res.model.steps
