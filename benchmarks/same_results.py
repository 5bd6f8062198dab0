"""Record what a build of icepd gives, to compare two builds byte for byte (issue 23: behaviour
unchanged by a redesign). Run it once with each build's Python, then compare the folders:

    /tmp/venv_old/bin/python benchmarks/same_results.py /tmp/same/old
    python3 benchmarks/same_results.py /tmp/same/new
    diff -r /tmp/same/old /tmp/same/new   # only timings differ (they are not written)

For each bundled example it writes `NAME.check.json` (`icepd check --json`: particles, bonds, the
stable and chosen time step, the step count) and `NAME.history.csv`, the history of its first 200
steps on one thread (10 load steps under dynamic relaxation); with `--validation` also the quick
validation's checks as printed, its store (validation.json, full precision) and the history.csv of
each validation run that writes a folder.
"""
from __future__ import annotations

import argparse
import json
import subprocess
import sys
from pathlib import Path

from icepd import case as case_mod
from icepd.run import run as run_case

ROOT = Path(__file__).resolve().parent.parent
STEPS = 200
RELAXED_STEPS = 10  # load steps of a dynamic relaxation (each relaxes to equilibrium)
# what `icepd check --json` reports that depends on the build (the rest is timing or the machine)
CHECK_KEYS = ("particles", "bonds", "model_bytes", "stable_dt", "dt", "steps", "bodies", "interfaces")


def check(path: Path):
    out = subprocess.run([sys.executable, "-m", "icepd", "check", str(path), "--json", "--threads", "1"],
                         capture_output=True, text=True, check=True).stdout
    d = json.loads(out)
    return {k: d[k] for k in CHECK_KEYS if k in d}


def first_steps(path: Path, folder: Path, dt: float):
    c = case_mod.load(path)
    c.end = STEPS * dt
    if c.relaxation:  # its first load steps, each as large as the case's
        c.solver.load_steps = RELAXED_STEPS
        c.end = RELAXED_STEPS * dt
    run_case(c, folder, threads=1, progress=False, overwrite=True)
    return (folder / "history.csv").read_text()


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("out")
    p.add_argument("--validation", action="store_true", help="also the quick validation runs")
    p.add_argument("--only", nargs="*", help="example names (default: all; none with no name)")
    p.add_argument("--cases", nargs="*", default=[], help="with --validation: these cases only (default: all)")
    a = p.parse_args()
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    for path in sorted((ROOT / "examples").glob("*.toml")):
        if a.only is not None and path.stem not in a.only:
            continue
        c = check(path)
        (out / f"{path.stem}.check.json").write_text(json.dumps(c, indent=1, sort_keys=True))
        (out / f"{path.stem}.history.csv").write_text(first_steps(path, out / "runs" / path.stem, c["dt"]))
        print(path.stem, flush=True)
    if a.validation:
        runs = out / "validation_runs"
        # the printed checks and the store (validation.json) hold the measured values; runs that
        # write a run folder leave their history.csv
        log = subprocess.run([sys.executable, "-m", "icepd", "validate", "--quick", "--threads", "1",
                              "--output", str(out / "validation.md"), "--runs", str(runs), *a.cases],
                             capture_output=True, text=True, check=False, cwd=ROOT).stdout
        (out / "validation_checks.txt").write_text("".join(x + "\n" for x in log.splitlines() if x[:4] in ("PASS", "FAIL")))
        (out / "validation_histories").mkdir(exist_ok=True)
        for h in sorted(runs.rglob("history.csv")):
            dst = out / "validation_histories" / (str(h.parent.relative_to(runs)).replace("/", "__") + ".csv")
            dst.write_text(h.read_text())


if __name__ == "__main__":
    main()
