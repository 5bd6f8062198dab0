"""Case files: load a TOML case, validate it against the case format (docs/case-format.md), resolve defaults.

Every problem raises :class:`CaseError` naming the file, the dotted key and the reason. Unknown keys
are errors. The result is a plain, fully resolved :class:`Case` that :mod:`icepd.model` builds from.
"""
from __future__ import annotations
import contextlib
import math
import re
import warnings
from pathlib import Path
from .toml import tomllib
from ..errors import CaseError
from .records import (Shape, TimeFunction, Material, Body, Boundary, Load, Structure, Interface, Contact, Solver, Stop, Water,
    Watch, LineLoad, Case)
from .reader import (MAX_CASE_BYTES, MAX_DEPTH, MAX_MAGNITUDE, OUT_OF_RANGE, STRENGTH_RANGE, DENSITY_RANGE,
    YOUNGS_MODULUS_RANGE, FRACTURE_ENERGY_RANGE, CRITICAL_STRETCH_RANGE, LEAST_RESTITUTION, RATE_RANGE,
    COMPRESSIVE_STRETCH_RANGE, COMPONENTS, FIELDS, NOT_YET, STRUCTURE_SHAPES, _V, _kind, _unreadable,
    _read_text, _name)

def load(path) -> Case:
    """Read and validate a case file. Raises CaseError, and nothing else, for any input."""
    path = Path(path)
    v = _V(path)
    with _guarded(v):
        why = _unreadable(path, MAX_CASE_BYTES)
        if why:
            raise CaseError(path, None, why)
        try:
            text = _read_text(path, MAX_CASE_BYTES)
        except (OSError, UnicodeDecodeError) as e:
            raise CaseError(path, None, f"cannot read: {e}") from None
        _check_nesting(v, text)
        try:
            raw = tomllib.loads(text)
        except tomllib.TOMLDecodeError as e:
            v.err(None, f"not valid TOML: {e}")
        except ValueError:  # an integer over Python's 4,300-digit limit
            key = _long_integer_key(text)
            v.err(key, f"{OUT_OF_RANGE}, got an integer of more than 4300 digits" if key
                  else "not valid TOML: an integer of more than 4300 digits")
        return _from_dict(v, raw, path)


# what opens or closes a table or array, what hides brackets (strings, comments), and line ends
_TOKENS = re.compile(r'"""(?:[^\\]|\\.)*?"""|\'\'\'.*?\'\'\'|"(?:[^"\\\n]|\\.)*"|\'[^\'\n]*\'|#[^\n]*|[\[\]{}]|\n',
                     re.S)


def _check_nesting(v, text):
    """Refuse tables and arrays nested over MAX_DEPTH deep before the TOML parser recurses into them."""
    depth, line, start = 0, 1, 1
    for m in _TOKENS.finditer(text):
        t = m.group()
        line += t.count("\n")
        if t in "[{":
            start = line if depth == 0 else start
            depth += 1
            if depth > MAX_DEPTH:
                key = text.split("\n")[start - 1].split("=")[0].strip(" \t[]")
                v.err(key or None, f"line {start}: tables and arrays nested more than {MAX_DEPTH} deep")
        elif t in "]}":
            depth = max(0, depth - 1)


DEFAULT_HORIZON = 3.015  # δ/Δx where a body gives none: the usual choice (docs/case-format.md)
_SENTINEL = 7 ** 97  # stands in for an over-long integer to find its key (no case holds it: > 1e30)


def _long_integer_key(text):
    """The dotted key of the first integer over 4,300 digits, or None."""
    try:
        raw = tomllib.loads(re.sub(r"[0-9][0-9_]{4299,}", str(_SENTINEL), text, count=1))
    except ValueError:
        return None
    return next((k for k, x, _ in _walk(raw) if x == _SENTINEL), None)


def _walk(node):
    """(dotted key, value, depth) of every table, list and value in `node`, iteratively, going no deeper
    than MAX_DEPTH + 1."""
    stack = [("", node, 0)]
    while stack:
        k, x, d = stack.pop()
        yield k, x, d
        if d <= MAX_DEPTH and isinstance(x, dict):
            stack += [(f"{k}.{n}" if k else str(n), y, d + 1) for n, y in x.items()]
        elif d <= MAX_DEPTH and isinstance(x, list):
            stack += [(f"{k}[{i}]", y, d + 1) for i, y in enumerate(x)]


@contextlib.contextmanager
def _guarded(v):
    """Keep library warnings (numpy, trimesh) off the terminal while a case is read, and turn any
    exception the specific checks missed into one CaseError line naming the last key checked."""
    import logging

    import numpy as np

    log = logging.getLogger("trimesh")
    level = log.level
    log.setLevel(logging.CRITICAL + 1)
    try:
        with warnings.catch_warnings(), np.errstate(all="ignore"):
            warnings.simplefilter("ignore")
            yield
    except CaseError:
        raise
    except MemoryError:
        raise CaseError(v.file, v.last, "not enough memory to read the case") from None
    except Exception as e:  # a last safety net: the checks above should have named the problem
        raise CaseError(v.file, v.last, f"could not be checked ({type(e).__name__}: {e}); please report this") from None
    finally:
        log.setLevel(level)


def from_dict(raw: dict, path=None) -> Case:
    """Validate a case given as a dict (as parsed from TOML); `path` anchors relative file names.
    Raises CaseError, and nothing else, for any input."""
    v = _V(path)
    with _guarded(v):
        return _from_dict(v, raw, path)


