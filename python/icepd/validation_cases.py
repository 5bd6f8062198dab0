"""The registered validation cases (see icepd.validate). Each returns (setup text, checks, notes, extra)."""
from __future__ import annotations

import math

import numpy as np

from .case import from_dict
from .model import build
from .validate import Check, register

ICE = {"model": "pmb", "density": 900.0, "youngs_modulus": 7.0e9}


def _case(size, dx, material=None, end=1.0, extra=None, horizon=3.015):
    c = {"time": {"end": end}, "materials": {"ice": dict(ICE, **(material or {"critical_stretch": 1.0}))},
         "bodies": {"b": {"material": "ice", "spacing": dx, "horizon": horizon,
                          "shape": {"box": {"min": [0.0, 0.0, 0.0], "max": list(size)}}}}}
    c.update(extra or {})
    return from_dict(c)


@register("critical_stretch", "Critical stretch from fracture energy (seed 001 parameters)")
def critical_stretch(quick=False, threads=0):
    from .model import derived

    case = _case((0.1, 0.1, 0.1), 0.004, {"fracture_energy": 30.0})
    s0 = derived(case)[0].critical_stretch
    # the failure test vector: a block under uniform isotropic stretch s breaks every bond iff s > s0
    broken = {}
    for f in (0.99, 1.01):
        model = build(_case((0.04, 0.04, 0.04), 0.004, {"fracture_energy": 30.0}), threads)
        sim = model.sim
        x = sim.reference_positions()
        # one step of a homogeneous dilatation carries every bond to stretch f*s0 exactly as dt -> 0;
        # a velocity field u' = r (x - xc) over dt gives s = r dt
        sim.dt = model.dt
        sim.set_velocities(f * s0 / sim.dt * (x - x.mean(axis=0)))
        sim.advance(1)
        broken[f] = sim.observe()["broken_bond_fraction"]
    setup = ("E = 7 GPa, ν = 0.25, G0 = 30 J/m², Δx = 4 mm, δ = 3 Δx (physics.md §2 formula "
             f"s0 = sqrt(5 G0 / (9 k δ)); at the usual δ = 3.015 Δx it is {s0:.4e}). Failure test vector: a 10³ block given a homogeneous dilatation "
             "velocity that carries every bond to 0.99 s0 or 1.01 s0 within one step.")
    s0_3 = derived(_case((0.1,) * 3, 0.004, {"fracture_energy": 30.0}, horizon=3.0))[0].critical_stretch
    checks = [Check("s0 at δ = 3 Δx = 12 mm", s0_3, 5.455e-4, 0.001, "seed 001 (physics.md §2 test vector)"),
              Check("broken fraction at 0.99 s0", broken[0.99], 0.0, 0.0, "no bond may break", absolute=True),
              Check("broken fraction at 1.01 s0", broken[1.01], 1.0, 0.0, "every bond must break", absolute=True)]
    return setup, checks, "", {}


def _interior(x, lo, hi, margin):
    return np.all((x > np.array(lo) + margin) & (x < np.array(hi) - margin), axis=1)


