"""Build the engine model from a validated case: lattices, materials' derived constants, regions,
boundary conditions, loads and the time step."""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from . import _core, limits
from .case import Case, Shape
from .errors import CaseError
from .spec import body_model, spec


@dataclass
class BodyInfo:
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
            from .surfaces import Surfaces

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
    """Per-body derived constants (docs/physics.md §2, computed by the engine, material/calibrate.rs)
    in case order."""
    out = []
    for idx, (name, b) in enumerate(case.bodies.items()):
        m = case.materials[b.material]
        try:
            d = _core.body_constants(body_model(m, b))
        except ValueError as e:
            raise refused(case, e, f"bodies.{name}") from None
        sc = d["compressive_critical_stretch"]
        info = BodyInfo(name, idx, 0, b.spacing, d["horizon"], d["bond_constant"], d["critical_stretch"],
                        None if math.isinf(sc) else sc, d["density"], d["wave_speed"], b.surface_correction)
        info.model, info.bulk, info.shear, info.influence = m.model, d["bulk"], d["shear"], m.influence
        info.wc = d["critical_bond_energy"]
        info.failure_strain = list(d["failure_strain"])
        out.append(info)
    return out


# Bytes per particle a model holds at its peak (docs/performance.md), for the guard below.
PEAK_BYTES_PER_PARTICLE = 1500
FILL = {"box": 1.0, "sphere": math.pi / 6, "cylinder": math.pi / 4}


def available_memory():
    """Bytes of memory available to a new allocation (MemAvailable), or None if unknown."""
    try:
        with open("/proc/meminfo") as fh:
            for line in fh:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except OSError:
        pass
    return None


# Beyond them, contact lists per particle (estimate.py says what they hold).
STRUCTURE_BYTES_PER_PARTICLE = 24
SHORT_RANGE_BYTES_PER_PARTICLE = 24 + 12 + 16 + 8 + 8 + 32 + 12 + 8


def _lattice_cells(case, name, b):
    """The log of the lattice cells a body's shape spans (refused past 2^31), before generating it."""
    p = b.shape.params
    if b.shape.kind == "box":
        ext = [p[3] - p[0], p[4] - p[1], p[5] - p[2]]
    elif b.shape.kind == "sphere":
        ext = [2 * p[3]] * 3
    else:
        ax = np.array(p[3:6]) / np.linalg.norm(p[3:6])
        r, length = p[6], p[7]
        ext = [abs(ax[k]) * length + 2 * r * math.sqrt(max(0.0, 1 - ax[k] ** 2)) for k in range(3)]
    log_cells = sum(math.log(max(1.0, e / b.spacing)) for e in ext)
    key = f"bodies.{name}"
    if log_cells > math.log(2**31):
        cells = math.exp(min(log_cells, 700.0))
        raise CaseError(case.path.name, key, f"its shape spans {cells:.3g} lattice cells at spacing {b.spacing:g} m, "
                                             "more than the engine takes (2^31); use a coarser spacing or a smaller shape")
    return log_cells


def guard_memory(case):
    """Refuse a model whose bodies, all together with their contact lists, could not be held in the
    memory available, before any lattice is generated."""
    expected = {name: len(b.shape.points) if b.shape.kind == "points"
                else math.exp(_lattice_cells(case, name, b)) * FILL[b.shape.kind] for name, b in case.bodies.items()}
    per = (PEAK_BYTES_PER_PARTICLE + STRUCTURE_BYTES_PER_PARTICLE * bool(case.structures)
           + SHORT_RANGE_BYTES_PER_PARTICLE * case.contact.short_range)
    need, avail = sum(expected.values()) * per, available_memory()
    if avail is not None and need > avail:
        big = max(expected, key=expected.get)
        many = f"{len(expected)} bodies, " if len(expected) > 1 else ""
        raise CaseError(case.path.name, f"bodies.{big}" if len(expected) == 1 else "bodies",
                        f"{many}about {sum(expected.values()):.3g} particles need ~{need / 2**30:.1f} GiB, more than "
                        f"the {avail / 2**30:.1f} GiB available (the largest, {big!r}, has ~{expected[big]:.3g}); use a "
                        "coarser spacing or smaller shapes")


