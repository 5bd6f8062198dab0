"""Contact time of one case, for comparing builds side by side on the same machine: the impact of
`icepd bench` (the Poisson's-ratio study's ice cylinder at 90 m/s, the first 0.1 ms) or the first steps of a bundled
example, on one thread; prints the step time and the seconds spent in contact.

    python benchmarks/contact_cases.py impact
    python benchmarks/contact_cases.py three_point_bending --steps 300
"""
from __future__ import annotations

import argparse
import copy
import time
from pathlib import Path

from icepd.case import from_dict, load
from icepd.model import build


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("case", help="'impact', or the name of a case in examples/")
    ap.add_argument("--steps", type=int, default=300, help="steps of an example (the impact runs its 0.1 ms)")
    ap.add_argument("--threads", type=int, default=1)
    a = ap.parse_args()
    if a.case == "impact":
        from icepd.validation.structures import ICE_CYLINDER
        raw = copy.deepcopy(ICE_CYLINDER)
        raw["time"]["end"] = 1.0e-4
        raw["bodies"]["ice"]["velocity"] = [0.0, 0.0, -90.0]
        m = build(from_dict(raw), a.threads)
        steps = m.steps
    else:
        m = build(load(Path(__file__).resolve().parent.parent / "examples" / f"{a.case}.toml"), a.threads)
        m.sim.advance(2)  # the first steps build the lists
        steps = a.steps
    sim = m.sim
    c0, t0 = sim.contact_seconds, time.perf_counter()
    sim.advance(steps)
    wall, contact = time.perf_counter() - t0, sim.contact_seconds - c0
    print(f"{a.case} ({len(sim.positions())} particles, {steps} steps, {a.threads} thread(s)): "
          f"step time {wall:.2f} s, contact {contact:.2f} s ({100 * contact / wall:.0f}%)")


if __name__ == "__main__":
    main()
