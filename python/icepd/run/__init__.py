"""A run (docs/case-format.md "Run folder"): the driver that steps a built model and writes the folder
(`driver.py`), checkpoints (`checkpoint.py`), the folder's lock (`lock.py`), atomic writes
(`atomic.py`) and the progress line (`progress.py`)."""

__all__ = ["Result", "ensure_run", "run"]


def __getattr__(name):
    # the driver on first use: the outputs it imports use atomic.py of this package
    if name in __all__:
        from . import driver

        return getattr(driver, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
