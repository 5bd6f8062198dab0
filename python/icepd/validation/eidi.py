"""Electro-impulse de-icing of an aluminium skin (the EIDI study): the stripping-rate history beside the
seed's, the crack pattern, and a pulse-amplitude sweep. Runs go to runs/validation/ and are reused
or resumed (icepd.run.ensure_run), so a cut-off session loses no finished work."""
from __future__ import annotations

import copy
import math
from pathlib import Path

import numpy as np

from ..case import from_dict, load
from ..outputs.history import read
from ..validate import Check, figure, register, runs_dir
from .structures import EXAMPLES

SEED = {"onset_ms": 0.39, "at_5_75ms": 0.8576, "final": 0.8604}  # the EIDI study Fig. 8 and its text
# The coarse model: each body at a spacing that divides its thickness, one skin layer (2 mm) and two
# ice layers (1.5 mm each, the 3 mm layer); at 2 mm the ice box would round to two cells, 4 mm.
COARSE = {"skin": 2.0e-3, "ice": 1.5e-3}
# The amplitude sweep's coarse model (2 mm for both bodies: the ice 4 mm thick), as it was run.
UNIFORM = 2.0e-3


def _case(spacing=None, amplitude=None, end=None):
    """The example with its bodies at `spacing` (one for both, or one per body name), its pulse peak
    `amplitude` (N) and its end (s); None keeps the example's."""
    path = EXAMPLES / "eidi_plate.toml"
    raw = copy.deepcopy(load(path).raw)
    if spacing is not None:
        each = spacing if isinstance(spacing, dict) else {name: spacing for name in raw["bodies"]}
        for name, b in raw["bodies"].items():
            b["spacing"] = each[name]
        w = 2 * each["skin"]  # clamp two particle columns of the skin at either spacing
        raw["boundaries"][0]["region"]["box"]["max"][0] = w
        raw["boundaries"][1]["region"]["box"]["min"][0] = w
        raw["boundaries"][1]["region"]["box"]["max"][1] = w
    if amplitude is not None:
        raw["loads"][0]["force"][2] = amplitude
    if end is not None:
        raw["time"]["end"] = end
        raw["output"]["pictures_at"] = [t for t in raw["output"]["pictures_at"] if t <= end]
    return from_dict(raw, path)


def _history(out):
    h = read(Path(out) / "history.csv")
    return h["time"], h["adhesion.stripping_rate"]


def _at(t, s, when):
    return float(np.interp(when, t, s))


