"""Level ice on water: the icebreaker of examples/icebreaker_floating.toml against Lindqvist (1989) and
Riska et al. (1997) (icepd.ice_resistance), at a thickness and speed. The sheet is `layers` thick
(Δx = h/layers) with `thin = true` and `flexural_strength`; its sides and far edge are far-field
springs scaled with Δx (docs/case-format.md)."""
from __future__ import annotations

import copy
import math

import numpy as np

from ..case import from_dict, load
from ..outputs.history import read
from ..ice_resistance import hull as hull_of, lindqvist, riska
from ..validate import Check, figure, register, runs_dir
from .structures import EXAMPLES
from .water import breaking_deflection

EXAMPLE = EXAMPLES / "icebreaker_floating.toml"
RHO_I, RHO_W, G = 900.0, 1025.0, 9.81  # the example's ice, sea water and gravity


def level_ice_case(h=1.0, speed=2.572, end=None, layers=3, length=None, width=None, edges="spring"):
    """The example at thickness `h` and speed `speed`: Δx = h/layers, the sheet at rest (base at
    −ρ_i h/ρ_w), `length` long (the example's 100 m by default) and `width` wide about the hull's
    path (68 m), each edge's region the outermost column, held by a far-field spring (`k = E/(L w)`
    and `c = ρ c_L/w` with w = Δx and L = 34 m as in the example) or, with `edges = "fixed"`, fixed
    in the plane."""
    case = load(EXAMPLE)
    raw = copy.deepcopy(case.raw)
    sp = h / layers
    body = raw["bodies"]["sheet"]
    body["spacing"] = sp
    box = body["shape"]["box"]
    box["min"][2], box["max"][2] = -RHO_I / RHO_W * h, (1 - RHO_I / RHO_W) * h
    if length is not None:
        box["max"][0] = length
    if width is not None:
        box["min"][1], box["max"][1] = -0.5 * width, 0.5 * width
    m = raw["materials"]["ice"]
    e, rho = m["youngs_modulus"], m["density"]
    k, c = e / (34.0 * sp), rho * math.sqrt(e / rho) / sp
    lo, hi = box["min"], box["max"]
    for b in raw["boundaries"]:
        r = b["region"]["box"]
        r["max"][0] = hi[0] + 1.0
        r["min"][1], r["max"][1] = lo[1] - 1.0, hi[1] + 1.0
        if b["name"] == "port_edge":
            r["min"][1] = hi[1] - sp
        elif b["name"] == "starboard_edge":
            r["max"][1] = lo[1] + sp
        else:
            r["min"][0] = hi[0] - sp
        if edges == "fixed":
            b.pop("spring")
            b["fixed"] = ["x", "y"]
        else:
            b["spring"] = {"stiffness": [k, k, 0.0], "damping": [c, c, 0.0]}
    raw["structures"]["hull"]["velocity"][0] = speed
    if end is not None:
        raw["time"]["end"] = end
    raw["title"] = raw["title"].replace("h = 1 m, 2.572 m/s", f"h = {h:g} m, {speed:g} m/s")
    return from_dict(raw, EXAMPLE)


def _folder(h, speed):
    return runs_dir() / f"icebreaker_water_h{h:g}_v{speed:g}"


def resistance(hist, window):
    """Mean resistance −fx, vertical load fz and their ratio over `window` (s) from a run's
    interval means (history.csv `hull.mean_*`, as `read` gives them), and the mean buoyancy of the ice
    pushed under, `ρ_w g ΔV` with ΔV the sheet's submerged volume beyond its start (docs/theory.md §13c)."""
    t = hist["time"]
    w = (t >= window[0]) & (t <= window[1])
    r, z = -float(hist["hull.mean_fx"][w].mean()), float(hist["hull.mean_fz"][w].mean())
    vol = hist["sheet.submerged_volume"]
    return {"resistance": r, "vertical": z, "ratio": z / r, "buoyancy": RHO_W * G * float((vol[w] - vol[0]).mean())}


def sag_ahead(folder, window, reach=6.0, half_width=3.0, damage=0.2):
    """How far the bow bends the sheet before it breaks: over the frames of the run in `folder` within
    `window` (s), the largest downward displacement (m, positive down) of intact ice (damage under
    `damage`) whose reference position lies up to `reach` ahead of the stem and within `half_width` of
    the hull's centreline, and the number of frames with no intact ice there. The stem starts at
    x = −1 m and sails at SPEED."""
    from ..outputs.frames import read_frames

    worst, none = None, 0
    for fr in read_frames(folder):
        if not window[0] <= fr.time <= window[1]:
            continue
        u, d = np.asarray(fr.fields["displacement"]), np.asarray(fr.fields["damage"])
        x0 = np.asarray(fr.points) - u
        stem = -1.0 + SPEED * fr.time
        sel = (x0[:, 0] > stem) & (x0[:, 0] < stem + reach) & (np.abs(x0[:, 1]) < half_width) & (d < damage)
        if sel.any():
            sag = -float(u[sel, 2].min())
            worst = sag if worst is None else max(worst, sag)
        else:
            none += 1
    return worst, none