def _from_dict(v, raw, path):
    """The case section by section, in a fixed order that sets which error a bad file reports first (keep
    it); later sections refer to earlier ones: bodies to materials, boundaries, loads and interfaces to bodies."""
    _top_level(v, raw)
    title = v.string(raw.get("title", ""), "title")
    end, dt, safety, stop = _time_section(v, raw)
    o, output = _output_section(v, raw)
    materials = _materials_section(v, raw)
    bodies = _bodies_section(v, raw, materials)
    names = set()  # boundary and load names: they, structures and interfaces name history columns
    boundaries = _boundaries_section(v, raw, bodies, materials, names)
    loads = _loads_section(v, raw, bodies, names)
    structures = _structures_section(v, raw, names)
    contact = _contact_section(v, raw)
    interfaces = _interfaces_section(v, raw, bodies, names | set(structures))
    gravity = _gravity_section(v, raw, bodies)
    water = _water_section(v, raw, bodies, gravity if "gravity" in raw else None)
    watches, line_load, frags = _output_references(v, o, bodies, contact, end, output["pictures_at"])
    solver = _solver_section(v, raw, dt, safety)
    case = Case(path=Path(path) if path else Path("<case>"), title=title, end=end, dt=dt, safety=safety, **output,
                materials=materials, bodies=bodies, boundaries=boundaries, loads=loads, raw=raw,
                structures=structures, contact=contact, interfaces=interfaces, max_displacement=watches,
                line_load=line_load, fragments=frags, gravity=gravity, water=water, solver=solver, stop=stop)
    if stop is not None:
        from ..outputs.history import columns

        cols = [c for c in columns(case) if c not in ("time", "step")]
        if stop.column not in cols:
            v.err("time.stop.column", f"no history column {stop.column!r} in this case (have: {', '.join(cols)})")
    return case


def _top_level(v, raw):
    """The nesting depth, the top-level keys and the sections every case has."""
    deep = next((k for k, x, d in _walk(raw) if d > MAX_DEPTH), None)
    if deep is not None:
        v.err(deep, f"tables and arrays nested more than {MAX_DEPTH} deep")
    top = {"title", "time", "output", "materials", "bodies", "boundaries", "loads", "structures",
           "contact", "interfaces", "gravity", "water", "solver"} | set(NOT_YET)
    v.table(raw, "", top, ("time", "materials", "bodies"))
    for k, why in NOT_YET.items():
        if k in raw:
            v.err(k, why)


def _time_section(v, raw):
    """[time] → (end, dt or None for automatic, safety, stop or None)."""
    t = v.table(raw["time"], "time", {"end", "dt", "safety", "stop"}, ("end",))
    end = v.number(t["end"], "time.end", positive=True)
    dt = v.number(t["dt"], "time.dt", positive=True) if "dt" in t else None
    safety = v.number(t.get("safety", 0.7), "time.safety", positive=True)
    if safety > 1:
        v.err("time.safety", f"must be at most 1, got {safety:g}")
    return end, dt, safety, (_stop(v, t["stop"], end) if "stop" in t else None)


def _stop(v, st, end):
    """time.stop = { column = "NAME.fz", below = 0.1, after = 0.0 } (the column is checked against the
    case's history columns once the whole case is read, in _from_dict)."""
    k = "time.stop"
    v.table(st, k, {"column", "below", "after"}, ("column", "below"))
    below = v.number(st["below"], f"{k}.below", positive=True)
    if below >= 1:
        v.err(f"{k}.below", f"is a share of the column's peak and must be below 1, got {below:g}")
    after = v.number(st.get("after", 0.0), f"{k}.after", nonneg=True)
    if after >= end:
        v.err(f"{k}.after", f"{after:g} s is not before time.end ({end:g} s): the run could never stop early")
    return Stop(v.string(st["column"], f"{k}.column"), below, after)


def _output_section(v, raw):
    """[output] → (the table, the Case fields of its keys that refer to no other section); the others are
    checked by _output_references once the sections they refer to are read."""
    o = v.table(raw.get("output", {}), "output", {"history_every", "frame_every", "fields", "checkpoint_every",
                                                  "checkpoint_wall_seconds", "pictures_at", "max_displacement",
                                                  "line_load", "fragments"})
    pics = o.get("pictures_at", [])
    if not isinstance(pics, list):
        v.err("output.pictures_at", f"must be a list of times in s, got {_kind(pics)}")
    pictures_at = sorted(v.number(x, f"output.pictures_at[{i}]", nonneg=True) for i, x in enumerate(pics))
    ckpt = v.number(o["checkpoint_every"], "output.checkpoint_every", positive=True) if "checkpoint_every" in o else None
    ckpt_wall = v.number(o.get("checkpoint_wall_seconds", 600.0), "output.checkpoint_wall_seconds", positive=True)
    hist = v.number(o["history_every"], "output.history_every", positive=True) if "history_every" in o else None
    frame = v.number(o["frame_every"], "output.frame_every", positive=True) if "frame_every" in o else None
    fields = o.get("fields", ["damage", "displacement", "velocity"])
    if not isinstance(fields, list):
        v.err("output.fields", f"must be a list of strings, got {_kind(fields)}")
    for i, f in enumerate(fields):
        v.string(f, f"output.fields[{i}]", FIELDS)
        if f in fields[:i]:
            v.err(f"output.fields[{i}]", f"{f!r} is listed twice")
    return o, dict(history_every=hist, frame_every=frame, fields=list(fields), checkpoint_every=ckpt,
                   checkpoint_wall=ckpt_wall, pictures_at=pictures_at)


def _output_references(v, o, bodies, contact, end, pictures_at):
    """The [output] keys that refer to other sections → (max_displacement watches, line_load, fragments)."""
    watches = _max_displacement(v, o, bodies)
    line_load = _line_load(v, o["line_load"], "output.line_load", bodies, contact) if "line_load" in o else None
    for p_t in pictures_at:
        if p_t > end:
            v.err("output.pictures_at", f"asks for a picture at {p_t:g} s, after time.end = {end:g} s")
    return watches, line_load, v.boolean(o.get("fragments", True), "output.fragments")


