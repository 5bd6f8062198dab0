"""Level ice pushed into a 45° upward-breaking cone against Croasdale and Cammaert (1994), the method
of ISO 19906 A.8.2.4.4.3 (icepd.cone_load). The sheet floats at rest in sea water under real gravity,
3 layers thick (Δx = h/3) with `thin = true`, `flexural_strength`, `compressive_strength` and
`pressure_hardening`; it starts at rest touching the cone, pushed at a speed ramped to the drift
speed over 1 s by a rigid frictionless box at its back face, its sides held by far-field springs
(docs/case-format.md), wide enough for the circumferential crack of the method (radius about
w/2 + π L_c/4 around the cone)."""
from __future__ import annotations

import math

import numpy as np

from ..case import from_dict
from ..cone_load import croasdale
from ..outputs.history import read
from ..validate import Check, figure, register, runs_dir
from .structures import EXAMPLES

RHO_I, RHO_W, G, E, SIGMA_F, MU, NU = 900.0, 1025.0, 9.81, 5.0e9, 0.5e6, 0.1, 0.25
SIGMA_C, ALPHA = 3.0e6, 1.0  # compressive strength (ISO 19906's C_R for the Arctic, 2.8 MPa), pressure hardening
DIAMETER, ANGLE, SPEED = 2.0, 45.0, 0.5  # waterline diameter (m), slope (degrees), drift (m/s)
SOURCE = "Croasdale & Cammaert (1994), ISO 19906 A.8.2.4.4.3 (icepd.cone_load), clean cone, no rubble"


def crack_radius(h):
    """The radius of the method's circumferential crack about the cone's axis, w/2 + π L_c/4."""
    lc = (E * h ** 3 / (12 * RHO_W * G * (1 - NU ** 2))) ** 0.25
    return DIAMETER / 2 + math.pi * lc / 4


def cone_case(h, end=2.0, hardening=True):
    """The sheet h thick, 2.8 crack radii wide and 1.8 long, its lowest front particles touching the
    cone's side (their contact radius Δx/2 from it across the slope, and 0.2% more); without
    `hardening`, the ice has neither `compressive_strength` nor `pressure_hardening`."""
    sp = h / 3
    base = -RHO_I / RHO_W * h
    rc = crack_radius(h)
    half = round(1.4 * rc / sp) * sp
    length = round(1.8 * rc / sp) * sp
    # the cone's axis: its side at the height of the sheet's lowest particles Δx/(2 sin α) ahead of them
    zb = -1.0  # the cone's base, below the sheet
    r_low = DIAMETER / 2 + (0.0 - (base + sp / 2)) / math.tan(math.radians(ANGLE))
    axis_x = length - sp / 2 + 0.5 * 1.002 * sp / math.sin(math.radians(ANGLE)) + r_low
    k, c = E / (2 * half * sp), RHO_I * math.sqrt(E / RHO_I) / sp
    radius = DIAMETER / 2 + (0.0 - zb) / math.tan(math.radians(ANGLE))
    raw = {
        "title": f"level ice h = {h:g} m pushed at {SPEED:g} m/s into a {ANGLE:g} degree cone",
        "time": {"end": end},
        "output": {"history_every": 0.005, "frame_every": end / 6, "fields": ["damage", "displacement"]},
        "gravity": {"acceleration": [0.0, 0.0, -G]},
        "water": {"density": RHO_W},
        "materials": {"ice": {"model": "pmb", "density": RHO_I, "youngs_modulus": E, "flexural_strength": SIGMA_F,
                              **({"compressive_strength": SIGMA_C, "pressure_hardening": ALPHA} if hardening else {})}},
        "bodies": {"sheet": {"material": "ice", "spacing": sp, "horizon": 3.015, "thin": True,
                             "shape": {"box": {"min": [0.0, -half, base], "max": [length, half, base + h]}}}},
        "boundaries": [
            {"name": "port", "body": "sheet", "region": {"box": {"min": [sp, half - sp, -5], "max": [length + 1, half + 1, 5]}},
             "spring": {"stiffness": [0.0, k, 0.0], "damping": [0.0, c, 0.0]}},
            {"name": "starboard", "body": "sheet",
             "region": {"box": {"min": [sp, -half - 1, -5], "max": [length + 1, -half + sp, 5]}},
             "spring": {"stiffness": [0.0, k, 0.0], "damping": [0.0, c, 0.0]}},
        ],
        "structures": {"cone": {"shape": {"cone": {"base": [axis_x, 0.0, zb], "axis": [0, 0, 1], "radius": radius,
                                                   "angle": ANGLE}},
                                "friction": MU},
                       # a rigid frictionless pusher touching the back face: the sheet's edge free to turn
                       # and slide across (a pushed edge layer or column tore off there)
                       "pusher": {"shape": {"box": {"min": [-1.0, -half - 1, -2.0], "max": [-0.001 * sp, half + 1, 2.0]}},
                                  "velocity": [SPEED, 0.0, 0.0], "time": {"ramp": {"duration": 1.0}}}},
    }
    return from_dict(raw, EXAMPLES / "ice_cone.toml")


