"""Set-up warnings of `icepd check` (docs/case-format.md "icepd check"): cases that run but are likely
not what was meant. Each is (key, message); `--strict` makes them an error (exit 2)."""
from __future__ import annotations

import math

import numpy as np

from .case.spec import spec

# The ranges known for ice and for common structural materials; a value outside is most often a
# unit slip. (name, case key, low, high, unit, what the range holds)
MATERIAL_RANGES = (
    ("youngs_modulus", 0.5e9, 450e9, "Pa", "ice 1-12 GPa, concrete 20-40 GPa, aluminium 70 GPa, steel 200-210 GPa"),
    ("density", 300.0, 20000.0, "kg/m^3", "ice 850-930, sea ice 720-940, concrete 2400, aluminium 2700, steel 7850"),
    ("fracture_energy", 0.05, 1e6, "J/m^2", "ice 0.1-10, concrete 50-200, metals 1e3-1e5"),
    ("critical_stretch", 1e-5, 0.5, "", "ice 1e-4 to 1e-3, metals up to a few tenths"),
    ("compressive_strength", 0.1e6, 2e9, "Pa", "ice 0.5-50 MPa, concrete 20-100 MPa, steels 0.25-2 GPa"),
    ("flexural_strength", 0.05e6, 2e9, "Pa", "ice 0.1-3 MPa, concrete 3-10 MPa, steels 0.25-2 GPa"),
)
POISSON_RANGE = (0.1, 0.45)  # ice 0.29-0.33, metals ~0.3, concrete ~0.2 (LPS; PMB has 1/4)
# A body is plate- or beam-like when its thinnest extent is at most this share of its largest.
SLENDER = 1 / 3
# Bending off by more than this share at 1-16 layers without thin = true gets a warning.
BENDING_TOLERANCE = 0.15
# A box whose lattice is longer or shorter than the box by more than this share along an axis gets a
# warning (the lattice holds a whole number of cells, geometry/lattice.rs).
ROUNDING_TOLERANCE = 0.1
# Times sampled along a moving structure's travel.
SAMPLES = 129
# Default wall-time limit of a run, seconds (`icepd check --wall-limit`).
WALL_LIMIT = 12 * 3600.0


def materials(case):
    """Material constants outside the ranges known for ice and structural materials."""
    out = []
    used = {b.material for b in case.bodies.values()}
    for name, m in case.materials.items():
        if name not in used:
            continue
        for key, lo, hi, unit, known in MATERIAL_RANGES:
            v = getattr(m, key, None)
            if v is not None and not lo <= v <= hi:
                out.append((f"materials.{name}.{key}", f"{v:g} {unit} is outside {lo:g}-{hi:g} {unit}, the range known "
                            f"for ice and common structural materials ({known}): a unit slip?".replace("  ", " ")))
        if m.model == "lps" and not POISSON_RANGE[0] <= m.poissons_ratio <= POISSON_RANGE[1]:
            out.append((f"materials.{name}.poissons_ratio", f"{m.poissons_ratio:g} is outside {POISSON_RANGE[0]:g}-"
                        f"{POISSON_RANGE[1]:g}, the range of ice (0.29-0.33), metals (~0.3) and concrete (~0.2)"))
    return out


def extents(case, infos, pts, ids):
    """Each body's extents (m, smallest first, from its particles' boxes), None for an empty one."""
    out = {}
    for info, (name, b) in zip(infos, case.bodies.items()):
        p = pts[ids == info.index]
        out[name] = np.sort(p.max(axis=0) - p.min(axis=0) + b.spacing) if len(p) else None
    return out


def slender(ext) -> bool:
    """Whether a body of these extents is plate- or beam-like (it may be loaded in bending)."""
    return bool(ext is not None and ext[0] <= SLENDER * ext[2])


def bending_remedy(case, name):
    """What corrects a few-layer body's bending: `thin = true`, where the body can take it."""
    b = case.bodies[name]
    if case.materials[b.material].model == "lps":
        return ("thin = true, which corrects that at 1-16 layers, is for pmb bodies only; more layers through "
                "the thickness bring it closer (docs/theory.md §6b)")
    if b.shape.kind == "points":
        return ("thin = true, which corrects that at 1-16 layers, needs the body built from a shape rather than "
                "a points file (docs/theory.md §6b, §6c)")
    return "thin = true corrects that at 1-16 layers (docs/theory.md §6b, §6c)"