def _max_displacement(v, o, bodies):
    """output.max_displacement → Watch entries, their column names distinct."""
    max_disp = o.get("max_displacement", [])
    if not isinstance(max_disp, list):
        v.err("output.max_displacement", f"must be a list of body names or tables, got {_kind(max_disp)}")
    watches = []
    for i, n in enumerate(max_disp):
        k = f"output.max_displacement[{i}]"
        if isinstance(n, dict):
            v.table(n, k, {"name", "body", "region"}, ("body",))
            w = Watch(_name(v, n.get("name", n["body"]), f"{k}.name"), _body_ref(v, n, k, bodies),
                      v.shape(n["region"], f"{k}.region", allow_points=False) if "region" in n else None, k)
        else:
            if v.string(n, k) not in bodies:
                v.err(k, f"no body named {n!r} (have: {', '.join(bodies)}), or a table {{ name, body, region }}")
            w = Watch(n, n, None, k)
        if any(x.name == w.name for x in watches):
            v.err(k, f"the column name {w.name!r} is used twice (give a `name`)")
        watches.append(w)
    return watches


def _named_tables(v, raw, key, one=None):
    """The table of named tables `raw[key]` (materials, bodies, structures) as (dotted key, name, table),
    each name checked as its turn comes; `one`: what the table must hold at least one of."""
    t = raw.get(key, {})
    if not isinstance(t, dict):
        v.err(key, f"must be a table of named {key}, got {_kind(t)}")
    if one and not t:
        v.err(key, f"needs at least one {one}")
    return ((f"{key}.{_name(v, name, key)}", name, x) for name, x in t.items())


def _array(v, raw, key):
    """The array of tables `raw[key]` (boundaries, loads, interfaces), [] if absent."""
    a = raw.get(key, [])
    if not isinstance(a, list):
        v.err(key, f"must be an array of tables ([[{key}]])")
    return a


def _materials_section(v, raw):
    return {name: _material(v, name, m, k) for k, name, m in _named_tables(v, raw, "materials", "material")}


def _bodies_section(v, raw, materials):
    return {name: _body(v, name, b, k, materials) for k, name, b in _named_tables(v, raw, "bodies", "body")}


def _body(v, name, b, k, mats):
    v.table(b, k, {"material", "spacing", "horizon", "shape", "velocity", "holes", "bond_constant",
                   "surface_correction", "thin", "floating"},
            ("material", "spacing", "shape"))
    mat = v.string(b["material"], f"{k}.material")
    if mat not in mats:
        v.err(f"{k}.material", f"no material named {mat!r} (have: {', '.join(mats)})")
    spacing = v.number(b["spacing"], f"{k}.spacing", positive=True)
    if spacing < 1e-9:
        v.err(f"{k}.spacing", f"must be at least 1e-9 m, got {spacing:g}")
    horizon = v.number(b.get("horizon", DEFAULT_HORIZON), f"{k}.horizon", positive=True)
    if horizon < 1.0:
        v.err(f"{k}.horizon", f"is in multiples of spacing and must be at least 1 (3.015 is usual), got {horizon:g}")
    if horizon > 10:
        v.err(f"{k}.horizon", f"is in multiples of spacing; {horizon:g} is unreasonably large (3.015 is usual)")
    holes = b.get("holes", [])
    if not isinstance(holes, list):
        v.err(f"{k}.holes", f"must be a list of shapes, got {_kind(holes)}")
    for key in ("surface_correction", "thin"):
        if mats[mat].model == "lps" and b.get(key) is True:
            v.err(f"{k}.{key}", "is not supported with the state-based model (lps) yet")
    if b.get("thin") is True and isinstance(b["shape"], dict) and "points" in b["shape"]:
        v.err(f"{k}.thin", "needs a body built on a lattice from a shape, not a points file")
    return Body(name, mat, spacing, horizon, v.shape(b["shape"], f"{k}.shape"),
                v.vec3(b.get("velocity", [0.0, 0.0, 0.0]), f"{k}.velocity"),
                [v.shape(h, f"{k}.holes[{i}]", allow_points=False) for i, h in enumerate(holes)],
                v.string(b.get("bond_constant", "calibrated"), f"{k}.bond_constant", ("calibrated", "analytical")),
                v.boolean(b.get("surface_correction", False), f"{k}.surface_correction"),
                thin=v.boolean(b.get("thin", False), f"{k}.thin"),
                floating=_floating(v, b["floating"], f"{k}.floating", mats[mat].density) if "floating" in b else None)


def _boundaries_section(v, raw, bodies, materials, names):
    """[[boundaries]]; their names are added to `names`."""
    return [_boundary(v, b, f"boundaries[{i}]", bodies, materials, names)
            for i, b in enumerate(_array(v, raw, "boundaries"))]


def _boundary(v, b, k, bodies, materials, names):
    v.table(b, k, {"name", "body", "region", "fixed", "velocity", "time", "spring", "at_face"}, ("body", "region"))
    name = _unique(v, b, k, names)
    body = _body_ref(v, b, k, bodies)
    region = v.shape(b["region"], f"{k}.region", allow_points=False)
    at_face = v.boolean(b.get("at_face", False), f"{k}.at_face")
    if "spring" in b:
        if at_face:
            v.err(f"{k}.at_face", "a spring holds no face; at_face needs fixed or velocity on all of x, y, z")
        return Boundary(name, body, region, [False] * 3, [0.0] * 3, TimeFunction("constant"), k,
                        spring=_spring(v, b, k))
    mask, vel = _boundary_motion(v, b, k)
    if at_face and not all(mask):
        v.err(f"{k}.at_face", "holds a body at a face, so it needs every component prescribed: "
                              "fixed = [\"x\", \"y\", \"z\"] or a velocity of all three")
    if at_face and materials[bodies[body].material].model != "pmb":
        v.err(f"{k}.at_face", f"is for PMB bodies; body {body!r} is {materials[bodies[body].material].model}")
    tf = v.time_fn(b["time"], f"{k}.time") if "time" in b else TimeFunction("constant")
    return Boundary(name, body, region, mask, vel, tf, k, at_face=at_face)


