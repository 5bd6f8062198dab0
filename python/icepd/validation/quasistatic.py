"""Quasi-static validations (issue 28, docs/theory.md §16): a cantilever under a tip load and a
simply supported beam under a mid-span load, solved by dynamic relaxation and by an explicit run
brought to rest by viscous damping, against each other and against Timoshenko beam theory."""
from __future__ import annotations

import copy
import math
import time

import numpy as np

from ..case import from_dict
from ..model import build
from ..validate import Check, register

E, RHO, NU = 9.0e9, 900.0, 0.25  # PMB: ν = 1/4
F = 100.0  # N
KAPPA = 5.0 / 6.0  # rectangular section
# How much softer than beam theory a 5-8 layer PMB beam with `thin = true` may be: its free side faces
# are not corrected (thin.rs corrects plates through their thickness; issue 24 owns the rest). Both
# solvers see the same lattice, so this bounds the lattice, not the relaxation.
LATTICE_MARGIN = 0.30


def _beam(kind, dx, solver):
    """A 0.5 x 0.05 x 0.05 m ice beam: a cantilever clamped over its first two layers with `F` on its
    last layer, or simply supported on its bottom edges with `F` on the two mid-span columns of its
    top layer (pinned left, roller right)."""
    L, b = 0.5, 0.05
    box = lambda lo, hi: {"box": {"min": lo, "max": hi}}  # noqa: E731
    if kind == "cantilever":
        bcs = [{"name": "support", "body": "beam", "region": box([-1, -1, -1], [2 * dx, 1, 1]), "fixed": ["x", "y", "z"]}]
        load_region = box([L - dx, -1, -1], [1, 1, 1])
    else:
        bcs = [{"name": "support", "body": "beam", "region": box([-1, -1, -1], [dx, 1, dx]), "fixed": ["x", "y", "z"]},
               {"name": "roller", "body": "beam", "region": box([L - dx, -1, -1], [1, 1, dx]), "fixed": ["z"]}]
        load_region = box([0.5 * L - dx, -1, b - dx], [0.5 * L + dx, 1, 1])
    raw = {"time": {"end": 1.0},
           "materials": {"ice": {"model": "pmb", "density": RHO, "youngs_modulus": E, "critical_stretch": 1.0}},
           "bodies": {"beam": {"material": "ice", "spacing": dx, "horizon": 3.015, "thin": True,
                               "shape": box([0.0, 0.0, 0.0], [L, b, b])}},
           "boundaries": bcs,
           "loads": [{"name": "load", "body": "beam", "region": load_region, "force": [0.0, 0.0, -F]}],
           "solver": solver, "output": {"fragments": False}}
    return raw


def _theory(kind, dx):
    """Timoshenko deflection under the load (m): cantilever from the clamp's face to the load's centroid,
    simply supported between the support lines."""
    L, b = 0.5, 0.05
    inertia, area, shear = b ** 4 / 12, b * b, E / (2 * (1 + NU))
    if kind == "cantilever":
        span = L - 0.5 * dx - 2 * dx
        return F * span ** 3 / (3 * E * inertia) + F * span / (KAPPA * shear * area), span
    span = L - dx
    return F * span ** 3 / (48 * E * inertia) + F * span / (4 * KAPPA * shear * area), span


def _deflection(m, kind, dx):
    """Mean downward displacement of the load's section: the tip layer, or the two mid-span columns."""
    x, u = m.sim.reference_positions(), m.sim.displacements()
    sel = x[:, 0] > 0.5 - dx if kind == "cantilever" else np.abs(x[:, 0] - 0.25) < dx
    return -float(u[sel, 2].mean())


def _relaxed(kind, dx, threads):
    t0 = time.perf_counter()
    m = build(from_dict(_beam(kind, dx, {"kind": "dynamic_relaxation", "load_steps": 1, "tolerance": 1e-6})), threads)
    m.sim.advance(1)
    return _deflection(m, kind, dx), m, time.perf_counter() - t0


def _explicit(kind, dx, threads, delta):
    """The explicit run brought to rest: viscous damping at twice the lowest frequency, estimated from the
    relaxed stiffness F/δ and the Rayleigh mass of the mode (33/140 of the beam beyond the clamp for
    the cantilever, 17/35 for the simply supported beam); run for 40/ω; (deflection, its change over the
    last tenth of the run, model, wall s)."""
    t0 = time.perf_counter()
    mass = RHO * 0.5 * 0.05 * 0.05
    omega = math.sqrt(F / delta / ((33 / 140 if kind == "cantilever" else 17 / 35) * mass))
    raw = _beam(kind, dx, {"kind": "explicit", "viscous_damping": 2 * omega})
    raw["time"]["end"] = 40 / omega
    m = build(from_dict(copy.deepcopy(raw)), threads)
    m.sim.advance(int(0.9 * m.steps))
    before = _deflection(m, kind, dx)
    m.sim.advance(m.steps - m.sim.step)
    after = _deflection(m, kind, dx)
    return after, abs(after - before) / after, m, time.perf_counter() - t0, omega


