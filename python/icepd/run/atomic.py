"""Atomic file writes: write to a temporary file beside the target, then rename over it, so a
reader never sees a half-written file; and files appended to by whole records."""
from __future__ import annotations

import errno
import json
import os
from contextlib import contextmanager
from pathlib import Path


@contextmanager
def atomic_path(path):
    """Yield a temporary path; on success it is renamed to `path`, on failure removed."""
    path = Path(path)
    tmp = path.with_name(f".{path.name}.tmp{os.getpid()}")
    try:
        yield tmp
        os.replace(tmp, path)
    finally:
        if tmp.exists():
            tmp.unlink()


def write_text(path, text: str):
    with atomic_path(path) as tmp:
        with open(tmp, "w") as fh:
            fh.write(text)
            fh.flush()
            os.fsync(fh.fileno())


def write_json(path, obj):
    write_text(path, json.dumps(obj, indent=2, sort_keys=False, default=_plain) + "\n")


def _plain(o):
    try:
        return o.item()  # numpy scalars
    except AttributeError:
        return str(o)


class Appender:
    """A file that grows by whole records: each `write` lands entirely or not at all (a failed or
    short write, such as on a full disk, is cut back to the previous record and raised), so no
    reader or resume ever meets a torn last line."""

    def __init__(self, path, append=False):
        self.path = Path(path)
        self.fd = os.open(self.path, os.O_WRONLY | os.O_CREAT | (os.O_APPEND if append else os.O_TRUNC), 0o644)
        st = os.fstat(self.fd)
        self.size, self.ino = st.st_size, st.st_ino

    def write(self, text: str):
        data = text.encode()
        try:
            done = os.write(self.fd, data)
            if done != len(data):
                raise OSError(errno.ENOSPC, f"short write to {self.path.name} ({done} of {len(data)} bytes)")
        except OSError:
            os.ftruncate(self.fd, self.size)
            os.lseek(self.fd, self.size, os.SEEK_SET)  # the next record follows the last whole one
            raise
        self.size += len(data)

    def present(self) -> bool:
        """Whether the path still names this file (not deleted or replaced under the run)."""
        try:
            return os.stat(self.path).st_ino == self.ino
        except OSError:
            return False

    def close(self):
        if self.fd is not None:
            os.close(self.fd)
            self.fd = None
