"""What the variant benchmarks share (thin_cost.py, sheet_cost.py, water_cost.py): their command
line, running cases alternately for several rounds, and writing the result."""
from __future__ import annotations

import argparse
import json
import time


def arguments(doc, rounds=3, **extra):
    """`--rounds`, `--threads`, `--json` and `extra` (name: (type, default)), parsed."""
    ap = argparse.ArgumentParser(description=doc)
    ap.add_argument("--rounds", type=int, default=rounds)
    for name, (kind, default) in extra.items():
        ap.add_argument(f"--{name}", type=kind, default=default)
    ap.add_argument("--threads", type=int, default=0)
    ap.add_argument("--json")
    return ap.parse_args()


def alternate(cases, rounds, ms, threads):
    """Run each case of `cases` (name: case ending at `ms` milliseconds) once per round, the cases
    alternating; per name its wall seconds per simulated millisecond and its run summaries."""
    from icepd.run import run

    walls = {k: [] for k in cases}
    summaries = {k: [] for k in cases}
    for _ in range(rounds):
        for name, case in cases.items():
            t0 = time.perf_counter()
            r = run(case, None, threads=threads, progress=False)
            walls[name].append((time.perf_counter() - t0) / ms)
            summaries[name].append(r.summary)
    return walls, summaries


def emit(out, path):
    """Print the result and write it to `path` (if given) as JSON."""
    print(json.dumps(out, indent=2))
    if path:
        with open(path, "w") as fh:
            json.dump(out, fh, indent=2)
