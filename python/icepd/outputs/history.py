"""history.csv: one row per `history_every` (case-format.md "Run folder"), appended whole as the run
goes so that finished rows survive a crash and no row is ever torn."""
from __future__ import annotations

import numpy as np

from ..run.atomic import Appender, write_text

BASE = ["time", "step", "kinetic_energy", "strain_energy", "broken_bond_fraction", "damage_mean"]
RESULTANT = ("fx", "fy", "fz", "mx", "my", "mz")


def _groups(case):
    """The columns of history.csv as groups in file order: each group's names, and its getter
    `get(model, obs, span)` of the values (obs: the engine's Observation, observe/mod.rs; span: the
    time since the previous row). The one list both the header and every row come from."""
    xyz = lambda name, what: [f"{name}.{what}{a}" for a in "xyz"]  # noqa: E731
    groups = [(["time", "step"], lambda m, o, span: [m.sim.time, m.sim.step]),
              (BASE[2:], lambda m, o, span: [o[c] for c in BASE[2:]])]
    for b in case.boundaries:  # named boundaries, in case order (model.boundary_names)
        if b.name:
            groups.append((xyz(b.name, "f"), lambda m, o, span, n=b.name: list(o["reactions"][dict(m.boundary_names)[n]])))
            if moving_boundary(b):  # the displacement it prescribes
                groups.append((xyz(b.name, "u"), lambda m, o, span, b=b: prescribed_displacement(b, m.sim.time)))
    if case.structures:
        groups.append(([f"{n}.{c}" for n in case.structures for c in RESULTANT],
                       lambda m, o, span: [x for r in o["structures"] for x in r]))
        # means over the interval since the previous row (impulse / time)
        groups.append(([f"{n}.mean_{c}" for n in case.structures for c in RESULTANT],
                       lambda m, o, span: [x / span if span > 0 else 0.0 for j in m.sim.take_impulses() for x in j]))
        # where each structure is: its pivot's position, displacement and velocity, and for one that
        # rotates its rotation vector (rad) and angular velocity
        turns = [any(s.angular_velocity) for s in case.structures.values()]
        groups.append(([c for n, r in zip(case.structures, turns) for c in xyz(n, "") + xyz(n, "u") + xyz(n, "v")
                        + (xyz(n, "angle_") + xyz(n, "omega_") if r else [])],
                       lambda m, o, span, turns=turns: [x for p, r in zip(m.sim.structure_poses(), turns)
                                                        for x in [*p[1], *p[2], *p[4]] + ([*p[3], *p[5]] if r else [])]))
    if case.interfaces:
        groups.append(([f"{i.name}.stripping_rate" for i in case.interfaces], lambda m, o, span: list(o["interfaces"])))
    if case.contact.short_range and len(case.bodies) > 1:  # the short-range force on each body from the others
        groups.append(([c for n in case.bodies for c in xyz(n, "contact_f")],
                       lambda m, o, span: [x for f in o["body_contact"] for x in f]))
    if case.water:  # per body in the water: mean displacement and velocity, submerged volume
        wet = [xyz(n, "mean_u") + xyz(n, "mean_v") + [f"{n}.submerged_volume"] for n in case.water.bodies]
        groups.append(([c for cols in wet for c in cols], _water_columns))
    if case.max_displacement:
        groups.append(([f"{w.name}.max_displacement" for w in case.max_displacement], _max_displacements))
    if case.relaxation:  # the last load step's iterations, re-equilibrations and residual (docs/theory.md §16)
        groups.append((["solver.iterations", "solver.rounds", "solver.residual"],
                       lambda m, o, span: list(m.sim.relaxed[:3])))
    return groups


def moving_boundary(b):
    """Whether a boundary prescribes a motion (not a spring, not held fixed)."""
    return b.spring is None and any(m and v != 0 for m, v in zip(b.mask, b.velocity))


def prescribed_displacement(b, t):
    """The displacement a boundary has prescribed by time t on its held components (0 on the free ones)."""
    f = b.time.integral(t)
    return [v * f if m else 0.0 for m, v in zip(b.mask, b.velocity)]


def _water_columns(model, obs, span):
    """Volume-weighted mean displacement and velocity of each body in the water, and its submerged volume."""
    u, v, vol = model.sim.displacements(), model.sim.velocities(), model.sim.volumes()
    out = []
    for name, sub in zip(model.case.water.bodies, model.sim.submerged_volumes()):
        sel = model.mask(name)
        w = vol[sel] / vol[sel].sum()
        out += list(w @ u[sel]) + list(w @ v[sel]) + [sub]
    return out


def _max_displacements(model, obs, span):
    """The largest |u| over each watched region's particles."""
    u = model.sim.displacements()
    return [float(np.sqrt((u[model.watch_mask(w)] ** 2).sum(axis=1)).max()) for w in model.case.max_displacement]


def columns(model_or_case):
    """The header of history.csv, from the case alone (a built model's case is used as is)."""
    case = getattr(model_or_case, "case", model_or_case)
    return [c for names, _ in _groups(case) for c in names]


def row(model, previous_time=None):
    """The values of one row; `previous_time` is the time of the row before (None for the first)."""
    obs = model.sim.observe()
    span = model.sim.time - previous_time if previous_time is not None else 0.0
    vals = []
    for names, get in _groups(model.case):
        v = get(model, obs, span)
        if len(v) != len(names):
            raise RuntimeError(f"history columns {names[0]}..: {len(v)} values for {len(names)} names")
        vals += v
    return vals


def fmt(v):
    return str(v) if isinstance(v, int) else repr(float(v))


class HistoryWriter:
    """Appends rows to history.csv, each whole or not at all (atomic.Appender), and keeps them in
    memory as arrays."""

    def __init__(self, path, cols, keep=None):
        """`keep`: continue a file from these of its data lines (a resume), else start it afresh."""
        self.cols = cols
        self.rows = [[float(x) for x in line.split(",")] for line in keep or []]
        if path and keep is not None:
            write_text(path, ",".join(cols) + "\n" + "".join(keep))
        self.file = Appender(path, append=keep is not None) if path else None
        if self.file and keep is None:
            self.file.write(",".join(cols) + "\n")

    def add(self, vals):
        if self.file:
            self.file.write(",".join(fmt(v) for v in vals) + "\n")
        self.rows.append(vals)

    def present(self) -> bool:
        """Whether history.csv is still where this run writes it (its folder not deleted)."""
        return self.file is None or self.file.present()

    def close(self):
        if self.file:
            self.file.close()  # kept: `present` still asks after it

    def arrays(self):
        data = np.array(self.rows, dtype=float).reshape(len(self.rows), len(self.cols))
        return {c: data[:, i] for i, c in enumerate(self.cols)}


def whole_rows(path, ncols):
    """The data lines of history.csv up to the first that is not a whole row of `ncols` numbers
    (a row torn by a crash, or anything after it), as text lines."""
    with open(path) as fh:
        lines = fh.readlines()[1:]
    out = []
    for line in lines:
        parts = line.rstrip("\n").split(",")
        if not line.endswith("\n") or len(parts) != ncols:
            break
        try:
            [float(x) for x in parts]
        except ValueError:
            break
        out.append(line)
    return out


def read(path):
    """history.csv as a dict of numpy arrays."""
    data = np.genfromtxt(path, delimiter=",", names=True, deletechars="", ndmin=1)
    return {n: np.atleast_1d(data[n]) for n in data.dtype.names}