def body_points(case: Case, infos):
    """Points, volumes and body ids of every body, in case order."""
    pts, vols, ids = [], [], []
    guard_memory(case)
    for info, (name, b) in zip(infos, case.bodies.items()):
        if b.shape.kind == "points":
            p, v = b.shape.points[:, :3], b.shape.points[:, 3]
        else:
            p = _core.lattice_points(spec(b.shape, omit=("points",)), b.spacing)
            v = np.full(len(p), b.spacing ** 3)
        for h in b.holes:
            keep = ~inside(h, p)
            p, v = p[keep], v[keep]
        if len(p) == 0:
            raise CaseError(case.path.name, f"bodies.{name}.shape",
                            f"holds no particle at spacing {b.spacing:g} m (make the shape larger or the spacing smaller)")
        if len(p) > 2**31:
            raise CaseError(case.path.name, f"bodies.{name}", f"has {len(p)} particles, more than the engine takes")
        info.particles = len(p)
        pts.append(p)
        vols.append(v)
        ids.append(np.full(len(p), info.index, dtype=np.uint16))
    return np.concatenate(pts), np.concatenate(vols), np.concatenate(ids)


def body_models(case: Case):
    """Each body with its material, as the engine builds it (spec.body_model), in case order."""
    return [body_model(case.materials[b.material], b) for b in case.bodies.values()]


def time_step(case: Case, stable_dt: float):
    """The time step to use and the number of steps (case-format.md [time]); under dynamic relaxation
    the load step and the number of load steps ([solver] load_steps)."""
    if case.relaxation:
        return case.end / case.solver.load_steps, case.solver.load_steps
    if case.dt is None and not (0.0 < stable_dt < math.inf):
        # no bond sets a stable step (bodies of single particles)
        raise CaseError(case.path.name, "time.dt", "no bond sets a stable time step (is every body a single particle?); "
                                                   "give time.dt")
    if case.dt is not None:
        if case.dt > stable_dt:
            # enough digits to tell the two apart, and advice rounded down (so it is below the estimate)
            digits = 4
            while f"{case.dt:.{digits}g}" == f"{stable_dt:.{digits}g}" and digits < 17:
                digits += 1
            e = math.floor(math.log10(stable_dt)) - digits + 1
            advice = math.floor(stable_dt / 10 ** e) * 10 ** e
            raise CaseError(case.path.name, "time.dt",
                            f"{case.dt:.{digits}g} s exceeds the stable estimate {stable_dt:.{digits}g} s (docs/physics.md §3); "
                            f"use dt <= {advice:.{digits}g} or omit dt for automatic (safety x estimate)")
        dt = case.dt
    else:
        dt = case.safety * stable_dt
    if case.end / dt > MAX_STEPS:  # before the whole count, which may not fit a number (end/dt = inf)
        raise CaseError(case.path.name, "time.end",
                        f"{case.end:g} s takes {case.end / dt:.3g} steps of {dt:.3g} s, more than the {MAX_STEPS:.0e} a "
                        "run can finish; check time.end, time.dt and the materials' density and modulus (they set "
                        "the step)")
    return dt, step_count(case.end, dt)


# A run of more steps could not finish (a trillion steps at a microsecond each is eleven days).
MAX_STEPS = 10**12


def step_count(end: float, dt: float):
    """Steps of `dt` to reach `end` (None without a step)."""
    return max(1, math.ceil(end / dt - 1e-9)) if dt > 0 else None


def select(case: Case, region: Shape, body_name, key, x0, body, index):
    """The particles of body `body_name` (reference positions `x0`, body ids `body`, `index` the
    bodies' ids by name) inside `region`; an error if none."""
    sel = np.flatnonzero(inside(region, x0) & (body == index[body_name]))
    if len(sel) == 0:
        raise CaseError(case.path.name, f"{key}.region", f"selects no particle of body {body_name!r}")
    return sel.astype(np.uint32)


def boundary_selections(case: Case, x0, body, index):
    """Each boundary's particles (`select`), refusing a particle whose component two boundaries
    prescribe differently (a fixed component and a prescribed velocity, or two velocities or time
    functions): only one of them could act. Two that agree (fixed edges meeting at a corner) may
    overlap; each reports the reaction of all its particles."""
    sels = [select(case, bc.region, bc.body, bc.key, x0, body, index) for bc in case.boundaries]
    for c, axis in enumerate("xyz"):
        owner = np.full(len(x0), -1)
        for k, (bc, sel) in enumerate(zip(case.boundaries, sels)):
            if not bc.mask[c]:
                continue
            for o in np.unique(owner[sel][owner[sel] >= 0]):
                a = case.boundaries[o]
                same = (a.velocity[c] == bc.velocity[c] == 0.0
                        or (a.velocity[c] == bc.velocity[c]
                            and (a.time.kind, a.time.a, a.time.b) == (bc.time.kind, bc.time.a, bc.time.b)))
                if not same:
                    n = int(np.count_nonzero(owner[sel] == o))
                    what = lambda b: (f"{b.key} ({b.name!r})" if b.name else b.key)  # noqa: E731
                    raise CaseError(case.path.name, bc.key,
                                    f"prescribes {axis} on {n} particles that {what(a)} also prescribes, differently; "
                                    f"a particle's component can follow one prescription (make the regions disjoint)")
            owner[sel] = k
    return sels


