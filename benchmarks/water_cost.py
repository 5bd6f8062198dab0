"""What water costs (docs/performance.md "Water"): a floating 3-layer ice sheet (thin = true) run
dry, with [gravity] alone, and with [gravity] and [water] (buoyancy, drag, added mass), the three
alternating for `--rounds` rounds over `--steps` steps each; medians of the step time.

    python3 benchmarks/water_cost.py --rounds 5 --steps 400 [--threads 2] [--json out.json]
"""
from __future__ import annotations

import statistics
import time

from alternating import arguments, emit

from icepd.bench import machine
from icepd.case import from_dict
from icepd.model import build

VARIANTS = ("dry", "gravity", "water")


def sheet(variant, n=120, h=1.0):
    sp = h / 3
    raw = {"title": "sheet", "time": {"end": 1.0},
           "materials": {"ice": {"model": "pmb", "density": 900.0, "youngs_modulus": 5.0e9, "critical_stretch": 1e-3}},
           "bodies": {"s": {"material": "ice", "spacing": sp, "horizon": 3.015, "thin": True,
                            "shape": {"box": {"min": [0, 0, -0.878 * h], "max": [n * sp, n * sp, 0.122 * h]}}}}}
    if variant != "dry":
        raw["gravity"] = {"acceleration": [0.0, 0.0, -9.81]}
    if variant == "water":
        raw["water"] = {"current": [0.2, 0.0, 0.0]}
    return from_dict(raw)


def main():
    a = arguments(__doc__, rounds=5, steps=(int, 400))
    models = {v: build(sheet(v), a.threads) for v in VARIANTS}
    times = {v: [] for v in VARIANTS}
    for m in models.values():
        m.sim.advance(2)
    for _ in range(a.rounds):
        for v, m in models.items():
            t0 = time.perf_counter()
            m.sim.advance(a.steps)
            times[v].append((time.perf_counter() - t0) / a.steps)
    out = {"machine": machine(), "threads": a.threads, "steps": a.steps, "rounds": a.rounds,
           "particles": models["dry"].sim.particles, "bonds": models["dry"].sim.bonds,
           "median_step_seconds": {v: statistics.median(t) for v, t in times.items()}, "step_seconds": times}
    out["water_over_dry"] = out["median_step_seconds"]["water"] / out["median_step_seconds"]["dry"]
    emit(out, a.json)


if __name__ == "__main__":
    main()
