"""Level ice on water: the icebreaker of examples/icebreaker_floating.toml against Lindqvist (1989) and
Riska et al. (1997) (icepd.ice_resistance), at a thickness and speed. The sheet is 3 layers thick
(Δx = h/3) with `thin = true` and `flexural_strength`; its sides and far edge are far-field springs
scaled with Δx (docs/case-format.md)."""
from __future__ import annotations

import copy
import math

import numpy as np

from ..case import from_dict, load
from ..outputs.history import read
from ..ice_resistance import hull as hull_of, lindqvist, riska
from ..validate import Check, register, runs_dir
from .structures import EXAMPLES

EXAMPLE = EXAMPLES / "icebreaker_floating.toml"
RHO_I, RHO_W = 900.0, 1025.0


def level_ice_case(h=1.0, speed=2.572, end=None):
    """The example at thickness `h` and speed `speed`: Δx = h/3, the sheet at rest (base at
    −ρ_i h/ρ_w), each edge's spring region the outermost column, `k = E/(L w)` and `c = ρ c_L/w`
    with w = Δx and L = 34 m as in the example."""
    case = load(EXAMPLE)
    raw = copy.deepcopy(case.raw)
    sp = h / 3
    body = raw["bodies"]["sheet"]
    body["spacing"] = sp
    box = body["shape"]["box"]
    box["min"][2], box["max"][2] = -RHO_I / RHO_W * h, (1 - RHO_I / RHO_W) * h
    m = raw["materials"]["ice"]
    e, rho = m["youngs_modulus"], m["density"]
    k, c = e / (34.0 * sp), rho * math.sqrt(e / rho) / sp
    lo, hi = box["min"], box["max"]
    for b in raw["boundaries"]:
        r = b["region"]["box"]
        if b["name"] == "port_edge":
            r["min"][1] = hi[1] - sp
        elif b["name"] == "starboard_edge":
            r["max"][1] = lo[1] + sp
        else:
            r["min"][0] = hi[0] - sp
        b["spring"] = {"stiffness": [k, k, 0.0], "damping": [c, c, 0.0]}
    raw["structures"]["hull"]["velocity"][0] = speed
    if end is not None:
        raw["time"]["end"] = end
    raw["title"] = raw["title"].replace("h = 1 m, 2.572 m/s", f"h = {h:g} m, {speed:g} m/s")
    return from_dict(raw, EXAMPLE)


def _folder(h, speed):
    return runs_dir() / f"icebreaker_water_h{h:g}_v{speed:g}"


def resistance(case, folder, window):
    """Mean resistance −fx, vertical load fz and their ratio over `window` (s) from the run's
    interval means (history.csv `hull.mean_*`)."""
    hist = read(folder / "history.csv")
    t = hist["time"]
    w = (t >= window[0]) & (t <= window[1])
    r, z = -float(hist["hull.mean_fx"][w].mean()), float(hist["hull.mean_fz"][w].mean())
    return {"resistance": r, "vertical": z, "ratio": z / r, "hist": hist}


@register("icebreaker_water", "Icebreaker in level ice on water: mean resistance against Lindqvist and Riska",
          quick=False)
def icebreaker_water(quick=False, threads=0):
    from ..run.driver import ensure_run

    h, speed = 2.0, 2.572
    case = level_ice_case(h, speed)
    folder = _folder(h, speed)
    s = ensure_run(case, folder, threads)
    spec = case.raw["structures"]["hull"]["shape"]["hull"]
    hl = hull_of(**spec)
    mat = case.materials["ice"]
    mu = case.structures["hull"].friction
    lq = lindqvist(hl, h, speed, flexural_strength=mat.flexural_strength, friction=mu,
                   youngs_modulus=mat.youngs_modulus)
    rk = riska(hl, h, speed)
    # the bow (stem to shoulder, l_b + 1 m of approach) is in the ice from t_bow; the stem is 25 m from
    # the far edge at t_far
    t_bow = (hl.bow_length + 1.0) / speed
    length = case.bodies["sheet"].shape.params[3]
    t_far = (length - 25.0 + 1.0) / speed
    window = (t_bow, min(t_far, case.end))
    res = resistance(case, folder, window)
    checks = [Check(f"mean resistance / Lindqvist total, h = {h:g} m, {speed:g} m/s ({window[0]:.0f}–{window[1]:.0f} s)",
                    res["resistance"] / lq.total, 1.0, 0.30, "Lindqvist (1989), this hull's dimensions and angles"),
              Check("mean resistance / Lindqvist breaking (crushing and bending with speed factor)",
                    res["resistance"] / lq.breaking, 1.0, 0.30, "Lindqvist (1989): the bow's share")]
    hist = res["hist"]
    t = hist["time"]
    cum = [(a, b, -float(hist["hull.mean_fx"][(t >= a) & (t < b)].mean()))
           for a, b in zip(np.arange(0, case.end, 4.0), np.arange(4.0, case.end + 4.0, 4.0)) if (t >= a).any()]
    setup = (f"`icepd validate icebreaker_water` runs `examples/icebreaker_floating.toml` at h = {h:g} m (Δx = "
             f"{h / 3:.3f} m, 3 layers, `thin = true`, σ_f = {mat.flexural_strength / 1e6:g} MPa, E = "
             f"{mat.youngs_modulus / 1e9:g} GPa, μ = {mu:g}) at {speed:g} m/s into a {length:g} m x 68 m sheet "
             f"floating at rest in sea water, its sides and far edge held by far-field springs (run folder {folder}: "
             f"{s['particles']:,} particles, {s['steps']:,} steps, {s['wall_seconds'] / 60:.0f} min). The mean is "
             f"over {window[0]:.1f}–{window[1]:.1f} s: from the bow's shoulder entering the ice (bow length "
             f"{hl.bow_length:.1f} m) to the stem 25 m from the far edge; the parallel midbody is not yet in the ice, "
             "so the submersion along the bottom is only starting.\n\n"
             f"| quantity | icepd | Lindqvist | Riska |\n|---|---|---|---|\n"
             f"| mean resistance (kN) | {res['resistance'] / 1e3:.0f} | {lq.total / 1e3:.0f} | {rk / 1e3:.0f} |\n"
             f"| breaking: crushing + bending x speed factor (kN) | | {lq.breaking / 1e3:.0f} | |\n"
             f"| submersion x speed factor (kN) | | {lq.submersion_at_speed / 1e3:.0f} | |\n"
             f"| mean vertical load (kN) | {res['vertical'] / 1e3:.0f} | | |\n"
             f"| vertical / horizontal | {res['ratio']:.2f} | | |\n\n"
             "Mean resistance over 4 s spans (kN): "
             + ", ".join(f"{a:.0f}–{b:.0f} s {r / 1e3:.0f}" for a, b, r in cum) + ".")
    return setup, checks, "", {"results": {k: v for k, v in res.items() if k != "hist"},
                               "lindqvist": lq.total, "lindqvist_breaking": lq.breaking, "riska": rk}
