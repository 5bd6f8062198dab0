"""Each case section as docs/case-format.md gives it: the values and defaults a small valid case parses
to, and a refusal naming the key. The expected values are written here from the doc, never taken from
the reader."""
import copy

import pytest

from icepd.case import CaseError, Contact, LineLoad, Shape, from_dict

BOX = {"box": {"min": [0.0, 0.0, 0.0], "max": [0.06, 0.04, 0.006]}}
EVERYWHERE = {"box": {"min": [-1.0, -1.0, -1.0], "max": [1.0, 1.0, 1.0]}}
PLANE = {"plane": {"point": [0.0, 0.0, -1.0], "normal": [0.0, 0.0, 1.0]}}
SKIN = {"material": "ice", "spacing": 0.002, "horizon": 3.015,
        "shape": {"box": {"min": [0.0, 0.0, -0.004], "max": [0.06, 0.04, 0.0]}}}


def base(**sections):
    """The smallest valid case (time, one material, one body), with `sections` added or replacing."""
    raw = {"time": {"end": 1.0e-3},
           "materials": {"ice": {"model": "pmb", "density": 900.0, "youngs_modulus": 7.0e9, "fracture_energy": 10.0}},
           "bodies": {"plate": {"material": "ice", "spacing": 0.002, "horizon": 3.015, "shape": copy.deepcopy(BOX)}}}
    raw.update(copy.deepcopy(sections))
    return raw


def two_bodies(**sections):
    raw = base(**sections)
    raw["bodies"]["skin"] = copy.deepcopy(SKIN)
    return raw


def refused(raw, key, says=""):
    """from_dict refuses `raw` naming `key` first (and saying `says`)."""
    with pytest.raises(CaseError) as e:
        from_dict(raw)
    assert e.value.key == key, str(e.value)
    assert says in e.value.reason, str(e.value)
    assert str(e.value).startswith(f"<case>: {key}: ")
    return e.value


# --- top level and title ---

def test_title_defaults_to_empty_and_is_a_string():
    assert from_dict(base()).title == ""
    assert from_dict(base(title="a plate")).title == "a plate"
    refused(base(title=3), "title", "must be a string")


def test_top_level_requires_time_materials_bodies_and_refuses_unknown_keys():
    refused(base(bogus=1), "bogus", "unknown key")
    for section in ("time", "materials", "bodies"):
        raw = base()
        del raw[section]
        refused(raw, section, "is required")


# --- [time] ---

def test_time_defaults():
    c = from_dict(base())
    assert c.end == 1.0e-3
    assert c.dt is None  # automatic
    assert c.safety == 0.7


def test_time_given():
    c = from_dict(base(time={"end": 2.0e-3, "dt": 1.0e-7, "safety": 1.0}))  # safety may be 1
    assert (c.end, c.dt, c.safety) == (2.0e-3, 1.0e-7, 1.0)


@pytest.mark.parametrize("time, key, says", [
    ({}, "time.end", "is required"),
    ({"end": 0.0}, "time.end", "must be positive"),
    ({"end": 1.0, "dt": -1.0}, "time.dt", "must be positive"),
    ({"end": 1.0, "safety": 1.5}, "time.safety", "must be at most 1"),
    ({"end": 1.0, "safety": 0.0}, "time.safety", "must be positive"),
    ({"end": 1.0, "step": 1.0}, "time.step", "unknown key"),
])
def test_time_refused(time, key, says):
    refused(base(time=time), key, says)


# --- [output] ---

def test_output_defaults():
    c = from_dict(base())
    assert c.history_every is None  # end/200, resolved when built
    assert c.frame_every is None  # final frame only
    assert c.checkpoint_every is None
    assert c.checkpoint_wall == 600.0
    assert c.fields == ["damage", "displacement", "velocity"]
    assert c.pictures_at == []
    assert c.max_displacement == []
    assert c.line_load is None
    assert c.fragments is True


