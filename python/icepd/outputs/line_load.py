"""line_load.csv: how the load from the other bodies spreads along one axis of a body (the ice force
distribution across a plate's width, Wang et al. 2018 Fig. 10), one profile per history row.

Each bin holds Σ f_c V of the body's particles whose reference position along the axis falls in it,
divided by the bin width: force per unit length, N/m (f_c: the short-range force density from the
other bodies, the `contact_force` frame field). Rows are appended whole with history.csv.
"""
from __future__ import annotations

import numpy as np

from ..run.atomic import Appender
from ..case import COMPONENTS, LineLoad

HEADER = "time,position,force_per_length"


class LineLoadWriter:
    def __init__(self, path, model, spec: LineLoad, append=False):
        self.spec = spec
        self.mask = model.mask(spec.body)
        x = model.sim.reference_positions()[self.mask, spec.axis]
        h = next(b.spacing for b in model.bodies if b.name == spec.body)
        self.lo, hi = float(x.min()) - h / 2, float(x.max()) + h / 2
        self.width = (hi - self.lo) / spec.bins
        self.index = np.clip(((x - self.lo) / self.width).astype(np.int64), 0, spec.bins - 1)
        self.volume = model.sim.volumes()[self.mask]
        self.centres = self.lo + self.width * (np.arange(spec.bins) + 0.5)
        self.times, self.profiles = [], []
        self.fh = None
        if path is not None:
            self.fh = Appender(path, append)
            if not append:
                self.fh.write(HEADER + "\n")

    def restore(self, path, rows, case_file):
        """Keep the profiles of the first `rows` history rows (a resumed run redoes the rest). A file
        written with other bins (or none) cannot be continued: CaseError, as for history.csv."""
        from ..errors import CaseError

        self.fh.close()
        with open(path) as fh:
            lines = fh.readlines()[: 1 + rows * self.spec.bins]
        try:
            data = np.array([[float(v) for v in ln.split(",")] for ln in lines[1:]]).reshape(rows, self.spec.bins, 3)
            same = lines[0].strip() == HEADER and (rows == 0 or np.allclose(data[0, :, 1], self.centres, rtol=0,
                                                                            atol=1e-9 * self.width))
        except (ValueError, IndexError):  # too few rows, or an empty file
            same = False
        if not same:
            raise CaseError(case_file, "output.line_load", f"{path} was written with other bins than the case asks "
                                                           "for now; start afresh with --overwrite")
        with open(path, "w") as fh:
            fh.writelines(lines)
        self.times = list(data[:, 0, 0])
        self.profiles = list(data[:, :, 2])
        self.fh = Appender(path, append=True)

    def add(self, sim):
        f = sim.contact_force_density()[self.mask, self.spec.component] * self.volume
        q = np.bincount(self.index, weights=f, minlength=self.spec.bins) / self.width
        self.times.append(sim.time)
        self.profiles.append(q)
        if self.fh:
            t = repr(float(sim.time))
            self.fh.write("".join(f"{t},{c!r},{v!r}\n" for c, v in zip(self.centres.tolist(), q.tolist())))

    def close(self):
        if self.fh:
            self.fh.close()
            self.fh = None

    def held(self, model):
        """(lo, hi) along the axis of the box-shaped boundaries on this body (stiffeners, clamps)."""
        a, hi_body = self.spec.axis, self.lo + self.width * self.spec.bins
        spans = []
        for b in model.case.boundaries:
            if b.body == self.spec.body and b.region.kind == "box":
                lo, hi = max(b.region.params[a], self.lo), min(b.region.params[3 + a], hi_body)
                if hi > lo:
                    spans.append((lo, hi))
        return spans

    def label(self):
        s = self.spec
        return f"{s.body}: force {COMPONENTS[s.component]} per unit length along {COMPONENTS[s.axis]}"


def read(path):
    """line_load.csv as (times, positions, profiles[time, bin])."""
    data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    times = np.unique(data[:, 0])
    positions = data[data[:, 0] == times[0], 1]
    return times, positions, data[:, 2].reshape(len(times), len(positions))
