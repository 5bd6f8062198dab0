"""Speed and memory of a one-layer sheet with bending pairs (docs/performance.md "Thin bodies",
docs/theory.md §6c) beside the three-layer thin plate of the same accuracy: the simply supported
steel plate of `icepd validate thin_plate` at a/h = 80 (960 mm square, 12 mm thick), at one layer
(Δx = 12 mm, bending pairs) and at three (Δx = 4 mm, layer weights), each run for `--ms` of
simulated time, alternating for `--rounds` rounds; medians of wall seconds per simulated
millisecond, with the particles, bonds, pairs, step and model bytes `icepd check` reports.

    python3 benchmarks/sheet_cost.py --rounds 3 --ms 0.2 [--threads 1] [--json out.json]
"""
from __future__ import annotations

import statistics

from alternating import alternate, arguments, emit

from icepd.bench import machine
from icepd.case import from_dict
from icepd.estimate import check_report
from icepd.validation.thin import ss_plate_case

SIDE = 0.96  # m: a/h = 80, where the one-layer plate is within 1.3% of Kirchhoff (docs/validation.md thin_plate)
VARIANTS = {"1 layer, thin (bending pairs)": 1, "3 layers, thin (layer weights)": 3}


def _case(layers, ms):
    case = ss_plate_case(layers, "thin", SIDE)
    return from_dict(dict(case.raw, time=dict(case.raw["time"], end=ms * 1e-3)), case.path)


def main():
    a = arguments(__doc__, ms=(float, 0.2))
    cases = {name: _case(layers, a.ms) for name, layers in VARIANTS.items()}
    walls, summaries = alternate(cases, a.rounds, a.ms, a.threads)
    out = {"machine": machine(), "threads": a.threads, "ms": a.ms, "rounds": a.rounds, "variants": {}}
    for name, case in cases.items():
        rep = check_report(case, threads=a.threads)
        out["variants"][name] = {
            "particles": rep["particles"], "bonds": rep["bonds"], "dt": rep["dt"], "model_bytes": rep["model_bytes"],
            "plate_moduli": rep["bodies"]["b"]["plate_moduli"], "steps": summaries[name][-1]["steps"],
            "median_wall_per_ms": statistics.median(walls[name]), "walls_per_ms": walls[name]}
    emit(out, a.json)

if __name__ == "__main__":
    main()
