"""The plate moduli (membrane, bending; relative to the continuum's) that icepd's engine computes
for a PMB plate of 1-16 layers without correction, with the surface correction and with
`thin = true` (docs/theory.md §6b), from `icepd check`'s survey of a plate of each thickness.

    python3 benchmarks/thin_moduli.py            # prints a markdown table
"""
from __future__ import annotations

from icepd.case import from_dict
from icepd.model import survey
from icepd.validation.structures import EXAMPLES


def moduli(layers, correction):
    raw = {"time": {"end": 1e-6},
           "materials": {"m": {"model": "pmb", "density": 1000.0, "youngs_modulus": 1e9, "critical_stretch": 0.01}},
           "bodies": {"p": {"material": "m", "spacing": 1.0, "horizon": 3.015,
                            "shape": {"box": {"min": [0, 0, 0], "max": [24, 24, layers]}},
                            **({"surface_correction": True} if correction == "surface" else {}),
                            **({"thin": True} if correction == "thin" else {})}}}
    info = survey(from_dict(raw, EXAMPLES / "thin.toml")).bodies[0]
    assert info.layers == layers, (info.layers, layers)
    return info.plate


def main():
    print("| layers | membrane, none | bending, none | membrane, surface | bending, surface | membrane, thin | "
          "bending, thin |")
    print("|---:|---:|---:|---:|---:|---:|---:|")
    for n in list(range(1, 11)) + [12, 16]:
        cells = []
        for c in ("off", "surface", "thin"):
            m, b = moduli(n, c)
            cells += [f"{m:.3f}", f"{b:.3f}"]
        print(f"| {n} | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main()
