"""start.wait_for_runway: the phases timed from the first measured frame (starts beyond the
camera's range), on the supervisor alone and in linear-plant runs."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

import harness
from harness.flight.supervisor import Supervisor
from harness.interfaces import Phase
from harness.scenario.procedure import StopConfig
from harness.vision.detector import NotSeen, Why

from flight_states import SEEN, state

OUT = NotSeen(Why.OUT_OF_VIEW, "runway out of view")
TAU = 0.02


def waiting(**stop):
    return Supervisor(StopConfig(**stop), estimator_start_s=2.0, engage_s=3.0, runway_length_m=1000.0,
                      wait_for_runway=True)


def test_phases_are_timed_from_the_acquisition():
    sup = waiting()
    assert sup.phase_at(0.0, 0, state(), OUT) is Phase.ACQUIRING
    assert sup.phase_at(4.0, 200, state(), OUT) is Phase.ACQUIRING     # past engage_s: still waiting
    sup.acquire(5.0)
    sup.acquire(6.0)                                                  # only the first counts
    assert sup.events["acquired_t_s"] == 5.0
    assert sup.phase_at(5.0, 250, state(), SEEN) is Phase.OPEN_LOOP
    assert sup.phase_at(6.98, 349, state(), SEEN) is Phase.OPEN_LOOP
    assert sup.phase_at(7.0, 350, state(), SEEN) is Phase.ESTIMATING
    assert sup.phase_at(7.98, 399, state(), SEEN) is Phase.ESTIMATING
    assert sup.phase_at(8.0, 400, state(), SEEN) is Phase.MPC
    assert sup.events["engage_t_s"] == 8.0                             # the run's own time


def test_no_lost_runway_before_the_acquisition_and_the_engagement_after_it():
    sup = waiting(lost_frames=3)
    for k in range(400):                                             # 8 s without the runway
        sup.phase_at(k * TAU, k, state(), OUT)
        assert not sup.should_stop(k * TAU, False, state())
    sup.acquire(400 * TAU)
    for k in range(400, 550):                                        # engagement at 11 s
        sup.phase_at(k * TAU, k, state(), OUT)
        assert not sup.should_stop(k * TAU, False, state())
    stops = []
    for k in range(550, 553):
        sup.phase_at(k * TAU, k, state(), OUT)
        stops.append(sup.should_stop(k * TAU, False, state()))
    assert stops == [False, False, True]


def test_without_waiting_nothing_moves():
    sup = Supervisor(StopConfig(), estimator_start_s=2.0, engage_s=3.0, runway_length_m=1000.0)
    assert sup.origin_s == 0.0 and "acquired_t_s" not in sup.events
    assert sup.phase_at(0.0, 0, state(), OUT) is Phase.OPEN_LOOP


def _fly(**overrides):
    s = harness.load_scenario("linear-headwind5", overrides=overrides)
    return s, harness.run(s)


def test_a_run_seen_from_its_first_frame_flies_the_same_bytes():
    _, a = _fly(**{"stop.max_time_s": 3.5})
    _, b = _fly(**{"stop.max_time_s": 3.5, "start.wait_for_runway": True})
    assert b.summary["acquired_t_s"] == 0.0
    pd.testing.assert_frame_equal(a.timeseries, b.timeseries)
    assert "acquired_t_s" not in a.summary


@pytest.fixture(scope="module")
def far_run():
    # 320x240 from 900 m: the linear plant's camera first measures the runway seconds later;
    # every Observation the controller gets is recorded
    from harness.flight import loop

    seen = []

    class Recorded(loop.Observation):
        def __init__(self, **kw):
            super().__init__(**kw)
            seen.append((kw["k"], kw["t"], kw["phase"]))

    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(loop, "Observation", Recorded)
        s, run = _fly(**{"camera.width_px": 320, "camera.height_px": 240, "start.distance_m": 900,
                         "start.wait_for_runway": True, "stop.max_time_s": 9.5})
    return s, run, seen


def test_a_far_start_holds_trim_until_the_runway_is_measured(far_run):
    s, run, _ = far_run
    ts = run.timeseries
    first = int(np.flatnonzero(ts["detected"].to_numpy() == 1)[0])
    t_acq = float(ts["t"][first])
    assert first > 50 and run.summary["acquired_t_s"] == pytest.approx(t_acq)
    before = ts.iloc[:first]
    assert set(before["phase"]) == {"acquiring"}
    assert (before["elevator_deg"] == 0.0).all()
    assert before["est_C_w"].isna().all()
    # the excitation from the acquisition, then estimation and the MPC 2 s and 3 s after it
    ex = s.excitation.for_seed(s.seed)
    open_loop = ts[ts["phase"] == "open_loop"]
    assert open_loop.index[0] == first
    expected = [ex.elevator_deg_at(k * TAU) for k in range(len(open_loop))]
    np.testing.assert_allclose(open_loop["elevator_deg"], expected, atol=1e-12)
    for phase, delay_s in (("estimating", 2.0), ("mpc", 3.0)):
        assert float(ts["t"][ts["phase"] == phase].iloc[0]) == pytest.approx(t_acq + delay_s, abs=1e-9)
    assert run.summary["engage_t_s"] == pytest.approx(t_acq + 3.0, abs=1e-9)
    assert np.isfinite(ts["est_C_w"].iloc[-1])
    assert run.summary["interval_violations"] == 0


def test_the_controller_and_t_f_are_on_the_shifted_clock(far_run):
    s, run, seen = far_run
    ts = run.timeseries
    first = int(np.flatnonzero(ts["detected"].to_numpy() == 1)[0])
    mpc_k = ts["k"][ts["phase"] == "mpc"].to_numpy()
    # the controller's frames and times count from the acquisition: engagement at its 3 s
    assert [k for k, _, _ in seen] == list(mpc_k - first)
    assert seen[0][0] == 150 and seen[0][1] == pytest.approx(3.0, abs=1e-12)
    # the logged t_f is on the run's clock, as the true t_f (linear plant) is
    true_tf = run.summary["true_params"]["t_f"]
    assert run.summary["param_error"]["t_f"] < 0.1
    assert abs(ts["est_t_f"].iloc[-1] - true_tf) < abs(ts["est_t_f"].iloc[-1] - run.summary["acquired_t_s"] - true_tf)
