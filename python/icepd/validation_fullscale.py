"""Full-scale ice–structure interaction: an icebreaker sailing into level ice (seed 002 §5: load
stages, mean resistance and the vertical/horizontal load ratio against thickness) and a propeller
milling an ice block (seed 003 §5: loads and fragments against Poisson's ratio). Both run through
`icepd sweep` (icepd.sweep) into runs/validation/, so finished variants are reused."""
from __future__ import annotations

import copy
import json
import math
from pathlib import Path

import numpy as np

from .case import from_dict, load
from .history import read
from .sweep import Parameter, Quantity, folder_name, sweep, variants
from .validate import Check, register
from .validation_structures import EXAMPLES

SEED002_RATIO = {1.0: 0.7224, 1.5: 0.9926, 2.0: 1.0996}  # seed 002 Table 4, vertical / horizontal
WINDOW = (5.0, 30.0)  # s, seed 002's averaging window


def thickness_parameters(hs):
    """Sheet thickness h with two particle layers (Δx = h/2) and the waterline at 9/10 of h."""
    return [Parameter("bodies.sheet.spacing", [h / 2 for h in hs]),
            Parameter("bodies.sheet.shape.box.min[2]", [round(-0.9 * h, 9) for h in hs]),
            Parameter("bodies.sheet.shape.box.max[2]", [round(0.1 * h, 9) for h in hs])]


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


@register("icebreaker", "Icebreaker sailing into level ice: load stages, resistance and vertical/horizontal "
                        "ratio against thickness (seed 002)")
def icebreaker(quick=False, threads=0):
    case = _icebreaker_case(quick)
    hs = (1.0, 2.0) if quick else (1.5, 2.0, 3.0, 1.0)  # h = 1 last: the unchanged example, longest
    params = thickness_parameters(hs)
    out = Path("runs/validation") / ("icebreaker_quick" if quick else "icebreaker_thickness")
    window = (1.0, case.end) if quick else WINDOW
    rows = sweep(case, params, out, None, window, zipped=True, threads=threads, progress=True)
    hull = case.structures["hull"]
    # the bow region (l_b = B/tan(entrance), geometry.hull) is in the ice once the ship has sailed that far
    spec = case.raw["structures"]["hull"]["shape"]["hull"]
    lb = min(spec["beam"] / math.tan(math.radians(spec.get("entrance_angle", 30.0))), 0.45 * spec["length"])
    shoulder = (lb + 1.0) / hull.velocity[0]
    res = {}
    for h, combo in zip(hs, variants(params, True)):
        folder = out / folder_name(params, combo)
        hh = read(folder / "history.csv")
        t = hh["time"]
        w = (t >= window[0]) & (t <= window[1])
        fx, fz = hh["hull.mean_fx"], hh["hull.mean_fz"]  # means over each row's interval (no aliasing)
        s = json.loads((folder / "summary.json").read_text())
        res[h] = {"mean_resistance": float(-fx[w].mean()), "mean_vertical": float(fz[w].mean()),
                  "ratio": float(fz[w].mean() / -fx[w].mean()), "peak_resistance": float((-fx).max()),
                  "stages": stages(t, fx, shoulder), "folder": str(folder), "wall_seconds": s["wall_seconds"],
                  "particles": s["particles"], "steps": s["steps"], "dt": s["dt"],
                  "broken": float(hh["broken_bond_fraction"][-1])}
    order = sorted(res)
    means = [res[h]["mean_resistance"] for h in order]
    checks = [Check("largest mean-resistance ratio thinner / thicker ice (rises with h ⇔ < 1)",
                    max(means[k] / means[k + 1] for k in range(len(means) - 1)), 1.0, 0.0,
                    "seed 002 §5.1: ice resistance increases with thickness", bound="at most")]
    for h in order:
        if h in SEED002_RATIO:
            checks.append(Check(f"mean vertical / horizontal ice load, h = {h:g} m", res[h]["ratio"],
                                SEED002_RATIO[h], 0.30, "seed 002 Table 4 (its PD, Δx = 0.5 m); 30% set here"))
    if not quick:
        st = res[1.0]["stages"]
        checks.append(Check("mean resistance while the bow breaks ice / first peak (bow impact), h = 1 m",
                            st["bow_mean"] / st["first_peak"], 1.0, 0.0,
                            "seed 002 Fig. 8: stage 1 is a load peak at the bow's impact", bound="at most"))
    lines = []
    for h in order:
        r, s = res[h], res[h]["stages"]
        lines.append(f"h = {h:g} m (Δx = {h / 2:g} m, {r['particles']:,} particles, {r['steps']:,} steps of "
                     f"{r['dt']:.3e} s, {r['wall_seconds'] / 60:.0f} min): mean resistance "
                     f"{r['mean_resistance'] / 1e6:.3f} MN, mean vertical {r['mean_vertical'] / 1e6:.3f} MN, "
                     f"ratio {r['ratio']:.3f}"
                     + (f" (seed {SEED002_RATIO[h]:g})" if h in SEED002_RATIO else "")
                     + f"; first peak {s['first_peak'] / 1e6:.3f} MN at {s['first_peak_time']:.2f} s"
                     + (f", bow stage mean {s['bow_mean'] / 1e6:.3f} MN (spread {100 * s['bow_cv']:.0f}%)"
                        if "bow_mean" in s else "")
                     + (f", after {shoulder:.0f} s (shoulders in the ice) {s['shoulder_mean'] / 1e6:.3f} MN"
                        if "shoulder_mean" in s else "")
                     + f"; {100 * r['broken']:.1f}% of bonds broken.")
    m = case.materials["ice"]
    setup = (f"`icepd sweep examples/icebreaker.toml --zip --set bodies.sheet.spacing=... --set "
             f"bodies.sheet.shape.box.min[2]=... --set bodies.sheet.shape.box.max[2]=... --window "
             f"{window[0]:g},{window[1]:g}` (run folders in {out}): the generated Arktika-like hull "
             f"(173.3 x 34 m, draught 11 m, stem 22°, entrance 30°, flare 45°; docs/geometry.md) at "
             f"{hull.velocity[0]:g} m/s into a "
             + ("30 x 60 m" if quick else "200 x 130 m")
             + f" sheet (E = {m.youngs_modulus / 1e9:g} GPa, ρ = {m.density:g}, G0 = {m.fracture_energy:g} J/m²) "
             f"with its far and side edges fixed, friction 0.1, for {case.end:g} s. Each thickness has two "
             f"particle layers (Δx = h/2), so the seed's Δx = 0.5 m holds for h = 1 m only; "
             f"statistics over {window[0]:g}–{window[1]:g} s. Water is ignored, as in the seed.")
    notes = " ".join(lines)
    fig = "figures/icebreaker" + ("_quick" if quick else "") + ".png"
    _icebreaker_figure(res, order, shoulder, window, "docs/" + fig, case)
    return setup, checks, notes, {"figure": fig, "results": {str(h): res[h] for h in order}}


