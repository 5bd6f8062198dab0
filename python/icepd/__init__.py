"""icepd: a peridynamics engine for ice fracture and ice–structure interaction.

Python API::

    import icepd
    case = icepd.load_case("examples/notched_plate.toml")   # or icepd.case_from_dict({...})
    result = icepd.run(case, out="runs/plate")              # out=None: nothing written
    result.history["time"], result.history["strain_energy"]
    frames = icepd.read_frames("runs/plate")                 # each frame's arrays, structures included
"""
import os as _os
import signal as _signal
import sys as _sys


def _interrupted(*_):
    """Ctrl-C (or SIGTERM) while the `icepd` command loads its libraries: one line, exit 130."""
    _sys.stderr.write("interrupted\n")
    _os._exit(130)


# only for the command (the console script, or python -m icepd), until cli.main takes over
# (`restore_signals`); a library user's interpreter keeps its own handling
_handlers = {}
_argv = getattr(_sys, "orig_argv", [])
if (_os.path.basename(_sys.argv[0] if _sys.argv else "") == "icepd"
        or any(a == "-m" and b == "icepd" for a, b in zip(_argv, _argv[1:]))):
    try:
        _handlers = {s: _signal.signal(s, _interrupted) for s in (_signal.SIGINT, _signal.SIGTERM)
                     if _signal.getsignal(s) in (_signal.default_int_handler, _signal.SIG_DFL)}  # not if ignored
    except ValueError:  # not the main thread
        pass


def restore_signals():
    """Give SIGINT and SIGTERM back the handlers they had before the package loaded."""
    while _handlers:
        s, h = _handlers.popitem()
        _signal.signal(s, h)

from importlib.metadata import PackageNotFoundError, version as _version  # noqa: E402

try:
    __version__ = _version("icepd")
except PackageNotFoundError:  # running from a source tree
    __version__ = "0.0.0+source"

from .case import from_dict as case_from_dict, load as load_case  # noqa: E402
from .errors import CaseError, SimulationFailed  # noqa: E402
from .outputs.frames import read_frames  # noqa: E402
from .model import build  # noqa: E402
from .run.driver import Result, run  # noqa: E402

__all__ = ["load_case", "case_from_dict", "build", "run", "Result", "read_frames", "CaseError", "SimulationFailed",
           "__version__"]

