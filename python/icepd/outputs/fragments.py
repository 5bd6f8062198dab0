"""Fragment analysis: the connected pieces of intact bonds in each body (docs/theory.md §13), their
size distribution as `fragments.csv` and `plots/fragments.png`, and summary statistics."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from ..run.atomic import write_text

COLUMNS = "body,fragment,particles,volume,mass,equivalent_diameter,x,y,z"


def pieces(model) -> dict:
    """Per body: arrays of each fragment's particle count, volume (m³), mass (kg), equivalent-sphere
    diameter (m) and centroid (current positions), largest first."""
    sim = model.sim
    labels = sim.fragment_labels()
    body, vol, pos = sim.body_ids(), sim.volumes(), sim.positions()
    out = {}
    for info in model.bodies:
        sel = np.flatnonzero(body == info.index)
        if len(sel) == 0:
            continue
        lab = labels[sel]
        _, inv = np.unique(lab, return_inverse=True)
        count = np.bincount(inv)
        v = np.bincount(inv, weights=vol[sel])
        centre = np.stack([np.bincount(inv, weights=vol[sel] * pos[sel, k]) / v for k in range(3)], axis=1)
        order = np.lexsort((np.arange(len(v)), -v))
        out[info.name] = {
            "particles": count[order], "volume": v[order], "mass": v[order] * info.density,
            "diameter": (6.0 * v[order] / np.pi) ** (1.0 / 3.0), "centre": centre[order],
        }
    return out


def statistics(p: dict) -> dict:
    """Summary numbers per body: pieces, pieces of two particles or more, the largest piece's mass
    share, and the mass-weighted median equivalent diameter of the pieces other than the largest."""
    stats = {}
    for name, f in p.items():
        m = f["mass"]
        rest_m, rest_d = m[1:], f["diameter"][1:]
        if len(rest_m):
            order = np.argsort(rest_d)
            cum = np.cumsum(rest_m[order]) / rest_m.sum()
            median = float(rest_d[order][np.searchsorted(cum, 0.5)])
        else:
            median = None
        stats[name] = {
            "pieces": int(len(m)),
            "pieces_2_or_more_particles": int((f["particles"] >= 2).sum()),
            "single_particles": int((f["particles"] == 1).sum()),
            "largest_mass_share": float(m[0] / m.sum()),
            "broken_off_mass_share": float(1.0 - m[0] / m.sum()),
            "median_diameter_broken_off": median,
        }
    return stats


def write(out: Path, model, title: str = "") -> dict:
    """Write fragments.csv and plots/fragments.png; return the statistics."""
    p = pieces(model)
    rows = [COLUMNS]
    for name, f in p.items():
        for k in range(len(f["mass"])):
            c = f["centre"][k]
            rows.append(f"{name},{k},{f['particles'][k]},{f['volume'][k]:.9g},{f['mass'][k]:.9g},"
                        f"{f['diameter'][k]:.9g},{c[0]:.9g},{c[1]:.9g},{c[2]:.9g}")
    write_text(out / "fragments.csv", "\n".join(rows) + "\n")
    plot(p, out / "plots" / "fragments.png", title)
    return statistics(p)


def plot(p: dict, path: Path, title: str = ""):
    """Cumulative mass share of the broken-off pieces against their equivalent diameter, and the
    number of pieces per size class, per body that broke."""
    import matplotlib.pyplot as plt

    from .plots import _save

    fig, (a, b) = plt.subplots(1, 2, figsize=(10, 4))
    drawn = False
    for name, f in p.items():
        d, m = f["diameter"][1:], f["mass"][1:]
        if len(d) == 0:
            continue
        drawn = True
        o = np.argsort(d)
        a.step(d[o], np.cumsum(m[o]) / f["mass"].sum(), where="post", label=f"{name} ({len(d)} pieces)")
        bins = np.geomspace(d.min() * 0.999, d.max() * 1.001, 20) if d.max() > d.min() else 5
        b.hist(d, bins=bins, histtype="step", label=name)
    if drawn:
        from matplotlib.ticker import FuncFormatter, LogLocator, NullFormatter

        for ax, axis in ((a, a.xaxis), (b, b.xaxis), (b, b.yaxis)):
            (ax.set_xscale if axis is ax.xaxis else ax.set_yscale)("log")
            # labels at 1, 2 and 5 per decade only, none on the minor ticks: no overlap on short ranges
            axis.set_major_locator(LogLocator(base=10, subs=(1.0, 2.0, 5.0), numticks=8))
            axis.set_major_formatter(FuncFormatter(lambda v, _: f"{v:g}"))
            axis.set_minor_formatter(NullFormatter())
        a.legend(fontsize=8)
    else:
        a.text(0.5, 0.5, "no piece broke off", ha="center", transform=a.transAxes)
    a.set_xlabel("equivalent diameter (m)")
    a.set_ylabel("cumulative mass share of the body")
    a.set_title("broken-off pieces (largest piece excluded)", fontsize=9)
    b.set_xlabel("equivalent diameter (m)")
    b.set_ylabel("pieces")
    b.set_title("pieces per size class", fontsize=9)
    fig.suptitle(title or "fragments", fontsize=10)
    fig.tight_layout()
    _save(fig, path)
