"""Two builds of icepd timed side by side on one bench block, alternating, so that machine noise
falls on both alike.

    python benchmarks/kernel_ab.py OLD_DIR NEW_DIR [--side 58] [--threads 2] [--model pmb] [--repeats 3]

OLD_DIR and NEW_DIR each hold an `icepd` package with its built `_core` (e.g. a copy of python/icepd
with target/release/lib_core.so as _core.abi3.so). Prints one line per run: the build, and the
median bond-updates/s of 5 batches of about 0.5 s (icepd.bench.time_block) on a cube of SIDE³
particles.
"""
from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys

ONE = """
import json, sys
from icepd import bench
side, threads, model = int(sys.argv[1]), int(sys.argv[2]), sys.argv[3]
sim = bench.block(side, threads, model=model, nu=0.25 if model == "pmb" else 0.33)
print(json.dumps(bench.time_block(sim, 0.5, 5)[0]))
"""


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("builds", nargs=2)
    ap.add_argument("--side", type=int, default=58)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--model", default="pmb", choices=("pmb", "lps"))
    ap.add_argument("--repeats", type=int, default=3)
    a = ap.parse_args()
    rates = {b: [] for b in a.builds}
    for _ in range(a.repeats):
        for b in a.builds:
            env = dict(os.environ, PYTHONPATH=b)
            out = subprocess.run([sys.executable, "-c", ONE, str(a.side), str(a.threads), a.model],
                                 env=env, capture_output=True, text=True, check=True)
            rates[b].append(json.loads(out.stdout))
            print(f"{b} {a.model} {a.side ** 3} particles {a.threads} threads: {rates[b][-1]:.3e}", flush=True)
    old, new = (statistics.median(rates[b]) for b in a.builds)
    print(f"median {old:.3e} -> {new:.3e} ({new / old:.2f}x)")


if __name__ == "__main__":
    main()
