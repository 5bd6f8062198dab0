"""Every malformed case ends with exit 2 and one line naming the file and the key — never a traceback."""
import subprocess
import sys

import pytest

from conftest import SMALL, run_cli

# (description, text transformation, key expected in the message)
CORPUS = [
    ("unknown top-level key", lambda s: "bogus = 1\n" + s, "bogus"),
    ("unknown material key", lambda s: s.replace("density = 900.0", "density = 900.0\ncolour = 'blue'"), "materials.ice.colour"),
    ("a field listed twice", lambda s: s.replace("frame_every = 2.0e-5", 'frame_every = 2.0e-5\nfields = ["damage", "damage"]'),
     "output.fields[1]"),
    ("a fixed component listed twice", lambda s: s.replace('fixed = ["x", "y", "z"]', 'fixed = ["x", "x"]'),
     "boundaries[1].fixed[1]"),
    ("unknown key beside a region's shape", lambda s: s.replace("radius = 0.004 } }", "radius = 0.004 }, foo = 1 }"),
     "loads[0].region.foo"),
    ("unknown key beside a time function", lambda s: s.replace("half_sine = { duration = 2.0e-5 }",
                                                               "half_sine = { duration = 2.0e-5 }, scale = 2"),
     "loads[0].time.scale"),
    ("density as string", lambda s: s.replace("density = 900.0", "density = '900'"), "materials.ice.density"),
    ("negative modulus", lambda s: s.replace("youngs_modulus = 7.0e9", "youngs_modulus = -7.0e9"), "materials.ice.youngs_modulus"),
    ("missing modulus", lambda s: s.replace("youngs_modulus = 7.0e9", ""), "materials.ice.youngs_modulus"),
    ("nan modulus", lambda s: s.replace("youngs_modulus = 7.0e9", "youngs_modulus = nan"), "materials.ice.youngs_modulus"),
    ("inf density", lambda s: s.replace("density = 900.0", "density = inf"), "materials.ice.density"),
    ("bool density", lambda s: s.replace("density = 900.0", "density = true"), "materials.ice.density"),
    ("pmb with nu 0.33", lambda s: s.replace("density = 900.0", "density = 900.0\npoissons_ratio = 0.33"), "materials.ice.poissons_ratio"),
    ("both G0 and s0", lambda s: s.replace("fracture_energy = 10.0", "fracture_energy = 10.0\ncritical_stretch = 1e-3"), "materials.ice"),
    ("neither G0 nor s0", lambda s: s.replace("fracture_energy = 10.0", ""), "materials.ice"),
    ("unknown model", lambda s: s.replace('model = "pmb"', 'model = "xyz"'), "materials.ice.model"),
    ("lps with nu 0.5", lambda s: s.replace('model = "pmb"', 'model = "lps"\npoissons_ratio = 0.5'), "materials.ice.poissons_ratio"),
    ("influence on pmb", lambda s: s.replace('model = "pmb"', 'model = "pmb"\ninfluence = "constant"'), "materials.ice.influence"),
    ("unknown influence", lambda s: s.replace('model = "pmb"', 'model = "lps"\npoissons_ratio = 0.3\ninfluence = "gauss"'), "materials.ice.influence"),
    ("energy failure without G0", lambda s: s.replace("fracture_energy = 10.0", "critical_stretch = 1e-3\nfailure = 'energy'"), "materials.ice.failure"),
    ("lps without nu", lambda s: s.replace('model = "pmb"', 'model = "lps"'), "materials.ice.poissons_ratio"),
    ("missing time.end", lambda s: s.replace("end = 4.0e-5", ""), "time.end"),
    ("zero end", lambda s: s.replace("end = 4.0e-5", "end = 0.0"), "time.end"),
    ("dt above stable", lambda s: s.replace("end = 4.0e-5", "end = 4.0e-5\ndt = 1.0e-3"), "time.dt"),
    ("safety above 1", lambda s: s.replace("end = 4.0e-5", "end = 4.0e-5\nsafety = 2.0"), "time.safety"),
    ("unknown field", lambda s: s.replace("frame_every = 2.0e-5", 'frame_every = 2.0e-5\nfields = ["damage", "colour"]'), "output.fields[1]"),
    ("body with missing material", lambda s: s.replace('material = "ice"', 'material = "steel"'), "bodies.plate.material"),
    ("negative spacing", lambda s: s.replace("spacing = 0.002", "spacing = -0.002"), "bodies.plate.spacing"),
    ("horizon below 1", lambda s: s.replace("horizon = 3.015", "horizon = 0.5"), "bodies.plate.horizon"),
    ("empty box", lambda s: s.replace("max = [0.06, 0.04, 0.006]", "max = [0.0, 0.04, 0.006]"), "bodies.plate.shape.box.max"),
    ("box too small for a particle", lambda s: s.replace("max = [0.06, 0.04, 0.006]", "max = [0.0005, 0.04, 0.006]"), "bodies.plate.shape"),
    ("unknown shape", lambda s: s.replace("shape = { box = { min = [0.0, 0.0, 0.0], max = [0.06, 0.04, 0.006] } }", "shape = { cone = { r = 1 } }"), "bodies.plate.shape.cone"),
    ("two shapes", lambda s: s.replace("shape = { box =", "shape = { sphere = { center = [0,0,0], radius = 1.0 }, box ="), "bodies.plate.shape"),
    ("vector of 2", lambda s: s.replace("min = [0.0, 0.0, 0.0], max = [0.06", "min = [0.0, 0.0], max = [0.06"), "bodies.plate.shape.box.min"),
    ("zero sphere radius", lambda s: s.replace("radius = 0.004", "radius = 0.0"), "loads[0].region.sphere.radius"),
    ("missing points file", lambda s: s.replace("shape = { box = { min = [0.0, 0.0, 0.0], max = [0.06, 0.04, 0.006] } }", 'shape = { points = "nope.csv" }'), "bodies.plate.shape.points"),
    ("region selects nothing", lambda s: s.replace("min = [-1.0, 0.036, -1.0]", "min = [5.0, 5.0, 5.0]").replace("max = [1.0, 1.0, 1.0] } }\nvelocity", "max = [6.0, 6.0, 6.0] } }\nvelocity"), "boundaries[0].region"),
    ("boundary on unknown body", lambda s: s.replace('name = "top"\nbody = "plate"', 'name = "top"\nbody = "beam"'), "boundaries[0].body"),
    ("fixed and velocity", lambda s: s.replace('fixed = ["x", "y", "z"]', 'fixed = ["x"]\nvelocity = [0, 0, 0]'), "boundaries[1]"),
    ("bad component", lambda s: s.replace('fixed = ["x", "y", "z"]', 'fixed = ["w"]'), "boundaries[1].fixed[0]"),
    ("unknown velocity component", lambda s: s.replace("velocity = { y = 1.0 }", "velocity = { q = 1.0 }"), "boundaries[0].velocity.q"),
    ("negative ramp", lambda s: s.replace("ramp = { duration = 5.0e-6 }", "ramp = { duration = -1.0 }"), "boundaries[0].time.ramp.duration"),
    ("unknown time function", lambda s: s.replace("half_sine = { duration = 2.0e-5 }", "square = { duration = 2.0e-5 }"), "loads[0].time.square"),
    ("missing table file", lambda s: s.replace("half_sine = { duration = 2.0e-5 }", 'table = "f.csv"'), "loads[0].time.table"),
    ("force as number", lambda s: s.replace("force = [0.0, 0.0, -50.0]", "force = -50.0"), "loads[0].force"),
    ("duplicate names", lambda s: s.replace('name = "push"', 'name = "top"'), "loads[0].name"),
    ("structure overlapping a body", lambda s: s + "\n[structures.wall]\nshape = { plane = { point = [0,0,0.003], normal = [0,0,1] } }\n", "structures.wall.shape"),
    ("structure pressed into a body", lambda s: s + "\n[structures.wall]\nshape = { plane = { point = [0,0,0.0002], normal = [0,0,1] } }\n", "structures.wall.shape"),
    ("structure stiffness misspelt auto", lambda s: s + "\n[structures.wall]\nshape = { plane = { point = [0,0,-1], normal = [0,0,1] } }\ncontact_stiffness = 'automatic'\n", "structures.wall.contact_stiffness"),
    ("load region selects nothing", lambda s: s.replace("center = [0.05, 0.02, 0.003]", "center = [5.0, 2.0, 3.0]"), "loads[0].region"),
    ("structure plane with zero normal", lambda s: s + "\n[structures.wall]\nshape = { plane = { point = [0,0,-1], normal = [0,0,0] } }\n", "structures.wall.shape.plane.normal"),
    ("structure unknown key", lambda s: s + "\n[structures.wall]\nshape = { plane = { point = [0,0,-1], normal = [0,0,1] } }\ncolour = 1\n", "structures.wall.colour"),
    ("structure negative friction", lambda s: s + "\n[structures.wall]\nshape = { plane = { point = [0,0,-1], normal = [0,0,1] } }\nfriction = -0.1\n", "structures.wall.friction"),
    ("structure stiffness as word", lambda s: s + "\n[structures.wall]\nshape = { plane = { point = [0,0,-1], normal = [0,0,1] } }\ncontact_stiffness = 'stiff'\n", "structures.wall.contact_stiffness"),
    ("structure mesh file missing", lambda s: s + "\n[structures.hull]\nshape = { mesh = { file = 'hull.stl' } }\n", "structures.hull.shape.mesh.file"),
    ("structure points shape", lambda s: s + "\n[structures.wall]\nshape = { points = 'p.csv' }\n", "structures.wall.shape.points"),
    ("structure named like a boundary", lambda s: s + "\n[structures.top]\nshape = { plane = { point = [0,0,-1], normal = [0,0,1] } }\n", "structures.top"),
    ("contact unknown key", lambda s: s + "\n[contact]\nshortrange = true\n", "contact.shortrange"),
    ("interface without bodies", lambda s: s + "\n[[interfaces]]\nname = 'a'\nnormal = [0, 0, 1]\n", "interfaces[0].bodies"),
    ("not TOML", lambda s: s + "\n[[[\n", None),
    ("more memory than the machine has", lambda s: s.replace("max = [0.06, 0.04, 0.006]", "max = [2.0, 1.0, 0.25]"), "bodies.plate"),
    ("more cells than the engine takes", lambda s: s.replace("max = [0.06, 0.04, 0.006]", "max = [600.0, 400.0, 60.0]"), "bodies.plate"),
]


