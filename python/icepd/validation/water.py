"""Ice in water (docs/theory.md §13b) against closed forms: a floe's draught, heave period and terminal
speed; the edge deflection line of a semi-infinite floating strip (Hetényi); the edge load that breaks
it for the input flexural strength. Real sea water and gravity throughout; the strips are 3 layers
thick with `thin = true` (docs/theory.md §6b), the broken one also 2 and 4."""
from __future__ import annotations

import math

import numpy as np

from ..case import from_dict
from ..validate import Check, register
from .structures import EXAMPLES
from .thin import _table

RHO_I, RHO_W, G, E = 900.0, 1025.0, 9.81, 5.0e9
K = RHO_W * G  # the Winkler modulus of floating-plate theory, N/m³
HETENYI = "Hetényi (1946): semi-infinite beam on a Winkler foundation under an end load"


def _run(raw, threads):
    from ..run.driver import run

    return run(from_dict(raw, EXAMPLES / "water.toml"), None, threads=threads, progress=False).history


def _ice(**failure):
    return {"model": "pmb", "density": RHO_I, "youngs_modulus": E, **(failure or {"critical_stretch": 0.05})}


def floe_case(base, end, water=None, loads=(), size=4.0, spacing=0.5, every=0.01):
    """A 1 m thick floe `size` square with its base at z = `base`, the waterline at z = 0."""
    return {"title": "floe", "time": {"end": end}, "output": {"history_every": every},
            "materials": {"ice": _ice()},
            "bodies": {"floe": {"material": "ice", "spacing": spacing, "horizon": 3.015,
                                "shape": {"box": {"min": [0.0, 0.0, base], "max": [size, size, base + 1.0]}}}},
            "gravity": {"acceleration": [0.0, 0.0, -G]}, "water": dict(water or {}),
            "loads": [dict(x, body="floe") for x in loads]}


@register("water_floe", "A floe in water: draught at rest held 10 s, heave period, terminal speed under a pull")
def water_floe(quick=False, threads=0):
    d0 = RHO_I / RHO_W  # m, per metre of thickness
    rest = _run(floe_case(-d0, 10.0, every=0.05), threads)
    drift = float(np.abs(rest["floe.mean_uz"]).max())
    draught = float(rest["floe.submerged_volume"][-1]) / 16.0
    # placed 0.078 m high, no drag: heaves about the draught; period with the added mass C_a = 0.5
    heave = _run(floe_case(-0.8, 5.0, water={"drag_coefficient": 0.0}), threads)
    t, uz = heave["time"], heave["floe.mean_uz"]
    trough = float(t[np.argmin(uz[t < 2.0])])
    mean_draught = 0.8 - 0.5 * (float(uz.min()) + float(uz.max()))
    period_ref = 2 * math.pi * math.sqrt((RHO_I + 0.5 * RHO_W * d0) / (RHO_W * G))
    # pulled by F along x: ½ ρ_w C_d (b d) v² = F
    f = 4000.0
    pull = _run(floe_case(-d0, 30.0, loads=[{"region": {"box": {"min": [-1, -1, -2], "max": [5, 5, 2]}},
                                             "force": [f, 0.0, 0.0]}], every=0.1), threads)
    v = float(pull["floe.mean_vx"][-1])
    v_ref = math.sqrt(2 * f / (RHO_W * 1.05 * 4.0 * d0))
    checks = [
        Check("draught at rest / ρ_i h/ρ_w", draught / d0, 1.0, 0.05, "Archimedes: d0 = ρ_i h/ρ_w = 0.878 m"),
        Check("largest heave over 10 s placed at rest (m)", drift, 0.0, 0.01, "at rest: no drift (limit 1% of h)",
              absolute=True),
        Check("mean draught of the heave / d0", mean_draught / d0, 1.0, 0.05, "Archimedes"),
        Check("heave period / 2π sqrt((ρ_i h + C_a ρ_w d0)/(ρ_w g))", 2 * trough / period_ref, 1.0, 0.05,
              "hydrostatic stiffness ρ_w g per area, mass ρ_i h + C_a ρ_w d0 per area"),
        Check("terminal speed / sqrt(2F/(ρ_w C_d b d0))", v / v_ref, 1.0, 0.10, "quadratic drag on the front face"),
    ]
    rows = [["at rest, 10 s", f"{draught:.4f}", f"{d0:.4f}", f"{drift:.2e}", "", ""],
            ["placed at 0.8 m draught", f"{mean_draught:.4f}", f"{d0:.4f}", f"{np.ptp(uz):.4f}",
             f"{2 * trough:.4f}", f"{period_ref:.4f}"]]
    setup = ("A 4 x 4 x 1 m ice floe (ρ = 900 kg/m³, E = 5 GPa, Δx = 0.5 m) in sea water (1025 kg/m³, g = 9.81, "
             "C_d = 1.05, C_a = 0.5): placed at its draught and held 10 s; placed 0.078 m high without drag and "
             "let heave (period from the first trough, half a period in; draught from the mean of the extremes); "
             f"pulled by {f:g} N for 30 s (terminal speed {v:.4f} m/s, closed form {v_ref:.4f}).\n\n"
             + _table(["run", "draught (m)", "ρ_i h/ρ_w (m)", "heave range (m)", "period (s)", "closed form (s)"],
                      rows))
    return setup, checks, "", {}


