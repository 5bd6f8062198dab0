"""`icepd check`: sizes, masses, strengths, memory estimate, time step, set-up warnings, and a run-time
estimate from a short timed probe of the model itself."""
from __future__ import annotations

import os
import tempfile
import time
from pathlib import Path


from . import checks
from .model import SHORT_RANGE_BYTES_PER_PARTICLE, STRUCTURE_BYTES_PER_PARTICLE, body_masses, survey
from .strength import strengths

# The probe builds the case's model and times its first steps for about this long (plus the build):
# the estimate is then that model's own cost per step, contact and all (docs/performance.md
# "Run-time estimate of `icepd check`"). Models larger than PROBE_MAX_PARTICLES are not built:
# their estimate is the bond rate of a small block.
PROBE_SECONDS = 2.0
PROBE_MAX_PARTICLES = 2_000_000
PROBE_MAX_STEPS = 2000

# Beyond the model's own arrays, the peak holds the input copies made while the model is built,
# the per-frame output arrays and the plots' buffers: about 290 B per particle plus 18 MiB, fitted to
# the block runs of benchmarks/memory.py (docs/performance.md "Memory estimate").
TRANSIENT_BYTES_PER_PARTICLE = 290
OUTPUT_BYTES = 18 * 2**20
# Contact lists per particle (the engine's, model/points.rs): the skin's reference positions (24 B) for
# structure candidates, and for short-range pairs another 24 B with the skin's cell, order and cell
# place (12 B), the alive-bit snapshot (~16 B), row and side-list ends (8 B; intact ice lists no
# pairs), the list search's work arrays kept between builds (cell and order 8 B, position and reach
# 32 B, bond counts 12 B), and per-cell arrays and slack (~8 B): 118 B measured on the intact impact
# cylinder.


def rss_bytes():
    """Current resident set size of this process."""
    try:
        with open("/proc/self/statm") as fh:
            return int(fh.read().split()[1]) * os.sysconf("SC_PAGE_SIZE")
    except OSError:
        return 0


def calibrate_rate(threads=0, n=24, steps=8):
    """Bond-updates/s of the PMB step on a small block, measured now."""
    from .bench import block

    sim = block(n, threads)
    sim.advance(1)
    t0 = time.perf_counter()
    sim.advance(steps)
    return sim.bonds * steps / (time.perf_counter() - t0)


def _outputs(case, dt, steps):
    """How many history rows, frames and checkpoints a run writes (run/driver.py `_Run.write_due`): row 0,
    one per stride and the last; frame 0 (with `frame_every`), one per stride and the last (without
    it, the last only); a checkpoint per stride before the end (those every `checkpoint_wall_seconds`
    are added from the run time, `run_seconds`)."""
    from types import SimpleNamespace

    from .run.driver import _rows, _stride

    def strided(stride):  # step 0, the multiples of stride, and the last step
        return 1 + steps // stride + (1 if steps % stride else 0)

    h = _stride(case.history_every, dt, steps, _rows(case, SimpleNamespace(steps=steps)))
    frames = strided(_stride(case.frame_every, dt, steps, 0)) if case.frame_every is not None else 1
    ckpt = (steps - 1) // _stride(case.checkpoint_every, dt, steps, 0) if case.checkpoint_every and steps else 0
    return {"rows": strided(h), "frames": frames, "checkpoints": ckpt, "checkpoint_wall": case.checkpoint_wall}


def probe(case, threads, steps, seconds=PROBE_SECONDS):
    """Build the case's model and time it: the build, the first step (contact lists and the rest of
    the one-off set-up), the steps after it for about `seconds`, one history row, one frame and one
    checkpoint (written to a scratch folder) and the end-of-run plots. Returns those seconds, or None
    with the reason where the model cannot be probed."""
    from .run import checkpoint
    from .outputs import history
    from .outputs.frames import FrameWriter
    from .model import build
    from .outputs.plots import write_all

    t0 = time.perf_counter()
    model = build(case, threads)
    out = {"build_seconds": time.perf_counter() - t0}
    sim = model.sim
    try:
        t0 = time.perf_counter()
        sim.advance(1)
        out["first_step_seconds"] = time.perf_counter() - t0
        # chunks of 1, 2, 4, ... steps until `seconds` have passed; the pace is the last chunk's (at
        # least half the steps timed, and the furthest from the start's cold caches)
        done, spent, n, last = 0, 0.0, 1, None
        while spent < seconds and sim.step < min(steps, PROBE_MAX_STEPS):
            n = min(n, min(steps, PROBE_MAX_STEPS) - sim.step)
            t0 = time.perf_counter()
            sim.advance(n)
            dt_chunk = time.perf_counter() - t0
            spent += dt_chunk
            done += n
            last = (n, dt_chunk)
            n *= 2
    except Exception as e:  # an instability in the first steps: the run would say so itself
        return None, f"the probe's first steps failed ({str(e).splitlines()[0][:120]})"
    out["steps_timed"] = done
    out["step_seconds"] = last[1] / last[0] if last else out["first_step_seconds"]
    with tempfile.TemporaryDirectory(prefix="icepd-check-") as tmp:
        # the first row, frame and checkpoint of a process pay one-off costs (imports, first use):
        # each is timed twice, the first counted once and the second for all the others
        def twice(write):
            times = []
            for _ in range(2):
                t0 = time.perf_counter()
                write()
                times.append(time.perf_counter() - t0)
            return times

        cols = history.columns(model)
        hist = history.HistoryWriter(None, cols)
        out["row_seconds"], out["next_row_seconds"] = twice(lambda: hist.add(history.row(model, 0.0)))
        frames = FrameWriter(Path(tmp) / "frames", case.fields, model.surfaces)
        out["frame_seconds"], out["next_frame_seconds"] = twice(lambda: frames.write(sim))
        out["checkpoint_seconds"], out["next_checkpoint_seconds"] = twice(
            lambda: checkpoint.write(Path(tmp) / "checkpoints", sim, "probe", 1, []))
        t0 = time.perf_counter()
        write_all(Path(tmp) / "plots", hist.arrays(), sim, case.title, model)
        out["plots_seconds"] = time.perf_counter() - t0
    return out, None


