"""Speed and memory of thin bodies (docs/performance.md "Thin bodies"): the clamped steel strip of
`icepd validate plate_bending` at 3 layers with `thin = true` (held at the particles and, with
`at_face`, at the clamp faces), at 3 layers uncorrected and at 6 layers with the surface
correction, each run for `--ms` of simulated time, the three alternating
for `--rounds` rounds; medians of bond-updates/s and wall seconds per simulated millisecond.

    python3 benchmarks/thin_cost.py --rounds 3 --ms 2 [--threads 2] [--json out.json]
"""
from __future__ import annotations

import statistics

from alternating import alternate, arguments, emit

from icepd.bench import machine
from icepd.estimate import check_report
from icepd.validation.plate import _strip_case

VARIANTS = {"3 layers, thin": (3, "thin", False), "3 layers, thin, at_face": (3, "thin", True),
            "3 layers, none": (3, "off", False), "6 layers, surface": (6, "surface", False)}


def main():
    a = arguments(__doc__, ms=(float, 2.0))
    cases = {name: _strip_case(layers, 12.0e-3 / layers, corr, end=a.ms * 1e-3, at_face=face)
             for name, (layers, corr, face) in VARIANTS.items()}
    walls, summaries = alternate(cases, a.rounds, a.ms, a.threads)
    out = {"machine": machine(), "threads": a.threads, "ms": a.ms, "rounds": a.rounds, "variants": {}}
    for name, (layers, corr, face) in VARIANTS.items():
        case = _strip_case(layers, 12.0e-3 / layers, corr, at_face=face)
        rep = check_report(case, threads=a.threads)
        rates = [x for x in (r.get("bond_updates_per_second") for r in summaries[name]) if x]
        out["variants"][name] = {
            "particles": rep["particles"], "bonds": rep["bonds"], "dt": rep["dt"], "model_bytes": rep["model_bytes"],
            "bending_modulus": rep["bodies"]["strip"]["plate_moduli"],
            "median_rate": statistics.median(rates) if rates else None,
            "median_wall_per_ms": statistics.median(walls[name]), "walls_per_ms": walls[name]}
    emit(out, a.json)

if __name__ == "__main__":
    main()
