"""The estimator on its own clock: each update takes effect exactly latency_frames after the
frame it was started at, whatever the worker's speed, and a run's bytes do not depend on it."""

from __future__ import annotations

import json
import threading
import time
from types import SimpleNamespace

import numpy as np
import pytest

from harness.errors import ScenarioError
from harness.estimation import estimator as E
from harness.estimation.model import ModelParams
from harness.estimation.schedule import ScheduledEstimator
from harness.flight.runner import execute
from harness.scenario.loader import load_scenario
from harness.runfolder.storage import read_csv

CONTEXT = SimpleNamespace(frame_period_s=0.02, estimator_start_s=0.0)


class LabelledFits:
    """A fake estimator: each fit's parameters carry the frame it was fitted at (theta_0 = k);
    records every call, and on request sleeps in its fits (a slow machine)."""

    def __init__(self, fit_sleep_s=0.0, fail_at=None):
        self.fit_sleep_s, self.fail_at = fit_sleep_s, fail_at
        self.calls = []

    def reset(self, context):
        self.calls.clear()

    def step(self, k, measurement, u_prev_rad, fit=True):
        self.calls.append((k, fit, threading.current_thread().name))
        if k == self.fail_at:
            raise RuntimeError(f"fit failed at frame {k}")
        if not fit:
            return E.Estimate(k=k, ok=False, params=None, y_hat=None, y_hat_frames=(), cost=float("nan"),
                              iterations=0, status=("deferred",), a_step_ms=0.0, y_step_ms=0.0)
        time.sleep(self.fit_sleep_s)
        params = _labelled(k)
        return E.Estimate(k=k, ok=True, params=params, y_hat=None, y_hat_frames=(), cost=0.0,
                          iterations=1, status=("a:ok",), a_step_ms=1.0, y_step_ms=2.0)


def _labelled(k: int) -> ModelParams:
    names = [f for f in ModelParams.__dataclass_fields__]
    return ModelParams(**{n: (float(k) if n == "theta_0" else 1.0) for n in names})


def _fly(est, frames=40):
    """``est`` over ``frames`` frames (a fake's calls are recorded: give it a thread worker)."""
    est.reset(CONTEXT)
    try:
        return [est.step(k, None, 0.001 * k) for k in range(frames)]
    finally:
        est.close()


@pytest.mark.parametrize("period, latency", [(1, 1), (3, 2), (5, 5), (4, 0), (2, 7)])
@pytest.mark.parametrize("fit_sleep_s", [0.0, 0.004])
def test_an_update_takes_effect_exactly_latency_frames_after_its_frame(period, latency, fit_sleep_s):
    inner = LabelledFits(fit_sleep_s)
    out = _fly(ScheduledEstimator(inner, period, latency, worker="thread"))
    for j, est in enumerate(out):
        started = [k for k in range(j + 1) if k % period == 0 and k + latency <= j]
        if not started:
            assert not est.ok and est.params is None, j
        else:
            assert est.ok and est.params.theta_0 == started[-1], (j, est.params.theta_0, started[-1])
        assert est.k == j
    # the estimator saw every frame once, in order, fitting on the period's frames
    assert [(k, fit) for k, fit, _ in inner.calls] == [(k, k % period == 0) for k in range(len(out))]
    on_worker = {name.startswith("estimator") for _, _, name in inner.calls}
    assert on_worker == {latency >= 1}


def test_a_late_update_is_waited_for_and_counted():
    # each 50-ms fit is due one frame later, and the loop steps its frames in microseconds: the
    # updates are late (at least one, whatever the load), and each is still taken in its frame
    slow = ScheduledEstimator(LabelledFits(fit_sleep_s=0.05), 1, 1, worker="thread")
    out = _fly(slow, 20)
    assert slow.late_updates >= 1
    assert [e.params.theta_0 for e in out[1:]] == list(range(19))
    fast = ScheduledEstimator(LabelledFits(), 5, 0)
    _fly(fast, 20)
    assert fast.late_updates == 0 and len(fast.update_ms) == 4


