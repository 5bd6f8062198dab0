"""Run the fuzz corpus (generate.py) through `icepd check`, then `icepd run` on the accepted cases, and
report every finding: a traceback, panic, abort, hang, another exit status, an error that is not one
line, or a run folder whose summary.json or history.csv does not tell the truth.

One worker process runs the cases in-process (`icepd.cli.main`, output captured down to the file
descriptors, so Rust's own messages count too), printing one JSON line per case; the parent gives each
case a timeout and starts a new worker when one dies or hangs, naming the case that did it.

    python tests/fuzz/driver.py [--full] [--count N] [--seed S] [--out DIR]

--full is 1,000 cases (by hand); the default is the quick 200 that tests/test_fuzz_corpus.py runs.
"""
from __future__ import annotations

import argparse
import csv
import json
import os
import select
import subprocess
import sys
import tempfile
import time
from collections import Counter
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import generate  # noqa: E402

QUICK, FULL = 200, 1000
CHECK_TIMEOUT = 120.0  # s per `check` (a lattice of a few million cells takes ~10 s)
RUN_TIMEOUT = 180.0  # s per `run`
RUN_BUDGET = 2e8  # bond updates (steps x bonds) a fuzz run may take; larger accepted cases are skipped
MARKERS = {"panic": ("panicked", "PanicException"), "abort": ("memory allocation", "core dumped", "Aborted"),
           "traceback": ("Traceback",)}
KEEP = 4000  # characters of output kept per case


# --- the worker: runs jobs in-process ---

def _captured(argv):
    """Exit status and the stdout, stderr and file-descriptor output of `icepd.cli.main(argv)`."""
    import io
    import traceback
    from contextlib import redirect_stderr, redirect_stdout

    from icepd.cli import main

    out, err = io.StringIO(), io.StringIO()
    with tempfile.TemporaryFile() as native:
        saved = os.dup(1), os.dup(2)
        os.dup2(native.fileno(), 1)
        os.dup2(native.fileno(), 2)
        try:
            with redirect_stdout(out), redirect_stderr(err):
                try:
                    rc = main(argv)
                except SystemExit as e:
                    rc = e.code
                except BaseException:  # noqa: B902 (a PanicException is a BaseException)
                    err.write(traceback.format_exc())
                    rc = "exception"
        finally:
            os.dup2(saved[0], 1)
            os.dup2(saved[1], 2)
            os.close(saved[0])
            os.close(saved[1])
        native.seek(0)
        fd_text = native.read().decode(errors="replace")
    return rc, out.getvalue(), err.getvalue(), fd_text


def worker():
    """Read one JSON job (`argv`) a line from stdin, answer one JSON line on the original stdout."""
    import warnings

    warnings.simplefilter("always")  # every case shows its own warnings, not only the first
    answer = os.fdopen(os.dup(1), "w")
    for line in sys.stdin:
        job = json.loads(line)
        t0 = time.perf_counter()
        rc, so, se, fd = _captured(job["argv"])
        answer.write(json.dumps({"rc": rc, "stdout": so, "stderr": se[:KEEP], "fd": fd[:KEEP],
                                 "seconds": time.perf_counter() - t0}) + "\n")
        answer.flush()


