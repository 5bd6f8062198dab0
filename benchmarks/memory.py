"""Compare `icepd check`'s memory estimate with the measured peak RSS of `icepd run` on block cases.

    python benchmarks/memory.py [--sizes 58 93] [--json OUT]
"""
from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
from pathlib import Path

CASE = """
title = "memory check block"
[time]
end = {end}
[output]
history_every = {end}
[materials.ice]
model = "pmb"
density = 900.0
youngs_modulus = 7.0e9
critical_stretch = 1.0
[bodies.block]
material = "ice"
spacing = 0.001
horizon = 3.015
shape = {{ box = {{ min = [0, 0, 0], max = [{L}, {L}, {L}] }} }}
velocity = [0.01, 0.0, 0.0]
"""


def measure(n, tmp):
    case = Path(tmp) / f"block{n}.toml"
    case.write_text(CASE.format(end=5e-7, L=n * 0.001))
    r = measure_case(case, tmp)
    del r["case"]
    return r


def measure_case(case, tmp):
    """Estimate and peak for an arbitrary case file (run into a temporary folder)."""
    est = json.loads(subprocess.run([sys.executable, "-m", "icepd", "check", str(case), "--json"],
                                    capture_output=True, text=True, check=True).stdout)
    proc = subprocess.run(["/usr/bin/time", "-f", "%M", sys.executable, "-m", "icepd", "run", str(case), "--out",
                           str(Path(tmp) / f"run_{Path(case).stem}"), "--quiet"], capture_output=True, text=True, check=True)
    peak = int(proc.stderr.strip().splitlines()[-1]) * 1024
    return {"case": str(case), "particles": est["particles"], "bonds": est["bonds"],
            "estimate_bytes": est["memory_bytes"], "peak_rss_bytes": peak, "ratio": est["memory_bytes"] / peak}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--sizes", type=int, nargs="*", default=[37, 58, 93])
    ap.add_argument("--json")
    ap.add_argument("--case", nargs="*", default=["examples/notched_plate.toml"], help="case files to check too")
    a = ap.parse_args()
    out = []
    with tempfile.TemporaryDirectory() as tmp:
        for c in a.case:
            r = measure_case(c, tmp)
            out.append(r)
            print(f"{c}: {r['particles']:,} particles: estimate {r['estimate_bytes']/2**20:8.1f} MiB, "
                  f"peak {r['peak_rss_bytes']/2**20:8.1f} MiB, estimate/peak {r['ratio']:.3f}", flush=True)
        for n in sorted(a.sizes):
            r = measure(n, tmp)
            out.append(r)
            print(f"{r['particles']:>9,} particles: estimate {r['estimate_bytes']/2**20:8.1f} MiB, "
                  f"peak {r['peak_rss_bytes']/2**20:8.1f} MiB, estimate/peak {r['ratio']:.3f}", flush=True)
    if a.json:
        Path(a.json).write_text(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
