"""Errors a user sees as one line (case-format.md: file, key, reason)."""


class CaseError(Exception):
    """An invalid case: exit status 2, one line naming the file, the key and the reason."""

    def __init__(self, file, key, reason):
        self.file, self.key, self.reason = str(file), key, reason
        super().__init__(f"{self.file}: {key}: {reason}" if key else f"{self.file}: {reason}")


class SimulationFailed(Exception):
    """The simulation became unstable (exit status 3)."""
