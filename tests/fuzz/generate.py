"""Malformed case files for `icepd check` and `icepd run` (issue 31), generated deterministically.

Each case is one folder `case_NNNN/` holding `case.toml` and the files it names (points, tables,
meshes, and bad ones: symlink loops, /dev/zero, binary garbage, truncated STLs). Cases are mutations of
small valid bases (PMB with tables, LPS on a points file, two bodies in contact, structures, an
interface), from mild ones that keep the case valid (so `run` is exercised) to wrong types, absurd
magnitudes, broken files and broken TOML. Case i depends only on (seed, i): the first 200 of a full
corpus are the quick corpus.

    python tests/fuzz/generate.py OUT [--count N] [--seed S]
"""
from __future__ import annotations

import argparse
import copy
import json
import math
import os
import random
import shutil
import struct
from icepd.case.toml import tomllib
from pathlib import Path

import tomli_w

SEED = 31

PMB = """
title = "fuzz pmb"
[time]
end = 1.0e-5
[output]
history_every = 2.0e-6
frame_every = 5.0e-6
fields = ["damage", "displacement", "velocity"]
[materials.ice]
model = "pmb"
density = 900.0
youngs_modulus = 7.0e9
fracture_energy = 10.0
[bodies.plate]
material = "ice"
spacing = 0.002
horizon = 3.015
shape = { box = { min = [0.0, 0.0, 0.0], max = [0.02, 0.016, 0.006] } }
holes = [ { sphere = { center = [0.01, 0.008, 0.003], radius = 0.003 } } ]
[[boundaries]]
name = "pull"
body = "plate"
region = { box = { min = [-1.0, 0.012, -1.0], max = [1.0, 1.0, 1.0] } }
velocity = { y = 1.0 }
time = { table = "ramp.csv" }
[[boundaries]]
name = "hold"
body = "plate"
region = { box = { min = [-1.0, -1.0, -1.0], max = [1.0, 0.004, 1.0] } }
fixed = ["x", "y", "z"]
[[loads]]
name = "push"
body = "plate"
region = { sphere = { center = [0.018, 0.008, 0.003], radius = 0.003 } }
force = [0.0, 0.0, -20.0]
time = { half_sine = { duration = 5.0e-6 } }
"""

LPS = """
[time]
end = 1.0e-5
[output]
history_every = 2.5e-6
max_displacement = ["block"]
fields = ["damage", "strain_energy_density", "force"]
[materials.ice]
model = "lps"
density = 900.0
youngs_modulus = 5.0e9
poissons_ratio = 0.3
influence = "inverse_length"
failure = "energy"
fracture_energy = 1.0
[bodies.block]
material = "ice"
spacing = 0.002
horizon = 3.015
shape = { points = "block.csv" }
velocity = [0.0, 0.0, -2.0]
[[loads]]
body = "block"
region = { box = { min = [-1.0, -1.0, 0.004], max = [1.0, 1.0, 1.0] } }
force = [0.0, 0.0, -10.0]
time = { ramp = { duration = 4.0e-6 } }
"""

TWO = """
[time]
end = 1.0e-5
[output]
history_every = 2.0e-6
fields = ["damage", "contact_force"]
line_load = { body = "base", axis = "x", component = "z", bins = 5 }
[materials.ice]
model = "pmb"
density = 900.0
youngs_modulus = 7.0e9
critical_stretch = 1.0e-3
[materials.steel]
model = "pmb"
density = 7800.0
youngs_modulus = 2.1e11
critical_stretch = 0.01
[bodies.base]
material = "steel"
spacing = 0.002
horizon = 3.015
shape = { box = { min = [0.0, 0.0, 0.0], max = [0.02, 0.02, 0.004] } }
[bodies.ice]
material = "ice"
spacing = 0.002
horizon = 3.015
shape = { box = { min = [0.0, 0.0, 0.004], max = [0.02, 0.02, 0.01] } }
velocity = [0.0, 0.0, -5.0]
[contact]
short_range = true
short_range_factor = 15.0
reference_factor = 0.9
"""