def _spring(v, b, k):
    """`spring = { stiffness, damping }` (N/m⁴ and N s/m⁴, a number or one per component) → the spec."""
    for other in ("fixed", "velocity", "time"):
        if other in b:
            v.err(f"{k}.{other}", "a spring boundary prescribes no motion; give spring or fixed/velocity")
    sp = v.table(b["spring"], f"{k}.spring", {"stiffness", "damping"})
    if not sp:
        v.err(f"{k}.spring", "needs stiffness, damping or both")
    out = {}
    for key in ("stiffness", "damping"):
        x = sp.get(key, 0.0)
        vec = v.vec3(x, f"{k}.spring.{key}") if isinstance(x, list) else [v.number(x, f"{k}.spring.{key}")] * 3
        if any(c < 0 for c in vec):
            v.err(f"{k}.spring.{key}", f"must not be negative, got {x}")
        out[key] = vec
    return out


def _boundary_motion(v, b, k):
    """A boundary's `fixed` components or prescribed `velocity` → (mask, velocity)."""
    if ("fixed" in b) == ("velocity" in b):
        v.err(k, "needs exactly one of fixed or velocity")
    if "fixed" in b:
        if "time" in b:
            v.err(f"{k}.time", "applies to a prescribed velocity, not to fixed components")
        fx = b["fixed"]
        if not isinstance(fx, list) or not fx:
            v.err(f"{k}.fixed", 'must be a non-empty list of components, e.g. ["x", "y", "z"]')
        for j, c in enumerate(fx):
            v.string(c, f"{k}.fixed[{j}]", COMPONENTS)
            if c in fx[:j]:
                v.err(f"{k}.fixed[{j}]", f"{c!r} is listed twice")
        return [c in fx for c in COMPONENTS], [0.0, 0.0, 0.0]
    vv = b["velocity"]
    if not isinstance(vv, dict):
        return [True] * 3, v.vec3(vv, f"{k}.velocity")
    v.table(vv, f"{k}.velocity", set(COMPONENTS))
    if not vv:
        v.err(f"{k}.velocity", "names no component")
    return [c in vv for c in COMPONENTS], [v.number(vv[c], f"{k}.velocity.{c}") if c in vv else 0.0 for c in COMPONENTS]


def _loads_section(v, raw, bodies, names):
    """[[loads]]; their names are added to `names` (shared with the boundaries')."""
    return [_load(v, b, f"loads[{i}]", bodies, names) for i, b in enumerate(_array(v, raw, "loads"))]


def _load(v, b, k, bodies, names):
    v.table(b, k, {"name", "body", "region", "force", "time"}, ("body", "region", "force"))
    name = _unique(v, b, k, names)
    return Load(name, _body_ref(v, b, k, bodies), v.shape(b["region"], f"{k}.region", allow_points=False),
                v.vec3(b["force"], f"{k}.force"),
                v.time_fn(b["time"], f"{k}.time") if "time" in b else TimeFunction("constant"), k)


def _structures_section(v, raw, names):
    """[structures.NAME], none named like a boundary or load."""
    structures = {}
    for k, name, s in _named_tables(v, raw, "structures"):
        if name in names:
            v.err(k, f"{name!r} is also the name of a boundary or load; history columns need distinct names")
        structures[name] = _structure(v, name, s, k)
    return structures


def _contact_section(v, raw):
    c = v.table(raw.get("contact", {}), "contact",
                {"short_range", "short_range_factor", "reference_factor", "restitution", "friction"})
    contact = Contact(v.boolean(c.get("short_range", True), "contact.short_range"),
                      v.number(c.get("short_range_factor", 15.0), "contact.short_range_factor", positive=True),
                      v.number(c.get("reference_factor", 0.9), "contact.reference_factor", positive=True),
                      v.number(c.get("restitution", 1.0), "contact.restitution", positive=True),
                      v.number(c.get("friction", 0.0), "contact.friction", nonneg=True))
    for key in ("restitution", "friction"):
        if key in c and not contact.short_range:
            v.err(f"contact.{key}", "acts on the short-range pairs, which short_range = false switches off")
    if not LEAST_RESTITUTION <= contact.restitution <= 1:
        v.err("contact.restitution", f"must lie between {LEAST_RESTITUTION:g} (more damping is unstable at the "
                                     f"stable step, docs/theory.md §14) and 1 (elastic), got {contact.restitution:g}")
    if contact.reference_factor > 1:
        v.err("contact.reference_factor", f"must be at most 1 (particles would repel at their reference distance), "
                                          f"got {contact.reference_factor:g}")
    return contact


SOLVER_KEYS = {"explicit": {"kind", "viscous_damping", "local_damping"},
               "dynamic_relaxation": {"kind", "load_steps", "tolerance", "max_iterations", "max_rounds"}}


