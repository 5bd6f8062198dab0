"""Issue 31: whatever a case file holds or names, `icepd check` refuses it in one line
`error: FILE: KEY: reason` with exit 2 — never a traceback, a library warning, or a line as long as
the input. One test per finding of an outside probe."""
import os
import struct
import subprocess
import sys

import numpy as np
import pytest
import trimesh

from conftest import SMALL, run_cli

BOX = "shape = { box = { min = [0.0, 0.0, 0.0], max = [0.06, 0.04, 0.006] } }"
HALF_SINE = "half_sine = { duration = 2.0e-5 }"
# SMALL with a structure meshed from FILE, placed clear of the plate
MESHED = SMALL + "\n[structures.hull]\nshape = { mesh = { file = \"FILE\", translate = [0.03, 0.02, -1.0] } }\n"
# where each kind of file is named, the case that names it as FILE, and the key of the message
FILE_KEYS = [
    ("points", SMALL.replace(BOX, 'shape = { points = "FILE" }'), "bodies.plate.shape.points"),
    ("table", SMALL.replace(HALF_SINE, 'table = "FILE"'), "loads[0].time.table"),
    ("mesh", MESHED, "structures.hull.shape.mesh.file"),
]


def refused(path, key, says=""):
    """`icepd check path` exits 2 with one line naming the file and `key` (and saying `says`)."""
    rc, _, err = run_cli("check", path)
    lines = err.strip().splitlines()
    assert rc == 2 and len(lines) == 1, err[:2000]
    # the case file's own defects name it as given, others by its name
    prefix = f"error: {path}: " if key is None else f"error: {os.path.basename(path)}: {key}: "
    assert lines[0].startswith(prefix) and says in lines[0], lines[0][:2000]
    return lines[0]


def write(tmp_path, text, name="bad.toml"):
    p = tmp_path / name
    p.write_text(text)
    return p


@pytest.mark.parametrize("digits,says", [(400, "an integer of about 401 digits"), (5000, "more than 4300 digits")])
def test_huge_integers(tmp_path, digits, says):
    """1. An integer too large for a float (OverflowError) or over Python's 4,300-digit limit for
    reading integers (ValueError inside the TOML parser)."""
    p = write(tmp_path, SMALL.replace("density = 900.0", "density = 1" + "0" * digits))
    refused(p, "materials.ice.density", says)


@pytest.mark.parametrize("kind,text,key", FILE_KEYS, ids=[k[0] for k in FILE_KEYS])
@pytest.mark.parametrize("name,says", [("a" * 300 + ".csv", "name too long"), ("a\\u0000b.csv", "NUL character"),
                                       ("loop.csv", "loop of symbolic links")],
                         ids=["long", "nul", "loop"])
def test_bad_file_names(tmp_path, kind, text, key, name, says):
    """2. A points, table or mesh file whose name is too long, holds a NUL byte, or is a symlink loop."""
    os.symlink("loop.csv", tmp_path / "loop.csv")
    refused(write(tmp_path, text.replace("FILE", name)), key, says)


@pytest.mark.parametrize("value", ["{ a = " * 2000 + "1" + " }" * 2000, "[" * 5000 + "]" * 5000],
                         ids=["tables", "arrays"])
def test_deep_nesting(tmp_path, value):
    """3. Tables or arrays nested thousands deep (RecursionError in the TOML parser)."""
    refused(write(tmp_path, f"x = {value}\n" + SMALL), "x", "nested more than")


def _check_subprocess(path):
    """`icepd check` in a process of at most 4 GiB of address space (the old reader of /dev/zero ate
    memory until it failed)."""
    import resource

    def limit():
        resource.setrlimit(resource.RLIMIT_AS, (4 * 2**30, 4 * 2**30))

    return subprocess.run([sys.executable, "-m", "icepd", "check", str(path)], capture_output=True, text=True,
                          timeout=120, preexec_fn=limit)