@pytest.mark.parametrize("desc,mutate,key", CORPUS, ids=[c[0] for c in CORPUS])
def test_malformed_case(tmp_path, desc, mutate, key):
    p = tmp_path / "bad.toml"
    p.write_text(mutate(SMALL))
    out = tmp_path / "run"
    rc, so, err = run_cli("run", p, "--out", out, "--quiet")
    assert rc == 2, (desc, err)
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith("error: bad.toml: ")
    if key:
        assert f" {key}: " in lines[0], lines[0]
    assert "Traceback" not in err
    assert not out.exists(), "no run folder for an invalid case"
    # `icepd check` refuses it as well, with the same line (it builds no model, but makes the
    # checks the build makes)
    rc, so, err2 = run_cli("check", p)
    assert (rc, err2) == (2, err), (desc, err2)


def test_table_and_points_files(tmp_path):
    (tmp_path / "f.csv").write_text("t,factor\n0,0\n1e-5,1\n2e-5,0\n")
    (tmp_path / "p.csv").write_text("x,y,z,volume\n" + "".join(
        f"{i*0.002+0.001},{j*0.002+0.001},{k*0.002+0.001},8e-9\n" for i in range(30) for j in range(20) for k in range(3)))
    text = SMALL.replace("half_sine = { duration = 2.0e-5 }", 'table = "f.csv"').replace(
        "shape = { box = { min = [0.0, 0.0, 0.0], max = [0.06, 0.04, 0.006] } }", 'shape = { points = "p.csv" }')
    p = tmp_path / "ok.toml"
    p.write_text(text)
    rc, so, err = run_cli("check", p, "--json")
    assert rc == 0, err
    import json
    # the notch (x < 0.02, 0.019 <= y <= 0.021) removes two rows of ten columns through three layers
    assert json.loads(so)["particles"] == 30 * 20 * 3 - 2 * 10 * 3