def test_output_given():
    c = from_dict(base(output={"history_every": 1.0e-5, "frame_every": 2.0e-4, "checkpoint_every": 5.0e-4,
                               "checkpoint_wall_seconds": 30, "fields": ["force", "contact_force", "detachment"],
                               "pictures_at": [0.0, 5.0e-4, 1.0e-3], "fragments": False}))
    assert (c.history_every, c.frame_every, c.checkpoint_every, c.checkpoint_wall) == (1.0e-5, 2.0e-4, 5.0e-4, 30.0)
    assert c.fields == ["force", "contact_force", "detachment"]
    assert c.pictures_at == [0.0, 5.0e-4, 1.0e-3]  # up to time.end
    assert c.fragments is False


@pytest.mark.parametrize("output, key, says", [
    ({"history_every": 0.0}, "output.history_every", "must be positive"),
    ({"frame_every": "often"}, "output.frame_every", "must be a number"),
    ({"checkpoint_every": -1.0}, "output.checkpoint_every", "must be positive"),
    ({"checkpoint_wall_seconds": 0}, "output.checkpoint_wall_seconds", "must be positive"),
    ({"fields": "damage"}, "output.fields", "must be a list"),
    ({"fields": ["damage", "colour"]}, "output.fields[1]", "must be one of"),
    ({"fields": ["damage", "damage"]}, "output.fields[1]", "is listed twice"),
    ({"pictures_at": 1.0e-4}, "output.pictures_at", "must be a list"),
    ({"pictures_at": [-1.0e-4]}, "output.pictures_at[0]", "must not be negative"),
    ({"pictures_at": [2.0e-3]}, "output.pictures_at", "after time.end"),
    ({"fragments": "yes"}, "output.fragments", "must be true or false"),
    ({"every": 1.0}, "output.every", "unknown key"),
])
def test_output_refused(output, key, says):
    refused(base(output=output), key, says)


def test_output_max_displacement():
    region = copy.deepcopy(EVERYWHERE)
    c = from_dict(two_bodies(output={"max_displacement": ["plate", {"name": "mid", "body": "plate", "region": region},
                                                         {"body": "skin"}]}))
    w = c.max_displacement
    assert [(x.name, x.body) for x in w] == [("plate", "plate"), ("mid", "plate"), ("skin", "skin")]  # name: the body's
    assert w[0].region is None and w[2].region is None  # all the body's particles
    assert w[1].region == Shape("box", [-1.0, -1.0, -1.0, 1.0, 1.0, 1.0])


@pytest.mark.parametrize("entries, key, says", [
    ("plate", "output.max_displacement", "must be a list"),
    (["beam"], "output.max_displacement[0]", "no body named 'beam'"),
    ([{"name": "mid"}], "output.max_displacement[0].body", "is required"),
    ([{"body": "beam"}], "output.max_displacement[0].body", "no body named 'beam'"),
    (["plate", "plate"], "output.max_displacement[1]", "used twice"),
    ([{"body": "plate", "region": {"points": "p.csv"}}], "output.max_displacement[0].region.points", "unknown shape"),
])
def test_output_max_displacement_refused(entries, key, says):
    refused(base(output={"max_displacement": entries}), key, says)


def test_output_line_load():
    c = from_dict(two_bodies(output={"line_load": {"body": "plate", "axis": "x", "component": "z"}}))
    assert c.line_load == LineLoad(body="plate", axis=0, component=2, bins=50)
    c = from_dict(two_bodies(output={"line_load": {"body": "skin", "axis": "y", "component": "x", "bins": 7}}))
    assert c.line_load == LineLoad(body="skin", axis=1, component=0, bins=7)


def test_output_line_load_refused():
    ll = {"body": "plate", "axis": "x", "component": "z"}
    # the force of the other bodies: needs short-range contact and two bodies or more
    refused(base(output={"line_load": ll}), "output.line_load", "at least two bodies")
    refused(two_bodies(output={"line_load": ll}, contact={"short_range": False}), "output.line_load", "short-range")
    refused(two_bodies(output={"line_load": dict(ll, bins=0)}), "output.line_load.bins", "from 1 to 100000")
    refused(two_bodies(output={"line_load": dict(ll, axis="w")}), "output.line_load.axis", "must be one of")
    refused(two_bodies(output={"line_load": {"body": "plate", "axis": "x"}}), "output.line_load.component",
            "is required")