@register("eidi", "Electro-impulse de-icing of an aluminium skin: stripping rate and cracks (the EIDI study)")
def eidi(quick=False, threads=0):
    from ..run.driver import ensure_run

    case = _case(COARSE if quick else None)
    out = runs_dir() / ("eidi_coarse" if quick else "eidi")
    s = ensure_run(case, out, threads)
    t, strip = _history(out)
    onset = float(t[np.argmax(strip > 0)]) if np.any(strip > 0) else float("nan")
    at_pulse_end = _at(t, strip, 1.0e-3)
    checks = [
        Check("peeling onset", 1e3 * onset, SEED["onset_ms"], 0.2, "the EIDI study Fig. 8 (0.39 ms)", absolute=True,
              unit="ms"),
        Check("stripping rate at 5.75 ms", _at(t, strip, 5.75e-3), SEED["at_5_75ms"], 0.10, "the EIDI study (85.76%)",
              absolute=True),
        Check("final stripping rate (6 ms)", float(strip[-1]), SEED["final"], 0.10, "the EIDI study (86.04%)",
              absolute=True),
    ]
    fig = "figures/eidi" + ("_coarse" if quick else "") + ".png"
    _figure(out, t, strip, figure(fig), case, quick)
    sp, sk = case.bodies["ice"].spacing, case.bodies["skin"].spacing
    mats = case.materials
    itf = case.interfaces[0]
    at = f" with the skin at Δx = {1e3 * sk:g} mm and the ice at {1e3 * sp:g} mm" if quick else ""
    setup = (f"`icepd run examples/eidi_plate.toml`{at} (run folder "
             f"{out}): skin 420 x 420 x 2 mm aluminium (E = {mats['aluminium'].youngs_modulus / 1e9:g} GPa, "
             f"ρ = {mats['aluminium'].density:g}), ice 3 mm (E = {mats['ice'].youngs_modulus / 1e9:g} GPa, "
             f"ρ = {mats['ice'].density:g}, G0 = {mats['ice'].fracture_energy:g} J/m²), interface G_T = "
             f"{itf.tensile[1]:g}, G_S = {itf.shear[1]:g} J/m² (the EIDI study's calibration), edges x = 0 and y = 0 of "
             f"the skin clamped, half-sine pulse {case.loads[0].force[2] / 1e3:g} kN peak (period 2 ms, 1 ms long) "
             f"over the 60 mm circle at the centre. {'Coarse' if quick else 'Δx = 1 mm'}: {s['particles']:,} particles, "
             f"{s['bonds']:,} bonds, dt = {s['dt']:.3e} s, {s['steps']:,} steps in {s['wall_seconds']:.0f} s. "
             f"Stripping rate at the end of the pulse (1 ms): {100 * at_pulse_end:.1f}%."
             + (" The coarse spacings leave one particle layer in the skin and two in the ice, each body's "
               "thickness a whole number of its cells (at 2 mm the 3 mm ice box would round to two cells, 4 mm, "
               "which `icepd check` warns of); with `thin = true` both bend as plates, through bending pairs "
               "(docs/theory.md §6c)." if quick else ""))
    notes = ("The EIDI study's material table and pulse amplitude were lost in the text extraction, so the values are "
             "chosen, not the study's: ice E = 9 GPa (the polycrystalline value of Petrenko & Whitworth, "
             "*Physics of Ice*, 1999), ρ = 900 kg/m³, G0 = K_IC²/E = 1.1 J/m² with K_IC = 0.1 MPa·m^½ "
             "(fresh-water ice, Schulson & Duval, *Creep and Fracture of Ice*, 2009; Liu & Miller, J. Glaciol. "
             "1979); aluminium E = 70 GPa, ρ = 2700 kg/m³, kept elastic; interface G_T = 1.0 J/m², "
             "G_S = 0.5 J/m² — assumed, of the order measured for ice/aluminium interfaces by four-point-bending "
             "delamination (J. Mater. Sci. 31 (1996) 943) and by mode-I/mode-II tests (Dawood, Yavas & "
             "Bastawros, J. Appl. Mech. 2023, who find the toughness nearly mode-independent; the EIDI study's model "
             "needs G_T > G_S); adhesion *strengths* of 0.3–0.8 MPa on aluminium (Rønneberg et al., AIP Adv. 9 "
             "(2019) 055304) are not used, the model being energy-based. Pulse peak 2 kN (the `eidi_amplitude` "
             "sweep shows the sensitivity). The comparison is therefore of the shape of the history: onset "
             "during the pulse, a sharp rise while it acts, a slower rise after.")
    if not quick:
        conv, text = _convergence(t, strip)
        checks += conv
        notes += " " + text
    return setup, checks, notes, {"figure": fig}


def _convergence(t, strip):
    """The resolved run (Δx = 1 mm) against the coarse one (skin 2 mm, ice 1.5 mm: the quick variant's
    run folder): onset and stripping history over their common times, as checks and a sentence."""
    coarse = runs_dir() / "eidi_coarse" / "history.csv"
    if not coarse.exists():
        return [], "(The coarse run, `icepd validate --quick eidi`, was not found beside this one: no convergence check.)"
    c = read(coarse)
    tc, sc = c["time"], c["adhesion.stripping_rate"]
    onset = 1e3 * float(t[np.argmax(strip > 0)]) if np.any(strip > 0) else float("nan")
    onset_c = 1e3 * float(tc[np.argmax(sc > 0)]) if np.any(sc > 0) else float("nan")
    common = t[t <= tc[-1]]
    gap = np.abs(np.interp(common, t, strip) - np.interp(common, tc, sc))
    worst = float(gap.max())
    checks = [
        Check("peeling onset, Δx = 1 mm against the coarse model", onset - onset_c, 0.0, 0.05,
              "convergence (issue 24)", absolute=True, unit="ms"),
        Check("largest stripping-rate difference, Δx = 1 mm against the coarse model", worst, 0.0, 0.05,
              "convergence (issue 24)", absolute=True),
    ]

    def row(tt, ss):
        when = [w for w in (0.5e-3, 1e-3, 2e-3) if w < tt[-1] * (1 - 1e-3)] + [float(tt[-1])]
        return ", ".join(f"{100 * _at(tt, ss, w):.1f}% at {1e3 * w:.3g} ms" for w in when)

    text = (f"Two resolutions, same 2 kN pulse, both `thin = true`: Δx = 1 mm onset {onset:.3f} ms, {row(t, strip)}; "
            f"coarse (skin 2 mm, ice 1.5 mm) onset {onset_c:.3f} ms, {row(tc, sc)}; the stripping rates differ by at most "
            f"{worst:.3f} (at {1e3 * float(common[np.argmax(gap)]):.2f} ms) over {1e3 * float(common[-1]):g} ms.")
    return checks, text


