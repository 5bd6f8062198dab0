"""An ice sheet crushing a stiffened steel plate (Wang et al. 2018): the plate's deflection in the elastic
stage, the ice-force distribution across the plate's width, and the run on past the first peak.
Runs go to runs/validation/ and are reused or resumed (icepd.run.ensure_run)."""
from __future__ import annotations

import copy
import functools
import math
from pathlib import Path

import numpy as np

from ..case import from_dict, load
from ..validate import Check, figure, register, runs_dir
from .structures import EXAMPLES
from .thin import KAPPA, G

SEED = {"deflection_mm": 0.011, "experiment_mm": 0.013, "dt": 8.4062e-7}  # Wang et al. 2018 §4.1, §4.2
FRAMES = (-0.3, 0.0, 0.3)  # stiffener lines, m (examples/stiffened_plate.toml)


def _case(ice_spacing=None, velocity=None, end=None):
    """examples/stiffened_plate.toml with the ice on another spacing (the drive layer three spacings
    deep), another ice speed or end time."""
    path = EXAMPLES / "stiffened_plate.toml"
    raw = copy.deepcopy(load(path).raw)
    ice = raw["bodies"]["ice"]
    if ice_spacing is not None:
        ice["spacing"] = ice_spacing
        raw["boundaries"][0]["region"]["box"]["max"][0] = -1.2 + 3 * ice_spacing
    if velocity is not None:
        ice["velocity"][0] = velocity
        raw["boundaries"][0]["velocity"]["x"] = velocity
    if end is not None:
        raw["time"]["end"] = end
    return from_dict(raw, path)


def stable_steps(case):
    """The stable step estimate (docs/physics.md §3) of the case with the lattice-calibrated micromodulus
    (icepd's default) and with `c = 18k/(πδ⁴)` (Silling & Askari's, Wang et al.'s (2018) formula)."""
    from ..model import survey

    raw = copy.deepcopy(case.raw)
    out = {"as run": survey(case).stable_dt}  # with the plate's thin correction (stiffer outer-layer bonds)
    for kind in ("calibrated", "analytical"):
        for b in raw["bodies"].values():
            b["bond_constant"] = kind
            b["surface_correction"] = b["thin"] = False
        out[kind] = survey(from_dict(raw, case.path)).stable_dt
    return out


def _uncorrected_note(folder="stiffened_plate_nosc"):
    """The run without the plate's correction, where one was kept, beside the corrected run on the
    same ice lattice (both with the ice at 10 mm, `RUNS["coarse"]`)."""
    out, ref = runs_dir() / folder, runs_dir() / RUNS["coarse"][2]
    if not (out / "history.csv").exists() or not (ref / "history.csv").exists():
        return ""
    k, c = peak_stats(out), peak_stats(ref)
    p, q = k["peak"], c["peak"]
    return (f" The plate's correction, with the ice at 10 mm: without it ({out}) the first peak is "
            f"{k['force'][p] / 1e3:.1f} kN at {1e3 * k['t'][p]:.3f} ms with the span deflection then "
            f"{1e3 * k['defl'][p]:.4f} mm, with it ({ref}) {c['force'][q] / 1e3:.1f} kN at {1e3 * c['t'][q]:.3f} ms "
            f"and {1e3 * c['defl'][q]:.4f} mm ({c['defl'][q] / k['defl'][p]:.2f}x), although the corrected plate is "
            "about twice as stiff in static bending (`plate_bending`): at the peak the plate is still ringing from "
            "the first contact and the load sits on the stiffeners.")


