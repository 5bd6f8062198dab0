"""Case files (docs/case-format.md): read a TOML case (`parse.py`, with the validator of `reader.py`)
into the records of `records.py`; meshes, generated hulls and propellers (`meshes.py`,
`geometry.py`); the records as the engine's specs (`spec.py`). Every refusal is a CaseError naming
the file and the key."""
from ..errors import CaseError
from .parse import from_dict, load
from .reader import COMPONENTS, FIELDS, MAX_MAGNITUDE, OUT_OF_RANGE
from .records import (Shape, TimeFunction, Material, Body, Boundary, Load, Structure, Interface, Contact, Solver, Stop, Water, Watch, LineLoad, Case)

__all__ = ["CaseError", "from_dict", "load", "COMPONENTS", "FIELDS", "MAX_MAGNITUDE", "OUT_OF_RANGE",
           "Shape", "TimeFunction", "Material", "Body", "Boundary", "Load", "Structure", "Interface", "Contact", "Solver", "Stop", "Water", "Watch", "LineLoad", "Case"]