def _stem_near_far_edge(length, speed):
    """When the stem (starting at x = −1 m) is 25 m from the far edge of a sheet `length` long."""
    return (length - 25.0 + 1.0) / speed


# The sheet is long enough for the whole hull to sail into it (the submersion term of Lindqvist's
# formula is the broken ice along the bottom, 0.7 L of it), at two layers (Δx = h/2) to afford it.
H, SPEED, LAYERS, LENGTH = 2.0, 2.572, 2, 250.0
NOISE_SAFETY = 0.69  # icebreaker_water_sensitivity's perturbed run: the time step 1.4% shorter


@register("icebreaker_water", "Icebreaker in level ice on water: mean resistance against Lindqvist and Riska",
          quick=False)
def icebreaker_water(quick=False, threads=0):
    return _level_ice("icebreaker_water", SPEED, threads)


@register("icebreaker_water_fast", "Icebreaker in level ice on water at 4 m/s: mean resistance against Lindqvist "
          "and Riska", quick=False)
def icebreaker_water_fast(quick=False, threads=0):
    return _level_ice("icebreaker_water_fast", 4.0, threads)


@register("icebreaker_water_sensitivity", "Icebreaker in level ice on water: the bow's resistance against the "
          "sheet's edge condition, width and length", quick=False)
def icebreaker_water_sensitivity(quick=False, threads=0):
    """The bow sailing into a 100 m sheet (h = 2 m, 2 layers, 2.572 m/s) with spring edges, fixed
    edges, a sheet twice as wide and one twice as long: the mean resistance from 10 s to the stem 25 m
    from the 100 m sheet's far edge (125 m from the long sheet's)."""

    length, end, window = _bow_window()
    example = load(EXAMPLE).raw
    width = example["bodies"]["sheet"]["shape"]["box"]["max"][1] * 2
    t_bow = (hull_of(**example["structures"]["hull"]["shape"]["hull"]).bow_length + 1.0) / SPEED
    variants = [("spring edges", width, length, "spring"), ("fixed edges", width, length, "fixed"),
                ("spring edges, twice as wide", 2 * width, length, "spring"),
                ("fixed edges, twice as wide", 2 * width, length, "fixed"),
                ("spring edges, twice as long", width, 2 * length, "spring"),
                ("fixed edges, twice as long", width, 2 * length, "fixed"),
                (f"spring edges, time.safety {NOISE_SAFETY:g} (the noise floor)", width, length, "spring")]
    rows, means = [], []
    for label, w, ln, edges in variants:
        case = level_ice_case(H, SPEED, end=round(end + 0.5, 1), layers=LAYERS, length=ln, width=w, edges=edges)
        folder = runs_dir() / (f"icebreaker_water_sensitivity_{edges}_w{w:g}" + (f"_l{ln:g}" if ln != length else ""))
        if "noise" in label:  # the same sheet at a 1.4% shorter step: how far the breaking's chaos moves the mean
            raw = copy.deepcopy(case.raw)
            raw["time"]["safety"] = NOISE_SAFETY
            case, folder = from_dict(raw, case.path), folder.with_name(folder.name + f"_s{NOISE_SAFETY:g}")
        s, res = _bow_run(case, folder, threads)
        means.append(res["resistance"])
        rows.append(f"| {label} | {w:g} | {ln:g} | {s['particles']:,} | {res['resistance'] / 1e3:.0f} | "
                    f"{res['resistance'] / means[0]:.3f} | {res['vertical'] / 1e3:.0f} | {s['wall_seconds'] / 60:.0f} |")
    span = f"({window[0]:.0f}–{window[1]:.1f} s)"
    checks = [Check(f"mean resistance with {variants[k][0]} / with spring edges {span}",
                    means[k] / means[0], 1.0, 0.05, "issue 25: under 5% change") for k in (1, 2, 4)]
    checks.append(Check(f"mean resistance with fixed edges / with spring edges, both twice as wide {span}",
                        means[3] / means[2], 1.0, 0.05, "issue 25: under 5% change"))
    checks.append(Check(f"mean resistance with fixed edges / with spring edges, both twice as long {span}",
                        means[5] / means[4], 1.0, 0.05, "issue 25: under 5% change"))
    setup = (f"`examples/icebreaker_floating.toml` at h = {H:g} m (Δx = {H / LAYERS:g} m, {LAYERS} layers, "
             f"`thin = true`) at {SPEED:g} m/s into a {length:g} m long sheet floating at rest, its sides and far "
             f"edge held by far-field springs (as `icebreaker_water`) or fixed in the plane instead, each also "
             f"with the sheet twice as wide and twice as long. The mean resistance is over {window[0]:.0f}–{window[1]:.1f} s, "
             f"the bow sailing in (the whole bow is in the ice from {t_bow:.1f} s) until the stem is 25 m from the "
             f"{length:g} m sheet's far edge (125 m from the long sheet's): a measure of the bow's breaking, not of "
             f"the whole hull's steady state (`icebreaker_water`, 250 m).\n\n"
             f"| edges | width (m) | length (m) | particles | mean resistance (kN) | / spring edges, {width:g} x {length:g} m "
             "| mean vertical load (kN) | wall (min) |\n|---|---|---|---|---|---|---|---|\n" + "\n".join(rows))
    spring = max(abs(means[2] / means[0] - 1), abs(means[4] / means[0] - 1))
    fixed = [means[1] / means[0], means[3] / means[2], means[5] / means[4]]
    notes = (f"With spring edges the mean moves by at most {100 * spring:.1f}% for a sheet twice as wide or twice as "
             f"long; fixed over spring edges is {fixed[0]:.3f} with the {length:g} m sheet, {fixed[1]:.3f} with the "
             f"wide one and {fixed[2]:.3f} with the long one. The noise floor of a mean over this window: the same "
             f"case at time.safety {NOISE_SAFETY:g} instead of 0.7 (the breaking pattern then differs in its details) "
             f"gives {means[6] / means[0]:.3f} of it.")
    return setup, checks, notes, {"means": means}


