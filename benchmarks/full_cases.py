"""Wall time, bond-updates/s and peak memory of full-size example cases, run as a user would run them
(`icepd run`, in a child process so that its peak RSS is its own), optionally cut short.

    python benchmarks/full_cases.py examples/stiffened_plate.toml --end 1.0e-3 --threads 2 \
        [--out runs/bench/stiffened_plate] [--json benchmarks/full_cases.json]

    python benchmarks/full_cases.py examples/icebreaker.toml --from-run runs/icebreaker_h1 --peak-rss-kib N

`--from-run` records a completed run made by hand (`icepd run ... --out DIR`) instead of starting
one, with the peak RSS read while it ran (VmHWM from /proc/PID/status, in KiB).
`--end` shortens time.end (the run's steps/s do not depend on it once contact has started); the
result records the simulated time actually run beside the case's own end. Results are merged into
the JSON file by case name; benchmarks/performance.py writes them into docs/performance.md.
"""
from __future__ import annotations

import argparse
import json
import resource
import subprocess
import sys
import time
from icepd.case.toml import tomllib
from pathlib import Path

import tomli_w



def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("case")
    ap.add_argument("--end", type=float, help="shorter time.end, s")
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--out")
    ap.add_argument("--json", default="benchmarks/full_cases.json")
    ap.add_argument("--from-run", help="record this completed run folder instead of running")
    ap.add_argument("--peak-rss-kib", type=int, help="with --from-run: its peak RSS (VmHWM), KiB")
    ap.add_argument("--paused-seconds", type=float, default=0.0,
                    help="with --from-run: seconds the run was stopped (SIGSTOP) inside its wall time; "
                         "subtracted from it, and bond-updates/s recomputed")
    ap.add_argument("--note", default="", help="what else to say about this run")
    a = ap.parse_args()
    src = Path(a.case)
    if a.from_run:
        return record(src, Path(a.from_run), a.peak_rss_kib * 1024 if a.peak_rss_kib else None, a.threads, a.json,
                      None, a.note, a.paused_seconds)
    raw = tomllib.loads(src.read_text())
    if a.end:
        raw["time"]["end"] = a.end
        out = raw.get("output", {})
        out["pictures_at"] = [t for t in out.get("pictures_at", []) if t <= a.end]
    tmp = src.with_name(f".{src.stem}_bench.toml")  # beside the original, so relative paths still resolve
    tmp.write_text(tomli_w.dumps(raw))
    out = Path(a.out or f"runs/bench/{src.stem}")
    try:
        t0 = time.perf_counter()
        subprocess.run([sys.executable, "-m", "icepd", "run", str(tmp), "--out", str(out), "--overwrite",
                        "--threads", str(a.threads)], check=True)
        wall = time.perf_counter() - t0
    finally:
        tmp.unlink(missing_ok=True)
    rss = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss * 1024
    record(src, out, rss, a.threads, a.json, wall, "")


def record(src, out, rss, threads, json_path, wall, note, paused=0.0):
    raw = tomllib.loads(src.read_text())
    case_end = raw["time"]["end"]
    s = json.loads((out / "summary.json").read_text())
    if s.get("status") != "completed":
        sys.exit(f"{out}: the run is {s.get('status')!r}, not completed")
    wall = (s["wall_seconds"] - paused) if wall is None else wall
    rate = s["bond_updates_per_second"] if not paused else s["bonds"] * s["steps"] / wall
    est = json.loads(subprocess.run([sys.executable, "-m", "icepd", "check", str(src), "--json"],
                                    capture_output=True, text=True, check=True).stdout)
    from icepd.bench import machine

    rec = {"case": str(src), "threads": threads, "particles": s["particles"], "bonds": s["bonds"],
           "dt": s["dt"], "steps": s["steps"], "simulated": s["end_time"], "case_end": case_end,
           "wall_seconds": wall, "run_wall_seconds": s["wall_seconds"],
           "bond_updates_per_second": rate, "paused_seconds": paused, "peak_rss_bytes": rss,
           "estimated_bytes": est.get("memory_bytes"), "machine": machine(), "when": time.strftime("%Y-%m-%d"),
           "run_folder": str(out), "note": note}
    path = Path(json_path)
    store = json.loads(path.read_text()) if path.exists() else {}
    store[src.stem] = rec
    path.write_text(json.dumps(store, indent=1) + "\n")
    print(json.dumps(rec, indent=1))


if __name__ == "__main__":
    main()
