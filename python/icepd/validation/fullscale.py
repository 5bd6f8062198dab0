"""Full-scale ice–structure interaction: an icebreaker sailing into level ice (the icebreaker study §5: load
stages, mean resistance and the vertical/horizontal load ratio against thickness) and a propeller
milling an ice block (the Poisson's-ratio study §5: loads and fragments against Poisson's ratio). Both run through
`icepd sweep` (icepd.sweep) into runs/validation/, so finished variants are reused."""
from __future__ import annotations

import copy
import json
import math
from pathlib import Path

import numpy as np

from ..case import from_dict, load
from ..outputs.history import read
from ..sweep import Parameter, Quantity, folder_name, sweep, variants
from ..validate import Check, figure, register, runs_dir
from .structures import EXAMPLES

SEED002_RATIO = {1.0: 0.7224, 1.5: 0.9926, 2.0: 1.0996}  # the icebreaker study Table 4, vertical / horizontal
WINDOW = (5.0, 30.0)  # s, the icebreaker study's averaging window
SWEEP_END = 15.0  # s: the thicker sheets are sailed this far (statistics over 5–15 s for all thicknesses)


def thickness_parameters(hs, end=None):
    """Sheet thickness h with two particle layers (Δx = h/2) and the waterline at 9/10 of h."""
    ps = [Parameter("bodies.sheet.spacing", [h / 2 for h in hs]),
          Parameter("bodies.sheet.shape.box.min[2]", [round(-0.9 * h, 9) for h in hs]),
          Parameter("bodies.sheet.shape.box.max[2]", [round(0.1 * h, 9) for h in hs])]
    return ps + ([Parameter("time.end", [end] * len(hs))] if end else [])


def _icebreaker_case(quick):
    case = load(EXAMPLES / "icebreaker.toml")
    if not quick:
        return case
    raw = copy.deepcopy(case.raw)  # a 30 m x 60 m sheet for 5 s: the bow's first impact only
    box = raw["bodies"]["sheet"]["shape"]["box"]
    box["min"][1], box["max"][0], box["max"][1] = -30.0, 30.0, 30.0
    for b in raw["boundaries"]:
        r = b["region"]["box"]
        if b["name"] == "far_edge":
            r["min"][0] = 28.5
        elif b["name"] == "port_edge":
            r["min"][1] = 28.5
        else:
            r["max"][1] = -28.5
    raw["time"]["end"] = 5.0
    raw["output"].update(frame_every=2.5, checkpoint_every=1.0)
    return from_dict(raw, case.path)


def stem_ratio(stem_deg, mu):
    """Vertical / horizontal force of ice sliding up a plane raked `stem_deg` from the horizontal with
    Coulomb friction `mu` (normal force N: F_z = N (cos φ − μ sin φ), F_x = N (sin φ + μ cos φ))."""
    p = math.radians(stem_deg)
    return (math.cos(p) - mu * math.sin(p)) / (math.sin(p) + mu * math.cos(p))


def stem_angle_for(ratio, mu):
    """The rake whose `stem_ratio` is `ratio`: tan φ = (1 − μ r)/(r + μ)."""
    return math.degrees(math.atan((1 - mu * ratio) / (ratio + mu)))


def stages(t, fx, shoulder_time):
    """Resistance R = −fx: the first peak (bow impact), mean and spread while only the bow breaks ice,
    and mean once the shoulders are in the ice."""
    r = -fx
    first = t <= min(3.0, shoulder_time)
    bow = (t >= 3.0) & (t < shoulder_time)
    hull = t >= shoulder_time
    out = {"first_peak": float(r[first].max()), "first_peak_time": float(t[first][np.argmax(r[first])])}
    if bow.any():
        out.update(bow_mean=float(r[bow].mean()), bow_cv=float(r[bow].std() / max(abs(r[bow].mean()), 1e-30)))
    if hull.any():
        out["shoulder_mean"] = float(r[hull].mean())
    return out


FLOATING = "icebreaker_floating"  # in runs_dir(): h = 2 m on water, run by hand beside the sweep