def test_memory_refusal_says_how_to_reduce(tmp_path):
    p = tmp_path / "big.toml"
    p.write_text(SMALL.replace("max = [0.06, 0.04, 0.006]", "max = [2.0, 1.0, 0.25]"))
    rc, _, err = run_cli("check", p)
    assert rc == 2 and "GiB" in err and "available" in err and "coarser spacing" in err


def test_subprocess_error_is_one_line(tmp_path):
    p = tmp_path / "bad.toml"
    p.write_text(SMALL.replace("density = 900.0", "density = -1"))
    proc = subprocess.run([sys.executable, "-m", "icepd", "check", str(p)], capture_output=True, text=True, timeout=60)
    assert proc.returncode == 2
    assert proc.stderr.strip() == "error: bad.toml: materials.ice.density: must be positive, got -1"


def test_dt_refusal_tells_the_numbers_apart(tmp_path):
    """A dt a hair above the stable estimate: the message shows both with enough digits to differ,
    and its advice lies below the estimate (an outside probe saw '1.52e-06 exceeds 1.52e-06')."""
    import json
    import re
    p = tmp_path / "ok.toml"
    p.write_text(SMALL)
    stable = json.loads(run_cli("check", p, "--json")[1])["stable_dt"]
    p.write_text(SMALL.replace("end = 4.0e-5", f"end = 4.0e-5\ndt = {stable * (1 + 3e-5)!r}"))
    rc, _, err = run_cli("check", p)
    m = re.search(r"time\.dt: (\S+) s exceeds the stable estimate (\S+) s .*use dt <= (\S+) or", err)
    assert rc == 2 and m, err
    given, shown, advice = (float(x) for x in m.groups())
    assert given != shown and advice <= stable, err