def _figure(out, t, strip, path, case, quick):
    import matplotlib.image as mpimg

    from ..outputs.plots import _save, plt

    pics = sorted((Path(out) / "plots").glob("ice_damage_t*.png"))
    fig = plt.figure(figsize=(12, 7.5))
    ax = fig.add_subplot(2, 3, 1)
    ax.plot(1e3 * t, 100 * strip, label="icepd")
    ax.plot([SEED["onset_ms"], 5.75, 6.0], [0.0, 100 * SEED["at_5_75ms"], 100 * SEED["final"]], "ko",
            label="the EIDI study (onset, 5.75 ms, end)")
    ax.axvspan(0, 1.0, color="0.9", label="pulse")
    ax.set_xlabel("time (ms)")
    ax.set_ylabel("stripping rate (%)")
    ax.set_title("Ice stripping" + (" (coarse)" if quick else ""))
    ax.legend(fontsize=7)
    ax.grid(alpha=0.3)
    for k, p in enumerate(pics[:5]):
        a = fig.add_subplot(2, 3, k + 2)
        a.imshow(mpimg.imread(p))
        a.axis("off")
    fig.tight_layout()
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    _save(fig, path)


AMPLITUDES = [500.0, 1000.0, 2000.0, 4000.0, 8000.0]  # N, peak of the half sine
RESOLVED = [1000.0]  # N: the resolved model (Δx = 1 mm) at a lower amplitude than the example's 2 kN


@register("eidi_resolved", "Electro-impulse de-icing: the resolved model (Δx = 1 mm) at a lower pulse amplitude",
          quick=False)
def eidi_resolved(quick=False, threads=0):
    from ..run.driver import ensure_run

    if quick:
        raise ValueError("eidi_resolved has no quick variant (each run is ~1 h here)")
    rows = []
    for a in RESOLVED:
        out = runs_dir() / "eidi_resolved" / f"F{a:g}"
        s = ensure_run(_case(None, a), out, threads)
        t, strip = _history(out)
        coarse = runs_dir() / "eidi_amplitude" / f"F{a:g}"  # at UNIFORM: the ice 4 mm thick
        tc, sc = _history(coarse) if (coarse / "history.csv").exists() else (None, None)
        rows.append((a, s, t, strip, tc, sc))
    table = ["| peak force (N) | Δx (mm) | onset (ms) | at 1 ms | at 5.75 ms | at 6 ms | wall (s) |",
             "|---|---|---|---|---|---|---|"]
    checks = []
    for a, s, t, strip, tc, sc in rows:
        for sp, tt, ss, wall in ((1.0, t, strip, f"{s['wall_seconds']:.0f}"), (2.0, tc, sc, "—")):
            if tt is not None:
                onset = 1e3 * float(tt[np.argmax(ss > 0)]) if np.any(ss > 0) else float("nan")
                table.append(f"| {a:g} | {sp:g} | {onset:.2f} | {100 * _at(tt, ss, 1e-3):.1f}% | "
                             f"{100 * _at(tt, ss, 5.75e-3):.1f}% | {100 * float(ss[-1]):.1f}% | {wall} |")
        checks.append(Check(f"stripping rate at 5.75 ms, {a:g} N, Δx = 1 mm", _at(t, strip, 5.75e-3),
                            SEED["at_5_75ms"], 0.10, "the EIDI study (85.76%)", absolute=True))
    setup = ("examples/eidi_plate.toml at its own Δx = 1 mm with the pulse peak lowered, run to 6 ms, beside the "
             "coarse (Δx = 2 mm) run of the same amplitude from `eidi_amplitude`.\n\n" + "\n".join(table))
    return setup, checks, "", {}


