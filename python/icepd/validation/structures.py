"""Validation cases with rigid structures and contact (the icebreaker and Poisson's-ratio studies): the ice cylinder impact
on a rigid plate, its contact-stiffness sensitivity, and three-point bending of an ice beam."""
from __future__ import annotations

import copy
from pathlib import Path

import numpy as np

from ..case.toml import tomllib
from ..case import from_dict
from ..model import build
from ..validate import Check, figure, register, runs_dir

def _examples() -> Path:
    """The bundled examples: beside the source tree (editable install) or in the working directory
    (the repository root, where `icepd validate` is run to write docs/)."""
    for p in (Path(__file__).resolve().parents[3] / "examples", Path.cwd() / "examples"):
        if p.is_dir():
            return p
    return Path.cwd() / "examples"


EXAMPLES = _examples()
ICE_CYLINDER = {  # the Poisson's-ratio study Table 3; the bundled examples/ice_cylinder_impact.toml is the same case
    "time": {"end": 3.0e-4},
    "materials": {"ice": {"model": "pmb", "density": 900.0, "youngs_modulus": 1.8e9, "fracture_energy": 11.14}},
    "bodies": {"ice": {"material": "ice", "spacing": 7.2e-4, "horizon": 3.015, "velocity": [0.0, 0.0, -30.0],
                       "shape": {"cylinder": {"base": [0, 0, 0], "axis": [0, 0, 1], "radius": 0.009,
                                              "length": 0.042}}}},
    "structures": {"plate": {"shape": {"plane": {"point": [0, 0, 0], "normal": [0, 0, 1]}}}},
    "contact": {"short_range": True},
}
SMOOTH = 20e-6  # s: moving average standing in for a load cell's bandwidth (the Poisson's-ratio study's "filtering")


def trailing_mean(f, w):
    """Mean of the last `w` samples at each sample (a causal filter, as a load cell's would be)."""
    return np.convolve(f, np.ones(w) / w)[: len(f)]


def impact(v, nu=0.25, spacing=7.2e-4, end=3.0e-4, stiffness=None, threads=0, material=None, contact=None,
           dt_scale=None):
    """Run the ice cylinder at `v` m/s; returns a dict of the measured force history quantities.
    `material`, `contact`: keys added to the case's; `dt_scale`: the step as this share of the
    stable one (the case's safety)."""
    raw = copy.deepcopy(ICE_CYLINDER)
    raw["time"]["end"] = end
    raw["materials"]["ice"].update(material or {})
    raw["contact"].update(contact or {})
    if dt_scale is not None:
        raw["time"]["safety"] = dt_scale
    raw["bodies"]["ice"]["velocity"] = [0.0, 0.0, -v]
    raw["bodies"]["ice"]["spacing"] = spacing
    if nu != 0.25:
        raw["materials"]["ice"].update(model="lps", poissons_ratio=nu)
    if stiffness is not None:
        raw["structures"]["plate"]["contact_stiffness"] = stiffness
    m = build(from_dict(raw), threads)
    sim = m.sim
    mass = float((sim.volumes() * 900.0).sum())
    # f: the force at each sample; mean: its mean over the interval before it (the impulse the
    # steps gave the plate over the time: exact, whatever the force does between samples)
    t, f, mean = [0.0], [0.0], [0.0]
    p0 = sim.momentum()[2]
    every = max(1, round(1e-6 / m.dt))
    sim.take_impulses()
    while sim.step < m.steps:
        t0 = sim.time
        sim.advance(min(every, m.steps - sim.step))
        t.append(sim.time)
        f.append(-sim.structure_resultants()[0][2])
        mean.append(-sim.take_impulses()[0][2] / (sim.time - t0))
    t, f, mean = np.array(t), np.array(f), np.array(mean)
    p1 = sim.momentum()[2]
    g = trailing_mean(mean, max(1, round(SMOOTH / (t[1] - t[0]))))
    i, j = int(np.argmax(f)), int(np.argmax(g))
    from ..outputs.fragments import pieces, statistics

    return {"v": v, "nu": nu, "peak": float(f[i]), "t_peak": float(t[i]), "peak_smooth": float(g[j]),
            "t_peak_smooth": float(t[j]), "impulse": float(np.sum(mean[1:] * np.diff(t))), "dp": float(p1 - p0),
            "mv": mass * v, "t": t, "f": f, "mean": mean, "dt": m.dt, "particles": sim.particles,
            "stiffness": m.contact_stiffness["plate"][0], "damage": float(sim.damage().mean()),
            "fragments": statistics(pieces(m))["ice"]}