# the small plate alone (no boundaries, loads or holes), its box shape to be replaced
ONE_BODY = "\n".join(line for line in SMALL.split("[[boundaries]]")[0].splitlines() if not line.startswith("holes"))
BOX = "shape = { box = { min = [0.0, 0.0, 0.0], max = [0.06, 0.04, 0.006] } }"


def test_coincident_points_and_bondless_bodies_are_refused(tmp_path):
    """An outside probe: a points file with a repeated row gave a traceback (zero-length bond, dt 0),
    and a body of one particle an infinite dt (the run then 'failed' at t = inf). Both are now case
    errors naming the key; a single particle with time.dt given runs."""
    rows = [f"{i*0.002+0.001},{j*0.002+0.001},0.001,8e-9\n" for i in range(10) for j in range(10)]
    (tmp_path / "dup.csv").write_text("x,y,z,volume\n" + "".join(rows) + rows[7])
    (tmp_path / "one.csv").write_text("0.001,0.001,0.001,8e-9\n")
    box, plain = BOX, ONE_BODY
    (tmp_path / "dup.toml").write_text(plain.replace(box, 'shape = { points = "dup.csv" }'))
    rc, _, err = run_cli("check", tmp_path / "dup.toml")
    assert rc == 2 and "bodies.plate.shape.points: dup.csv: points 8 and 101 (data rows) coincide" in err, err
    (tmp_path / "one.toml").write_text(plain.replace(box, 'shape = { points = "one.csv" }'))
    rc, _, err = run_cli("run", tmp_path / "one.toml", "--out", tmp_path / "r1", "--quiet")
    assert rc == 2 and "time.dt: no bond sets a stable time step" in err and len(err.strip().splitlines()) == 1, err
    assert not (tmp_path / "r1").exists()
    (tmp_path / "one_dt.toml").write_text(plain.replace(box, 'shape = { points = "one.csv" }')
                                          .replace("end = 4.0e-5", "end = 4.0e-5\ndt = 1.0e-6"))
    rc, _, err = run_cli("run", tmp_path / "one_dt.toml", "--out", tmp_path / "r2", "--quiet")
    assert rc == 0, err