class Worker:
    """The parent's handle on a worker: run a job with a timeout; a dead or hung worker is replaced."""

    def __init__(self):
        self.proc = None
        self.errors = tempfile.TemporaryFile()  # what a dying worker says outside the capture

    def _start(self):
        self.errors.seek(0)
        self.errors.truncate()
        self.proc = subprocess.Popen([sys.executable, __file__, "--worker"], stdin=subprocess.PIPE,
                                     stdout=subprocess.PIPE, stderr=self.errors, text=True)

    def run(self, argv, timeout):
        if self.proc is None or self.proc.poll() is not None:
            self._start()
        self.proc.stdin.write(json.dumps({"argv": [str(a) for a in argv]}) + "\n")
        self.proc.stdin.flush()
        ready, _, _ = select.select([self.proc.stdout], [], [], timeout)
        line = self.proc.stdout.readline() if ready else None
        if line:
            return json.loads(line)
        self.proc.kill()
        self.proc.wait()
        self.errors.seek(0)
        tail = self.errors.read().decode(errors="replace")[-KEEP:]
        self.proc = None
        if line is None:
            return {"rc": "hang", "stdout": "", "stderr": f"no answer in {timeout:g} s", "fd": tail, "seconds": timeout}
        return {"rc": "died", "stdout": "", "stderr": "the worker died", "fd": tail, "seconds": 0.0}

    def close(self):
        if self.proc is not None:
            self.proc.stdin.close()
            self.proc.wait()
        self.errors.close()


# --- classification ---

def _markers(r):
    text = r["stdout"] + r["stderr"] + r["fd"]
    return next((cls for cls, words in MARKERS.items() if any(w in text for w in words)), None)


def classify_check(r):
    """None if `icepd check` behaved (exit 0, or 2 with one `error:` line and nothing else), else the
    finding's class."""
    if r["rc"] in ("hang", "died"):
        return "hang" if r["rc"] == "hang" else "abort"
    found = _markers(r)
    if found:
        return found
    if r["rc"] not in (0, 2):
        return f"exit {r['rc']}"
    if r["rc"] == 2 and not _one_line(r["stderr"], "error: ") or r["fd"].strip():
        return "not one line"
    if r["rc"] == 0 and r["stderr"].strip():
        return "stderr on success"
    return None


def _one_line(text, prefix):
    lines = text.strip().splitlines()
    return len(lines) == 1 and lines[0].startswith(prefix)


def classify_run(r, folder: Path, steps):
    """None if `icepd run` exited 0, 2 or 3 and left a run folder that says so truthfully."""
    if r["rc"] not in (0, 2, 3):
        return classify_check(r) or f"exit {r['rc']}"
    found = _markers(r)
    if found:
        return found
    if r["rc"] in (2, 3) and not _one_line(r["stderr"], {2: "error: ", 3: "failed: "}[r["rc"]]) or r["fd"].strip():
        return "not one line"
    if r["rc"] == 0 and r["stderr"].strip():
        return "stderr on success"
    summary = _summary(folder)
    status = (summary or {}).get("status", "")
    if r["rc"] == 0 and (status != "completed" or summary.get("steps") != steps):
        return f"summary {status or 'missing'} (steps {(summary or {}).get('steps')}, check said {steps}) after exit 0"
    if r["rc"] == 3 and not status.startswith("failed"):
        return f"summary {status or 'missing'} after exit 3"
    if r["rc"] == 2 and status == "completed":
        return "a complete-looking run folder after exit 2"
    return _torn_history(folder)


def _summary(folder):
    try:
        return json.loads((folder / "summary.json").read_text())
    except (OSError, ValueError):
        return None


def _torn_history(folder):
    """None, or why history.csv has a row that is not the header's count of numbers."""
    path = folder / "history.csv"
    if not path.exists():
        return None
    with open(path, newline="") as fh:
        rows = list(csv.reader(fh))
    if not rows:
        return "history.csv empty"
    for n, row in enumerate(rows[1:], 2):
        if len(row) != len(rows[0]):
            return f"history.csv line {n} torn ({len(row)} of {len(rows[0])} columns)"
        try:
            [float(x) for x in row]
        except ValueError:
            return f"history.csv line {n} not numbers"
    return None


# --- the corpus ---