def _contact_note(k):
    """When the mid-spans lose contact with the ice, and how much of the run after the first peak the
    ice is off the plate (the ice force below 1 kN)."""
    lt, lpos, lprof = k["lines"]
    t, peak, after = k["t"], k["peak"], k["after"]
    with np.errstate(divide="ignore", invalid="ignore"):  # rows without load near the stiffeners: NaN
        ratios = np.array([span_ratio(lpos, row) if row.sum() > 0 else np.nan for row in lprof])
    touching = np.flatnonzero(np.isfinite(ratios))
    note = ""
    rise = touching[lt[touching] <= t[peak]]
    if len(rise):
        first = rise[0]
        high = rise[ratios[rise] >= 0.01]
        low = rise[rise > high[-1]] if len(high) else rise
        note += (f" Line load over the rise: the mid-spans carry {ratios[first]:.2f}× the near-stiffener load at "
                 f"first contact ({1e3 * lt[first]:.2f} ms)")
        note += (f", below 0.01× from {1e3 * lt[low[0]]:.2f} ms to the peak — the spans deflect away from the "
                 "ice and the load sits on the stiffener lines." if len(low) else ".")
    if len(after):
        off = after < 1e3
        note += (f" After the peak the ice is off the plate (force below 1 kN) for {100 * off.mean():.0f}% of the "
                 f"remaining {1e3 * (t[-1] - t[peak]):.2f} ms")
        if off.any():
            a = int(np.argmax(off))  # the ice first leaves the plate
            j = a + int(np.argmax(after[a:]))
            note += (f": it first leaves at {1e3 * t[peak + 1 + a]:.2f} ms, and the largest force on coming back is "
                     f"{after[j] / 1e3:.1f} kN at {1e3 * t[peak + 1 + j]:.2f} ms.")
        else:
            note += (f"; the force stays between {np.percentile(after, 10) / 1e3:.1f} and "
                     f"{np.percentile(after, 90) / 1e3:.1f} kN (10th–90th percentile) as the ice crushes at the contact.")
    return note


def read_run(out):
    """History (time, plate force along x, plate max |u|) and the line-load profiles of a run."""
    from ..outputs.history import read
    from ..outputs.line_load import read as read_lines

    h = read(Path(out) / "history.csv")
    times, pos, prof = read_lines(Path(out) / "line_load.csv")
    return h, (times, pos, prof)


def first_peak(force, drop=0.5, settle=0.5):
    """Index of the first peak: the largest force before it first falls below `drop` of the running
    maximum (the end of the elastic rise; later crushing peaks may be higher). Falls count only once
    the running maximum has reached `settle` of the run's largest force, so that the spike of the
    first contact (22.7 kN at 0.01 ms with the ice at 4 mm, then 9.4 kN) does not end the rise."""
    running = np.maximum.accumulate(force)
    fell = np.flatnonzero((force < drop * running) & (running >= settle * force.max()) & (running > 0))
    end = int(fell[0]) if len(fell) else len(force)
    return int(np.argmax(force[:end]))


def span_ratio(pos, profile, half=0.025):
    """Mean line load within `half` of the mid-spans (y = ±0.15 m) over that within `half` of the
    stiffeners — Wang et al. 2018 Fig. 10: lowest in the free span, rising toward the frames."""
    near = np.zeros(len(pos), bool)
    for f in FRAMES:
        near |= np.abs(pos - f) <= half
    mid = (np.abs(pos - 0.15) <= half) | (np.abs(pos + 0.15) <= half)
    return float(profile[mid].mean() / profile[near].mean())


RUNS = {  # ice spacing (None: the example's 4 mm), end time (None: the example's 12 ms), run folder
    "full": (None, None, "stiffened_plate_4mm_full"),
    "coarse": (0.01, None, "stiffened_plate"),
    "quick": (0.02, 8.0e-3, "stiffened_plate_quick"),
}


def peak_stats(out):
    """The first-peak readings of a finished run in `out`: the ice force on the plate, the framed-span
    deflection then and its largest value before, the compliance over the rise (and so the force at
    which Wang et al.'s (2018) 0.011 mm is reached), the line-load ratio, and the force after the peak."""
    out = Path(out)
    # the notes and the table of ice spacings read the same runs again: read each run once
    return _peak_stats(out, (out / "history.csv").stat().st_mtime_ns)


@functools.lru_cache(maxsize=8)
def _peak_stats(out, _written):
    h, (lt, lpos, lprof) = read_run(out)
    # the deflection of the framed spans (the plate's free ends beyond the outer stiffeners excluded)
    t, force, defl = h["time"], h["plate.contact_fx"], h["plate_spans.max_displacement"]
    peak = first_peak(force)
    if peak < 2 or force[peak] <= 0:
        raise RuntimeError(f"{out}: the ice force on the plate never rose (peak {force[peak]:g} N at row {peak})")
    compliance = np.polyfit(force[: peak + 1], defl[: peak + 1], 1)[0]  # m/N over the rise
    return {"t": t, "force": force, "defl": defl, "peak": peak, "lines": (lt, lpos, lprof),
            "ratio": span_ratio(lpos, lprof[int(np.argmin(np.abs(lt - t[peak])))]),
            "compliance": float(compliance), "at_seed": float(SEED["deflection_mm"] * 1e-3 / compliance),
            "before": float(defl[: peak + 1].max()), "after": force[peak + 1:]}