STRUCTURES = """
[time]
end = 1.0e-5
[output]
history_every = 2.0e-6
[materials.ice]
model = "pmb"
density = 900.0
youngs_modulus = 7.0e9
fracture_energy = 10.0
[bodies.ice]
material = "ice"
spacing = 0.002
horizon = 3.015
shape = { box = { min = [0.0, 0.0, 0.0], max = [0.02, 0.02, 0.006] } }
[structures.floor]
shape = { plane = { point = [0.0, 0.0, -0.001], normal = [0.0, 0.0, 1.0] } }
[structures.ball]
shape = { sphere = { center = [0.01, 0.01, 0.012], radius = 0.004 } }
velocity = [0.0, 0.0, -10.0]
time = { ramp = { duration = 2.0e-6 } }
[structures.block]
shape = { mesh = { file = "block.stl", scale = 1.0, translate = [0.03, 0.01, 0.003] } }
velocity = [-5.0, 0.0, 0.0]
angular_velocity = [0.0, 0.0, 10.0]
friction = 0.1
contact_stiffness = "auto"
"""

INTERFACE = """
[time]
end = 1.0e-5
[output]
history_every = 2.0e-6
fields = ["damage", "detachment"]
[materials.ice]
model = "pmb"
density = 900.0
youngs_modulus = 9.0e9
fracture_energy = 1.0
[materials.aluminium]
model = "pmb"
density = 2700.0
youngs_modulus = 7.0e10
critical_stretch = 1.0
[bodies.ice]
material = "ice"
spacing = 0.002
horizon = 3.015
shape = { box = { min = [0.0, 0.0, 0.004], max = [0.02, 0.02, 0.008] } }
[bodies.skin]
material = "aluminium"
spacing = 0.002
horizon = 3.015
shape = { box = { min = [0.0, 0.0, 0.0], max = [0.02, 0.02, 0.004] } }
[[boundaries]]
name = "shake"
body = "skin"
region = { box = { min = [-1.0, -1.0, -1.0], max = [1.0, 1.0, 0.002] } }
velocity = [0.0, 0.0, 2.0]
time = { table = "pulse.csv" }
[[interfaces]]
name = "glue"
bodies = ["ice", "skin"]
normal = [0.0, 0.0, 1.0]
tensile_fracture_energy = 1.0
shear_fracture_energy = 0.5
"""


def _grid_csv(n=(8, 8, 3), dx=0.002):
    return "x,y,z,volume\n" + "".join(f"{(i + 0.5) * dx},{(j + 0.5) * dx},{(k + 0.5) * dx},{dx ** 3}\n"
                                      for i in range(n[0]) for j in range(n[1]) for k in range(n[2]))


def _box_stl(size=0.01):
    """A closed, outward binary STL cube of edge `size` centred on the origin."""
    h = size / 2
    v = [(x, y, z) for x in (-h, h) for y in (-h, h) for z in (-h, h)]
    faces = [(0, 1, 3), (0, 3, 2), (4, 6, 7), (4, 7, 5), (0, 4, 5), (0, 5, 1),
             (2, 3, 7), (2, 7, 6), (0, 2, 6), (0, 6, 4), (1, 5, 7), (1, 7, 3)]
    return _stl_bytes([[v[i] for i in f] for f in faces])


def _stl_bytes(tris, count=None):
    body = b"".join(struct.pack("<3f", 0, 0, 0) + b"".join(struct.pack("<3f", *p) for p in t) + b"\0\0" for t in tris)
    return b"fuzz".ljust(80, b" ") + struct.pack("<I", len(tris) if count is None else count) + body