def _floating_note(res, window):
    """What water changes, where a floating h = 2 m run was kept beside the dry one."""
    runs = sorted((runs_dir() / FLOATING).glob("*/history.csv"))
    if not runs or 2.0 not in res:
        return ""
    h = read(runs[0])
    t = h["time"]
    w = (t >= window[0]) & (t <= window[1])
    r, z = -h["hull.mean_fx"][w].mean(), h["hull.mean_fz"][w].mean()
    dry = res[2.0]
    return (f" The same h = 2 m case floating on water (`floating = true`: weight and buoyancy, {runs[0].parent}): "
            f"mean resistance {r / 1e3:.1f} kN against {dry['mean_resistance'] / 1e3:.1f} kN dry, vertical "
            f"{z / 1e3:.1f} against {dry['mean_vertical'] / 1e3:.1f} kN, ratio {z / r:.3f} against {dry['ratio']:.3f} "
            f"({window[0]:g}–{window[1]:g} s). Dry, the broken ice is pushed down freely (at 20 s in the h = 1 m run "
            f"a tenth of the particles near the bow are more than 16 m below their place).")


@register("icebreaker", "Icebreaker sailing into level ice: load stages, resistance and vertical/horizontal "
                        "ratio against thickness (the icebreaker study)")
def icebreaker(quick=False, threads=0):
    from ..run.driver import ensure_run

    case = _icebreaker_case(quick)
    # h = 1 m is the example as it is, for its whole 30 s; the thicker sheets go SWEEP_END s (time)
    hs = (2.0,) if quick else (1.5, 2.0, 3.0)
    end = None if quick else SWEEP_END
    params = thickness_parameters(hs, end)
    out = runs_dir() / ("icebreaker_quick" if quick else "icebreaker_thickness")
    window = (1.0, case.end) if quick else (WINDOW[0], SWEEP_END)
    sweep(case, params, out, None, window, zipped=True, threads=threads, progress=True)
    base = out.parent / ("icebreaker_quick_h1" if quick else "icebreaker_h1")
    ensure_run(case, base, threads)
    folders = {1.0: base} | {h: out / folder_name(params, c) for h, c in zip(hs, variants(params, True))}
    hull = case.structures["hull"]
    # the bow region (l_b = B/tan(entrance), geometry.hull) is in the ice once the ship has sailed that far
    spec = case.raw["structures"]["hull"]["shape"]["hull"]
    lb = min(spec["beam"] / math.tan(math.radians(spec.get("entrance_angle", 30.0))), 0.45 * spec["length"])
    shoulder = (lb + 1.0) / hull.velocity[0]
    res, hists = {}, {}
    for h, folder in folders.items():
        hh = hists[h] = read(folder / "history.csv")
        t = hh["time"]
        w = (t >= window[0]) & (t <= window[1])
        fx, fz = hh["hull.mean_fx"], hh["hull.mean_fz"]  # means over each row's interval (no aliasing)
        s = json.loads((folder / "summary.json").read_text())
        if h == 1.0 and not quick:  # the study's own window, over the whole run
            full = (t >= WINDOW[0]) & (t <= WINDOW[1])
            whole = {"mean_resistance_5_30": float(-fx[full].mean()), "mean_vertical_5_30": float(fz[full].mean()),
                     "ratio_5_30": float(fz[full].mean() / -fx[full].mean())}
        res[h] = {"mean_resistance": float(-fx[w].mean()), "mean_vertical": float(fz[w].mean()),
                  "ratio": float(fz[w].mean() / -fx[w].mean()), "peak_resistance": float((-fx).max()),
                  "stages": stages(t, fx, shoulder), "folder": str(folder), "wall_seconds": s["wall_seconds"],
                  "particles": s["particles"], "steps": s["steps"], "dt": s["dt"],
                  "broken": float(hh["broken_bond_fraction"][-1])}
    if not quick:
        res[1.0].update(whole)
    order = sorted(res)
    means = [res[h]["mean_resistance"] for h in order]
    checks = [Check("largest mean-resistance ratio thinner / thicker ice (rises with h ⇔ < 1)",
                    max(means[k] / means[k + 1] for k in range(len(means) - 1)), 1.0, 0.0,
                    "the icebreaker study §5.1: ice resistance increases with thickness", bound="at most")]
    for h in order:
        if h in SEED002_RATIO:
            seed_window = h == 1.0 and not quick
            ratio = res[h]["ratio_5_30"] if seed_window else res[h]["ratio"]
            span = "5–30 s" if seed_window else f"{window[0]:g}–{window[1]:g} s"
            checks.append(Check(f"mean vertical / horizontal ice load, h = {h:g} m ({span})", ratio,
                                SEED002_RATIO[h], 0.30, "the icebreaker study Table 4 (its PD, Δx = 0.5 m, 5–30 s); 30% set here"))
    if not quick:
        st = res[1.0]["stages"]
        checks.append(Check("mean resistance while the bow breaks ice / first peak (bow impact), h = 1 m",
                            st["bow_mean"] / st["first_peak"], 1.0, 0.0,
                            "the icebreaker study Fig. 8: stage 1 is a load peak at the bow's impact", bound="at most"))
    lines = []
    for h in order:
        r, s = res[h], res[h]["stages"]
        lines.append(f"h = {h:g} m (Δx = {h / 2:g} m, {r['particles']:,} particles, {r['steps']:,} steps of "
                     f"{r['dt']:.3e} s, {r['wall_seconds'] / 60:.0f} min): mean resistance "
                     f"{r['mean_resistance'] / 1e3:.1f} kN, mean vertical {r['mean_vertical'] / 1e3:.1f} kN, "
                     f"ratio {r['ratio']:.3f}"
                     + (f" (the study: {SEED002_RATIO[h]:g})" if h in SEED002_RATIO else "")
                     + f"; first peak {s['first_peak'] / 1e3:.1f} kN at {s['first_peak_time']:.2f} s"
                     + (f", bow stage mean {s['bow_mean'] / 1e3:.1f} kN (spread {100 * s['bow_cv']:.0f}%)"
                        if "bow_mean" in s else "")
                     + (f", after {shoulder:.0f} s (shoulders in the ice) {s['shoulder_mean'] / 1e3:.1f} kN"
                        if "shoulder_mean" in s else "")
                     + f"; {100 * r['broken']:.1f}% of bonds broken"
                     + (f"; over the study's 5–30 s window: resistance {r['mean_resistance_5_30'] / 1e3:.1f} kN, "
                        f"vertical {r['mean_vertical_5_30'] / 1e3:.1f} kN, ratio {r['ratio_5_30']:.3f}"
                        if "ratio_5_30" in r else "") + ".")
    m = case.materials["ice"]
    setup = (f"`icepd run examples/icebreaker.toml` (h = 1 m, {case.end:g} s, run folder {base}) and `icepd sweep "
             f"examples/icebreaker.toml --zip --set bodies.sheet.spacing={','.join(f'{h / 2:g}' for h in hs)} --set "
             f"bodies.sheet.shape.box.min[2]=... --set bodies.sheet.shape.box.max[2]=..."
             + (f" --set time.end={end:g},..." if end else "") + f" --window {window[0]:g},{window[1]:g}` "
             f"(h = {', '.join(f'{h:g}' for h in hs)} m; run folders in {out}): the generated Arktika-like hull "
             f"(173.3 x 34 m, draught 11 m, stem 22°, entrance 30°, flare 45°; docs/geometry.md) at "
             f"{hull.velocity[0]:g} m/s into a "
             + ("30 x 60 m" if quick else "200 x 130 m")
             + f" sheet (E = {m.youngs_modulus / 1e9:g} GPa, ρ = {m.density:g}, G0 = {m.fracture_energy:g} J/m²) "
             f"with its far and side edges fixed, friction 0.1. Each thickness has two particle layers (Δx = h/2), "
             f"so the study's Δx = 0.5 m holds for h = 1 m only; the thicker sheets are sailed "
             f"{end or case.end:g} s (the study: 30 s; time on this machine) and all thicknesses are compared over "
             f"{window[0]:g}–{window[1]:g} s; h = 1 m also over the study's 5–30 s. Water is ignored, as in the study.")
    mu, stem = hull.friction, spec.get("stem_angle", 25.0)
    notes = " ".join(lines) + (
        f" Why the ratio differs from the study's: ice sliding up a plane raked φ from the horizontal with "
        f"friction μ pushes it with F_z/F_x = (cos φ − μ sin φ)/(sin φ + μ cos φ), {stem_ratio(stem, mu):.2f} for "
        f"this hull's {stem:g}° stem and μ = {mu:g}; the study's {SEED002_RATIO[1.0]:g} at h = 1 m corresponds to a "
        f"plane raked {stem_angle_for(SEED002_RATIO[1.0], mu):.0f}° (or more friction). The icebreaker study publishes neither its "
        f"hull's bow angles nor its friction, so the ratio measures the two hulls' bow shapes as much as the ice."
        + ("" if quick else _floating_note(res, window)))
    fig = "figures/icebreaker" + ("_quick" if quick else "") + ".png"
    _icebreaker_figure(res, hists, order, shoulder, window, figure(fig), case)
    return setup, checks, notes, {"figure": fig, "results": {str(h): res[h] for h in order}}