def layers(case, infos, pts, ids):
    """Plate- or beam-like bodies too few particle layers thick to bend right (docs/theory.md §6b)."""
    out = []
    ext_all = extents(case, infos, pts, ids)
    for info, (name, b) in zip(infos, case.bodies.items()):
        ext = ext_all[name]
        if not slender(ext):
            continue  # chunky: it need not bend
        n = info.layers
        if n == 0:
            continue  # not on a lattice (a points file): no layer count
        if b.thin:
            continue  # weighted at 3-16 layers, bending pairs at 1-2 (docs/theory.md §6b, §6c)
        if info.plate is not None and abs(info.plate[1] - 1) > BENDING_TOLERANCE:
            out.append((f"bodies.{name}.thin",
                        f"{n} particle layer{'s' if n != 1 else ''} through its {ext[0]:.3g} m thickness: it bends "
                        f"with {info.plate[1]:.2f}x the continuum's stiffness"
                        + (" (a floe or beam this thin breaks into particles instead of bending)" if n <= 2 else "")
                        + "; " + bending_remedy(case, name)))
    return out


def rounding(case):
    """Boxes that the lattice's whole number of cells makes much thicker or thinner than given."""
    out = []
    for name, b in case.bodies.items():
        if b.shape.kind != "box":
            continue
        lo, hi = b.shape.params[:3], b.shape.params[3:]
        for axis, a, z in zip("xyz", lo, hi):
            e = (z - a) / b.spacing
            n = math.floor(e + 0.5)  # as the lattice rounds, halves up (geometry/lattice.rs)
            if n >= 1 and abs(n - e) > ROUNDING_TOLERANCE * e:
                out.append((f"bodies.{name}.spacing",
                            f"its box is {z - a:.4g} m along {axis}, {e:.3g} spacings: the lattice holds {n} cell"
                            f"{'s' if n > 1 else ''} there, {n * b.spacing:.4g} m from {a:.4g} m ({100 * (n - e) / e:+.0f}%),"
                            f" so the body is {'longer' if n > e else 'shorter'} along {axis} than given; a spacing of {z - a:.4g}/{n} = {(z - a) / n:.4g} m keeps its size"))
    return out


def clamps_at_particles(case, body):
    """The keys of the boundaries that hold every component of `body`'s particles at their centres
    (not `at_face`, docs/theory.md §6d)."""
    return [bc.key for bc in case.boundaries if bc.body == body and all(bc.mask) and not bc.spring and not bc.at_face]


def structures(case, infos, pts, ids, end):
    """Moving structures that never come within reach of any body over the run."""
    from . import _core

    out = []
    if not len(pts):
        return out
    radius = np.array([0.5 * i.spacing for i in infos])[ids]
    times = np.linspace(0.0, end, SAMPLES).tolist()
    for name, s in case.structures.items():
        if not (any(s.velocity) or any(s.angular_velocity)):
            continue
        reach = float(np.linalg.norm(pts - np.asarray(s.pivot), axis=1).max())
        gaps = _core.structure_clearance(spec(s), pts, radius.tolist(), times, reach)
        k = int(np.argmin([g for g, _ in gaps]))
        step = max(t for _, t in gaps)  # the most it moves between two samples
        if all(g > t for g, t in gaps) and gaps[k][0] > step:
            f = s.time.integral(end)
            what = (("velocity", f"moves {math.hypot(*s.velocity) * f:.3g} m") if any(s.velocity) else
                    ("angular_velocity", f"turns {math.degrees(math.hypot(*s.angular_velocity) * f):.3g}°"))
            out.append((f"{s.key}.{what[0]}",
                        f"it {what[1]} over the run but comes no closer than {gaps[k][0]:.3g} m to any body "
                        f"(at t = {times[k]:.3g} s): it never touches one; check its shape's placement, its {what[0]} "
                        "and time.end"))
    return out


def wall_time(case, seconds, limit):
    """A run whose estimated wall time exceeds `limit` seconds."""
    if seconds is None or not seconds > limit:
        return []
    return [("time.end", f"the run needs about {duration(seconds)} on this machine (icepd check's estimate), more than the "
             f"{duration(limit)} stated (--wall-limit): use a coarser spacing, a shorter time.end, or state a longer limit")]


def duration(s):
    """Seconds as `42 s`, `3.5 min` or `2.1 h`."""
    return f"{s / 3600:.3g} h" if s >= 3600 else f"{s / 60:.3g} min" if s >= 60 else f"{s:.3g} s"


def all_warnings(case, infos, pts, ids, end, seconds, limit=WALL_LIMIT):
    return (materials(case) + rounding(case) + layers(case, infos, pts, ids) + structures(case, infos, pts, ids, end)
            + [s.shape.note for s in case.structures.values() if s.shape.note] + wall_time(case, seconds, limit))