def _plot_impact(runs, path, title):
    from ..outputs.plots import _save, plt
    speeds = sorted({r["v"] for r in runs})
    fig, axes = plt.subplots(1, len(speeds), figsize=(4 * len(speeds), 3.6), sharey=False, squeeze=False)
    axes = axes[0]
    colour = {nu: f"C{k}" for k, nu in enumerate(sorted({r["nu"] for r in runs}))}
    for ax, v in zip(axes, speeds):
        for r in (r for r in runs if r["v"] == v):
            w = max(1, round(SMOOTH / (r["t"][1] - r["t"][0])))
            ax.plot(r["t"] * 1e3, r["f"] / 1e3, lw=0.5, alpha=0.4, color=colour[r["nu"]])
            ax.plot(r["t"] * 1e3, trailing_mean(r["mean"], w) / 1e3, color=colour[r["nu"]],
                    label=f"ν = {r['nu']} ({'PMB' if r['nu'] == 0.25 else 'LPS'})")
        ax.set_title(f"{v:g} m/s")
        ax.set_xlabel("time (ms)")
        ax.grid(alpha=0.3)
    axes[0].set_ylabel("plate force (kN)")
    axes[0].legend(fontsize=8)
    fig.suptitle(f"{title}; thin: raw, thick: trailing 20 µs mean", fontsize=10)
    fig.tight_layout()
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    _save(fig, path)


@register("impact", "Ice cylinder impact on a rigid plate (the Poisson's-ratio study §4)")
def impact_case(quick=False, threads=0):
    dx = 1.44e-3 if quick else 7.2e-4
    speeds = (30.0, 150.0) if quick else (30.0, 90.0, 150.0)
    nus = (0.25, 0.42) if quick else (0.25, 0.33, 0.42)
    runs = [impact(v, nu, dx, threads=threads) for v in speeds for nu in nus]
    checks = []
    for r in runs:
        checks.append(Check(f"impulse / (m v0 − m v_end) at {r['v']:g} m/s, ν = {r['nu']}", r["impulse"] / r["dp"],
                            1.0, 0.15, "momentum balance (issue 4: within 15%)"))
    at150 = [r for r in runs if r["v"] == 150.0]
    drops = all(a["peak_smooth"] >= b["peak_smooth"] for a, b in zip(at150, at150[1:]))
    checks.append(Check("smoothed peak falls with ν at 150 m/s (1 = yes)", float(drops), 1.0, 0.0,
                        "the Poisson's-ratio study Fig. 10: higher ν, lower peak", absolute=True))
    slow = [r for r in runs if r["v"] == 30.0 and r["nu"] == 0.25][0]
    checks.append(Check("smoothed peak force, 30 m/s, ν = 0.25", slow["peak_smooth"], 3540.0, 0.10,
                        "the Poisson's-ratio study PD 3.54 kN (experiment 3.4 kN)", unit="N"))
    checks.append(Check("time of the smoothed peak, 30 m/s, ν = 0.25", slow["t_peak_smooth"] * 1e3, 0.085, 0.15,
                        "the Poisson's-ratio study PD 0.085 ms (experiment 0.095 ms)", unit="ms"))
    rows = ["| v (m/s) | ν | raw peak (kN) | at (ms) | 20 µs-mean peak (kN) | at (ms) | impulse (N s) | m v0 − m v_end (N s) |",
            "|---|---|---|---|---|---|---|---|"]
    for r in runs:
        rows.append(f"| {r['v']:g} | {r['nu']} | {r['peak'] / 1e3:.2f} | {r['t_peak'] * 1e3:.4f} | "
                    f"{r['peak_smooth'] / 1e3:.2f} | {r['t_peak_smooth'] * 1e3:.4f} | {r['impulse']:.4f} | {r['dp']:.4f} |")
    fig = f"figures/impact{'_quick' if quick else ''}.png"
    _plot_impact(runs, figure(fig), f"Ice cylinder D 18 mm, H 42 mm on a rigid plate, Δx = {dx * 1e3:g} mm")
    setup = (f"examples/ice_cylinder_impact.toml at Δx = {dx * 1e3:g} mm ({runs[0]['particles']:,} particles), "
             "E = 1.8 GPa, ρ = 900, G0 = 11.14 J/m², rigid plane, auto contact stiffness "
             f"({runs[0]['stiffness']:.3g} N/m per particle), short-range forces on, 0.3 ms. ν = 0.25 is PMB, "
             "higher ν LPS. The plate force is sampled every 1 µs; the Poisson's-ratio study and its experiment report a filtered "
             "signal, so the peak of a trailing 20 µs mean (a causal filter) is compared beside the raw peak."
             " The raw peak is the first-contact spike of the bottom particle layer.")
    notes = "\n".join(rows)
    return setup, checks, notes, {"figure": fig}