def cone_loads(folder, smooth=0.05):
    """The cone's horizontal load (+x, the drift) and vertical load (downward on the cone, positive)
    from history.csv's interval means, as running means over `smooth` s: (time, H, V)."""
    hist = read(folder / "history.csv")
    t, fx, fz = hist["time"], hist["cone.mean_fx"], -hist["cone.mean_fz"]
    n = max(1, int(round(smooth / (t[1] - t[0]))))
    kern = np.ones(n) / n
    return t, np.convolve(fx, kern, mode="same"), np.convolve(fz, kern, mode="same")


@register("ice_cone", "Level ice pushed into a 45° cone: horizontal and vertical load against Croasdale "
          "(ISO 19906)", quick=False)
def ice_cone(quick=False, threads=0):
    from ..run.driver import ensure_run

    checks, rows, curves = [], [], []
    for h, hardening in ((0.3, True), (0.4, True), (0.3, False)):
        case = cone_case(h, hardening=hardening)
        folder = runs_dir() / f"ice_cone_h{h:g}{'' if hardening else '_plain'}"
        s = ensure_run(case, folder, threads)
        ref = croasdale(DIAMETER, ANGLE, h, flexural_strength=SIGMA_F, youngs_modulus=E, friction=MU,
                        ice_density=RHO_I, water_density=RHO_W, poisson=NU, turning=False)
        t, hx, vz = cone_loads(folder)
        k = int(np.argmax(hx))
        after = t > t[k] + 0.1
        if hardening:
            checks.append(Check(f"peak horizontal load (0.05 s mean) / Croasdale H, h = {h:g} m", hx[k] / ref.horizontal,
                                1.0, 0.30, SOURCE))
            checks.append(Check(f"vertical load at that peak / Croasdale V = H/ξ, h = {h:g} m", vz[k] / ref.vertical,
                                1.0, 0.30, SOURCE))
        frag = s["fragments"]["sheet"]["largest_mass_share"]
        curves.append((h, hardening, t, hx, vz, ref, folder))
        rows.append(f"| {h:g} | {'σ_c 3 MPa, α = 1' if hardening else 'none'} | {s['particles']:,} | "
                    f"{crack_radius(h):.2f} | {hx[k] / 1e3:.1f} | {t[k]:.2f} | {vz[k] / 1e3:.1f} | "
                    f"{float(hx[after].mean()) / 1e3:.1f} | {ref.horizontal / 1e3:.1f} | {ref.vertical / 1e3:.1f} | "
                    f"{hx[k] / ref.horizontal:.2f} | {frag:.2f} | {s['wall_seconds'] / 60:.1f} |")
    setup = (f"A level sheet (E = {E / 1e9:g} GPa, PMB ν = 1/4, σ_f = {SIGMA_F / 1e6:g} MPa as `flexural_strength`, "
             f"ρ = {RHO_I:g} kg/m³) floating at rest in sea water ({RHO_W:g} kg/m³, g = {G:g} m/s²), 3 layers "
             f"(Δx = h/3, `thin = true`), touching a fixed {ANGLE:g}° cone of waterline diameter {DIAMETER:g} m "
             f"(μ = {MU:g}) and pushed into it at a speed ramped to {SPEED:g} m/s over 1 s by a rigid frictionless box "
             "touching its back face (the edge free to turn as the sheet pitches: pushing the edge column, or its "
             "middle layer, as a boundary tore the sheet there), its sides held by far-field springs (k = E/(W Δx), c = ρ c_L/Δx across), "
             "for 2 s. The sheet is 2.8 crack radii wide and 1.8 long (the radius w/2 + π L_c/4 of the method's "
             "circumferential crack). The ice has a compressive strength of 3 MPa and `pressure_hardening` = 1 "
             "(docs/theory.md §15d); the last row has neither, as an elastic-brittle PMB sheet. Loads from "
             "history.csv's `cone.mean_fx`, `cone.mean_fz` (vertical: downward on the cone) as 0.05 s running "
             "means; the checks take the largest horizontal load and the vertical load at that moment against "
             "Croasdale's H and V = H/ξ for a clean cone (no rubble, no turning blocks).\n\n"
             "| h (m) | compression | particles | crack radius (m) | peak H (kN) | at (s) | V then (kN) | "
             "mean H after (kN) | Croasdale H (kN) | Croasdale V (kN) | peak / Croasdale | largest piece | wall (min) |"
             "\n|---|---|---|---|---|---|---|---|---|---|---|---|---|\n" + "\n".join(rows)
             + "\n\nLargest piece: the largest fragment's share of the sheet's mass at the end (summary.json `fragments`). "
             "Mean H after: from 0.1 s after the peak to the end.\n\n![cone loads](figures/ice_cone.png)")
    _plot(curves, figure("figures/ice_cone.png"))
    return setup, checks, "", {}