def _resolution_table():
    """The finished runs at the three ice spacings side by side (those present in runs/validation)."""
    import json

    rows = []
    for label, (sp, end, folder) in RUNS.items():
        out = runs_dir() / folder
        if not (out / "summary.json").exists():
            continue
        s = json.loads((out / "summary.json").read_text())
        if s.get("status") != "completed":
            continue
        k = peak_stats(out)
        p = k["peak"]
        rows.append(f"| {1e3 * (sp or 4e-3):g} mm ({label}) | {s['particles']:,} | {1e3 * s['end_time']:.3g} | "
                    f"{k['force'][p] / 1e3:.1f} | {1e3 * k['t'][p]:.3f} | {1e3 * k['defl'][p]:.4f} | "
                    f"{1e3 * k['before']:.4f} | {k['at_seed'] / 1e3:.1f} | {k['ratio']:.3f} | "
                    f"{s['wall_seconds']:.0f} |")
    if len(rows) < 2:
        return ""
    return (f"\n\nThe same case at {len(rows)} ice spacings (plate at 4 mm in all; runs in runs/validation):\n\n"
            "| ice Δx | particles | simulated (ms) | first peak (kN) | at (ms) | span deflection at the peak (mm) "
            "| largest before it (mm) | force for 0.011 mm (kN) | mid-span / stiffener line load | wall (s) |\n"
            "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n" + "\n".join(rows))


@register("stiffened_plate", "Ice sheet crushing a stiffened steel plate: deflection and line load (Wang et al. 2018)")
def stiffened_plate(quick=False, threads=0):
    """The full variant is the example itself (ice at 4 mm, about 5.5 h on 2 cores; an interrupted run
    resumes from its checkpoints), quick puts the ice at 20 mm for 8 ms. A finished run at 10 mm
    (`RUNS["coarse"]`, 27 min) joins the notes' table of ice spacings."""
    from ..run.driver import ensure_run

    sp, end, folder = RUNS["quick" if quick else "full"]
    case = _case(sp, end=end)
    out = runs_dir() / folder
    s = ensure_run(case, out, threads)
    k = peak_stats(out)
    t, force, defl, peak, after = k["t"], k["force"], k["defl"], k["peak"], k["after"]
    lt, lpos, lprof = k["lines"]
    dts = stable_steps(case)
    checks = [
        Check("stable step, c = 18k/(πδ⁴) (s)", dts["analytical"], SEED["dt"], 0.10,
              "Wang et al. 2018 §4.1: 8.4062e-7 s from the same stability formula"),
        Check("log10(max deflection at the first peak / 0.011 mm)", math.log10(defl[peak] * 1e3 / SEED["deflection_mm"]),
              0.0, 0.5, "Wang et al. 2018 §4.2: 0.011 mm, the largest in its simulated elastic rise (it stops short of the "
              "peak; experiment 0.013 mm); same order = within a factor 3.2",
              absolute=True),
        Check("line load in the mid-spans / near the stiffeners, at the peak", k["ratio"], 1.0, 0.0,
              "Wang et al. 2018 Fig. 10: lowest in the free span, higher toward the frames", bound="at most"),
    ]
    mats = case.materials
    ice_dx = case.bodies["ice"].spacing
    setup = ("`icepd run examples/stiffened_plate.toml`" + ("" if sp is None else f" with the ice at Δx = {1e3 * sp:g} mm")
             + f" (ice at {1e3 * ice_dx:g} mm, plate at 4 mm with 3 particles through its 12 mm; run folder {out}): "
             f"ice 1200 x 800 x 200 mm (E = {mats['ice'].youngs_modulus / 1e9:g} GPa, ρ = {mats['ice'].density:g}, "
             f"s0 = {mats['ice'].critical_stretch:g}, compressive s_c = {mats['ice'].compressive_critical_stretch:g}) at "
             f"{1e3 * case.bodies['ice'].velocity[0]:g} mm/s into a 1000 x 220 x 12 mm steel plate (E = 210 GPa, "
             f"ρ = 7800) held along three rigid stiffeners at y = −0.3, 0, 0.3 m; {s['particles']:,} particles, "
             f"{s['bonds']:,} bonds, dt = {s['dt']:.4e} s, {s['steps']:,} steps to {1e3 * s['end_time']:.3g} ms "
             f"in {s['wall_seconds']:.0f} s.")
    notes = (f"Time step: without the plate's correction the stable estimate is {dts['calibrated']:.4e} s with icepd's "
             f"lattice-calibrated micromodulus (c larger by the lattice factor, so dt smaller by its square root) "
             f"and {dts['analytical']:.4e} s with c = 18k/(πδ⁴), Wang et al.'s (2018) formula; the steel plate on 4 mm "
             f"decides both. The plate's thin correction (`thin = true`: its 3 layers are half as stiff in bending "
             f"without it, `plate_bending`) stiffens its outer-layer bonds and lowers the estimate to "
             f"{dts['as run']:.4e} s; the "
             f"run uses safety {case.safety:g} × that = {s['dt']:.4e} s. "
             f"First peak of the ice force on the plate: {force[peak] / 1e3:.1f} kN at {1e3 * t[peak]:.3f} ms, "
             f"max deflection of the framed spans then {1e3 * defl[peak]:.4f} mm (largest before the peak "
             f"{1e3 * k['before']:.4f} mm: the plate rings from the first contact, so the reading depends on its "
             f"phase); over the rise the deflection grows {1e9 * k['compliance']:.3g} mm/MN, so 0.011 mm is reached "
             f"at {k['at_seed'] / 1e3:.1f} kN." + ("" if len(after) else " The run ends at the peak.")
             + f" Line load at the peak: in the mid-spans {k['ratio']:.3f}× the value near the stiffeners (within 25 mm)."
             + _contact_note(k) + _uncorrected_note() + _resolution_table())
    fig = "figures/stiffened_plate" + ("_quick" if quick else "") + ".png"
    _figure(out, t, force, defl, lpos, lprof, lt, peak, figure(fig), case)
    return setup, checks, notes, {"figure": fig, "peak_force": float(force[peak]), "peak_time": float(t[peak]),
                                  "deflection_at_peak": float(defl[peak]), "compliance": k["compliance"],
                                  "span_ratio": k["ratio"]}