@register("contact_stiffness", "Impact peak force against the contact penalty stiffness (x0.5, x1, x2)")
def contact_stiffness_case(quick=False, threads=0):
    dx = 1.44e-3 if quick else 7.2e-4
    base = impact(90.0, spacing=dx, end=1.5e-4, threads=threads)
    k = base["stiffness"]
    runs = {1.0: base}
    for s in (0.5, 2.0):
        runs[s] = impact(90.0, spacing=dx, end=1.5e-4, stiffness=k * s, threads=threads)
    checks = []
    for s in (0.5, 2.0):
        for key, label in (("peak_smooth", "20 µs-mean peak"), ("peak", "raw peak")):
            checks.append(Check(f"{label} with k x{s:g} / with k", runs[s][key] / base[key], 1.0, 0.05,
                                "issue 4: less than 5% change"))
    setup = (f"The 90 m/s impact of `impact` (PMB, Δx = {dx * 1e3:g} mm, 0.15 ms) with the plate's "
             f"contact_stiffness at 0.5, 1 and 2 times the automatic {k:.3g} N/m (the time step shrinks with "
             "the stiffer spring).")
    notes = " ".join(f"k x{s:g}: raw {r['peak'] / 1e3:.2f} kN at {r['t_peak'] * 1e3:.4f} ms, 20 µs mean "
                     f"{r['peak_smooth'] / 1e3:.2f} kN, dt {r['dt']:.3e} s." for s, r in sorted(runs.items()))
    return setup, checks, notes, {}


def _bending_case(quick):
    raw = tomllib.loads((EXAMPLES / "three_point_bending.toml").read_text())
    raw.pop("output", None)
    if quick:
        # 10 mm lattice and a 10x faster indenter: a coarse look, not the validation
        raw["bodies"]["beam"]["spacing"] = 0.01
        raw["time"]["end"] = 0.03
        s = raw["structures"]
        s["indenter"]["velocity"] = [0.0, 0.0, -0.05]
        s["indenter"]["time"] = {"ramp": {"duration": 0.0005}}
        r = 0.0125
        top, bottom = 0.07 - 0.005, 0.005
        # the three axes lie over lattice columns (x = 0.325, 0.025, 0.625): touching the particle
        # straight below (or above), its centre r + Δx/2 from the axis
        gap = r + 0.005
        s["indenter"]["shape"]["cylinder"]["base"][2] = top + gap
        s["support_left"]["shape"]["cylinder"]["base"][2] = bottom - gap
        s["support_right"]["shape"]["cylinder"]["base"][2] = bottom - gap
        s["indenter"]["shape"]["cylinder"]["base"][0] = 0.325
        s["support_left"]["shape"]["cylinder"]["base"][0] = 0.025
        s["support_right"]["shape"]["cylinder"]["base"][0] = 0.625
    return raw


def _bend(case, threads, every):
    """Run a three-point bending case in memory: (time, indenter force, indenter displacement in mm,
    the model at its end, wall seconds of the run); explicit runs sampled every `every` s, relaxed
    ones at every load step."""
    import time

    t0 = time.perf_counter()
    m = build(case, threads)
    sim = m.sim
    ind = case.structures["indenter"]
    every = 1 if case.relaxation else max(1, round(every / m.dt))
    t, f = [0.0], [0.0]
    while sim.step < m.steps:
        sim.advance(min(every, m.steps - sim.step))
        t.append(sim.time)
        f.append(sim.structure_resultants()[0][2])  # the beam pushes the indenter up
    t, f = np.array(t), np.array(f)
    disp = np.array([-ind.velocity[2] * ind.time.integral(x) for x in t]) * 1e3
    return t, f, disp, m, time.perf_counter() - t0


