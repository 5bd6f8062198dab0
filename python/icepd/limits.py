"""Start limits with physical meaning (case-format.md "Limits"): what an explicit peridynamic run
with penalty contact can answer. Checked by `icepd check` and by every build, after the time step
is known; each refusal names the key and the reason."""
from __future__ import annotations

import math

import numpy as np

from .errors import CaseError

# A body, boundary or structure at half the slowest body's bar wave speed sqrt(E/ρ) is already a
# hypervelocity impact (1.4 km/s in ice of E = 7 GPa, 1.6 at 9.5 GPa): shocks, which linear bonds
# and penalty contact do not model. Faster prescribed motion is refused.
SPEED_SHARE = 0.5
# A structure may move at most this share of the finest body's contact radius (half its spacing)
# in one step; further, it could pass through a particle between two contact evaluations.
STEP_SHARE = 1.0


# A history row is kept in memory as Python floats until the run ends (for the plots and the summary):
# 40 B per value measured (tracemalloc, rows of 12 floats), plus the 8 B array copy of `arrays()`.
ROW_VALUE_BYTES = 48


def peak_factor(fn) -> float:
    """The largest |f(t)| of a time function (case.TimeFunction): 1 but for tables."""
    return max(abs(x) for x in fn.b) if fn.kind == "table" else 1.0


def structure_speed(s):
    """A bound on the speed of a structure's points near the particles (also for the runaway limit,
    model.build)."""
    reach = 0.0
    if s.shape.kind == "mesh":
        verts = s.shape.points[0]
        reach = float(np.linalg.norm(verts - np.asarray(s.pivot), axis=1).max())
    elif s.shape.kind in ("sphere", "cylinder", "box"):
        p = s.shape.params
        reach = {"sphere": lambda: p[3], "cylinder": lambda: math.hypot(p[6], p[7]),
                 "box": lambda: math.dist(p[:3], p[3:6])}[s.shape.kind]() + math.dist(s.pivot, p[:3])
    return peak_factor(s.time) * (math.hypot(*s.velocity) + math.hypot(*s.angular_velocity) * reach)


def check(case, infos, dt, steps):
    """Refuse prescribed speeds beyond SPEED_SHARE of the slowest wave speed, structures that move
    more than STEP_SHARE contact radii per step, and more history rows than memory holds."""
    _history_memory(case, dt, steps)
    live = [i for i in infos if i.particles]
    if not live:
        return
    slow = min(live, key=lambda i: i.wave_speed)
    limit = SPEED_SHARE * slow.wave_speed
    why = (f"half the wave speed sqrt(E/rho) = {slow.wave_speed:.4g} m/s of body {slow.name!r}: "
           "faster motion is a shock, which this model does not describe")

    def refuse(key, speed):
        if not speed < limit and not case.relaxation:  # NaN too; a relaxation's time is pseudo-time
            raise CaseError(case.path.name, key, f"moves at {speed:.3g} m/s, at or above {limit:.4g} m/s, {why}")

    for name, b in case.bodies.items():
        refuse(f"bodies.{name}.velocity", math.hypot(*b.velocity))
    for bc in case.boundaries:
        refuse(f"{bc.key}.velocity", math.hypot(*bc.velocity) * peak_factor(bc.time))
    radius = 0.5 * min(i.spacing for i in live)
    for name, s in case.structures.items():
        v = structure_speed(s)
        key = f"{s.key}.angular_velocity" if any(s.angular_velocity) and not any(s.velocity) else f"{s.key}.velocity"
        refuse(key, v)
        if v * dt > STEP_SHARE * radius:
            raise CaseError(case.path.name, key,
                            f"moves up to {v * dt:.3g} m in one step of {dt:.3g} s, more than the contact radius "
                            f"{radius:.3g} m of the finest body: it could pass through particles between two "
                            "contact evaluations; " + ("give more solver.load_steps" if case.relaxation else
                                                       "lower its speed or give a smaller time.dt"))


def _history_memory(case, dt, steps):
    """Refuse an output.history_every that keeps more rows than half the memory available."""
    from .history import columns
    from .model import available_memory

    if case.history_every is None:
        return
    rows, cols = steps // max(1, round(case.history_every / dt)) + 2, len(columns(case))
    need, avail = rows * cols * ROW_VALUE_BYTES, available_memory()
    if avail is not None and need > avail / 2:
        raise CaseError(case.path.name, "output.history_every",
                        f"{case.history_every:g} s gives {rows:.3g} history rows of {cols} columns, "
                        f"~{need / 2**30:.1f} GiB held until the run ends, more than half the {avail / 2**30:.1f} GiB "
                        "available; write rows less often")
