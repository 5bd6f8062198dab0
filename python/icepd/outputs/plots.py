"""PNG pictures of a run: history curves and the final damage field from above and from the side."""
from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from ..run.atomic import atomic_path  # noqa: E402


def _save(fig, path, dpi=110):
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=dpi, format="png")
    plt.close(fig)


def history_plot(hist: dict, path, title=""):
    t = hist["time"] * 1e3
    groups = [("Energy (J)", ["kinetic_energy", "strain_energy"]),
              ("Damage", ["broken_bond_fraction", "damage_mean"])]
    structures = sorted({c.rsplit(".", 1)[0] for c in hist if c.endswith(".mx")})
    reactions = sorted({c.rsplit(".", 1)[0] for c in hist if c.endswith(".fx")} - set(structures))
    if reactions:
        groups.append(("Reaction force (N)", [f"{r}.{a}" for r in reactions for a in ("fx", "fy", "fz")]))
    if structures:
        groups.append(("Structure force (N)", [f"{r}.{a}" for r in structures for a in ("fx", "fy", "fz")]))
    between = sorted({c.rsplit(".", 1)[0] for c in hist if c.endswith(".contact_fx")})
    if between:
        groups.append(("Force from other bodies (N)", [f"{b}.contact_{a}" for b in between for a in ("fx", "fy", "fz")]))
    strip = sorted(c for c in hist if c.endswith(".stripping_rate"))
    if strip:
        groups.append(("Stripping rate", strip))
    disp = sorted(c for c in hist if c.endswith(".max_displacement"))
    if disp:
        groups.append(("Largest |u| (m)", disp))
    fig, axes = plt.subplots(len(groups), 1, figsize=(7, 2.6 * len(groups)), sharex=True, squeeze=False)
    for ax, (label, cols) in zip(axes[:, 0], groups):
        for c in cols:
            if c in hist and (not label.endswith("(N)") or np.any(hist[c] != 0)):
                ax.plot(t, hist[c], label=c)
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
        if ax.lines:
            ax.legend(fontsize=7, loc="best")
        else:
            ax.text(0.5, 0.5, "zero throughout", transform=ax.transAxes, ha="center", va="center", color="0.5")
    axes[-1, 0].set_xlabel("time (ms)")
    if title:
        axes[0, 0].set_title(title)
    fig.tight_layout()
    _save(fig, path)


def _draw_structures(ax, surfaces, a, b, lo, hi):
    """Each structure's surface [(name, vertices, triangles, bounded)] projected onto the view's (a, b) plane,
    translucent, behind the particles; only the triangles that reach into the view box."""
    from matplotlib.collections import PolyCollection

    for name, verts, tris, _ in surfaces or ():
        tri = verts[tris]  # (m, 3, 3)
        near = np.all(tri.max(axis=1) >= lo, axis=1) & np.all(tri.min(axis=1) <= hi, axis=1)
        if not near.any():
            continue
        polys = tri[near][:, :, [a, b]]
        ax.add_collection(PolyCollection(polys, facecolors="tab:blue", edgecolors="none", alpha=0.3, zorder=0))
        c = np.clip(polys.reshape(-1, 2).mean(axis=0), [lo[a], lo[b]], [hi[a], hi[b]])
        ax.annotate(name, c, fontsize=7, color="tab:blue", ha="center", zorder=3)


