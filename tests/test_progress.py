"""The progress line's steps/s and ETA follow the last minute of progress, not the whole run."""
import io

from icepd.run.progress import Progress


class Clock:
    def __init__(self):
        self.t = 0.0

    def __call__(self):
        return self.t


def test_rate_and_eta_follow_the_recent_pace():
    clock, out = Clock(), io.StringIO()
    bar = Progress(10_000, 1.0, stream=out, clock=clock)
    clock.t = 100.0  # a slow start: a checkpoint being read, nothing stepped
    bar.update(0, 0.0)
    step = 0
    for _ in range(12):  # then 10 steps/s for two minutes, a line every 10 s
        clock.t += 10.0
        step += 100
        bar.update(step, step * 1e-4)
    last = out.getvalue().strip().splitlines()[-1]
    assert "10 steps/s" in last, last
    # 8,800 steps left at 10 steps/s: 880 s (the whole-run mean, 1,200 steps in 220 s, would say 1,613 s)
    assert last.endswith("ETA 0:14:40"), last


def test_slow_runs_show_decimals():
    clock, out = Clock(), io.StringIO()
    bar = Progress(1000, 1.0, stream=out, clock=clock)
    clock.t = 20.0
    bar.update(34, 0.034)
    clock.t = 40.0
    bar.update(68, 0.068)
    assert "1.7 steps/s" in out.getvalue(), out.getvalue()


def test_the_first_steps_set_up_does_not_set_the_eta():
    # the first engine call (one step, 4 s of contact lists and the first frame) says "measuring";
    # the ETA then follows the 100 steps/s that come after it, not the 25 the first call would give
    clock, out = Clock(), io.StringIO()
    bar = Progress(10_000, 1.0, stream=out, clock=clock)
    clock.t = 4.0
    bar.update(1, 1e-4)
    first = out.getvalue().strip().splitlines()[-1]
    assert first.endswith("ETA (measuring)") and "steps/s" not in first, first
    clock.t = 14.0
    bar.update(1001, 0.1)
    last = out.getvalue().strip().splitlines()[-1]
    assert "100 steps/s" in last and last.endswith("ETA 0:01:29"), last