def test_the_worker_s_compute_is_counted_at_the_frame_the_update_takes_effect():
    out = _fly(ScheduledEstimator(LabelledFits(), 3, 2, worker="thread"), 12)
    worker = [e.worker_ms for e in out]
    assert worker == [3.0 if j >= 2 and (j - 2) % 3 == 0 else 0.0 for j in range(12)]
    inline = _fly(ScheduledEstimator(LabelledFits(), 3, 0), 12)
    assert all(e.worker_ms == 0.0 for e in inline)
    assert [e.a_step_ms for e in inline] == [1.0 if j % 3 == 0 else 0.0 for j in range(12)]


def test_an_error_in_a_measurement_only_call_on_the_worker_reaches_the_loop():
    est = ScheduledEstimator(LabelledFits(fail_at=7), 5, 3, worker="thread")
    est.reset(CONTEXT)
    with pytest.raises(RuntimeError, match="fit failed at frame 7"):
        for k in range(40):
            est.step(k, None, 0.0)
            time.sleep(0.001)
    est.close()


def _short(tmp_path, name, overrides):
    out = tmp_path / name
    execute(load_scenario("smoke", ["stop.max_time_s=4.5", *overrides]), out, figures=False)
    return out


def test_a_run_on_the_estimator_s_clock_has_the_same_bytes_on_a_slow_worker(tmp_path):
    """4.5 s of smoke: the estimator starts at 2 s, the MPC at 3 s; updates every 10 frames, in
    effect 5 frames later, on a worker process. Slowing every fit by 250 ms (a slow or loaded
    machine: the updates are late; the quantized estimator subclassed in
    tests/helpers/slow_components.py, which the worker process imports) must change no byte of
    the timeseries, only the count of late updates."""
    clock = ["estimator.period_frames=10", "estimator.latency_frames=5"]
    fast = _short(tmp_path, "fast", clock)
    slowed = _short(tmp_path, "slow", [*clock, "estimator.kind=slow_components:SlowQuantizedEstimator"])
    assert (fast / "timeseries.csv").read_bytes() == (slowed / "timeseries.csv").read_bytes()
    s_fast, s_slow = (json.loads((d / "summary.json").read_text()) for d in (fast, slowed))
    assert s_fast["estimator_updates"]["worker"] == s_slow["estimator_updates"]["worker"] == "process"
    assert s_slow["estimator_updates"]["late"] >= 1
    assert s_slow["estimator_updates"]["count"] == s_fast["estimator_updates"]["count"] > 5
    # the MPC flew on the updates
    assert sum(v == 1.0 for v in read_csv(fast / "timeseries.csv")["mpc_ok"]) >= 50


def test_the_estimator_s_updates_are_the_same_on_a_process_a_thread_and_inside_the_frame():
    """The quantized estimator on the estimator tests' synthetic flight (quantized intervals of
    the linear model, fits from 0.6 s): every estimate in effect, frame by frame, the same on a
    worker process as on a worker thread, and each update the one fitted inside its frame."""
    from estimator_data import make_data
    from harness.vision.measurement import OutputIntervals

    d = make_data(T_s=2.0, seed=3)
    lo, hi = d["lo"], d["hi"]
    stream = [(OutputIntervals(*(v for i in range(3) for v in (lo[k, i], hi[k, i]))), d["u"][k - 1] if k else 0.0)
              for k in range(len(lo))]
    context = SimpleNamespace(frame_period_s=d["tau"], estimator_start_s=0.6)
    outs = {}
    for latency, worker in ((0, "thread"), (2, "thread"), (2, "process")):
        est = ScheduledEstimator(E.QuantizedEstimator(), 4, latency, worker=worker)
        est.reset(context)
        try:
            outs[latency, worker] = [est.step(k, m, u) for k, (m, u) in enumerate(stream)]
        finally:
            est.close()
        assert est.worker_kind == (None if latency == 0 else worker)
    inside, thread, process = outs[0, "thread"], outs[2, "thread"], outs[2, "process"]
    updates = 0
    for j in range(len(stream)):
        assert (thread[j].params is None) == (process[j].params is None), j
        if process[j].params is not None:
            assert thread[j].params == process[j].params, j
            np.testing.assert_array_equal(thread[j].y_hat, process[j].y_hat)
            assert process[j].state_outputs() == thread[j].state_outputs(), j
        if j >= 2 and (j - 2) % 4 == 0 and inside[j - 2].ok:
            assert process[j].params == inside[j - 2].params, j     # fitted at j - 2, in effect at j
            updates += 1
    assert updates >= 10