BASES = {
    "pmb": (PMB, {"ramp.csv": "t,factor\n0,0\n5e-6,1\n1e-5,1\n"}),
    "lps": (LPS, {"block.csv": _grid_csv()}),
    "two": (TWO, {}),
    "structures": (STRUCTURES, {"block.stl": _box_stl()}),
    "interface": (INTERFACE, {"pulse.csv": "t,factor\n0,0\n2e-6,1\n4e-6,0\n1e-5,0\n"}),
}

# values that are wrong in most places, or absurd where a number is right
WEIRD = [0, -1, 0.0, -0.0, 1e-300, 1e300, 1e29, -1e29, 1e-29, math.nan, math.inf, -math.inf, True, False,
         "x", "", "constant", "pmb", [], [1, 2], [1.0, 2.0, 3.0, 4.0], [0.0, 0.0, 0.0], {}, {"a": 1},
         {"box": 1}, 2.9e8, -2.9e8, 3, 10**40, -10**40, 0.25, 1e30, 1.0000001e30, "../" * 3, "é" * 3]
MILD = [0.5, 0.9, 1.1, 2.0, 3.0, -1.0]


def leaves(d, prefix=()):
    """Every path to a value in nested tables and lists."""
    out = []
    items = d.items() if isinstance(d, dict) else enumerate(d) if isinstance(d, list) else ()
    for k, v in items:
        out.append(prefix + (k,))
        out += leaves(v, prefix + (k,))
    return out


def _at(d, path):
    for p in path[:-1]:
        d = d[p]
    return d, path[-1]


def _numbers(d):
    return [p for p in leaves(d) if _is_number(_at(d, p)[0][p[-1]])]


def _is_number(x):
    return isinstance(x, (int, float)) and not isinstance(x, bool)


# --- mutations of the parsed case: each takes (rng, case dict, folder) and returns a description ---

def set_weird(rng, case, folder):
    path = rng.choice(leaves(case))
    d, k = _at(case, path)
    d[k] = copy.deepcopy(rng.choice(WEIRD))
    return f"set {_key(path)} = {d[k]!r}"[:200]


def delete(rng, case, folder):
    path = rng.choice(leaves(case))
    d, k = _at(case, path)
    del d[k]
    return f"delete {_key(path)}"


def extra_key(rng, case, folder):
    tables = [()] + [p for p in leaves(case) if isinstance(_at(case, p)[0][p[-1]], dict)]
    path = rng.choice(tables)
    d = case if not path else _at(case, path)[0][path[-1]]
    name = rng.choice(["bogus", "end", "min", "radius", "Density", "velocity", "x"])
    d[name] = rng.choice(WEIRD)
    return f"add {_key(path + (name,))}"


def scale(rng, case, folder, factors=None):
    paths = _numbers(case)
    if not paths:
        return "no number to scale"
    path = rng.choice(paths)
    d, k = _at(case, path)
    f = rng.choice(factors or [1e29, 1e-29, -1.0, 0.0, 1e6, 1e-6, 1e3, 1e-3])
    d[k] = d[k] * f
    return f"scale {_key(path)} by {f:g}"


def mild(rng, case, folder):
    return scale(rng, case, folder, MILD)