@register("icebreaker_water_resolution", "Icebreaker in level ice on water: the bow's resistance at two and "
          "three layers through the sheet", quick=False)
def icebreaker_water_resolution(quick=False, threads=0):
    """icebreaker_water_sensitivity's spring-edged 100 m sheet (h = 2 m, 2.572 m/s) at Δx = h/2 and one
    step finer, h/3: the mean resistance and vertical load over the same window."""

    length, end, window = _bow_window()
    rows, res, how = [], [], []
    for layers in (LAYERS, LAYERS + 1):
        folder = runs_dir() / f"icebreaker_water_resolution_{layers}"
        s, r = _bow_run(resolution_case(layers), folder, threads)
        res.append(r)
        rows.append(f"| {layers} | {H / layers:.3f} | {s['particles']:,} | {s['steps']:,} | {r['resistance'] / 1e3:.0f} | "
                    f"{r['resistance'] / res[0]['resistance']:.3f} | {r['vertical'] / 1e3:.0f} | "
                    f"{r['vertical'] / res[0]['vertical']:.3f} | {s['wall_seconds'] / 60:.0f} |")
        how.append(_pushed_under_row(layers, s, r, folder, window))
    span = f"({window[0]:.0f}–{window[1]:.1f} s)"
    checks = _step_checks(res[0], res[1], f" {span}")
    setup = (f"`examples/icebreaker_floating.toml` at h = {H:g} m, {SPEED:g} m/s, into a {length:g} m long sheet "
             f"floating at rest with spring edges (as the first row of `icebreaker_water_sensitivity`), at "
             f"{LAYERS} and {LAYERS + 1} layers through the thickness (`thin = true`; the far-field springs scale "
             f"with Δx as in `level_ice_case`). Means over {window[0]:.0f}–{window[1]:.1f} s.\n\n"
             "| layers | Δx (m) | particles | steps | mean resistance (kN) | / coarse | mean vertical load (kN) "
             "| / coarse | wall (min) |\n|---|---|---|---|---|---|---|---|---|\n" + "\n".join(rows)
             + "\n\nWhere the load comes from and how the sheet breaks: " + _pushed_under() + "\n\n" + _pushed_under_table(how))
    return setup, checks, _resolution_notes(res), {"resistance": [r["resistance"] for r in res],
                                                   "vertical": [r["vertical"] for r in res],
                                                   "buoyancy": [r["buoyancy"] for r in res]}


def _pushed_under():
    """What the columns of `_pushed_under_table` are."""
    sigma = load(EXAMPLE).raw["materials"]["ice"]["flexural_strength"]
    return ("the buoyancy of the ice pushed under is `ρ_w g ΔV`, ΔV the sheet's submerged volume beyond its start "
            "(history.csv `sheet.submerged_volume`), averaged over the window; the vertical load less it is what the "
            "water's drag and the ice's inertia add. The last two columns are from the run's end (fragments.csv) and "
            "its frames (every 2 s): the share of the sheet in one-particle fragments, and the largest downward "
            "displacement over the window of intact ice (damage < 0.2) up to 6 m ahead of the stem and 3 m either "
            "side of the centreline, how far the bow bends the sheet before it breaks it (a beam on the water's "
            "foundation breaks at an edge deflection of "
            f"{1e3 * breaking_deflection(H, sigma):.0f} mm at this h and strength, `water_strip_break`).")


