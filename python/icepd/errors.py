"""Errors a user sees as one line (case-format.md: file, key, reason)."""
import re

# A message stays one readable line whatever the case holds: control characters (newlines included)
# are escaped, any word (a name, a quoted value, a number) over MAX_WORD characters is cut, and so is
# a message over MAX_LINE.
MAX_WORD = 160
MAX_LINE = 1500
_CONTROL = re.compile(r"[\x00-\x1f\x7f]")
_LONG_WORD = re.compile(r"\S{%d,}" % (MAX_WORD + 1))


def _cut(s, limit):
    return s if len(s) <= limit else s[:limit - 3] + "..."


def one_line(text):
    """`text` as one line of bounded length, for a message."""
    text = _CONTROL.sub(lambda m: m.group().encode("unicode_escape").decode(), str(text))
    return _cut(_LONG_WORD.sub(lambda m: _cut(m.group(), MAX_WORD), text), MAX_LINE)


class CaseError(Exception):
    """An invalid case: exit status 2, one line naming the file, the key and the reason."""

    def __init__(self, file, key, reason):
        self.file = one_line(file)
        self.key = one_line(key) if key else key
        self.reason = one_line(reason)
        super().__init__(_cut(f"{self.file}: {self.key}: {self.reason}" if key else f"{self.file}: {self.reason}",
                              MAX_LINE))


class SimulationFailed(Exception):
    """The simulation became unstable (exit status 3)."""


class OutputError(Exception):
    """The run folder could not be written (no space left, the folder deleted, an I/O error): exit
    status 4, the newest checkpoint kept valid for a resume."""