def strip_case(h, load, ramp, end, probes=(), sigma=None, layers=3, length_per_decay=5.0, width_cells=5, every=0.05):
    """A free ice strip `h` thick and `width_cells` spacings wide floating in sea water, 3 layers
    thick with `thin = true`, `length_per_decay` decay lengths long, under `load` N down on its
    end column, ramped over `ramp` s; `probes`: (name, x) columns whose largest |u| is recorded."""
    sp = h / layers
    lam = decay(h)
    d = RHO_I / RHO_W * h
    col = lambda x: {"box": {"min": [x - sp / 2, -1, -5 * h], "max": [x + sp / 2, 1e3, 5 * h]}}  # noqa: E731
    failure = {"flexural_strength": sigma} if sigma else {}
    return {"title": "edge-loaded floating strip", "time": {"end": end},
            "output": {"history_every": every,
                       "max_displacement": [{"name": n, "body": "s", "region": col(x)} for n, x in probes]},
            "materials": {"ice": _ice(**failure)},
            "bodies": {"s": {"material": "ice", "spacing": sp, "horizon": 3.015, "thin": True,
                             "shape": {"box": {"min": [-sp / 2, 0, -d],
                                               "max": [length_per_decay / lam, width_cells * sp, h - d]}}}},
            "loads": [{"name": "edge", "body": "s", "region": col(0.0), "force": [0, 0, -load],
                       "time": {"ramp": {"duration": ramp}}}],
            "gravity": {"acceleration": [0, 0, -G]}, "water": {}}


def breaking_load(h, sigma, b):
    """The end load (N) that brings the largest moment of a strip h thick and b wide on the water's
    foundation to the flexural strength `sigma`: M = (P/λ) e^(-λx) sin(λx) is largest at λx = π/4,
    0.3224 P/λ, and σ = 6M/(b h²)."""
    return sigma * b * h * h * decay(h) / (6 * math.exp(-math.pi / 4) * math.sin(math.pi / 4))


def breaking_deflection(h, sigma):
    """The edge deflection (m) of that strip at its `breaking_load`: 2 P λ/(k b)."""
    return 2 * breaking_load(h, sigma, 1.0) * decay(h) / K


def decay(h):
    """λ = (k/(4 E I))^(1/4) per unit width of a strip h thick (free sides: E, not E/(1-ν²))."""
    return (K / (4 * E * h ** 3 / 12)) ** 0.25


@register("water_strip", "An ice strip floating in water under an edge load: deflection line and decay length "
                         "against Hetényi")