def _solver_section(v, raw, dt, safety):
    """[solver] → Solver (docs/case-format.md); what it cannot combine with (water, rate laws, initial
    velocities) the engine refuses when the model is built (solver/setup.rs)."""
    s = v.table(raw.get("solver", {}), "solver", SOLVER_KEYS["explicit"] | SOLVER_KEYS["dynamic_relaxation"])
    kind = v.string(s.get("kind", "explicit"), "solver.kind", tuple(SOLVER_KEYS))
    for k in s:
        if k not in SOLVER_KEYS[kind]:
            other = next(x for x in SOLVER_KEYS if x != kind)
            v.err(f"solver.{k}", f"is a key of kind = \"{other}\", not of kind = \"{kind}\"")
    out = Solver(kind=kind, safety=safety)
    if kind == "explicit":
        out.viscous_damping = v.number(s.get("viscous_damping", 0.0), "solver.viscous_damping", nonneg=True)
        out.local_damping = v.number(s.get("local_damping", 0.0), "solver.local_damping", nonneg=True)
        if out.local_damping >= 1:
            v.err("solver.local_damping", f"must be below 1 (a share of the force), got {out.local_damping:g}")
        return out
    if dt is not None:
        v.err("time.dt", "is the explicit time step; dynamic relaxation steps the load by solver.load_steps over "
                         "time.end (and finds its own fictitious step)")
    out.load_steps = v.integer(s.get("load_steps", 100), "solver.load_steps", minimum=1)
    out.tolerance = v.number(s.get("tolerance", 1e-4), "solver.tolerance", positive=True)
    if out.tolerance >= 1:
        v.err("solver.tolerance", f"is a share of the external load and must be below 1, got {out.tolerance:g}")
    out.max_iterations = v.integer(s.get("max_iterations", 100_000), "solver.max_iterations", minimum=1)
    out.max_rounds = v.integer(s.get("max_rounds", 10_000), "solver.max_rounds", minimum=0)
    for key in ("load_steps", "max_iterations", "max_rounds"):
        if getattr(out, key) > 10**12:
            v.err(f"solver.{key}", f"must be at most 1e12 (no run could finish more), got {getattr(out, key)}")
    return out


def _gravity_section(v, raw, bodies):
    """[gravity] acceleration = [gx, gy, gz] (m/s²) on every body; none by default."""
    g = v.table(raw.get("gravity", {}), "gravity", {"acceleration"}, ("acceleration",) if "gravity" in raw else ())
    acc = v.vec3(g.get("acceleration", [0.0, 0.0, 0.0]), "gravity.acceleration")
    if "gravity" in raw:
        for name, b in bodies.items():
            if b.floating:
                v.err(f"bodies.{name}.floating", "carries its own gravity; with [gravity], put the body in [water] "
                                                "instead")
    return acc


def _water_section(v, raw, bodies, g):
    """[water] → Water (defaults: docs/case-format.md), or None; `g` the gravity, None without [gravity]."""
    if "water" not in raw:
        return None
    w = v.table(raw["water"], "water", {"level", "density", "drag_coefficient", "added_mass", "current", "bodies"})
    if g is None:
        v.err("water", "needs [gravity] with acceleration = [0, 0, -9.81] (water buoys against gravity)")
    if not (g[0] == 0 and g[1] == 0 and g[2] < 0):
        v.err("gravity.acceleration", f"must point down, [0, 0, -g], for [water]; got {[float(x) for x in g]}")
    names = w.get("bodies", list(bodies))
    if not isinstance(names, list) or not names:
        v.err("water.bodies", f"must be a non-empty list of body names, got {_kind(names)}")
    for i, n in enumerate(names):
        v.string(n, f"water.bodies[{i}]")
        if n not in bodies:
            v.err(f"water.bodies[{i}]", f"no body named {n!r} (have: {', '.join(bodies)})")
        if n in names[:i]:
            v.err(f"water.bodies[{i}]", f"{n!r} is listed twice")
    rho_w = v.bounded(w.get("density", 1025.0), "water.density", DENSITY_RANGE, " kg/m³")
    cd = v.number(w.get("drag_coefficient", 1.05), "water.drag_coefficient", nonneg=True)
    ca = v.number(w.get("added_mass", 0.5), "water.added_mass", nonneg=True)
    for name, x in (("drag_coefficient", cd), ("added_mass", ca)):
        if x > 10:
            v.err(f"water.{name}", f"is dimensionless and of order 1; {x:g} is unreasonably large")
    return Water(list(names), v.number(w.get("level", 0.0), "water.level"), rho_w, cd, ca,
                 v.vec3(w.get("current", [0.0, 0.0, 0.0]), "water.current"))


def _interfaces_section(v, raw, bodies, taken):
    """[[interfaces]], at most one per pair of bodies; `taken`: the history column names used so far."""
    interfaces, pairs = [], set()
    for i, b in enumerate(_array(v, raw, "interfaces")):
        k = f"interfaces[{i}]"
        interfaces.append(_interface(v, b, k, bodies, taken))
        pair = frozenset(interfaces[-1].bodies)
        if pair in pairs:
            v.err(f"{k}.bodies", "these two bodies already have an interface")
        pairs.add(pair)
    return interfaces


def _line_load(v, t, k, bodies, contact):
    v.table(t, k, {"body", "axis", "component", "bins"}, ("body", "axis", "component"))
    body = _body_ref(v, t, k, bodies)
    if not contact.short_range or len(bodies) < 2:
        v.err(k, "needs short-range contact on ([contact] short_range) and at least two bodies: it is the "
                 "force the other bodies exert on this one")
    axis = COMPONENTS.index(v.string(t["axis"], f"{k}.axis", COMPONENTS))
    comp = COMPONENTS.index(v.string(t["component"], f"{k}.component", COMPONENTS))
    bins = t.get("bins", 50)
    if isinstance(bins, bool) or not isinstance(bins, int) or not 1 <= bins <= 100000:
        v.err(f"{k}.bins", f"must be a whole number from 1 to 100000, got {bins!r}")
    return LineLoad(body, axis, comp, bins)


