"""The records of a resolved case (docs/case-format.md): one dataclass per section, fully resolved,
as the parser (parse.py) makes them and the engine's specs read them by field name (spec.py)."""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

@dataclass
class Shape:
    kind: str  # box | cylinder | sphere | points
    params: list  # numbers for the core (see icepd._core.lattice_points) or [] for points
    points: object = None  # (n,4) array x,y,z,volume for points files
    note: tuple | None = None  # (key, message): what reading it changed, an `icepd check` warning


@dataclass
class TimeFunction:
    kind: str  # constant | ramp | half_sine | table
    a: list = field(default_factory=lambda: [0.0])
    b: list = field(default_factory=list)

    def value(self, t):
        """f(t), evaluated by the engine (time_fn.rs) so Python and the run agree exactly."""
        from .. import _core
        from .spec import spec

        return _core.time_function(spec(self), [float(t)], False)[0]

    def integral(self, t):
        """∫₀ᵗ f, closed form (the distance a structure with this time function has travelled per unit
        velocity)."""
        from .. import _core
        from .spec import spec

        return _core.time_function(spec(self), [float(t)], True)[0]


@dataclass
class Material:
    name: str
    model: str
    density: float
    youngs_modulus: float
    poissons_ratio: float
    fracture_energy: float | None
    critical_stretch: float | None
    compressive_critical_stretch: float | None
    influence: str = "constant"  # LPS influence function: "constant" (ω = 1) or "inverse_length" (ω = δ/|ξ|)
    failure: str = "stretch"  # bond failure: "stretch" (critical stretch) or "energy" (critical bond energy)
    flexural_strength: float | None = None  # Pa: s0 from the outer fibre of a thin body (docs/theory.md §6b)
    compressive_strength: float | None = None  # Pa: bonds break at s < -sigma_c/E (docs/theory.md §15)
    compressive_strength_rate: dict | None = None  # sigma_c (rate/reference_rate)^exponent on [lowest, highest]
    pressure_hardening: float = 0.0  # alpha: s0 + alpha max(0, -theta) under compression (docs/theory.md §15d)
    flexural_failure: str = "outer_layer"  # where flexural_strength is held: "outer_layer" or "surface" (§6b)


@dataclass
class Body:
    name: str
    material: str
    spacing: float
    horizon: float  # in multiples of spacing, as in the file
    shape: Shape
    velocity: list
    holes: list = field(default_factory=list)  # shapes whose particles are removed (notches, voids)
    bond_constant: str = "calibrated"  # or "analytical" (c = 18k/(πδ⁴) exactly, as LAMMPS examples)
    surface_correction: bool = False  # scale bonds near free surfaces (docs/theory.md §6)
    thin: bool = False  # correct bending where 1-16 layers thick (docs/theory.md §6b, §6c)
    floating: tuple | None = None  # (water density, gravity): weight and buoyancy on still water (§13)


@dataclass
class Boundary:
    name: str | None
    body: str
    region: Shape
    mask: list  # three bools
    velocity: list  # three floats
    time: TimeFunction
    key: str  # e.g. "boundaries[0]" for messages
    spring: dict | None = None  # {stiffness: [3], damping: [3]}: a far-field spring instead (§13b)
    at_face: bool = False  # held at the region's face, not its particles' centres (docs/theory.md §6d)


@dataclass
class Load:
    name: str | None
    body: str
    region: Shape
    force: list
    time: TimeFunction
    key: str


@dataclass
class Structure:
    name: str
    shape: Shape  # kind plane | box | cylinder | sphere | mesh; a mesh carries (vertices, triangles) in points
    velocity: list
    angular_velocity: list
    pivot: list
    friction: float
    time: TimeFunction
    stiffness: float | None  # N/m per particle, None for "auto"
    key: str
    static_friction: float | None = None  # None: as friction
    constraint: bool = False  # contact_stiffness = "constraint": no penalty (docs/theory.md §10)


@dataclass
class Interface:
    name: str
    bodies: list  # [adhered body, substrate]
    normal: list
    tensile: tuple  # ("energy" | "stretch", value)
    shear: tuple
    key: str
    shear_calibration: str = "all"  # G_S over all shear bonds ("all", the EIDI study) or those a slip stretches ("slip")