def test_a_run_whose_plan_is_solved_ahead_has_the_same_bytes_on_a_slow_worker(tmp_path):
    """4.5 s of smoke (the MPC from 3 s) with the landing MPC's plan solved a frame ahead on a
    worker process: the same run with every solve 60 ms slower (the plans are late: the loop
    waits for each) has the same bytes; the frames the controller was asked fly the plans'
    commands from the second on."""
    ahead = ["controller.plan_latency_frames=1"]
    fast = _short(tmp_path, "fast", ahead)
    slowed = _short(tmp_path, "slow", [*ahead, "controller.kind=slow_components:SlowPlanController"])
    assert (fast / "timeseries.csv").read_bytes() == (slowed / "timeseries.csv").read_bytes()
    s_fast, s_slow = (json.loads((d / "summary.json").read_text()) for d in (fast, slowed))
    assert s_slow["controller_plans"]["late"] >= 1
    assert s_slow["controller_plans"]["count"] == s_fast["controller_plans"]["count"] >= 50
    assert s_fast["fallbacks"]["mpc_no_plan"] == 1 and s_fast["cores"] == 2
    ts = read_csv(fast / "timeseries.csv")
    asked = [v for v, ph in zip(ts["mpc_ok"], ts["phase"]) if ph == "mpc"]
    assert asked[0] is None and all(v == 1.0 for v in asked[1:])
    timing = read_csv(fast / "timing.csv")
    assert max(timing["control_worker"]) > 0


def test_the_default_clock_is_the_estimator_inside_the_frame(tmp_path):
    out = _short(tmp_path, "default", [])
    s = json.loads((out / "summary.json").read_text())
    assert s["estimator_updates"] == {"period_frames": 1, "latency_frames": 0, "worker": None, "count": None,
                                      "late": 0, "ms_p50": None, "ms_p99": None}
    assert s["control_path_ratio_p99"] == s["frame_cost_ratio_p99"]


def test_a_plug_in_estimator_without_fit_cannot_run_on_its_own_clock(tmp_path):
    (tmp_path / "plain_est.py").write_text(
        "class Plain:\n    def reset(self, context):\n        pass\n"
        "    def step(self, k, measurement, u):\n        return None\n")
    path = tmp_path / "s.yaml"
    path.write_text("extends: smoke\nname: s\nestimator:\n  kind: plain_est:Plain\n  period_frames: 5\n")
    with pytest.raises(ScenarioError, match="estimator.period_frames: the estimator 'plain_est:Plain' cannot"):
        load_scenario(path)


class FakeClock:
    def __init__(self):
        self.now = 100.0
        self.slept = []

    def __call__(self):
        return self.now

    def sleep(self, s):
        self.slept.append(s)
        self.now += s


def test_the_pacer_waits_for_each_frame_and_counts_late_commands():
    from harness.flight.loop import Pacer

    clock = FakeClock()
    pacer = Pacer(0.02, clock=clock, sleep=clock.sleep)
    work_s = [0.005, 0.030, 0.005, 0.005, 0.050, 0.001]
    for k, w in enumerate(work_s):
        pacer.start_frame(k)
        assert clock.now >= 100.0 + k * 0.02 - 1e-12       # never early
        clock.now += w
        pacer.command_ready(k)
    # frame 1 took 30 ms (10 ms late); frame 2 started at once, 10 ms behind, and was done in
    # time; frame 4 took 50 ms (30 ms late), and frame 5, starting 30 ms behind, was 11 ms late
    assert pacer.summary()["deadline_misses"] == 3
    assert pacer.summary()["worst_late_ms"] == pytest.approx(30.0)
    assert pacer.summary()["frames"] == len(work_s)