# Particles of two bodies placed closer than this share of r_i + r_j (touching: 1) overlap: the
# contact distance of a pair follows where it was placed (docs/physics.md §4), so overlapping bodies would
# sit inside each other, pushed apart by nothing.
OVERLAP = 0.5


def overlap_check(case: Case, infos, pts, ids):
    """Refuse bodies placed overlapping (case-format.md [bodies]): a particle inside another body's
    shape (and none of its holes), or particles of two bodies nearer than OVERLAP (r_i + r_j)."""
    if len(infos) < 2:
        return
    for b in infos:
        shape = case.bodies[b.name].shape
        if shape.kind == "points":
            continue
        others = np.flatnonzero(ids != b.index)
        hit = inside(shape, pts[others])
        for h in case.bodies[b.name].holes:
            hit &= ~inside(h, pts[others])
        if hit.any():
            k = others[np.argmax(hit)]
            p = pts[k]
            raise CaseError(case.path.name, f"bodies.{b.name}.shape",
                            f"overlaps body {infos[ids[k]].name!r}: its particle at ({p[0]:.4g}, {p[1]:.4g}, "
                            f"{p[2]:.4g}) m lies inside this shape; place the bodies touching or apart")
    radius = [0.5 * i.spacing for i in infos]
    hit = _core.closest_across_bodies(pts, ids.astype(np.uint16).tolist(), radius, OVERLAP)
    if hit:
        i, j, d = hit
        a, b = infos[ids[i]], infos[ids[j]]
        p = pts[i]
        raise CaseError(case.path.name, f"bodies.{b.name}",
                        f"overlaps body {a.name!r}: a particle of each {d:.3g} m apart near ({p[0]:.4g}, {p[1]:.4g}, "
                        f"{p[2]:.4g}) m, under half the {radius[a.index] + radius[b.index]:.3g} m of particles placed "
                        "touching; place the bodies touching or apart")


def start_checks(case: Case, infos, pts, ids):
    """The checks `build` makes on where things start, for `icepd check`, which builds no model:
    every boundary, load and watched region selects particles, and no particle starts inside a
    structure or pressed into it."""
    overlap_check(case, infos, pts, ids)
    index = {i.name: i.index for i in infos}
    boundary_selections(case, pts, ids, index)
    for item in case.loads:
        select(case, item.region, item.body, item.key, pts, ids, index)
    for w in case.max_displacement:
        if w.region is not None:
            select(case, w.region, w.body, w.key, pts, ids, index)
    radius = np.array([0.5 * i.spacing for i in infos])[ids]
    for name, s in case.structures.items():
        try:
            why = _core.structure_refusal(spec(s), pts, radius.tolist())
        except ValueError as e:
            why = str(e)
        if why:
            raise CaseError(case.path.name, f"{s.key}.shape", why)


def survey(case: Case, threads: int = 0):
    """What `icepd check` reports, without building bonds."""
    infos = derived(case)
    pts, vols, ids = body_points(case, infos)
    start_checks(case, infos, pts, ids)
    sv = _core.survey(pts, vols, ids, body_models(case), threads)
    body_bonds, stable, nbytes, auto_dt = sv["body_bonds"], sv["stable_dt"], sv["bytes"], sv["contact_stable_dt"]
    for info, nb, n, pm, s0 in zip(infos, body_bonds, sv["layers"], sv["plate_moduli"], sv["critical_stretch"]):
        info.bonds, info.layers, info.plate, info.critical_stretch = int(nb), int(n), pm, s0
    if case.interfaces or case.relaxation:
        # interface bonds change the stable step: build the model for it (and the calibration); a
        # relaxation is refused what it cannot take only by a built model (solver/setup.rs)
        m = build(case, threads)
        stable = m.sim.stable_dt
        for info, x in zip(infos, m.bodies):
            info.bonds = x.bonds
        survey.interfaces = m.interfaces
        nbytes = m.sim.bytes  # the built model's arrays, interface bonds included
    elif case.structures:
        if any(s.stiffness is not None for s in case.structures.values()):
            # given stiffnesses: build the model for its exact stable step (structures are rare in checks)
            stable = build(case, threads).sim.stable_dt
        elif not all(s.constraint for s in case.structures.values()):  # a constraint leaves the step as it is
            stable = min([stable] + [d for d, i in zip(auto_dt, infos) if i.particles])
    dt, steps = time_step(case, stable)
    limits.check(case, infos, dt, steps)
    return infos, stable, dt, steps, nbytes


survey.interfaces = {}


