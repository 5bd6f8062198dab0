"""`icepd check`'s run-time estimate against measured runs: each bundled example (and an LPS variant
of the notched plate) cut to its first 2,000 steps, estimated by `icepd check --json` (the probe)
and then run; repeated, medians reported (docs/performance.md "Run-time estimate").

    python benchmarks/estimate_accuracy.py [--repeats 3] [--json OUT] [--only NAME ...]
    python benchmarks/estimate_accuracy.py --table OUT.json   # the markdown table of docs/performance.md
"""
from __future__ import annotations

import argparse
import json
import platform
import re
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
STEPS = 2000
CASES = {  # name: (example, what it exercises, text edits)
    "notched_plate": ("notched_plate.toml", "PMB, no contact", []),
    "notched_plate_lps": ("notched_plate.toml", "LPS, no contact",
                          [('model = "pmb"', 'model = "lps"\npoissons_ratio = 0.3')]),
    "ice_cylinder_impact": ("ice_cylinder_impact.toml", "PMB, structure and short-range contact", []),
    "three_point_bending": ("three_point_bending.toml", "PMB, three structures", []),
    "propeller_milling": ("propeller_milling.toml", "PMB, rotating mesh structure", []),
    "ice_sheet_cylinder": ("ice_sheet_cylinder.toml", "PMB, cylinder contact", []),
    "icebreaker": ("icebreaker.toml", "PMB, hull mesh, short-range contact, 208k particles", []),
    "eidi_plate": ("eidi_plate.toml", "PMB, interface, two bodies, 882k particles", []),
}


def icepd(*args):
    t0 = time.perf_counter()
    p = subprocess.run([sys.executable, "-m", "icepd", *map(str, args)], capture_output=True, text=True)
    if p.returncode:
        raise RuntimeError(f"icepd {' '.join(map(str, args))}: {p.stderr.strip()[-400:]}")
    return p.stdout, time.perf_counter() - t0


def truncated(name, folder):
    example, _, edits = CASES[name]
    text = (ROOT / "examples" / example).read_text()
    for a, b in edits:
        assert a in text, (name, a)
        text = text.replace(a, b)
    src = folder / f"{name}_full.toml"
    src.write_text(text)
    rep = json.loads(icepd("check", src, "--json", "--no-probe")[0])
    end = STEPS * rep["dt"]
    text, n = re.subn(r"(?m)^end\s*=\s*[0-9.eE+-]+", f"end = {end!r}", text)
    assert n == 1, name
    text = re.sub(r"(?m)^pictures_at\s*=.*$", "", text)  # pictures after the cut end would be refused
    case = folder / f"{name}.toml"
    case.write_text(text)
    # files the example names (meshes, tables) are found beside it
    for f in (ROOT / "examples").iterdir():
        if f.suffix in (".stl", ".obj", ".csv") and not (folder / f.name).exists():
            (folder / f.name).symlink_to(f)
    return case


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--json")
    ap.add_argument("--only", nargs="*")
    ap.add_argument("--table", help="print the markdown table of a results file and stop")
    a = ap.parse_args()
    if a.table:
        return table(json.loads(Path(a.table).read_text()))
    results = {}
    with tempfile.TemporaryDirectory(prefix="icepd-estimate-") as tmp:
        folder = Path(tmp)
        for name in a.only or CASES:
            case = truncated(name, folder)
            est, wall, proc = [], [], []
            for k in range(a.repeats):
                rep = json.loads(icepd("check", case, "--json")[0])
                est.append(rep["run_seconds_estimate"])
                out = folder / f"run_{name}"
                _, t = icepd("run", case, "--out", out, "--overwrite", "--quiet")
                s = json.loads((out / "summary.json").read_text())
                wall.append(s["wall_seconds"])
                proc.append(t)
            r = {"what": CASES[name][1], "particles": rep["particles"], "steps": rep["steps"],
                 "estimate_seconds": statistics.median(est), "wall_seconds": statistics.median(wall),
                 "process_seconds": statistics.median(proc), "estimates": est, "walls": wall, "processes": proc,
                 "basis": rep["estimate_basis"]}
            r["ratio"] = r["estimate_seconds"] / r["wall_seconds"]
            results[name] = r
            if a.json:  # as they come
                _write(a, results)
            print(f"{name:22s} {r['particles']:>9,} particles {r['steps']:>5} steps: estimate {r['estimate_seconds']:7.1f} s, "
                  f"run {r['wall_seconds']:7.1f} s (process {r['process_seconds']:6.1f} s), ratio {r['ratio']:.2f}",
                  flush=True)


def table(d):
    """Each case: the median estimate and run, their ratio, and the median of the per-repeat ratios
    (an estimate and the run after it share the machine's load of the moment)."""
    print("| case | what | particles | estimate (s) | run (s) | process (s) | ratio of medians | median of paired ratios |")
    print("|---|---|---|---|---|---|---|---|")
    for name, r in d["results"].items():
        paired = statistics.median(e / w for e, w in zip(r["estimates"], r["walls"]))
        print(f"| {name} | {r['what']} | {r['particles']:,} | {r['estimate_seconds']:.1f} | {r['wall_seconds']:.1f} | "
              f"{r['process_seconds']:.1f} | {r['ratio']:.2f} | {paired:.2f} |")


def _write(a, results):
    old = json.loads(Path(a.json).read_text())["results"] if a.only and Path(a.json).exists() else {}
    Path(a.json).write_text(json.dumps({"machine": platform.machine(), "cpu": _cpu(), "repeats": a.repeats,
                                        "results": {**old, **results}}, indent=1) + "\n")


def _cpu():
    try:
        return next(line.split(":", 1)[1].strip() for line in open("/proc/cpuinfo") if line.startswith("model name"))
    except (OSError, StopIteration):
        return platform.processor()


if __name__ == "__main__":
    main()