# --- [materials.NAME] ---

def test_material_pmb_defaults():
    m = from_dict(base()).materials["ice"]
    assert (m.name, m.model, m.density, m.youngs_modulus) == ("ice", "pmb", 900.0, 7.0e9)
    assert m.poissons_ratio == 0.25
    assert m.influence == "constant"
    assert m.failure == "stretch"
    assert m.fracture_energy == 10.0
    assert m.critical_stretch is None
    assert m.compressive_critical_stretch is None  # none


def test_material_lps_given():
    m = from_dict(base(materials={"ice": {"model": "lps", "density": 917.0, "youngs_modulus": 9.5e9,
                                          "poissons_ratio": 0.3, "critical_stretch": 1.0e-3,
                                          "compressive_critical_stretch": 0.01, "influence": "inverse_length"}}))
    m = m.materials["ice"]
    assert (m.model, m.density, m.poissons_ratio, m.influence) == ("lps", 917.0, 0.3, "inverse_length")
    assert (m.fracture_energy, m.critical_stretch, m.compressive_critical_stretch) == (None, 1.0e-3, 0.01)
    m = from_dict(base(materials={"ice": {"model": "pmb", "density": 900.0, "youngs_modulus": 7.0e9,
                                          "fracture_energy": 10.0, "failure": "energy"}})).materials["ice"]
    assert m.failure == "energy"


ICE = {"model": "pmb", "density": 900.0, "youngs_modulus": 7.0e9, "fracture_energy": 10.0}


@pytest.mark.parametrize("change, key, says", [
    ({"model": None}, "materials.ice.model", "is required"),
    ({"model": "xyz"}, "materials.ice.model", "must be one of"),
    ({"density": 0.5}, "materials.ice.density", "must lie between 1 and 100000"),
    ({"youngs_modulus": 1.0e14}, "materials.ice.youngs_modulus", "must lie between"),
    ({"poissons_ratio": 0.3}, "materials.ice.poissons_ratio", "admits only 0.25"),
    ({"model": "lps"}, "materials.ice.poissons_ratio", "is required for the state-based model"),
    ({"model": "lps", "poissons_ratio": 0.5}, "materials.ice.poissons_ratio", "strictly between 0 and 0.5"),
    ({"influence": "constant"}, "materials.ice.influence", "state-based model (lps) only"),
    ({"critical_stretch": 1.0e-3}, "materials.ice", "exactly one of fracture_energy, critical_stretch or flexural_strength"),
    ({"fracture_energy": None}, "materials.ice", "exactly one of fracture_energy, critical_stretch or flexural_strength"),
    ({"flexural_strength": 5.0e5}, "materials.ice", "exactly one of fracture_energy, critical_stretch or flexural_strength"),
    ({"fracture_energy": None, "flexural_strength": 10.0}, "materials.ice.flexural_strength", "must lie between 1000"),
    ({"fracture_energy": None, "critical_stretch": 1.0e-3, "failure": "energy"}, "materials.ice.failure",
     "fracture_energy"),
    ({"compressive_critical_stretch": 1.5}, "materials.ice.compressive_critical_stretch", "must lie between 0 and 1"),
    ({"colour": "blue"}, "materials.ice.colour", "unknown key"),
    ({"fracture_energy": None, "flexural_strength": 5.0e5, "flexural_failure": "face"},
     "materials.ice.flexural_failure", "must be one of 'outer_layer', 'surface'"),
    ({"flexural_failure": "surface"}, "materials.ice.flexural_failure", "give flexural_strength"),
    ({"fracture_energy": None, "flexural_strength": 5.0e5, "flexural_failure": "surface", "pressure_hardening": 0.5},
     "materials.ice.flexural_failure", "not combined with pressure_hardening"),
])
def test_material_refused(change, key, says):
    m = {k: v for k, v in dict(ICE, **change).items() if v is not None}
    refused(base(materials={"ice": m}), key, says)


