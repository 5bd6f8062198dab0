"""Parametric structure geometry: an icebreaker hull, an ice-class propeller, a cone and a wedge as
closed, outward-oriented triangle meshes (docs/geometry.md has the parametrisation with pictures),
and the surfaces of revolution the frames draw primitives with.

Both return ``(vertices, triangles)`` that pass :func:`icepd.case.meshes.check`; ``icepd geometry``
writes them as STL, and a case can name them directly as a structure shape (case-format.md).
"""
from __future__ import annotations

import math

import numpy as np

HULL_KEYS = {"length": None, "beam": None, "draught": None, "depth": None, "stem_angle": 25.0,
             "entrance_angle": 30.0, "flare_angle": 40.0}
PROPELLER_KEYS = {"diameter": None, "hub_diameter": None, "pitch_ratio": None, "blades": 4,
                  "area_ratio": 0.6, "skew": 10.0, "thickness_ratio": 0.04, "hub_length": None}


def _ladder(left: np.ndarray, right: np.ndarray, flip: bool) -> list:
    """Triangles closing the region between two index rows of equal length (a cap)."""
    tris = []
    for j in range(len(left) - 1):
        a, b, c, d = left[j], left[j + 1], right[j + 1], right[j]
        tris += [(a, b, c), (a, c, d)]
    return [(t[0], t[2], t[1]) for t in tris] if flip else tris


def _loft(rings: np.ndarray) -> list:
    """Quads between consecutive closed rings of vertex indices (shape levels × points)."""
    tris = []
    n = rings.shape[1]
    for k in range(len(rings) - 1):
        for j in range(n):
            a, b = rings[k, j], rings[k, (j + 1) % n]
            c, d = rings[k + 1, (j + 1) % n], rings[k + 1, j]
            tris += [(a, b, c), (a, c, d)]
    return tris


def _oriented(vertices: np.ndarray, triangles: list):
    """Flip all triangles if the enclosed volume came out negative (winding is consistent by construction)."""
    t = np.asarray(triangles, dtype=np.int64)
    v0, v1, v2 = vertices[t[:, 0]], vertices[t[:, 1]], vertices[t[:, 2]]
    if np.einsum("ij,ij->i", v0, np.cross(v1, v2)).sum() < 0:
        t = t[:, [0, 2, 1]]
    return vertices, t.astype(np.uint32)


