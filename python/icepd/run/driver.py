"""The driver: advance the engine in chunks, record history and frames, write the run folder.

Run folder writes (case-format.md "Run folder"): summary.json says "running" until the end, history
rows are flushed as they come, frames and the frame index are renamed into place, plots and the
final summary come last. Nothing is created before the case has been validated and built.
"""
from __future__ import annotations

import errno
import math
import os
import shutil
import signal
import sys
import threading
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import tomli_w

from .. import __version__, _core
from . import checkpoint
from ..outputs import fragments
from .atomic import write_json, write_text
from ..case import Case
from ..errors import CaseError, OutputError, SimulationFailed
from ..outputs.frames import FrameWriter
from ..outputs.history import HistoryWriter, columns, row, whole_rows
from ..outputs.line_load import LineLoadWriter
from .lock import NAME as LOCK_NAME, FolderLock
from ..model import Model, body_masses, build
from ..outputs.plots import line_load_plot, snapshot, write_all
from .progress import Progress
from ..strength import strengths


@dataclass
class Result:
    """What a run produced: history as arrays, the summary, and the model in its final state."""
    history: dict
    summary: dict
    model: Model
    out: Path | None


def _stride(every, dt, steps, default_rows):
    if every is None:
        return max(1, steps // default_rows) if default_rows else steps
    return max(1, round(every / dt))


def _rows(case, model):
    """History rows by default: 200, or one per load step of a relaxation."""
    return model.steps if case.relaxation else 200


def _files_from(node, src: Path, dst: Path):
    """`node` with the files it names (points, table and mesh files, relative to folder `src`) named
    relative to folder `dst` instead."""
    if isinstance(node, list):
        return [_files_from(x, src, dst) for x in node]
    if not isinstance(node, dict):
        return node
    out = {}
    for k, v in node.items():
        if isinstance(v, str) and k in ("points", "table", "file"):
            v = os.path.relpath((src / v).resolve(), dst.resolve())
        out[k] = _files_from(v, src, dst)
    return out


def resolved_case(model: Model, folder=None) -> dict:
    """The case as run, for DIR/case.toml: the file's keys with the defaults it left out written in
    (the time step, output strides, ν of PMB, the horizon, initial and structure motion, contact switches), and
    with `folder` the files it names (meshes, tables, points) named from there."""
    case = model.case
    raw = {k: v for k, v in case.raw.items()}
    if folder is not None:
        raw = _files_from(raw, Path(case.path).parent, Path(folder))
    if case.relaxation:  # the load step is solver.load_steps, not a time step
        raw["time"] = dict(raw["time"], safety=case.safety, end=case.end)
        raw["solver"] = {k: getattr(case.solver, k) for k in ("kind", "load_steps", "tolerance", "max_iterations",
                                                               "max_rounds")}
    else:
        raw["time"] = dict(raw["time"], dt=model.dt, safety=case.safety, end=case.end)
        if "solver" in raw:
            raw["solver"] = {k: getattr(case.solver, k) for k in ("kind", "viscous_damping", "local_damping")}
    out = dict(raw.get("output", {}))
    out["history_every"] = _stride(case.history_every, model.dt, model.steps, _rows(case, model)) * model.dt
    out["fields"] = case.fields
    raw["output"] = out
    raw["materials"] = {name: dict(raw["materials"][name], poissons_ratio=m.poissons_ratio)
                        for name, m in case.materials.items()}
    raw["bodies"] = {name: dict(raw["bodies"][name], horizon=b.horizon, velocity=list(b.velocity))
                     for name, b in case.bodies.items()}
    if case.structures:
        raw["structures"] = {
            name: dict(raw["structures"][name], velocity=list(s.velocity), angular_velocity=list(s.angular_velocity),
                       pivot=list(s.pivot), friction=s.friction,
                       contact_stiffness="constraint" if s.constraint else "auto" if s.stiffness is None else s.stiffness)
            for name, s in case.structures.items()}
    c = case.contact
    raw["contact"] = dict(raw.get("contact", {}), short_range=c.short_range, short_range_factor=c.short_range_factor,
                          reference_factor=c.reference_factor, restitution=c.restitution, friction=c.friction)
    return raw


RUN_OUTPUTS = ("history.csv", "line_load.csv", "fragments.csv", "summary.json", "case.toml", "frames", "plots",
               "checkpoints")


def clear_outputs(out: Path):
    """Remove a previous run's outputs from `out` (what `--overwrite` replaces); other files stay."""
    for p in RUN_OUTPUTS:
        q = out / p
        if q.is_dir():
            shutil.rmtree(q)
        elif q.exists():
            q.unlink()


def check_out(out: Path, name):
    """Refuse an --out that cannot become a folder (an existing file, or a path through one) before
    anything is built or written."""
    p = out
    while not p.exists() and p.parent != p:
        p = p.parent
    if p.exists() and not p.is_dir():
        raise CaseError(name, "--out", f"{p} is a file, not a folder; give a folder for the run")
    if p.exists() and not os.access(p, os.W_OK | os.X_OK):
        raise CaseError(name, "--out", f"cannot write in {p}; give a folder you may write to")


def make_folder(out: Path, name):
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        raise CaseError(name, "--out", f"cannot make the folder {out}: {e.strerror or e}") from None


def prepare_folder(out: Path, overwrite: bool, case: Case):
    if out.exists() and any(p.name not in (LOCK_NAME, RESERVE) for p in out.iterdir()):
        if not overwrite:
            raise CaseError(case.path.name, None,
                            f"output folder {out} is not empty; choose another --out or pass --overwrite")
        clear_outputs(out)
    make_folder(out, case.path.name)
    make_folder(out / "frames", case.path.name)
    make_folder(out / "plots", case.path.name)


def summary(model: Model, status, message, wall, advance_wall, hist, steps_run=None):
    sim = model.sim
    quantities = [c for c in hist if c not in ("time", "step")]
    peaks = {c: float(max(abs(v) for v in hist[c])) if len(hist[c]) else 0.0 for c in quantities}
    return {
        "status": status,
        "message": message,
        "title": model.case.title,
        "fingerprint": checkpoint.fingerprint(model.case),
        "particles": sim.particles,
        "bonds": sim.bonds,
        "steps": sim.step,
        "dt": model.dt,
        "end_time": sim.time,
        "wall_seconds": wall,
        "bond_updates_per_second": sim.bonds * _updates(model, steps_run) / advance_wall if advance_wall > 0 else 0.0,
        "peaks": peaks,
        "extremes": _extremes(hist, quantities),
        "bodies": {b.name: {"particles": b.particles, "bonds": b.bonds, "horizon": b.horizon,
                            "bond_constant": b.bond_constant, "critical_stretch": b.critical_stretch if b.critical_stretch != float("inf") else None,
                            "model": b.model, "critical_bond_energy": b.wc if b.wc != float("inf") else None,
                            "mass": _mass(model, b), "layers": b.layers,
                            "strength": strengths(b, model.case.materials[model.case.bodies[b.name].material])}
                   for b in model.bodies},
        "threads": getattr(model, "threads", 0),
        "interfaces": model.interfaces,
        "fragments": getattr(model, "fragment_stats", None),
        "solver": {"kind": model.case.solver.kind, "iterations": _iterations(sim, hist)}
        if model.case.relaxation else {"kind": "explicit"},
        "icepd_version": __version__,
        "icepd_build": checkpoint.build(),
    }


def stop_reason(st: dict) -> str:
    """Why time.stop ended a run, from summary.json's `stopped`."""
    return (f"stopped (time.stop) as |{st['column']}| fell to {st['value']:.4g}, below {st['below']:g} of its peak "
            f"{st['peak']:.4g}")


def stopped_early(s: dict, case: Case) -> bool:
    """Whether the run that wrote summary `s` was ended by the case's time.stop (so it is finished)."""
    return case.stop is not None and isinstance(s.get("stopped"), dict)


def _updates(model, steps_run):
    """Bond passes run in this process: its time steps, or a relaxation's iterations (each one pass)."""
    sim = model.sim
    if model.case.relaxation:
        return sim.relaxed[3]
    return sim.step if steps_run is None else steps_run


def _mass(model, b):
    """A body's mass, kg (model.body_masses, cached)."""
    if "masses" not in model.meta:
        model.meta["masses"] = body_masses(model.bodies, model.sim.volumes(), model.sim.body_ids())
    return model.meta["masses"][b.name]


def _extremes(hist, cols):
    """Per history column its signed largest and smallest values and the times they were reached, and
    `peak`, the one of larger magnitude with its sign (the `peaks` of the contract drop the sign)."""
    t = hist.get("time", [])
    out = {}
    for c in cols:
        v = np.asarray(hist[c], dtype=float)
        if not len(v):
            continue
        hi, lo = int(np.argmax(v)), int(np.argmin(v))
        k = hi if abs(v[hi]) >= abs(v[lo]) else lo
        out[c] = {"max": float(v[hi]), "max_time": float(t[hi]), "min": float(v[lo]), "min_time": float(t[lo]),
                  "peak": float(v[k]), "peak_time": float(t[k])}
    return out


def _iterations(sim, hist):
    """A relaxation's iterations in all: the sum of its history rows where they hold every load step
    (across resumes), else those of this process."""
    its = hist.get("solver.iterations", [])
    return int(sum(its)) if len(its) == sim.step + 1 else int(sim.relaxed[3])


class _Signals:
    """SIGINT and SIGTERM set a flag (checked between engine calls) instead of raising mid-write."""

    def __init__(self):
        self.caught = None
        self.old = {}

    def __enter__(self):
        if threading.current_thread() is threading.main_thread():
            for sig in (signal.SIGINT, signal.SIGTERM):
                self.old[sig] = signal.signal(sig, self._handle)
        return self

    def _handle(self, signum, frame):
        self.caught = signal.Signals(signum).name

    def __exit__(self, *exc):
        for sig, h in self.old.items():
            signal.signal(sig, h)


# A file of this size, kept in the run folder while a run writes it and given back when the disk
# fills, so that the failed summary can still be written (case-format.md exit 4).
RESERVE = ".icepd.reserve"
RESERVE_BYTES = 1 << 18


def _reserve(out: Path):
    try:
        fd = os.open(out / RESERVE, os.O_WRONLY | os.O_CREAT, 0o644)
        try:
            os.posix_fallocate(fd, 0, RESERVE_BYTES)
        finally:
            os.close(fd)
    except OSError:
        (out / RESERVE).unlink(missing_ok=True)
        raise


def _output_failure(e: OSError, out: Path) -> str:
    """The reason a run folder write failed, in one line."""
    if e.errno in (errno.ENOSPC, errno.EDQUOT):
        if any((out / "checkpoints").glob("ckpt_*.json")):
            return (f"no space left on the device of {out}; the newest checkpoint is intact: free some space (or "
                    "move the folder to a larger disk) and continue with --resume")
        return (f"no space left on the device of {out}, before any checkpoint was written: free some space and "
                "start afresh with --overwrite")
    if e.errno == errno.ENOENT:  # a file of the run vanished under it: history.csv, or the whole folder
        return f"the run folder {out} was deleted during the run (history.csv is gone)"
    return f"cannot write the run folder {out}: {e.strerror or e}"


def _resume_point(case: Case, out: Path, cols):
    """The newest checkpoint that the run folder's history.csv and frames can continue from, as
    (meta, state, history lines to keep): one whose rows and frames are all there (older ones are
    tried when history.csv was cut short or a frame is missing); refused if there is none."""
    name, path = case.path.name, out / "history.csv"
    warn = lambda m: print(m, file=sys.stderr)  # noqa: E731
    rows = None
    for meta, state in checkpoint.candidates(out / "checkpoints", checkpoint.accepted(case), name, warn):
        if rows is None:
            rows = _history_lines(name, path, cols)
            steps = [_step(line) for line in rows]
        n = meta["history_rows"]
        lost = [f for _, f in meta["frames"] if not (out / "frames" / f).is_file()]
        if n > len(rows) or lost:
            what = f"frame {lost[0]} is missing" if lost else f"history.csv holds {len(rows)} whole rows of its {n}"
            warn(f"warning: checkpoint at step {meta['step']}: {what}; trying the previous one")
            continue
        if (None in steps[:n] or any(b <= a for a, b in zip(steps[:n], steps[1:n]))
                or (n and steps[n - 1] > meta["step"])):
            raise CaseError(name, None, f"{path} holds rows out of step order; start afresh with --overwrite")
        return meta, state, rows[:n]
    if rows is None:
        raise CaseError(name, None, f"no valid checkpoint in {out / 'checkpoints'} to resume from (a run writes them "
                                    "every output.checkpoint_every, and every output.checkpoint_wall_seconds of "
                                    "wall-clock time)")
    raise CaseError(name, None, f"no checkpoint in {out / 'checkpoints'} that history.csv ({len(rows)} whole rows) "
                                "and frames/ can continue from (they were cut short); start afresh with --overwrite")


def _step(line):
    """The step column of a history line, or None if it is not a whole number."""
    x = float(line.split(",")[1])
    return int(x) if math.isfinite(x) and x == int(x) else None


def _history_lines(name, path, cols):
    """history.csv's whole data lines, refused if the file is missing or has other columns."""
    try:
        with open(path) as fh:
            header = fh.readline().strip().split(",")
    except OSError:
        raise CaseError(name, None, f"{path} is missing; a resume continues a run folder's history, start "
                                    "afresh with --overwrite") from None
    if header != cols:
        raise CaseError(name, None, f"{path} has other columns than this icepd writes (an older version?); start "
                                    "afresh with --overwrite")
    return whole_rows(path, len(cols))


def run(case: Case, out=None, threads: int = 0, progress: bool = True, overwrite: bool = False,
        resume: bool = False) -> Result:
    """Build and run a case. With `out`, write a run folder (and checkpoints), holding its lock
    (lock.py); raises SimulationFailed (after writing what was finished) if the run becomes
    unstable, KeyboardInterrupt (after a checkpoint, summary "interrupted") on SIGINT or SIGTERM,
    OutputError if the folder cannot be written. `resume` continues from the newest valid
    checkpoint in `out`."""
    t_start = time.perf_counter()
    out = Path(out) if out is not None else None
    if resume and out is None:
        raise CaseError(case.path.name, None, "--resume needs the run folder (--out) to continue")
    if out is not None:
        check_out(out, case.path.name)
    model = build(case, threads)
    if out is None:
        return _drive(model, None, None, t_start, progress)
    lock = _lock_folder(out, case, resume)
    try:
        restored = _ready_folder(model, out, overwrite, resume)
        return _drive(model, out, restored, t_start, progress)
    finally:
        (out / RESERVE).unlink(missing_ok=True)
        lock.release()


def _lock_folder(out: Path, case: Case, resume: bool) -> FolderLock:
    """The run folder `out` made (a resume needs it there already) and locked."""
    if not resume:
        make_folder(out, case.path.name)
    elif not out.is_dir():
        raise CaseError(case.path.name, "--out", f"no valid checkpoint in {out / 'checkpoints'} to resume from: "
                                                 f"{out} is not a folder")
    lock = FolderLock(out, case.path.name)
    try:
        lock.acquire()
    except OSError as e:
        raise OutputError(_output_failure(e, out)) from None
    return lock


def _ready_folder(model: Model, out: Path, overwrite: bool, resume: bool):
    """The locked run folder made ready to write, its reserve in place: the checkpoint a resume continues
    from, or (None) the folder emptied of a previous run's outputs (prepare_folder)."""
    restored = None
    try:
        if resume:
            restored = _resume_from(model, out)
        else:
            prepare_folder(out, overwrite, model.case)
        _reserve(out)
    except OSError as e:
        raise OutputError(_output_failure(e, out)) from None
    return restored


def _resume_from(model: Model, out: Path):
    """The checkpoint to resume from (_resume_point), refused if time.end comes before it."""
    case = model.case
    restored = _resume_point(case, out, columns(model))
    if case.relaxation and float(restored[1]["dt"]) != model.dt:
        raise CaseError(case.path.name, "time.end",
                        f"a relaxation's load step is time.end / solver.load_steps; the checkpoint's is "
                        f"{float(restored[1]['dt']):.6g} s and this case's {model.dt:.6g} s: start afresh with --overwrite")
    if restored[0]["step"] > model.steps:
        raise CaseError(case.path.name, "time.end",
                        f"{case.end:g} s ends before the checkpoint it would resume from (step "
                        f"{restored[0]['step']}, t = {restored[0]['step'] * model.dt:.6g} s); give a "
                        "later end, or start afresh with --overwrite")
    return restored


def _drive(model: Model, out, restored, t_start, progress) -> Result:
    """Advance the built model to its end, writing the run folder `out` (None: nothing) from the
    checkpoint `restored` (None: from the start)."""
    sim = model.sim
    r = _Run(model, out, restored, t_start)
    bar = Progress(model.steps, model.steps * model.dt, enabled=progress, start=r.start_step)
    with _Signals() as sig:
        try:
            r.begin()
            r.advance(bar, sig)
            bar.update(sim.step, sim.time, force=True)
            r.status, r.message = "completed", f"{sim.step} steps to t = {sim.time:.6g} s"
            if r.stopped:
                r.message += ": " + stop_reason(r.stopped)
        except KeyboardInterrupt:
            if r.status == "running":
                r.status, r.message = "interrupted", f"interrupted at step {sim.step} (t = {sim.time:.6g} s)"
            raise
        except OSError as e:
            if out is None:
                raise
            r.status, r.message, r.output_failed = "failed", _output_failure(e, out), True
            raise OutputError(r.message) from None
        finally:
            bar.close()
            r.close()
    return Result(r.hist.arrays(), r.summarize(), model, out)


def _open_outputs(model: Model, out, restored):
    """(frames, history, line load) writers of the run folder `out` (None: history and line load kept in
    memory, no frames); from the checkpoint `restored`, whose state the engine takes first, they continue
    the files it counted. OutputError if the folder cannot be written."""
    case, sim = model.case, model.sim
    cols = columns(model)
    try:
        frames = FrameWriter(out / "frames", case.fields, model.surfaces) if out else None
        if restored:
            meta, state, old_rows = restored
            sim.set_state(state)
            hist = HistoryWriter(out / "history.csv", cols, keep=old_rows)
            frames.restore(meta["frames"])
        else:
            hist = HistoryWriter(out / "history.csv" if out else None, cols)
        lines = None
        if case.line_load:
            lines = LineLoadWriter(out / "line_load.csv" if out else None, model, case.line_load,
                                   append=bool(restored))
            if restored:
                lines.restore(out / "line_load.csv", meta["history_rows"], case.path.name)
        elif restored:
            (out / "line_load.csv").unlink(missing_ok=True)  # the case no longer asks for it
    except OSError as e:
        raise OutputError(_output_failure(e, out)) from None
    return frames, hist, lines


class _Run:
    """A run in progress (for _drive): the built model, the writers of its run folder `out` (None: nothing
    written), what falls due when, and the outcome so far (status and message, as summary.json says them)."""

    def __init__(self, model: Model, out, restored, t_start):
        case, sim = model.case, model.sim
        self.model, self.case, self.sim, self.out, self.restored = model, case, sim, out, restored
        self.t_start = t_start
        self.fp = checkpoint.fingerprint(case)
        self.h_stride = _stride(case.history_every, model.dt, model.steps, _rows(case, model))
        self.f_stride = _stride(case.frame_every, model.dt, model.steps, 0)
        self.c_stride = (_stride(case.checkpoint_every, model.dt, model.steps, 0) if case.checkpoint_every
                         else model.steps + 1)
        self.status, self.message, self.output_failed = "running", "", False
        self.frames, self.hist, self.lines = _open_outputs(model, out, restored)
        self.start_step = sim.step
        self.advance_wall = 0.0  # s spent in the engine this segment
        self.last_ckpt_wall = time.perf_counter()
        # wall time of the earlier segments of a resumed run (at its checkpoint), so summaries count it all
        self.wall_before = float(restored[0].get("wall_seconds") or 0.0) if restored else 0.0
        # (step, t) of the extra top-view pictures still ahead (plots.snapshot), in step order
        pics = sorted({(min(model.steps, round(t / model.dt)), t) for t in case.pictures_at})
        self.pics = [p for p in pics if p[0] > sim.step or (p[0] == 0 and not restored)]
        self.stop_peak, self.stopped = None, None  # time.stop: the column's peak so far; why the run stopped

    def summarize(self):
        s = summary(self.model, self.status, self.message, self.wall_before + time.perf_counter() - self.t_start,
                    self.advance_wall, self.hist.arrays(), self.sim.step - self.start_step)
        if self.stopped:
            s["stopped"] = self.stopped
        return s

    def write_summary(self):
        if self.out:
            write_json(self.out / "summary.json", self.summarize())

    def write_checkpoint(self):
        checkpoint.write(self.out / "checkpoints", self.sim, self.fp, len(self.hist.rows), self.frames.entries,
                         self.wall_before + time.perf_counter() - self.t_start)
        self.last_ckpt_wall = time.perf_counter()

    def add_row(self):
        self.hist.add(row(self.model, self.hist.rows[-1][0] if self.hist.rows else None))
        if self.lines:
            self.lines.add(self.sim)

    def draw_pictures(self, step):
        while self.pics and self.pics[0][0] == step:  # due ones go, drawn where there is a folder
            t = self.pics.pop(0)[1]
            if self.out:
                snapshot(self.out / "plots", self.model, t)

    def begin(self):
        """case.toml and the "running" summary; then, from the start, row 0, frame 0 and the pictures at 0."""
        if self.out:
            write_text(self.out / "case.toml", tomli_w.dumps(resolved_case(self.model, self.out)))
            self.write_summary()
        if not self.restored:
            self.sim.advance(0)  # the forces (and reactions) of the initial state, for row 0 and frame 0
            self.add_row()
            if self.frames and self.case.frame_every is not None:
                self.frames.write(self.sim)
        self.draw_pictures(0)

    def advance(self, bar, sig):
        """To the end, in engine calls that stop where a row, frame, checkpoint or picture falls due (written
        then); SimulationFailed if the run becomes unstable, KeyboardInterrupt after a signal."""
        model, sim = self.model, self.sim
        chunk = 1
        while sim.step < model.steps:
            s = sim.step
            nxt = min(model.steps, (s // self.h_stride + 1) * self.h_stride, (s // self.f_stride + 1) * self.f_stride,
                      (s // self.c_stride + 1) * self.c_stride, s + chunk, *[p[0] for p in self.pics[:1]])
            t0 = time.perf_counter()
            try:
                sim.advance(nxt - s)
            except _core.InstabilityError as e:
                self.advance_wall += time.perf_counter() - t0
                self.status, self.message = "failed", str(e.args[0])
                raise SimulationFailed(self.message) from None
            dtw = time.perf_counter() - t0
            self.advance_wall += dtw
            # aim at about 0.25 s of work per call so the progress bar and signals stay live
            chunk = max(1, min(10**6, int((nxt - s) * 0.25 / max(dtw, 1e-6))))
            if not self.hist.present():
                raise FileNotFoundError(errno.ENOENT, "history.csv is gone")
            rows = len(self.hist.rows)
            self.write_due(sim.step)
            bar.update(sim.step, sim.time, note=self.note())
            if sig.caught:
                self.interrupt(sig.caught)
            if len(self.hist.rows) > rows and self.stop_due():
                return  # _finish writes the state it stopped in as the last frame

    def stop_due(self):
        """Whether time.stop ends the run at the history row just written (its peak counts the rows of
        the earlier segments of a resumed run); sets `stopped` when it does."""
        st = self.case.stop
        if st is None:
            return False
        k = self.hist.cols.index(st.column)
        if self.stop_peak is None:
            self.stop_peak = max((abs(r[k]) for r in self.hist.rows[:-1]), default=0.0)
        t, value = self.hist.rows[-1][0], abs(self.hist.rows[-1][k])
        self.stop_peak = max(self.stop_peak, value)
        if t < st.after or not value < st.below * self.stop_peak:
            return False
        self.stopped = {"column": st.column, "time": t, "step": self.sim.step, "value": value, "peak": self.stop_peak,
                        "below": st.below}
        return True

    def note(self):
        """What the progress line adds for a relaxation: the last load step's iterations and residual."""
        if not self.case.relaxation:
            return ""
        it, rounds, res, _ = self.sim.relaxed
        again = f", {rounds} re-equilibrations" if rounds else ""
        return f"  last load step: {it} iterations{again}, residual {res:.1e}"

    def write_due(self, step):
        """The history row, frame, pictures and checkpoint that fall due at `step`."""
        model, out = self.model, self.out
        if step % self.h_stride == 0 or step == model.steps:
            self.add_row()
        if self.frames and (step % self.f_stride == 0 or step == model.steps):
            self.frames.write(self.sim)
        self.draw_pictures(step)
        if out and step < model.steps and (
                step % self.c_stride == 0 or time.perf_counter() - self.last_ckpt_wall > self.case.checkpoint_wall):
            self.write_checkpoint()

    def interrupt(self, caught):
        """Stop on the signal `caught`, after a checkpoint."""
        sim = self.sim
        if self.out:
            self.write_checkpoint()
        self.status = "interrupted"
        self.message = (f"{caught} at step {sim.step} (t = {sim.time:.6g} s); checkpoint written, "
                        "continue with --resume" if self.out else f"{caught} at step {sim.step}")
        raise KeyboardInterrupt

    def close(self):
        """Close the writers; once the run has an outcome, write its last frame, plots and final summary
        (_finish). OutputError if the run folder was lost or could not be written."""
        out = self.out
        self.hist.close()
        if self.lines:
            self.lines.close()
        if not (out and self.status != "running"):
            return
        if not self.output_failed:
            self.message, lost = _finish(self.model, out, self.status, self.message, self.hist, self.lines,
                                         self.frames)
            if lost and self.status == "completed":
                self.status, self.message, self.output_failed = "failed", lost, True
            elif lost:  # the run's own outcome (unstable, interrupted) stays the news
                self.message += f" ({lost})"
        (out / RESERVE).unlink(missing_ok=True)  # room for the summary on a full disk
        try:
            self.write_summary()
        except OSError as e:  # the folder is gone, or full even so
            if not self.output_failed:
                why = _output_failure(e, out)
                self.message = why if self.status == "completed" else f"{self.message}; {why}"
                self.output_failed = True
        if self.output_failed:
            raise OutputError(self.message)


def _finish(model, out, status, message, hist, lines, frames):
    """The last frame (of a run that did not complete), plots and fragments. Returns the message (with
    any of them that failed said in it) and why the run folder was lost or could not be written
    meanwhile (None if it was not)."""
    case, sim = model.case, model.sim
    gone = FileNotFoundError(errno.ENOENT, "history.csv")

    def attempt(what, write):
        nonlocal message
        try:
            write()
        except OSError:
            raise
        except Exception as e:  # pictures must never hide the run's own outcome
            message += f" ({what} failed: {e})"

    def plots():
        write_all(out / "plots", hist.arrays(), sim, case.title, model)
        if lines:
            line_load_plot(np.array(lines.times), lines.centres, np.array(lines.profiles),
                           out / "plots" / "line_load.png", case.title, lines.label(), lines.held(model))
        if case.fragments:
            model.fragment_stats = fragments.write(out, model, case.title)

    if not hist.present():
        return message, _output_failure(gone, out)
    try:
        if not frames.entries or frames.entries[-1][0] != sim.time:
            # the state it stopped in (unstable, interrupted, or ended by time.stop), to look at (a
            # resume continues from the checkpoint and removes this frame again)
            attempt("last frame", lambda: frames.write(sim))
        attempt("plots", plots)
    except OSError as e:
        return message, _output_failure(e, out)
    if not hist.present():  # deleted while the plots were drawn (which made the folders again)
        return message, _output_failure(gone, out)
    return message, None


def ensure_run(case: Case, out, threads: int = 0, progress: bool = True) -> dict:
    """A finished run of `case` in `out`: reuse it if the folder holds one of the same case (by
    fingerprint and end time) made by this build of icepd, resume it from its newest checkpoint if it
    was cut off (by this build), or start it. Returns the summary. For validations whose runs take
    long: finished work is never redone, and work of another build is never taken for this one's."""
    import json

    out = Path(out)
    path = out / "summary.json"
    try:
        s = json.loads(path.read_text()) if path.exists() else None
    except (OSError, ValueError):
        s = None  # unreadable: the run is redone or resumed
    if isinstance(s, dict):
        # a run ends at the first whole step at or past time.end
        hist = out / "history.csv"
        header = hist.open().readline().strip().split(",") if hist.exists() else []
        # the same case, to the same end, written with the columns this icepd writes for it
        if (s.get("status") == "completed" and s.get("fingerprint") in checkpoint.accepted(case)
                and s.get("icepd_build") == checkpoint.build()
                and (case.end - 1e-9 * case.end <= s.get("end_time", 0.0) < case.end + s.get("dt", 0.0)
                     or stopped_early(s, case))
                and header == columns(case)):
            return s
    ck = out / "checkpoints"
    metas = sorted(ck.glob("ckpt_*.json")) if ck.is_dir() else []
    try:
        resume = bool(metas) and json.loads(metas[-1].read_text()).get("icepd_build") == checkpoint.build()
    except (OSError, ValueError):
        resume = False  # unreadable: start afresh
    try:
        run(case, out, threads=threads, progress=progress, overwrite=not resume, resume=resume)
    except CaseError:
        if not resume:
            raise
        run(case, out, threads=threads, progress=progress, overwrite=True)  # a checkpoint of another case
    return json.loads(path.read_text())
