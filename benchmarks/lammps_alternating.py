"""icepd beside LAMMPS peri/pmb on the bench blocks, alternating back to back on the same machine:
per round and per (block, threads), one `icepd bench` measurement of the block (the median of its
timed batches) and then one LAMMPS run with as many MPI ranks (benchmarks/lammps/run_lammps.py);
medians over the rounds and the ratio of the medians (docs/performance.md).

    python3 benchmarks/lammps_alternating.py [--sizes 37 58 93] [--threads 1 2] [--rounds 3] [--json OUT]

Needs Debian's lammps package (`apt-get install -y lammps time`).
"""
from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

from icepd.bench import block, machine, time_block

HERE = Path(__file__).resolve().parent


def icepd_rate(n, threads):
    sim = block(n, threads)
    rate, _ = time_block(sim)
    return rate, sim.bonds, sim.bytes / sim.particles


def lammps_rate(n, ranks):
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "lammps.json"
        subprocess.run([sys.executable, str(HERE / "lammps" / "run_lammps.py"), "--sizes", str(n), "--ranks", str(ranks),
                        "--repeats", "1", "--json", str(out)], check=True, capture_output=True, text=True)
        r = json.loads(out.read_text())["results"][0]
    return r["bond_updates_per_second"], r["peak_rss_bytes"] / r["particles"]


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--sizes", type=int, nargs="+", default=[37, 58, 93])
    p.add_argument("--threads", type=int, nargs="+", default=[1, 2])
    p.add_argument("--rounds", type=int, default=3)
    p.add_argument("--json")
    a = p.parse_args()
    runs = {(n, t): {"icepd": [], "lammps": []} for n in a.sizes for t in a.threads}
    for k in range(a.rounds):
        for n in a.sizes:
            for t in a.threads:
                rate, bonds, bpp = icepd_rate(n, t)
                lrate, lbpp = lammps_rate(n, t)
                r = runs[(n, t)]
                r["icepd"].append(rate)
                r["lammps"].append(lrate)
                r.update(particles=n**3, bonds=bonds, icepd_bytes_per_particle=bpp, lammps_peak_bytes_per_particle=lbpp)
                print(f"round {k + 1}: {n**3:,} particles, {t} thread(s)/rank(s): icepd {rate:.3e}  LAMMPS {lrate:.3e}"
                      f"  ratio {rate / lrate:.1f}", flush=True)
    rows = []
    for (n, t), r in runs.items():
        mi, ml = statistics.median(r["icepd"]), statistics.median(r["lammps"])
        rows.append({**r, "threads": t, "icepd_median": mi, "lammps_median": ml, "ratio": mi / ml})
        print(f"{n**3:>9,} particles {t} thread(s): icepd {mi:.3e}  LAMMPS {ml:.3e}  icepd/LAMMPS {mi / ml:.1f}x")
    if a.json:
        Path(a.json).write_text(json.dumps({"machine": machine(), "rounds": a.rounds, "rows": rows}, indent=1) + "\n")


if __name__ == "__main__":
    main()
