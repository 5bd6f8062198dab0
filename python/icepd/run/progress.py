"""A progress bar on stderr: simulated time, steps/s and ETA."""
from __future__ import annotations

import collections
import sys
import time

# steps/s and the ETA come from the last minute of progress, so that a slow start (building bonds,
# reading a checkpoint) or a stretch where the machine was busy does not skew them for the whole run;
# the first engine call (the first step's one-off set-up: contact lists, the first frame) is left out
WINDOW = 60.0


def _clock(s):
    s = int(max(s, 0))
    return f"{s // 3600}:{s % 3600 // 60:02d}:{s % 60:02d}"


def _rate(r):
    return f"{r:,.0f}" if r >= 100 else f"{r:.3g}"


class Progress:
    def __init__(self, steps, end_time, enabled=True, stream=None, start=0, clock=time.perf_counter):
        self.steps, self.end, self.start = steps, end_time, start
        self.stream = stream or sys.stderr
        self.enabled = enabled
        self.tty = self.enabled and hasattr(self.stream, "isatty") and self.stream.isatty()
        self.clock = clock
        self.t0 = clock()
        self.last = -1e9
        self.every = 0.2 if self.tty else 10.0
        self.samples = collections.deque([(self.t0, start)])
        self.warm = False  # whether the first update (after the first engine call) has been seen

    def rate(self, now, step):
        """Steps per second over the last WINDOW seconds (since the start while younger than that)."""
        self.samples.append((now, step))
        while len(self.samples) > 2 and now - self.samples[1][0] >= WINDOW:
            self.samples.popleft()
        t_old, s_old = self.samples[0]
        return (step - s_old) / (now - t_old) if now > t_old else 0.0

    def update(self, step, sim_time, force=False, note=""):
        if not self.enabled:
            return
        now = self.clock()
        if not force and now - self.last < self.every:
            return
        self.last = now
        frac = step / self.steps if self.steps else 1.0
        bar = "#" * int(24 * frac) + "-" * (24 - int(24 * frac))
        head = f"[{bar}] {100 * frac:5.1f}%  t = {sim_time:.3e} / {self.end:.3e} s  step {step}/{self.steps}  "
        if not self.warm and step < self.steps:
            # the rate is measured from here on: the first call's set-up would make the ETA far off
            self.warm = True
            self.samples = collections.deque([(now, step)])
            line = head + f"ETA (measuring){note}"
        else:
            rate = self.rate(now, step)
            eta = (self.steps - step) / rate if rate > 0 else 0.0
            line = head + f"{_rate(rate)} steps/s  ETA {_clock(eta)}{note}"
        if self.tty:
            self.stream.write("\r" + line)
        else:
            self.stream.write(line + "\n")
        self.stream.flush()

    def close(self):
        if self.tty:
            self.stream.write("\n")
            self.stream.flush()