def test_materials_table_refused():
    refused(base(materials={}), "materials", "needs at least one material")
    refused(base(materials=[]), "materials", "must be a table of named materials")
    refused(base(materials={"ice ice": dict(ICE)}), "materials", "names may hold")


# --- [bodies.NAME] ---

def test_body_defaults():
    b = from_dict(base()).bodies["plate"]
    assert (b.name, b.material, b.spacing, b.horizon) == ("plate", "ice", 0.002, 3.015)
    assert b.shape == Shape("box", [0.0, 0.0, 0.0, 0.06, 0.04, 0.006])
    assert b.velocity == [0.0, 0.0, 0.0]
    assert b.holes == []
    assert b.bond_constant == "calibrated"
    assert b.surface_correction is False
    assert b.floating is None  # floating = false


def test_body_horizon_defaults_to_the_usual_value():
    """A body that gives no horizon gets δ = 3.015 Δx, the value cases name most (docs/case-format.md)."""
    raw = base()
    del raw["bodies"]["plate"]["horizon"]
    assert from_dict(raw).bodies["plate"].horizon == 3.015
    raw["bodies"]["plate"]["horizon"] = 4.0
    assert from_dict(raw).bodies["plate"].horizon == 4.0


def test_body_given():
    raw = base()
    raw["bodies"]["plate"].update(velocity=[1.0, 0.0, -2.0], bond_constant="analytical", surface_correction=True,
                                  holes=[{"sphere": {"center": [0.03, 0.02, 0.003], "radius": 0.005}}], floating=True)
    b = from_dict(raw).bodies["plate"]
    assert b.velocity == [1.0, 0.0, -2.0]
    assert b.bond_constant == "analytical" and b.surface_correction is True
    assert b.holes == [Shape("sphere", [0.03, 0.02, 0.003, 0.005])]
    assert b.floating == (1025.0, 9.81)  # water_density = 1025, gravity = 9.81
    raw["bodies"]["plate"]["floating"] = {"water_density": 1000.0}
    assert from_dict(raw).bodies["plate"].floating == (1000.0, 9.81)
    raw["bodies"]["plate"]["floating"] = False
    assert from_dict(raw).bodies["plate"].floating is None


@pytest.mark.parametrize("change, key, says", [
    ({"material": "steel"}, "bodies.plate.material", "no material named 'steel'"),
    ({"spacing": -0.002}, "bodies.plate.spacing", "must be positive"),
    ({"horizon": 0.5}, "bodies.plate.horizon", "must be at least 1"),
    ({"horizon": 11.0}, "bodies.plate.horizon", "unreasonably large"),
    ({"velocity": [1.0, 2.0]}, "bodies.plate.velocity", "list of 3 numbers"),
    ({"holes": {"box": {}}}, "bodies.plate.holes", "must be a list of shapes"),
    ({"holes": [{"points": "p.csv"}]}, "bodies.plate.holes[0].points", "unknown shape"),
    ({"bond_constant": "exact"}, "bodies.plate.bond_constant", "must be one of"),
    ({"surface_correction": 1}, "bodies.plate.surface_correction", "must be true or false"),
    ({"floating": {"water_density": 800.0}}, "bodies.plate.floating.water_density", "must exceed the body's density"),
    ({"floating": "yes"}, "bodies.plate.floating", "must be true, false or a table"),
    ({"shape": {"cone": {}}}, "bodies.plate.shape.cone", "unknown shape"),
    ({"colour": 1}, "bodies.plate.colour", "unknown key"),
])
def test_body_refused(change, key, says):
    raw = base()
    raw["bodies"]["plate"].update(change)
    refused(raw, key, says)


