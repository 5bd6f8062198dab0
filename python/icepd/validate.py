"""`icepd validate`: run registered validation cases and write docs/validation.md.

Each case measures numbers from real runs and sets them beside a reference value (analytical,
paper or experiment) with a tolerance. Results are kept in `docs/validation.json` keyed by case and
variant, so quick (CI) and full (by hand) results stand side by side in the markdown. Where the
markdown (and its figures/) and the run folders go comes from the command line (`--output`,
`--runs`), as `runs_dir()` and `figure()` give them to the cases.
"""
from __future__ import annotations

import json
import platform
import sys
import time
from contextlib import contextmanager
from contextvars import ContextVar
from dataclasses import asdict, dataclass, field
from pathlib import Path


from . import __version__
from .bench import machine
from .errors import CaseError

REGISTRY = {}

# (the markdown's folder, the run folders' parent) of the validation running now
_WHERE: ContextVar = ContextVar("where", default=(Path("docs"), Path("runs/validation")))


@contextmanager
def where(docs, runs):
    """Write figures under `docs` and run folders under `runs` within this block."""
    token = _WHERE.set((Path(docs), Path(runs)))
    try:
        yield
    finally:
        _WHERE.reset(token)


def runs_dir() -> Path:
    """The folder the validation runs go to (`--runs`, default runs/validation)."""
    return _WHERE.get()[1]


def figure(rel) -> Path:
    """Where a figure named `rel` (relative to the markdown, e.g. figures/impact.png) is written; the
    folder is made."""
    p = _WHERE.get()[0] / rel
    p.parent.mkdir(parents=True, exist_ok=True)
    return p


@dataclass
class Check:
    quantity: str
    measured: float
    reference: float
    tolerance: float  # relative, unless `absolute`
    source: str
    absolute: bool = False
    unit: str = ""
    bound: str = ""  # "at most" / "at least": passes when measured <= / >= reference (the tolerance is unused)

    def __post_init__(self):
        assert self.bound in ("", "at most", "at least"), self.bound

    @property
    def passed(self):
        if self.bound == "at most":
            return bool(self.measured <= self.reference)
        if self.bound == "at least":
            return bool(self.measured >= self.reference)
        err = abs(self.measured - self.reference)
        lim = self.tolerance if self.absolute else self.tolerance * abs(self.reference)
        return bool(err <= lim)


@dataclass
class Outcome:
    name: str
    variant: str
    title: str
    setup: str
    checks: list
    notes: str = ""
    seconds: float = 0.0
    extra: dict = field(default_factory=dict)

    @property
    def passed(self):
        return all(c.passed for c in self.checks)


# cases registered with quick=False: no coarse variant exists (each run is too long for CI)
FULL_ONLY = set()


def register(name, title, quick=True):
    def deco(fn):
        REGISTRY[name] = (title, fn)
        if not quick:
            FULL_ONLY.add(name)
        return fn
    return deco


def _names(names, quick):
    """The cases to run: `names`, each checked, or all (with `quick`, all that have a quick variant)."""
    if not names:
        return [n for n in REGISTRY if not (quick and n in FULL_ONLY)]
    for n in names:
        if n not in REGISTRY:
            raise CaseError("icepd validate", None, f"no validation case {n!r} (have: {', '.join(REGISTRY)})")
        if quick and n in FULL_ONLY:
            raise CaseError("icepd validate", None, f"{n} has no quick variant; run it without --quick")
    return list(names)


# Cases live in icepd.validation; importing its modules fills REGISTRY.
def _load_cases():
    from .validation import (cases, cone, crushing, eidi, fullscale, interfaces, level_ice, plate,  # noqa: F401
                             quasistatic, structures, thin, water)


def run_case(name, quick=False, threads=0) -> Outcome:
    _load_cases()
    if name not in REGISTRY:
        raise KeyError(f"unknown validation case {name!r} (have: {', '.join(REGISTRY)})")
    title, fn = REGISTRY[name]
    t0 = time.perf_counter()
    setup, checks, notes, extra = fn(quick=quick, threads=threads)
    return Outcome(name, "quick" if quick else "full", title, setup, checks, notes, time.perf_counter() - t0, extra)


def _fmt(x):
    if isinstance(x, float) and (abs(x) >= 1e5 or (abs(x) < 1e-3 and x != 0)):
        return f"{x:.4e}"
    return f"{x:.5g}" if isinstance(x, float) else str(x)


