"""Each structure's surface as triangles, at its reference placement and at its current pose: what the
frames (VTP pieces, docs/case-format.md "Run folder") and the plots draw. Primitives are tessellated
here; meshes, hulls, propellers, cones and wedges are drawn with the triangles the contact uses."""
from __future__ import annotations

import numpy as np

from ..case import geometry


def reference(shape, centre, extent):
    """(vertices, triangles) of a structure's shape at its reference placement. A plane is drawn as a
    square of half-side `extent` about the point of the plane nearest `centre` (the bodies' centre)."""
    p = np.asarray(shape.params, dtype=np.float64)
    if shape.kind == "plane":
        point, n = p[:3], p[3:6] / np.linalg.norm(p[3:6])
        e1, e2, _ = geometry._frame(n)
        c = np.asarray(centre) - ((np.asarray(centre) - point) @ n) * n
        verts = np.array([c + extent * (a * e1 + b * e2) for a, b in ((-1, -1), (1, -1), (1, 1), (-1, 1))])
        return verts, np.array([[0, 1, 2], [0, 2, 3]], dtype=np.uint32)
    if shape.kind == "box":
        lo, hi = p[:3], p[3:6]
        corners = np.array([[(lo, hi)[(k >> a) & 1][a] for a in range(3)] for k in range(8)])
        quads = [(0, 2, 3, 1), (4, 5, 7, 6), (0, 1, 5, 4), (2, 6, 7, 3), (0, 4, 6, 2), (1, 3, 7, 5)]
        tris = [t for a, b, c, d in quads for t in ((a, b, c), (a, c, d))]
        return geometry._oriented(corners, tris)
    if shape.kind == "cylinder":
        return geometry.revolved(p[:3], p[3:6], [(p[6], 0.0), (p[6], p[7])], segments=64)
    if shape.kind == "sphere":
        r = p[3]
        phi = np.linspace(0, np.pi, 25)
        prof = [(0.0 if k in (0, 24) else r * np.sin(f), r * (1 - np.cos(f))) for k, f in enumerate(phi)]
        return geometry.revolved(p[:3] - [0, 0, r], [0, 0, 1], prof, segments=48)
    verts, tris = shape.points
    return np.asarray(verts, dtype=np.float64), np.asarray(tris, dtype=np.uint32)


def posed(verts, pivot0, pose):
    """The reference vertices moved to a pose of `Simulation.structure_poses()`: `R (X − pivot0) + pivot`."""
    rot, pivot = np.asarray(pose[0]), np.asarray(pose[1])
    return (verts - pivot0) @ rot.T + pivot


class Surfaces:
    """Every structure of a case: its reference surface and reference pivot, drawn at the engine's poses."""

    def __init__(self, case, x0):
        lo, hi = (x0.min(axis=0), x0.max(axis=0)) if len(x0) else (np.zeros(3), np.ones(3))
        centre, extent = (lo + hi) / 2, 0.75 * float(np.linalg.norm(hi - lo)) + 1e-9
        self.names = list(case.structures)
        self.ref = [reference(s.shape, centre, extent) for s in case.structures.values()]
        self.pivot0 = [np.asarray(s.pivot, dtype=np.float64) for s in case.structures.values()]
        self.bounded = [s.shape.kind != "plane" for s in case.structures.values()]

    def now(self, sim):
        """[(name, vertices, triangles, pose)] at the engine's current time."""
        return [(n, posed(v, p0, pose), t, pose)
                for n, (v, t), p0, pose in zip(self.names, self.ref, self.pivot0, sim.structure_poses())]

    def drawn(self, sim):
        """[(name, vertices, triangles, bounded)] now, as plots.damage_views draws them."""
        return [(n, v, t, b) for (n, v, t, _), b in zip(self.now(sim), self.bounded)]