def _icebreaker_figure(res, hists, order, shoulder, window, path, case):
    import matplotlib.pyplot as plt

    from ..outputs.plots import _save

    fig, ax = plt.subplots(1, 3, figsize=(16, 4.5))
    for k, h in enumerate(order):
        hh = hists[h]
        t = hh["time"]
        ax[0].plot(t, -hh["hull.mean_fx"] / 1e3, lw=0.7, color=f"C{k}", label=f"h = {h:g} m")
        ax[1].plot(t, hh["hull.mean_fz"] / 1e3, lw=0.7, color=f"C{k}", label=f"h = {h:g} m")
    for a in ax[:2]:
        a.axvline(shoulder, color="0.5", ls=":")
        a.axvspan(*window, color="0.93", zorder=-1)
        a.set_xlabel("time (s)")
        a.legend(fontsize=7)
        a.grid(alpha=0.3)
    ax[0].set_ylabel("ice resistance −F_x, mean per history row (kN)")
    ax[1].set_ylabel("vertical ice load F_z, mean per history row (kN)")
    ax[0].set_title("shaded: averaging window; dotted: shoulders reach the ice", fontsize=9)
    hs = np.array(order)
    ax[2].plot(hs, [res[h]["ratio"] for h in order], "o-", label="icepd")
    sh = sorted(SEED002_RATIO)
    ax[2].plot(sh, [SEED002_RATIO[h] for h in sh], "s--", label="the icebreaker study Table 4")
    ax2 = ax[2].twinx()
    ax2.plot(hs, [res[h]["mean_resistance"] / 1e3 for h in order], "^:", color="C3", label="mean resistance")
    ax2.set_ylabel("mean resistance (kN)", color="C3")
    ax[2].set_xlabel("ice thickness h (m)")
    ax[2].set_ylabel("mean F_z / mean (−F_x)")
    ax[2].legend(fontsize=7, loc="upper left")
    ax[2].grid(alpha=0.3)
    fig.suptitle(case.title, fontsize=10)
    fig.tight_layout()
    _save(fig, path, dpi=90)