def _icebreaker_figure(res, order, shoulder, window, path, case):
    import matplotlib.pyplot as plt

    from .atomic import atomic_path

    fig, ax = plt.subplots(1, 3, figsize=(16, 4.5))
    for k, h in enumerate(order):
        hh = read(Path(res[h]["folder"]) / "history.csv")
        t = hh["time"]
        ax[0].plot(t, -hh["hull.mean_fx"] / 1e6, lw=0.7, color=f"C{k}", label=f"h = {h:g} m")
        ax[1].plot(t, hh["hull.mean_fz"] / 1e6, lw=0.7, color=f"C{k}", label=f"h = {h:g} m")
    for a in ax[:2]:
        a.axvline(shoulder, color="0.5", ls=":")
        a.axvspan(*window, color="0.93", zorder=-1)
        a.set_xlabel("time (s)")
        a.legend(fontsize=7)
        a.grid(alpha=0.3)
    ax[0].set_ylabel("ice resistance −F_x, mean per history row (MN)")
    ax[1].set_ylabel("vertical ice load F_z, mean per history row (MN)")
    ax[0].set_title("shaded: averaging window; dotted: shoulders reach the ice", fontsize=9)
    hs = np.array(order)
    ax[2].plot(hs, [res[h]["ratio"] for h in order], "o-", label="icepd")
    sh = sorted(SEED002_RATIO)
    ax[2].plot(sh, [SEED002_RATIO[h] for h in sh], "s--", label="seed 002 Table 4")
    ax2 = ax[2].twinx()
    ax2.plot(hs, [res[h]["mean_resistance"] / 1e6 for h in order], "^:", color="C3", label="mean resistance")
    ax2.set_ylabel("mean resistance (MN)", color="C3")
    ax[2].set_xlabel("ice thickness h (m)")
    ax[2].set_ylabel("mean F_z / mean (−F_x)")
    ax[2].legend(fontsize=7, loc="upper left")
    ax[2].grid(alpha=0.3)
    fig.suptitle(case.title, fontsize=10)
    fig.tight_layout()
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=90, format="png")
    plt.close(fig)