# ice speed (mm/s): end time, long enough for the first peak; 50 mm/s is the quick variant's run
SPEEDS = {10: 25.0e-3, 50: RUNS["quick"][1], 100: 6.0e-3}


@register("stiffened_plate_speed", "Ice sheet crushing a stiffened steel plate at 10, 50 and 100 mm/s (Wang et al. 2018 §4.3)")
def stiffened_plate_speed(quick=False, threads=0):
    """The stiffened-plate case with the ice at 20 mm (the quick variant's lattice) driven at several
    speeds in the brittle range. In an elastic rise the ice force grows as (E A / L) v t, so the first
    peak should come at the same drive travel v t and, with rate-independent bond failure, at about
    the same force (Wang et al. 2018 §4.3: the high initial peak is typical of any speed above 0.9 mm/s)."""
    from ..run.driver import ensure_run

    speeds = (50, 100) if quick else tuple(SPEEDS)
    rows, stats = [], {}
    for v in speeds:
        case = _case(RUNS["quick"][0], velocity=v / 1000, end=SPEEDS[v])
        out = runs_dir() / (RUNS["quick"][2] if v == 50 else f"stiffened_plate_quick_v{v}")
        s = ensure_run(case, out, threads)
        k = stats[v] = peak_stats(out)
        p = k["peak"]
        rows.append(f"| {v} | {1e3 * s['end_time']:.3g} | {k['force'][p] / 1e3:.1f} | {1e3 * k['t'][p]:.3f} | "
                    f"{1e3 * v * 1e-3 * k['t'][p]:.4f} | {1e3 * k['defl'][p]:.4f} | {k['at_seed'] / 1e3:.1f} | "
                    f"{s['wall_seconds']:.0f} |")
    ref = stats[50]
    f50, x50 = ref["force"][ref["peak"]], 0.05 * ref["t"][ref["peak"]]
    checks = []
    for v in speeds:
        if v == 50:
            continue
        k = stats[v]
        checks += [
            Check(f"first-peak force at {v} mm/s / at 50 mm/s", k["force"][k["peak"]] / f50, 1.0, 0.25,
                  "Wang et al. 2018 §4.3 (Määttänen's tests): the high initial peak is typical of any speed above 0.9 mm/s"),
            Check(f"drive travel v·t to the first peak at {v} mm/s / at 50 mm/s", v * 1e-3 * k["t"][k["peak"]] / x50,
                  1.0, 0.25, "an elastic rise: the ice force grows as (E A / L) v t"),
        ]
    setup = (f"`icepd run examples/stiffened_plate.toml` with the ice at Δx = 20 mm (plate at 4 mm) driven at "
             f"{', '.join(str(v) for v in speeds)} mm/s (bodies.ice.velocity and the drive layer); run folders "
             f"runs/validation/stiffened_plate_quick (50 mm/s, the quick variant's run) and "
             f"runs/validation/stiffened_plate_quick_v{{speed}}.")
    notes = ("| ice speed (mm/s) | simulated (ms) | first peak (kN) | at (ms) | drive travel then (mm) "
             "| span deflection at the peak (mm) | force for 0.011 mm (kN) | wall (s) |\n"
             "|---:|---:|---:|---:|---:|---:|---:|---:|\n" + "\n".join(rows)
             + "\n\nWall times are those the runs recorded (summary.json); a run that shared the machine, or was "
             "extended to a later end, records its segments' sum.")
    fig = "figures/stiffened_plate_speed" + ("_quick" if quick else "") + ".png"
    _speed_figure(stats, figure(fig))
    return setup, checks, notes, {"figure": fig}