def test_a_paced_run_has_the_same_bytes_and_reports_its_deadlines(tmp_path):
    from harness.flight.runner import execute

    s = load_scenario("smoke", ["stop.max_time_s=1.0"])
    paced = execute(s, tmp_path / "paced", figures=False, realtime=True)
    free = execute(s, tmp_path / "free", figures=False)
    assert (tmp_path / "paced" / "timeseries.csv").read_bytes() == (tmp_path / "free" / "timeseries.csv").read_bytes()
    rt = paced.summary["realtime"]
    assert rt["frames"] == paced.summary["frames"] and 0 <= rt["deadline_misses"] <= rt["frames"]
    assert free.summary["realtime"] is None
    assert paced.summary["wall_s"] >= 1.0 - 0.02           # paced: at least the flight's own time


def test_a_run_on_the_estimator_s_clock_declares_two_cores_and_a_sweep_counts_them(monkeypatch, capsys):
    from harness.sweep import execute as sw

    assert load_scenario("smoke").cores == 1
    assert load_scenario("smoke", ["estimator.latency_frames=3"]).cores == 2
    assert load_scenario("smoke", ["estimator.period_frames=5"]).cores == 1     # fits inside the frame
    monkeypatch.setattr(sw, "usable_cpus", lambda: 4)
    assert sw.cap_workers(4, 1) == 4
    assert sw.cap_workers(4, 2) == 2
    assert "at 2 cores per run" in capsys.readouterr().err
    assert sw.cap_workers(3, 2) == 2 and sw.cap_workers(1, 2) == 1
    monkeypatch.setattr(sw, "usable_cpus", lambda: 1)
    assert sw.cap_workers(2, 2) == 1          # one worker always runs


def test_a_sweep_plans_its_cores_from_its_points(tmp_path):
    from harness.sweep import execute as sw

    f = tmp_path / "s.yaml"
    f.write_text("base: smoke\ngrid:\n  estimator.latency_frames: [0, 4]\n")
    assert sw.cores_per_run(sw.plan_sweep(f)) == 2
    f.write_text("base: smoke\ngrid:\n  estimator.period_frames: [1, 4]\n")
    assert sw.cores_per_run(sw.plan_sweep(f)) == 1


def test_runs_on_the_estimator_s_clock_have_the_same_bytes_on_one_and_two_sweep_workers(tmp_path):
    """Two short runs (3.6 s: updates from 2 s, the MPC from 3 s; the estimator on its own clock
    and the plan a frame ahead, each on a worker process) flown by a sweep of one worker and of
    two (two runs at once, each with its two workers: the machine oversubscribed on purpose)
    give the same bytes."""
    from harness.sweep import execute as sw

    f = tmp_path / "clock.yaml"
    f.write_text("base: smoke\nname: clock\ngrid:\n  wind.headwind_mps: [3.0, 5.0]\n"
                 "points:\n  - {estimator.period_frames: 5, estimator.latency_frames: 5, stop.max_time_s: 3.6,\n"
                 "     controller.plan_latency_frames: 1}\n")
    plan = sw.plan_sweep(f)
    assert sw.cores_per_run(plan) == 3
    one = sw.sweep(plan, tmp_path / "one", workers=1, progress=False)
    two = sw.sweep(plan, tmp_path / "two", workers=2, progress=False)
    assert one.n_ok == two.n_ok == 2
    for p in plan.points:
        a, b = (tmp_path / d / "runs" / p.run_id / "timeseries.csv" for d in ("one", "two"))
        assert a.read_bytes() == b.read_bytes(), p.run_id


def test_the_timing_figure_shows_the_clock_and_the_missed_deadlines(tmp_path):
    from harness.flight.runner import execute

    s = load_scenario("smoke", ["stop.max_time_s=3.4", "estimator.period_frames=5", "estimator.latency_frames=5",
                                "controller.plan_latency_frames=1"])
    result = execute(s, tmp_path / "run", figures=True, realtime=True)
    assert result.summary["controller_plans"]["count"] >= 15
    assert (tmp_path / "run" / "timing.png").stat().st_size > 10_000
    rt = result.summary["realtime"]
    assert len(rt["missed_frames"]) == rt["deadline_misses"]
    assert all(0 <= k < rt["frames"] for k in rt["missed_frames"])
    assert not result.summary.get("warnings")        # the figures were drawn
