"""The case parser's validator bound to one file (`_V`): typed values within ranges, names, shapes,
time functions, and the data files a case refers to (points, tables), each refusal a CaseError
naming the file and the key."""
from __future__ import annotations
import array
import csv
import errno
import math
import os
import stat
from pathlib import Path
from ..errors import CaseError
from .records import Shape, TimeFunction


# Input sizes: a case file is a few kB, points, table and mesh files what memory can hold; a valid case
# nests tables and arrays 5 deep at most.
MAX_CASE_BYTES = 16 * 2**20
MAX_DATA_BYTES = 2 * 2**30
MAX_DEPTH = 32
# Numbers are SI; a magnitude above this is refused as out of range (case-format.md).
MAX_MAGNITUDE = 1e30
OUT_OF_RANGE = "is out of range (|value| > 1e30)"
MAX_NAME = 128  # characters in a material, body, boundary, load, structure or interface name
# Physically possible material and interface input, wide enough for any real solid: outside them the
# number is a slip (units, a lost exponent), not a material.
STRENGTH_RANGE = (1.0e3, 1.0e10)  # Pa: from snow (kPa) to steels (GPa)
DENSITY_RANGE = (1.0, 1.0e5)  # kg/m³: aerogels ~1, ice 900, osmium 22,590
YOUNGS_MODULUS_RANGE = (1.0e3, 1.0e13)  # Pa: soft gels ~1 kPa, ice 9e9, diamond 1.2e12
FRACTURE_ENERGY_RANGE = (1.0e-3, 1.0e8)  # J/m²: twice a surface energy (~0.1) to tough steels' ~1e6
CRITICAL_STRETCH_RANGE = (0.0, 10.0)  # rubber breaks near 7 (700% elongation)
LEAST_RESTITUTION = 0.05  # ζ = 1.95; 0.02 (ζ = 3.3) ran away at 0.7 of the stable step (tests/granular.rs)
RATE_RANGE = (1.0e-9, 1.0e9)  # 1/s: from creep to shock
COMPRESSIVE_STRETCH_RANGE = (0.0, 1.0)  # a bond cannot shorten by more than its length

COMPONENTS = ("x", "y", "z")
FIELDS = ("damage", "displacement", "velocity", "strain_energy_density", "force", "detachment", "contact_force",
          "stress", "strain", "dilatation", "reference_position")
NOT_YET = {}
STRUCTURE_SHAPES = ("plane", "box", "cylinder", "sphere", "cone", "wedge", "mesh", "hull", "propeller")