def test_bodies_table_refused():
    refused(base(bodies={}), "bodies", "needs at least one body")
    refused(base(bodies=[]), "bodies", "must be a table of named bodies")
    raw = base()
    del raw["bodies"]["plate"]["shape"]
    refused(raw, "bodies.plate.shape", "is required")


# --- [[boundaries]] ---

def test_boundary_fixed_defaults():
    b, = from_dict(base(boundaries=[{"body": "plate", "region": EVERYWHERE, "fixed": ["x", "z"]}])).boundaries
    assert b.name is None  # no reaction columns
    assert b.body == "plate"
    assert b.region == Shape("box", [-1.0, -1.0, -1.0, 1.0, 1.0, 1.0])
    assert b.mask == [True, False, True] and b.velocity == [0.0, 0.0, 0.0]
    assert b.time.kind == "constant"
    assert b.key == "boundaries[0]"


def test_boundary_velocity():
    bl = [{"name": "top", "body": "plate", "region": EVERYWHERE, "velocity": {"y": 1.0},
           "time": {"ramp": {"duration": 5.0e-6}}},
          {"name": "all", "body": "plate", "region": EVERYWHERE, "velocity": [1.0, 2.0, 3.0]}]
    a, b = from_dict(base(boundaries=bl)).boundaries
    assert (a.name, a.mask, a.velocity) == ("top", [False, True, False], [0.0, 1.0, 0.0])  # the named components
    assert (a.time.kind, a.time.a) == ("ramp", [5.0e-6])
    assert (b.name, b.mask, b.velocity, b.time.kind) == ("all", [True, True, True], [1.0, 2.0, 3.0], "constant")


B = {"body": "plate", "region": EVERYWHERE, "fixed": ["x"]}


@pytest.mark.parametrize("change, key, says", [
    ({"velocity": [0.0, 0.0, 0.0]}, "boundaries[0]", "exactly one of fixed or velocity"),
    ({"fixed": None}, "boundaries[0]", "exactly one of fixed or velocity"),
    ({"time": "constant"}, "boundaries[0].time", "applies to a prescribed velocity"),
    ({"fixed": []}, "boundaries[0].fixed", "non-empty list"),
    ({"fixed": ["x", "x"]}, "boundaries[0].fixed[1]", "is listed twice"),
    ({"fixed": ["w"]}, "boundaries[0].fixed[0]", "must be one of"),
    ({"fixed": None, "velocity": {}}, "boundaries[0].velocity", "names no component"),
    ({"fixed": None, "velocity": {"q": 1.0}}, "boundaries[0].velocity.q", "unknown key"),
    ({"body": "beam"}, "boundaries[0].body", "no body named 'beam'"),
    ({"region": None}, "boundaries[0].region", "is required"),
    ({"region": {"points": "p.csv"}}, "boundaries[0].region.points", "unknown shape"),
    ({"fixed": None, "velocity": [0.0, 1.0, 0.0], "time": {"square": {}}}, "boundaries[0].time.square",
     "unknown time function"),
])
def test_boundary_refused(change, key, says):
    b = {k: v for k, v in dict(B, **change).items() if v is not None}
    refused(base(boundaries=[b]), key, says)


def test_boundaries_array_and_names_refused():
    refused(base(boundaries={"body": "plate"}), "boundaries", "must be an array of tables")
    refused(base(boundaries=[dict(B, name="top"), dict(B, name="top")]), "boundaries[1].name", "'top' is used twice")


# --- [[loads]] ---

def test_load_defaults_and_given():
    ll = [{"body": "plate", "region": EVERYWHERE, "force": [0.0, 0.0, -50.0]},
          {"name": "push", "body": "plate", "region": {"sphere": {"center": [0.05, 0.02, 0.003], "radius": 0.004}},
           "force": [1.0, 0.0, 0.0], "time": {"half_sine": {"duration": 2.0e-5}}}]
    a, b = from_dict(base(loads=ll)).loads
    assert (a.name, a.body, a.force, a.time.kind, a.key) == (None, "plate", [0.0, 0.0, -50.0], "constant", "loads[0]")
    assert b.name == "push" and b.region == Shape("sphere", [0.05, 0.02, 0.003, 0.004])
    assert (b.time.kind, b.time.a, b.key) == ("half_sine", [2.0e-5], "loads[1]")


