"""The registered validation cases (see icepd.validate). Each returns (setup text, checks, notes, extra)."""
from __future__ import annotations

import math
import time

import numpy as np

from ..case import from_dict
from ..model import build
from ..validate import Check, figure, register

ICE = {"model": "pmb", "density": 900.0, "youngs_modulus": 7.0e9}


def _case(size, dx, material=None, end=1.0, extra=None, horizon=3.015):
    c = {"time": {"end": end}, "materials": {"ice": dict(ICE, **(material or {"critical_stretch": 1.0}))},
         "bodies": {"b": {"material": "ice", "spacing": dx, "horizon": horizon,
                          "shape": {"box": {"min": [0.0, 0.0, 0.0], "max": list(size)}}}}}
    c.update(extra or {})
    return from_dict(c)


@register("critical_stretch", "Critical stretch from fracture energy (Wang et al. 2018 parameters)")
def critical_stretch(quick=False, threads=0):
    from ..model import derived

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
    setup = ("E = 7 GPa, ν = 0.25, G0 = 30 J/m², Δx = 4 mm, δ = 3 Δx (docs/physics.md §2 formula "
             f"s0 = sqrt(5 G0 / (9 k δ)); at the usual δ = 3.015 Δx it is {s0:.4e}). Failure test vector: a 10³ block given a homogeneous dilatation "
             "velocity that carries every bond to 0.99 s0 or 1.01 s0 within one step.")
    s0_3 = derived(_case((0.1,) * 3, 0.004, {"fracture_energy": 30.0}, horizon=3.0))[0].critical_stretch
    checks = [Check("s0 at δ = 3 Δx = 12 mm", s0_3, 5.455e-4, 0.001, "Wang et al. 2018 (docs/physics.md §2 test vector)"),
              Check("broken fraction at 0.99 s0", broken[0.99], 0.0, 0.0, "no bond may break", absolute=True),
              Check("broken fraction at 1.01 s0", broken[1.01], 1.0, 0.0, "every bond must break", absolute=True)]
    return setup, checks, "", {}


def lattice_poisson(m):
    """The axial Poisson's ratio C12/(C11 + C12) of a bulk PMB particle on a simple cubic lattice with a
    horizon of m spacings and the β factor (docs/theory.md §2: C_ijkl ∝ Σ β |ξ| n_i n_j n_k n_l over the
    lattice offsets; 0.269 at 3.015)."""
    r = math.ceil(m)
    o = np.array([(a, b, c) for a in range(-r, r + 1) for b in range(-r, r + 1) for c in range(-r, r + 1)
                  if 0 < a * a + b * b + c * c <= m * m], float)
    xi = np.linalg.norm(o, axis=1)
    w, n = xi * np.clip(m + 0.5 - xi, 0.0, 1.0), o / xi[:, None]
    c11, c12 = (w * n[:, 0] ** 4).sum(), (w * n[:, 0] ** 2 * n[:, 1] ** 2).sum()
    return float(c12 / (c11 + c12))


def _interior(x, lo, hi, margin):
    return np.all((x > np.array(lo) + margin) & (x < np.array(hi) - margin), axis=1)


def _bar(size, dx, bcs, material, nu, rate, threads, corrected=False):
    """The driven bar of `elastic_modulus` after 0.1 ms: (sim, reference positions)."""
    case = _case(size, dx, material, extra={"boundaries": bcs})
    case.bodies["b"].surface_correction = corrected
    model = build(case, threads)
    sim = model.sim
    x = sim.reference_positions()
    sim.set_velocities((x - np.array(size) / 2) * np.array([rate, -nu * rate, -nu * rate]))
    sim.advance(int(round(1.0e-4 / model.dt)))
    return sim, x