class _V:
    """Validation helpers bound to one file."""

    def __init__(self, path):
        self.file = Path(path).name if path else "<case>"
        self.dir = Path(path).parent if path else Path(".")
        self.last = None  # the key checked last: named by the safety net in _guarded

    def err(self, key, reason):
        raise CaseError(self.file, key, reason)

    def table(self, v, key, allowed, required=()):
        self.last = key
        if not isinstance(v, dict):
            self.err(key, f"must be a table, got {_kind(v)}")
        for k in v:
            if k not in allowed:
                hint = f" (allowed: {', '.join(sorted(allowed))})" if allowed else ""
                self.err(f"{key}.{k}" if key else k, f"unknown key{hint}")
        for k in required:
            if k not in v:
                self.err(f"{key}.{k}" if key else k, "is required")
        return v

    def number(self, v, key, positive=False, nonneg=False):
        self.last = key
        if isinstance(v, bool) or not isinstance(v, (int, float)):
            self.err(key, f"must be a number, got {_kind(v)}")
        if isinstance(v, float) and not math.isfinite(v):
            self.err(key, f"must be finite, got {v}")
        if abs(v) > MAX_MAGNITUDE:  # an int compares exactly, however large
            self.err(key, f"{OUT_OF_RANGE}, got {_show(v)}")
        v = float(v)
        if positive and not v > 0:
            self.err(key, f"must be positive, got {v:g}")
        if nonneg and v < 0:
            self.err(key, f"must not be negative, got {v:g}")
        return v

    def bounded(self, v, key, limits, unit):
        """A positive number within `limits` (one of the *_RANGE constants)."""
        x = self.number(v, key, positive=True)
        if not limits[0] <= x <= limits[1]:
            self.err(key, f"must lie between {limits[0]:g} and {limits[1]:g}{unit} (what real materials span), "
                          f"got {x:g}")
        return x

    def integer(self, v, key, minimum=None):
        self.last = key
        if isinstance(v, bool) or not isinstance(v, int):
            self.err(key, f"must be a whole number, got {_show(v)}")
        if minimum is not None and v < minimum:
            self.err(key, f"must be at least {minimum}, got {_show(v)}")
        return v

    def boolean(self, v, key):
        self.last = key
        if not isinstance(v, bool):
            self.err(key, f"must be true or false, got {_kind(v)}")
        return v

    def string(self, v, key, choices=None):
        self.last = key
        if not isinstance(v, str):
            self.err(key, f"must be a string, got {_kind(v)}")
        if choices is not None and v not in choices:
            self.err(key, f"must be one of {', '.join(repr(c) for c in choices)}, got {v!r}")
        return v

    def vec3(self, v, key):
        self.last = key
        if not isinstance(v, list) or len(v) != 3:
            self.err(key, f"must be a list of 3 numbers, got {_kind(v)}")
        return [self.number(x, f"{key}[{i}]") for i, x in enumerate(v)]

    def file_path(self, v, key):
        """The regular file that the name `v` names, relative to the case file."""
        name = self.string(v, key)
        p = self.dir / name
        why = _unreadable(p, MAX_DATA_BYTES)
        if why == "file not found":
            self.err(key, f"file not found: {name} (looked in {self.dir})")
        if why:
            self.err(key, f"{name} {why}")
        return p.resolve()

    def shape(self, v, key, allow_points=True):
        self.last = key
        kinds = ("box", "cylinder", "sphere") + (("points",) if allow_points else ())
        if not isinstance(v, dict) or len(v) != 1:
            extra = sorted(set(v) - set(kinds)) if isinstance(v, dict) and set(v) & set(kinds) else []
            self.err(f"{key}.{extra[0]}" if extra else key, "unknown key" if extra else
                     f"must be a table with exactly one of {', '.join(kinds)}")
        (kind, spec), = v.items()
        if kind not in kinds:
            self.err(f"{key}.{kind}", f"unknown shape (allowed: {', '.join(kinds)})")
        k = f"{key}.{kind}"
        if kind == "points":
            return Shape("points", [], _read_points(self, self.file_path(spec, k), k))
        if kind == "box":
            self.table(spec, k, {"min", "max"}, ("min", "max"))
            lo, hi = self.vec3(spec["min"], f"{k}.min"), self.vec3(spec["max"], f"{k}.max")
            for i in range(3):
                if not hi[i] > lo[i]:
                    self.err(f"{k}.max", f"must exceed min in every component (component {COMPONENTS[i]}: {hi[i]:g} <= {lo[i]:g})")
            return Shape("box", lo + hi)
        if kind == "sphere":
            self.table(spec, k, {"center", "radius"}, ("center", "radius"))
            return Shape("sphere", self.vec3(spec["center"], f"{k}.center") + [self.number(spec["radius"], f"{k}.radius", positive=True)])
        self.table(spec, k, {"base", "axis", "radius", "length"}, ("base", "axis", "radius", "length"))
        axis = self.vec3(spec["axis"], f"{k}.axis")
        if math.hypot(*axis) == 0:
            self.err(f"{k}.axis", "must not be the zero vector")
        return Shape("cylinder", self.vec3(spec["base"], f"{k}.base") + axis + [
            self.number(spec["radius"], f"{k}.radius", positive=True),
            self.number(spec["length"], f"{k}.length", positive=True)])

    def time_fn(self, v, key):
        self.last = key
        if v == "constant":
            return TimeFunction("constant")
        if not isinstance(v, dict) or len(v) != 1:
            kinds = {"ramp", "half_sine", "table"}
            extra = sorted(set(v) - kinds) if isinstance(v, dict) and set(v) & kinds else []
            self.err(f"{key}.{extra[0]}" if extra else key, "unknown key" if extra else
                     'must be "constant" or a table with one of ramp, half_sine, table')
        (kind, spec), = v.items()
        k = f"{key}.{kind}"
        if kind in ("ramp", "half_sine"):
            self.table(spec, k, {"duration"}, ("duration",))
            return TimeFunction(kind, [self.number(spec["duration"], f"{k}.duration", positive=True)])
        if kind == "table":
            t, f = _read_table(self, self.file_path(spec, k), k)
            return TimeFunction("table", t, f)
        self.err(k, "unknown time function (allowed: constant, ramp, half_sine, table)")


def _kind(v):
    return {bool: "a boolean", int: "an integer", float: "a number", str: "a string",
            list: "a list", dict: "a table"}.get(type(v), type(v).__name__)


def _show(v):
    """A number for a message: an integer too long to print by its digit count."""
    if isinstance(v, int) and not isinstance(v, bool) and v.bit_length() > 64:
        return f"an integer of about {int(v.bit_length() * math.log10(2)) + 1} digits"
    return f"{v:g}" if isinstance(v, float) else repr(v)


_OS_REASONS = {errno.ENOENT: "file not found", errno.ENOTDIR: "file not found",
               errno.ELOOP: "is a loop of symbolic links",
               errno.ENAMETOOLONG: "has a name too long for the file system",
               errno.EACCES: "cannot be read (permission denied)"}