def absurd_physics(rng, case, folder):
    """Magnitudes no real case has, most of them within the range of numbers (|x| <= 1e30)."""
    bodies, mats = list(case.get("bodies") or ["none"]), list(case.get("materials") or ["none"])
    speed = rng.choice([1e29, 2.9e8, 2.99792458e8, -1e29, 1e4])  # up to, and past, the speed of light
    choices = [(("bodies", rng.choice(bodies)), "velocity", [speed, 0.0, 0.0]),
               (("materials", rng.choice(mats)), "youngs_modulus", rng.choice([1e-29, 1e29, 1e3, 1e13])),
               (("materials", rng.choice(mats)), "density", rng.choice([1e29, 1e-29, 1.0, 1e5])),
               (("time",), "end", rng.choice([1e29, 1e-29, 1e3, 1e-9])),
               (("bodies", rng.choice(bodies)), "spacing", rng.choice([1e-9, 1e29, 1e-5, 0.2]))]
    for name in case.get("structures") or {}:
        choices.append((("structures", name), "velocity", [0.0, 0.0, rng.choice([-1e29, 2.9e8, -1e4])]))
        choices.append((("structures", name), "angular_velocity", [0.0, 0.0, rng.choice([1e29, 1e6])]))
        choices.append((("structures", name), rng.choice(["contact_stiffness", "friction"]), rng.choice([1e29, 1e-29])))
    for i, _ in enumerate(case.get("loads") or []):
        choices.append((("loads", i), "force", [0.0, rng.choice([1e29, -1e29, 1e15]), 0.0]))
    for i, _ in enumerate(case.get("boundaries") or []):
        choices.append((("boundaries", i), "velocity", [rng.choice([1e29, -2.9e8, 1e3]), 0.0, 0.0]))
    table, key, value = rng.choice(choices)
    d = case
    for p in table:
        d = d[p] if isinstance(d, dict) and p in d or isinstance(d, list) and isinstance(p, int) else None
    if not isinstance(d, dict):
        return "no place for an absurd value"
    d[key] = value
    return f"absurd {_key(table + (key,))} = {value!r}"


def absurd_table(rng, case, folder):
    """A table time function's factors of 1e29 or 1e300 (or a time of 1e29 s)."""
    tables = [p for p in (case.get("boundaries") or []) + (case.get("loads") or [])
              if isinstance(p, dict) and isinstance(p.get("time"), dict) and "table" in p["time"]]
    if not tables:
        return "no table"
    f = rng.choice(["1e29", "1e300", "-1e29", "1e-300"])
    t = rng.choice(["1e-5", "1e29"])
    rng.choice(tables)["time"] = {"table": _write(folder, "factors.csv", f"t,factor\n0,0\n5e-6,{f}\n{t},{f}\n")}
    return f"table factors {f} to t = {t}"


def absurd_output(rng, case, folder):
    """Output every step, checkpoints every step, pictures, or output nothing."""
    o = case.setdefault("output", {})
    key, value = rng.choice([("history_every", 1e-29), ("frame_every", 1e-29), ("checkpoint_every", 1e-29),
                             ("checkpoint_every", 2e-6), ("checkpoint_wall_seconds", 1e-29),
                             ("pictures_at", [0.0, 5e-6, 1e-5]), ("fields", []), ("fragments", False),
                             ("history_every", 1e29), ("frame_every", 1e29)])
    o[key] = value
    return f"output.{key} = {value!r}"


def huge_bodies(rng, case, folder):
    """Two bodies of about 9e6 particles each (the memory guard should refuse them)."""
    case.setdefault("bodies", {})
    for name, z0 in (("big1", 10.0), ("big2", 20.0)):
        box = {"min": [0.0, 0.0, z0], "max": [0.3, 0.3, z0 + 0.1]}
        case["bodies"][name] = {"material": next(iter(case.get("materials", {"ice": 0}))), "spacing": 0.001,
                                "horizon": 3.015, "shape": {"box": box}}
    return "two bodies of 9e6 particles"


def swap_time_function(rng, case, folder):
    holders = [p for p in leaves(case) if p[-1] == "time" and p[0] != "time"]
    tf = rng.choice(["constant", {"ramp": {"duration": 3e-6}}, {"half_sine": {"duration": 1e-5}},
                     {"table": "ramp.csv"}, {"table": "missing.csv"}, {"ramp": {"duration": 0}}, {"cubic": {}}])
    if not holders:
        return "no time function"
    d, k = _at(case, rng.choice(holders))
    d[k] = tf
    return f"time function {tf!r}"