def _section_modulus(sim, x, size):
    """End reaction over the full section divided by the axial strain of the middle half."""
    u = sim.displacements()
    mid = np.abs(x[:, 0] - 0.5 * size[0]) < 0.25 * size[0]
    r = sim.observe()["reactions"]
    return -(r[0][0] + r[1][0]) / (size[1] * size[2]) / np.polyfit(x[mid, 0], u[mid, 0], 1)[0]


@register("elastic_modulus", "Young's modulus from an ice bar in uniaxial tension")
def elastic_modulus(quick=False, threads=0):
    dx = 0.002 if quick else 0.001
    size = (0.1, 0.04, 0.04)
    E = ICE["youngs_modulus"]
    rate = 1.0  # 1/s axial strain rate; lateral rates -ν times that (uniaxial stress)
    xc = np.array(size) / 2
    nx = round(size[0] / dx)
    bcs = []
    for i in (0, 1, nx - 2, nx - 1):  # two end layers each side, driven in x at the affine velocity
        xi = (i + 0.5) * dx
        bcs.append({"name": f"end{i}", "body": "b", "velocity": {"x": rate * (xi - xc[0])},
                    "region": {"box": {"min": [xi - 0.25 * dx, -1, -1], "max": [xi + 0.25 * dx, 1, 1]}}})
    checks, res = [], {}
    for model, nu in (("pmb", 0.25), ("lps", 0.33)):
        mat = {"model": model, "critical_stretch": 1.0}
        if model == "lps":
            mat["poissons_ratio"] = nu
        sim, x = _bar(size, dx, bcs, mat, nu, rate, threads)
        u = sim.displacements()
        # interior: more than 2δ + Δx from every face, so no neighbour of a measured particle (and for
        # LPS no neighbour's neighbour) misses bonds
        inner = _interior(x, (0, 0, 0), size, 2 * 3.015 * dx + dx)
        eps = [np.polyfit(x[inner, k], u[inner, k], 1)[0] for k in range(3)]
        lam, mu = E * nu / ((1 + nu) * (1 - 2 * nu)), E / (2 * (1 + nu))
        w_unit = 0.5 * lam * sum(eps) ** 2 + mu * sum(e * e for e in eps)  # W(ε) at modulus E
        e_int = E * sim.energy_density()[inner].mean() / w_unit
        ke = sim.observe()["kinetic_energy"]
        res[model] = (e_int, eps, _section_modulus(sim, x, size), ke, sim.particles)
        checks.append(Check(f"E (interior), {model.upper()} ν = {nu}", e_int, E, 0.03, "input (analytical)", unit="Pa"))
        # PMB's ν is the lattice family's, not the continuum's 0.25; LPS's is the input
        ref, src = ((lattice_poisson(3.015), "the cubic lattice PMB family's C12/(C11 + C12) (continuum: 0.25)")
                    if model == "pmb" else (nu, "input ν"))
        checks.append(Check(f"lateral/axial strain −ε_y/ε_x, {model.upper()}", -eps[1] / eps[0], ref, 0.02, src))
    sim_c, x_c = _bar(size, dx, bcs, None, 0.25, rate, threads, corrected=True)
    e_bar_corrected = _section_modulus(sim_c, x_c, size)
    e_bar = res["pmb"][2]
    setup = (f"Ice bars {size[0]*1e3:.0f} x {size[1]*1e3:.0f} x {size[2]*1e3:.0f} mm, Δx = {dx*1e3:g} mm "
             f"({res['pmb'][4]} particles), δ = 3.015 Δx, E = 7 GPa, ρ = 900 kg/m³, PMB and LPS (ν = 0.33, ω = 1) "
             "with the automatic (stable) time step; the two end layers on each side are driven axially at the "
             "affine velocity of an axial strain rate of 1/s (lateral faces free), starting from the matching "
             "uniaxial-stress velocity field, for 0.1 ms; strains from linear fits of the interior displacements, "
             "E from the mean strain energy density of interior particles (more than 2δ + Δx from every face): "
             "E = W / W(ε; E).")
    notes = (f"Axial strain reached {res['pmb'][1][0]:.3e}; the LPS run ended with kinetic energy {res['lps'][3]:.3g} J "
             "(stable). The PMB end reaction over the full cross-section gives an effective modulus of "
             f"{e_bar:.4e} Pa ({100*(e_bar/E-1):+.1f}%): particles within δ of a free surface miss bonds and are "
             "softer (the PD surface effect, docs/physics.md §6). With `surface_correction = true` the same bar's "
             f"end reaction gives {e_bar_corrected:.4e} Pa ({100*(e_bar_corrected/E-1):+.1f}%). The LPS bar's "
             f"section modulus is {res['lps'][2]:.4e} Pa ({100*(res['lps'][2]/E-1):+.1f}%).")
    return setup, checks, notes, {"E_bar": e_bar, "E_bar_corrected": e_bar_corrected, "E_bar_lps": res["lps"][2]}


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


