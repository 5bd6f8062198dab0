"""history.csv: one row per `history_every` (case-format.md "Run folder"), appended whole as the run
goes so that finished rows survive a crash and no row is ever torn."""
from __future__ import annotations

import numpy as np

from .atomic import Appender, write_text

BASE = ["time", "step", "kinetic_energy", "strain_energy", "broken_bond_fraction", "damage_mean"]


def columns(model_or_case):
    """The header of history.csv, from the case alone (a built model's case is used as is)."""
    case = getattr(model_or_case, "case", model_or_case)
    cols = list(BASE)
    for b in case.boundaries:  # named boundaries, in case order (model.boundary_names)
        if b.name:
            cols += [f"{b.name}.fx", f"{b.name}.fy", f"{b.name}.fz"]
    for name in case.structures:
        cols += [f"{name}.{c}" for c in ("fx", "fy", "fz", "mx", "my", "mz")]
    for name in case.structures:  # means over the interval since the previous row (impulse / time)
        cols += [f"{name}.mean_{c}" for c in ("fx", "fy", "fz", "mx", "my", "mz")]
    for itf in case.interfaces:
        cols.append(f"{itf.name}.stripping_rate")
    if case.contact.short_range and len(case.bodies) > 1:
        for name in case.bodies:  # the short-range force on each body from the others
            cols += [f"{name}.contact_fx", f"{name}.contact_fy", f"{name}.contact_fz"]
    cols += [f"{w.name}.max_displacement" for w in case.max_displacement]
    return cols


def row(model, previous_time=None):
    """The values of one row; `previous_time` is the time of the row before (None for the first)."""
    sim = model.sim
    obs = sim.observe()
    vals = [sim.time, sim.step, obs["kinetic_energy"], obs["strain_energy"], obs["broken_bond_fraction"],
            obs["damage_mean"]]
    for _, k in model.boundary_names:
        vals += list(obs["reactions"][k])
    for r in obs["structures"]:
        vals += list(r)
    if model.structure_names:
        span = sim.time - previous_time if previous_time is not None else 0.0
        for j in sim.take_impulses():
            vals += [x / span if span > 0 else 0.0 for x in j]
    vals += list(obs["interfaces"])
    if model.case.contact.short_range and len(model.bodies) > 1:
        for f in obs["body_contact"]:
            vals += list(f)
    if model.case.max_displacement:
        u = sim.displacements()
        for w in model.case.max_displacement:  # the largest |u| over the selected particles
            vals.append(float(np.sqrt((u[model.watch_mask(w)] ** 2).sum(axis=1)).max()))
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
