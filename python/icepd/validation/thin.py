"""Thin bodies against plate and beam theory (docs/theory.md §6b): a cantilever under a tip load, a
simply supported square plate under a uniform pressure and a beam on an elastic foundation, each at
a few layers through the thickness, without correction, with the surface correction and with
`thin = true`. Each is run explicitly with its load ramped over several periods of its lowest mode
and held; the deflection is the mean over the hold. (The clamped strip is `plate_bending`.)"""
from __future__ import annotations

import copy
import math

import numpy as np

from ..case import from_dict
from ..validate import Check, register
from .structures import EXAMPLES

STEEL = {"model": "pmb", "density": 7800.0, "youngs_modulus": 210.0e9, "critical_stretch": 0.01}
E, NU = 210.0e9, 0.25  # PMB: ν = 1/4
G = E / (2 * (1 + NU))
KAPPA = 5.0 / 6.0  # Timoshenko shear coefficient of a rectangle
THICK = 0.012  # m, every case

CORRECTIONS = {"off": {}, "surface": {"surface_correction": True}, "thin": {"thin": True}}


def _box(lo, hi):
    return {"box": {"min": list(lo), "max": list(hi)}}


def _probe(name, lo, hi):
    return {"name": name, "body": "b", "region": _box(lo, hi)}


def _case(title, shape, correction, spacing, end, loads, boundaries=(), probes=(), floating=None):
    body = {"material": "steel", "spacing": spacing, "horizon": 3.015, "shape": shape,
            **CORRECTIONS[correction]}
    if floating:
        body["floating"] = floating
    raw = {"title": title, "time": {"end": end},
           "output": {"history_every": 2.0e-5, "max_displacement": list(probes)},
           "materials": {"steel": dict(STEEL)}, "bodies": {"b": body},
           "boundaries": [dict(b, body="b") for b in boundaries], "loads": [dict(x, body="b") for x in loads]}
    return from_dict(raw, EXAMPLES / "thin.toml")


def timoshenko_cantilever(load, arm, width):
    """Tip deflection P L³/(3EI) + P L/(κGA) of a 12 mm steel cantilever."""
    return load * arm ** 3 / (3 * E * width * THICK ** 3 / 12) + load * arm / (KAPPA * G * width * THICK)


def _hold(case, names, hold, threads):
    """Mean over t >= hold of each named max_displacement column, and the largest peak-to-peak."""
    from ..run.driver import run

    h = run(case, None, threads=threads, progress=False).history
    sel = h["time"] >= hold
    cols = [h[f"{n}.max_displacement"][sel] for n in names]
    return [float(np.mean(c)) for c in cols], max(float(np.ptp(c)) for c in cols)


def _variants(quick):
    """(layers, correction, at_face): the quick variant 3 layers in every form, 2-4 layers thin held at
    the clamp face and 2-3 held at the particles; the full one 2 to 6 layers in every form held at the
    particles, and thin held at the face."""
    if quick:
        return [(3, "off", False), (3, "surface", False), (3, "thin", False), (3, "thin", True), (4, "thin", True),
                (2, "thin", False), (2, "thin", True)]
    return ([(n, c, False) for n in (2, 3, 4, 6) for c in ("off", "surface", "thin")]
            + [(n, "thin", True) for n in (2, 3, 4, 6)])


def _held(at_face):
    """How a variant's clamp holds the body, for the tables."""
    return "face" if at_face else "particles"


def _table(head, rows):
    out = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    out += ["| " + " | ".join(r) + " |" for r in rows]
    return "\n".join(out)


def cantilever_case(layers, correction, length=0.12, width=0.036, load=100.0, ramp=8.0e-3, end=12.0e-3,
                    at_face=False):
    """A steel cantilever `length` from its clamp (two fixed columns; held at their face with
    `at_face`), `width` wide, 12 mm thick (thickness along x), with `load` N across its last column,
    ramped over `ramp` and held to `end`."""
    sp = THICK / layers
    return _case("steel cantilever under a tip load", _box([0, -2 * sp, 0], [THICK, length, width]), correction, sp,
                 end, [{"region": _box([-1, length - sp, -1], [1, 1, 1]), "force": [load, 0.0, 0.0],
                        "time": {"ramp": {"duration": ramp}}}],
                 [{"region": _box([-1, -1, -1], [1, 0, 1]), "fixed": ["x", "y", "z"], "at_face": at_face}],
                 [_probe("tip", [-1, length - sp, -1], [1, 1, 1])])