@register("elastic_modulus", "Young's modulus from an ice bar in uniaxial tension")
def elastic_modulus(quick=False, threads=0):
    dx = 0.0025 if quick else 0.00125
    size = (0.1, 0.03, 0.03)
    E, nu = ICE["youngs_modulus"], 0.25
    xc = np.array(size) / 2
    rate = 1.0  # 1/s axial strain rate; lateral rates -ν times that (uniaxial stress)
    nx = round(size[0] / dx)
    layers = [0, 1, nx - 2, nx - 1]  # two end layers each side, driven in x at the affine velocity
    bcs = []
    for i in layers:
        xi = (i + 0.5) * dx
        bcs.append({"name": f"end{i}", "body": "b", "velocity": {"x": rate * (xi - xc[0])},
                    "region": {"box": {"min": [xi - 0.25 * dx, -1, -1], "max": [xi + 0.25 * dx, 1, 1]}}})
    e_bar_corrected = None
    for corrected in (True, False):  # the uncorrected run is the one measured below
        case = _case(size, dx, extra={"boundaries": bcs})
        case.bodies["b"].surface_correction = corrected
        model = build(case, threads)
        sim = model.sim
        x = sim.reference_positions()
        v = (x - xc) * np.array([rate, -nu * rate, -nu * rate])
        sim.set_velocities(v)
        t_end = 1.0e-4
        sim.advance(int(round(t_end / model.dt)))
        if corrected:
            u = sim.displacements()
            mid = np.abs(x[:, 0] - xc[0]) < 0.25 * size[0]  # whole sections of the middle half
            ex = np.polyfit(x[mid, 0], u[mid, 0], 1)[0]
            r = sim.observe()["reactions"]
            e_bar_corrected = -(r[0][0] + r[1][0]) / (size[1] * size[2]) / ex
    u = sim.displacements()
    inner = _interior(x, (0, 0, 0), size, 3.015 * dx + dx)
    eps = [np.polyfit(x[inner, k], u[inner, k], 1)[0] for k in range(3)]
    w = sim.energy_density()[inner].mean()
    lam = mu = E / 2.5  # ν = 1/4
    w_unit = 0.5 * lam * sum(eps) ** 2 + mu * sum(e * e for e in eps)  # W at E = 1·(E/E)
    e_int = E * w / w_unit
    # whole-bar effective modulus from the end reaction (includes the softer surface layer)
    obs = sim.observe()
    force = -sum(obs["reactions"][k][0] for k in (0, 1))  # pull on the left end layers
    mid = np.abs(x[:, 0] - xc[0]) < 0.25 * size[0]
    e_bar = force / (size[1] * size[2]) / np.polyfit(x[mid, 0], u[mid, 0], 1)[0]
    setup = (f"Free PMB ice bar {size[0]*1e3:.0f} x {size[1]*1e3:.0f} x {size[2]*1e3:.0f} mm, Δx = {dx*1e3:g} mm, "
             f"δ = 3.015 Δx, E = 7 GPa, ρ = 900 kg/m³, {sim.particles} particles; the two end layers on each side "
             "are driven axially at the affine velocity of an axial strain rate of 1/s (lateral faces free), "
             "starting from the matching uniaxial-stress velocity field, for 0.1 ms; "
             "strains from linear fits of the interior displacements, E from the mean strain energy density "
             "of interior particles (more than δ + Δx from every face): E = W / W(ε; E = 1).")
    checks = [Check("E (interior)", e_int, E, 0.03, "input (analytical)", unit="Pa"),
              Check("lateral/axial strain −ε_y/ε_x", -eps[1] / eps[0], nu, 0.10,
                    "ν = 1/4 of PMB (the cubic lattice family predicts 0.269 along its axes)")]
    notes = (f"Axial strain reached {eps[0]:.3e}. The end reaction over the full cross-section gives an effective modulus of "
             f"{e_bar:.4e} Pa ({100*(e_bar/E-1):+.1f}%): particles within δ of a free surface miss bonds and are "
             "softer (the PD surface effect, physics.md §6). With `surface_correction = true` the same bar's "
             f"end reaction gives {e_bar_corrected:.4e} Pa ({100*(e_bar_corrected/E-1):+.1f}%).")
    return setup, checks, notes, {"E_bar": e_bar, "E_bar_corrected": e_bar_corrected}


def _pulse_speed(case, L, dx, tau, c0, threads):
    """Speed of a velocity pulse: a straight-line fit of the half-maximum arrival times (rising edge,
    interpolated) at four cross-sections, read before the reflection from the far end arrives."""
    model = build(case, threads)
    sim = model.sim
    x = sim.reference_positions()
    xs = [(i + 0.5) * dx for i in np.linspace(0.2, 0.65, 4).__mul__(L / dx).astype(int)]
    st = [np.abs(x[:, 0] - s) < 0.25 * dx for s in xs]
    ts, vs = [], [[] for _ in xs]
    for _ in range(int((0.7 * L / c0 + tau) / model.dt)):
        sim.advance(1)
        v = sim.velocities()[:, 0]
        ts.append(sim.time)
        for k in range(len(xs)):
            vs[k].append(v[st[k]].mean())
    ts = np.array(ts)
    arrivals = []
    for a in vs:
        a = np.array(a)
        h = 0.5 * a.max()
        i = int(np.argmax(a > h))
        arrivals.append(ts[i - 1] + (h - a[i - 1]) / (a[i] - a[i - 1]) * (ts[i] - ts[i - 1]))
    return float(np.polyfit(arrivals, xs, 1)[0]), sim.particles, xs