NU = [("pmb", 0.25), ("lps", 0.33), ("lps", 0.4)]
PROP_Q = ("fx", "fy", "fz", "mx", "my", "mz")


def _propeller_case(quick, crushing=False):
    case = load(EXAMPLES / "propeller_milling.toml")
    if not quick and not crushing:
        return case
    raw = copy.deepcopy(case.raw)
    if quick:
        raw["bodies"]["block"]["spacing"] = 0.1
        raw["boundaries"][0]["region"]["box"]["min"][0] = 2.3
        raw["time"]["end"] = 0.3
    if crushing:  # the crushing of impact_crushing (docs/theory.md §14, §15)
        from .crushing import CRUSHING, GRANULAR

        raw["materials"]["ice"].update(CRUSHING)
        raw["title"] = raw.get("title", "") + ", with crushing ice"
        raw.setdefault("contact", {}).update(GRANULAR)
    return from_dict(raw, case.path)


@register("propeller_milling", "Ice-class propeller milling an ice block: loads and fragments against "
                               "Poisson's ratio (the Poisson's-ratio study)")
def propeller_milling(quick=False, threads=0):
    return _propeller_milling(quick, threads, crushing=False)


@register("propeller_milling_crushing", "Ice-class propeller milling an ice block with crushing ice: loads and "
                                        "fragments against Poisson's ratio, beside propeller_milling (issue 26)")
def propeller_milling_crushing(quick=False, threads=0):
    return _propeller_milling(quick, threads, crushing=True)