def build(case: Case, threads: int = 0) -> Model:
    """Build the engine model; raises CaseError for regions that select nothing or a bad dt."""
    if not (isinstance(threads, int) and threads >= 0):
        raise ValueError(f"threads must be a whole number, 0 for all cores, not {threads!r}")
    infos = derived(case)
    pts, vols, ids = body_points(case, infos)
    overlap_check(case, infos, pts, ids)
    try:
        sim = _core.Simulation(pts, vols, ids, body_models(case), threads)
    except ValueError as e:
        raise refused(case, e, "bodies") from None
    for info, nb, s0, n in zip(infos, sim.body_bonds(), sim.critical_stretch(), sim.body_layers()):
        info.bonds, info.critical_stretch, info.layers = int(nb), s0, int(n)
    interfaces = add_interfaces(case, sim, infos)
    stiffness = add_structures(case, sim)
    sim.enable_contact(spec(case.contact))
    dt, steps = time_step(case, sim.stable_dt)
    limits.check(case, infos, dt, steps)
    sim.dt = dt

    x0, body = sim.reference_positions(), sim.body_ids()
    index = {i.name: i.index for i in infos}
    for name, b in case.bodies.items():
        if any(b.velocity):
            sim.set_velocity(np.flatnonzero(body == index[name]).astype(np.uint32).tolist(), b.velocity)

    named = []
    max_speed = max([math.hypot(*b.velocity) for b in case.bodies.values()] + [0.0])
    for bc, sel in zip(case.boundaries, boundary_selections(case, x0, body, index)):
        k = sim.add_constraint(sel.tolist(), spec(bc, omit=("region",)))
        if bc.name:
            named.append((bc.name, k))
        max_speed = max(max_speed, math.hypot(*bc.velocity) * limits.peak_factor(bc.time))
    for name, b in case.bodies.items():
        if b.floating:
            z = x0[body == index[name], 2]
            sim.add_buoyancy(index[name], b.floating[0], b.floating[1], float(z.max() - z.min()) + b.spacing)
    add_water(case, sim, index)
    vol = sim.volumes()
    for ld in case.loads:
        sel = select(case, ld.region, ld.body, ld.key, x0, body, index)
        sim.add_load(sel.tolist(), float(vol[sel].sum()), spec(ld, omit=("region",)))
    # a runaway: faster than ten times the fastest wave speed plus any prescribed speed
    max_speed = max([max_speed] + [limits.structure_speed(s) for s in case.structures.values()])
    sim.speed_limit = 10.0 * max(i.wave_speed for i in infos) + 10.0 * max_speed
    alpha = case.solver.viscous_damping
    if alpha * dt > 1:  # −ρ α v over a step would reverse the velocity (docs/theory.md §16b)
        raise CaseError(case.path.name, "solver.viscous_damping",
                        f"{alpha:g} 1/s times the time step {dt:.3g} s is {alpha * dt:.3g}; it must be at most 1 (a "
                        f"step would reverse the motion): use at most {1 / dt:.4g} 1/s")
    try:
        sim.set_solver(spec(case.solver))
    except ValueError as e:
        raise refused(case, e, "solver") from None
    model = Model(case, sim, infos, named, dt, steps, structure_names=list(case.structures),
                  contact_stiffness=stiffness, interfaces=interfaces)
    for w in case.max_displacement:
        model.watch_mask(w)  # an empty region is an error before the run starts
    return model


def add_water(case: Case, sim, index):
    """[gravity] on every body and the [water] its bodies float in (docs/theory.md §13b)."""
    try:
        if any(case.gravity):
            sim.set_gravity(case.gravity)
        if case.water:
            w = spec(case.water)
            sim.add_water(dict(w, key="water", bodies=[index[n] for n in case.water.bodies]))
    except ValueError as e:
        raise refused(case, e, "water") from None


def add_interfaces(case: Case, sim, infos):
    """Bond the bodies each interface names (docs/physics.md §7); returns each one's calibration."""
    index = {i.name: i.index for i in infos}
    out = {}
    for itf in case.interfaces:
        try:
            out[itf.name] = sim.add_interface(spec(itf), [index[b] for b in itf.bodies])
        except ValueError as e:
            raise refused(case, e, itf.key) from None
    return out


def add_structures(case: Case, sim):
    """Add the case's rigid structures; the penalty stiffness per body is "auto" or the given value."""
    auto = sim.auto_contact_stiffness()
    used = {}
    for name, s in case.structures.items():
        k = [0.0] * len(auto) if s.constraint else list(auto) if s.stiffness is None else [s.stiffness] * len(auto)
        try:
            sim.add_structure(spec(s), k)
        except ValueError as e:
            raise refused(case, e, f"{s.key}.shape") from None
        used[name] = k
    return used