def _interface(v, b, k, bodies, taken):
    v.table(b, k, {"name", "bodies", "normal", "tensile_fracture_energy", "shear_fracture_energy",
                   "tensile_critical_stretch", "shear_critical_stretch", "shear_calibration"},
            ("name", "bodies", "normal"))
    name = _name(v, b["name"], f"{k}.name")
    if name in taken:
        v.err(f"{k}.name", f"{name!r} is also the name of a boundary, load or structure; history columns need distinct names")
    taken.add(name)
    pair = b["bodies"]
    if not isinstance(pair, list) or len(pair) != 2:
        v.err(f"{k}.bodies", f"must name two bodies, e.g. [\"ice\", \"skin\"], got {_kind(pair)}")
    for j, x in enumerate(pair):
        x = v.string(x, f"{k}.bodies[{j}]")
        if x not in bodies:
            v.err(f"{k}.bodies[{j}]", f"no body named {x!r} (have: {', '.join(bodies)})")
    if pair[0] == pair[1]:
        v.err(f"{k}.bodies", "must name two different bodies")
    normal = v.vec3(b["normal"], f"{k}.normal")
    if math.hypot(*normal) == 0:
        v.err(f"{k}.normal", "must not be the zero vector")
    out = []
    for kind in ("tensile", "shear"):
        e, s = f"{kind}_fracture_energy", f"{kind}_critical_stretch"
        if (e in b) == (s in b):
            v.err(k, f"needs exactly one of {e} or {s}")
        out.append(("energy", v.bounded(b[e], f"{k}.{e}", FRACTURE_ENERGY_RANGE, " J/m²")) if e in b
                   else ("stretch", v.bounded(b[s], f"{k}.{s}", CRITICAL_STRETCH_RANGE, "")))
    cal = v.string(b.get("shear_calibration", "all"), f"{k}.shear_calibration", ("all", "slip"))
    return Interface(name, list(pair), normal, out[0], out[1], k, cal)


def _structure_shape(v, sh, key):
    if not isinstance(sh, dict) or len(sh) != 1:
        v.err(key, f"must be a table with exactly one of {', '.join(STRUCTURE_SHAPES)}")
    (kind, spec), = sh.items()
    k = f"{key}.{kind}"
    if kind == "plane":
        v.table(spec, k, {"point", "normal"}, ("point", "normal"))
        n = v.vec3(spec["normal"], f"{k}.normal")
        if math.hypot(*n) == 0:
            v.err(f"{k}.normal", "must not be the zero vector")
        return Shape("plane", v.vec3(spec["point"], f"{k}.point") + n)
    if kind == "mesh":
        from . import meshes

        v.table(spec, k, {"file", "scale", "translate"}, ("file",))
        path = v.file_path(spec["file"], f"{k}.file")
        scale = v.number(spec.get("scale", 1.0), f"{k}.scale", positive=True)
        shift = v.vec3(spec.get("translate", [0.0, 0.0, 0.0]), f"{k}.translate")
        try:
            verts, tris, inward = meshes.read(path, scale, shift)
        except meshes.MeshError as e:
            v.err(f"{k}.file", str(e))
        shape = _mesh_shape(v, verts, tris, k)
        if inward:
            shape.note = (f"{k}.file", f"{path.name}: its triangles wind inward (negative enclosed volume); "
                                       "icepd reversed them so that its normals point out of the structure")
        return shape
    if kind in ("hull", "propeller"):
        return _generated_shape(v, kind, spec, k)
    if kind in ("cone", "wedge"):
        return _sloping_shape(v, kind, spec, k)
    if kind not in STRUCTURE_SHAPES:
        v.err(k, f"unknown shape (allowed: {', '.join(STRUCTURE_SHAPES)})")
    return v.shape(sh, key, allow_points=False)


def _floating(v, f, k, ice_density):
    """`floating = true` or `{ water_density = 1025, gravity = 9.81 }` → (water density, gravity)."""
    if f is False:
        return None
    if f is True:
        f = {}
    if not isinstance(f, dict):
        v.err(k, f"must be true, false or a table {{ water_density, gravity }}, got {_kind(f)}")
    v.table(f, k, {"water_density", "gravity"}, ())
    rho_w = v.bounded(f.get("water_density", 1025.0), f"{k}.water_density", DENSITY_RANGE, " kg/m³")
    g = v.number(f.get("gravity", 9.81), f"{k}.gravity", positive=True)
    if not rho_w > ice_density:
        v.err(f"{k}.water_density", f"must exceed the body's density {ice_density:g} kg/m³ for it to float, got {rho_w:g}")
    return (rho_w, g)


def _generated_shape(v, kind, spec, k):
    """A hull or propeller from geometry.py's parameters, moved by `translate`."""
    from . import geometry, meshes

    make, defaults = geometry.GENERATORS[kind]
    required = tuple(n for n, d in defaults.items() if d is None and n not in ("depth", "hub_length"))
    v.table(spec, k, set(defaults) | {"translate"}, required)
    args = {}
    for n in defaults:
        if n in spec:
            args[n] = (v.integer(spec[n], f"{k}.{n}", minimum=1) if n == "blades"
                       else v.number(spec[n], f"{k}.{n}", nonneg=n in ("skew", "flare_angle"),
                                     positive=n not in ("skew", "flare_angle")))
    shift = v.vec3(spec.get("translate", [0.0, 0.0, 0.0]), f"{k}.translate")
    try:
        verts, tris = make(**args)
        verts, tris = meshes.check(verts, tris, kind, 1.0, shift)
    except (ValueError, meshes.MeshError) as e:
        v.err(k, str(e))
    return _mesh_shape(v, verts, tris, k)