def water_strip(quick=False, threads=0):
    h, load = 1.0, 1000.0
    sp = h / 3
    lam = decay(h)
    probes = [("x0", 0.0), ("x1", round(0.5 / lam / sp) * sp), ("x2", round(1.0 / lam / sp) * sp)]
    hist = _run(strip_case(h, load, 10.0, 13.0, probes), threads)
    sel = hist["time"] >= 10.5
    b = 5 * sp
    w_ref = 2 * load * lam / (K * b)
    rows, w = [], {}
    for n, x in probes:
        col = hist[f"{n}.max_displacement"][sel]
        w[n] = float(col.mean())
        ref = w_ref * math.exp(-lam * x) * math.cos(lam * x)
        rows.append([f"{x:.3f}", f"{lam * x:.3f}", f"{1e3 * w[n]:.4f}", f"{1e3 * ref:.4f}", f"{w[n] / ref:.3f}",
                     f"{1e3 * np.ptp(col):.4f}"])
    # decay length from the shape w(x1)/w(0) = e^(-λx) cos(λx), solved for λ by bisection
    x1, ratio = probes[1][1], w["x1"] / w["x0"]
    lo, hi = 0.1 * lam, 10 * lam
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if math.exp(-mid * x1) * math.cos(mid * x1) > ratio else (lo, mid)
    fitted = 0.5 * (lo + hi)
    checks = [Check("edge deflection / 2Pλ/(k b)", w["x0"] / w_ref, 1.0, 0.05, HETENYI),
              Check("decay length from the deflection line / (4EI/(k b))^(1/4)", lam / fitted, 1.0, 0.05, HETENYI)]
    setup = (f"A free ice strip (E = 5 GPa, ρ = 900 kg/m³) {h:g} m thick, {b:.3g} m wide and {5 / lam:.1f} m long "
             f"(5 decay lengths), 3 layers (Δx = {sp:.3f} m) with `thin = true`, floating in sea water (k = ρ_w g = "
             f"{K:.4g} N/m³), under {load:g} N down on its end column, ramped over 10 s (about four periods of its "
             "heave) and held to 13 s; deflections are the largest |u| of three columns, averaged over 10.5-13 s. "
             f"Decay length 1/λ = {1 / lam:.2f} m (closed form); from the measured w(x1)/w(0) = {ratio:.4f}, "
             f"{1 / fitted:.2f} m.\n\n"
             + _table(["x (m)", "λx", "w (mm)", "Hetényi (mm)", "ratio", "oscillation (mm)"], rows))
    return setup, checks, "", {}


# (layers, flexural_failure) of water_strip_break: the default rule at 2, 3 and 4 layers, and the rule
# held at the face at 2 layers, where it doubles the in-plane strengths (docs/theory.md §6b); --quick
# runs the 3-layer one
STRIP_BREAK_RUNS = ((2, "outer_layer"), (2, "surface"), (3, "outer_layer"), (4, "outer_layer"))
STRIP_BREAK_WIDTH = 4.0  # m: 2, 3 and 4 layers of a 2 m sheet give 4, 6 and 8 spacings across


def strip_break_load(h, sigma, layers, rule, threads):
    """The edge load (N) at the first broken bond of a `STRIP_BREAK_WIDTH` wide strip `h` thick, `layers`
    through it, and that of the beam on a Winkler foundation reaching `sigma` at its largest moment."""
    sp = h / layers
    cells = int(round(STRIP_BREAK_WIDTH / sp))
    p_ref = breaking_load(h, sigma, cells * sp)
    ramp, top = 30.0, 1.6 * p_ref
    raw = strip_case(h, top, ramp, ramp, sigma=sigma, layers=layers, length_per_decay=4.0, width_cells=cells,
                     every=0.02)
    raw["materials"]["ice"]["flexural_failure"] = rule
    hist = _run(raw, threads)
    broken = np.flatnonzero(hist["broken_bond_fraction"] > 0)
    t_break = float(hist["time"][broken[0]]) if broken.size else float("inf")
    return top * min(t_break, ramp) / ramp, p_ref


@register("water_strip_break", "An ice strip floating in water broken by an edge load: the breaking load for the "
                               "input flexural strength at 2, 3 and 4 layers")