def test_load_refused():
    load = {"body": "plate", "region": EVERYWHERE, "force": [0.0, 0.0, -50.0]}
    refused(base(loads=[{"body": "plate", "region": EVERYWHERE}]), "loads[0].force", "is required")
    refused(base(loads=[dict(load, force=-50.0)]), "loads[0].force", "list of 3 numbers")
    refused(base(loads=[dict(load, body="beam")]), "loads[0].body", "no body named 'beam'")
    refused(base(loads=[dict(load, mass=1.0)]), "loads[0].mass", "unknown key")
    refused(base(loads=load), "loads", "must be an array of tables")
    # boundary and load names share the history columns
    refused(base(boundaries=[dict(B, name="top")], loads=[dict(load, name="top")]), "loads[0].name", "is used twice")


# --- [structures.NAME] ---

def test_structure_defaults():
    s = from_dict(base(structures={"wall": {"shape": PLANE}})).structures["wall"]
    assert s.name == "wall" and s.key == "structures.wall"
    assert s.shape == Shape("plane", [0.0, 0.0, -1.0, 0.0, 0.0, 1.0])
    assert s.velocity == [0.0, 0.0, 0.0]
    assert s.angular_velocity == [0.0, 0.0, 0.0]
    assert s.pivot == [0.0, 0.0, -1.0]  # a plane's point
    assert s.friction == 0.0
    assert s.static_friction is None  # as friction
    assert s.time.kind == "constant"
    assert s.stiffness is None  # "auto"


def test_structure_pivot_defaults_to_the_shape_centre():
    st = {"ball": {"shape": {"sphere": {"center": [1.0, 2.0, 3.0], "radius": 0.5}}},
          "block": {"shape": {"box": {"min": [0.0, 0.0, 1.0], "max": [2.0, 4.0, 3.0]}}},
          "post": {"shape": {"cylinder": {"base": [0.0, 0.0, 1.0], "axis": [0.0, 0.0, 2.0], "radius": 0.1,
                                          "length": 4.0}}}}
    s = from_dict(base(structures=st)).structures
    assert s["ball"].pivot == [1.0, 2.0, 3.0]
    assert s["block"].pivot == [1.0, 2.0, 2.0]
    assert s["post"].pivot == [0.0, 0.0, 3.0]  # half way along its length


def test_structure_given():
    st = {"wall": {"shape": PLANE, "velocity": [0.0, 0.0, 1.0], "angular_velocity": [0.0, 0.0, 2.0],
                   "pivot": [1.0, 1.0, 1.0], "friction": 0.2, "static_friction": 0.3, "contact_stiffness": 1.0e6,
                   "time": {"ramp": {"duration": 1.0e-4}}}}
    s = from_dict(base(structures=st)).structures["wall"]
    assert (s.velocity, s.angular_velocity, s.pivot) == ([0.0, 0.0, 1.0], [0.0, 0.0, 2.0], [1.0, 1.0, 1.0])
    assert (s.friction, s.static_friction, s.stiffness) == (0.2, 0.3, 1.0e6)
    assert (s.time.kind, s.time.a) == ("ramp", [1.0e-4])
    st["wall"].update(static_friction=0.2, contact_stiffness="auto")  # static friction may equal friction
    s = from_dict(base(structures=st)).structures["wall"]
    assert (s.friction, s.static_friction, s.stiffness) == (0.2, 0.2, None)