def damage_views(pos, damage, path_top, path_side, title="", reference=None, surfaces=None):
    """Damage seen from above (x–y, topmost particles drawn last) and from the side (x–z), with the
    structures' surfaces behind. The view is the reference configuration's box with a margin, so that
    a few far-flung fragments do not shrink the picture; particles beyond it are drawn on its edge as
    grey crosses and counted in the title. A view much flatter than wide (a thin plate from the side)
    is stretched across its thickness, and says by how much."""
    from matplotlib.ticker import MaxNLocator

    ref = pos if reference is None else reference
    lo, hi = ref.min(axis=0), ref.max(axis=0)
    pad = 0.15 * (hi - lo) + 1e-9
    lo, hi = lo - pad, hi + pad
    # the view takes in the bounded structures (not planes) within half the bodies' extent of them
    reach_lo, reach_hi = lo - 0.5 * (hi - lo), hi + 0.5 * (hi - lo)
    for _, verts, _, bounded in surfaces or ():
        if bounded:
            lo = np.minimum(lo, np.clip(verts.min(axis=0), reach_lo, lo))
            hi = np.maximum(hi, np.clip(verts.max(axis=0), hi, reach_hi))
    inside = np.all((pos >= lo) & (pos <= hi), axis=1)
    outside = int((~inside).sum())
    for path, (a, b, depth), view in ((path_top, (0, 1, 2), "top"), (path_side, (0, 2, 1), "side")):
        sel = np.flatnonzero(inside)
        order = sel[np.argsort(pos[sel, depth] if view == "top" else -pos[sel, depth], kind="stable")]
        p, d = pos[order], damage[order]
        span = np.array([hi[a] - lo[a], hi[b] - lo[b]])
        w = 8.0
        ratio = span[1] / span[0]
        stretch = 0.2 / ratio if ratio < 0.1 else 1.0  # a thin view shown a fifth as high as wide
        h = float(np.clip(w * ratio * stretch, 1.5, 8.0))
        fig, ax = plt.subplots(figsize=(w, h + 1.1))
        n = len(p)
        # squares about one particle spacing wide (the reference box's volume per particle), in points
        # of an axes about 0.75 of the figure wide; taller by the stretch
        spacing = float(np.prod(np.maximum(ref.max(axis=0) - ref.min(axis=0), 1e-12)) / max(len(ref), 1)) ** (1 / 3)
        side = 1.1 * spacing * 0.75 * w * 72 / span[0] * stretch
        size = float(np.clip(side * side, 0.3, 400.0))
        _draw_structures(ax, surfaces, a, b, lo, hi)
        sc = ax.scatter(p[:, a], p[:, b], c=d, s=size, cmap="inferno", vmin=0.0,
                        vmax=max(0.4, float(d.max()) if n else 1.0), marker="s", linewidths=0, zorder=1)
        if outside:
            edge = np.clip(pos[~inside], lo, hi)
            ax.scatter(edge[:, a], edge[:, b], s=8, marker="x", color="0.5", linewidths=0.6, zorder=2)
        ax.set_xlim(lo[a], hi[a])
        ax.set_ylim(lo[b], hi[b])
        ax.set_aspect(stretch)
        ax.xaxis.set_major_locator(MaxNLocator(7))
        ax.yaxis.set_major_locator(MaxNLocator(max(2, int(h * 1.5))))
        ax.set_xlabel("xyz"[a] + " (m)")
        ax.set_ylabel("xyz"[b] + " (m)")
        what = f"damage, {'from above' if view == 'top' else 'from the side'}"
        if stretch > 1:
            what += f", {'z' if view == 'side' else 'y'} stretched {stretch:.3g}x"
        if outside:
            what += f" ({outside} particle{'s' if outside > 1 else ''} beyond the frame, drawn on its edge as x)"
        ax.set_title(f"{title}\n{what}" if title else what, fontsize=10)
        fig.colorbar(sc, ax=ax, label="damage", shrink=0.8)
        fig.tight_layout()
        _save(fig, path)


def force_displacement(hist, case, path, title=""):
    """Force against displacement along the motion of every structure and named boundary that moves
    (and moment against angle for a structure that rotates). Returns whether anything moved."""
    from .history import moving_boundary

    def along(prefix, d):  # the history's vector PREFIX{x,y,z} along the unit vector d
        return sum(hist[f"{prefix}{c}"] * d[k] for k, c in enumerate("xyz"))

    curves = []  # (label, x, y, x label, y label)
    for n, s in case.structures.items():
        v = np.asarray(s.velocity, dtype=float)
        if np.any(v) and f"{n}.ux" in hist:
            d = v / np.linalg.norm(v)
            u, f = along(f"{n}.u", d), -along(f"{n}.f", d)
            curves.append((f"structure {n}", u, f, "displacement along its velocity (m)",
                           "force resisting its motion (N)"))
        w = np.asarray(s.angular_velocity, dtype=float)
        if np.any(w) and f"{n}.angle_x" in hist:
            d = w / np.linalg.norm(w)
            ang, m = along(f"{n}.angle_", d), -along(f"{n}.m", d)
            curves.append((f"structure {n} (rotation)", ang, m, "angle about its axis (rad)",
                           "moment resisting its rotation (N m)"))
    for b in case.boundaries:
        if b.name and moving_boundary(b) and f"{b.name}.ux" in hist:
            v = np.asarray([x if m else 0.0 for m, x in zip(b.mask, b.velocity)], dtype=float)
            d = v / np.linalg.norm(v)
            u, f = along(f"{b.name}.u", d), along(f"{b.name}.f", d)
            curves.append((f"boundary {b.name}", u, f, "prescribed displacement along its velocity (m)",
                           "reaction on the body along it (N)"))
    if not curves:
        return False
    fig, axes = plt.subplots(len(curves), 1, figsize=(7, 3.2 * len(curves)), squeeze=False)
    for ax, (label, x, y, xl, yl) in zip(axes[:, 0], curves):
        ax.plot(x, y, lw=1)
        if len(y):
            k = int(np.argmax(np.abs(y)))
            ax.plot([x[k]], [y[k]], "o", ms=4, color="tab:red", label=f"peak {y[k]:.4g} at {x[k]:.4g}")
            ax.legend(fontsize=7, loc="best")
        ax.set_xlabel(xl)
        ax.set_ylabel(yl)
        ax.set_title(label, fontsize=9)
        ax.grid(alpha=0.3)
    if title:
        fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    _save(fig, path)
    return True