def _mode_speed(case, L, c0, threads):
    """Speed from the fundamental free–free mode of a bar: an initial velocity cos(πx/L) makes the
    kinetic energy vanish first at a quarter period, t = L/(2c); found by a parabola through the
    minimum."""
    model = build(case, threads)
    sim = model.sim
    x = sim.reference_positions()
    v = np.zeros_like(x)
    v[:, 0] = 0.1 * np.cos(math.pi * x[:, 0] / L)
    sim.set_velocities(v)
    ts, ke = [], []
    for _ in range(int(0.8 * L / c0 / model.dt)):
        sim.advance(1)
        ts.append(sim.time)
        ke.append(sim.observe()["kinetic_energy"])
    ts, ke = np.array(ts), np.array(ke)
    i = int(np.argmin(ke[: int(0.7 * L / c0 / model.dt)]))
    a2, a1, _ = np.polyfit(ts[i - 3:i + 4], ke[i - 3:i + 4], 2)
    return L / (2 * (-a1 / (2 * a2))), sim.particles


@register("wave_speed", "Longitudinal wave speed in a thin ice bar")
def wave_speed(quick=False, threads=0):
    # a bar 16 (quick) or 24 spacings wide and 200 long
    dx = 0.002
    cells = 16 if quick else 24
    L, b = 200 * dx, cells * dx
    E, rho = ICE["youngs_modulus"], ICE["density"]
    c0 = math.sqrt(E / rho)
    c_p = math.sqrt(1.2 * E / rho)  # P wave (uniaxial strain), M = E(1-ν)/((1+ν)(1-2ν)) at ν = 1/4
    tau = 4 * b / c0
    speeds = {}
    for corrected in (False, True):
        case = _case((L, b, b), dx)
        case.bodies["b"].surface_correction = corrected
        speeds["mode", corrected], n = _mode_speed(case, L, c0, threads)
    for mode, corrected in (("bar", True), ("bar", False), ("strain", False)):
        bcs = [{"body": "b", "region": {"box": {"min": [-1, -1, -1], "max": [2 * dx, 1, 1]}},
                "velocity": {"x": 0.1}, "time": {"half_sine": {"duration": tau}}}]
        if mode == "strain":
            bcs.append({"body": "b", "region": {"box": {"min": [-1, -1, -1], "max": [1, 1, 1]}}, "fixed": ["y", "z"]})
        case = _case((L, b, b), dx, extra={"boundaries": bcs})
        case.bodies["b"].surface_correction = corrected
        speeds[mode, corrected], n, xa = _pulse_speed(case, L, dx, tau, c0, threads)
    setup = (f"PMB ice bar {L*1e3:.0f} x {b*1e3:.0f} x {b*1e3:.0f} mm, Δx = {dx*1e3:g} mm, δ = 3.015 Δx, "
             f"{n} particles. (1) Fundamental free–free mode (wavelength 2L, thin-bar theory exact): initial "
             "velocity 0.1 cos(πx/L) m/s, c = L/(2 t) from the first kinetic-energy minimum t. (2) Pulse: the end "
             f"x < 2Δx is given a half-sine axial velocity pulse of {tau*1e6:.1f} µs (about {c0*tau*1e3:.0f} mm "
             "long); speed from a straight-line fit of the half-maximum arrival times of the mean axial velocity "
             f"of four cross-sections between x = {xa[0]*1e3:.0f} and {xa[-1]*1e3:.0f} mm, for the free bar with and "
             "without `surface_correction` and for the bar with every particle held laterally (uniaxial strain).")
    checks = [Check("bar wave speed, fundamental mode", speeds["mode", False], c0, 0.05,
                    "sqrt(E/ρ) (thin-bar theory)", unit="m/s"),
              Check("bar wave speed, fundamental mode, surface correction on", speeds["mode", True], c0, 0.05,
                    "sqrt(E/ρ) (thin-bar theory)", unit="m/s"),
              Check("bar wave speed, pulse, surface correction on", speeds["bar", True], c0, 0.05,
                    "sqrt(E/ρ) (thin-bar theory)", unit="m/s"),
              Check("P-wave speed, pulse, lateral motion held", speeds["strain", False], c_p, 0.05,
                    "sqrt(M/ρ), M = 1.2 E at ν = 1/4", unit="m/s")]
    plain = speeds["bar", False]
    notes = (f"Without the surface correction the pulse's half-maximum travels at {plain:.0f} m/s "
             f"({100*(plain/c0-1):+.1f}%), about two per cent below the mode speed of the same bar: the rising edge "
             "carries wavelengths of about the bar width and disperses (docs/theory.md §7). The mode speeds show "
             "the PD surface effect (softer free faces, below sqrt(E/ρ)) and the scalar correction's "
             "over-stiffening (above), both shrinking with the width.")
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