def water_strip_break(quick=False, threads=0):
    h, sigma = 2.0, 0.5e6
    lam = decay(h)
    rows, checks = [], []
    runs = [r for r in STRIP_BREAK_RUNS if not quick or r == (3, "outer_layer")]
    counts = sorted({n for n, _ in runs})
    for layers, rule in runs:
        p_break, p_ref = strip_break_load(h, sigma, layers, rule, threads)
        rows.append([str(layers), f"{h / layers:.3f}", f"`{rule}`", f"{p_break / 1e3:.1f}", f"{p_ref / 1e3:.1f}",
                     f"{p_break / p_ref:.3f}"])
        checks.append(Check(f"breaking edge load / σ_f b h² λ/(6 · 0.3224), {layers} layers, `{rule}`",
                            p_break / p_ref, 1.0, 0.15,
                            HETENYI + "; flexural strength 0.5 MPa at the largest moment, λx = π/4"))
    freeboard = h * (1 - RHO_I / RHO_W)
    w_break = breaking_deflection(h, sigma)
    said = ", ".join(map(str, counts[:-1])) + " and " * (len(counts) > 1) + str(counts[-1])
    setup = (f"A free ice strip {h:g} m thick, {STRIP_BREAK_WIDTH:g} m wide, {4 / lam:.0f} m long (4 decay lengths of "
             f"{1 / lam:.1f} m), at {said} layers (Δx = " + ", ".join(f"h/{n}" for n in counts) + ") with `thin = "
             "true` and `flexural_strength = 0.5 MPa`, floating in sea water, its end column pushed down by a load "
             "ramped to 1.6 times the "
             "closed form's breaking load over 30 s (about ten heave periods: quasi-static). The breaking load is "
             "the load at the first row with a broken bond (history every 0.02 s), against the beam on a Winkler "
             f"foundation. At that load the edge deflects {w_break:.3f} m in theory, under the freeboard "
             f"{freeboard:.3f} m (a thinner sheet of this strength floods its edge before it breaks, and the "
             "foundation stops being linear).\n\n"
             + _table(["layers", "Δx (m)", "flexural_failure", "breaking load (kN)", "Hetényi (kN)", "ratio"], rows))
    return setup, checks, "", {}


def kei(x, terms=30):
    """Kelvin function kei(x) by its series (Abramowitz & Stegun 9.9.12), for x up to a few."""
    q = x * x / 4
    ber = bei = rest = 0.0
    for k in range(terms):
        even = (-1) ** k * q ** (2 * k) / math.factorial(2 * k) ** 2
        odd = (-1) ** k * q ** (2 * k + 1) / math.factorial(2 * k + 1) ** 2
        ber, bei = ber + even, bei + odd
        rest += odd * (-0.5772156649015329 + sum(1.0 / m for m in range(1, 2 * k + 2)))
    return (-math.log(x / 2) * bei if x > 0 else 0.0) - math.pi / 4 * ber + rest


@register("water_plate", "A floating ice plate under a point load far from its edges: w = P/(8 sqrt(k D))",
          quick=False)
