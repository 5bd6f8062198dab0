"""The one start limit that is the package's own: history rows held in memory until the run ends
(for the plots and the summary). The physical limits (speeds, the step) are the engine's
(crates/icepd-core/src/model/limits.rs)."""
from __future__ import annotations

from .errors import CaseError

# A history row is kept in memory as Python floats until the run ends (for the plots and the summary):
# 40 B per value measured (tracemalloc, rows of 12 floats), plus the 8 B array copy of `arrays()`.
ROW_VALUE_BYTES = 48


def history_memory(case, dt, steps):
    """Refuse an output.history_every that keeps more rows than half the memory available."""
    from .outputs.history import columns
    from .model import available_memory

    if case.history_every is None:
        return
    rows, cols = steps // max(1, round(case.history_every / dt)) + 2, len(columns(case))
    need, avail = rows * cols * ROW_VALUE_BYTES, available_memory()
    if avail is not None and need > avail / 2:
        raise CaseError(case.path.name, "output.history_every",
                        f"{case.history_every:g} s gives {rows:.3g} history rows of {cols} columns, "
                        f"~{need / 2**30:.1f} GiB held until the run ends, more than half the {avail / 2**30:.1f} GiB "
                        "available; write rows less often")