def retype(rng, case, folder):
    """A table as a list, a list as a table, a number as a string."""
    path = rng.choice(leaves(case))
    d, k = _at(case, path)
    x = d[k]
    d[k] = list(x.values()) if isinstance(x, dict) else dict(enumerate(map(str, x))) if isinstance(x, list) else str(x)
    if isinstance(d[k], dict):
        d[k] = {str(a): b for a, b in d[k].items()}
    return f"retype {_key(path)}"


# --- mutations of the files a case names ---

def _file_refs(case):
    return [p for p in leaves(case) if p[-1] in ("points", "table", "file") and isinstance(_at(case, p)[0][p[-1]], str)]


def bad_file(rng, case, folder):
    """Point a file reference (or add a points body) at a broken file."""
    refs = _file_refs(case)
    if not refs:  # give the first body a points file to break
        body = next(iter(case.get("bodies", {}) or {}), None)
        if body is None or not isinstance(case["bodies"][body], dict):
            return "no file to break"
        case["bodies"][body]["shape"] = {"points": "p.csv"}
        (folder / "p.csv").write_text(_grid_csv((5, 5, 2)))
        refs = _file_refs(case)
    path = rng.choice(refs)
    d, k = _at(case, path)
    kind = {"points": "points", "table": "table", "file": "mesh"}[k]
    name, what = rng.choice(FILE_DEFECTS)(rng, folder, kind)
    d[k] = name
    return f"{_key(path)}: {what}"


def _write(folder, name, data):
    (folder / name).write_bytes(data if isinstance(data, bytes) else data.encode())
    return name


def _symlink(folder, name, target):
    os.symlink(target, folder / name)
    return name


def _loop(rng, folder, kind):
    _symlink(folder, "loop_b", "loop_a")
    return _symlink(folder, "loop_a", "loop_b"), "symlink loop"


def _self_loop(rng, folder, kind):
    return _symlink(folder, "self", "self"), "symlink to itself"


def _dev_zero(rng, folder, kind):
    return _symlink(folder, "zero.dat", "/dev/zero"), "/dev/zero"


def _long_name(rng, folder, kind):
    return "n" * rng.choice([256, 300, 5000]) + ".csv", "name too long"


def _nul_name(rng, folder, kind):
    return "a\0b.csv", "NUL in the name"


def _newline_name(rng, folder, kind):
    return "a\nb.csv", "newline in the name"


def _folder(rng, folder, kind):
    (folder / "sub").mkdir()
    return "sub", "a folder"


def _missing(rng, folder, kind):
    return rng.choice(["nope.csv", "../../../nope.stl", "", "/", "."]), "missing or not a file"


def _garbage(rng, folder, kind):
    data = bytes(rng.randrange(256) for _ in range(rng.choice([0, 1, 83, 84, 500])))
    return _write(folder, "garbage.bin", data), "binary garbage"