@dataclass
class Contact:
    short_range: bool = True  # repulsion between bodies and between fragments (docs/physics.md §4)
    short_range_factor: float = 15.0  # c_S = factor x c
    reference_factor: float = 0.9  # d = min(factor |x_j - x_i|, 1.35 (r_i + r_j)), docs/physics.md §4
    restitution: float = 1.0  # the pairs' coefficient of restitution (docs/theory.md §14); 1: elastic
    friction: float = 0.0  # Coulomb friction between the pairs (docs/theory.md §14)


@dataclass
class Stop:
    """time.stop (docs/case-format.md): end the run once |column| has fallen below `below` times its
    largest magnitude so far, judged at each history row from `after` s on (a test machine's break
    detection)."""
    column: str
    below: float
    after: float = 0.0


@dataclass
class Solver:
    """[solver] (docs/case-format.md, docs/theory.md §16): explicit dynamics, or dynamic relaxation of
    load steps over the case's time taken as pseudo-time."""
    kind: str = "explicit"  # | "dynamic_relaxation"
    viscous_damping: float = 0.0  # 1/s, explicit: f -= rho alpha v
    local_damping: float = 0.0  # explicit: f_k -= a |f_k| sign(v_k), 0 <= a < 1
    load_steps: int = 100  # dynamic relaxation: equal load steps over [0, time.end]
    tolerance: float = 1e-4  # out-of-balance force / external load at equilibrium
    max_iterations: int = 100_000  # per load step
    max_rounds: int = 10_000  # re-equilibrations after bonds broke, per load step
    safety: float = 0.7  # the fictitious step as a share of the stable step (time.safety)


@dataclass
class Water:
    """[water]: the bodies below the plane z = level feel buoyancy, drag and added mass (docs/theory.md §13b)."""
    bodies: list  # body names
    level: float = 0.0  # m, z of the free surface
    density: float = 1025.0  # kg/m³, sea water
    drag_coefficient: float = 1.05  # per wetted exposed face: a cube face-on (Hoerner 1965)
    added_mass: float = 0.5  # x the displaced water's mass: a sphere (Newman 1977)
    current: list = field(default_factory=lambda: [0.0, 0.0, 0.0])  # m/s


@dataclass
class Watch:
    """An `output.max_displacement` entry: the largest |u| over `body`'s particles (in `region`)."""
    name: str  # the history column is NAME.max_displacement
    body: str
    region: Shape | None
    key: str


@dataclass
class LineLoad:
    """`output.line_load`: the short-range force from the other bodies on `body`, per unit length
    along `axis`, in `bins` equal bins (line_load.csv, plots/line_load.png)."""
    body: str
    axis: int  # 0, 1, 2
    component: int  # force component summed
    bins: int


@dataclass
class Case:
    path: Path
    title: str
    end: float
    dt: float | None
    safety: float
    history_every: float | None
    frame_every: float | None
    fields: list
    materials: dict
    bodies: dict
    boundaries: list
    loads: list
    raw: dict = field(repr=False, default_factory=dict)
    checkpoint_every: float | None = None  # s of simulated time between checkpoints
    checkpoint_wall: float = 600.0  # s of wall-clock time between checkpoints
    structures: dict = field(default_factory=dict)
    contact: Contact = field(default_factory=Contact)
    interfaces: list = field(default_factory=list)
    pictures_at: list = field(default_factory=list)  # s: extra top-view pictures of damage (and detachment)
    max_displacement: list = field(default_factory=list)  # Watch entries: NAME.max_displacement columns
    line_load: LineLoad | None = None
    fragments: bool = True  # fragments.csv, plots/fragments.png and summary statistics at the end
    gravity: list = field(default_factory=lambda: [0.0, 0.0, 0.0])  # m/s², on every body
    water: Water | None = None
    solver: Solver = field(default_factory=Solver)
    stop: Stop | None = None

    @property
    def relaxation(self) -> bool:
        """Whether the case is stepped by dynamic relaxation (its time is pseudo-time)."""
        return self.solver.kind == "dynamic_relaxation"