def top_view(pos, values, path, title, label, reference, select=None, cmap="inferno", vmax=None):
    """One field seen from above (x–y), topmost particles drawn last, in the reference box's view."""
    lo, hi = reference.min(axis=0), reference.max(axis=0)
    pad = 0.05 * (hi - lo) + 1e-9
    lo, hi = lo - pad, hi + pad
    keep = np.all((pos >= lo) & (pos <= hi), axis=1)
    if select is not None:
        keep &= select
    idx = np.flatnonzero(keep)
    idx = idx[np.argsort(pos[idx, 2], kind="stable")]
    span = hi[:2] - lo[:2]
    w = 7.0
    fig, ax = plt.subplots(figsize=(w, float(np.clip(w * span[1] / span[0], 1.5, 8.0)) + 0.9))
    size = max(0.3, min(30.0, 2.0e4 / max(len(idx), 1) ** 0.8 * 4))
    sc = ax.scatter(pos[idx, 0], pos[idx, 1], c=values[idx], s=size, cmap=cmap, vmin=0.0,
                    vmax=vmax if vmax is not None else max(0.4, float(values[idx].max()) if len(idx) else 1.0),
                    marker="s", linewidths=0)
    ax.set_xlim(lo[0], hi[0])
    ax.set_ylim(lo[1], hi[1])
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_title(title, fontsize=10)
    fig.colorbar(sc, ax=ax, label=label, shrink=0.8)
    fig.tight_layout()
    _save(fig, path)


def interface_views(folder, model, tag=""):
    """Top views of the adhered body of each interface: its damage, and the share of its interface
    bonds broken (1 = detached)."""
    sim = model.sim
    pos, x0, body = sim.positions(), sim.reference_positions(), sim.body_ids()
    index = {b.name: b.index for b in model.bodies}
    dmg = sim.damage()
    for k, itf in enumerate(model.case.interfaces):
        mine = body == index[itf.bodies[0]]
        when = f" at t = {sim.time * 1e3:.3g} ms" if tag else ""
        top_view(pos, dmg, folder / f"{itf.bodies[0]}_damage{tag}.png",
                 f"{itf.bodies[0]} damage, from above{when}", "damage", x0[mine], select=mine)
        det = sim.detachment(k)
        on = mine & sim.interface_particles(k)
        rate = sim.observe()["interfaces"][k]
        top_view(x0, det, folder / f"{itf.name}_detachment{tag}.png",
                 f"{itf.name}: detachment{when}, stripping rate {100 * rate:.1f}%\n(at reference positions)",
                 "share of interface bonds broken", x0[mine], select=on, cmap="viridis", vmax=1.0)


def snapshot(folder, model, when):
    """Top views at the current time, asked for as `when` (s) in `output.pictures_at`: damage, and
    detachment per interface; files are named after `when` (the nearest step's time is in the title)."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    sim = model.sim
    tag = f"_t{when * 1e3:08.4f}ms"
    if model.case.interfaces:
        interface_views(folder, model, tag)
    else:
        top_view(sim.positions(), sim.damage(), folder / f"damage_top{tag}.png",
                 f"{model.case.title}\ndamage, from above at t = {sim.time * 1e3:.4g} ms", "damage",
                 sim.reference_positions())


def line_load_plot(times, positions, profiles, path, title, label, frames=()):
    """Profiles of a line load (line_load.csv) when the total first reaches 25, 50, 75 and 100% of
    its peak, and the last one; `frames` are (lo, hi) spans of the body's fixed boundaries, shaded."""
    width = positions[1] - positions[0] if len(positions) > 1 else 1.0
    total = profiles.sum(axis=1) * width
    fig, ax = plt.subplots(figsize=(7.5, 4.2))
    for lo, hi in frames:
        ax.axvspan(lo, hi, color="0.85", lw=0)
    peak = int(np.argmax(np.abs(total))) if len(total) else 0
    rows = []
    if len(total) and total[peak] != 0:
        for share in (0.25, 0.5, 0.75):
            reached = np.flatnonzero(np.abs(total[: peak + 1]) >= share * abs(total[peak]))
            rows.append(int(reached[0]))
        rows.append(peak)
    rows.append(len(total) - 1)
    for r in sorted(set(rows)):
        ax.plot(positions, profiles[r] / 1e3, marker=".", ms=3,
                label=f"t = {times[r] * 1e3:.3g} ms, total {total[r] / 1e3:.3g} kN" + (" (peak)" if r == peak else ""))
    ax.set_xlabel("position (m)")
    ax.set_ylabel("force per unit length (kN/m)")
    ax.set_title(f"{title}\n{label}" + ("; fixed parts shaded" if frames else ""), fontsize=10)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    fig.tight_layout()
    _save(fig, path)


def write_all(folder, hist, sim, title="", model=None):
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    history_plot(hist, folder / "history.png", title)
    surfaces = model.surfaces.drawn(sim) if model is not None and model.surfaces else None
    damage_views(sim.positions(), sim.damage(), folder / "damage_top.png", folder / "damage_side.png", title,
                 reference=sim.reference_positions(), surfaces=surfaces)
    if model is not None:
        force_displacement(hist, model.case, folder / "force_displacement.png", title)
    if model is not None and model.case.interfaces:
        interface_views(folder, model)