def _speed_figure(stats, path):
    import matplotlib.pyplot as plt

    from ..run.atomic import atomic_path

    fig, ax = plt.subplots(1, 2, figsize=(11, 4))
    for v, k in stats.items():
        ax[0].plot(1e3 * k["t"], k["force"] / 1e3, label=f"{v} mm/s")
        ax[1].plot(v * k["t"], k["force"] / 1e3, label=f"{v} mm/s")  # v (mm/s) x t (s) = travel in mm
        p = k["peak"]
        ax[1].plot(v * k["t"][p], k["force"][p] / 1e3, "o", color=ax[1].lines[-1].get_color())
    ax[0].set_xlabel("time (ms)")
    ax[1].set_xlabel("drive travel v·t (mm); first peaks marked")
    for a in ax:
        a.set_ylabel("ice force on the plate, x (kN)")
        a.grid(alpha=0.3)
        a.legend(fontsize=8)
    fig.suptitle("Stiffened plate, ice at Δx = 20 mm, at several ice speeds", fontsize=10)
    fig.tight_layout()
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=90, format="png")
    plt.close(fig)


def _frame(out, when):
    """(time, reference positions, body ids, displacement, damage) of the frame nearest `when`."""
    import xml.etree.ElementTree as ET

    import meshio

    sets = ET.parse(Path(out) / "frames" / "frames.pvd").getroot().iter("DataSet")
    t, f = min(((float(d.get("timestep")), d.get("file")) for d in sets), key=lambda x: abs(x[0] - when))
    m = meshio.read(Path(out) / "frames" / f)
    u = m.point_data["displacement"]
    return t, m.points - u, m.point_data["body"], u, m.point_data["damage"]


