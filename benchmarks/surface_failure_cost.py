#!/usr/bin/env python3
"""Usage: python3 benchmarks/surface_failure_cost.py REPEATS (docs/performance.md "flexural_failure").

Side by side: the 2-layer bow case for its first 6 s (the stem cutting in, bonds breaking) with
flexural_failure outer_layer and surface, alternating, 1 thread: wall seconds of stepping."""
import statistics
import sys
import time

from icepd.validation.level_ice import strength_case
from icepd.model import build
res = {"outer_layer": [], "surface": []}
for rep in range(int(sys.argv[1])):
    for rule in ("outer_layer", "surface"):
        case = strength_case(2, rule)
        m = build(case, 1); sim = m.sim
        steps = int(6.0 / sim.dt)
        sim.advance(int(2.0 / sim.dt))  # to 2 s: the stem in the ice
        t = time.perf_counter(); sim.advance(steps - int(2.0 / sim.dt)); w = time.perf_counter() - t
        res[rule].append(w)
        print(rule, f"{w:.2f} s for {steps - int(2.0 / sim.dt)} steps, broken {sim.damage().mean():.4f}", flush=True)
for k, v in res.items():
    print(k, "median", f"{statistics.median(v):.2f}", [f"{x:.2f}" for x in v])
print("surface / outer_layer", statistics.median(res["surface"]) / statistics.median(res["outer_layer"]))
