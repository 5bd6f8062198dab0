"""The engine's model of a validated case: built in one call by the engine (crates/icepd-core/src/model,
lattices, constants, start checks, time step and limits), with the masks and surfaces the outputs
read."""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from . import _core
from .case import Case, Shape
from .errors import CaseError
from .case.spec import body_model, case_spec, spec


@dataclass
class BodyInfo:
    """A body as the engine built or surveyed it (model/report.rs `BodyReport`)."""
    name: str
    index: int
    particles: int
    spacing: float  # m
    horizon: float  # m
    bond_constant: float
    critical_stretch: float
    compressive_critical_stretch: float | None
    density: float
    wave_speed: float
    surface_correction: bool = False
    bonds: int = 0
    layers: int = 0  # through the thinnest dimension (thin.rs `layers`; 17 = thicker than 16)
    plate: list | None = None  # [membrane, bending] moduli of a plate that thick / continuum's
    model: str = "pmb"
    bulk: float = 0.0
    shear: float = 0.0
    influence: str = "constant"
    wc: float = math.inf
    # uniaxial strains at the first bond to break: tension, compression (axial bonds), splitting (lateral)
    failure_strain: list = field(default_factory=lambda: [math.inf, math.inf, math.inf])


@dataclass
class Model:
    case: Case
    sim: object  # icepd._core.Simulation
    bodies: list
    boundary_names: list  # (name, constraint index) for named boundaries
    dt: float
    steps: int
    meta: dict = field(default_factory=dict)
    structure_names: list = field(default_factory=list)
    contact_stiffness: dict = field(default_factory=dict)  # structure -> N/m per particle, per body
    interfaces: dict = field(default_factory=dict)  # name -> calibration (interface.rs)
    threads: int = 0  # the engine's threads (0: all cores)

    @property
    def particles(self):
        return self.sim.particles

    def mask(self, body: str):
        """Which engine particles belong to `body` (cached; the engine's order is fixed)."""
        if body not in self.meta.setdefault("masks", {}):
            ids = self.sim.body_ids()
            self.meta["masks"][body] = ids == next(b.index for b in self.bodies if b.name == body)
        return self.meta["masks"][body]

    @property
    def surfaces(self):
        """The structures' surfaces for frames and plots (surfaces.py; cached), None without structures."""
        if not self.case.structures:
            return None
        if "surfaces" not in self.meta:
            from .outputs.surfaces import Surfaces

            self.meta["surfaces"] = Surfaces(self.case, self.sim.reference_positions())
        return self.meta["surfaces"]

    def watch_mask(self, w):
        """The particles of an `output.max_displacement` entry (case.Watch)."""
        masks = self.meta.setdefault("watch_masks", {})
        if w.name not in masks:
            m = self.mask(w.body)
            if w.region is not None:
                m = m & inside(w.region, self.sim.reference_positions())
                if not m.any():
                    raise CaseError(self.case.path.name, f"{w.key}.region", f"selects no particle of body {w.body!r}")
            masks[w.name] = m
        return masks[w.name]


def body_masses(infos, volumes, ids) -> dict:
    """Each body's mass, kg: its particles' volumes times its density."""
    return {i.name: float(volumes[ids == i.index].sum()) * i.density for i in infos}


def inside(shape: Shape, points):
    """Which of `points` lie inside `shape` (shape.rs)."""
    return _core.contains(spec(shape), points)


def refused(case: Case, e: ValueError, key: str):
    """An engine refusal as a CaseError naming the case key the engine gave (`_core.Refused.key`),
    else `key`."""
    return CaseError(case.path.name, getattr(e, "key", "") or key, str(e))


def derived(case: Case):
    """Per-body constants before the lattice is made (material/calibrate.rs), in case order."""
    out = []
    for idx, (name, b) in enumerate(case.bodies.items()):
        try:
            d = _core.body_constants(body_model(case.materials[b.material], b))
        except ValueError as e:
            raise refused(case, e, f"bodies.{name}") from None
        out.append(_info(dict(d, name=name, index=idx)))
    return out


def available_memory():
    """Bytes of memory available to a new allocation (MemAvailable), or None if unknown."""
    return _core.memory_budget()[0]


# Bytes per particle a model holds at its peak, and its contact lists (model/points.rs; estimate.py says
# what they hold).
_, PEAK_BYTES_PER_PARTICLE, STRUCTURE_BYTES_PER_PARTICLE, SHORT_RANGE_BYTES_PER_PARTICLE = _core.memory_budget()


def step_count(end: float, dt: float):
    """Steps of `dt` to reach `end` (None without a step; model/limits.rs `step_count`)."""
    return max(1, math.ceil(end / dt - 1e-9)) if dt > 0 else None


def _info(b: dict) -> BodyInfo:
    """A body as the engine reports it (model/report.rs `BodyReport`)."""
    return BodyInfo(**dict(b, failure_strain=list(b["failure_strain"])))


def _infos(report):
    return [_info(b) for b in report["bodies"]]


@dataclass
class Survey:
    """What `icepd check` reports of a case without building it (model/build.rs `survey`)."""
    bodies: list  # BodyInfo per body
    stable_dt: float
    dt: float
    steps: int
    bytes: int  # the model's arrays
    interfaces: dict  # name -> calibration, where interfaces made the survey build the model
    water: dict  # body -> where it floats at rest (model/afloat.rs): mass, submerged volumes, rest_shift
    points: np.ndarray  # (n, 3) reference positions in case order (before the engine orders them)
    volumes: np.ndarray
    body_ids: np.ndarray


def survey(case: Case, threads: int = 0) -> Survey:
    """The build's checks, bonds, stable step and memory, without the families."""
    try:
        r = _core.survey_case(_engine_case(case), threads)
    except ValueError as e:
        raise refused(case, e, "bodies") from None
    water = {w.pop("name"): w for w in r["water"]}
    return Survey(_infos(r), r["stable_dt"], r["dt"], r["steps"], r["bytes"], dict(r["interfaces"]), water,
                  r["points"], r["volumes"], r["body_ids"])


def _engine_case(case: Case) -> dict:
    """The case as the engine builds it (case/spec.py `case_spec`), with what its start limits need
    of [output]: the history rows held in memory and the watched regions."""
    from .outputs.history import columns

    return dict(case_spec(case), output={"history_every": case.history_every, "history_columns": len(columns(case)),
                                         "watches": spec(case.max_displacement)})


def build(case: Case, threads: int = 0) -> Model:
    """Build the engine model (model/build.rs); a CaseError for anything the case cannot start with."""
    if not (isinstance(threads, int) and threads >= 0):
        raise ValueError(f"threads must be a whole number, 0 for all cores, not {threads!r}")
    try:
        sim, r = _core.build(_engine_case(case), threads)
    except ValueError as e:
        raise refused(case, e, "bodies") from None
    model = Model(case, sim, _infos(r), [tuple(x) for x in r["boundary_names"]], r["dt"], r["steps"],
                  structure_names=list(case.structures), contact_stiffness=dict(r["contact_stiffness"]),
                  interfaces=dict(r["interfaces"]), threads=threads)
    for w in case.max_displacement:
        model.watch_mask(w)  # an empty region is an error before the run starts
    return model