def _figure(out, t, force, defl, lpos, lprof, lt, peak, path, case):
    import matplotlib.pyplot as plt

    from ..run.atomic import atomic_path

    fig, axes = plt.subplots(2, 3, figsize=(15, 8))
    ax = axes[0]
    ax[0].plot(1e3 * t, force / 1e3)
    ax[0].axvline(1e3 * t[peak], color="0.6", ls=":")
    ax[0].set_xlabel("time (ms)")
    ax[0].set_ylabel("ice force on the plate, x (kN)")
    ax[1].plot(force[: peak + 1] / 1e3, 1e3 * defl[: peak + 1], label="up to the first peak")
    ax[1].axhline(SEED["deflection_mm"], color="C3", ls="--", label="Wang et al. 2018 PD, 0.011 mm")
    ax[1].axhline(SEED["experiment_mm"], color="C2", ls=":", label="experiment, 0.013 mm")
    ax[1].set_xlabel("ice force (kN)")
    ax[1].set_ylabel("max deflection of the framed spans (mm)")
    ax[1].legend(fontsize=7)
    for f in FRAMES:
        ax[2].axvspan(f - 0.005, f + 0.005, color="0.85", lw=0)
    for share in (0.5, 1.0):
        r = int(np.flatnonzero(force[: peak + 1] >= share * force[peak])[0])
        k = int(np.argmin(np.abs(lt - t[r])))
        ax[2].plot(lpos, lprof[k] / 1e3, marker=".", label=f"{1e3 * t[r]:.2f} ms ({force[r] / 1e3:.0f} kN)")
    ax[2].set_xlabel("y across the plate (m); stiffeners shaded")
    ax[2].set_ylabel("line load (kN/m)")
    ax[2].legend(fontsize=7)
    for a in ax:
        a.grid(alpha=0.3)
    ax = axes[1]
    tf, x0, body, u, dmg = _frame(out, t[peak])
    plate = (body == 1) & (x0[:, 0] < 0.004)  # the plate's face layer
    sc = ax[0].scatter(x0[plate, 1], x0[plate, 2], c=1e3 * u[plate, 0], s=4, marker="s", cmap="viridis")
    fig.colorbar(sc, ax=ax[0], label="u_x (mm)", shrink=0.8)
    ax[0].set_title(f"plate face deflection at {1e3 * tf:.2g} ms (frame nearest the peak)", fontsize=9)
    tf, x0, body, u, dmg = _frame(out, t[-1])
    h = case.bodies["ice"].spacing
    front = (body == 0) & (x0[:, 0] > -3 * h)
    order = np.argsort(x0[front, 0])  # the layer nearest the plate drawn last
    sc = ax[1].scatter(x0[front, 1][order], x0[front, 2][order], c=dmg[front][order], s=6, marker="s",
                       cmap="inferno", vmin=0, vmax=1)
    fig.colorbar(sc, ax=ax[1], label="damage", shrink=0.8)
    ax[1].set_title(f"ice damage, front {3 * 1e3 * h:g} mm, seen from the plate, {1e3 * tf:.3g} ms", fontsize=9)
    side = (body == 0) & (x0[:, 0] > -0.2) & (np.abs(x0[:, 1] - 0.15) < 0.6 * h)
    sc = ax[2].scatter(x0[side, 0], x0[side, 2], c=dmg[side], s=10, marker="s", cmap="inferno", vmin=0, vmax=1)
    fig.colorbar(sc, ax=ax[2], label="damage", shrink=0.8)
    ax[2].set_title(f"ice damage in the plane y = 0.15 m (a mid-span), {1e3 * tf:.3g} ms", fontsize=9)
    for a, (xl, yl) in zip(ax, (("y (m)", "z (m)"), ("y (m)", "z (m)"), ("x (m)", "z (m)"))):
        a.set_xlabel(xl)
        a.set_ylabel(yl)
        a.set_aspect("equal")
    fig.suptitle(f"{case.title}, ice Δx = {1e3 * case.bodies['ice'].spacing:g} mm", fontsize=10)
    fig.tight_layout()
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=90, format="png")
    plt.close(fig)


def _strip_case(layers=3, spacing=4.0e-3, correction="off", force=1.0e3, ramp=8.0e-3, end=12.0e-3, at_face=False):
    """A steel strip clamped at both ends (span 0.3 m, 40 mm wide, `layers` particles through its
    12 mm; held at the clamps' faces with `at_face`), loaded by a uniform transverse force ramped
    slowly to `force` and then held."""
    t, half, clamp = layers * spacing, 0.15, 2 * spacing
    raw = {
        "title": "clamped steel strip under a uniform load",
        "time": {"end": end},
        "output": {"history_every": 2.0e-5, "max_displacement": [
            {"name": "mid", "body": "strip", "region": {"box": {"min": [-1.0, -spacing, -1.0],
                                                                  "max": [1.0, spacing, 1.0]}}}]},
        "materials": {"steel": {"model": "pmb", "density": 7800.0, "youngs_modulus": 210.0e9,
                                "critical_stretch": 0.01}},
        "bodies": {"strip": {"material": "steel", "spacing": spacing, "horizon": 3.015,
                             "surface_correction": correction == "surface", "thin": correction == "thin",
                             "shape": {"box": {"min": [0.0, -half - clamp, 0.0], "max": [t, half + clamp, 0.04]}}}},
        "boundaries": [
            {"body": "strip", "region": {"box": {"min": [-1.0, -1.0, -1.0], "max": [1.0, -half, 1.0]}},
             "fixed": ["x", "y", "z"], "at_face": at_face},
            {"body": "strip", "region": {"box": {"min": [-1.0, half, -1.0], "max": [1.0, 1.0, 1.0]}},
             "fixed": ["x", "y", "z"], "at_face": at_face}],
        "loads": [{"body": "strip", "region": {"box": {"min": [-1.0, -half, -1.0], "max": [1.0, half, 1.0]}},
                   "force": [force, 0.0, 0.0], "time": {"ramp": {"duration": ramp}}}],
    }
    return from_dict(raw, EXAMPLES / "stiffened_plate.toml")