@pytest.mark.parametrize("change, key, says", [
    ({"shape": None}, "structures.wall.shape", "is required"),
    ({"shape": {"torus": {}}}, "structures.wall.shape.torus", "unknown shape"),
    ({"shape": {"plane": {"point": [0.0, 0.0, 0.0], "normal": [0.0, 0.0, 0.0]}}}, "structures.wall.shape.plane.normal",
     "zero vector"),
    ({"friction": -0.1}, "structures.wall.friction", "must not be negative"),
    ({"friction": 0.3, "static_friction": 0.2}, "structures.wall.static_friction", "must be at least friction (0.3)"),
    ({"static_friction": -0.1}, "structures.wall.static_friction", "must not be negative"),
    ({"static_friction": "high"}, "structures.wall.static_friction", "must be a number"),
    ({"contact_stiffness": "automatic"}, "structures.wall.contact_stiffness", "must be \"auto\""),
    ({"contact_stiffness": 0.0}, "structures.wall.contact_stiffness", "must be positive"),
    ({"pivot": [0.0, 0.0]}, "structures.wall.pivot", "list of 3 numbers"),
    ({"colour": 1}, "structures.wall.colour", "unknown key"),
])
def test_structure_refused(change, key, says):
    s = {k: v for k, v in dict({"shape": PLANE}, **change).items() if v is not None}
    refused(base(structures={"wall": s}), key, says)


def test_structures_table_and_names_refused():
    refused(base(structures=[{"shape": PLANE}]), "structures", "must be a table of named structures")
    refused(base(boundaries=[dict(B, name="top")], structures={"top": {"shape": PLANE}}), "structures.top",
            "also the name of a boundary or load")


# --- [contact] ---

def test_contact_defaults():
    assert from_dict(base()).contact == Contact(short_range=True, short_range_factor=15.0, reference_factor=0.9)


def test_contact_given():
    c = from_dict(base(contact={"short_range": False, "short_range_factor": 5, "reference_factor": 1.0})).contact
    assert c == Contact(short_range=False, short_range_factor=5.0, reference_factor=1.0)  # factor may be 1


@pytest.mark.parametrize("contact, key, says", [
    ({"short_range": "yes"}, "contact.short_range", "must be true or false"),
    ({"short_range_factor": 0.0}, "contact.short_range_factor", "must be positive"),
    ({"reference_factor": 1.1}, "contact.reference_factor", "must be at most 1"),
    ({"reference_factor": 0.0}, "contact.reference_factor", "must be positive"),
    ({"shortrange": True}, "contact.shortrange", "unknown key"),
    ([], "contact", "must be a table"),
])
def test_contact_refused(contact, key, says):
    refused(base(contact=contact), key, says)


# --- [[interfaces]] ---

IFACE = {"name": "bond", "bodies": ["plate", "skin"], "normal": [0.0, 0.0, 1.0], "tensile_fracture_energy": 1.0,
         "shear_critical_stretch": 0.01}


def test_interface_defaults_and_given():
    i, = from_dict(two_bodies(interfaces=[IFACE])).interfaces
    assert (i.name, i.bodies, i.normal, i.key) == ("bond", ["plate", "skin"], [0.0, 0.0, 1.0], "interfaces[0]")
    assert i.tensile == ("energy", 1.0)
    assert i.shear == ("stretch", 0.01)
    assert i.shear_calibration == "all"
    iface = {k: v for k, v in IFACE.items() if k not in ("tensile_fracture_energy", "shear_critical_stretch")}
    iface.update(tensile_critical_stretch=0.02, shear_fracture_energy=0.5, shear_calibration="slip")
    i, = from_dict(two_bodies(interfaces=[iface])).interfaces
    assert (i.tensile, i.shear, i.shear_calibration) == (("stretch", 0.02), ("energy", 0.5), "slip")