def test_a_header_naming_columns_out_of_order_is_refused(tmp_path):
    """Columns are read by position: a points file whose header names them in another order was read
    silently with volume as x (an outside probe); now refused, a matching header still accepted."""
    rows = "".join(f"{i*0.002+0.001},{j*0.002+0.001},0.001,8e-9\n" for i in range(10) for j in range(10))
    box, plain = BOX, ONE_BODY
    (tmp_path / "case.toml").write_text(plain.replace(box, 'shape = { points = "p.csv" }'))
    (tmp_path / "p.csv").write_text("volume,z,y,x\n" + rows)
    rc, _, err = run_cli("check", tmp_path / "case.toml")
    assert rc == 2 and "p.csv: its header volume,z,y,x does not name the columns x,y,z,volume" in err, err
    (tmp_path / "p.csv").write_text(" X, y,z ,Volume\n" + rows)
    assert run_cli("check", tmp_path / "case.toml")[0] == 0


TWO = """
[time]
end = 1.0e-5
[materials.ice]
model = "pmb"
density = 900.0
youngs_modulus = 7.0e9
fracture_energy = 10.0
[bodies.a]
material = "ice"
spacing = 0.002
horizon = 3.015
shape = { box = { min = [0.0, 0.0, 0.0], max = [0.02, 0.02, 0.01] } }
[bodies.b]
material = "ice"
spacing = 0.002
horizon = 3.015
shape = { box = { min = [0.0, 0.0, ZMIN], max = [0.02, 0.02, 0.02] } }
"""


@pytest.mark.parametrize("zmin,refused", [(0.01, False), (0.0105, False), (0.009, True), (0.0, True)])
def test_bodies_placed_overlapping_are_refused(tmp_path, zmin, refused):
    """An outside probe: bodies placed overlapping ran, one inside the other (the contact distance
    follows where pairs were placed, so nothing pushed them apart). A particle inside another body's
    shape is refused; touching or apart is accepted."""
    p = tmp_path / "two.toml"
    p.write_text(TWO.replace("ZMIN", repr(zmin)))
    rc, _, err = run_cli("check", p)
    if refused:
        assert rc == 2 and "bodies.a.shape: overlaps body 'b'" in err and len(err.strip().splitlines()) == 1, err
    else:
        assert rc == 0, err


def test_points_bodies_placed_on_each_other_are_refused(tmp_path):
    """Points bodies have no shape to test: particles of two bodies nearer than half the distance of
    particles placed touching are refused."""
    rows = [f"{i*0.002+0.001},{j*0.002+0.001},0.001,8e-9\n" for i in range(10) for j in range(10)]
    (tmp_path / "a.csv").write_text("".join(rows))
    (tmp_path / "b.csv").write_text("".join(r.replace(",0.001,8e-9", ",0.0015,8e-9") for r in rows))
    text = TWO.replace('shape = { box = { min = [0.0, 0.0, 0.0], max = [0.02, 0.02, 0.01] } }', 'shape = { points = "a.csv" }')
    text = text.replace('shape = { box = { min = [0.0, 0.0, ZMIN], max = [0.02, 0.02, 0.02] } }', 'shape = { points = "b.csv" }')
    (tmp_path / "p.toml").write_text(text)
    rc, _, err = run_cli("check", tmp_path / "p.toml")
    assert rc == 2 and "bodies.b: overlaps body 'a': a particle of each 0.0005 m apart" in err, err
    (tmp_path / "b.csv").write_text("".join(r.replace(",0.001,8e-9", ",0.003,8e-9") for r in rows))
    assert run_cli("check", tmp_path / "p.toml")[0] == 0