def _unreadable(path, limit):
    """Why `path` cannot serve as an input file (None if it can): missing, a folder, a device or pipe,
    a link loop, a bad name, or over `limit` bytes."""
    try:
        st = os.stat(path)
    except ValueError:  # a NUL character
        return "has a NUL character in its name"
    except OSError as e:
        return _OS_REASONS.get(e.errno, f"cannot be read ({e.strerror})")
    if stat.S_ISDIR(st.st_mode):
        return "is a folder, not a file"
    if not stat.S_ISREG(st.st_mode):
        return "is not a regular file (a device, pipe or socket)"
    if st.st_size > limit:
        return f"is {st.st_size / 2**20:,.0f} MiB, more than the {limit / 2**20:,.0f} MiB an input file may hold"
    return None


def _read_text(path, limit):
    """The UTF-8 text of a regular file of at most `limit` bytes; OSError or UnicodeDecodeError."""
    with open(path, "rb") as fh:
        data = fh.read(limit + 1)
    if len(data) > limit:  # it grew since the check
        raise OSError(errno.EFBIG, f"more than {limit} bytes")
    return data.decode("utf-8-sig")


def _numeric_rows(v, path, key, ncols, names):
    """The data rows of a CSV file of `ncols` numbers each (an optional header first), as an (n, ncols)
    array; read row by row into packed floats, so a file of millions of rows fits."""
    import numpy as np

    out, n = array.array("d"), 0
    try:
        with open(path, newline="", encoding="utf-8-sig") as fh:
            rows = (r for r in csv.reader(fh) if r and any(c.strip() for c in r))
            for i, r in enumerate(rows):
                if i == 0 and _header(v, r, path, key, names):
                    continue
                n += 1
                out.extend(_row(v, r, n, path, key, ncols, names))
    except (OSError, UnicodeDecodeError, csv.Error) as e:
        v.err(key, f"cannot read {path.name}: {e}")
    if not n:
        v.err(key, f"{path.name} has no data rows (columns {names})")
    return np.frombuffer(out, dtype=np.float64).reshape(n, ncols)


def _header(v, r, path, key, names):
    """Whether first row `r` is a header; one naming the columns otherwise is refused (they are read by
    position)."""
    try:
        [float(c) for c in r]
        return False
    except ValueError:
        header, expected = [c.strip().lower() for c in r], names.split(",")
        if header != expected and any(h in expected for h in header):
            v.err(key, f"{path.name}: its header {','.join(header)} does not name the columns {names} in "
                       "this order (they are read by position)")
        return True


def _row(v, r, n, path, key, ncols, names):
    """Data row `n` as floats: `ncols` finite numbers within the range of numbers."""
    if len(r) != ncols:
        v.err(key, f"{path.name} row {n}: expected {ncols} columns ({names}), got {len(r)}")
    try:
        vals = [float(c) for c in r]
    except ValueError:
        v.err(key, f"{path.name} row {n}: not a number")
    if not all(math.isfinite(x) for x in vals):
        v.err(key, f"{path.name} row {n}: values must be finite")
    if any(abs(x) > MAX_MAGNITUDE for x in vals):
        v.err(key, f"{path.name} row {n}: {OUT_OF_RANGE}")
    return vals


def _read_points(v, path, key):
    import numpy as np

    rows = _numeric_rows(v, path, key, 4, "x,y,z,volume")
    if (rows[:, 3] <= 0).any():
        v.err(key, f"{path.name}: every volume must be positive")
    _, first, counts = np.unique(rows[:, :3], axis=0, return_index=True, return_counts=True)
    if (counts > 1).any():
        at = rows[first[np.argmax(counts > 1)], :3]
        same = np.flatnonzero((rows[:, :3] == at).all(axis=1))
        v.err(key, f"{path.name}: points {same[0] + 1} and {same[1] + 1} (data rows) coincide at "
                   f"({at[0]:g}, {at[1]:g}, {at[2]:g}); particles need distinct positions")
    return rows


def _read_table(v, path, key):
    rows = _numeric_rows(v, path, key, 2, "t,factor")
    t = rows[:, 0].tolist()
    if len(t) < 2:
        v.err(key, f"{path.name}: needs at least 2 rows")
    if any(b <= a for a, b in zip(t, t[1:])):
        v.err(key, f"{path.name}: times must increase strictly")
    return t, rows[:, 1].tolist()


def _name(v, s, key):
    v.string(s, key)
    if not s or not all(c.isalnum() or c in "_-" for c in s):
        v.err(key, f"names may hold letters, digits, '_' and '-' only, got {s!r}")
    if len(s) > MAX_NAME:
        v.err(key, f"names may be {MAX_NAME} characters long at most, got {len(s):,}")
    return s
