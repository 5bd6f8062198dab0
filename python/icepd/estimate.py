"""`icepd check`: sizes, memory estimate, time step and a run-time estimate, without building bonds."""
from __future__ import annotations

import os
import time

from . import afloat
from .model import SHORT_RANGE_BYTES_PER_PARTICLE, STRUCTURE_BYTES_PER_PARTICLE, body_points, survey

# Beyond the model's own arrays, the peak holds the input copies made while the model is built,
# the per-frame output arrays and the plots' buffers: about 290 B per particle plus 18 MiB, fitted to
# the block runs of benchmarks/memory.py (docs/performance.md "Memory estimate").
TRANSIENT_BYTES_PER_PARTICLE = 290
OUTPUT_BYTES = 18 * 2**20
# Contact lists per particle (model.py's constants): the skin's reference positions (24 B) for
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


def check_report(case, threads=0):
    from . import run  # noqa: F401  (the run's own imports, so that the baseline matches a run's)

    base = rss_bytes()
    survey.interfaces = {}
    infos, stable, dt, steps, nbytes = survey(case, threads)
    interfaces = dict(survey.interfaces)
    particles = sum(i.particles for i in infos)
    bonds = sum(i.bonds for i in infos)
    rate = calibrate_rate(threads)
    water = afloat.rest(case, infos, *body_points(case, infos)) if case.water else {}
    if case.structures:
        nbytes += STRUCTURE_BYTES_PER_PARTICLE * particles
    if case.contact.short_range:
        nbytes += SHORT_RANGE_BYTES_PER_PARTICLE * particles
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
        "run_seconds_estimate": bonds * steps / rate if not case.relaxation else None,
        "iteration_seconds_estimate": bonds / rate,
        "threads_used": threads or os.cpu_count(),
        "bodies": {i.name: {"particles": i.particles, "bonds": i.bonds, "horizon": i.horizon,
                            "bond_constant": i.bond_constant,
                            "critical_stretch": i.critical_stretch if i.critical_stretch != float("inf") else None,
                            "critical_bond_energy": i.wc if i.wc != float("inf") else None,
                            "layers": i.layers, "plate_moduli": i.plate}
                   for i in infos},
        "interfaces": interfaces,
        "gravity": list(case.gravity),
        "water": water,
    }
