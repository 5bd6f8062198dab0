"""The `icepd` command: run, sweep, geometry, check, bench, validate.

Exit status (case-format.md): 0 completed, 2 invalid case (one line), 3 simulation failed,
4 the run folder could not be written, 130 interrupted.
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path


def _threads(n):
    return 0 if n is None else n


class _Parser(argparse.ArgumentParser):
    """Bad command-line arguments are one line too (exit 2), pointing at --help for the usage."""

    def error(self, message):
        print(f"error: {self.prog}: {message} (see {self.prog} --help)", file=sys.stderr)
        sys.exit(2)


def _seconds(text):
    """`3600`, `90s`, `45m`, `12h` as seconds."""
    t = text.strip().lower()
    scale = {"s": 1.0, "m": 60.0, "h": 3600.0}.get(t[-1:], None)
    try:
        v = float(t[:-1] if scale else t) * (scale or 1.0)
    except ValueError:
        v = float("nan")
    if not v > 0 or v == float("inf"):
        raise argparse.ArgumentTypeError(f"must be a positive time in seconds, or with a unit (90m, 12h), not {text!r}")
    return v


def _count(text):
    """A --threads value: a whole number of at least 1."""
    try:
        n = int(text)
    except ValueError:
        n = 0
    if n < 1:
        raise argparse.ArgumentTypeError(f"{text!r} is not a thread count (a whole number, at least 1)")
    return n


def cmd_run(a):
    from pathlib import Path

    from .errors import CaseError
    from .run.lock import FolderBusy, FolderLock
    from .run.driver import clear_outputs

    try:
        return _run(a)
    except CaseError as e:
        # --overwrite asked for the previous run to go: an invalid case must not leave it looking
        # like this case's (case-format.md, exit 2); a folder another run holds is left to it
        if a.overwrite and not a.resume and a.out and Path(a.out).is_dir() and not isinstance(e, FolderBusy):
            try:
                with FolderLock(Path(a.out), e.file):
                    clear_outputs(Path(a.out))
            except (FolderBusy, OSError):
                pass  # held by another run, or unwritable: the refusal is the news
        raise


def _run(a):
    from .case import load
    from .model import step_count
    from .run.driver import run, stop_reason, stopped_early

    case = load(a.case)
    if a.resume:
        import json
        from pathlib import Path

        sp = Path(a.out) / "summary.json"
        try:
            done = json.loads(sp.read_text()) if sp.is_file() else {}
        except (OSError, ValueError):
            done = {}  # unreadable: the resume rewrites it
        done = done if isinstance(done, dict) else {}
        # another time.end goes on from the newest checkpoint (run() refuses one before it)
        if done.get("status") == "completed" and (step_count(case.end, done.get("dt") or 0.0) == done.get("steps")
                                                  or stopped_early(done, case)):
            print(f"{a.out} is already complete; nothing to resume")
            return 0
    res = run(case, out=a.out, threads=_threads(a.threads), progress=not a.quiet, overwrite=a.overwrite,
              resume=a.resume)
    s = res.summary
    print(f"completed: {s['particles']} particles, {s['bonds']} bonds, {s['steps']} steps in "
          f"{s['wall_seconds']:.1f} s ({s['bond_updates_per_second']:.3g} bond-updates/s) -> {a.out}")
    if s.get("stopped"):
        print(f"{stop_reason(s['stopped'])}, at t = {s['stopped']['time']:.6g} s")
    for name, st in case.structures.items():  # a moving structure that never touched anything is news
        if (any(st.velocity) or any(st.angular_velocity)) and not any(
                s["peaks"].get(f"{name}.{c}", 0.0) for c in ("fx", "fy", "fz", "mean_fx", "mean_fy", "mean_fz")):
            print(f"note: structure {name!r} moved but never touched a body (its force was zero throughout; "
                  "`icepd check` warns of this before a run)")
    return 0


def cmd_sweep(a):
    from .sweep import parse_quantity, parse_set, sweep

    params = [parse_set(t, a.case) for t in a.set]
    qs = [parse_quantity(t, a.case) for t in a.quantity] or None
    window = None
    if a.window:
        from .errors import CaseError

        try:
            window = [float(x) for x in a.window.split(",")]
        except ValueError:
            window = []
        if len(window) != 2 or not window[0] < window[1]:
            raise CaseError(a.case, None, f"--window {a.window!r}: expected T0,T1 with T0 < T1")
    rows = sweep(a.case, params, a.out, qs, window, a.zip, _threads(a.threads), not a.quiet)
    failed = [r for r in rows if r["status"] != "completed"]
    print(f"{len(rows)} variants ({len(failed)} failed) -> {a.out}/sweep.csv, {a.out}/sweep.png")
    for r in failed:
        print(f"{'error' if r['status'].startswith('invalid') else 'failed'}: variant {r['folder']}: "
              f"{r['status'].split(': ', 1)[1]}", file=sys.stderr)
    # exit status as for a run (case-format.md): 2 if a variant's case was refused, else 3 if one went unstable
    return 2 if any(r["status"].startswith("invalid") for r in failed) else 3 if failed else 0


def cmd_geometry(a):
    from pathlib import Path

    from .case import geometry, meshes
    from .errors import CaseError

    make, keys = geometry.GENERATORS[a.kind]
    args = {k: getattr(a, k) for k in keys if getattr(a, k) is not None}
    try:
        v, t = make(**args)
        v, t = meshes.check(v, t, a.kind)
    except (TypeError, ValueError, meshes.MeshError) as e:
        raise CaseError(a.kind, None, str(e)) from None
    meshes.write_stl(Path(a.out), v, t)
    if a.picture:
        geometry.picture(v, t, Path(a.picture), f"{a.kind}: " + ", ".join(f"{k} = {x:g}" for k, x in args.items()))
    lo, hi = v.min(axis=0), v.max(axis=0)
    print(f"{a.kind}: {len(t)} triangles, extent {hi - lo} m -> {a.out}")
    return 0


def cmd_check(a):
    from .case import load
    from .estimate import check_report

    from .checks import bending_remedy, duration
    from .errors import CaseError
    from .strength import fmt as strength_text

    case = load(a.case)
    rep = check_report(case, threads=_threads(a.threads), probe_model=not a.no_probe,
                       **({"wall_limit": a.wall_limit} if a.wall_limit else {}))
    if a.json:
        print(json.dumps(rep, indent=2))
    else:
        print(f"case          {a.case}" + (f"  ({case.title})" if case.title else ""))
        print(f"particles     {rep['particles']:,}")
        print(f"bonds         {rep['bonds']:,} (directed)")
        print(f"memory        {rep['memory_bytes'] / 2**20:,.1f} MiB (estimated peak)")
        print(f"stable dt     {rep['stable_dt']:.4e} s")
        if case.relaxation:
            sv = case.solver
            print(f"solver        dynamic relaxation: {rep['steps']:,} load steps of {rep['dt']:.4g} s pseudo-time, "
                  f"fictitious step {case.safety} x stable, tolerance {sv.tolerance:g}, at most "
                  f"{sv.max_iterations:,} iterations per load step")
            print(f"run time      ~{rep['iteration_seconds_estimate']:.3g} s per iteration at {rep['rate_estimate']:.3g} "
                  f"bond-updates/s ({rep['threads_used']} threads); the iterations per load step are known only as "
                  "it runs (docs/theory.md §16)")
        else:
            print(f"dt            {rep['dt']:.4e} s ({'given' if case.dt else f'safety {case.safety} x stable'})")
            print(f"steps         {rep['steps']:,}")
            e = rep["estimate"]
            if e:
                o = e["outputs"]
                print(f"run time      ~{duration(rep['run_seconds_estimate'])} ({rep['threads_used']} threads), from a "
                      f"probe of this model: build {e['build_seconds']:.3g} s, first step {e['first_step_seconds']:.3g} s, "
                      f"{e['step_seconds'] * 1e3:.3g} ms per step over {e['steps_timed']:,} steps, {o['rows']:,} rows, "
                      f"{o['frames']:,} frames x {e['frame_seconds']:.2g} s, {o['checkpoints']:,} checkpoints x "
                      f"{e['checkpoint_seconds']:.2g} s, plots {e['plots_seconds']:.2g} s")
            else:
                print(f"run time      ~{duration(rep['run_seconds_estimate'])} at {rep['rate_estimate']:.3g} bond-updates/s "
                      f"({rep['threads_used']} threads; {rep['estimate_basis']})")
            if case.solver.viscous_damping or case.solver.local_damping:
                print(f"damping       viscous {case.solver.viscous_damping:g} 1/s, local {case.solver.local_damping:g} "
                      "(not in the history's energies: docs/theory.md §16b)")
        if case.stop:
            st = case.stop
            print(f"stop          when |{st.column}| falls below {st.below:g} of its peak"
                  + (f", from t = {st.after:g} s" if st.after else "") + " (time.stop, judged at each history row)")
        for name, b in rep["bodies"].items():
            mat = case.materials[case.bodies[name].material]
            at_face = (mat.flexural_failure == "surface" and b["critical_stretch"] is not None
                       and b["critical_stretch"] < mat.flexural_strength / mat.youngs_modulus)
            fail = (f"s0 = {b['critical_stretch']:.4g}" + (f" as the kernels' first test, {mat.flexural_strength / mat.youngs_modulus:.4g} "
                                                            "held (flexural_failure = \"surface\", docs/theory.md §6b)"
                                                            if at_face else "")
                    if b["critical_stretch"] is not None
                    else f"w_c = {b['critical_bond_energy']:.4g} J/m^6 (energy criterion)"
                    if b.get("critical_bond_energy") is not None else "no bond failure")
            print(f"body {name}: {b['particles']:,} particles, {b['bonds']:,} bonds, horizon {b['horizon']:.4g} m, "
                  f"c = {b['bond_constant']:.4g}, {fail}")
            print(f"  mass {b['mass']:.4g} kg; strength at this spacing: {strength_text(b['strength'])} "
                  "(docs/theory.md §9b)")
            if b["plate_moduli"] is not None and b["slender"]:  # how a plate or beam bends
                remedy = bending_remedy(case, name)
                print(f"  {_bending_note(b['layers'], b['plate_moduli'], case.bodies[name].thin, remedy)}")
                for key in b["held_at_particles"]:
                    print(f"  {key} holds it at its particles' centres, {case.bodies[name].spacing / 2 * 1e3:.3g} mm "
                          "behind its region's face, where a clamped beam bends as one that much longer; "
                          "at_face = true holds it at the face (docs/theory.md §6d)")
            m = case.materials[case.bodies[name].material]
            if m.compressive_strength is not None:
                print(f"  {_compressive_note(m)}")
        if any(rep["gravity"]):
            print(f"gravity       {rep['gravity']} m/s^2 on every body")
        for name, w in rep["water"].items():
            print(f"water: body {name}, {_afloat_note(w)}")
        for name, c in rep["interfaces"].items():
            print(f"interface {name}: {c['tensile_bonds']:,} tensile and {c['shear_bonds']:,} shear bonds over "
                  f"{c['area']:.4g} m², critical stretch {c['tensile_critical_stretch']:.4g} (tensile), "
                  f"{c['shear_critical_stretch']:.4g} (shear)")
        for w in rep["warnings"]:
            print(f"warning: {Path(a.case).name}: {w['key']}: {w['message']}")
    if rep["warnings"] and a.strict:
        w = rep["warnings"][0]
        more = f" (and {len(rep['warnings']) - 1} more warning(s))" if len(rep["warnings"]) > 1 else ""
        raise CaseError(Path(a.case).name, w["key"], w["message"] + more + "; --strict makes warnings errors")
    return 0


def _compressive_note(m):
    """The compressive strength a material is given, and its rate law (docs/theory.md §15)."""
    sc, r = m.compressive_strength, m.compressive_strength_rate
    out = f"compressive strength {sc / 1e6:.4g} MPa: bonds break at s < -{sc / m.youngs_modulus:.4g}"
    if r:
        at = lambda rate: sc * (rate / r["reference_rate"]) ** r["exponent"] / 1e6  # noqa: E731
        out += (f" at {r['reference_rate']:g} 1/s, rising as (rate/{r['reference_rate']:g})^{r['exponent']:g}: "
                f"{at(r['lowest_rate']):.4g} MPa at {r['lowest_rate']:g} 1/s to {at(r['highest_rate']):.4g} MPa at "
                f"{r['highest_rate']:g} 1/s (held beyond)")
    return out


def _afloat_note(w):
    """Where a body in the water floats at rest (the engine's model/afloat.rs), against where it is placed."""
    m = f"mass {w['mass']:.4g} kg, submerged {w['submerged_volume']:.4g} m^3 as placed"
    s = w["rest_shift"]
    if s is None:
        return m + ": denser than the water, it sinks"
    if abs(s) < 1e-3 * w["spacing"]:
        return m + f": at rest as placed (within {abs(s):.2g} m)"
    return (m + f", {w['submerged_volume_at_rest']:.4g} m^3 at rest: it floats at rest {abs(s):.4g} m "
            f"{'higher' if s > 0 else 'lower'} than placed and will heave from there")


def _bending_note(layers, moduli, thin, remedy):
    """How a body `layers` thick bends (docs/theory.md §6b): the plate moduli the engine computed."""
    m, b = moduli
    s = (f"{layers} layer{'s' if layers > 1 else ''} through its thinnest dimension: as a plate it has "
         f"{b:.2f}x the continuum's bending and {m:.2f}x its membrane stiffness")
    if thin and layers == 1:
        return s + (" (thin = true: bending pairs; one layer's bonds do not stretch in bending, so it cracks "
                    "through its thickness only in membrane tension, docs/theory.md §6c)")
    if thin and layers == 2:
        return s + (" (thin = true, with bending pairs; its flexural strength holds under loads across its "
                    "thickness, but a moment that enters as forces along its plane breaks it early: at 0.92 of it "
                    "over a 60 mm load zone, docs/theory.md §6c)")
    if thin:
        return s + " (thin = true)"
    return s + "; " + remedy if abs(b - 1) > 0.05 else s


def cmd_bench(a):
    from .bench import bench

    res = bench(quick=a.quick, threads=a.threads, progress=not a.json)
    if a.json:
        print(json.dumps(res, indent=2))
    return 0


def cmd_validate(a):
    from .validate import validate

    ok = validate(a.names, quick=a.quick, out=a.output, threads=_threads(a.threads), runs=a.runs)
    return 0 if ok else 1


def main(argv=None):
    from . import restore_signals

    restore_signals()
    try:
        return _main(argv)
    except KeyboardInterrupt:  # while loading or parsing, before a command runs
        print("interrupted", file=sys.stderr)
        return 130


def _main(argv):
    p = _Parser(prog="icepd", description="Peridynamics for ice fracture and ice-structure interaction")
    p.add_argument("--version", action="store_true", help="print the version and exit")
    sub = p.add_subparsers(dest="cmd")
    r = sub.add_parser("run", help="run a case into a run folder")
    r.add_argument("case")
    r.add_argument("--out", required=True, help="run folder to write")
    r.add_argument("--threads", type=_count, help="worker threads (default: all cores)")
    r.add_argument("--overwrite", action="store_true", help="replace the outputs of a previous run in --out")
    r.add_argument("--quiet", action="store_true", help="no progress bar")
    r.add_argument("--resume", action="store_true", help="continue from the newest valid checkpoint in --out")
    w = sub.add_parser("sweep", help="run variants of a case over parameter values and tabulate results")
    w.add_argument("case")
    w.add_argument("--set", action="append", required=True, metavar="KEY=V1,V2,...",
                   help="dotted case key (list items as name[i]) and its values; repeat for a grid")
    w.add_argument("--zip", action="store_true", help="vary the --set keys together instead of as a grid")
    w.add_argument("--quantity", action="append", default=[], metavar="COLUMN[:STAT]",
                   help="history column and statistic (mean, max, min, peak, final, rms; default mean)")
    w.add_argument("--window", help="T0,T1: statistics over this time window only (s)")
    w.add_argument("--out", required=True, help="folder for the variants' run folders and the table")
    w.add_argument("--threads", type=_count)
    w.add_argument("--quiet", action="store_true")
    g = sub.add_parser("geometry", help="write a generated hull or propeller as STL (docs/geometry.md)")
    gs = g.add_subparsers(dest="kind", required=True)
    from .case.geometry import GENERATORS

    for kind, (_, keys) in GENERATORS.items():
        q = gs.add_parser(kind)
        for k, d in keys.items():
            typ = int if k == "blades" else float
            req = d is None and k not in ("depth", "hub_length")
            q.add_argument(f"--{k}", type=typ, required=req, default=None,
                           help="required" if req else f"default {d}" if d is not None else "derived")
        q.add_argument("--out", required=True, help="STL file to write")
        q.add_argument("--picture", help="PNG with four views")
    c = sub.add_parser("check", help="validate a case and print its size, time step and cost")
    c.add_argument("case")
    c.add_argument("--json", action="store_true")
    c.add_argument("--threads", type=_count)
    c.add_argument("--strict", action="store_true", help="treat warnings as errors (exit 2)")
    c.add_argument("--no-probe", action="store_true",
                   help="estimate the run time from a small block's bond rate instead of building the model")
    c.add_argument("--wall-limit", type=_seconds, default=None, metavar="TIME",
                   help="warn when the run would take longer (seconds, or with a unit: 90m, 12h; default 12h)")
    b = sub.add_parser("bench", help="time the PMB step on standard ice blocks")
    b.add_argument("--json", action="store_true")
    b.add_argument("--quick", action="store_true", help="the smallest block only")
    b.add_argument("--threads", type=_count, nargs="*", help="thread counts (default: 1 and all cores)")
    v = sub.add_parser("validate", help="run registered validation cases and write docs/validation.md")
    v.add_argument("names", nargs="*", help="cases to run (default: all)")
    v.add_argument("--quick", action="store_true", help="coarse variants that fit in CI")
    v.add_argument("--output", default=None,
                   help="markdown file to write, its JSON store and figures/ beside it (default docs/validation.md)")
    v.add_argument("--runs", default=None, help="folder for the validation runs (default runs/validation)")
    v.add_argument("--threads", type=_count)
    a = p.parse_args(argv)
    if a.version:
        from . import __version__

        print(f"icepd {__version__}")
        return 0
    if a.cmd is None:
        p.print_help()
        return 2
    from .errors import CaseError, OutputError, SimulationFailed

    try:
        return {"run": cmd_run, "sweep": cmd_sweep, "geometry": cmd_geometry, "check": cmd_check, "bench": cmd_bench, "validate": cmd_validate}[a.cmd](a)
    except CaseError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    except SimulationFailed as e:
        print(f"failed: {e}", file=sys.stderr)
        return 3
    except OutputError as e:
        print(f"failed: {e}", file=sys.stderr)
        return 4
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:
        # the reader went away (`icepd check CASE | head`): stop quietly, as Unix tools do
        import os
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 141


if __name__ == "__main__":
    sys.exit(main())