def _crack_x(m):
    """Mean x of the damaged (> 0.3) particles in the beam's lower half (a crack from the tensile face), or None."""
    x0 = m.sim.reference_positions()
    cracked = x0[(m.sim.damage() > 0.3) & (x0[:, 2] < 0.035)]
    return float(cracked[:, 0].mean()) if len(cracked) else None


def _bending_checks(f, m, label=""):
    checks = [Check(f"peak indenter force{label}", float(f.max()), 1128.0, 0.10,
                    "Xue et al. 2018 experiment (the icebreaker study: PD 1168 N)", unit="N")]
    x = _crack_x(m)
    if x is not None:
        checks.append(Check(f"crack position{label} (mean x of damage > 0.3 in the lower half)", x, 0.325,
                            0.02 / 0.325, "mid-span (the icebreaker study Fig. 2)", unit="m"))
    return checks


@register("three_point_bending", "Three-point bending of an ice beam (the icebreaker study §3, Xue et al. 2018 experiment)")
def three_point_bending(quick=False, threads=0):
    raw = _bending_case(quick)
    case = from_dict(raw, EXAMPLES / "three_point_bending.toml")
    t, f, disp, m, _ = _bend(case, threads, 2e-5 if quick else 2e-4)
    sim, ind = m.sim, case.structures["indenter"]
    i = int(np.argmax(f))
    span = case.structures["support_right"].shape.params[0] - case.structures["support_left"].shape.params[0]
    checks = _bending_checks(f, m)
    _plot_bending([(disp, f, "icepd", "-")], figure("figures/three_point_bending" + ("_quick" if quick else "") + ".png"),
                  "Three-point bending" + (" (quick, Δx = 10 mm)" if quick else ""))
    setup = (f"examples/three_point_bending.toml{' coarsened to Δx = 10 mm with a 50 mm/s indenter' if quick else ''}: "
             f"beam 0.65 x 0.07 x 0.07 m, {sim.particles:,} particles, E = 6.83 GPa, s0 = 0.00039, supports "
             f"{span:.2f} m apart, indenter {-ind.velocity[2] * 1e3:g} mm/s, no gravity. Peak at indenter "
             f"displacement {disp[i]:.3f} mm (t = {t[i]:.4f} s).")
    return setup, checks, "", {"figure": ("figures/three_point_bending" + ("_quick" if quick else "") + ".png")}


def relaxed_bending_case(quick):
    """The three-point bending of `three_point_bending` under dynamic relaxation: the same beam,
    supports and indenter speed, load steps of 0.01 mm of indenter travel, no start-up ramp (a
    relaxation has no impact wave to avoid); examples/three_point_bending_static.toml is this case."""
    raw = _bending_case(quick)
    raw["structures"]["indenter"].pop("time", None)
    raw["time"]["safety"] = 0.95
    travel = -raw["structures"]["indenter"]["velocity"][2] * raw["time"]["end"]
    raw["solver"] = {"kind": "dynamic_relaxation", "load_steps": round(travel / 1e-5), "tolerance": 1e-3}
    return raw


