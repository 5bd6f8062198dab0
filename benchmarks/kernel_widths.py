"""The bond kernels of each SIMD width this machine runs, timed side by side on icepd bench's blocks,
alternating (so that machine noise falls on all alike); writes benchmarks/kernel_widths.json, which
benchmarks/performance.py renders in docs/performance.md.

    python benchmarks/kernel_widths.py [--repeats 3] [--json benchmarks/kernel_widths.json]

Each run is a child process with `ICEPD_KERNEL` set (portable, avx2; avx512 where the processor has
it) timing one block with icepd.bench.time_block (median of 5 batches of about 0.5 s).
"""
from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time

from icepd import _core
from icepd.bench import machine

ONE = """
import sys
from icepd import bench, _core
side, threads, model = int(sys.argv[1]), int(sys.argv[2]), sys.argv[3]
sim = bench.block(side, threads, model=model, nu=0.25 if model == "pmb" else 0.33)
print(_core.kernel(), bench.time_block(sim, 0.5, 5)[0])
"""

CASES = [("pmb", 37, 1), ("pmb", 37, 2), ("pmb", 58, 2), ("lps", 37, 1), ("lps", 37, 2), ("lps", 58, 2)]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--json", default="benchmarks/kernel_widths.json")
    a = ap.parse_args()
    widest = _core.kernel()
    kernels = ["portable", "avx2", "avx512"][: ["portable", "avx2", "avx512"].index(widest) + 1]
    rows = []
    for model, side, threads in CASES:
        runs = {k: [] for k in kernels}
        for _ in range(a.repeats):
            for k in kernels:
                env = dict(os.environ, ICEPD_KERNEL=k)
                out = subprocess.run([sys.executable, "-c", ONE, str(side), str(threads), model], env=env,
                                     capture_output=True, text=True, check=True).stdout.split()
                assert out[0] == k, f"asked for {k}, ran {out[0]}"
                runs[k].append(float(out[1]))
        rows.append({"model": model, "particles": side ** 3, "threads": threads, "runs": runs})
        print(model, side ** 3, threads, {k: [f"{r:.3e}" for r in v] for k, v in runs.items()}, flush=True)
    with open(a.json, "w") as fh:
        json.dump({"machine": machine(), "when": time.strftime("%Y-%m-%d"), "rows": rows}, fh, indent=1)
    print(f"wrote {a.json}")


if __name__ == "__main__":
    main()
