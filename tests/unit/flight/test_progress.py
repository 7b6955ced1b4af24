"""Progress in a log that is not a terminal: plain lines at each tenth, an estimate of the time
left, and none of a bar's carriage-return frames."""

from __future__ import annotations

import io
from types import SimpleNamespace

from harness.flight.progress import LogLines, is_terminal
from harness.flight.recorders import Progress
from harness.interfaces import Phase
from harness.sweep.execute import SweepProgress


class Clock:
    def __init__(self):
        self.t = 0.0

    def __call__(self):
        return self.t


def test_lines_at_each_tenth_with_the_time_left():
    out, clock = io.StringIO(), Clock()
    lines = LogLines("run", 50.0, "s", out, clock=clock)
    for n in range(1, 51):
        clock.t = n / 5                       # 0.2 s of wall time per unit
        lines.update_to(n)
    lines.close()
    text = out.getvalue().splitlines()
    assert len(text) == 11 and "\r" not in out.getvalue()
    assert text[0] == "run:  10% (5/50 s) elapsed 1 s, about 9 s left"
    assert text[-1] == "run: 100% (50/50 s) elapsed 10 s"


def test_a_jump_past_several_tenths_gives_one_line():
    out = io.StringIO()
    lines = LogLines("sweep x", 10, "runs", out, clock=Clock())
    lines.update_to(7, "0 failed")
    assert out.getvalue().count("\n") == 1 and "70%" in out.getvalue() and "0 failed" in out.getvalue()


def _frame(t):
    return SimpleNamespace(t=t, k=int(t * 50), phase=Phase.MPC, state=SimpleNamespace(px_m=-100.0 + t))


def test_a_run_s_progress_stretches_past_its_estimate():
    out = io.StringIO()
    bar = Progress(2.0, "smoke", stream=out)
    for k in range(0, 200):
        bar.on_frame(_frame(k * 0.02))        # 4 s flown against 2 s expected
    bar.close()
    text = out.getvalue().splitlines()
    assert not is_terminal(out) and "\r" not in out.getvalue()
    assert text[-1].startswith("smoke: 100% (3.98/3.98 s)")
    assert len(text) <= 20


def test_a_sweep_s_progress_in_a_log():
    out = io.StringIO()
    bar = SweepProgress("smoke", total=4, skipped=0, enabled=True, stream=out)
    for status in ("ok", "failed", "ok", "ok"):
        bar.finished(status)
    bar.close()
    text = out.getvalue().splitlines()
    assert text[-1].startswith("sweep smoke: 100% (4/4 runs)") and text[-1].endswith("3 done, 1 failed")
    assert "\r" not in out.getvalue()


def test_a_disabled_sweep_progress_says_nothing():
    out = io.StringIO()
    bar = SweepProgress("smoke", total=4, skipped=0, enabled=False, stream=out)
    bar.finished("ok")
    bar.close()
    assert out.getvalue() == ""
