"""Where dynamic relaxation spends its iterations (docs/performance.md "Dynamic relaxation"): the
three-point bending of `icepd validate three_point_bending_relaxed` advanced one load step at a time,
printing per step its iterations (all rounds), re-equilibrations, residual and the indenter force,
then the total, the peak force and the wall time. Iteration counts are the same on any thread count.

    python3 benchmarks/relaxation_trace.py [--quick] [--tolerance 1e-3] [--threads 2]
"""
from __future__ import annotations

import argparse
import time

from icepd.case import from_dict
from icepd.model import build
from icepd.validation.structures import EXAMPLES, relaxed_bending_case


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--quick", action="store_true", help="the quick case (Δx = 10 mm, 150 load steps)")
    ap.add_argument("--tolerance", type=float, help="the solver's residual tolerance (the case's 1e-3)")
    ap.add_argument("--threads", type=int, default=0)
    a = ap.parse_args()
    raw = relaxed_bending_case(a.quick)
    if a.tolerance is not None:
        raw["solver"]["tolerance"] = a.tolerance
    model = build(from_dict(raw, EXAMPLES / "three_point_bending_static.toml"), a.threads)
    sim, done, peak = model.sim, 0, 0.0
    t0 = time.perf_counter()
    print("step iterations rounds residual force_N")
    while sim.step < model.steps:
        sim.advance(1)
        _, rounds, residual, total = sim.relaxed
        force = abs(sim.structure_resultants()[0][2])
        peak = max(peak, force)
        print(sim.step, total - done, rounds, f"{residual:.3e}", f"{force:.1f}", flush=True)
        done = total
    print(f"total {done} iterations, peak {peak:.1f} N, {time.perf_counter() - t0:.1f} s")


if __name__ == "__main__":
    main()