@pytest.mark.parametrize("change, key, says", [
    ({"name": None}, "interfaces[0].name", "is required"),
    ({"bodies": None}, "interfaces[0].bodies", "is required"),
    ({"normal": None}, "interfaces[0].normal", "is required"),
    ({"bodies": ["plate"]}, "interfaces[0].bodies", "must name two bodies"),
    ({"bodies": ["plate", "plate"]}, "interfaces[0].bodies", "two different bodies"),
    ({"bodies": ["plate", "beam"]}, "interfaces[0].bodies[1]", "no body named 'beam'"),
    ({"normal": [0.0, 0.0, 0.0]}, "interfaces[0].normal", "zero vector"),
    ({"tensile_critical_stretch": 0.01}, "interfaces[0]",
     "exactly one of tensile_fracture_energy or tensile_critical_stretch"),
    ({"shear_critical_stretch": None}, "interfaces[0]",
     "exactly one of shear_fracture_energy or shear_critical_stretch"),
    ({"tensile_fracture_energy": 1.0e9}, "interfaces[0].tensile_fracture_energy", "must lie between"),
    ({"shear_calibration": "some"}, "interfaces[0].shear_calibration", "must be one of"),
    ({"glue": 1}, "interfaces[0].glue", "unknown key"),
])
def test_interface_refused(change, key, says):
    i = {k: v for k, v in dict(IFACE, **change).items() if v is not None}
    refused(two_bodies(interfaces=[i]), key, says)


def test_interfaces_array_pairs_and_names_refused():
    refused(two_bodies(interfaces=dict(IFACE)), "interfaces", "must be an array of tables")
    again = dict(IFACE, name="bond2", bodies=["skin", "plate"])
    refused(two_bodies(interfaces=[IFACE, again]), "interfaces[1].bodies", "already have an interface")
    refused(two_bodies(interfaces=[IFACE, dict(again, name="bond")]), "interfaces[1].name", "also the name")
    refused(two_bodies(interfaces=[IFACE], structures={"bond": {"shape": PLANE}}), "interfaces[0].name",
            "also the name of a boundary, load or structure")


# --- the order of the checks ---

def full():
    """A valid case with every section."""
    return two_bodies(
        title="all", output={"fields": ["damage"], "max_displacement": ["plate"], "pictures_at": [5.0e-4],
                             "line_load": {"body": "plate", "axis": "x", "component": "z"}, "fragments": True},
        boundaries=[dict(B, name="bottom")], loads=[{"body": "plate", "region": EVERYWHERE, "force": [0.0, 0.0, 1.0]}],
        structures={"wall": {"shape": PLANE}}, contact={"reference_factor": 0.9}, interfaces=[IFACE])


def _set(*path_value):
    *path, key, value = path_value

    def spoil(raw):
        node = raw
        for p in path:
            node = node[p]
        if value is None:
            del node[key]
        else:
            node[key] = value
    return spoil


# one defect per section, in the order the sections are checked: the first is the one reported
DEFECTS = [
    (_set("title", 3), "title"),
    (_set("time", "safety", 2.0), "time.safety"),
    (_set("output", "fields", ["colour"]), "output.fields[0]"),
    (_set("materials", "ice", "density", 0.5), "materials.ice.density"),
    (_set("bodies", "plate", "horizon", 11.0), "bodies.plate.horizon"),
    (_set("boundaries", 0, "velocity", [0.0, 0.0, 0.0]), "boundaries[0]"),
    (_set("loads", 0, "force", None), "loads[0].force"),
    (_set("structures", "wall", "friction", -1.0), "structures.wall.friction"),
    (_set("contact", "reference_factor", 2.0), "contact.reference_factor"),
    (_set("interfaces", 0, "normal", None), "interfaces[0].normal"),
    (_set("output", "max_displacement", ["beam"]), "output.max_displacement[0]"),
    (_set("output", "line_load", "bins", 0), "output.line_load.bins"),
    (_set("output", "pictures_at", [2.0e-3]), "output.pictures_at"),
    (_set("output", "fragments", "yes"), "output.fragments"),
]


def test_the_first_defect_in_check_order_is_the_one_reported():
    assert from_dict(full()).title == "all"
    for i, (_, key) in enumerate(DEFECTS):
        raw = full()
        for spoil, _ in DEFECTS[i:]:
            spoil(raw)
        refused(raw, key)