@register("thin_cantilever", "A steel cantilever 2-6 layers thick under a tip load: deflection against beam theory")
def thin_cantilever(quick=False, threads=0):
    length, width, load = 0.12, 0.036, 100.0
    rows, checks = [], []
    for layers, corr, face in _variants(quick):
        sp = THICK / layers
        (w,), osc = _hold(cantilever_case(layers, corr, length, width, load, at_face=face), ["tip"], 9.0e-3, threads)
        w_ref = timoshenko_cantilever(load, length - 0.5 * sp, width)  # arm: clamp face to the loaded column
        w_line = timoshenko_cantilever(load, length, width)  # arm from the first fixed column's centre
        rows.append([str(layers), f"{1e3 * sp:g}", corr, _held(face), f"{1e3 * w:.4f}", f"{1e3 * w_ref:.4f}",
                     f"{w / w_ref:.3f}", f"{w / w_line:.3f}", f"{1e3 * osc:.4f}"])
        if corr == "thin" and face:
            checks.append(Check(f"tip deflection / Timoshenko, {layers} layers, thin = true, at_face", w / w_ref, 1.0,
                                0.05, "Timoshenko cantilever P L³/(3EI) + P L/(κGA), κ = 5/6, E = 210 GPa, ν = 1/4"))
    setup = (f"A steel cantilever (E = 210 GPa, ν = 1/4) {1e3 * length:g} mm from its clamp (two fixed columns), "
             f"{1e3 * width:g} mm wide and 12 mm thick, with {load:g} N spread over its last column, ramped over 8 ms "
             "(about six periods of its first mode) and held to 12 ms; the tip deflection is the largest |u| of the "
             "last column, averaged over 9-12 ms. Lever arm: clamp face to the loaded column's centre; the "
             "second ratio takes it from the first fixed column's centre, half a spacing behind the face. Held at "
             "the particles (the default) the clamp acts there, at the first fixed column's centre; held at the "
             "face (`at_face = true`, docs/theory.md §6d) the bonds into the clamp are stiffened by the share of "
             "them inside its cells. The checks are the thin rows held at the face.\n\n"
             + _table(["layers", "Δx (mm)", "correction", "held at", "tip deflection (mm)", "Timoshenko (mm)", "ratio",
                       "ratio, arm + Δx/2", "oscillation over the hold (mm)"], rows))
    return setup, checks, "", {}