@register("plate_bending", "A PMB steel strip 2-6 layers thick clamped at both ends: deflection against beam theory")
def plate_bending(quick=False, threads=0):
    """How stiff the stiffened plate's 12 mm steel on 4 mm (3 particle layers) is in bending: the
    mid-span deflection of a clamped–clamped strip against w = q L⁴/(384 E I) + q L²/(8 κ G A)
    (Timoshenko), averaged over the hold; without correction, with the surface correction and with
    `thin = true` (docs/theory.md §6b)."""
    from ..run.driver import run

    rows, checks = [], []
    variants = [(3, "off", False), (3, "surface", False), (3, "thin", False), (3, "thin", True), (4, "thin", False),
                (4, "thin", True)]
    if not quick:
        variants += [(2, "off", False), (2, "surface", False), (2, "thin", False), (2, "thin", True), (4, "off", False),
                     (4, "surface", False), (6, "off", False), (6, "surface", False), (6, "thin", False),
                     (6, "thin", True)]
    for layers, correction, face in variants:
        sp = 12.0e-3 / layers
        case = _strip_case(layers, sp, correction, at_face=face)
        res = run(case, None, threads=threads, progress=False)
        h = res.history
        hold = h["time"] >= 9.0e-3
        w = float(np.mean(h["mid.max_displacement"][hold]))
        b, t, span, f = round(0.04 / sp) * sp, layers * sp, 0.30, 1.0e3  # b: the lattice's width
        w_beam = (f / span) * span ** 4 / (384 * 210.0e9 * b * t ** 3 / 12)
        w_timo = w_beam + (f / span) * span ** 2 / (8 * KAPPA * G * b * t)
        s = (span + sp) / span  # the span between the first fixed columns' centres
        w_line = w_beam * s ** 4 + (w_timo - w_beam) * s ** 2
        rows.append((layers, sp, correction, face, w, w_beam, w_timo, w_line,
                     float(np.ptp(h["mid.max_displacement"][hold]))))
        if correction == "thin" and face:
            checks.append(Check(f"mid-span deflection / Timoshenko, {layers} layers (Δx = {1e3 * sp:g} mm), thin = true, "
                                "at_face", w / w_timo, 1.0, 0.05,
                                "clamped–clamped Timoshenko beam, E = 210 GPa, G = E/2.5, κ = 5/6"))
    table = ["| layers | Δx (mm) | correction | held at | deflection (mm) | Euler–Bernoulli (mm) | ratio | Timoshenko (mm) | "
             "ratio | ratio, span + Δx | oscillation over the hold (mm) |", "|---|---|---|---|---|---|---|---|---|---|---|"]
    for layers, sp, correction, face, w, wb, wt, wl, osc in rows:
        table.append(f"| {layers} | {1e3 * sp:g} | {correction} | {'face' if face else 'particles'} | {1e3 * w:.4f} | "
                     f"{1e3 * wb:.4f} | {w / wb:.3f} | {1e3 * wt:.4f} | {w / wt:.3f} | {w / wl:.3f} | {1e3 * osc:.4f} |")
    setup = ("A steel strip 300 mm between clamps (two particle columns fixed at each end), 40 mm wide, 12 mm "
             "thick, under 1 kN in total spread uniformly over the span, ramped over 8 ms (about six periods of "
             "its first mode) and held to 12 ms; the deflection is the largest |u| within one spacing of "
             "mid-span, averaged over 9–12 ms. Shear adds 1.9% to Euler–Bernoulli at this span; the last ratio "
             "takes the span between the first fixed columns' centres, half a spacing behind each clamp face, where a "
             "clamp held at its particles (the default) acts; held at the face (`at_face = true`, docs/theory.md "
             "§6d) the bonds into each clamp are stiffened by the share of them inside its cells. The references "
             "use the clamp faces; the checks are the thin rows held at the face. The stiffened plate (Wang et al. "
             "2018) uses the 3-layer lattice.\n\n"
             + "\n".join(table))
    return setup, checks, "", {}