def _bad_csv(rng, folder, kind):
    ncols = 4 if kind == "points" else 2
    good = _grid_csv((4, 4, 2)) if kind == "points" else "t,factor\n0,0\n1e-6,1\n2e-6,1\n"
    lines = good.splitlines()
    defect, fix = rng.choice([
        ("a short row", lambda ls: ls + [",".join(["1"] * (ncols - 1))]),
        ("a long row", lambda ls: ls + [",".join(["1"] * (ncols + 1))]),
        ("text", lambda ls: ls + [",".join(["abc"] * ncols)]),
        ("nan", lambda ls: ls + [",".join(["nan"] * ncols)]),
        ("inf", lambda ls: ls + [",".join(["inf"] * ncols)]),
        ("1e400", lambda ls: ls + [",".join(["1e400"] * ncols)]),
        ("1e29", lambda ls: ls[:-1] + [",".join(["1e29"] * ncols)]),
        ("1e300", lambda ls: ls[:-1] + [",".join(["1e300"] * ncols)]),
        ("negative", lambda ls: ls + [",".join(["-1"] * ncols)]),
        ("only a header", lambda ls: ls[:1]),
        ("empty", lambda ls: []),
        ("a header out of order", lambda ls: [",".join(reversed(ls[0].split(",")))] + ls[1:]),
        ("repeated rows", lambda ls: ls + ls[1:3]),
        ("two headers", lambda ls: ls[:1] + ls),
        ("one row", lambda ls: ls[:2]),
        ("decreasing", lambda ls: ls[:1] + ls[:0:-1]),
        ("semicolons", lambda ls: [r.replace(",", ";") for r in ls]),
        ("a huge field", lambda ls: ls + ["1" * 200000 + ",1" * (ncols - 1)]),
        ("a NUL byte", lambda ls: ls + ["1\0,2"]),
        ("a point at 1e29 m", lambda ls: ls + [f"1e29,0,0{',8e-9' if ncols == 4 else ''}"]),
    ])
    data = "\n".join(fix(lines)) + "\n"
    raw = data.encode() if rng.random() < 0.9 else b"\xff\xfe" + data.encode("utf-16-le")
    return _write(folder, "bad.csv", raw), f"csv with {defect}"


def _bad_stl(rng, folder, kind):
    tris = [[(0, 0, 0), (1, 0, 0), (0, 1, 0)]] * 4
    defect, data = rng.choice([
        ("a wrong triangle count", _stl_bytes(tris, count=1000)),
        ("a huge triangle count", _stl_bytes(tris, count=2**32 - 1)),
        ("truncated", _box_stl()[:rng.randrange(1, 600)]),
        ("an open surface", _stl_bytes(tris)),
        ("NaN vertices", _stl_bytes([[(math.nan, 0, 0), (1, 0, 0), (0, 1, 0)]] * 12)),
        ("1e38 vertices", _stl_bytes([[(1e38, 0, 0), (0, 1e38, 0), (0, 0, 1e38)]] * 4)),
        ("ascii garbage", b"solid x\nfacet nonsense\n"),
        ("an empty ascii solid", b"solid x\nendsolid x\n"),
        ("header only", _stl_bytes([], count=0)),
    ])
    name = rng.choice(["bad.stl", "bad.STL", "bad.obj", "bad.ply", "bad"])
    return _write(folder, name, data), f"mesh with {defect} as {name}"


FILE_DEFECTS = [_loop, _self_loop, _dev_zero, _long_name, _nul_name, _newline_name, _folder, _missing, _garbage,
                _bad_csv, _bad_csv, _bad_stl, _bad_stl]

# --- mutations of the text ---


def truncate(rng, text):
    return text[:rng.randrange(len(text))], "truncated"


def garbage_bytes(rng, text):
    i = rng.randrange(len(text))
    return text[:i] + rng.choice(["\0", "\x1b[2J", "\ufffd", "[[[", "= =", "\"", "}", "\udcff"]) + text[i:], "garbage"


def huge_integer(rng, text):
    digits = rng.choice([25, 31, 400, 4300, 4301, 5000, 100000])
    return _replace_a_number(rng, text, "1" + "0" * (digits - 1)), f"an integer of {digits} digits"


def deep_nesting(rng, text):
    depth = rng.choice([10, 33, 200, 2000, 5000])
    value = rng.choice(["{ a = " * depth + "1" + " }" * depth, "[" * depth + "]" * depth])
    return f"x = {value}\n" + text, f"nested {depth} deep"


def duplicate_line(rng, text):
    lines = text.splitlines()
    i = rng.randrange(len(lines))
    return "\n".join(lines[:i + 1] + lines[i:]) + "\n", "a line twice"


def crlf_bom(rng, text):
    return "\ufeff" + text.replace("\n", "\r\n"), "BOM and CRLF"


def special_floats(rng, text):
    new = rng.choice(["nan", "-nan", "+inf", "-inf", "1e400", "-1e-400", "0x7fffffff", "9223372036854775808", "1_000",
                      "0o777", "1e", ".5"])
    return _replace_a_number(rng, text, new), "special float"