def _sloping_shape(v, kind, spec, k):
    """A cone or a wedge (geometry.py), as the mesh its parameters give."""
    from . import geometry

    if kind == "cone":
        v.table(spec, k, {"base", "axis", "radius", "angle", "height"}, ("base", "axis", "radius", "angle"))
        args = dict(base=v.vec3(spec["base"], f"{k}.base"), axis=v.vec3(spec["axis"], f"{k}.axis"),
                    radius=v.number(spec["radius"], f"{k}.radius", positive=True))
        vecs = ("axis",)
    else:
        v.table(spec, k, {"base", "up", "facing", "width", "angle", "height"},
                ("base", "facing", "width", "angle", "height"))
        args = dict(base=v.vec3(spec["base"], f"{k}.base"), up=v.vec3(spec.get("up", [0.0, 0.0, 1.0]), f"{k}.up"),
                    facing=v.vec3(spec["facing"], f"{k}.facing"),
                    width=v.number(spec["width"], f"{k}.width", positive=True))
        vecs = ("up", "facing")
    for n in vecs:
        if math.hypot(*args[n]) == 0:
            v.err(f"{k}.{n}", "must not be the zero vector")
    if kind == "wedge":
        u, f = args["up"], args["facing"]
        along = sum(a * b for a, b in zip(u, f)) / math.hypot(*u)
        if not math.sqrt(max(sum(x * x for x in f) - along * along, 0.0)) > 1e-9 * math.hypot(*f):
            v.err(f"{k}.facing", "must not be parallel to up")
    try:
        args["angle"] = geometry.check_angle(v.number(spec["angle"], f"{k}.angle", positive=True), kind)
    except ValueError as e:
        v.err(f"{k}.angle", str(e))
    if "height" in spec:
        args["height"] = v.number(spec["height"], f"{k}.height", positive=True)
        if kind == "cone" and not args["height"] < geometry.cone_height(args["radius"], args["angle"]):
            v.err(f"{k}.height", f"is at or above the apex, {geometry.cone_height(args['radius'], args['angle']):g} m "
                  "above the base: leave it out for a full cone")
    verts, tris = (geometry.cone if kind == "cone" else geometry.wedge)(**args)
    return _mesh_shape(v, verts, tris, k)


def _mesh_shape(v, verts, tris, k):
    """A mesh structure's shape, its scaled and moved vertices within the range of numbers."""
    import numpy as np

    if not np.abs(verts).max() <= MAX_MAGNITUDE:
        v.err(k, f"{OUT_OF_RANGE}: a vertex scaled and moved lies beyond 1e30 m")
    return Shape("mesh", [], (verts, tris))


def _shape_centre(shape: Shape):
    p = shape.params
    if shape.kind == "plane" or shape.kind == "sphere":
        return list(p[:3])
    if shape.kind == "box":
        return [(p[i] + p[i + 3]) / 2 for i in range(3)]
    if shape.kind == "cylinder":
        n = math.hypot(*p[3:6])
        return [p[i] + p[3 + i] / n * p[7] / 2 for i in range(3)]
    verts = shape.points[0]
    return [float(x) for x in (verts.min(axis=0) + verts.max(axis=0)) / 2]


def _structure(v, name, s, k):
    v.table(s, k, {"shape", "velocity", "angular_velocity", "pivot", "friction", "static_friction", "time",
                   "contact_stiffness"}, ("shape",))
    shape = _structure_shape(v, s["shape"], f"{k}.shape")
    stiff = s.get("contact_stiffness", "auto")
    if isinstance(stiff, str) and stiff not in ("auto", "constraint"):
        v.err(f"{k}.contact_stiffness", f"must be \"auto\", \"constraint\" or a penalty stiffness per particle in N/m, "
                                      f"got {stiff!r}")
    stiffness = None if stiff in ("auto", "constraint") else v.number(stiff, f"{k}.contact_stiffness", positive=True)
    friction = v.number(s.get("friction", 0.0), f"{k}.friction", nonneg=True)
    static = v.number(s["static_friction"], f"{k}.static_friction", nonneg=True) if "static_friction" in s else None
    if static is not None and static < friction:
        v.err(f"{k}.static_friction", f"must be at least friction ({friction:g}), got {static:g}")
    if "pivot" in s:
        pivot = v.vec3(s["pivot"], f"{k}.pivot")
    elif isinstance(s["shape"], dict) and "propeller" in s["shape"]:  # its axis centre, not the box centre
        pivot = v.vec3(s["shape"]["propeller"].get("translate", [0.0, 0.0, 0.0]), f"{k}.shape.propeller.translate")
    else:
        pivot = _shape_centre(shape)
    return Structure(name, shape, v.vec3(s.get("velocity", [0.0, 0.0, 0.0]), f"{k}.velocity"),
                     v.vec3(s.get("angular_velocity", [0.0, 0.0, 0.0]), f"{k}.angular_velocity"), pivot, friction,
                     v.time_fn(s["time"], f"{k}.time") if "time" in s else TimeFunction("constant"), stiffness, k,
                     static_friction=static, constraint=stiff == "constraint")