def _pushed_under_row(label, s, r, folder, window):
    """A row of `_pushed_under_table` for the run in `folder` with summary `s` and bow-window means `r`."""
    share, (sag, none) = single_particle_share(s), sag_ahead(folder, window)
    said = "no intact ice" if sag is None else f"{sag:.3f}"
    if sag is not None and none:
        said += f" ({none} frame{'s' * (none > 1)} without intact ice)"
    return (f"| {label} | {r['vertical'] / 1e3:.0f} | {r['buoyancy'] / 1e3:.0f} | {(r['vertical'] - r['buoyancy']) / 1e3:.0f} | "
            f"{r['resistance'] / r['vertical']:.3f} | " + ("" if share is None else f"{100 * share:.0f}%") + f" | {said} |")


def _pushed_under_table(rows, first="layers"):
    return (f"| {first} | mean vertical load (kN) | buoyancy of the ice pushed under (kN) | vertical − buoyancy (kN) | "
            "resistance / vertical | one-particle fragments | largest sag of intact ice ahead of the stem (m) |\n"
            "|---|---|---|---|---|---|---|\n" + "\n".join(rows))


@register("icebreaker_water_strength", "Icebreaker in level ice on water: the bow's resistance with the flexural "
          "strength held at the face, at two and three layers", quick=False)
def icebreaker_water_strength(quick=False, threads=0):
    """Whether the resolution trend of icebreaker_water_resolution is the in-plane strength's:
    `flexural_failure = "outer_layer"` gives s0 = (σ_f/E)(1 − 1/n), so the in-plane tensile and
    compressive strengths grow with the layer count n; `"surface"` holds every bond at σ_f/E and the
    outermost layer's at the face (docs/theory.md §6b), so both are the same at any n. The 2-layer
    sheet with each, and the 3-layer sheet held at the face."""
    length, _, window = _bow_window()
    variants = [(LAYERS, "outer_layer"), (LAYERS, "surface"), (LAYERS + 1, "surface")]
    rows, res = _strength_runs(variants, threads)
    span = f"({window[0]:.0f}–{window[1]:.1f} s)"
    checks = _step_checks(res[1], res[2], f", both held at the face {span}")
    setup = (f"The sheet of `icebreaker_water_resolution` (h = {H:g} m, {SPEED:g} m/s, {length:g} m long, spring "
             "edges, `flexural_strength = 0.5 MPa`) with the flexural strength held in the outermost layer "
             "(`flexural_failure = \"outer_layer\"`, the default: s0 = (σ_f/E)(1 − 1/n), so the in-plane "
             "strengths grow with the layer count n) or at the face (`\"surface\"`: s0 = σ_f/E, the outermost "
             "layer's bonds on their stretch extrapolated to the face; docs/theory.md §6b). Strengths as "
             f"`icepd check` gives them. Means over {window[0]:.0f}–{window[1]:.1f} s.\n\n" + _strength_table(rows))
    ref, beside = _resolution_means(window, "Held in the outer layer")
    notes = (f"At {LAYERS} layers, holding the strength at the face changes the mean resistance by "
             f"{_pct(res[1]['resistance'], res[0]['resistance'])} (the in-plane strengths {LAYERS / (LAYERS - 1):.2g} "
             f"times the outer layer's). Held at the face, from {LAYERS} to {LAYERS + 1} layers the mean resistance "
             f"changes by {_pct(res[2]['resistance'], res[1]['resistance'])} and the vertical load by "
             f"{_pct(res[2]['vertical'], res[1]['vertical'])}." + beside)
    return setup, checks, notes, {"resistance": [r["resistance"] for r in res],
                                  "vertical": [r["vertical"] for r in res], "outer_layer_runs": ref}


@register("icebreaker_water_drag", "Icebreaker in level ice on water: the bow's resistance at two and three "
          "layers without the water's drag", quick=False)
def icebreaker_water_drag(quick=False, threads=0):
    """Whether the resolution trend of icebreaker_water_resolution is the drag's: the drag acts on each
    particle's exposed faces (docs/theory.md §13b), so broken ice of one-particle pieces has an
    exposed area per volume of 6/Δx and more drag at a finer Δx. The 2- and 3-layer sheets with
    `drag_coefficient = 0`."""

    length, _, window = _bow_window()
    rows, res, how = [], [], []
    for layers in (LAYERS, LAYERS + 1):
        raw = copy.deepcopy(resolution_case(layers).raw)
        raw["water"]["drag_coefficient"] = 0.0
        folder = runs_dir() / f"icebreaker_water_drag_{layers}"
        s, r = _bow_run(from_dict(raw, EXAMPLE), folder, threads)
        res.append(r)
        rows.append(f"| {layers} | {s['particles']:,} | {r['resistance'] / 1e3:.0f} | {r['vertical'] / 1e3:.0f} | "
                    f"{s['wall_seconds'] / 60:.0f} |")
        how.append(_pushed_under_row(layers, s, r, folder, window))
    span = f"({window[0]:.0f}–{window[1]:.1f} s)"
    checks = _step_checks(res[0], res[1], f", without drag {span}")
    setup = (f"The sheet of `icebreaker_water_resolution` (h = {H:g} m, {SPEED:g} m/s, {length:g} m long, spring "
             f"edges) with `[water] drag_coefficient = 0` (1.05 per exposed face by default), at {LAYERS} and "
             f"{LAYERS + 1} layers. Means over {window[0]:.0f}–{window[1]:.1f} s.\n\n"
             "| layers | particles | mean resistance (kN) | mean vertical load (kN) | wall (min) |\n"
             "|---|---|---|---|---|\n" + "\n".join(rows)
             + "\n\nWhere the load comes from (as in `icebreaker_water_resolution`): " + _pushed_under() + "\n\n"
             + _pushed_under_table(how))
    notes = (f"Without drag, from {LAYERS} to {LAYERS + 1} layers the mean resistance changes by "
             f"{_pct(res[1]['resistance'], res[0]['resistance'])} and the vertical load by "
             f"{_pct(res[1]['vertical'], res[0]['vertical'])}.")
    ref, beside = _resolution_means(window, "With the default drag")
    notes += beside
    return setup, checks, notes, {"resistance": [r["resistance"] for r in res],
                                  "vertical": [r["vertical"] for r in res], "with_drag": ref}


