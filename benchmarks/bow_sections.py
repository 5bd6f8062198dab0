"""How the bow breaks the sheet: for run folders of the level-ice validations (docs/theory.md §13c),
the frame nearest a time drawn from above (vertical displacement) and as a section across the
channel a few metres behind the stem (damage), and the largest sag of intact ice ahead of the stem
over the bow window (`icepd.validation.level_ice.sag_ahead`).

    python3 benchmarks/bow_sections.py --time 20 --behind 1.5 --out docs/figures/bow_sections.png \
        "2 layers=runs/validation/icebreaker_water_resolution_2" "3 layers=runs/validation/icebreaker_water_resolution_3"

The stem starts at x = -1 m and sails at 2.572 m/s (examples/icebreaker_floating.toml)."""
from __future__ import annotations

import argparse
import tomllib
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from icepd.outputs.frames import read_frames  # noqa: E402
from icepd.validation.level_ice import SPEED, sag_ahead  # noqa: E402


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("runs", nargs="+", help="LABEL=FOLDER")
    ap.add_argument("--time", type=float, default=20.0, help="frame time (s)")
    ap.add_argument("--behind", type=float, default=1.5, help="section this far behind the stem (m)")
    ap.add_argument("--window", type=float, nargs=2, default=(10.0, 29.5), help="bow window for the sag (s)")
    ap.add_argument("--out", type=Path, default=Path("bow_sections.png"))
    a = ap.parse_args()
    runs = [r.split("=", 1) for r in a.runs]
    fig, axes = plt.subplots(2, len(runs), figsize=(6.2 * len(runs), 6.4), squeeze=False)
    for col, (label, folder) in enumerate(runs):
        frames = read_frames(folder)
        fr = min(frames, key=lambda f: abs(f.time - a.time))
        stem = -1.0 + SPEED * fr.time
        p, d, u = fr.points, np.asarray(fr.fields["damage"]), np.asarray(fr.fields["displacement"])
        ax = axes[0, col]
        sc = ax.scatter(p[:, 0], p[:, 1], c=u[:, 2], s=1.5, cmap="coolwarm", vmin=-0.5, vmax=0.5)
        ax.set(xlim=(stem - 25, stem + 25), ylim=(-20, 20), aspect="equal", xlabel="x (m)", ylabel="y (m)",
               title=f"{label}, t = {fr.time:.1f} s: vertical displacement")
        fig.colorbar(sc, ax=ax, label="u_z (m)", shrink=0.8)
        with open(Path(folder) / "case.toml", "rb") as f:
            spacing = tomllib.load(f)["bodies"]["sheet"]["spacing"]
        x0 = stem - a.behind
        sel = np.abs(p[:, 0] - x0) < 0.5 * spacing
        ax = axes[1, col]
        sc = ax.scatter(p[sel, 1], p[sel, 2], c=d[sel], s=6, cmap="inferno", vmin=0, vmax=1)
        ax.set(xlim=(-20, 20), ylim=(-4.5, 0.7), xlabel="y (m)", ylabel="z (m)",
               title=f"section {a.behind:g} m behind the stem: damage")
        fig.colorbar(sc, ax=ax, label="damage", shrink=0.8)
        sag, none = sag_ahead(Path(folder), a.window)
        sag = float("nan") if sag is None else sag  # no intact ice there in any frame
        print(f"{label}: largest sag of intact ice (damage < 0.2) up to 6 m ahead of the stem over "
              f"{a.window[0]:g}-{a.window[1]:g} s: {sag:.3f} m ({none} frames without intact ice there)")
    fig.tight_layout()
    a.out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(a.out, dpi=60)
    print(f"wrote {a.out}")


if __name__ == "__main__":
    main()
