"""The bundled three-point bending run explicitly and by dynamic relaxation, each ended by
`time.stop` once the indenter force has fallen below 30% of its peak after 0.04 s (docs/performance.md
"Dynamic relaxation"): both then stop where the beam has failed, and neither pays for pushing the
broken halves on. Prints steps or iterations, wall time, the peak force and where each stopped.

    python3 benchmarks/relaxation_stop.py [--threads 1] [--out /tmp/relaxation_stop]
"""
from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from icepd.case import from_dict
from icepd.outputs.history import read
from icepd.run import run
from icepd.validation.structures import EXAMPLES, _bending_case, relaxed_bending_case

STOP = {"column": "indenter.fz", "below": 0.3, "after": 0.04}


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--out", default="/tmp/relaxation_stop")
    a = ap.parse_args()
    cases = {"explicit": (_bending_case(False), "three_point_bending.toml"),
             "relaxation": (relaxed_bending_case(False), "three_point_bending_static.toml")}
    out = {}
    for name, (raw, example) in cases.items():
        raw["time"]["stop"] = dict(STOP)
        folder = Path(a.out) / name
        r = run(from_dict(raw, EXAMPLES / example), folder, threads=a.threads, progress=False, overwrite=True)
        s, h = r.summary, read(folder / "history.csv")
        f = np.abs(h["indenter.fz"])
        out[name] = {"steps": s["steps"], "iterations": s["solver"].get("iterations"), "wall_seconds": s["wall_seconds"],
                     "peak_N": float(f.max()), "peak_time": float(h["time"][f.argmax()]), "stopped": s.get("stopped")}
    out["explicit / relaxation wall time"] = out["explicit"]["wall_seconds"] / out["relaxation"]["wall_seconds"]
    print(json.dumps(out, indent=2))


if __name__ == "__main__":
    main()