@pytest.mark.parametrize("args,says", [
    (("--out", "{file}"), "is a file, not a folder"),
    (("--out", "{file}/sub"), "is a file, not a folder"),
    (("--out", "{tmp}/run", "--threads", "0"), "not a thread count"),
    (("--out", "{tmp}/run", "--threads", "-3"), "not a thread count"),
    (("--out", "{tmp}/run", "--threads", "two"), "not a thread count"),
])
def test_bad_command_line_arguments_are_one_line(tmp_path, small_case, args, says):
    """An --out that is a file, or a thread count below 1, is refused in one line (exit 2) before
    anything is built: it was a traceback (exit 1) from the folder's creation or the thread pool."""
    f = tmp_path / "afile.txt"
    f.write_text("keep me")
    for cmd in (("run", small_case), ("sweep", small_case, "--set", "time.end=1e-6")):
        rc, so, err = run_cli(*cmd, *[a.format(file=f, tmp=tmp_path) for a in args], "--quiet")
        assert rc == 2 and says in err and len(err.strip().splitlines()) == 1, (cmd, err)
    assert f.read_text() == "keep me" and not (tmp_path / "run").exists()


def test_boundaries_prescribing_one_component_differently_are_refused(tmp_path):
    """A particle fixed in x by one boundary and driven in x by another followed the later one
    silently (an outside probe): refused now, naming both; boundaries that agree may overlap."""
    # between SMALL's own top and bottom boundaries
    fixed = ('[[boundaries]]\nname = "{n}"\nbody = "plate"\n'
             'region = {{ box = {{ min = [-1, 0.01, -1], max = [{x}, 0.03, 1] }} }}\n')
    base = SMALL + fixed.format(n="a", x=0.004) + 'fixed = ["x"]\n' + fixed.format(n="b", x=0.002)
    for extra, refused in (('velocity = { x = -1.0 }\n', True), ('fixed = ["x", "y"]\n', False),
                           ('velocity = { y = -1.0 }\n', False),
                           # a zero velocity under any time function agrees with fixed
                           ('velocity = { x = 0.0 }\ntime = { ramp = { duration = 1e-5 } }\n', False),
                           # a third boundary over both, agreeing with the first and not the second
                           ('fixed = ["x"]\n' + fixed.format(n="c", x=0.003) + 'velocity = { x = 2.0 }\n', True)):
        p = tmp_path / "bc.toml"
        p.write_text(base + extra)
        rc, _, err = run_cli("check", p)
        if refused:
            assert rc == 2 and "prescribes x on" in err and len(err.strip().splitlines()) == 1, err
            assert "('a')" in err or "('b')" in err, err
        else:
            assert rc == 0, err


def test_a_run_no_machine_could_finish_is_refused(tmp_path):
    """time.end = 1e10 s (4.8e16 steps) or a density of 1e-300 (dt 7e-159 s; now refused as a density,
    test_case_robustness.py, so a given dt of 1e-30 s stands in) passed `check` and ran forever: more
    than 1e12 steps is refused, naming time.end and the numbers."""
    for old, new in (("end = 4.0e-5", "end = 1.0e10"), ("end = 4.0e-5", "end = 4.0e-5\ndt = 1.0e-30"),
                     ("end = 4.0e-5", "end = 1.0e10\ndt = 1.0e-300")):  # end/dt overflows
        p = tmp_path / "long.toml"
        p.write_text(SMALL.replace(old, new))
        rc, _, err = run_cli("check", p)
        assert rc == 2 and "time.end:" in err and "steps of" in err and len(err.strip().splitlines()) == 1, err