def fuzz(out: Path, count: int, seed: int = generate.SEED, log=print):
    """Generate `count` cases into `out`, check them, run the accepted ones within the budget; return
    the report (also written to `out/report.json`, with every case's outcome)."""
    out = Path(out)
    cases = generate.generate(out, count, seed)
    w, findings, outcomes, counts, t0 = Worker(), [], [], Counter(), time.perf_counter()
    try:
        for n, c in enumerate(cases, 1):
            outcomes.append(_one_case(w, out / c["case"], c, counts, findings))
            if count > 50 and n % 100 == 0:
                log(f"{n} checked, {len(findings)} findings, {time.perf_counter() - t0:.0f} s")
    finally:
        w.close()
    report = {"seed": seed, "cases": len(cases), "counts": dict(counts), "findings": findings,
              "classes": dict(Counter(f"{f['stage']}: {f['class']}" for f in findings)),
              "seconds": time.perf_counter() - t0, "outcomes": outcomes}
    (out / "report.json").write_text(json.dumps(report, indent=1))
    return report


def _one_case(w, path, c, counts, findings):
    """Check case `c`, run it if accepted and within the budget; count, and note any finding."""
    outcome = {"case": c["case"]}
    r = w.run(["check", path, "--json"], CHECK_TIMEOUT)
    counts["checked"] += 1
    outcome.update(check=r["rc"], says=_first_line(r))
    found = classify_check(r)
    if found:
        findings.append(_finding("check", found, c, r))
        return outcome
    if r["rc"] != 0:
        counts["refused"] += 1
        return outcome
    counts["accepted"] += 1
    rep = json.loads(r["stdout"])
    if rep["steps"] * rep["bonds"] > RUN_BUDGET:
        counts["skipped"] += 1
        return outcome
    folder = path.parent / "run"
    r = w.run(["run", path, "--out", folder, "--quiet"], RUN_TIMEOUT)
    counts["run"] += 1
    counts[f"run exit {r['rc']}"] += 1
    outcome.update(run=r["rc"], says=_first_line(r))
    found = classify_run(r, folder, rep["steps"])
    if found:
        findings.append(_finding("run", found, c, r))
    return outcome


def _first_line(r):
    return (r["stderr"].strip().splitlines() or [""])[0][:300]


def _finding(stage, cls, case, r):
    return {"stage": stage, "class": cls, "case": case["case"], "base": case["base"], "mutations": case["mutations"],
            "rc": r["rc"], "stderr": (r["stderr"] + r["fd"])[-1500:]}


def summary_table(report):
    """The findings by class, with a case that shows each."""
    lines = [f"{report['cases']} cases, {report['seconds']:.0f} s: " +
             ", ".join(f"{k} {v}" for k, v in sorted(report["counts"].items())),
             f"{len(report['findings'])} findings"]
    first = {}
    for f in report["findings"]:
        first.setdefault(f"{f['stage']}: {f['class']}", f)
    for cls, n in sorted(report["classes"].items(), key=lambda kv: -kv[1]):
        f = first[cls]
        msg = " ".join(f["stderr"].strip().splitlines()[-1:])[:160]
        lines.append(f"  {n:4d}  {cls:40s}  e.g. {f['case']} ({'; '.join(map(str, f['mutations']))[:80]}): {msg}")
    return "\n".join(lines)


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--full", action="store_true", help=f"{FULL} cases (default {QUICK})")
    p.add_argument("--count", type=int, help="number of cases (overrides --full)")
    p.add_argument("--seed", type=int, default=generate.SEED)
    p.add_argument("--out", default=None, help="corpus folder (default /tmp/fuzz_full or /tmp/fuzz_quick)")
    p.add_argument("--worker", action="store_true", help=argparse.SUPPRESS)
    a = p.parse_args(argv)
    if a.worker:
        return worker()
    count = a.count or (FULL if a.full else QUICK)
    out = Path(a.out or ("/tmp/fuzz_full" if a.full else "/tmp/fuzz_quick"))
    report = fuzz(out, count, a.seed)
    print(summary_table(report))
    print(f"report: {out / 'report.json'}")
    return 1 if report["findings"] or not report["counts"].get("checked") else 0


if __name__ == "__main__":
    sys.exit(main())