def hull(length, beam, draught, depth=None, stem_angle=25.0, entrance_angle=30.0, flare_angle=40.0,
         levels=14, stations=48):
    """An icebreaker hull in ship axes: x forward with the stem at the waterline at x = 0, y to port,
    z up with the waterline at z = 0 (keel at −draught, deck at depth − draught).

    - The stem is a straight line raked ``stem_angle`` (degrees) from the horizontal.
    - Each waterline has the half-breadth ``B/2 (1 − (1 − s/l_b)^p)`` aft of its stem (s the distance
      aft), whose entrance half-angle is ``entrance_angle`` at the stem: ``l_b = B/tan(entrance)`` and
      p = 2, or l_b = 0.45 L and ``p = tan(entrance) l_b/(B/2)`` where that bow would be longer.
    - The bow sections lean out ``flare_angle`` from the vertical around the forward shoulder
      (weight ``sin²`` rising over the bow, fading over the next ``l_b``), on top of the flare the
      raked stem gives; above the waterline the breadth is capped at B/2.
    - Parallel middle body, then a stern tapering to a flat transom at x = −length of 0.6 B.
    """
    if depth is None:
        depth = 1.6 * draught
    if not 0 < draught < depth:
        raise ValueError("hull needs 0 < draught < depth")
    for name, a in (("stem_angle", stem_angle), ("entrance_angle", entrance_angle)):
        if not 0 < a < 90:
            raise ValueError(f"hull {name} must lie strictly between 0 and 90 degrees")
    if not 0 <= flare_angle < 80:
        raise ValueError("hull flare_angle must lie in [0, 80) degrees")
    if not 0 < beam < length:
        raise ValueError("hull needs 0 < beam < length")
    half = beam / 2
    tan_entrance = math.tan(math.radians(entrance_angle))
    lb = min(beam / tan_entrance, 0.45 * length)
    power = tan_entrance * lb / half  # 2, or less where the bow length is capped at 0.45 L
    if power < 1.0:
        raise ValueError("hull entrance_angle is too fine for this length and beam (the bow would exceed 0.45 L)")
    ls = 0.2 * length
    keel_length = length - draught / math.tan(math.radians(stem_angle))
    if keel_length < lb + ls:
        raise ValueError(f"hull keel ({keel_length:.3g} m from the raked stem to the transom) is shorter than its bow "
                         f"and stern ({lb + ls:.3g} m): raise stem_angle or length, or lower draught")
    tan_stem, tan_flare = math.tan(math.radians(stem_angle)), math.tan(math.radians(flare_angle))
    eps = 1e-3 * beam

    def half_breadth(s, x, z):
        u = np.clip(s / lb, 0.0, 1.0)
        y = half * (1.0 - (1.0 - u) ** power)
        w = np.where(s <= lb, np.sin(0.5 * np.pi * u) ** 2, np.cos(0.5 * np.pi * np.clip((s - lb) / lb, 0, 1)) ** 2)
        y = y + z * tan_flare * w
        y = np.minimum(y, half)
        v = np.clip((-length + ls - x) / ls, 0.0, 1.0)  # stern taper, 0 forward of the stern body
        y = np.minimum(y, half * (1.0 - 0.4 * v ** 2))
        return np.maximum(y, eps)

    below = max(2, round(levels * draught / depth))  # a level exactly at the waterline
    zs = np.concatenate([np.linspace(-draught, 0.0, below), np.linspace(0.0, depth - draught, levels - below + 2)[1:]])
    verts, rings = [], []
    for z in zs:
        x_stem = z / tan_stem
        s_end = x_stem + length
        # stations: dense over the bow, then sparse
        sb = lb * np.linspace(0, 1, stations // 2 + 1) ** 1.3
        sp = np.linspace(lb, s_end, stations // 2 + 1)[1:]
        s = np.concatenate([sb, sp])
        s = s[s <= s_end]
        if s[-1] < s_end:
            s = np.append(s, s_end)
        x = x_stem - s
        y = half_breadth(s, x, z)
        port = [(x[j], y[j], z) for j in range(1, len(s))]
        stbd = [(x[j], -y[j], z) for j in range(len(s) - 1, 0, -1)]
        ring = [(x_stem, 0.0, z)] + port + stbd
        rings.append(ring)
    n = min(len(r) for r in rings)
    if any(len(r) != n for r in rings):  # same station count on every level, so the loft is regular
        raise AssertionError("hull stations differ between levels")
    base = 0
    index = []
    for ring in rings:
        verts += ring
        index.append(np.arange(base, base + n))
        base += n
    index = np.asarray(index)
    tris = _loft(index)
    m = (n - 1) // 2  # points per side (port indices 1..m, starboard m+1..2m mirrored)
    for row, flip in ((index[0], True), (index[-1], False)):
        port = np.concatenate([[row[0]], row[1:m + 1]])
        stbd = np.concatenate([[row[0]], row[2 * m:m:-1]])
        tris += [t for t in _ladder(port, stbd, flip) if len(set(t)) == 3]
    return _oriented(np.asarray(verts, dtype=np.float64), tris)


def propeller(diameter, hub_diameter, pitch_ratio, blades=4, area_ratio=0.6, skew=10.0, thickness_ratio=0.04,
              hub_length=None, radial=16, chordwise=16):
    """An ice-class propeller about the x axis (shaft axis, flow towards −x), centred at the origin.

    - Hub: a cylinder of ``hub_diameter`` and ``hub_length`` (default 0.35 D) with flat ends.
    - Blades (``blades`` of them): sections on cylinders r = 0.9 r_hub … R, chord
      ``c(r) = c0 (0.6 + 1.2 q − 1.1 q²)``, q = (r − r_h)/(R − r_h), with c0 set so that the expanded area
      ``Z ∫ c dr`` is ``area_ratio`` πR²; each section lies on the helix of pitch P = pitch_ratio D,
      its mid-chord skewed by ``skew``·((r − r_h)/(R − r_h))² degrees; lens thickness
      ``t_max(r) = thickness_ratio D (1.2 − r/R)/(1.2 − r_h/R)`` with blunt edges of a tenth of it
      (ice-class blades are thick, and a closed surface needs some edge thickness).
    """
    R, rh = diameter / 2, hub_diameter / 2
    if not 0 < rh < R:
        raise ValueError("propeller needs 0 < hub_diameter < diameter")
    if pitch_ratio <= 0 or not 1 <= blades <= 20 or not 0 < area_ratio < 1.5:
        raise ValueError("propeller needs pitch_ratio > 0, 1 ≤ blades ≤ 20 and 0 < area_ratio < 1.5")
    pitch = pitch_ratio * diameter
    hub_length = 0.35 * diameter if hub_length is None else hub_length
    r = np.linspace(0.9 * rh, R, radial)
    q = np.clip((r - rh) / (R - rh), 0.0, 1.0)
    shape = 0.6 + 1.2 * q - 1.1 * q ** 2  # widest near 0.6 R, blunt tip (ice class)
    c0 = area_ratio * math.pi * R ** 2 / (blades * (R - rh) * (0.6 + 0.6 - 1.1 / 3))  # ∫ c dr over r_h … R exactly
    chord = c0 * shape
    helix = np.arctan2(pitch, 2 * np.pi * r)
    if np.any(chord * np.cos(helix) / r >= 2 * np.pi / blades):
        raise ValueError("propeller blades would overlap at the root: lower area_ratio or use fewer blades")
    tmax = thickness_ratio * diameter * (1.2 - r / R) / (1.2 - rh / R)
    sk = np.radians(skew) * q ** 2
    xi = -np.cos(np.linspace(0, np.pi, chordwise)) / 2  # −1/2 … 1/2, clustered at the edges
    lens = np.sqrt(np.clip(1 - (2 * xi) ** 2, 0, 1)) * 0.9 + 0.1
    verts, tris = [], []

    def add_ring(points):
        start = len(verts)
        verts.extend(points)
        return np.arange(start, start + len(points))

    for b in range(blades):
        phase = 2 * np.pi * b / blades
        rings = []
        for k in range(radial):
            theta = math.atan2(pitch, 2 * np.pi * r[k])  # helix angle from the rotation plane
            along = xi * chord[k]  # along the helix
            normal_off = 0.5 * tmax[k] * lens  # either side of the helix surface
            pts = []
            for side in (1, -1):
                order = range(chordwise) if side == 1 else range(chordwise - 1, -1, -1)
                for j in order:
                    # helix tangent (in the cylinder: angle, axial) and its normal within the cylinder
                    a = along[j] * math.cos(theta) + side * normal_off[j] * math.sin(theta)
                    ax = along[j] * math.sin(theta) - side * normal_off[j] * math.cos(theta)
                    phi = phase + sk[k] + a / r[k]
                    pts.append((ax, r[k] * math.cos(phi), r[k] * math.sin(phi)))
            rings.append(add_ring(pts))
        rings = np.asarray(rings)
        tris += _loft(rings)
        for row, flip in ((rings[0], True), (rings[-1], False)):
            face, back = row[:chordwise], row[chordwise:][::-1]
            tris += _ladder(face, back, flip)
    # hub: closed cylinder about x
    n = 48
    ang = np.linspace(0, 2 * np.pi, n, endpoint=False)
    rings = [add_ring([(x, rh * math.cos(a), rh * math.sin(a)) for a in ang]) for x in (-hub_length / 2, hub_length / 2)]
    tris_hub = _loft(np.asarray(rings))
    c0i, c1i = add_ring([(-hub_length / 2, 0.0, 0.0)])[0], add_ring([(hub_length / 2, 0.0, 0.0)])[0]
    for j in range(n):
        tris_hub += [(c0i, rings[0][(j + 1) % n], rings[0][j]), (c1i, rings[1][j], rings[1][(j + 1) % n])]
    v = np.asarray(verts, dtype=np.float64)
    parts = [_oriented(v, tris)[1], _oriented(v, tris_hub)[1]]
    return v, np.concatenate(parts)


def _frame(axis):
    """A right-handed orthonormal frame (e1, e2, e3) with e3 along `axis`."""
    e3 = np.asarray(axis, dtype=np.float64)
    e3 = e3 / np.linalg.norm(e3)
    helper = np.array([1.0, 0.0, 0.0]) if abs(e3[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    e1 = np.cross(helper, e3)
    e1 /= np.linalg.norm(e1)
    return e1, np.cross(e3, e1), e3


def revolved(base, axis, profile, segments=96):
    """The closed surface that the meridian `profile` [(r, z), ...] (z along `axis` from `base`, in
    order of rising z) sweeps about the axis; an end with r > 0 is closed by a flat cap, one with
    r = 0 is a pole."""
    e1, e2, e3 = _frame(axis)
    base = np.asarray(base, dtype=np.float64)
    ang = np.linspace(0, 2 * np.pi, segments, endpoint=False)
    verts, rings = [], []
    for r, z in profile:
        if r == 0:
            rings.append(np.full(segments, len(verts)))
            verts.append(base + z * e3)
            continue
        rings.append(np.arange(len(verts), len(verts) + segments))
        verts.extend(base + z * e3 + r * (np.cos(a) * e1 + np.sin(a) * e2) for a in ang)
    tris = []
    for k in range(len(rings) - 1):
        for j in range(segments):
            a, b = rings[k][j], rings[k][(j + 1) % segments]
            c, d = rings[k + 1][(j + 1) % segments], rings[k + 1][j]
            tris += [t for t in ((a, b, c), (a, c, d)) if len(set(t)) == 3]
    for (r, z), ring, up in ((profile[0], rings[0], False), (profile[-1], rings[-1], True)):
        if r > 0:
            centre = len(verts)
            verts.append(base + z * e3)
            tris += [(centre, ring[j], ring[(j + 1) % segments]) if up else (centre, ring[(j + 1) % segments], ring[j])
                     for j in range(segments)]
    return _oriented(np.asarray(verts), tris)


def check_angle(angle, what="cone"):
    """A slope angle in degrees, 1 <= angle < 90; ValueError (with a hint where it looks like radians)."""
    if not 1.0 <= angle < 90.0:
        raise ValueError(f"is the slope against the base in degrees, 1 <= angle < 90, got {angle:g}"
                         + (f" (radians? a 45° {what} is angle = 45)" if 0 < angle < 1 else ""))
    return angle


def cone_height(radius, angle):
    """The height of a full cone of base `radius` and side slope `angle` (degrees)."""
    return radius * math.tan(math.radians(angle))


def cone(base, axis, radius, angle, height=None, segments=128):
    """A cone (or, cut off at `height` below its apex, a frustum with a flat top) standing on its base
    circle of `radius` about `base`, its apex along `axis`; `angle` (degrees) is the slope of its side
    against the base plane, so that the side rises `tan(angle)` per unit of radius (a 45° ice-breaking
    cone: angle = 45). An upward-breaking cone points its axis up, a downward-breaking one down."""
    full = cone_height(radius, check_angle(angle))
    if height is not None and not height < full:
        raise ValueError(f"height {height:g} is at or above the apex ({full:g} m up): leave it out for a full cone")
    h = full if height is None else height
    top = radius * (1 - h / full)
    prof = [(radius, 0.0), (top if top > 1e-9 * radius else 0.0, h)]
    return revolved(base, axis, prof, segments)


def wedge(base, up, facing, width, angle, height):
    """A sloping structure: a prism whose side facing `facing` rises at `angle` degrees from its toe
    line (centred on `base`, `width` long across `facing`) to `height` above the base along `up`,
    with a vertical back face `height/tan(angle)` behind the toe."""
    check_angle(angle, "wedge")
    u = np.asarray(up, dtype=np.float64)
    u /= np.linalg.norm(u)
    f = np.asarray(facing, dtype=np.float64)
    f = f - (f @ u) * u
    if not np.linalg.norm(f) > 1e-9 * np.linalg.norm(facing):
        raise ValueError("facing must not be parallel to up")
    f /= np.linalg.norm(f)
    e = np.cross(u, f)
    back = height / math.tan(math.radians(angle))
    b = np.asarray(base, dtype=np.float64)
    tri2d = [b, b - back * f, b - back * f + height * u]  # toe, heel, top of the back face
    w = 0.5 * width * e
    verts = np.array([p - w for p in tri2d] + [p + w for p in tri2d])
    tris = [(0, 2, 1), (3, 4, 5), (0, 1, 4), (0, 4, 3), (1, 2, 5), (1, 5, 4), (2, 0, 3), (2, 3, 5)]
    return _oriented(verts, tris)


def picture(vertices, triangles, path, title=""):
    """Four views of a mesh (perspective, side, front, top) as a PNG."""
    import matplotlib.pyplot as plt
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    from ..outputs.plots import _save

    lo, hi = vertices.min(axis=0), vertices.max(axis=0)
    c, r = (lo + hi) / 2, (hi - lo).max() / 2
    fig = plt.figure(figsize=(13, 4.2))
    views = ((25, -60, "perspective"), (0, -90, "side (x–z)"), (0, 0, "front (y–z)"), (90, -90, "top (x–y)"))
    for k, (el, az, name) in enumerate(views):
        ax = fig.add_subplot(1, 4, k + 1, projection="3d")
        ax.add_collection3d(Poly3DCollection(vertices[triangles], facecolor="lightsteelblue", edgecolor="0.2",
                                             linewidth=0.08))
        ax.set_xlim(c[0] - r, c[0] + r)
        ax.set_ylim(c[1] - r, c[1] + r)
        ax.set_zlim(c[2] - r, c[2] + r)
        ax.view_init(el, az)
        ax.set_title(name, fontsize=9)
        ax.set_xlabel("x")
        ax.set_ylabel("y")
        ax.set_zlabel("z")
        ax.tick_params(labelsize=6)
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    _save(fig, path)


GENERATORS = {"hull": (hull, HULL_KEYS), "propeller": (propeller, PROPELLER_KEYS)}