def navier_square(nu, terms=199):
    """Centre deflection `w D/(q a⁴)` and moment `M_x/(q a²)` of a simply supported square plate
    under a uniform pressure (Navier's double series, Timoshenko & Woinowsky-Krieger §30)."""
    w = m = 0.0
    for i in range(1, terms, 2):
        for j in range(1, terms, 2):
            s = (-1) ** ((i + j) // 2 - 1)
            den = i * j * (i * i + j * j) ** 2
            w += s / den
            m += s * (i * i + nu * j * j) / den
    return 16 / math.pi ** 6 * w, 16 / math.pi ** 4 * m


def ss_plate_case(layers, correction, side=0.24, pressure=1.0e4):
    """A square steel plate `side` between its simply supported edges (the edge columns held along
    z through the thickness), 12 mm thick (along z), under `pressure` ramped over 6 ms and held to
    9 ms (times `plate_time(side)`), with deflection probes at the centre column and two spacings
    from it along x and y."""
    sp = THICK / layers
    f = plate_time(side)
    h, e = 0.5 * side, 0.25 * sp
    inner = round(side / sp) - 1  # columns between the supports, per side
    edges = [_box([-1, -1, -1], [-h + e, 1, 1]), _box([h - e, -1, -1], [1, 1, 1]),
             _box([-1, -1, -1], [1, -h + e, 1]), _box([-1, h - e, -1], [1, 1, 1])]
    probes = [_probe(n, [x - e, y - e, -1], [x + e, y + e, 1])
              for n, x, y in (("c", 0, 0), ("xp", 2 * sp, 0), ("xm", -2 * sp, 0),
                              ("yp", 0, 2 * sp), ("ym", 0, -2 * sp))]
    return _case("simply supported square steel plate under a uniform pressure",
                 _box([-h - sp / 2, -h - sp / 2, 0], [h + sp / 2, h + sp / 2, THICK]), correction, sp, 9.0e-3 * f,
                 [{"region": _box([-h + e, -h + e, -1], [h - e, h - e, 1]),
                   "force": [0.0, 0.0, -pressure * (inner * sp) ** 2], "time": {"ramp": {"duration": 6.0e-3 * f}}}],
                 [{"region": r, "fixed": ["z"]} for r in edges], probes)


def plate_time(side):
    """How much longer than the 240 mm plate's a plate `side` wide is loaded and held: the ratio of
    their first periods, (side/0.24)²."""
    return (side / 0.24) ** 2


@register("thin_plate", "A simply supported square steel plate 1-4 layers thick under pressure: "
                        "Kirchhoff's deflection and moment")
def thin_plate(quick=False, threads=0):
    side, q = 0.24, 1.0e4
    aw, am = navier_square(NU)
    d = E * THICK ** 3 / (12 * (1 - NU ** 2))
    # (layers, correction, side): one layer bends through pairs, whose edges soften a plate within a
    # horizon of them (docs/theory.md §6c), so it is measured at a/h = 20, 40 and 80
    variants = [(3, "off", side), (3, "thin", side), (2, "thin", side)]
    if not quick:
        variants += [(3, "surface", side), (4, "off", side), (4, "thin", side), (1, "thin", side),
                     (1, "thin", 2 * side), (1, "thin", 4 * side)]
    rows, checks = [], []
    for layers, corr, a in variants:
        sp = THICK / layers
        w_ref, m_ref = aw * q * a ** 4 / d, am * q * a ** 2
        (wc, xp, xm, yp, ym), osc = _hold(ss_plate_case(layers, corr, a, q), ["c", "xp", "xm", "yp", "ym"],
                                          6.5e-3 * plate_time(a), threads)
        kx, ky = (2 * wc - xp - xm) / (2 * sp) ** 2, (2 * wc - yp - ym) / (2 * sp) ** 2
        mx = d * (kx + NU * ky)  # the measured curvature with the continuum's D and ν
        rows.append([str(layers), f"{1e3 * sp:g}", f"{a / THICK:g}", corr, f"{1e3 * wc:.4f}", f"{1e3 * w_ref:.4f}",
                     f"{wc / w_ref:.3f}", f"{mx:.2f}", f"{m_ref:.2f}", f"{mx / m_ref:.3f}", f"{1e3 * osc:.4f}"])
        if corr == "thin" and (layers > 1 or a == 4 * side):
            at = f", a/h = {a / THICK:g}" if a != side else ""
            checks.append(Check(f"centre deflection / Kirchhoff, {layers} layers, thin = true{at}", wc / w_ref, 1.0,
                                0.05, f"Navier series: w = {aw:.5f} q a⁴/D, D = E h³/(12(1-ν²)), ν = 1/4"))
            checks.append(Check(f"centre moment / Kirchhoff, {layers} layers, thin = true{at}", mx / m_ref, 1.0,
                                0.05, f"Navier series: M_x = {am:.5f} q a² (ν = 1/4)"))
    setup = (f"A steel plate (E = 210 GPa, ν = 1/4) {1e3 * side:g} mm square between simply supported edges (the "
             f"edge columns held along z through the thickness, free in-plane), 12 mm thick (a/h = "
             f"{side / THICK:g}; one-layer plates, which bend through bending pairs, also at 40 and 80, as the "
             "table says), under "
             f"{q / 1e3:g} kPa applied as a force over its inner columns, ramped over 6 ms "
             "(about six periods of its first mode; (a/0.24 m)² times that for a wider plate) and held to 9 ms "
             "(likewise); deflections are each probe column's largest "
             "|u|, averaged over 6.5-9 ms. The centre moment is D (κ_x + ν κ_y) with the continuum's D and ν and "
             "the curvatures from the centre deflection and the probes two spacings away.\n\n"
             + _table(["layers", "Δx (mm)", "a/h", "correction", "centre w (mm)", "Kirchhoff (mm)", "ratio",
                       "M_x (N m/m)", "Kirchhoff (N m/m)", "ratio", "oscillation (mm)"], rows))
    return setup, checks, "", {}


def foundation_case(layers, correction, length=1.0, width=0.036, load=500.0, modulus=1.2e9):
    """A free steel strip `length` long (along y), `width` wide, 12 mm thick (along z) resting on a
    Winkler foundation of `modulus` N/m³ (`floating` with ρ_w g = modulus, ρ_w = 4e4 kg/m³), under
    `load` N on its middle column, ramped over 9 ms and held to 12 ms."""
    sp = THICK / layers
    rho_w = 4.0e4
    e = 0.25 * sp
    return _case("steel strip on an elastic foundation under a point load",
                 _box([0, -length / 2, 0], [width, length / 2, THICK]), correction, sp, 12.0e-3,
                 [{"region": _box([-1, -sp / 2 - e, -1], [1, sp / 2 - e, 1]), "force": [0.0, 0.0, -load],
                   "time": {"ramp": {"duration": 9.0e-3}}}],
                 probes=[_probe("mid", [-1, -sp / 2 - e, -1], [1, sp / 2 - e, 1])],
                 floating={"water_density": rho_w, "gravity": modulus / rho_w})


@register("thin_foundation", "A steel strip 3-4 layers thick on an elastic foundation under a point load: "
                             "Hetényi's deflection")
def thin_foundation(quick=False, threads=0):
    length, width, load, k0 = 1.0, 0.036, 500.0, 1.2e9
    k = k0 * width  # N/m per m of beam
    inertia = width * THICK ** 3 / 12
    lam = (k / (4 * E * inertia)) ** 0.25
    w_ref = load * lam / (2 * k)
    variants = [(3, "off"), (3, "thin"), (4, "thin")] + ([] if quick else [(3, "surface"), (6, "thin")])
    rows, checks = [], []
    for layers, corr in variants:
        sp = THICK / layers
        (w,), osc = _hold(foundation_case(layers, corr, length, width, load, k0), ["mid"], 9.5e-3, threads)
        rows.append([str(layers), f"{1e3 * sp:g}", corr, f"{1e3 * w:.4f}", f"{1e3 * w_ref:.4f}", f"{w / w_ref:.3f}",
                     f"{1e3 * osc:.4f}"])
        if corr == "thin":
            checks.append(Check(f"deflection under the load / Hetényi, {layers} layers, thin = true", w / w_ref, 1.0,
                                0.05, "Hetényi (1946): infinite beam on a Winkler foundation, w = P λ/(2k), "
                                      "λ = (k/(4EI))^(1/4)"))
    setup = (f"A free steel strip (E = 210 GPa) {length:g} m long, {1e3 * width:g} mm wide, 12 mm thick, on a "
             f"Winkler foundation of {k0:.3g} N/m³ (`floating` with ρ_w = 4e4 kg/m³ and g = {k0 / 4e4:g} m/s², so "
             f"that ρ_w g is the modulus and the strip never lifts clear), under {load:g} N on its middle column, "
             "ramped over 9 ms (about five periods of its foundation mode) and held to 12 ms; the deflection is "
             f"the largest |u| of the loaded column, averaged over 9.5-12 ms. λ = {lam:.3f} /m, so the strip's "
             f"half-length is {lam * length / 2:.1f}/λ: infinite for the deflection under the load to well under "
             "1%.\n\n"
             + _table(["layers", "Δx (mm)", "correction", "deflection (mm)", "Hetényi (mm)", "ratio",
                       "oscillation (mm)"], rows))
    return setup, checks, "", {}


# Leissa (1969), NASA SP-160 Table 4.23: ω a² sqrt(ρh/D) of a clamped square plate; for a clamped
# boundary the values do not depend on ν (the twist term integrates to zero)
LEISSA_CLAMPED = {"(1,1)": 35.985, "(2,1)": 73.394, "(2,2)": 108.22}


def clamped_plate_case(layers, correction, side=0.48):
    """A square steel plate `side` between clamp faces, 12 mm thick (along z), each edge clamped by
    two fixed columns outside the faces."""
    sp = THICK / layers
    h, e = 0.5 * side, 0.25 * sp
    clamps = [_box([-1, -1, -1], [-h + e, 1, 1]), _box([h - e, -1, -1], [1, 1, 1]),
              _box([-1, -1, -1], [1, -h + e, 1]), _box([-1, h - e, -1], [1, 1, 1])]
    return _case("clamped square steel plate, free vibration", _box([-h - 2 * sp, -h - 2 * sp, 0],
                 [h + 2 * sp, h + 2 * sp, THICK]), correction, sp, 1.0e-3, [],
                 [{"region": r, "fixed": ["x", "y", "z"]} for r in clamps])


def _mode_shapes(x, y, side):
    """Trial shapes of the three symmetry classes (symmetric-symmetric, antisymmetric-symmetric,
    antisymmetric-antisymmetric), zero with zero slope at the clamp faces."""
    u, v = 2 * math.pi * (x / side + 0.5), 2 * math.pi * (y / side + 0.5)
    inside = (np.abs(x) < side / 2) & (np.abs(y) < side / 2)
    s = lambda t: 1 - np.cos(t)  # noqa: E731  clamped, symmetric
    a = lambda t: np.sin(t) * (1 - np.cos(t))  # noqa: E731  clamped, antisymmetric
    return {"(1,1)": s(u) * s(v) * inside, "(2,1)": a(u) * s(v) * inside, "(2,2)": a(u) * a(v) * inside}


def plate_frequencies(case, side, threads, periods=12):
    """Free vibration from an initial velocity in the three trial shapes: each shape's modal
    coordinate (the deflection projected on it) is recorded and its lowest spectral peak found
    (Hann window, zero-padded, parabolic interpolation). Returns {mode: Hz} and the record length."""
    from ..model import build

    m = build(case, threads)
    sim = m.sim
    x0 = sim.reference_positions()
    shapes = _mode_shapes(x0[:, 0], x0[:, 1], side)
    vel = np.zeros_like(x0)
    vel[:, 2] = 1e-3 * sum(shapes.values())
    sim.set_velocities(vel)
    d = E * THICK ** 3 / (12 * (1 - NU ** 2))
    f1 = LEISSA_CLAMPED["(1,1)"] / (2 * math.pi * side ** 2) * math.sqrt(d / (STEEL["density"] * THICK))
    every = max(1, int(1.0 / (40 * 5.0 * f1 * sim.dt)))  # 40 samples per period of the highest mode
    n = int(periods / f1 / (every * sim.dt))
    rec = np.zeros((n, 3))
    for k in range(n):
        sim.advance(every)
        w = sim.displacements()[:, 2]
        rec[k] = [w @ shapes[name] for name in shapes]
    ts = every * sim.dt
    out = {}
    for j, name in enumerate(shapes):
        q = (rec[:, j] - rec[:, j].mean()) * np.hanning(n)
        spec_ = np.abs(np.fft.rfft(q, 16 * n))
        f = np.fft.rfftfreq(16 * n, ts)
        lo = int(0.5 * f1 / f[1])  # above the static drift
        i = lo + int(np.argmax(spec_[lo:]))
        big = spec_[i]  # the lowest strong peak: the first local maximum above a third of the largest
        for k in range(lo + 1, len(spec_) - 1):
            if spec_[k] > spec_[k - 1] and spec_[k] >= spec_[k + 1] and spec_[k] > big / 3:
                i = k
                break
        a_, b_, c_ = np.log(spec_[i - 1:i + 2])
        off = 0.5 * (a_ - c_) / (a_ - 2 * b_ + c_)
        out[name] = (i + off) * f[1]
    return out, n * ts


@register("thin_modes", "A clamped square steel plate 3-4 layers thick: its first three natural frequencies "
                        "against Leissa")
def thin_modes(quick=False, threads=0):
    side = 0.48  # a/h = 40: at a/h = 20 shear and rotary inertia lower the (2,2) frequency by several %
    d = E * THICK ** 3 / (12 * (1 - NU ** 2))
    base = math.sqrt(d / (STEEL["density"] * THICK)) / (2 * math.pi * side ** 2)
    variants = [(3, "thin")] + ([] if quick else [(3, "off"), (4, "thin")])
    rows, checks = [], []
    for layers, corr in variants:
        sp = THICK / layers
        freqs, rec = plate_frequencies(clamped_plate_case(layers, corr, side), side, threads)
        cells = [str(layers), f"{1e3 * sp:g}", corr]
        for mode, lam in LEISSA_CLAMPED.items():
            ref = lam * base
            ref_line = lam * base * (side / (side + sp)) ** 2  # clamp lines at the first fixed columns
            cells += [f"{freqs[mode]:.0f}", f"{ref:.0f}", f"{freqs[mode] / ref:.3f}", f"{freqs[mode] / ref_line:.3f}"]
            if corr == "thin":
                checks.append(Check(f"mode {mode} frequency / Leissa, {layers} layers, thin = true", freqs[mode] / ref,
                                    1.0, 0.05, f"Leissa (1969) clamped square plate: ω a² sqrt(ρh/D) = {lam}"))
        rows.append(cells + [f"{1e3 * rec:.2f}"])
    head = ["layers", "Δx (mm)", "correction"]
    for mode in LEISSA_CLAMPED:
        head += [f"{mode} (Hz)", "Leissa (Hz)", "ratio", "ratio, a + Δx"]
    setup = (f"A steel plate (E = 210 GPa, ν = 1/4, ρ = 7800) {1e3 * side:g} mm square between clamp faces (two "
             "fixed columns outside each face), 12 mm thick (a/h = 40; at a/h = 20 the 3-layer plate's three "
             "frequencies came out 0.951, 0.930 and 0.913 of Leissa's thin-plate values, the higher modes lowered "
             "by shear and rotary inertia as in Mindlin's plate), set vibrating freely by an initial velocity of "
             "1 mm/s times the sum of three trial shapes, one per symmetry class ((1 − cos)(1 − cos), "
             "sin(1 − cos)(1 − cos), "
             "sin(1 − cos) sin(1 − cos)). Each class's modal coordinate (the deflection projected on its shape) is "
             "recorded for 12 periods of the fundamental and its lowest strong spectral peak taken (Hann window, "
             "16x zero padding, parabolic interpolation). Reference: Leissa (1969), ω a² sqrt(ρh/D) = 35.985, "
             "73.394, 108.22 with D = E h³/(12(1 − ν²)); the last ratio of each mode puts the clamp lines at the "
             "first fixed columns' centres, half a spacing behind the faces.\n\n"
             + _table(head + ["record (ms)"], rows))
    return setup, checks, "", {}


ICE = {"model": "pmb", "density": 900.0, "youngs_modulus": 5.0e9}


def flexure_case(layers, strength=0.5e6, given_stretch=False, span=0.3, width=0.036, end=0.055, moment=1.0,
                 ramp=0.05, zone=0.06):
    """A free ice beam (E = 5 GPa, flexural strength `strength`) `span` long, `width` wide and 12 mm
    thick (along x), bent by a pure moment: a couple ramped from 0 to `moment` N m over `ramp`, applied
    at each end as forces along the span, each layer's in proportion to its
    lever about the mid-plane, spread over the last `zone` of each end (a linear traction, so that
    no clamp concentrates the strain).
    `given_stretch` gives s0 = σ_f/E directly instead of `flexural_strength`."""
    sp = THICK / layers
    h, e = 0.5 * span, 0.25 * sp
    mat = dict(ICE, **({"critical_stretch": strength / ICE["youngs_modulus"]} if given_stretch
                       else {"flexural_strength": strength}))
    levers = [(k + 0.5) * sp - 0.5 * THICK for k in range(layers)]
    second = sum(z * z for z in levers)
    loads = []
    for sign, (lo, hi) in ((-1, (-1, -h + zone)), (1, (h - zone, 1))):
        for k, z in enumerate(levers):
            if abs(z) > 1e-12:
                xk = (k + 0.5) * sp
                loads.append({"region": _box([xk - e, lo, -1], [xk + e, hi, 1]),
                              "force": [0.0, sign * moment * z / second, 0.0], "time": {"ramp": {"duration": ramp}}})
    body = {"material": "ice", "spacing": sp, "horizon": 3.015, "thin": True,
            "shape": _box([0, -h, 0], [THICK, h, width])}
    raw = {"title": "ice beam in pure bending", "time": {"end": end}, "output": {"history_every": 2.0e-5},
           "materials": {"ice": mat}, "bodies": {"b": body}, "loads": [dict(x, body="b") for x in loads]}
    return from_dict(raw, EXAMPLES / "thin.toml")


def _failure_moment(case, moment=1.0, ramp=0.05, threads=0):
    """The applied moment when the first bond breaks and when 0.1% of the bonds have (the crack),
    and where the first break is along the span (m)."""
    from ..model import build

    m = build(case, threads)
    sim = m.sim
    sim.advance(0)
    every = max(1, int(2.0e-5 / sim.dt))
    first = where = None
    while sim.time < case.end:
        sim.advance(every)
        d = sim.damage()
        broken = float(np.mean(d))  # damage is the broken share of each particle's bonds
        if first is None and broken > 0:
            first = min(sim.time / ramp, 1.0) * moment
            where = float(sim.reference_positions()[int(np.argmax(d)), 1])
        if broken > 1e-3:
            return first, min(sim.time / ramp, 1.0) * moment, where
    return first, None, where


def four_point_case(layers, strength=0.5e6, span=0.24, width=0.036, overhang=0.03, moment=1.0, steps=1000):
    """A free ice beam (E = 5 GPa, flexural strength `strength`, 12 mm thick along x, `thin = true`) on
    two supports `span` apart (a particle column held along x through the thickness at each), loaded
    across its thickness at its third points (a column each), solved by dynamic relaxation (docs/theory.md
    §16) in `steps` load steps that raise the moment between the load points from 0 to `moment`
    (N m). Returns the case and the y of the load and support columns."""
    sp = THICK / layers
    half = 0.5 * span + overhang
    col = lambda y: (math.floor((y + half) / sp) + 0.5) * sp - half  # the lattice column at y
    y_support, y_load = col(0.5 * span), col(span / 6)
    band = lambda y: _box([-1, y - 0.5 * sp, -1], [1, y + 0.5 * sp, 1])
    body = {"material": "ice", "spacing": sp, "horizon": 3.015, "thin": True,
            "shape": _box([0, -half, 0], [THICK, half, width])}
    push = moment / (y_support - y_load)  # each load column's force: M = F (support − load)
    raw = {"title": "ice beam in four-point bending", "time": {"end": 1.0},
           "solver": {"kind": "dynamic_relaxation", "load_steps": steps, "tolerance": 1e-4},
           "output": {"history_every": 1.0},
           "materials": {"ice": dict(ICE, flexural_strength=strength)}, "bodies": {"b": body},
           "boundaries": [{"body": "b", "region": band(s * y_support), "fixed": ["x"]} for s in (-1, 1)],
           "loads": [{"body": "b", "region": band(s * y_load), "force": [push, 0.0, 0.0],
                      "time": {"ramp": {"duration": 1.0}}} for s in (-1, 1)]}
    return from_dict(raw, EXAMPLES / "thin.toml"), y_load, y_support


def relaxed_flexure_case(layers, strength=0.5e6, zone=0.06, steps=1000):
    """`flexure_case`'s end couples solved by dynamic relaxation: the same loads raised from 0 to 1 N m
    over `steps` load steps."""
    raw = copy.deepcopy(flexure_case(layers, strength, zone=zone).raw)
    raw["time"] = {"end": 1.0}
    raw["solver"] = {"kind": "dynamic_relaxation", "load_steps": steps, "tolerance": 1e-4}
    raw["output"] = {"history_every": 1.0}
    for load in raw["loads"]:
        load["time"] = {"ramp": {"duration": 1.0}}
    return from_dict(raw, EXAMPLES / "thin.toml")


def _largest_stretch(x0, y, spacing, horizon):
    """Over every bond of a lattice body at reference positions `x0` (pairs of particles closer than
    the horizon there), the largest stretch at positions `y`, and the y of that bond's midpoint."""
    cell = np.rint(x0 / spacing - 0.5).astype(int)
    cell -= cell.min(axis=0)
    grid = -np.ones(cell.max(axis=0) + 1, dtype=int)
    grid[tuple(cell.T)] = np.arange(len(x0))
    reach = int(math.ceil(horizon / spacing))
    best, where = -np.inf, math.nan
    for off in np.ndindex(*(2 * reach + 1,) * 3):
        o = np.array(off) - reach
        if tuple(o) <= (0, 0, 0) or np.linalg.norm(o) * spacing > horizon:
            continue  # each bond once (one of ±o), within the horizon
        to = cell + o
        ok = np.all((to >= 0) & (to < grid.shape), axis=1)
        i = np.nonzero(ok)[0]
        j = grid[tuple(to[ok].T)]
        i, j = i[j >= 0], j[j >= 0]
        if len(i) == 0:
            continue
        s = np.linalg.norm(y[j] - y[i], axis=1) / np.linalg.norm(x0[j] - x0[i], axis=1) - 1.0
        k = int(np.argmax(s))
        if s[k] > best:
            best, where = float(s[k]), float(0.5 * (x0[i[k], 1] + x0[j[k], 1]))
    return best, where


def _static_failure_moment(case, moment=1.0, threads=0):
    """The moment of the first load step in which bonds break (the relaxation of that step may not
    converge: the broken beam is a mechanism), the moment of the step before and its largest bond
    stretch over s0, and where along the span that bond was (m)."""
    from .. import _core
    from ..model import build

    m = build(case, threads)
    sim, body = m.sim, case.bodies["b"]
    x0 = last = sim.reference_positions()
    broke = math.inf
    while sim.step < m.steps:
        try:
            sim.advance(1)
        except _core.InstabilityError:
            broke = (sim.step + 1) * moment / m.steps  # the model keeps the step before
            break
        if sim.damage().max() > 0:
            broke = sim.step * moment / m.steps
            break
        last = sim.positions()
    s, where = _largest_stretch(x0, last, body.spacing, body.horizon * body.spacing)
    return broke, broke - moment / m.steps, s / float(sim.critical_stretch()[0]), where


@register("thin_flexure", "An ice beam 2-6 layers thick in bending: the failure moment against its flexural "
                          "strength, in four-point bending and under end couples")
def thin_flexure(quick=False, threads=0):
    strength, width = 0.5e6, 0.036
    ref_of = lambda sp, b: strength * round(b / sp) * sp * THICK ** 2 / 6
    # four-point bending, static (the checks): layers, width, span
    bent = [(2, width, 0.24), (3, width, 0.24)]
    if not quick:
        bent += [(4, width, 0.24), (6, width, 0.24), (2, 2 * width, 0.24), (2, width, 0.36)]
    rows4, checks = [], []
    for layers, b, span in bent:
        sp = THICK / layers
        case, y_load, _ = four_point_case(layers, strength, span=span, width=b)
        broke, before, ratio, where = _static_failure_moment(case, threads=threads)
        ref = ref_of(sp, b)
        rows4.append([str(layers), f"{1e3 * sp:g}", f"{1e3 * b:g}", f"{1e3 * span:g}", f"{broke:.4f}", f"{ref:.4f}",
                      f"{broke / ref:.3f}", f"{before / ratio / ref:.3f}", f"{1e3 * abs(where):.0f}",
                      f"{1e3 * y_load:.0f}"])
        if b == width and span == 0.24:
            checks.append(Check(f"four-point bending: moment at the first bond break / σ_f b h²/6, {layers} layers",
                                broke / ref, 1.0, 0.05,
                                "beam theory: the outer fibre reaches σ_f = 0.5 MPa at M = σ_f b h²/6"))
    # end couples relaxed statically: where the load enters along the span
    rows_r = []
    for layers, zone in [(2, 0.06)] + ([] if quick else [(2, 0.12), (3, 0.06)]):
        sp = THICK / layers
        broke, _, _, where = _static_failure_moment(relaxed_flexure_case(layers, strength, zone), threads=threads)
        ref = ref_of(sp, width)
        rows_r.append([str(layers), f"{1e3 * sp:g}", f"{1e3 * zone:g}", f"{broke:.4f}", f"{broke / ref:.3f}",
                       f"{1e3 * abs(where):.0f}", f"{1e3 * (0.15 - zone):.0f}"])
    # end couples, explicit (a load introduced along the span)
    variants = [(3, False, 0.06), (3, True, 0.06), (4, False, 0.06), (2, False, 0.06)]
    if not quick:
        variants += [(3, False, 0.008), (3, False, 0.024), (3, False, 0.048), (6, False, 0.06), (4, True, 0.06),
                     (2, False, 0.09), (2, False, 0.12), (3, False, 0.12)]
    rows = []
    for layers, given, zone in variants:
        sp = THICK / layers
        first, crack, where = _failure_moment(flexure_case(layers, strength, given, width=width, zone=zone),
                                              threads=threads)
        ref = ref_of(sp, width)
        s0 = strength / ICE["youngs_modulus"] * (1 if given else 1 - 1 / layers)
        how = "s0 = σ_f/E given" if given else "flexural_strength"
        if first is None:  # never broke within the ramp: the row says so and the check fails
            first, where = math.inf, math.nan
        crack = math.inf if crack is None else crack
        rows.append([str(layers), f"{1e3 * sp:g}", how, f"{1e3 * zone:g}", f"{s0:.4e}", f"{first:.4f}", f"{crack:.4f}",
                     f"{ref:.4f}", f"{first / ref:.3f}", f"{crack / ref:.3f}", f"{1e3 * where:.0f}"])
        # two layers: the load introduced along the span is the limit this measures (setup), not a check
        if not given and zone == 0.06 and layers >= 3:
            checks.append(Check(f"end couples: moment at the first bond break / σ_f b h²/6, {layers} layers",
                                first / ref, 1.0, 0.05,
                                "beam theory: the outer fibre reaches σ_f = 0.5 MPa at M = σ_f b h²/6"))
    setup = ("Ice beams (PMB, E = 5 GPa, ρ = 900, `thin = true`) 12 mm thick with `flexural_strength = 0.5e6` Pa "
             "(s0 = (σ_f/E)(1 − 1/n) at n layers, docs/theory.md §6b), broken two ways.\n\n"
             "**Four-point bending** (the checks; the way ice's flexural strength is measured): a beam 36 mm wide "
             "(or as the table says) on two supports 240 mm apart (or as the table says), 30 mm of overhang "
             "beyond each, a particle column held across the thickness at each support and pushed at each "
             "third point, solved by dynamic relaxation (docs/theory.md §16) in 1000 load steps that raise the "
             "moment between the load points from 0 to 1 N m (tolerance 1e-4). 'M at the first break' is the "
             "moment of the first load step in which bonds break; 'linear' predicts it from the step before "
             "(its moment over its largest bond stretch / s0, computed from the particles' positions); "
             "'largest stretch at |y|' is where that bond was: beside the load columns, within the span of "
             "constant moment.\n\n"
             + _table(["layers", "Δx (mm)", "width (mm)", "span (mm)", "M at the first break (N m)",
                       "σ_f b h²/6 (N m)", "ratio", "ratio, linear", "largest stretch at |y| (mm)",
                       "load columns at |y| (mm)"], rows4)
             + "\n\n**End couples** (explicit): a free beam 300 mm long and 36 mm wide bent by a pure moment "
             "ramped from 0 to 1 N m over 50 ms (it reaches σ_f b h²/6 after about seven periods of the beam's "
             "first free mode): at each end, forces along the span spread over a load zone (60 mm unless the "
             "table says otherwise), each layer's in proportion to its lever about the mid-plane (a linear "
             "traction; driving the ends by prescribed rotation instead clamps them, and the bonds at the clamp "
             "break first, at 0.79 of the moment). The first break is at the inner end of the load zone, where "
             "the moment enters the beam, so the moment read there is a lower bound of the span's strength that "
             "rises toward σ_f b h²/6 as the zone lengthens. The moment is read when the first bond breaks and "
             "when 0.1% have (the crack through); 'at' is where along the span the first break is. Beside it, "
             "the same beam with s0 = σ_f/E given as `critical_stretch`. At 2 layers the bonds carry about half "
             "the bending in the span and bending pairs the rest (docs/theory.md §6c); in the load zone the "
             "moment enters as forces on the particles, which the bonds take alone, so at 2 layers the first "
             "break comes 5-8% early (the same beams relaxed statically in the last table, as four-point "
             "bending is): a limit of two layers where a load enters along the span, which four-point bending "
             "does not have, and not a check.\n\n"
             + _table(["layers", "Δx (mm)", "strength from", "load zone (mm)", "s0", "M at the first break (N m)",
                       "M at 0.1% broken (N m)", "σ_f b h²/6 (N m)", "ratio, first", "ratio, 0.1%",
                       "first break at y (mm)"], rows)
             + "\n\nThe end couples relaxed statically (1000 load steps to 1 N m, as four-point bending):\n\n"
             + _table(["layers", "Δx (mm)", "load zone (mm)", "M at the first break (N m)", "ratio",
                       "largest stretch at |y| (mm)", "load zone's inner end at |y| (mm)"], rows_r))
    return setup, checks, "", {}