def single_particle_share(summary):
    """The share of the sheet that a run ends with in one-particle fragments, from its summary's
    fragment statistics (the sheet's particles all have one volume), or None where it has none."""
    frag = (summary.get("fragments") or {}).get("sheet")
    return frag["single_particles"] / summary["bodies"]["sheet"]["particles"] if frag else None


def fragments_case(layers):
    """`resolution_case(layers)` without contact between fragments (`[contact] short_range = false`)."""
    raw = copy.deepcopy(resolution_case(layers).raw)
    raw["contact"] = {"short_range": False}
    return from_dict(raw, EXAMPLE)


@register("icebreaker_water_fragments", "Icebreaker in level ice on water: the bow's resistance without contact "
          "between fragments, at two and three layers", quick=False)
def icebreaker_water_fragments(quick=False, threads=0):
    """How much of the bow's load, and of its resolution trend, the contact between fragments carries:
    the sheets of icebreaker_water_resolution (granular fragment contact, restitution and friction 0.3:
    docs/theory.md §14) beside the same sheets with `short_range = false`, where broken pieces pass
    through one another and through the sheet and only the hull and the water act on them."""
    length, _, window = _bow_window()
    rows, res, how = [], {}, []
    for name in ("granular", "none"):
        for layers in (LAYERS, LAYERS + 1):
            if name == "granular":
                folder, case = runs_dir() / f"icebreaker_water_resolution_{layers}", resolution_case(layers)
            else:
                folder, case = runs_dir() / f"icebreaker_water_fragments_{layers}", fragments_case(layers)
            s, r = _bow_run(case, folder, threads)
            res[name, layers] = r
            rows.append(f"| {name} | {layers} | {s['particles']:,} | {r['resistance'] / 1e3:.0f} | "
                        f"{r['resistance'] / res['granular', layers]['resistance']:.3f} | {r['vertical'] / 1e3:.0f} | "
                        f"{s['wall_seconds'] / 60:.0f} |")
            how.append(_pushed_under_row(f"{layers}, {name}", s, r, folder, window))
    span = f"({window[0]:.0f}–{window[1]:.1f} s)"
    checks = _step_checks(res["none", LAYERS], res["none", LAYERS + 1], f", no fragment contact {span}")
    setup = (f"The sheet of `icebreaker_water_resolution` (h = {H:g} m, {SPEED:g} m/s, {length:g} m long, spring "
             f"edges) at {LAYERS} and {LAYERS + 1} layers, with the example's granular contact between fragments and "
             "between fragments and the sheet (`[contact] restitution = 0.3, friction = 0.3`, docs/theory.md §14; "
             "the runs of `icebreaker_water_resolution`) and with none (`short_range = false`: broken pieces pass "
             "through one another and through the sheet; the hull's contact is the same). Means over "
             f"{window[0]:.0f}–{window[1]:.1f} s.\n\n"
             "| fragment contact | layers | particles | mean resistance (kN) | / granular | mean vertical load (kN) "
             "| wall (min) |\n|---|---|---|---|---|---|---|\n" + "\n".join(rows)
             + "\n\nWhere the load comes from (as in `icebreaker_water_resolution`): " + _pushed_under() + "\n\n"
             + _pushed_under_table(how, "layers, fragment contact"))
    notes = " ".join(
        f"{'With granular' if name == 'granular' else 'Without'} fragment contact, from {LAYERS} to {LAYERS + 1} "
        "layers the mean resistance changes by "
        f"{_pct(res[name, LAYERS + 1]['resistance'], res[name, LAYERS]['resistance'])} and the vertical load by "
        f"{_pct(res[name, LAYERS + 1]['vertical'], res[name, LAYERS]['vertical'])}." for name in ("granular", "none"))
    return setup, checks, notes, {f"{name}_{layers}": res[name, layers]["resistance"]
                                  for name in ("granular", "none") for layers in (LAYERS, LAYERS + 1)}