def compression_poisson(nu, dx, model="lps", threads=0, record=None):
    """The Poisson's-ratio study §3.2: a 100 x 50 x 50 mm specimen, E = 1 GPa, ρ = 900, compressed along x by 0.1 mm
    between frictionless ends (two end layers each side move axially, laterally free). Returns the
    Poisson's ratio −ε_lat/ε_axial of the mid-region, averaged over the last fifth of the loading."""
    size = (0.1, 0.05, 0.05)
    E, rho = 1.0e9, 900.0
    c = math.sqrt(E / rho)
    transit = size[0] / c
    t_end, t_ramp = 12 * transit, 3 * transit
    v = 1.0e-4 / (t_end - 0.5 * t_ramp)  # the moving end travels 0.1 mm by t_end
    nx = round(size[0] / dx)
    bcs = [{"body": "b", "region": {"box": {"min": [-1, -1, -1], "max": [2 * dx, 1, 1]}}, "fixed": ["x"]},
           {"body": "b", "region": {"box": {"min": [(nx - 2) * dx, -1, -1], "max": [1, 1, 1]}},
            "velocity": {"x": -v}, "time": {"ramp": {"duration": t_ramp}}}]
    mat = {"model": model, "youngs_modulus": E, "density": rho, "critical_stretch": 1.0}
    if model == "lps":
        mat["poissons_ratio"] = nu
    case = _case(size, dx, mat, extra={"boundaries": bcs})
    m = build(case, threads)
    sim = m.sim
    x = sim.reference_positions()
    mid = np.abs(x[:, 0] - 0.5 * size[0]) < size[0] / 6
    steps = int(round(t_end / m.dt))
    samples = 40
    ts, nus = [], []
    for k in range(samples):
        sim.advance(steps // samples if k < samples - 1 else steps - (samples - 1) * (steps // samples))
        u = sim.displacements()
        ex = np.polyfit(x[mid, 0], u[mid, 0], 1)[0]
        ey = np.polyfit(x[mid, 1], u[mid, 1], 1)[0]
        ez = np.polyfit(x[mid, 2], u[mid, 2], 1)[0]
        ts.append(sim.time)
        nus.append(-0.5 * (ey + ez) / ex)
    if record is not None:
        record[(model, nu, dx)] = (ts, nus)
    tail = nus[-samples // 5:]
    return float(np.mean(tail)), float(np.ptp(tail)), sim.particles


@register("lps_poisson", "Poisson's ratio of the state-based model in uniaxial compression (the Poisson's-ratio study §3.2)")
def lps_poisson(quick=False, threads=0):
    dx = 0.0025 if quick else 0.001
    seed = {0.2: 0.215, 0.25: 0.258, 0.33: 0.333, 0.4: 0.401}
    checks, rows, record = [], [], {}
    for nu in (0.2, 0.25, 0.33, 0.4):
        got, spread, n = compression_poisson(nu, dx, threads=threads, record=record)
        checks.append(Check(f"ν computed, input {nu}", got, nu, 0.02, f"input (the Poisson's-ratio study got {seed[nu]})"))
        rows.append((nu, got, spread))
    pmb, _, _ = compression_poisson(0.25, dx, model="pmb", threads=threads, record=record)
    _plot_poisson(record, dx, quick)
    setup = (f"A 100 x 50 x 50 mm LPS specimen (ω = 1, calibrated shear term), E = 1 GPa, ρ = 900 kg/m³, "
             f"Δx = {dx*1e3:g} mm ({n} particles), δ = 3.015 Δx; the first two layers are held axially, the last "
             "two move axially (lateral motion free) with a velocity ramped over three axial transit times, "
             "0.1 mm in all by twelve transit times. ν = −(ε_y + ε_z)/(2 ε_x) from linear fits of the "
             "displacements of the middle third of the specimen (whole sections), averaged over the last "
             "fifth of the loading.")
    notes = ("Fluctuation (peak to peak) of ν over that last fifth: "
             + ", ".join(f"{s:.4f} at ν = {nu}" for nu, _, s in rows)
             + f". PMB on the same specimen (ν fixed at 1/4 by the model): {pmb:.4f}. "
             "The Poisson's-ratio study's values are from its Table 2 (Δx = 1 mm).")
    return setup, checks, notes, {"pmb": pmb, "figure": f"figures/lps_poisson{'_quick' if quick else ''}.png"}


def _plot_poisson(record, dx, quick):
    from ..outputs.plots import plt, _save
    fig, ax = plt.subplots(figsize=(7, 4))
    for (model, nu, _), (ts, nus) in sorted(record.items()):
        ax.plot(np.array(ts) * 1e3, nus, label=f"{model.upper()} input {nu}")
        ax.axhline(nu, color="0.7", lw=0.5)
    ax.set_ylim(0.1, 0.5)
    ax.set_xlabel("time (ms)")
    ax.set_ylabel("computed Poisson's ratio")
    ax.set_title(f"Uniaxial compression, Δx = {dx*1e3:g} mm")
    ax.legend(fontsize=8)
    fig.tight_layout()
    _save(fig, figure(f"figures/lps_poisson{'_quick' if quick else ''}.png"))


@register("energy_failure", "Energy released by the energy failure criterion on separating a notched block")
def energy_failure(quick=False, threads=0):
    # the check: quasi-static pulling (0.0125 m/s) with a converged step; beside it the default step
    # and a 4x faster pull, which show where the excess over G0·A comes from
    safety = 0.2 if quick else 0.1
    converged = _separate_notched_block(quick, threads, v=0.0125, safety=safety)
    default = _separate_notched_block(quick, threads, v=0.05, safety=0.7)
    r, d = converged, default
    setup = (f"PMB ice block {r['W']*1e3:.0f} x {r['H']*1e3:.0f} x {r['T']*1e3:.0f} mm (Δx = 1 mm, δ = 3.015 Δx, "
             f"{r['particles']} particles) with a one-spacing notch {r['notch']*1e3:.0f} mm deep at "
             f"y = {r['H']/2*1e3:.0f} mm; `failure = \"energy\"`, G0 = {r['G0']:g} J/m²; the two end layers on each side "
             f"are pulled apart (ramped over two transit times) until the block has separated. Released energy = "
             f"work of the end reactions − kinetic − strain energy at the end. The check is the quasi-static run: "
             f"±0.0125 m/s with `time.safety = {safety}`; the same block at ±0.05 m/s with the default safety 0.7 "
             f"is reported beside it.")
    checks = [Check(f"released energy / (G0 · ligament area), ±0.0125 m/s, safety {safety}", r["released"] / r["G0A"],
                    1.0, 0.10, "G0 times the crack area (issue 3)"),
              Check("released energy / (G0 · lattice crossing area), same run", r["released"] / r["G0A_lattice"],
                    1.0, 0.10, "G0 times the area the ligament's crossing bonds represent")]
    notes = (f"Quasi-static run: energy balance just before the first bond breaks "
             f"(work − kinetic − strain)/work = {r['balance0']:+.4f}; ligament area {r['area']*1e4:.3f} cm², its "
             f"crossing bonds represent {r['a_eff']*1e4:.3f} cm² of bulk (fewer near the free faces); work of the "
             f"ends {r['work']:.4g} J, released {r['released']:.4g} J, kinetic energy left {r['kinetic']:.3g} J; "
             f"{r['broken_pairs']:.0f} bond pairs broken, {r['crossing']} cross the plane "
             f"({r['broken_pairs'] / r['crossing']:.2f}x: bonds beside the plane break in the crack-tip field). "
             f"**Default step** (±0.05 m/s, safety 0.7): released / (G0 · ligament area) = "
             f"{d['released'] / d['G0A']:.3f}, {d['broken_pairs'] / d['crossing']:.2f}x the crossing bond pairs "
             f"broken. The difference is the overshoot of bonds at the running crack tip past w_c within one step "
             f"(docs/theory.md §9): it shrinks with the step and the loading rate.")
    return setup, checks, notes, {"released": r["released"], "released_default": d["released"]}


@register("energy_failure_relaxed", "Energy released on separating the notched block by dynamic relaxation (issue 28)")
def energy_failure_relaxed(quick=False, threads=0):
    steps = 200
    r = _separate_notched_block(quick, threads, v=0.0125, safety=0.95, load_steps=steps)
    setup = (f"The notched block of `energy_failure` ({r['W']*1e3:.0f} x {r['H']*1e3:.0f} x {r['T']*1e3:.0f} mm, "
             f"{r['particles']} particles, `failure = \"energy\"`, G0 = {r['G0']:g} J/m²) pulled apart by the same "
             f"end motion in {steps} load steps of dynamic relaxation (tolerance 1e-4, fictitious step 0.95 x stable; "
             "docs/theory.md §16). Released energy = work of the end reactions over the load steps (trapezoids) − "
             "strain energy at the end; a relaxation has no kinetic energy.")
    checks = [Check("released energy / (G0 · ligament area), relaxed", r["released"] / r["G0A"], 1.0, 0.10,
                    "G0 times the crack area (issue 3; the explicit check needs time.safety = 0.1 for it)"),
              Check("released energy / (G0 · lattice crossing area), relaxed", r["released"] / r["G0A_lattice"],
                    1.0, 0.10, "G0 times the area the ligament's crossing bonds represent")]
    bonds = r["broken_pairs"] / r["crossing"] * r["G0A_lattice"]  # each broken pair held at least w_c
    notes = (f"Work of the ends {r['work']:.4g} J, released {r['released']:.4g} J; {r['broken_pairs']:.0f} bond pairs "
             f"broken, {r['crossing']} cross the plane ({r['broken_pairs'] / r['crossing']:.2f}x); "
             f"{r['iterations']:,} iterations in all, {r['wall']:.0f} s. The broken pairs held at least w_c each, "
             f"{bonds:.4g} J ({bonds / r['G0A']:.3f} G0 A); the other {r['released'] - bonds:.3g} J is elastic "
             "energy of the block that the separation, unstable under the ends' displacement, sets free at once: "
             "the relaxation damps it out and so counts it as released, where an explicit run keeps it as kinetic "
             "energy, which its check leaves out (docs/theory.md §16).")
    return setup, checks, notes, {"released": r["released"]}


def _separate_notched_block(quick, threads, v, safety, load_steps=None):
    """Pull a notched PMB block (energy failure criterion) apart at ±v until it separates (explicitly,
    or by dynamic relaxation in `load_steps` load steps); the energy released on the way and what it
    is compared with."""
    dx = 0.001
    W, H, T = (0.02, 0.03, 0.02) if quick else (0.03, 0.04, 0.03)  # crack plane W x T at y = H/2
    notch = 0.25 * W
    G0, E = 10.0, 7.0e9
    c = math.sqrt(E / ICE["density"])
    # v: m/s for each end; the ends move apart by 2.5x the 1e-3 strain that separates the block
    t_ramp = 2 * H / c
    t_end = 2.0e-3 * H / (2 * v) * 2.5
    bcs = [{"name": "low", "body": "b", "region": {"box": {"min": [-1, -1, -1], "max": [1, 2 * dx, 1]}},
            "velocity": {"y": -v}, "time": {"ramp": {"duration": t_ramp}}},
           {"name": "high", "body": "b", "region": {"box": {"min": [-1, H - 2 * dx, -1], "max": [1, 1, 1]}},
            "velocity": {"y": v}, "time": {"ramp": {"duration": t_ramp}}}]
    raw = {"time": {"end": t_end, "safety": safety}, "output": {"history_every": t_end / 400},
           "materials": {"ice": dict(ICE, fracture_energy=G0, failure="energy")},
           "bodies": {"b": {"material": "ice", "spacing": dx, "horizon": 3.015,
                            "shape": {"box": {"min": [0, 0, 0], "max": [W, H, T]}},
                            "holes": [{"box": {"min": [-1, 0.5 * H - 0.5 * dx, -1], "max": [notch, 0.5 * H + 0.5 * dx, 1]}}]}},
           "boundaries": bcs}
    if load_steps:
        raw["solver"] = {"kind": "dynamic_relaxation", "load_steps": load_steps}
        raw["output"]["history_every"] = t_end / load_steps
    from ..case import from_dict as _fd
    from ..run.driver import run as _run
    wall = time.perf_counter()
    case = _fd(raw)
    res = _run(case, threads=threads, progress=False)
    wall = time.perf_counter() - wall
    h = res.history
    t = h["time"]
    kinetic = 0.0 * h["kinetic_energy"] if load_steps else h["kinetic_energy"]  # a relaxation's is no energy
    if load_steps:  # work over the prescribed displacement increments, trapezoids between equilibria
        u = v * np.array([case.boundaries[1].time.integral(x) for x in t])
        work = np.concatenate([[0.0], np.cumsum(0.5 * ((h["high.fy"] - h["low.fy"])[1:] + (h["high.fy"] - h["low.fy"])[:-1])
                                                * np.diff(u))])
    else:
        power = h["low.fy"] * (-v) * np.minimum(t / t_ramp, 1) + h["high.fy"] * v * np.minimum(t / t_ramp, 1)
        work = np.concatenate([[0.0], np.cumsum(0.5 * (power[1:] + power[:-1]) * np.diff(t))])
    released = float(work[-1] - kinetic[-1] - h["strain_energy"][-1])
    # the energy balance before the first bond breaks (should be ~0: a check of the measurement)
    k0 = int(np.flatnonzero(h["broken_bond_fraction"] == 0)[-1])
    balance0 = (work[k0] - kinetic[k0] - h["strain_energy"][k0]) / max(work[k0], 1e-30)
    area = (W - notch) * T
    # the bonds that cross the crack plane in the ligament, counted on the lattice, as an area
    a_eff, crossing = _crossing_area(res.model.sim.reference_positions(), 0.5 * H, notch, dx, 3.015)
    return {"W": W, "H": H, "T": T, "notch": notch, "G0": G0, "particles": res.model.sim.particles,
            "released": released, "balance0": balance0, "area": area, "a_eff": a_eff, "G0A": G0 * area,
            "G0A_lattice": G0 * a_eff, "crossing": crossing, "work": float(work[-1]),
            "kinetic": float(kinetic[-1]), "wall": wall,
            "iterations": int(res.summary.get("solver", {}).get("iterations", 0)),
            "broken_pairs": h["broken_bond_fraction"][-1] * res.model.sim.bonds / 2}


def _crossing_area(x, y0, notch, dx, m):
    """Σ β V_i V_j over the existing bonds that cross the plane y = y0 (the notch's particles are
    gone), divided by the bulk value per unit area (Δx⁴ · crossing_moment), for one lattice body;
    and the number of those bond pairs."""
    idx = {tuple(k) for k in np.round(x / dx - 0.5).astype(int).tolist()}
    near = (x[:, 1] < y0) & (x[:, 1] > y0 - (m + 1) * dx)
    below = [tuple(p) for p in np.round(x[near] / dx - 0.5).astype(int).tolist()]
    r = int(math.ceil(m))
    total, pairs = 0.0, 0
    for a in range(-r, r + 1):
        for b in range(1, r + 1):
            for c in range(-r, r + 1):
                xi = math.sqrt(a * a + b * b + c * c)
                if xi > m:
                    continue
                beta = min(max(m + 0.5 - xi, 0.0), 1.0)
                for p in below:
                    q = (p[0] + a, p[1] + b, p[2] + c)
                    if (q[1] + 0.5) * dx > y0 and q in idx:  # every existing bond across the plane
                        total += beta
                        pairs += 1
    moment = 0.0
    for a in range(-r, r + 1):
        for b in range(1, r + 1):
            for c in range(-r, r + 1):
                xi = math.sqrt(a * a + b * b + c * c)
                if xi <= m:
                    moment += b * min(max(m + 0.5 - xi, 0.0), 1.0)
    return total * dx**2 / moment, pairs


@register("lps_poisson_mesh", "Mesh sensitivity of the computed Poisson's ratio (the Poisson's-ratio study Table 1)")
def lps_poisson_mesh(quick=False, threads=0):
    nu = 0.33
    # Δx = 0.5 mm (2M particles, 2.3 GB) fits in memory but needs about an hour here; it did not fit
    # in the session that wrote this table (see docs/validation.md notes)
    spacings = (0.005, 0.0025) if quick else (0.002, 0.001)
    rows, checks = [], []
    for dx in spacings:
        got, spread, n = compression_poisson(nu, dx, threads=threads)
        rows.append((dx, got, n))
        checks.append(Check(f"ν computed at Δx = {dx*1e3:g} mm ({n:,} particles)", got, nu, 0.02, "input"))
    setup = ("The `lps_poisson` specimen and loading at ν = 0.33 for several spacings (δ = 3.015 Δx). "
             "Δx = 0.5 mm (2,000,000 particles, about 2.3 GB) fits in memory but was stopped unfinished after "
             "95 CPU-minutes on this 2-core machine; it is left for a longer run.")
    notes = "Change from the coarsest spacing: " + ", ".join(
        f"Δx = {dx*1e3:g} mm: {got - rows[0][1]:+.4f}" for dx, got, _ in rows[1:]) + "."
    return setup, checks, notes, {}
