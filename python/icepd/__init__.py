"""icepd: a peridynamics engine for ice fracture and ice–structure interaction.

Python API::

    import icepd
    case = icepd.load_case("examples/notched_plate.toml")   # or icepd.case_from_dict({...})
    result = icepd.run(case, out="runs/plate")              # out=None: nothing written
    result.history["time"], result.history["strain_energy"]
"""
from importlib.metadata import PackageNotFoundError, version as _version

try:
    __version__ = _version("icepd")
except PackageNotFoundError:  # running from a source tree
    __version__ = "0.0.0+source"

from .case import from_dict as case_from_dict, load as load_case  # noqa: E402
from .errors import CaseError, SimulationFailed  # noqa: E402
from .model import build  # noqa: E402
from .run import Result, run  # noqa: E402

__all__ = ["load_case", "case_from_dict", "build", "run", "Result", "CaseError", "SimulationFailed", "__version__"]