@register("icebreaker_water_contact", "Icebreaker in level ice on water: the bow's resistance against the hull's "
          "contact penalty", quick=False)
def icebreaker_water_contact(quick=False, threads=0):
    """The 2-layer sheet of icebreaker_water_resolution with the hull's contact stiffness at 0.5, 1 and
    2 times the automatic one (docs/case-format.md `contact_stiffness`)."""
    from ..model import build

    length, _, window = _bow_window()
    k = build(resolution_case(LAYERS), threads).contact_stiffness["hull"][0]
    rows, res = [], []
    for scale in CONTACT_SCALES:
        folder = runs_dir() / f"icebreaker_water_contact_{scale:g}"
        s, r = _bow_run(contact_case(scale, k), folder, threads)
        res.append(r)
        rows.append(f"| {scale:g} | {scale * k:.4g} | {s['dt']:.4g} | {r['resistance'] / 1e3:.0f} | "
                    f"{r['vertical'] / 1e3:.0f} | {s['wall_seconds'] / 60:.0f} |")
    mid = CONTACT_SCALES.index(1.0)
    span = f"({window[0]:.0f}–{window[1]:.1f} s)"
    checks = [Check(f"mean resistance with the contact stiffness x{scale:g} / x1 {span}",
                    res[i]["resistance"] / res[mid]["resistance"], 1.0, 0.05,
                    "issue 26: loads that the contact penalty does not decide (under 5%)")
              for i, scale in enumerate(CONTACT_SCALES) if scale != 1.0]
    setup = (f"The sheet of `icebreaker_water_resolution` at {LAYERS} layers (h = {H:g} m, {SPEED:g} m/s, "
             f"{length:g} m long, spring edges) with the hull's `contact_stiffness` at "
             + ", ".join(f"{x:g}" for x in CONTACT_SCALES) + f" times the automatic {k:.4g} N/m (the time step "
             f"follows the stiffer penalty). Means over {window[0]:.0f}–{window[1]:.1f} s.\n\n"
             "| scale | contact stiffness (N/m) | dt (s) | mean resistance (kN) | mean vertical load (kN) | wall (min) |\n"
             "|---|---|---|---|---|---|\n" + "\n".join(rows))
    notes = ("Against the automatic penalty: " + ", ".join(
        f"x{scale:g} {_pct(res[i]['resistance'], res[mid]['resistance'])} in resistance and "
        f"{_pct(res[i]['vertical'], res[mid]['vertical'])} in vertical load"
        for i, scale in enumerate(CONTACT_SCALES) if scale != 1.0) + ".")
    return setup, checks, notes, {"resistance": [r["resistance"] for r in res],
                                  "vertical": [r["vertical"] for r in res], "stiffness": k}


CONTACT_SCALES = (0.5, 1.0, 2.0)


def contact_case(scale, k):
    """The 2-layer case of icebreaker_water_contact with the hull's contact stiffness `scale` x `k`
    (k the automatic one; scale 1 keeps "auto")."""
    raw = copy.deepcopy(resolution_case(LAYERS).raw)
    if scale != 1.0:
        raw["structures"]["hull"]["contact_stiffness"] = scale * k
    return from_dict(raw, EXAMPLE)


def _strength_runs(variants, threads):
    """The runs of `strength_case` for each (layers, rule): their table rows and bow-window means."""

    rows, res = [], []
    for layers, rule in variants:
        name = f"icebreaker_water_strength_{layers}_{rule}"
        s, r = _bow_run(strength_case(layers, rule), runs_dir() / name, threads)
        res.append(r)
        st = s["bodies"]["sheet"]["strength"]
        rows.append(f"| {layers} | `{rule}` | {st['tensile'] / 1e6:.3f} | {st['compressive'] / 1e6:.2f} | "
                    f"{st['flexural'] / 1e6:.2f} | {s['particles']:,} | {r['resistance'] / 1e3:.0f} | "
                    f"{r['vertical'] / 1e3:.0f} | {s['wall_seconds'] / 60:.0f} |")
    return rows, res


def _strength_table(rows):
    return ("| layers | flexural_failure | tensile (MPa) | compressive (MPa) | flexural (MPa) | particles | "
            "mean resistance (kN) | mean vertical load (kN) | wall (min) |\n"
            "|---|---|---|---|---|---|---|---|---|\n" + "\n".join(rows))


def _pct(a, b):
    return f"{100 * (a / b - 1):+.1f}%"


def strength_case(layers, rule):
    """The case of icebreaker_water_strength: `resolution_case(layers)` with `flexural_failure = rule`."""
    raw = copy.deepcopy(resolution_case(layers).raw)
    raw["materials"]["ice"]["flexural_failure"] = rule
    return from_dict(raw, EXAMPLE)