FINE_END = 2.0e-3  # s: the resolved run of `eidi_convergence` (6 ms there takes ~2.5 h on 2 threads here)


@register("eidi_convergence", "Electro-impulse de-icing with thin = true: the stripping history at Δx = 1 and 2 mm",
          quick=False)
def eidi_convergence(quick=False, threads=0):
    from ..run.driver import ensure_run

    if quick:
        raise ValueError("eidi_convergence has no quick variant (its resolved run is ~1 h here)")
    coarse = runs_dir() / "eidi_coarse"  # the quick `eidi` run, reused when this build made it
    sc_ = ensure_run(_case(COARSE), coarse, threads)  # the same case as the quick `eidi`
    fine = runs_dir() / "eidi_fine_2ms"
    case = _case(None, end=FINE_END)
    s = ensure_run(case, fine, threads)
    t, strip = _history(fine)
    checks, text = _convergence(t, strip)
    setup = (f"examples/eidi_plate.toml (both bodies `thin = true`) at its own Δx = 1 mm (2 skin layers, 3 ice "
             f"layers; {s['particles']:,} particles, dt = {s['dt']:.3e} s, {s['steps']:,} steps to "
             f"{1e3 * FINE_END:g} ms in {s['wall_seconds']:.0f} s) and coarse, the skin at 2 mm and the ice at 1.5 mm "
             f"(1 skin layer, 2 ice layers, each body's thickness a whole number of cells; {sc_['particles']:,} "
             f"particles, dt = {sc_['dt']:.3e} s, "
             f"{sc_['steps']:,} steps to 6 ms in {sc_['wall_seconds']:.0f} s), the same 2 kN pulse. The skin and the "
             "ice bend as plates at both: layer weights at 3 layers, bending pairs at 1-2 (docs/theory.md §6b, "
             f"§6c). The resolved run stops at {1e3 * FINE_END:g} ms (the pulse and the first millisecond after "
             "it), as 6 ms would take about 2.5 h on 2 threads here. " + text)
    fig = "figures/eidi_convergence.png"
    _convergence_plot(t, strip, coarse, figure(fig))
    notes = ("Before `thin = true` (the example as validated until 2026-12-17: the skin's one layer without "
             "bending stiffness at Δx = 2 mm, its two layers at 0.35x the plate's at 1 mm) the two resolutions gave "
             "onset 0.20 and 0.14 ms, 28.2% and 66.7% at 1 ms, 45.0% and 99.7% at 2 ms: a difference of 0.55 at "
             "2 ms. With `thin = true` and both bodies at 2 mm (until 2026-12-24) the coarse model's 3 mm ice box "
             "rounded to two cells, 4 mm, 2.4 times as stiff in bending: onset 0.159 against 0.140 ms, 38.2% "
             "against 53.2% at 1 ms, stripping rates up to 0.155 apart (at 1.02 ms) during the pulse, about 0.01 "
             "apart at 2 ms. The run above puts the coarse ice at 1.5 mm (its 3 mm in two cells).")
    return setup, checks, notes, {"figure": fig}


def _convergence_plot(t, strip, coarse, path):
    from ..outputs.plots import _save, plt

    tc, sc = _history(coarse)
    fig, ax = plt.subplots(figsize=(6.5, 4))
    ax.plot(1e3 * t, 100 * strip, label="Δx = 1 mm (skin 2 layers, ice 3)")
    ax.plot(1e3 * tc, 100 * sc, "--", label="coarse: skin 2 mm (1 layer), ice 1.5 mm (2)")
    ax.plot([SEED["onset_ms"], 5.75, 6.0], [0.0, 100 * SEED["at_5_75ms"], 100 * SEED["final"]], "ko",
            label="the EIDI study (onset, 5.75 ms, end)")
    ax.axvspan(0, 1.0, color="0.9", label="pulse")
    ax.set_xlabel("time (ms)")
    ax.set_ylabel("stripping rate (%)")
    ax.set_title("De-icing with thin = true at two resolutions")
    ax.legend(fontsize=7)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    _save(fig, path)