def _propeller_milling(quick, threads, crushing):
    case = _propeller_case(quick, crushing)
    params = [Parameter("materials.ice.model", [m for m, _ in NU]),
              Parameter("materials.ice.poissons_ratio", [nu for _, nu in NU])]
    out = runs_dir() / ("propeller_nu" + ("_crushing" if crushing else "") + ("_quick" if quick else ""))
    qs = [Quantity(f"propeller.{c}", "peak") for c in ("fx", "mx")] + [
        Quantity(f"propeller.mean_{c}", "mean") for c in ("fx", "mx")]
    rows = sweep(case, params, out, qs, None, zipped=True, threads=threads, progress=True)
    res, hists = {}, {}
    contact_from = None
    for (model, nu), row in zip(NU, rows):
        folder = out / row["folder"]
        h = hists[nu] = read(folder / "history.csv")
        s = json.loads((folder / "summary.json").read_text())
        t = h["time"]
        if contact_from is None:
            f = np.sqrt(h["propeller.mean_fx"] ** 2 + h["propeller.mean_fy"] ** 2 + h["propeller.mean_fz"] ** 2)
            contact_from = float(t[np.flatnonzero(f > 0)[0]]) if (f > 0).any() else 0.0
        w = t >= contact_from
        # peaks of the sampled loads, means from the impulses (mean_* columns: exact time averages)
        r = {q: {"peak": float(np.abs(h[f"propeller.{q}"][w]).max()),
                 "mean": float(h[f"propeller.mean_{q}"][w].mean())} for q in PROP_Q}
        fr = (s.get("fragments") or {}).get("block", {})
        res[nu] = {"model": model, "loads": r, "fragments": fr, "folder": str(folder), "wall_seconds": s["wall_seconds"],
                   "particles": s["particles"], "bonds": s["bonds"], "steps": s["steps"],
                   "bond_updates_per_second": s["bond_updates_per_second"],
                   "resultant_mean": float(np.sqrt(h["propeller.mean_fx"] ** 2 + h["propeller.mean_fy"] ** 2
                                                   + h["propeller.mean_fz"] ** 2)[w].mean())}
    # the ν effect within one model (LPS 0.33 → 0.4); the study's own comparison also sets PMB at 0.25 beside them
    lo, hi = res[0.33], res[0.4]
    for r in res.values():
        if "broken_off_mass_share" not in r["fragments"]:
            raise RuntimeError(f"{r['folder']}: no fragment statistics in summary.json (output.fragments off?)")
    checks = [
        Check("mean resultant ice force on the propeller, ν = 0.4 / ν = 0.33 (both LPS)",
              hi["resultant_mean"] / lo["resultant_mean"], 1.0, 0.0, "the Poisson's-ratio study §5: higher ν, slightly lower loads",
              bound="at most"),
        Check("broken-off mass share, ν = 0.33 / ν = 0.4, both LPS (more crushed ice at higher ν ⇔ < 1)",
              lo["fragments"]["broken_off_mass_share"] / hi["fragments"]["broken_off_mass_share"], 1.0, 0.0,
              "the Poisson's-ratio study §5, Fig. 14: higher ν, finer, more dispersed pieces", bound="at most"),
        Check("mean resultant ice force, ν = 0.4 (LPS) / ν = 0.25 (PMB), the study's own pairing",
              hi["resultant_mean"] / res[0.25]["resultant_mean"], 1.0, 0.0,
              "the Poisson's-ratio study §5: BB-PD at 0.25 gives slightly higher loads than SB-PD at 0.4", bound="at most"),
    ]
    lines = []
    for nu in sorted(res):
        r = res[nu]
        L, F = r["loads"], r["fragments"]
        lines.append(
            f"ν = {nu:g} ({r['model']}, {r['wall_seconds'] / 60:.1f} min): peak |Fx| {L['fx']['peak'] / 1e3:.1f} kN "
            f"(mean {L['fx']['mean'] / 1e3:.1f}), |Fy| {L['fy']['peak'] / 1e3:.1f} ({L['fy']['mean'] / 1e3:.1f}), "
            f"|Fz| {L['fz']['peak'] / 1e3:.1f} ({L['fz']['mean'] / 1e3:.1f}) kN; |Mx| {L['mx']['peak'] / 1e3:.1f} "
            f"(mean {L['mx']['mean'] / 1e3:.1f}), |My| {L['my']['peak'] / 1e3:.1f}, |Mz| {L['mz']['peak'] / 1e3:.1f} kN·m; "
            f"mean resultant {r['resultant_mean'] / 1e3:.1f} kN; {F.get('pieces', 0):,} pieces "
            f"({F.get('pieces_2_or_more_particles', 0):,} of 2+ particles), {100 * F.get('broken_off_mass_share', 0):.1f}% "
            f"of the block's mass broken off, mass-median piece {1e3 * (F.get('median_diameter_broken_off') or 0):.0f} mm.")
    sp = case.bodies["block"].spacing
    setup = (f"`icepd sweep examples/propeller_milling.toml --zip --set 'materials.ice.model=\"pmb\",\"lps\",\"lps\"' "
             f"--set materials.ice.poissons_ratio=0.25,0.33,0.4` (run folders in {out}): the generated 4-blade "
             f"propeller (D = 4.12 m, hub 1.24 m, P/D = 0.76, EAR 0.6, skew 10°; docs/geometry.md) at 3 rev/s, "
             f"friction 0.8, milling a 2.06 x 1.2 x 1.0 m block fed at 1.8 m/s (E = 1.8 GPa, ρ = 900, s0 = 5e-4 given directly, "
             f"Δx = {sp:g} m, {res[0.25]['particles']:,} particles) for {case.end:g} s; loads from first contact at "
             f"{contact_from:.3f} s, moments about the propeller centre. The study's block width, thickness and "
             f"fracture parameters are lost from its text; these are icepd's choices (the example says why "
             f"s0 = 5e-4 rather than the impact case's G0). With s0 given directly the three materials have the "
             f"same strength but not the same fracture energy (PMB's and LPS's G0(s0) differ).")
    if crushing:
        setup += (" With crushing (as impact_crushing): compressive_strength 8.9 MPa at 1/s rising as ε̇^0.15 "
                  "(Jones 1997), fragments with restitution 0.5 and friction 0.3 (docs/theory.md §14, §15); "
                  "compare with propeller_milling, the same runs without it.")
    fig = "figures/propeller_milling" + ("_crushing" if crushing else "") + ("_quick" if quick else "") + ".png"
    _propeller_figure(res, hists, figure(fig), case)
    return setup, checks, " ".join(lines), {"figure": fig, "results": {str(k): v for k, v in res.items()}}


