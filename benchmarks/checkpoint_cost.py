"""Time writing (and reading back) a checkpoint of a 1M-particle PMB model.

    python benchmarks/checkpoint_cost.py [--n 100] [--json OUT]
"""
from __future__ import annotations

import argparse
import json
import statistics
import tempfile
import time
from pathlib import Path

from icepd.run import checkpoint
from icepd.bench import block


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--n", type=int, default=100, help="cube edge in particles (100 -> 1,000,000)")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--json")
    a = ap.parse_args()
    sim = block(a.n, 0)
    sim.advance(3)
    writes, reads, size = [], [], 0
    with tempfile.TemporaryDirectory(dir=".") as tmp:
        for _ in range(a.repeats):
            writes.append(checkpoint.write(Path(tmp), sim, "bench", 0, []))
            t0 = time.perf_counter()
            meta, state = checkpoint.latest(Path(tmp), "bench", "bench")
            sim.set_state(state)
            reads.append(time.perf_counter() - t0)
            sim.advance(1)
        size = sum(p.stat().st_size for p in Path(tmp).glob("ckpt_*.npz")) / len(list(Path(tmp).glob("ckpt_*.npz")))
    res = {"particles": sim.particles, "bonds": sim.bonds, "write_seconds": statistics.median(writes),
           "read_seconds": statistics.median(reads), "bytes": size, "writes": writes, "reads": reads}
    print(f"{res['particles']:,} particles: checkpoint {size / 2**20:.1f} MiB, write {res['write_seconds']:.2f} s "
          f"(median of {a.repeats}, with fsync and SHA-256), read and verify {res['read_seconds']:.2f} s")
    if a.json:
        Path(a.json).write_text(json.dumps(res, indent=1))


if __name__ == "__main__":
    main()