def run_seconds(p, steps, outputs):
    """The run's wall time from a probe: build, first step, the rest of the steps, and the outputs,
    with a checkpoint every `checkpoint_wall` seconds of it besides those the strides ask for."""
    def writes(n, what):  # the first of them at its own cost, the others at the second's
        return p[what + "_seconds"] + (n - 1) * p["next_" + what + "_seconds"] if n else 0.0

    t = (p["build_seconds"] + p["first_step_seconds"] + max(steps - 1, 0) * p["step_seconds"]
         + writes(outputs["rows"], "row") + writes(outputs["frames"], "frame") + p["plots_seconds"])
    return t + writes(outputs["checkpoints"] + int(t // outputs["checkpoint_wall"]), "checkpoint")


def check_report(case, threads=0, probe_model=True, wall_limit=checks.WALL_LIMIT):
    from .run import driver  # noqa: F401  (the run's own imports, so that the baseline matches a run's)

    base = rss_bytes()
    sv = survey(case, threads)
    infos, stable, dt, steps, nbytes, interfaces = sv.bodies, sv.stable_dt, sv.dt, sv.steps, sv.bytes, sv.interfaces
    particles = sum(i.particles for i in infos)
    bonds = sum(i.bonds for i in infos)
    rate = calibrate_rate(threads)
    pts, vols, ids = sv.points, sv.volumes, sv.body_ids
    water = sv.water
    if case.structures:
        nbytes += STRUCTURE_BYTES_PER_PARTICLE * particles
    if case.contact.short_range:
        nbytes += SHORT_RANGE_BYTES_PER_PARTICLE * particles
    outputs = _outputs(case, dt, steps)
    estimate, why = None, "the iterations per load step are known only as a relaxation runs"
    if not case.relaxation:
        why = (f"{particles:,} particles are more than the probe builds ({PROBE_MAX_PARTICLES:,}): from the bond rate "
               "of a small block" if particles > PROBE_MAX_PARTICLES else "no probe asked (--no-probe): from the bond "
               "rate of a small block")
        if probe_model and particles <= PROBE_MAX_PARTICLES:
            p, why = probe(case, threads, steps)
            if p:
                estimate = {**p, "outputs": outputs, "run_seconds": run_seconds(p, steps, outputs)}
    seconds = (estimate["run_seconds"] if estimate else bonds * steps / rate) if not case.relaxation else None
    masses = body_masses(infos, vols, ids)
    ext = checks.extents(case, infos, pts, ids)
    return {
        "particles": particles,
        "bonds": bonds,
        "memory_bytes": int(base + nbytes + TRANSIENT_BYTES_PER_PARTICLE * particles + OUTPUT_BYTES),
        "model_bytes": int(nbytes),
        "stable_dt": stable,
        "dt": dt,
        "steps": steps,
        "rate_estimate": rate,
        # a relaxation's iterations per load step are not known before it runs: the time of one
        "run_seconds_estimate": seconds,
        "estimate": estimate,
        "estimate_basis": "probe" if estimate else why,
        "iteration_seconds_estimate": bonds / rate,
        "threads_used": threads or os.cpu_count(),
        "bodies": {i.name: {"particles": i.particles, "bonds": i.bonds, "horizon": i.horizon,
                            "bond_constant": i.bond_constant,
                            "critical_stretch": i.critical_stretch if i.critical_stretch != float("inf") else None,
                            "critical_bond_energy": i.wc if i.wc != float("inf") else None,
                            "layers": i.layers, "plate_moduli": i.plate, "mass": masses[i.name],
                            "slender": checks.slender(ext[i.name]),
                            "held_at_particles": checks.clamps_at_particles(case, i.name),
                            "strength": strengths(i, case.materials[case.bodies[i.name].material])}
                   for i in infos},
        "warnings": [{"key": k, "message": m} for k, m in
                     checks.all_warnings(case, infos, pts, ids, case.end, seconds, wall_limit)],
        "interfaces": interfaces,
        "gravity": list(case.gravity),
        "stop": vars(case.stop) if case.stop else None,
        "water": water,
    }