def _plot(curves, path):
    """Horizontal and vertical load against time beside Croasdale's, and each hardened sheet's damage
    seen from above at the end."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from ..outputs.frames import read_frames

    hard = [c for c in curves if c[1]]
    fig, axs = plt.subplots(1, 1 + len(hard), figsize=(4.6 * (1 + len(hard)), 3.6))
    for (h, hardening, t, hx, vz, ref, _), colour in zip(curves, ("C0", "C1", "C7")):
        label = f"h = {h:g} m" + ("" if hardening else ", no hardening")
        axs[0].plot(t, hx / 1e3, color=colour, label=f"H, {label}")
        axs[0].plot(t, vz / 1e3, color=colour, ls=":", lw=1)
        if hardening:
            axs[0].axhline(ref.horizontal / 1e3, color=colour, ls="--", lw=1)
    axs[0].set(xlabel="time (s)", ylabel="load on the cone (kN)",
               title="H (solid), V (dotted), Croasdale H (dashed)")
    axs[0].legend(fontsize=7)
    for ax, (h, _, _, _, _, _, folder) in zip(axs[1:], hard):
        last = read_frames(folder, -1)[0]
        xyz, damage = last.points, last.fields["damage"]
        near = xyz[:, 0] > xyz[:, 0].max() - 2.2 * crack_radius(h)
        ax.scatter(xyz[near, 0], xyz[near, 1], c=damage[near], s=1, cmap="viridis", vmin=0, vmax=1)
        ax.set(aspect="equal", xlabel="x (m)", ylabel="y (m)", title=f"damage at the end, h = {h:g} m")
    fig.tight_layout()
    fig.savefig(path, dpi=80)
    plt.close(fig)
