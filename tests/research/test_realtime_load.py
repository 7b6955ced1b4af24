"""The paced-under-load measurement (research/realtime_load.py), with the runs stubbed: the load
run is kept going for the whole paced flight, and the paced run's figures are read back."""

from __future__ import annotations

import json

from research import realtime_load as rl


class FakeProc:
    """A run that ends after ``polls`` polls and writes its summary.json then."""

    def __init__(self, out, polls, summary):
        self.out, self.left, self.summary, self.returncode = out, polls, summary, None

    def poll(self):
        self.left -= 1
        if self.left <= 0 and self.returncode is None:
            self.out.mkdir(parents=True, exist_ok=True)
            (self.out / "summary.json").write_text(json.dumps(self.summary))
            self.returncode = 0
        return self.returncode

    def terminate(self):
        self.returncode = -15

    def wait(self):
        return self.returncode


def test_the_load_is_restarted_until_the_paced_run_ends(tmp_path, monkeypatch):
    started = []
    summary = {"outcome": "landed", "frames": 500, "control_path_ratio_p99": 4.2, "frame_cost_ratio_p99": 6.0,
               "estimator_updates": {"period_frames": 5, "latency_frames": 5, "count": 80, "late": 0,
                                     "ms_p50": 30.0, "ms_p99": 50.0},
               "realtime": {"deadline_misses": 3, "worst_late_ms": 4.5}}

    def fake_run(scenario, overrides, out, realtime):
        started.append(realtime)
        return FakeProc(out, 12 if realtime else 3, summary)

    monkeypatch.setattr(rl, "_run", fake_run)
    monkeypatch.setattr(rl.time, "sleep", lambda s: None)
    case = rl.paced_under_load("headwind5", ["start.distance_m=250"], tmp_path)
    assert started[0] is False and started.count(True) == 1
    assert case["load_runs"] >= 3 and started.count(False) == case["load_runs"]
    assert case["estimator_updates"]["late"] == 0 and case["deadline_misses"] == 3
    assert case["outcome"] == "landed" and case["control_path_ratio_p99"] == 4.2