def _resolution_means(window, label):
    """Per layer count, the mean resistance over `window` of icebreaker_water_resolution's runs that
    are finished in the same runs folder (none elsewhere), and a sentence that gives them after `label`
    ("" for none)."""
    out = {}
    for n in (LAYERS, LAYERS + 1):
        folder = runs_dir() / f"icebreaker_water_resolution_{n}"
        if _completed(folder):
            out[n] = resistance(read(folder / "history.csv"), window)["resistance"]
    said = ", ".join(f"{n} layers {r / 1e3:.0f} kN" for n, r in out.items())
    return out, (f" {label} (icebreaker_water_resolution, the same runs folder): {said}." if out else "")


def _completed(folder):
    """Whether `folder` holds a finished run (its summary says so)."""
    import json
    try:
        return json.loads((folder / "summary.json").read_text()).get("status") == "completed"
    except (OSError, ValueError):
        return False


def resolution_case(layers):
    """The case of icebreaker_water_resolution at `layers` layers through the sheet."""
    length, end, _ = _bow_window()
    return level_ice_case(H, SPEED, end=round(end + 0.5, 1), layers=layers, length=length)


def _step_checks(coarse, fine, how):
    """Issue 25's one step of resolution, LAYERS to LAYERS + 1: the mean resistance and vertical load of
    `fine` over `coarse` (bow-window means) within 5%; `how` ends each label (" (10–29.5 s)", ", without drag (...)")."""
    return [Check(f"mean {label} at {LAYERS + 1} layers / at {LAYERS} layers{how}", fine[k] / coarse[k],
                  1.0, 0.05, "issue 25: under 5% change for one step of resolution")
            for k, label in (("resistance", "resistance"), ("vertical", "vertical load"))]


def _resolution_notes(res):
    r, z = (res[1][k] / res[0][k] for k in ("resistance", "vertical"))
    return (f"One step finer, the mean resistance changes by {100 * (r - 1):+.1f}% and the vertical load by "
            f"{100 * (z - 1):+.1f}%. The breaking's details alone move such a mean by a few percent (the noise-floor "
            "row of `icebreaker_water_sensitivity`, the same sheet at a 1.4% shorter step). "
            + ("Both are within the 5% the issue asks." if max(abs(r - 1), abs(z - 1)) < 0.05 else
               f"Beyond 5%, the {LAYERS}-layer sheet is not yet a converged answer; a third resolution (4 layers, "
               "about 3x the cost of the 3-layer run) would say how far it is."))


def _bow_run(case, folder, threads):
    """The finished run of `case` in `folder` (ensure_run: reused, resumed or started) and its means
    over the bow window (`resistance`)."""
    from ..run.driver import ensure_run

    s = ensure_run(case, folder, threads)
    return s, resistance(read(folder / "history.csv"), _bow_window()[2])


def _bow_window(length=100.0):
    """The bow-window validations' sheet length, end time and averaging window: from 10 s until the
    stem is 25 m from the far edge of a `length` long sheet."""
    end = _stem_near_far_edge(length, SPEED)
    return length, end, (10.0, end)


