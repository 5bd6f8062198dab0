"""Case records as the engine's specs: each parsed section (records.py's dataclasses) becomes a dict of
its fields, read by name on the Rust side (crates/icepd-core/src/spec, conversion in
crates/icepd-py/src/conversion.rs). A field added to a record and to its spec needs nothing here."""
from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np


def spec(obj, omit=()):
    """`obj` (a case record, or any nesting of them, lists, tuples and arrays) as plain dicts, lists
    and numbers; fields named in `omit` are left out of the top record."""
    if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        return {f.name: spec(getattr(obj, f.name)) for f in dataclasses.fields(obj) if f.name not in omit}
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    if isinstance(obj, np.generic):
        return obj.item()
    if isinstance(obj, (list, tuple)):
        return [spec(x) for x in obj]
    if isinstance(obj, dict):
        return {k: spec(v) for k, v in obj.items()}
    if isinstance(obj, Path):
        return str(obj)
    return obj


def body_model(material, body):
    """A body (case.Body) with its material (case.Material), as the engine builds it (spec/body.rs
    `BodyModel`); the lattice (shape, holes) is made before the engine sees the points."""
    return {"material": spec(material), "body": spec(body, omit=("shape", "holes"))}


def case_spec(case):
    """The whole case as the engine builds it (crates/icepd-core/src/model/case.rs `CaseSpec`): each
    section's record, bodies with their material, and the time."""
    return {
        "bodies": [{"name": name, "model": body_model(case.materials[b.material], b), "shape": spec(b.shape),
                    "holes": spec(b.holes), "velocity": spec(b.velocity), "floating": spec(b.floating)}
                   for name, b in case.bodies.items()],
        "boundaries": spec(case.boundaries),
        "loads": spec(case.loads),
        "structures": spec(list(case.structures.values())),
        "interfaces": spec(case.interfaces),
        "contact": spec(case.contact),
        "gravity": spec(case.gravity),
        "water": spec(case.water),
        "solver": spec(case.solver),
        "time": {"end": case.end, "dt": case.dt, "safety": case.safety},
    }
