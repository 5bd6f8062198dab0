"""Offline look at the water's drag on broken ice (docs/theory.md §13c): in the frames of a level-ice
run, the loose particles under water (damage > 0.95) and, of their six faces, the share whose
reference face neighbour is still in the cube beside the face, and the share with any particle
there. Drag acts today on every face whose face bond is broken (§13b); the second share is what a
drag counting only faces with no particle beside them would leave out.

    python3 benchmarks/drag_shielding.py runs/validation/icebreaker_water_resolution_3

Needs scipy (cKDTree)."""
from __future__ import annotations

import sys
import tomllib
from pathlib import Path

import numpy as np
from scipy.spatial import cKDTree

from icepd.outputs.frames import read_frames

FACES = np.array([[-1, 0, 0], [1, 0, 0], [0, -1, 0], [0, 1, 0], [0, 0, -1], [0, 0, 1]], float)


def main():
    folder = Path(sys.argv[1])
    with open(folder / "case.toml", "rb") as f:
        a = tomllib.load(f)["bodies"]["sheet"]["spacing"]
    for fr in read_frames(folder)[5::3]:
        y = np.asarray(fr.points)
        u, d = np.asarray(fr.fields["displacement"]), np.asarray(fr.fields["damage"])
        x0 = y - u
        idx = np.flatnonzero((d > 0.95) & (y[:, 2] < 0.5 * a))
        ref, now = cKDTree(x0), cKDTree(y)
        by_ref = by_any = 0
        for n in FACES:
            dist, j = ref.query(x0[idx] + a * n, distance_upper_bound=0.01 * a)
            has = np.isfinite(dist)
            j = np.where(has, j, 0)
            by_ref += int((has & (np.max(np.abs(y[j] - (y[idx] + a * n)), axis=1) < 0.5 * a)).sum())
            near = now.query_ball_point(y[idx] + a * n, 0.5 * a, p=np.inf)
            by_any += sum(any(k != i for k in lst) for lst, i in zip(near, idx))
        faces = 6 * len(idx)
        print(f"t = {fr.time:5.1f} s: {len(idx)} loose particles under water; faces with their reference neighbour "
              f"beside them {by_ref / faces:.2f}, with any particle beside them {by_any / faces:.2f}")


if __name__ == "__main__":
    main()