NU = [("pmb", 0.25), ("lps", 0.33), ("lps", 0.4)]
PROP_Q = ("fx", "fy", "fz", "mx", "my", "mz")


def _propeller_case(quick):
    case = load(EXAMPLES / "propeller_milling.toml")
    if not quick:
        return case
    raw = copy.deepcopy(case.raw)
    raw["bodies"]["block"]["spacing"] = 0.1
    raw["boundaries"][0]["region"]["box"]["min"][0] = 2.3
    raw["time"]["end"] = 0.3
    return from_dict(raw, case.path)


@register("propeller_milling", "Ice-class propeller milling an ice block: loads and fragments against "
                               "Poisson's ratio (seed 003)")
def propeller_milling(quick=False, threads=0):
    case = _propeller_case(quick)
    params = [Parameter("materials.ice.model", [m for m, _ in NU]),
              Parameter("materials.ice.poissons_ratio", [nu for _, nu in NU])]
    out = Path("runs/validation") / ("propeller_nu_quick" if quick else "propeller_nu")
    qs = [Quantity(f"propeller.{c}", "peak") for c in ("fx", "mx")] + [
        Quantity(f"propeller.mean_{c}", "mean") for c in ("fx", "mx")]
    rows = sweep(case, params, out, qs, None, zipped=True, threads=threads, progress=True)
    res = {}
    contact_from = None
    for (model, nu), row in zip(NU, rows):
        folder = out / row["folder"]
        h = read(folder / "history.csv")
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
    # the ν effect within one model (LPS 0.33 → 0.4); the seed's own comparison also sets PMB at 0.25 beside them
    lo, hi = res[0.33], res[0.4]
    for r in res.values():
        if "broken_off_mass_share" not in r["fragments"]:
            raise RuntimeError(f"{r['folder']}: no fragment statistics in summary.json (output.fragments off?)")
    checks = [
        Check("mean resultant ice force on the propeller, ν = 0.4 / ν = 0.33 (both LPS)",
              hi["resultant_mean"] / lo["resultant_mean"], 1.0, 0.0, "seed 003 §5: higher ν, slightly lower loads",
              bound="at most"),
        Check("broken-off mass share, ν = 0.33 / ν = 0.4, both LPS (more crushed ice at higher ν ⇔ < 1)",
              lo["fragments"]["broken_off_mass_share"] / hi["fragments"]["broken_off_mass_share"], 1.0, 0.0,
              "seed 003 §5, Fig. 14: higher ν, finer, more dispersed pieces", bound="at most"),
        Check("mean resultant ice force, ν = 0.4 (LPS) / ν = 0.25 (PMB), the seed's own pairing",
              hi["resultant_mean"] / res[0.25]["resultant_mean"], 1.0, 0.0,
              "seed 003 §5: BB-PD at 0.25 gives slightly higher loads than SB-PD at 0.4", bound="at most"),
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
             f"{contact_from:.3f} s, moments about the propeller centre. The seed's block width, thickness and "
             f"fracture parameters are lost from its text; these are icepd's choices (the example says why "
             f"s0 = 5e-4 rather than the impact case's G0). With s0 given directly the three materials have the "
             f"same strength but not the same fracture energy (PMB's and LPS's G0(s0) differ).")
    fig = "figures/propeller_milling" + ("_quick" if quick else "") + ".png"
    _propeller_figure(res, "docs/" + fig, case)
    return setup, checks, " ".join(lines), {"figure": fig, "results": {str(k): v for k, v in res.items()}}


def _propeller_figure(res, path, case):
    import matplotlib.pyplot as plt

    from .atomic import atomic_path
    from .validation_plate import _frame

    fig = plt.figure(figsize=(16, 8))
    for k, q in enumerate(PROP_Q):
        a = fig.add_subplot(3, 4, (k // 2) * 4 + k % 2 + 1)
        for j, nu in enumerate(sorted(res)):
            h = read(Path(res[nu]["folder"]) / "history.csv")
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
        a.scatter(x[keep, 0], x[keep, 1], c=dmg[keep], s=1, cmap="inferno", vmin=0, vmax=1)
        a.set_aspect("equal")
        a.set_title(f"ν = {nu:g}, t = {tf:.2f} s: damage, side view", fontsize=8)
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
        b.tick_params(labelsize=7)
        b.grid(alpha=0.3)
    fig.suptitle(case.title, fontsize=10)
    fig.tight_layout()
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=80, format="png")
    plt.close(fig)