@register("three_point_bending_relaxed", "Three-point bending by dynamic relaxation against the explicit run (issue 28)")
def three_point_bending_relaxed(quick=False, threads=0):
    raw_ex, raw_dr = _bending_case(quick), relaxed_bending_case(quick)
    ex = _bend(from_dict(raw_ex, EXAMPLES / "three_point_bending.toml"), threads, 2e-5 if quick else 2e-4)
    dr = _bend(from_dict(raw_dr, EXAMPLES / "three_point_bending_static.toml"), threads, 0.0)
    (_, f_e, d_e, m_e, w_e), (_, f_d, d_d, m_d, w_d) = ex, dr
    iterations = m_d.sim.relaxed[3]
    loose = copy.deepcopy(raw_dr)
    loose["solver"]["tolerance"] = 1e-2
    _, f_l, d_l, m_l, w_l = _bend(from_dict(loose, EXAMPLES / "three_point_bending_static.toml"), threads, 0.0)
    checks = [Check("relaxed peak / explicit peak", float(f_d.max() / f_e.max()), 1.0, 0.05,
                    "issue 28: within 5% of the explicit run")]
    checks += _bending_checks(f_d, m_d, " (relaxed)")
    checks.append(Check("explicit wall time / relaxed wall time", w_e / w_d, 10.0, 0.0,
                        "issue 28: at least ten times less wall time", bound="at least"))
    _plot_bending([(d_e, f_e, "explicit", "-"), (d_d, f_d, "dynamic relaxation (one point per load step)", "o-")],
                  figure("figures/three_point_bending_relaxed" + ("_quick" if quick else "") + ".png"),
                  "Three-point bending: explicit and relaxed" + (" (quick)" if quick else ""), pd_peak=False)
    setup = (f"The beam of `three_point_bending`{' (quick: Δx = 10 mm, 50 mm/s)' if quick else ''}, "
             f"{m_d.sim.particles:,} particles, run explicitly (dt {m_e.dt:.3g} s, {m_e.steps:,} steps) and by dynamic "
             f"relaxation ({m_d.steps} load steps of {m_d.dt * 1e3:.3g} ms, 0.01 mm of indenter travel each, "
             f"tolerance {raw_dr['solver']['tolerance']:g}, fictitious step 0.95 x stable), one after the other on "
             f"{threads or 'all'} threads.")
    notes = (f"Explicit: peak {f_e.max():.1f} N at {d_e[np.argmax(f_e)]:.3f} mm, {w_e:.0f} s. Relaxed: peak "
             f"{f_d.max():.1f} N at {d_d[np.argmax(f_d)]:.3f} mm, {iterations:,} iterations, {w_d:.0f} s "
             f"({w_e / w_d:.2f}x faster). Relaxed at tolerance 1e-2: peak {f_l.max():.1f} N at "
             f"{d_l[np.argmax(f_l)]:.3f} mm, {m_l.sim.relaxed[3]:,} iterations, {w_l:.0f} s ({w_e / w_l:.2f}x faster).")
    return setup, checks, notes, {"figure": "figures/three_point_bending_relaxed" + ("_quick" if quick else "") + ".png"}


def _plot_bending(curves, path, title, pd_peak=True):
    """Indenter force against displacement: `curves` is [(displacement mm, force N, label, style)]."""
    from ..outputs.plots import _save, plt
    fig, ax = plt.subplots(figsize=(6, 3.8))
    for d, f, label, style in curves:
        ax.plot(d, f, style, ms=2.5, lw=1.0, label=label)
    ax.axhline(1128, color="k", ls="--", lw=0.8, label="experiment peak 1128 N")
    if pd_peak:
        ax.axhline(1168, color="0.5", ls=":", lw=0.8, label="the icebreaker study PD peak 1168 N")
    ax.set_xlabel("indenter displacement (mm)")
    ax.set_ylabel("indenter force (N)")
    ax.set_title(title)
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    _save(fig, path)


@register("ice_sheet_cylinder", "Level ice sheet against a rigid vertical cylinder (the icebreaker study §4)")
def ice_sheet_cylinder(quick=False, threads=0):
    """Runs examples/ice_sheet_cylinder.toml into runs/validation/ (resuming a cut-off run, reusing a
    finished one of the same case), then reads the channel and the force from the run folder."""
    from ..case import load
    from ..run.driver import ensure_run

    case = load(EXAMPLES / "ice_sheet_cylinder.toml")
    if quick:
        raw = copy.deepcopy(case.raw)
        raw["time"]["end"] = 0.3
        case = from_dict(raw, EXAMPLES / "ice_sheet_cylinder.toml")
    out = runs_dir() / ("ice_sheet_cylinder" + ("_quick" if quick else ""))
    s = ensure_run(case, out, threads)
    return _sheet_report(out, case, s, quick)