@register("wave_speed", "Longitudinal wave speed in a thin ice bar")
def wave_speed(quick=False, threads=0):
    # a bar 16 (quick) or 24 spacings wide and 200 long; the pulse is about four widths long, so
    # thin-bar theory holds (lateral inertia and PD dispersion below 1%, docs/theory.md)
    dx = 0.002
    cells = 16 if quick else 24
    L, b = 200 * dx, cells * dx
    E, rho = ICE["youngs_modulus"], ICE["density"]
    c0 = math.sqrt(E / rho)
    c_p = math.sqrt(1.2 * E / rho)  # P wave (uniaxial strain), M = E(1-ν)/((1+ν)(1-2ν)) at ν = 1/4
    tau = 4 * b / c0
    speeds = {}
    for mode, corrected in (("bar", True), ("bar", False), ("strain", False)):
        bcs = [{"body": "b", "region": {"box": {"min": [-1, -1, -1], "max": [2 * dx, 1, 1]}},
                "velocity": {"x": 0.1}, "time": {"half_sine": {"duration": tau}}}]
        if mode == "strain":
            bcs.append({"body": "b", "region": {"box": {"min": [-1, -1, -1], "max": [1, 1, 1]}}, "fixed": ["y", "z"]})
        case = _case((L, b, b), dx, extra={"boundaries": bcs})
        case.bodies["b"].surface_correction = corrected
        speeds[mode, corrected], n, xa = _pulse_speed(case, L, dx, tau, c0, threads)
    setup = (f"PMB ice bar {L*1e3:.0f} x {b*1e3:.0f} x {b*1e3:.0f} mm, Δx = {dx*1e3:g} mm, δ = 3.015 Δx, "
             f"{n} particles; the end x < 2Δx is given a half-sine axial velocity pulse of "
             f"{tau*1e6:.1f} µs (about {c0*tau*1e3:.0f} mm long); speed from a straight-line fit of the "
             f"half-maximum arrival times of the mean axial velocity of four cross-sections between "
             f"x = {xa[0]*1e3:.0f} and {xa[-1]*1e3:.0f} mm. Run three times: the free bar (uniaxial stress) "
             "with and without `surface_correction`, and the bar with every particle held laterally "
             "(uniaxial strain).")
    checks = [Check("bar wave speed, surface correction on", speeds["bar", True], c0, 0.05,
                    "sqrt(E/ρ) (thin-bar theory)", unit="m/s"),
              Check("P-wave speed, lateral motion held", speeds["strain", False], c_p, 0.05,
                    "sqrt(M/ρ), M = 1.2 E at ν = 1/4", unit="m/s")]
    plain = speeds["bar", False]
    notes = (f"Without the surface correction the free bar carries the wave at {plain:.0f} m/s "
             f"({100*(plain/c0-1):+.1f}% against sqrt(E/ρ)): particles within δ of the four free faces miss "
             "bonds, so the section is softer than E (see elastic_modulus). The held bar has free lateral "
             "faces too but no lateral strain; its bulk modulus C11 is 4% above the continuum's on the "
             "calibrated cubic lattice (docs/theory.md §2).")
    return setup, checks, notes, {"plain_bar": plain}


@register("energy_conservation", "Total energy drift over 10,000 steps without failure")
def energy_conservation(quick=False, threads=0):
    n = 10 if quick else 16
    dx = 0.002
    L = n * dx
    model = build(_case((L, L, L), dx), threads)
    sim = model.sim
    x = sim.reference_positions()
    amp = 0.05  # m/s: a standing-wave velocity field, strains ~1e-5
    v = np.zeros_like(x)
    v[:, 0] = amp * np.sin(math.pi * x[:, 0] / L)
    v[:, 1] = amp * np.sin(math.pi * x[:, 2] / L)
    v -= v.mean(axis=0)
    sim.set_velocities(v)
    es = []
    for _ in range(1000):
        o = sim.observe()
        es.append(o["kinetic_energy"] + o["strain_energy"])
        sim.advance(10)
    o = sim.observe()
    es.append(o["kinetic_energy"] + o["strain_energy"])
    es = np.array(es)
    w = len(es) // 10
    drift = abs(es[-w:].mean() - es[:w].mean()) / es[0]
    fluct = np.abs(es - es[0]).max() / es[0]
    setup = (f"Free PMB ice cube of {n}³ particles, Δx = 2 mm, given a standing-wave velocity field "
             f"(lowest modes); automatic dt (safety 0.7), {sim.step} steps; energy = kinetic + strain, "
             "sampled every 10 steps. Drift = change of the mean energy between the first and the last tenth "
             "of the run; the fluctuation (velocity Verlet's bounded O(dt²) energy error) is reported too.")
    checks = [Check("relative energy drift", float(drift), 0.0, 0.005, "< 0.5% (issue 2)", absolute=True),
              Check("broken bonds", o["broken_bond_fraction"], 0.0, 0.0, "none (s0 = 1)", absolute=True)]
    notes = f"Largest deviation from the initial energy at any sample: {100 * fluct:.3f}% (bounded, not growing)."
    return setup, checks, notes, {"fluctuation": float(fluct)}


@register("momentum", "Momentum conservation without external force, with fracture")
def momentum(quick=False, threads=0):
    n = 10 if quick else 20
    dx = 0.002
    L = n * dx
    model = build(_case((L, L, L), dx, {"critical_stretch": 2.0e-4}), threads)
    sim = model.sim
    rng = np.random.default_rng(7)
    v = rng.normal(0.0, 1.0, size=(sim.particles, 3))
    v += np.array([3.0, -1.0, 0.5])  # a net drift
    sim.set_velocities(v)
    p0 = np.array(sim.momentum())
    mv = float((900.0 * dx**3 * np.linalg.norm(v, axis=1)).sum())
    sim.advance(500)
    p1 = np.array(sim.momentum())
    broken = sim.observe()["broken_bond_fraction"]
    setup = (f"Free PMB ice cube of {n}³ particles with random velocities (σ = 1 m/s) plus a drift, "
             f"s0 = 2e-4 so bonds break; 500 steps.")
    checks = [Check("|Δp| / Σ m|v|", float(np.linalg.norm(p1 - p0) / mv), 0.0, 1e-12, "round-off", absolute=True)]
    notes = f"Broken bond fraction at the end: {broken:.3f}."
    return setup, checks, notes, {}