def test_case_file_not_regular_or_too_large(tmp_path):
    """4. A case file that is /dev/zero (MemoryError) is refused as not a regular file; one over
    16 MiB as too large, before it is read."""
    os.symlink("/dev/zero", tmp_path / "zero.toml")
    proc = _check_subprocess(tmp_path / "zero.toml")
    assert proc.returncode == 2, proc.stderr[-2000:]
    assert proc.stderr.strip() == f"error: {tmp_path / 'zero.toml'}: is not a regular file (a device, pipe or socket)"
    big = write(tmp_path, SMALL + ("# padding\n" * (17 * 2**20 // 10)), "big.toml")
    refused(big, None, "more than the 16 MiB")


@pytest.mark.parametrize("kind,text,key", FILE_KEYS, ids=[k[0] for k in FILE_KEYS])
def test_data_file_not_regular(tmp_path, kind, text, key):
    """4, 5. A points, table or mesh file that is /dev/zero is refused as not a regular file (a mesh
    was reported as 'file not found')."""
    os.symlink("/dev/zero", tmp_path / "zero.dat")
    refused(write(tmp_path, text.replace("FILE", "zero.dat")), key, "zero.dat is not a regular file")


def test_binary_stl_with_a_wrong_triangle_count(tmp_path):
    """5. A binary STL whose header counts more triangles than it holds: trimesh then reads it as text
    and, on a machine without charset_normalizer, failed with "No module named 'charset_normalizer'"."""
    tri = struct.pack("<12fH", *np.linspace(0, 1, 12), 0)
    (tmp_path / "cut.stl").write_bytes(b"\xff" * 80 + struct.pack("<I", 1000) + tri * 4)
    refused(write(tmp_path, MESHED.replace("FILE", "cut.stl")), "structures.hull.shape.mesh.file",
            "its header gives 1,000 triangles (50,084 bytes), the file has 284 bytes")


def test_no_library_warning_reaches_the_terminal(tmp_path):
    """6. A mesh vertex at 1e300 made numpy print overflow warnings (and trimesh its own) before the
    one-line error; now the line alone, naming the coordinate."""
    m = trimesh.creation.box(extents=[0.08, 0.08, 0.02])
    v = np.array(m.vertices)
    v[0] = 1e300
    facets = "".join("facet normal 0 0 0\nouter loop\n" + "".join(f"vertex {a} {b} {c}\n" for a, b, c in v[f].tolist())
                     + "endloop\nendfacet\n" for f in m.faces)
    (tmp_path / "far.stl").write_text(f"solid far\n{facets}endsolid far\n")
    # in a process of its own: pytest would catch the warnings before they reached stderr
    proc = _check_subprocess(write(tmp_path, MESHED.replace("FILE", "far.stl")))
    assert proc.returncode == 2 and proc.stderr == ("error: bad.toml: structures.hull.shape.mesh.file: far.stl: a vertex "
                                                    "coordinate is out of range (|value| > 1e30)\n"), proc.stderr


def test_long_values_are_cut_in_messages(tmp_path):
    """7. A 1 MB material name was echoed into a 1 MB error line, and a newline in a file name split
    the line in two."""
    line = refused(write(tmp_path, SMALL.replace('material = "ice"', f'material = "{"b" * 2**20}"')),
                   "bodies.plate.material", "no material named 'bbb")
    assert len(line) < 400 and "..." in line, len(line)
    refused(write(tmp_path, SMALL.replace(BOX, 'shape = { points = "a\\nb.csv" }')), "bodies.plate.shape.points",
            "file not found: a\\nb.csv")


@pytest.mark.parametrize("old,new,key", [
    ("density = 900.0", "density = 1.0e29", "materials.ice.density"),
    ("density = 900.0", "density = 0.01", "materials.ice.density"),
    ("youngs_modulus = 7.0e9", "youngs_modulus = 1.0e-29", "materials.ice.youngs_modulus"),
    ("youngs_modulus = 7.0e9", "youngs_modulus = 1.0e20", "materials.ice.youngs_modulus"),
    ("fracture_energy = 10.0", "fracture_energy = 1.0e29", "materials.ice.fracture_energy"),
    ("fracture_energy = 10.0", "critical_stretch = 100.0", "materials.ice.critical_stretch"),
    ("fracture_energy = 10.0", "fracture_energy = 10.0\ncompressive_critical_stretch = 2.0",
     "materials.ice.compressive_critical_stretch"),
])
def test_impossible_materials(tmp_path, old, new, key):
    """8. Material input no real solid has: refused naming the key and the range."""
    refused(write(tmp_path, SMALL.replace(old, new)), key, "must lie between")


INTERFACE = """
[time]
end = 1.0e-6
[materials.ice]
model = "pmb"
density = 900.0
youngs_modulus = 7.0e9
critical_stretch = 1.0
[bodies.ice]
material = "ice"
spacing = 0.002
horizon = 3.015
shape = { box = { min = [0.0, 0.0, 0.004], max = [0.02, 0.02, 0.008] } }
[bodies.skin]
material = "ice"
spacing = 0.002
horizon = 3.015
shape = { box = { min = [0.0, 0.0, 0.0], max = [0.02, 0.02, 0.004] } }
[[interfaces]]
name = "glue"
bodies = ["ice", "skin"]
normal = [0, 0, 1]
tensile_fracture_energy = 1.0
shear_fracture_energy = 0.5
"""


@pytest.mark.parametrize("old,new,key", [
    ("tensile_fracture_energy = 1.0", "tensile_fracture_energy = 1.0e29", "interfaces[0].tensile_fracture_energy"),
    ("shear_fracture_energy = 0.5", "shear_critical_stretch = 50.0", "interfaces[0].shear_critical_stretch"),
])
def test_impossible_interfaces(tmp_path, old, new, key):
    """8. Interface strengths no real adhesion has."""
    assert run_cli("check", write(tmp_path, INTERFACE, "ok.toml"))[0] == 0
    refused(write(tmp_path, INTERFACE.replace(old, new)), key, "must lie between")


def test_the_reader_raises_nothing_but_case_errors(tmp_path, monkeypatch):
    """The last safety net: an exception the specific checks miss becomes one CaseError line naming the
    file and the key checked last."""
    import icepd.case

    def broken(*args):
        raise ZeroDivisionError("a slip in the reader")

    monkeypatch.setattr(icepd.case.parse, "_material", broken)
    refused(write(tmp_path, SMALL), "materials", "ZeroDivisionError: a slip in the reader")
    with pytest.raises(icepd.case.CaseError, match="^<case>: materials: .*ZeroDivisionError"):
        icepd.case.from_dict({"time": {"end": 1.0}, "materials": {"ice": {}}, "bodies": {"b": {}}})