def _level_ice(name, speed, threads):
    """The validation at `speed` (m/s): the whole-hull and bow-window means against Lindqvist."""
    from ..run.driver import ensure_run

    h = H
    hl = hull_of(**load(EXAMPLE).raw["structures"]["hull"]["shape"]["hull"])  # level_ice_case keeps it
    # the stern passes the sheet's near edge (x = 0; the stem starts at x = -1) at t_hull; the stem is
    # 25 m from the far edge at t_far, where the run ends; the bow (l_b + 1 m of approach) is in the
    # ice from t_bow, its first 10 s compared with Lindqvist's breaking part
    t_hull, t_far = hl.length / speed, _stem_near_far_edge(LENGTH, speed)
    t_bow = (hl.bow_length + 1.0) / speed
    window, bow_window = (t_hull, t_far), (t_bow, min(t_bow + 10.0, t_hull))
    case = level_ice_case(h, speed, end=round(t_far + 0.5, 1), layers=LAYERS, length=LENGTH)
    folder = _folder(h, speed)
    s = ensure_run(case, folder, threads)
    mat = case.materials["ice"]
    mu = case.structures["hull"].friction
    lq = lindqvist(hl, h, speed, flexural_strength=mat.flexural_strength, friction=mu,
                   youngs_modulus=mat.youngs_modulus)
    rk = riska(hl, h, speed)
    hist = read(folder / "history.csv")
    res, bow = resistance(hist, window), resistance(hist, bow_window)
    checks = [Check(f"mean resistance / Lindqvist total, h = {h:g} m, {speed:g} m/s ({window[0]:.0f}–{window[1]:.0f} s, "
                    "the whole hull in the ice)",
                    res["resistance"] / lq.total, 1.0, 0.30, "Lindqvist (1989), this hull's dimensions and angles"),
              Check(f"mean resistance with only the bow in the ice ({bow_window[0]:.0f}–{bow_window[1]:.0f} s) / "
                    "Lindqvist breaking (crushing and bending with speed factor)",
                    bow["resistance"] / lq.breaking, 1.0, 0.30, "Lindqvist (1989): the bow's share")]
    t = hist["time"]
    cum = [(b - 8.0, b, -float(hist["hull.mean_fx"][(t >= b - 8.0) & (t < b)].mean()))
           for b in np.arange(8.0, case.end + 1e-9, 8.0)]  # whole spans only
    width = case.bodies["sheet"].shape.params[4] - case.bodies["sheet"].shape.params[1]
    setup = (f"`icepd validate {name}` runs `examples/icebreaker_floating.toml` at h = {h:g} m (Δx = "
             f"{h / LAYERS:.3f} m, {LAYERS} layers, `thin = true`, σ_f = {mat.flexural_strength / 1e6:g} MPa, E = "
             f"{mat.youngs_modulus / 1e9:g} GPa, μ = {mu:g}) at {speed:g} m/s into a {LENGTH:g} m x {width:g} m sheet "
             f"floating at rest in sea water, its sides and far edge held by far-field springs (run folder {folder.name} in the runs folder: "
             f"{s['particles']:,} particles, {s['steps']:,} steps, {s['wall_seconds'] / 60:.0f} min). The sheet is "
             f"long enough for the whole hull ({hl.length:g} m) to sail into it: the mean is over "
             f"{window[0]:.1f}–{window[1]:.1f} s, from the stern passing the sheet's edge to the stem 25 m from the "
             f"far edge. The bow alone (bow length {hl.bow_length:.1f} m) is in the ice over "
             f"{t_bow:.1f}–{t_hull:.1f} s; its first 10 s are compared with Lindqvist's breaking part.\n\n"
             f"| quantity | icepd, whole hull | icepd, bow | Lindqvist | Riska |\n|---|---|---|---|---|\n"
             f"| mean resistance (kN) | {res['resistance'] / 1e3:.0f} | {bow['resistance'] / 1e3:.0f} | "
             f"{lq.total / 1e3:.0f} | {rk / 1e3:.0f} |\n"
             f"| breaking: crushing + bending x speed factor (kN) | | | {lq.breaking / 1e3:.0f} | |\n"
             f"| submersion x speed factor (kN) | | | {lq.submersion_at_speed / 1e3:.0f} | |\n"
             f"| mean vertical load (kN) | {res['vertical'] / 1e3:.0f} | {bow['vertical'] / 1e3:.0f} | | |\n"
             f"| vertical / horizontal | {res['ratio']:.2f} | {bow['ratio']:.2f} | | |\n\n"
             "Mean resistance over 8 s spans (kN): "
             + ", ".join(f"{a:.0f}–{b:.0f} s {r / 1e3:.0f}" for a, b, r in cum) + "."
             f"\n\n![icebreaker on water](figures/{name}.png)")
    _plot(hist, folder, lq, window, bow_window, figure(f"figures/{name}.png"))
    return setup, checks, "", {"results": res, "bow": bow,
                               "lindqvist": lq.total, "lindqvist_breaking": lq.breaking, "riska": rk}


def _plot(hist, folder, lq, window, bow, path):
    """The resistance against time beside Lindqvist's total and breaking part, the two windows
    shaded, and the sheet's damage seen from above at the end."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from ..outputs.frames import read_frames

    fig, axs = plt.subplots(1, 2, figsize=(11, 3.8), gridspec_kw={"width_ratios": [1, 1.4]})
    t = hist["time"]
    ax = axs[0]
    ax.plot(t, -hist["hull.mean_fx"] / 1e6, lw=0.8, label="icepd, resistance")
    ax.plot(t, hist["hull.mean_fz"] / 1e6, lw=0.6, color="C7", label="icepd, vertical")
    ax.axhline(lq.total / 1e6, color="C3", ls="--", lw=1, label="Lindqvist, total")
    ax.axhline(lq.breaking / 1e6, color="C2", ls=":", lw=1, label="Lindqvist, breaking")
    ax.axvspan(*bow, color="C2", alpha=0.12)
    ax.axvspan(*window, color="C3", alpha=0.12)
    ax.set(xlabel="time (s)", ylabel="load on the hull (MN)", title="bow window (green), whole hull (red)")
    ax.legend(fontsize=7)
    last = read_frames(folder, -1)[0]
    xyz, damage = last.points, last.fields["damage"]
    ax = axs[1]
    ax.scatter(xyz[:, 0], xyz[:, 1], c=damage, s=0.3, cmap="viridis", vmin=0, vmax=1)
    ax.set(aspect="equal", xlabel="x (m)", ylabel="y (m)", title="damage at the end, from above")
    fig.tight_layout()
    fig.savefig(path, dpi=80)
    plt.close(fig)
