"""Speed and memory of thin bodies (docs/performance.md "Thin bodies"): the clamped steel strip of
`icepd validate plate_bending` at 3 layers with `thin = true`, at 3 layers uncorrected and at 6
layers with the surface correction, each run for `--ms` of simulated time, the three alternating
for `--rounds` rounds; medians of bond-updates/s and wall seconds per simulated millisecond.

    python3 benchmarks/thin_cost.py --rounds 3 --ms 2 [--threads 2] [--json out.json]
"""
from __future__ import annotations

import argparse
import json
import statistics
import time

from icepd.bench import machine
from icepd.estimate import check_report
from icepd.run import run
from icepd.validation.plate import _strip_case

VARIANTS = {"3 layers, thin": (3, "thin"), "3 layers, none": (3, "off"), "6 layers, surface": (6, "surface")}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--ms", type=float, default=2.0)
    ap.add_argument("--threads", type=int, default=0)
    ap.add_argument("--json")
    a = ap.parse_args()
    res = {k: {"rate": [], "wall_per_ms": []} for k in VARIANTS}
    for _ in range(a.rounds):
        for name, (layers, corr) in VARIANTS.items():
            case = _strip_case(layers, 12.0e-3 / layers, corr, end=a.ms * 1e-3)
            t0 = time.perf_counter()
            r = run(case, None, threads=a.threads, progress=False)
            wall = time.perf_counter() - t0
            res[name]["rate"].append(r.summary.get("bond_updates_per_second"))
            res[name]["wall_per_ms"].append(wall / a.ms)
    out = {"machine": machine(), "threads": a.threads, "ms": a.ms, "rounds": a.rounds, "variants": {}}
    for name, (layers, corr) in VARIANTS.items():
        case = _strip_case(layers, 12.0e-3 / layers, corr)
        rep = check_report(case, threads=a.threads)
        rates = [x for x in res[name]["rate"] if x]
        out["variants"][name] = {
            "particles": rep["particles"], "bonds": rep["bonds"], "dt": rep["dt"], "model_bytes": rep["model_bytes"],
            "bending_modulus": rep["bodies"]["strip"]["plate_moduli"],
            "median_rate": statistics.median(rates) if rates else None,
            "median_wall_per_ms": statistics.median(res[name]["wall_per_ms"]), "walls_per_ms": res[name]["wall_per_ms"]}
    print(json.dumps(out, indent=2))
    if a.json:
        with open(a.json, "w") as fh:
            json.dump(out, fh, indent=2)


if __name__ == "__main__":
    main()
