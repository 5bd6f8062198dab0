"""The bending pairs' cost per step (docs/performance.md "Thin bodies", docs/theory.md §6c): a thin
body one or two layers thick stepped with `thin = true` (bond kernel + pairs) and without (bond
kernel only; `critical_stretch` standing in for `flexural_strength`), each build given as a folder
that holds its `icepd` package (PYTHONPATH), alternating builds and variants for `--rounds` rounds;
medians of milliseconds per step over `--steps` steps after a few warm-up steps. The pairs' own
cost is the difference of the two variants.

    python3 benchmarks/pairs_ab.py --build old=/tmp/old --build new=python --rounds 5 --threads 1

Cases: `sheet2`, the 2-layer floating sheet of `icepd validate icebreaker_water` (h = 2 m, 250 x 68 m,
at rest, water and gravity on); `plate1`, the one-layer simply supported plate of benchmarks/sheet_cost.py.
"""
from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys

CHILD = r'''
import copy, json, sys, time
from icepd.case import from_dict
from icepd.model import build
case_name, thin, steps, threads = sys.argv[1], sys.argv[2] == "1", int(sys.argv[3]), int(sys.argv[4])
if case_name == "sheet2":
    from icepd.validation.level_ice import level_ice_case
    case, body, mat = level_ice_case(2.0, 2.572, end=1.0, layers=2, length=250.0), "sheet", "ice"
else:
    from icepd.validation.thin import ss_plate_case
    case, body, mat = ss_plate_case(1, "thin", 0.96), "b", None
raw = copy.deepcopy(case.raw)
if not thin:
    raw["bodies"][body]["thin"] = False
    for m in raw["materials"].values():
        if "flexural_strength" in m:
            m["critical_stretch"] = m.pop("flexural_strength") / m["youngs_modulus"] / 2
model = build(from_dict(raw, case.path), threads=threads)
model.sim.advance(5)
t = time.perf_counter()
model.sim.advance(steps)
print(json.dumps({"ms_per_step": (time.perf_counter() - t) / steps * 1e3, "particles": model.particles}))
'''


def one(where, case, thin, steps, threads):
    env = dict(os.environ)
    if where != "python":
        env["PYTHONPATH"] = where
    out = subprocess.run([sys.executable, "-c", CHILD, case, "1" if thin else "0", str(steps), str(threads)],
                         env=env, capture_output=True, text=True, check=True).stdout
    return json.loads(out.strip().splitlines()[-1])


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--build", action="append", required=True, help="name=folder (or name=python: the installed one)")
    ap.add_argument("--case", action="append", choices=["sheet2", "plate1"])
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--steps", type=int, default=200)
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--json")
    a = ap.parse_args()
    builds = dict(b.split("=", 1) for b in a.build)
    cases = a.case or ["sheet2", "plate1"]
    times, particles = {}, {}
    for r in range(a.rounds):
        for case in cases:
            for name, where in builds.items():
                for thin in (True, False):
                    res = one(where, case, thin, a.steps, a.threads)
                    times.setdefault(f"{case} {name} {'thin' if thin else 'plain'}", []).append(res["ms_per_step"])
                    particles[case] = res["particles"]
        print(f"round {r + 1} done", file=sys.stderr, flush=True)
    from icepd.bench import machine
    out = {"machine": machine(), "threads": a.threads, "steps": a.steps, "particles": particles,
           "median_ms_per_step": {k: statistics.median(v) for k, v in times.items()}, "runs": times}
    print(json.dumps(out, indent=2))
    if a.json:
        with open(a.json, "w") as fh:
            json.dump(out, fh, indent=2)


if __name__ == "__main__":
    main()