def markdown(store: dict) -> str:
    _load_cases()
    lines = ["# Validation", "",
             "Written by `icepd validate` from `docs/validation.json`; every number below was measured by the",
             "command shown. `--quick` variants are coarse and run in CI; full variants are run by hand. The",
             "studies cited by name (the EIDI study, Wang et al. 2018, the icebreaker study, the Poisson's-ratio",
             "study) are listed in docs/references.md, the formulas in docs/physics.md.", ""]
    names = [n for n in REGISTRY if any(k.startswith(n + "/") for k in store)]
    names += sorted({k.split("/")[0] for k in store} - set(names))
    lines.append("| case | variant | result | command |")
    lines.append("|---|---|---|---|")
    for n in names:
        for variant in ("full", "quick"):
            o = store.get(f"{n}/{variant}")
            if o:
                ok = all(c["passed"] for c in o["checks"])
                lines.append(f"| [{n}](#{n.replace('_', '-')}) | {variant} | {'PASS' if ok else 'FAIL'} | `{o['command']}` |")
    for n in names:
        entries = [store[f"{n}/{v}"] for v in ("full", "quick") if f"{n}/{v}" in store]
        lines += ["", f"## {n}", "", f"**{entries[0]['title']}**", ""]
        for o in entries:
            lines += [f"### {o['variant']} — `{o['command']}`", "", o["setup"], "",
                      "| quantity | measured | reference | tolerance | reference source | pass |",
                      "|---|---|---|---|---|---|"]
            for c in o["checks"]:
                tol = (f"{c['bound']} the reference" if c.get("bound") else
                       _fmt(c["tolerance"]) + (f" {c['unit']}" if c["absolute"] else "") if c["absolute"] else
                       f"{100 * c['tolerance']:.3g}%")
                lines.append(f"| {c['quantity']} | {_fmt(c['measured'])} {c['unit']} | {_fmt(c['reference'])} {c['unit']} | "
                             f"{tol} | {c['source']} | {'yes' if c['passed'] else '**no**'} |")
            if o.get("notes"):
                lines += ["", o["notes"]]
            if o.get("extra", {}).get("figure"):
                lines += ["", f"![{n} {o['variant']}]({o['extra']['figure']})"]
            lines += ["", f"<sub>{o['when']}, {o['machine']}, icepd {o['version']}, {o['seconds']:.1f} s</sub>"]
    return "\n".join(lines) + "\n"


def validate(names=None, quick=False, out=None, threads=0, stream=sys.stdout, runs=None) -> bool:
    """Run the cases `names` (all by default), write the markdown `out` (default docs/validation.md;
    its figures beside it, in figures/) and its JSON store; runs go to `runs` (default
    runs/validation)."""
    _load_cases()
    from .validation.structures import EXAMPLES
    if not EXAMPLES.is_dir():
        raise CaseError("icepd validate", None, f"needs the repository's examples/ folder, found neither beside the "
                                                f"package nor in {Path.cwd()}; run it from the repository root")
    names = _names(names, quick)
    out = Path(out or "docs/validation.md")
    store_path = out.with_suffix(".json")
    new = {}
    ok = True
    for n in names:
        with where(out.parent, runs or "runs/validation"):
            o = run_case(n, quick=quick, threads=threads)
        ok &= o.passed
        rec = asdict(o)
        rec["checks"] = [dict(asdict(c), passed=c.passed) for c in o.checks]
        rec["command"] = f"icepd validate {'--quick ' if quick else ''}{n}"
        rec["when"] = time.strftime("%Y-%m-%d")
        rec["machine"] = f"{platform.machine()} {machine()['cpu']}"
        rec["version"] = __version__
        new[f"{n}/{o.variant}"] = rec
        for c in o.checks:
            print(f"{'PASS' if c.passed else 'FAIL'}  {n} [{o.variant}]  {c.quantity}: {_fmt(c.measured)} "
                  f"vs {_fmt(c.reference)} {c.unit}", file=stream, flush=True)
        _store(out, store_path, new)  # after each case: a later case that fails keeps the finished ones
    return ok


def _store(out: Path, store_path: Path, new: dict):
    """Merge `new` results into the JSON store and rewrite the markdown."""
    from .run.atomic import write_text
    out.parent.mkdir(parents=True, exist_ok=True)
    # re-read just before writing, so that validations run side by side do not drop each other's results
    store = json.loads(store_path.read_text()) if store_path.exists() else {}
    store.update(new)
    write_text(store_path, json.dumps(store, indent=1, default=float) + "\n")
    write_text(out, markdown(store))
