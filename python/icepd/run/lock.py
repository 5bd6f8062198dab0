"""One writer per run folder: an OS file lock on `DIR/.icepd.lock`, held while a run writes the
folder and released on any exit (the kernel drops it with the process), so that a second run or
resume into the same folder is refused instead of interleaving its rows with the first's. The file
holds the holder's PID and is removed when the run ends."""
from __future__ import annotations

import fcntl
import os
from pathlib import Path

from ..errors import CaseError

NAME = ".icepd.lock"


class FolderBusy(CaseError):
    """Another run holds the folder (exit 2; its outputs are left alone, even under --overwrite)."""


class FolderLock:
    def __init__(self, folder: Path, case_name):
        self.path = Path(folder) / NAME
        self.case_name = case_name
        self.fd = None

    def __enter__(self):
        return self.acquire()

    def __exit__(self, *exc):
        self.release()

    def acquire(self):
        """Take the lock; FolderBusy if another run holds it, OSError if the folder cannot hold the
        lock file (a full disk: no file is left behind)."""
        while True:
            fd = os.open(self.path, os.O_RDWR | os.O_CREAT, 0o644)
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except BlockingIOError:
                holder = os.pread(fd, 32, 0).decode(errors="replace").strip() or "unknown"
                os.close(fd)
                raise FolderBusy(self.case_name, "--out", f"{self.path.parent} is being written by another icepd run "
                                                          f"(PID {holder}); wait for it to end or choose another --out") from None
            try:
                if os.stat(self.path).st_ino == os.fstat(fd).st_ino:
                    break
            except FileNotFoundError:
                pass
            os.close(fd)  # locked a file its holder removed on release meanwhile: take the new one
        self.fd = fd
        try:
            os.ftruncate(fd, 0)
            os.pwrite(fd, f"{os.getpid()}\n".encode(), 0)
        except OSError:
            self.release()
            raise
        return self

    def release(self):
        if self.fd is not None:
            # removed while still held, so that whoever opens the path next locks a new file
            # (`__enter__` checks it locked the file the path names); a killed run leaves it, unlocked
            try:
                self.path.unlink(missing_ok=True)
            except OSError:
                pass
            os.close(self.fd)
            self.fd = None