@register("eidi_amplitude", "Electro-impulse de-icing: stripping rate at 6 ms against pulse amplitude (coarse)")
def eidi_amplitude(quick=False, threads=0):
    from ..run.driver import ensure_run

    amps = AMPLITUDES[1:4] if quick else AMPLITUDES
    end = 2.0e-3 if quick else 6.0e-3
    rows = []
    for a in amps:
        case = _case(UNIFORM, a, end)
        out = runs_dir() / f"eidi_amplitude{'_quick' if quick else ''}" / f"F{a:g}"
        ensure_run(case, out, threads)
        t, strip = _history(out)
        impulse = 2.0 * a * 1.0e-3 / math.pi  # ∫ F0 sin(πt/d) dt over d = 1 ms
        rows.append((a, impulse, float(strip[-1]), float(t[np.argmax(strip > 0)]) if np.any(strip > 0) else None))
    imp = np.array([r[1] for r in rows])
    rate = np.array([r[2] for r in rows])
    need = {}
    for target in (0.5, 0.8):
        above = np.flatnonzero(rate >= target)
        if len(above) and above[0] > 0:
            k = above[0]  # interpolate in log impulse between the bracketing amplitudes
            f = (target - rate[k - 1]) / (rate[k] - rate[k - 1])
            need[target] = float(np.exp(np.log(imp[k - 1]) + f * (np.log(imp[k]) - np.log(imp[k - 1]))))
        else:
            need[target] = None
    path = "figures/eidi_amplitude" + ("_quick" if quick else "") + ".png"
    _sweep_plot(imp, rate, need, figure(path), end)
    table = ["| peak force (N) | impulse (N·s) | stripping rate at end | peeling onset (ms) |", "|---|---|---|---|"]
    for a, i, r, o in rows:
        table.append(f"| {a:g} | {i:.4g} | {100 * r:.1f}% | {'—' if o is None else f'{1e3 * o:.3f}'} |")
    fmt = {k: ("not reached" if v is None else f"{v:.3g} N·s") for k, v in need.items()}
    setup = (f"examples/eidi_plate.toml at Δx = {1e3 * UNIFORM:g} mm for both bodies (its 3 mm ice box rounds to "
             f"4 mm there), the pulse peak varied, run to {1e3 * end:g} ms. Impulse needed for 50% stripping: {fmt[0.5]}; for 80%: "
             f"{fmt[0.8]} (log-linear interpolation between amplitudes).\n\n" + "\n".join(table))
    checks = [Check("stripping rate rises with the pulse amplitude (1 = monotone)",
                    float(np.all(np.diff(rate) >= -1e-9)), 1.0, 0.0, "physical expectation", absolute=True)]
    return setup, checks, "", {"figure": path}


def _sweep_plot(imp, rate, need, path, end):
    from ..outputs.plots import _save, plt

    fig, ax = plt.subplots(figsize=(6, 4))
    ax.semilogx(imp, 100 * rate, "o-")
    for target, v in need.items():
        if v is not None:
            ax.axvline(v, color="0.6", ls=":", lw=0.8)
            ax.text(v, 100 * target, f" {100 * target:.0f}%: {v:.2g} N·s", fontsize=8, va="bottom")
    from matplotlib.ticker import NullFormatter, ScalarFormatter

    ax.xaxis.set_major_formatter(ScalarFormatter())
    ax.xaxis.set_minor_formatter(NullFormatter())
    ax.set_xticks(imp, [f"{x:.2g}" for x in imp])
    ax.set_xlabel("pulse impulse (N·s)")
    ax.set_ylabel(f"stripping rate at {1e3 * end:g} ms (%)")
    ax.set_title("EIDI pulse-amplitude sweep (coarse, Δx = 2 mm)")
    ax.grid(alpha=0.3, which="both")
    fig.tight_layout()
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    _save(fig, path)