def _propeller_figure(res, hists, path, case):
    import matplotlib.pyplot as plt

    from ..outputs.plots import _save
    from .plate import _frame

    fig = plt.figure(figsize=(16, 8))
    for k, q in enumerate(PROP_Q):
        a = fig.add_subplot(3, 4, (k // 2) * 4 + k % 2 + 1)
        for j, nu in enumerate(sorted(res)):
            h = hists[nu]
            scale = 1e3
            a.plot(h["time"], h[f"propeller.{q}"] / scale, lw=0.6, color=f"C{j}", label=f"ν = {nu:g}")
        a.set_ylabel(f"{q.upper()} ({'kN' if q[0] == 'f' else 'kN·m'})", fontsize=8)
        a.tick_params(labelsize=7)
        a.grid(alpha=0.3)
        if k == 0:
            a.legend(fontsize=7)
        if k >= 4:
            a.set_xlabel("time (s)", fontsize=8)
    for j, nu in enumerate(sorted(res)):
        a = fig.add_subplot(3, 4, 4 * j + 3)
        tf, x0, body, u, dmg = _frame(res[nu]["folder"], 1e9)
        x = x0 + u
        keep = np.abs(x[:, 2]) < 0.6
        a.scatter(x[keep, 0], x[keep, 1], c=dmg[keep], s=2, cmap="inferno", vmin=0, vmax=1)
        a.axhline(2.06, color="0.5", ls="--", lw=0.6)  # blade tip radius
        hi = x0.max(axis=0)
        a.set_xlim(-1.0, hi[0] + 0.5)
        a.set_ylim(0.0, hi[1] + 0.5)
        a.set_aspect("equal")
        a.set_title(f"ν = {nu:g}, t = {tf:.2f} s: damage, side view |z| < 0.6 m (x, y; dashed: blade tips)",
                    fontsize=7)
        a.tick_params(labelsize=7)
        b = fig.add_subplot(3, 4, 4 * j + 4)
        fr = Path(res[nu]["folder"]) / "fragments.csv"
        if fr.exists():
            rows = np.genfromtxt(fr, delimiter=",", names=True, dtype=None, encoding=None)
            d, m = np.atleast_1d(rows["equivalent_diameter"])[1:], np.atleast_1d(rows["mass"])[1:]
            if len(d):
                o = np.argsort(d)
                b.step(d[o], np.cumsum(m[o]) / m.sum(), where="post")
                b.set_xscale("log")
        b.set_title(f"ν = {nu:g}: broken-off pieces, cumulative mass", fontsize=8)
        b.set_xlabel("equivalent diameter (m)", fontsize=8)
        b.tick_params(which="both", labelsize=7)  # a log axis within one decade labels its minor ticks
        b.grid(alpha=0.3)
    fig.suptitle(case.title, fontsize=10)
    fig.tight_layout()
    _save(fig, path, dpi=80)