def _sheet_report(out, case, s, quick):
    import glob

    import meshio

    h = np.genfromtxt(out / "history.csv", delimiter=",", names=True)
    t, f = h["time"], -h["cylinderfy"]  # the ice pushes the cylinder back (−y)
    cyl = case.structures["cylinder"]
    radius = cyl.shape.params[6]
    axis_x = cyl.shape.params[0]
    advance = cyl.velocity[1] * cyl.time.integral(float(t[-1]))
    frame = meshio.read(sorted(glob.glob(str(out / "frames" / "*.vtu")))[-1])
    u, d = frame.point_data["displacement"], frame.point_data["damage"]
    x0 = frame.points - u
    spacing = case.bodies["sheet"].spacing
    gone = (d > 0.5) | (np.linalg.norm(u, axis=1) > 2 * spacing)
    swept = x0[:, 1] < advance
    path = swept & (np.abs(x0[:, 0] - axis_x) < radius)
    beside = swept & (np.abs(x0[:, 0] - axis_x) > 2 * radius)
    first = int(np.argmax(f))
    later = t > t[first] + 0.05
    on = f > 0.05 * f[first]
    episodes = int((on[1:] & ~on[:-1] & later[1:]).sum())
    checks = [
        Check("cylinder advance into the sheet", advance, 0.1025, 0.0025, "issue 4: at least 0.1 m (passes in 0.100–0.105 m)",
              absolute=True, unit="m") if not quick else
        Check("cylinder advance into the sheet", advance, 0.015, 0.001, "quick variant: 0.3 s", absolute=True, unit="m"),
        Check("share of the swept path broken away (channel)", float(gone[path].mean()), 1.0, 0.1,
              "the icebreaker study Fig. 4: a channel opens", absolute=True),
        Check("share broken beyond one diameter of the path axis", float(gone[beside].mean()), 0.0, 0.1,
              "the icebreaker study Fig. 4: the sheet beside the channel stays whole", absolute=True),
    ]
    fig_name = "figures/ice_sheet_cylinder" + ("_quick" if quick else "") + ".png"
    _plot_sheet(t, f, frame.points, d, x0, figure(fig_name), quick)
    setup = (f"`icepd run examples/ice_sheet_cylinder.toml`{' to t = 0.3 s' if quick else ''} (run folder {out}): "
             f"sheet 0.5 x 0.5 x 0.005 m, one layer at Δx = {spacing * 1e3:g} mm, {s['particles']:,} particles, "
             f"E = 1.8 GPa, s0 = 0.00075, left/right/far edges fixed, cylinder D = {2e3 * radius:g} mm at "
             f"{cyl.velocity[1] * 1e3:g} mm/s (10 ms start ramp), dt = {s['dt']:.3e} s (the icebreaker study: 1.25e-6 s), "
             f"{s['steps']:,} steps in {s['wall_seconds']:.0f} s. Force on the cylinder along its motion: "
             f"first peak {f[first]:.1f} N at t = {1e3 * t[first]:.1f} ms (the edge breaking under the first "
             f"contact), then {episodes} separate contact episodes (force above 5% of the first peak) with a "
             f"largest later value of {f[later].max() if later.any() else 0.0:.1f} N and a mean of "
             f"{f[later].mean() if later.any() else 0.0:.2f} N: the cylinder breaks a piece off, moves on free, "
             f"and meets the next (the icebreaker study Fig. 5: 'violent oscillation'; the study gives no force values). "
             f"History is sampled every {1e3 * case.history_every:g} ms, so short spikes are undersampled.")
    return setup, checks, "", {"figure": fig_name}


def _plot_sheet(t, f, pos, d, x0, path, quick):
    from ..outputs.plots import _save, plt
    fig, (a, b) = plt.subplots(1, 2, figsize=(11, 4.2), gridspec_kw={"width_ratios": [1.5, 1]})
    a.plot(t, f, lw=0.6)
    a.set_xlabel("time (s)")
    a.set_ylabel("ice force on the cylinder (N)")
    a.set_title("Cylinder force" + (" (quick)" if quick else ""))
    a.grid(alpha=0.3)
    lo, hi = x0.min(axis=0) - 0.05, x0.max(axis=0) + 0.05
    keep = np.all((pos >= lo) & (pos <= hi), axis=1)
    sc = b.scatter(pos[keep, 0], pos[keep, 1], c=d[keep], s=2, cmap="inferno", vmin=0, vmax=1, marker="s", linewidths=0)
    b.set_xlim(lo[0], hi[0])
    b.set_ylim(lo[1], hi[1])
    b.set_aspect("equal")
    b.set_xlabel("x (m)")
    b.set_ylabel("y (m)")
    b.set_title(f"final damage, from above ({int((~keep).sum())} fragments out of view)", fontsize=9)
    fig.colorbar(sc, ax=b, shrink=0.8, label="damage")
    fig.tight_layout()
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    _save(fig, path)