@register("beam_deflection_relaxed", "Cantilever and simply supported ice beams by dynamic relaxation (issue 28)")
def beam_deflection_relaxed(quick=False, threads=0):
    dx = 0.01 if quick else 0.00625
    checks, notes = [], []
    for kind in ("cantilever", "simply supported"):
        d_dr, m, w_dr = _relaxed(kind, dx, threads)
        d_ex, drift, _, w_ex, omega = _explicit(kind, dx, threads, d_dr)
        theory, span = _theory(kind, dx)
        reaction = sum(np.asarray(r)[2] for r in m.sim.observe()["reactions"])
        checks += [Check(f"{kind}: relaxed / explicit deflection", d_dr / d_ex, 1.0, 0.03,
                         "issue 28: within 3% of the converged explicit answer"),
                   Check(f"{kind}: relaxed deflection / Timoshenko", d_dr / theory, 1.0, LATTICE_MARGIN,
                         f"beam theory over {span:.4g} m, within the lattice's margin at 5-8 layers (issue 24)")]
        notes.append(f"{kind}: relaxed {d_dr * 1e3:.5f} mm ({m.sim.relaxed[0]:,} iterations, {w_dr:.1f} s, reactions "
                     f"{reaction:.4f} N of {F:g}), explicit {d_ex * 1e3:.5f} mm (α = {2 * omega:.4g} 1/s, its last "
                     f"tenth changed it by {drift:.1e}, {w_ex:.1f} s), Timoshenko {theory * 1e3:.5f} mm.")
    setup = (f"An ice beam 0.5 x 0.05 x 0.05 m, E = 9 GPa, PMB (ν = 1/4), Δx = {dx * 1e3:g} mm "
             f"({round(0.05 / dx)} layers, `thin = true`), {F:g} N: a cantilever clamped over two layers with the "
             "load on its last layer, and a beam on its bottom edges (pinned left, roller right) with the load on "
             "the two mid-span columns of its top layer. Dynamic relaxation in one load step to tolerance 1e-6; "
             "the explicit answer is the same case run with viscous damping 2ω₁ for 40/ω₁. Deflection: the mean "
             "vertical displacement of the loaded section (tip layer; the two mid-span columns, all layers). "
             "Timoshenko: F L³/(3EI) + F L/(κGA), F L³/(48EI) + F L/(4κGA), κ = 5/6.")
    return setup, checks, " ".join(notes), {}


def _pulled_cantilever(dx, solver, end):
    """The cantilever of `_beam` with its last layer pushed down at 10 mm/s instead of loaded."""
    raw = _beam("cantilever", dx, solver)
    raw.pop("loads")
    raw["boundaries"].append({"name": "tip", "body": "beam", "region": {"box": {"min": [0.5 - dx, -1, -1],
                                                                                "max": [1, 1, 1]}},
                              "velocity": {"z": -0.01}})
    raw["time"]["end"] = end
    return raw


def _tip_force(raw, threads, samples):
    """(time, force on the tip boundary along −z) sampled `samples` times over the run."""
    m = build(from_dict(copy.deepcopy(raw)), threads)
    t, f = [], []
    every = max(1, m.steps // samples)
    while m.sim.step < m.steps:
        m.sim.advance(min(every, m.steps - m.sim.step))
        t.append(m.sim.time)
        f.append(-m.sim.observe()["reactions"][1][2])
    return np.array(t), np.array(f)


@register("cantilever_ringing", "A cantilever pushed at 10 mm/s: explicit undamped, damped, and relaxed (issue 28)")
def cantilever_ringing(quick=False, threads=0):
    dx, end = 0.01, 0.05 if quick else 0.1
    t_dr, f_dr = _tip_force(_pulled_cantilever(dx, {"kind": "dynamic_relaxation", "load_steps": 10,
                                                     "tolerance": 1e-5}, end), threads, 10)
    k = np.polyfit(t_dr, f_dr, 1)[0]  # N/s of the static response: the relaxed force is linear in t
    runs = {"undamped": {"kind": "explicit"}, "local 0.5": {"kind": "explicit", "local_damping": 0.5}}
    checks, notes = [], []
    spread = {}
    for name, solver in runs.items():
        t, f = _tip_force(_pulled_cantilever(dx, solver, end), threads, 400)
        late = t > 0.5 * end
        dev = f[late] - k * t[late]
        spread[name] = float(np.ptp(dev))
        notes.append(f"{name}: force {f[late].min():.1f} to {f[late].max():.1f} N over the second half "
                     f"(static {k * t[late][0]:.1f} to {k * end:.1f} N), mean offset {dev.mean():+.2f} N.")
        if name != "undamped":
            checks.append(Check(f"{name}: mean force / relaxed force, second half", float(f[late].mean() /
                                (k * t[late]).mean()), 1.0, 0.03, "the relaxed (static) answer"))
    checks.append(Check("damped / undamped ringing (peak to peak about the static line)",
                        spread["local 0.5"] / spread["undamped"], 0.1, 0.0, "issue 28: no ringing", bound="at most"))
    setup = (f"The cantilever of `beam_deflection_relaxed` (Δx = {dx * 1e3:g} mm), its last layer pushed down at "
             f"10 mm/s from rest for {end * 1e3:g} ms: explicit undamped, explicit with `local_damping = 0.5`, "
             f"and by dynamic relaxation in 10 load steps (the static line, {k:.4g} N/s). The force is the tip "
             "boundary's reaction.")
    notes.append(f"Relaxed: {f_dr[-1]:.2f} N at {end * 1e3:g} ms.")
    return setup, checks, " ".join(notes), {}
