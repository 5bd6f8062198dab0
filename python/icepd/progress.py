"""A progress bar on stderr: simulated time, steps/s and ETA."""
from __future__ import annotations

import sys
import time


def _clock(s):
    s = int(max(s, 0))
    return f"{s // 3600}:{s % 3600 // 60:02d}:{s % 60:02d}"


class Progress:
    def __init__(self, steps, end_time, enabled=True, stream=None, start=0):
        self.steps, self.end, self.start = steps, end_time, start
        self.stream = stream or sys.stderr
        self.enabled = enabled
        self.tty = self.enabled and hasattr(self.stream, "isatty") and self.stream.isatty()
        self.t0 = time.perf_counter()
        self.last = -1e9
        self.every = 0.2 if self.tty else 10.0

    def update(self, step, sim_time, force=False):
        if not self.enabled:
            return
        now = time.perf_counter()
        if not force and now - self.last < self.every:
            return
        self.last = now
        el = now - self.t0
        rate = (step - self.start) / el if el > 0 else 0.0
        eta = (self.steps - step) / rate if rate > 0 else 0.0
        frac = step / self.steps if self.steps else 1.0
        bar = "#" * int(24 * frac) + "-" * (24 - int(24 * frac))
        line = (f"[{bar}] {100 * frac:5.1f}%  t = {sim_time:.3e} / {self.end:.3e} s  "
                f"step {step}/{self.steps}  {rate:,.0f} steps/s  ETA {_clock(eta)}")
        if self.tty:
            self.stream.write("\r" + line)
        else:
            self.stream.write(line + "\n")
        self.stream.flush()

    def close(self):
        if self.tty:
            self.stream.write("\n")
            self.stream.flush()