@register("ice_sheet_contact_stiffness", "Ice sheet against the cylinder: loads against the contact penalty "
                                         "stiffness (x0.5, x1, x2; issue 26)")
def ice_sheet_contact_stiffness(quick=False, threads=0):
    """examples/ice_sheet_cylinder.toml (to 0.3 s quick, 1 s full) with the cylinder's penalty at 0.5, 1
    and 2 times its automatic value: the largest and the mean force of 1 ms rows (each row the exact
    time mean, `cylinder.mean_fy`) and the impulse from first contact on."""
    from ..case import load
    from ..outputs.history import read
    from ..run.driver import ensure_run
    from .thin import _table

    base = load(EXAMPLES / "ice_sheet_cylinder.toml")
    k = build(base, threads).contact_stiffness["cylinder"][0]
    res = {}
    for scale in (0.5, 1.0, 2.0, "constraint"):
        raw = copy.deepcopy(base.raw)
        raw["time"]["end"] = 0.3 if quick else 1.0
        raw["structures"]["cylinder"]["contact_stiffness"] = scale if scale == "constraint" else scale * k
        case = from_dict(raw, EXAMPLES / "ice_sheet_cylinder.toml")
        name = scale if scale == "constraint" else f"{scale:g}"
        out = runs_dir() / f"ice_sheet_stiffness_{name}{'_quick' if quick else ''}"
        s = ensure_run(case, out, threads)
        h = read(out / "history.csv")
        t, f = h["time"], -h["cylinder.mean_fy"]  # the ice pushes the cylinder back (−y)
        dt = np.diff(t, prepend=t[0])
        on = np.flatnonzero(f > 0)
        w = t >= (t[on[0]] if len(on) else 0.0)
        res[scale] = {"peak": float(f.max()), "mean": float(f[w].mean()), "impulse": float((f * dt).sum()),
                      "dt": s["dt"], "particles": s["particles"]}
    checks = []
    for scale in (0.5, 2.0):
        for key, label in (("peak", "largest 1 ms-mean force"), ("mean", "mean force from first contact"),
                           ("impulse", "impulse")):
            checks.append(Check(f"{label}, k x{scale:g} / k", res[scale][key] / res[1.0][key], 1.0, 0.05,
                                "issue 26: less than 5% change"))
    for key, label in (("peak", "largest 1 ms-mean force"), ("mean", "mean force from first contact"),
                       ("impulse", "impulse")):
        checks.append(Check(f"{label}, constraint contact / k", res["constraint"][key] / res[1.0][key], 1.0, 0.05,
                            "issue 26: the penalty's answer against the contact without one"))
    rows = [["constraint" if s == "constraint" else f"{s:g} k", "-" if s == "constraint" else f"{s * k:.3g}",
             f"{r['dt']:.3e}", f"{r['peak']:.2f}", f"{r['mean']:.3f}", f"{r['impulse']:.4f}"] for s, r in res.items()]
    setup = (f"examples/ice_sheet_cylinder.toml to {0.3 if quick else 1.0:g} s (the sheet 0.5 x 0.5 x 0.005 m, one "
             f"layer, {res[1.0]['particles']:,} particles, the cylinder at 50 mm/s after a 10 ms ramp) with the "
             f"cylinder's penalty stiffness k (automatic: {k:.3g} N/m per particle) halved and doubled, and with "
             "the constraint contact (no penalty, docs/theory.md §10); forces from the history's exact 1 ms row "
             "means.\n\n"
             + _table(["penalty", "N/m", "dt (s)", "largest 1 ms mean (N)", "mean from first contact (N)",
                       "impulse (N s)"], rows))
    return setup, checks, "", {}
