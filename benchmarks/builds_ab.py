"""Two builds of icepd side by side: `icepd bench --json` of each, alternating, on the same
machine; medians per record and the new/old ratio (docs/performance.md). Each build is a Python
that imports its own icepd (a venv with the old build installed, the working tree's editable one):

    python3 benchmarks/builds_ab.py --old /tmp/venv_old/bin/python --new python3 --rounds 3 --json out.json
"""
from __future__ import annotations

import argparse
import json
import statistics
import subprocess


def bench(python):
    out = subprocess.run([python, "-m", "icepd", "bench", "--json"], capture_output=True, text=True, check=True).stdout
    return json.loads(out)


def key(r):
    return (r.get("case", r["model"]), r["particles"], r["threads"])


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--old", required=True)
    p.add_argument("--new", required=True)
    p.add_argument("--rounds", type=int, default=3)
    p.add_argument("--json")
    a = p.parse_args()
    rates = {"old": {}, "new": {}}
    machine = json.loads(subprocess.run([a.new, "-c", "import json; from icepd.bench import machine; print(json.dumps(machine()))"],
                                        capture_output=True, text=True, check=True).stdout)
    for k in range(a.rounds):
        for build in ("old", "new"):
            for r in bench(getattr(a, build)):
                rates[build].setdefault(key(r), []).append(r["bond_updates_per_second"])
            print(f"round {k + 1} {build} done", flush=True)
    rows = []
    for kk in rates["old"]:
        o, n = statistics.median(rates["old"][kk]), statistics.median(rates["new"].get(kk, [float("nan")]))
        rows.append({"case": kk[0], "particles": kk[1], "threads": kk[2], "old": o, "new": n, "ratio": n / o,
                     "old_runs": rates["old"][kk], "new_runs": rates["new"].get(kk, [])})
        print(f"{kk[0]:>12} {kk[1]:>9,} particles {kk[2]} threads  old {o:.3e}  new {n:.3e}  new/old {n / o:.3f}")
    if a.json:
        with open(a.json, "w") as fh:
            json.dump({"machine": machine, "rows": rows}, fh, indent=1)


if __name__ == "__main__":
    main()
