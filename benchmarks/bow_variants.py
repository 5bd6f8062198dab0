"""Diagnostic runs by hand (docs/theory.md §13c): the 100 m sheet of `icepd validate
icebreaker_water_resolution` at LAYERS layers with one thing changed, run through ensure_run into
runs/validation/bow_VARIANT_LAYERS (reused when finished), and its bow-window means split as the
validation splits them (buoyancy of the ice pushed under, the rest, one-particle fragments, the
largest sag of intact ice ahead of the stem).

    python3 benchmarks/bow_variants.py VARIANT LAYERS [--threads 1]

VARIANT: `elastic` (elastic frictionless fragment contact: `[contact]` empty), `crushing` (the ice
with `compressive_strength = 3 MPa` and `pressure_hardening = 1`, as ice_cone). No fragment contact
at all is `icepd validate icebreaker_water_fragments`."""
from __future__ import annotations

import argparse
import copy
from pathlib import Path

from icepd.case import from_dict
from icepd.outputs.history import read
from icepd.run.driver import ensure_run
from icepd.validation.level_ice import (EXAMPLE, _bow_window, resistance, sag_ahead, resolution_case,
                                        single_particle_share)

VARIANTS = {
    "elastic": lambda raw: raw.update(contact={}),
    "crushing": lambda raw: raw["materials"]["ice"].update(compressive_strength=3.0e6, pressure_hardening=1.0),
}


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("variant", choices=sorted(VARIANTS))
    ap.add_argument("layers", type=int)
    ap.add_argument("--threads", type=int, default=1)
    a = ap.parse_args()
    raw = copy.deepcopy(resolution_case(a.layers).raw)
    VARIANTS[a.variant](raw)
    folder = Path("runs/validation") / f"bow_{a.variant}_{a.layers}"
    s = ensure_run(from_dict(raw, EXAMPLE), folder, a.threads)
    window = _bow_window()[2]
    r = resistance(read(folder / "history.csv"), window)
    sag, none = sag_ahead(folder, window)
    sag = float("nan") if sag is None else sag  # no intact ice there in any frame
    share = single_particle_share(s)
    print(f"{a.variant}, {a.layers} layers, {window[0]:g}-{window[1]:g} s: resistance {r['resistance'] / 1e3:.0f} kN, "
          f"vertical {r['vertical'] / 1e3:.0f} kN, buoyancy of the ice pushed under {r['buoyancy'] / 1e3:.0f} kN, "
          f"one-particle fragments {100 * share:.0f}%, largest sag of intact ice ahead of the stem {sag:.3f} m ({none} frames without intact ice there)")


if __name__ == "__main__":
    main()
