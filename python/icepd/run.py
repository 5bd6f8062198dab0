"""The driver: advance the engine in chunks, record history and frames, write the run folder.

Run folder writes (case-format.md "Run folder"): summary.json says "running" until the end, history
rows are flushed as they come, frames and the frame index are renamed into place, plots and the
final summary come last. Nothing is created before the case has been validated and built.
"""
from __future__ import annotations

import math
import shutil
import time
from dataclasses import dataclass
from pathlib import Path

import tomli_w

from . import _core, __version__
from .atomic import write_json, write_text
from .case import Case
from .errors import CaseError, SimulationFailed
from .frames import FrameWriter
from .history import HistoryWriter, columns, row
from .model import Model, build
from .plots import write_all
from .progress import Progress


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


def resolved_case(model: Model) -> dict:
    raw = {k: v for k, v in model.case.raw.items()}
    raw["time"] = dict(raw["time"], dt=model.dt, safety=model.case.safety, end=model.case.end)
    out = dict(raw.get("output", {}))
    out["history_every"] = _stride(model.case.history_every, model.dt, model.steps, 200) * model.dt
    out["fields"] = model.case.fields
    raw["output"] = out
    return raw


def prepare_folder(out: Path, overwrite: bool, case: Case):
    if out.exists() and any(out.iterdir()):
        if not overwrite:
            raise CaseError(case.path.name, None,
                            f"output folder {out} is not empty; choose another --out or pass --overwrite")
        for p in ("history.csv", "summary.json", "case.toml", "frames", "plots"):
            q = out / p
            if q.is_dir():
                shutil.rmtree(q)
            elif q.exists():
                q.unlink()
    (out / "frames").mkdir(parents=True, exist_ok=True)
    (out / "plots").mkdir(parents=True, exist_ok=True)


def summary(model: Model, status, message, wall, advance_wall, hist):
    sim = model.sim
    peaks = {c: float(max(abs(v) for v in hist[c])) if len(hist[c]) else 0.0 for c in hist}
    return {
        "status": status,
        "message": message,
        "title": model.case.title,
        "particles": sim.particles,
        "bonds": sim.bonds,
        "steps": sim.step,
        "dt": model.dt,
        "end_time": sim.time,
        "wall_seconds": wall,
        "bond_updates_per_second": sim.bonds * sim.step / advance_wall if advance_wall > 0 else 0.0,
        "peaks": peaks,
        "bodies": {b.name: {"particles": b.particles, "bonds": b.bonds, "horizon": b.horizon,
                            "bond_constant": b.bond_constant, "critical_stretch": b.critical_stretch}
                   for b in model.bodies},
        "threads": getattr(model, "threads", 0),
        "icepd_version": __version__,
    }


def run(case: Case, out=None, threads: int = 0, progress: bool = True, overwrite: bool = False) -> Result:
    """Build and run a case. With `out`, write a run folder; raises SimulationFailed (after writing
    what was finished) if the run becomes unstable, KeyboardInterrupt after marking it interrupted."""
    t_start = time.perf_counter()
    model = build(case, threads)
    model.threads = threads
    sim = model.sim
    out = Path(out) if out is not None else None
    if out is not None:
        prepare_folder(out, overwrite, case)
    cols = columns(model)
    hist = HistoryWriter(out / "history.csv" if out else None, cols)
    frames = FrameWriter(out / "frames", case.fields) if out else None
    h_stride = _stride(case.history_every, model.dt, model.steps, 200)
    f_stride = _stride(case.frame_every, model.dt, model.steps, 0)
    advance_wall = 0.0
    status, message = "running", ""

    def write_summary():
        if out:
            write_json(out / "summary.json", summary(model, status, message, time.perf_counter() - t_start,
                                                     advance_wall, hist.arrays()))

    if out:
        write_text(out / "case.toml", tomli_w.dumps(resolved_case(model)))
        write_summary()
    bar = Progress(model.steps, model.steps * model.dt, enabled=progress)
    hist.add(row(model))
    if frames and case.frame_every is not None:
        frames.write(sim)
    chunk = 1
    try:
        while sim.step < model.steps:
            s = sim.step
            nxt = min(model.steps, (s // h_stride + 1) * h_stride, (s // f_stride + 1) * f_stride, s + chunk)
            t0 = time.perf_counter()
            try:
                sim.advance(nxt - s)
            except _core.InstabilityError as e:
                advance_wall += time.perf_counter() - t0
                status, message = "failed", str(e.args[0])
                raise SimulationFailed(message) from None
            dtw = time.perf_counter() - t0
            advance_wall += dtw
            # aim at about 0.25 s of work per call so the progress bar stays live
            chunk = max(1, min(10**6, int((nxt - s) * 0.25 / max(dtw, 1e-6))))
            step = sim.step
            if step % h_stride == 0 or step == model.steps:
                hist.add(row(model))
            if frames and (step % f_stride == 0 or step == model.steps):
                frames.write(sim)
            bar.update(step, sim.time)
        bar.update(sim.step, sim.time, force=True)
        status, message = "completed", f"{sim.step} steps to t = {sim.time:.6g} s"
    except KeyboardInterrupt:
        status, message = "interrupted", f"interrupted by the user at step {sim.step} (t = {sim.time:.6g} s)"
        raise
    finally:
        bar.close()
        hist.close()
        if out and status != "running":
            try:
                write_all(out / "plots", hist.arrays(), sim, case.title)
            except Exception as e:  # plots must never hide the run's own outcome
                message += f" (plots failed: {e})"
            write_summary()
    return Result(hist.arrays(), summary(model, status, message, time.perf_counter() - t_start, advance_wall,
                                         hist.arrays()), model, out)