def water_plate(quick=False, threads=0):
    h, ell, load = 0.1, 0.8, 2000.0
    d_plate = E * h ** 3 / (12 * (1 - 0.25 ** 2))  # PMB: ν = 1/4
    k = d_plate / ell ** 4  # the Winkler modulus that makes ℓ = (D/k)^(1/4) = 0.8 m
    g = k / RHO_W  # a gravity scaled so that ρ_w g = k (the draught is still ρ_i h/ρ_w)
    w_ref = load / (8 * math.sqrt(k * d_plate))
    source = ("Hertz (1884); Timoshenko & Woinowsky-Krieger, Theory of Plates and Shells, ch. 8: infinite plate on "
              "a Winkler foundation")
    period = 2 * math.pi * math.sqrt((RHO_I * h + 0.5 * RHO_W * RHO_I / RHO_W * h) / k)
    ramp, end = 4.0 * period, 5.5 * period
    checks, rows = [], []
    # three layers (the thin correction) and two (bending pairs, docs/theory.md §6c)
    for layers in (3, 2):
        w, rings, n = _plate_run(h, ell, load, layers, g, ramp, end, period, threads)
        what = f"{layers} layers (Δx = h/{layers})"
        checks.append(Check(f"centre deflection / P/(8 sqrt(k D)), {what}", w / w_ref, 1.0, 0.05, source))
        row = [str(layers), f"{h / layers:.4f}", f"{n:,}", f"{1e3 * w:.4f}", f"{w / w_ref:.3f}"]
        for x, wr in rings:
            ref = -load * ell ** 2 / (2 * math.pi * d_plate) * kei(x / ell)  # w(r) = −P ℓ²/(2π D) kei(r/ℓ)
            checks.append(Check(f"deflection at r = {x:.3f} m (r/ℓ = {x / ell:.2f}) / −P ℓ² kei(r/ℓ)/(2π D), {what}",
                                wr / ref, 1.0, 0.05, source))
            row += [f"{1e3 * wr:.4f}", f"{wr / ref:.3f}"]
        rows.append(row)
    setup = (f"A free ice plate (E = 5 GPa, ν = 1/4, ρ = 900 kg/m³) {h:g} m thick and {2 * PLATE_HALF * ell:g} m square (±{PLATE_HALF:g} ℓ, "
             "where a free Kirchhoff plate's deflections are within 0.5% of the infinite plate's; at ±3 ℓ they are "
             "6.5-8.9% above them: `icepd.validation.plate_fe`), "
             f"3 layers (Δx = h/3) with `thin = true`, and 2 layers (Δx = h/2, bending pairs), floating in water of "
             f"1025 kg/m³ under a gravity of {g:.4g} m/s², so that k = ρ_w g = {k:.4g} N/m³ gives a characteristic "
             f"length ℓ = (D/k)^(1/4) = {ell:g} m (ℓ/h = {ell / h:g}; real gravity would give ℓ = 2.6 m and a plate "
             f"of about 10 times the particles), under {load:g} N on its centre column ramped over {ramp:.3f} s (four "
             f"heave periods) and held to {end:.3f} s; the deflection is the largest |u| of the loaded column averaged "
             f"over the hold, against {1e3 * w_ref:.4f} mm (Kirchhoff; the shear deflection under a load patch one "
             "spacing wide adds about 2% at this ℓ/h, and the load on one column of the lattice dents it locally). "
             "Away from the load, where plate theory needs no patch, the columns at r = ℓ/2 and ℓ on the x axis "
             "against the Kelvin-function deflection line −P ℓ² kei(r/ℓ)/(2π D).\n\n"
             + _table(["layers", "Δx (m)", "particles", "centre w (mm)", "/ Kirchhoff", "w at ℓ/2 (mm)", "/ kei",
                       "w at ℓ (mm)", "/ kei"], rows))
    return setup, checks, "", {}


# the plate's half-width in characteristic lengths: at ±5 ℓ a free Kirchhoff plate deflects within 0.5% of
# the infinite plate's closed forms, at ±3 ℓ 6.5-8.9% more (plate_fe.py, tests/test_plate_fe.py)
PLATE_HALF = 5.0


def _plate_run(h, ell, load, layers, g, ramp, end, period, threads):
    """The floating plate of `water_plate` with `layers` particles through h: the centre deflection over
    the hold, the deflections at r = ℓ/2 and ℓ, and the particle count."""
    sp = h / layers
    half = (round(PLATE_HALF * ell / sp) + 0.5) * sp  # an odd count per side: a column on the centre
    d = RHO_I / RHO_W * h

    def column(x):  # the one column of particles at (x, 0)
        return {"box": {"min": [x - 0.4 * sp, -0.4 * sp, -1], "max": [x + 0.4 * sp, 0.4 * sp, 1]}}

    col = column(0.0)
    # rings at r = ℓ/2 and ℓ: the columns on the x axis there (away from the load's local dimple)
    rings = [(f"r{i}", round(f * ell / sp) * sp) for i, f in ((1, 0.5), (2, 1.0))]
    probes = [{"name": "centre", "body": "p", "region": col}] + [
        {"name": n, "body": "p", "region": column(x)} for n, x in rings]
    raw = {"title": "floating ice plate under a point load", "time": {"end": end},
           "output": {"history_every": period / 20, "max_displacement": probes},
           "materials": {"ice": _ice()},
           "bodies": {"p": {"material": "ice", "spacing": sp, "horizon": 3.015, "thin": True,
                            "shape": {"box": {"min": [-half, -half, -d], "max": [half, half, h - d]}}}},
           "loads": [{"body": "p", "region": col, "force": [0, 0, -load], "time": {"ramp": {"duration": ramp}}}],
           "gravity": {"acceleration": [0, 0, -g]}, "water": {}}
    hist = _run(raw, threads)
    sel = hist["time"] >= ramp + 0.25 * period
    w = float(hist["centre.max_displacement"][sel].mean())
    n = int(round((2 * half / sp) ** 2 * layers))
    return w, [(x, float(hist[f"{nm}.max_displacement"][sel].mean())) for nm, x in rings], n