def _material(v, name, m, k):
    v.table(m, k, {"model", "density", "youngs_modulus", "poissons_ratio", "fracture_energy",
                   "critical_stretch", "compressive_critical_stretch", "influence", "failure", "flexural_strength",
                   "compressive_strength", "compressive_strength_rate", "pressure_hardening", "flexural_failure"},
            ("model", "density", "youngs_modulus"))
    model = v.string(m["model"], f"{k}.model", ("pmb", "lps"))
    density = v.bounded(m["density"], f"{k}.density", DENSITY_RANGE, " kg/m³")
    e = v.bounded(m["youngs_modulus"], f"{k}.youngs_modulus", YOUNGS_MODULUS_RANGE, " Pa")
    if model == "lps" and "poissons_ratio" not in m:
        v.err(f"{k}.poissons_ratio", "is required for the state-based model (any 0 < ν < 0.5)")
    nu = v.number(m.get("poissons_ratio", 0.25), f"{k}.poissons_ratio")
    if model == "pmb" and abs(nu - 0.25) > 1e-12:
        v.err(f"{k}.poissons_ratio", f"bond-based PD (pmb) in 3-D admits only 0.25, got {nu:g}; omit it or use model = \"lps\"")
    if not 0 < nu < 0.5:
        v.err(f"{k}.poissons_ratio", f"must lie strictly between 0 and 0.5, got {nu:g}")
    if "influence" in m and model != "lps":
        v.err(f"{k}.influence", "applies to the state-based model (lps) only")
    influence = v.string(m.get("influence", "constant"), f"{k}.influence", ("constant", "inverse_length"))
    failure = v.string(m.get("failure", "stretch"), f"{k}.failure", ("stretch", "energy"))
    if failure == "energy" and "fracture_energy" not in m:
        v.err(f"{k}.failure", "the energy criterion is calibrated from fracture_energy; give it instead of critical_stretch")
    if sum(x in m for x in ("fracture_energy", "critical_stretch", "flexural_strength")) != 1:
        v.err(k, "needs exactly one of fracture_energy, critical_stretch or flexural_strength")
    g0 = (v.bounded(m["fracture_energy"], f"{k}.fracture_energy", FRACTURE_ENERGY_RANGE, " J/m²")
          if "fracture_energy" in m else None)
    s0 = (v.bounded(m["critical_stretch"], f"{k}.critical_stretch", CRITICAL_STRETCH_RANGE, "")
          if "critical_stretch" in m else None)
    sc = (v.bounded(m["compressive_critical_stretch"], f"{k}.compressive_critical_stretch",
                    COMPRESSIVE_STRETCH_RANGE, "") if "compressive_critical_stretch" in m else None)
    sf = (v.bounded(m["flexural_strength"], f"{k}.flexural_strength", STRENGTH_RANGE, " Pa")
          if "flexural_strength" in m else None)
    if "compressive_strength" in m and sc is not None:
        v.err(f"{k}.compressive_strength", "give it or compressive_critical_stretch, not both")
    if "compressive_strength_rate" in m and "compressive_strength" not in m:
        v.err(f"{k}.compressive_strength_rate", "needs compressive_strength (the strength at reference_rate)")
    cs = (v.bounded(m["compressive_strength"], f"{k}.compressive_strength", STRENGTH_RANGE, " Pa")
          if "compressive_strength" in m else None)
    rate = _rate_law(v, m["compressive_strength_rate"], f"{k}.compressive_strength_rate") \
        if "compressive_strength_rate" in m else None
    alpha = v.number(m["pressure_hardening"], f"{k}.pressure_hardening") if "pressure_hardening" in m else 0.0
    if not 0.0 <= alpha <= 10.0:
        v.err(f"{k}.pressure_hardening", f"must lie between 0 and 10 (ν/(1 − 2ν), ½ for pmb, ends splitting under "
              f"uniaxial compression), got {alpha:g}")
    if alpha and failure == "energy":
        v.err(f"{k}.pressure_hardening", "raises the critical stretch: it applies to failure = \"stretch\", not \"energy\"")
    held = v.string(m.get("flexural_failure", "outer_layer"), f"{k}.flexural_failure", ("outer_layer", "surface"))
    if held == "surface" and sf is None:
        v.err(f"{k}.flexural_failure", "\"surface\" holds flexural_strength at a thin body's face; give flexural_strength")
    if held == "surface" and alpha:
        v.err(f"{k}.flexural_failure", "\"surface\" is not combined with pressure_hardening")
    return Material(name, model, density, e, nu, g0, s0, sc, influence, failure, flexural_strength=sf,
                    compressive_strength=cs, compressive_strength_rate=rate, pressure_hardening=alpha or 0.0,
                    flexural_failure=held)


def _rate_law(v, r, k):
    """compressive_strength_rate = { exponent, reference_rate, lowest_rate, highest_rate } (docs/theory.md §15)."""
    v.table(r, k, {"exponent", "reference_rate", "lowest_rate", "highest_rate"}, ("exponent",))
    m = v.number(r["exponent"], f"{k}.exponent")
    if not -1 <= m <= 1:
        v.err(f"{k}.exponent", f"must lie between -1 and 1 (ice: 0.15, Jones 1997), got {m:g}")
    out = {"exponent": m}
    for key, default in (("reference_rate", 1.0), ("lowest_rate", 1e-3), ("highest_rate", 1e3)):
        out[key] = v.bounded(r.get(key, default), f"{k}.{key}", RATE_RANGE, " 1/s")
    if not out["lowest_rate"] < out["highest_rate"]:
        v.err(f"{k}.highest_rate", f"must exceed lowest_rate ({out['lowest_rate']:g} 1/s), got {out['highest_rate']:g}")
    return out


def _unique(v, b, k, names):
    if "name" not in b:
        return None
    n = _name(v, b["name"], f"{k}.name")
    if n in names:
        v.err(f"{k}.name", f"{n!r} is used twice")
    names.add(n)
    return n


def _body_ref(v, b, k, bodies):
    name = v.string(b["body"], f"{k}.body")
    if name not in bodies:
        v.err(f"{k}.body", f"no body named {name!r} (have: {', '.join(bodies)})")
    return name