def long_string(rng, text):
    n = rng.choice([10**3, 10**6])
    return text.replace('"ice"', '"' + "i" * n + '"', 1) if '"ice"' in text else text, f"a {n}-character name"


def _replace_a_number(rng, text, new):
    import re

    spots = [m.span() for m in re.finditer(r"(?<=[=\[, ])-?[0-9][0-9.e+-]*", text)]
    if not spots:
        return text
    a, b = rng.choice(spots)
    return text[:a] + new + text[b:]


TEXT_MUTATIONS = [truncate, garbage_bytes, huge_integer, huge_integer, deep_nesting, duplicate_line, crlf_bom,
                  special_floats, special_floats, long_string]
# weights: mild and absurd-but-valid ones often, so that many cases are still accepted and run
CASE_MUTATIONS = [(mild, 10), (absurd_physics, 8), (absurd_table, 2), (absurd_output, 3), (swap_time_function, 3),
                  (set_weird, 8), (delete, 4), (extra_key, 2), (scale, 6), (retype, 2), (bad_file, 7), (huge_bodies, 1)]


def _key(path):
    out = ""
    for p in path:
        out += f"[{p}]" if isinstance(p, int) else (f".{p}" if out else str(p))
    return out


def _dump(case):
    """TOML text of `case`; None values dropped (TOML has none)."""
    def clean(x):
        if isinstance(x, dict):
            return {str(k): clean(v) for k, v in x.items() if v is not None}
        if isinstance(x, list):
            return [clean(v) for v in x if v is not None]
        return x
    return tomli_w.dumps(clean(case))


def make_case(folder: Path, seed: int, i: int):
    """Write case i into `folder`; return its description."""
    rng = random.Random(f"{seed}-{i}")
    base = rng.choice(sorted(BASES))
    text, files = BASES[base]
    folder.mkdir(parents=True)
    for name, data in files.items():
        _write(folder, name, data)
    case = tomllib.loads(text)
    done = [base]
    mutations = [m for m, w in CASE_MUTATIONS for _ in range(w)]
    for _ in range(rng.choice([0, 1, 1, 1, 2, 2, 3])):
        try:
            done.append(rng.choice(mutations)(rng, case, folder))
        except (KeyError, IndexError, TypeError, AttributeError, FileExistsError, ValueError) as e:
            done.append(f"(mutation skipped: {type(e).__name__})")
    try:
        out = _dump(case)
    except (TypeError, ValueError):  # tomli_w cannot write it (e.g. a list of mixed tables)
        out = text
        done.append("(case mutations dropped: not writable)")
    if rng.random() < 0.25:
        out, what = rng.choice(TEXT_MUTATIONS)(rng, out)
        done.append(what)
    data = out.encode("utf-8", "surrogateescape")
    (folder / "case.toml").write_bytes(data if rng.random() > 0.02 else data[:50] + b"\xc3\x28" + data[50:])
    return {"case": f"{folder.name}/case.toml", "base": base, "mutations": done[1:]}


def generate(out: Path, count: int, seed: int = SEED):
    """Write `count` cases into `out` (emptied first) and `out/cases.json`; return the descriptions."""
    out = Path(out)
    if out.exists():
        shutil.rmtree(out)
    out.mkdir(parents=True)
    cases = [make_case(out / f"case_{i:04d}", seed, i) for i in range(count)]
    (out / "cases.json").write_text(json.dumps(cases, indent=1))
    return cases


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("out")
    p.add_argument("--count", type=int, default=1000)
    p.add_argument("--seed", type=int, default=SEED)
    a = p.parse_args(argv)
    cases = generate(Path(a.out), a.count, a.seed)
    print(f"{len(cases)} cases -> {a.out}")


if __name__ == "__main__":
    main()
