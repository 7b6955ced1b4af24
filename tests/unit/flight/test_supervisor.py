"""Phases, outcomes and metrics from constructed states, detections and contacts."""

from __future__ import annotations

import math

import pytest

from harness.config import PARAM_KEYS
from harness.flight import metrics
from harness.flight.supervisor import Supervisor, contact_outcome
from harness.interfaces import Outcome, Phase
from harness.scenario.procedure import StopConfig
from harness.vision.detector import NotSeen, Why
from flight_states import state, SEEN  # noqa: F401  (shared with other tests)

STOP = StopConfig()            # hard landing above 2.6 m/s, crash above 5 m/s
RUNWAY_M = 1000.0


def contact(x=100.0, sink=0.5, parts=("main",)):
    return {"px_m": x, "vz_mps": -sink, "airspeed_mps": 30.0, "theta_rad": 0.05, "parts": list(parts)}


@pytest.mark.parametrize("kwargs, outcome", [
    ({}, Outcome.LANDED),
    ({"x": 0.0}, Outcome.LANDED),                       # on the threshold is on the runway
    ({"x": RUNWAY_M}, Outcome.LANDED),
    ({"sink": 2.6}, Outcome.LANDED),                    # the limit itself is not above it
    ({"sink": 2.61}, Outcome.HARD_LANDING),
    ({"sink": 5.0}, Outcome.HARD_LANDING),
    ({"sink": 5.01}, Outcome.CRASH),
    ({"x": -0.01}, Outcome.UNDERSHOOT),
    ({"x": -16.7, "sink": 4.9, "parts": ("nose",)}, Outcome.UNDERSHOOT),   # headwind5 under the paper's MPC
    ({"x": RUNWAY_M + 0.1}, Outcome.CRASH),
    ({"parts": ("nose",)}, Outcome.NOSE_FIRST),
    ({"parts": ("main", "nose")}, Outcome.LANDED),     # both in one physics step: main counts
    ({"parts": ("main", "structure")}, Outcome.CRASH),
    ({"x": -5.0, "parts": ("structure",)}, Outcome.CRASH),
])
def test_contact_outcomes_and_their_boundaries(kwargs, outcome):
    got, reason = contact_outcome(contact(**kwargs), STOP, RUNWAY_M)
    assert got is outcome, reason




BEYOND = NotSeen(Why.BEGINNING_BEYOND_WIDTH, "runway beginning not fully within image width")
OUT = NotSeen(Why.OUT_OF_VIEW, "runway out of view")


def supervisor(**stop):
    return Supervisor(StopConfig(**stop), estimator_start_s=2.0, engage_s=3.0, runway_length_m=RUNWAY_M)


def test_phases_follow_time_and_the_detectors_reason():
    sup = supervisor()
    assert sup.phase_at(0.0, 0, state(), SEEN) is Phase.OPEN_LOOP
    assert sup.phase_at(2.0, 100, state(), SEEN) is Phase.ESTIMATING
    # the same reason before engagement does not disengage
    assert sup.phase_at(2.9, 145, state(), BEYOND) is Phase.ESTIMATING
    assert sup.phase_at(3.0, 150, state(), SEEN) is Phase.MPC and sup.events["engage_t_s"] == 3.0
    assert sup.phase_at(3.02, 151, state(), OUT) is Phase.MPC            # another reason: still flying
    assert sup.phase_at(4.0, 200, state(x=-30.0, z=3.0), BEYOND) is Phase.DISENGAGED
    assert sup.events["disengage"] == {"px_m": -30.0, "pz_m": 3.0} and sup.events["disengage_k"] == 200
    assert sup.phase_at(4.02, 201, state(), SEEN) is Phase.DISENGAGED   # it stays disengaged
    sup.after_step(4.04, state(x=5.0, z=0.0, on_ground=True, parts=("main",)))
    assert sup.phase_at(4.04, 202, state(on_ground=True), SEEN) is Phase.GROUND


def test_lost_runway_counts_only_frames_the_controller_flies():
    sup = supervisor(lost_frames=3)
    for k in range(140, 150):                # before engagement: never lost
        sup.phase_at(k * 0.02, k, state(), OUT)
        assert not sup.should_stop(k * 0.02, False, state())
    for i, k in enumerate(range(150, 153)):
        sup.phase_at(k * 0.02, k, state(), OUT)
        stop = sup.should_stop(k * 0.02, False, state())
        assert stop == (i == 2)
    assert sup.outcome is Outcome.LOST_RUNWAY
    assert "never detected" in sup.events["outcome_reason"]


def test_the_frame_that_engages_counts_an_unseen_runway_whatever_its_rounding():
    """A frame a rounding short of engage_s is the MPC's (phase_at's tolerance), so its lost
    frame counts: the streak is the MPC frames', the same as should_stop's."""
    t = 3.0 - 1e-12
    for lost_frames in (1, 2):
        sup = supervisor(lost_frames=lost_frames)
        assert sup.phase_at(t, 150, state(), OUT) is Phase.MPC
        assert sup.should_stop(t, False, state()) == (lost_frames == 1)
    sup = supervisor(lost_frames=1)
    t = 3.0 - 1e-6                       # well before: not the MPC's
    assert sup.phase_at(t, 150, state(), OUT) is Phase.ESTIMATING
    assert not sup.should_stop(t, False, state())


def test_lost_runway_says_whether_the_runway_was_ever_seen():
    sup = supervisor(lost_frames=2)
    sup.phase_at(2.0, 100, state(), SEEN)
    sup.should_stop(2.0, True, state())
    for k in range(150, 152):
        sup.phase_at(k * 0.02, k, state(), OUT)
        sup.should_stop(k * 0.02, False, state())
    assert sup.outcome is Outcome.LOST_RUNWAY
    assert sup.events["outcome_reason"] == "no detection for 2 frames while the MPC flew"


def test_a_seen_frame_resets_the_lost_streak():
    sup = supervisor(lost_frames=2)
    for k, seen in zip(range(150, 156), (False, True, False, True, False, True)):
        sup.phase_at(k * 0.02, k, state(), SEEN if seen else OUT)
        assert not sup.should_stop(k * 0.02, seen, state())


def test_ground_contact_waits_ground_time_then_stops():
    sup = supervisor(ground_time_s=0.1)
    sup.after_step(5.0, state(x=50.0, z=0.0, on_ground=True, parts=("main",)))
    assert sup.outcome is None
    assert not sup.should_stop(5.0, True, state(on_ground=True))
    assert sup.outcome is Outcome.LANDED
    assert not sup.should_stop(5.08, True, state(on_ground=True))
    assert sup.should_stop(5.1, True, state(on_ground=True))


def test_structure_contact_ends_the_run_at_once():
    sup = supervisor()
    sup.after_step(5.0, state(x=50.0, z=0.0, on_ground=True, parts=("structure",)))
    assert sup.outcome is Outcome.CRASH
    assert sup.should_stop(5.0, True, state(on_ground=True))


def test_sinking_below_min_height_without_contact_is_a_crash():
    sup = supervisor(min_height_m=-1.0)
    assert not sup.should_stop(1.0, True, state(z=-0.99))
    assert sup.should_stop(1.0, True, state(z=-1.01)) and sup.outcome is Outcome.CRASH


def test_past_the_runway_in_the_air_and_the_time_limit_are_timeouts():
    sup = supervisor()
    assert sup.should_stop(9.0, True, state(x=RUNWAY_M + 1.0)) and sup.outcome is Outcome.TIMEOUT
    sup = supervisor(max_time_s=1.0)
    assert sup.max_frames(0.02) == 51
    sup.time_limit()
    assert sup.outcome is Outcome.TIMEOUT


# ------------------------------------------------------------------------ metrics

GAMMA = -math.atan(1 / 9)


def series(n=300, tau=0.02, theta_p=lambda t: 0.0):
    t = [k * tau for k in range(n)]
    cols = {"t": t, "theta_p_rad": [theta_p(x) for x in t], "detected": [1] * n}
    for q in metrics.INTERVAL_QUANTITIES:
        cols[f"{q}_lo"], cols[f"{q}_hi"], cols[f"{q}_true"] = [0.0] * n, [1.0] * n, [0.5] * n
    for key in ("est_cost", *(f"est_{k}" for k in PARAM_KEYS)):
        cols[key] = [float("nan")] * n
    return cols


def events(**kw):
    ev = {"engage_t_s": 1.0, "disengage_t_s": None, "disengage": None, "contact": None,
          "outcome": Outcome.LANDED, "outcome_reason": ""}
    ev.update(kw)
    return ev


def test_glide_slope_error_is_scored_from_engagement_plus_two_seconds():
    # a 1 deg error only before engage + 2 s (t < 3 s): not counted
    cols = series(theta_p=lambda t: math.radians(1.0) if t < 3.0 - 1e-9 else math.radians(0.25))
    m = metrics.run_metrics(cols, events(), engage_s=1.0, gamma_r_rad=GAMMA)
    assert m["gs_error_max_deg"] == pytest.approx(0.25) and m["gs_error_rms_deg"] == pytest.approx(0.25)


def test_glide_slope_window_ends_at_disengagement():
    cols = series(theta_p=lambda t: math.radians(2.0) if t > 4.0 + 1e-9 else 0.0)
    m = metrics.run_metrics(cols, events(disengage_t_s=4.0), engage_s=1.0, gamma_r_rad=GAMMA)
    assert m["gs_error_max_deg"] == 0.0


def test_height_error_at_disengagement_has_the_sign_of_height_above_the_slope():
    ev = events(disengage_t_s=4.0, disengage={"px_m": -90.0, "pz_m": 10.5})
    m = metrics.run_metrics(series(), ev, engage_s=1.0, gamma_r_rad=GAMMA)
    assert m["height_error_at_disengage_m"] == pytest.approx(0.5)        # 90 / 9 = 10 m on the slope
    assert m["x_at_disengage_m"] == -90.0


def test_contact_metrics_and_first_contact():
    ev = events(contact={"px_m": 120.0, "vz_mps": -0.8, "airspeed_mps": 28.0, "theta_rad": 0.1,
                         "parts": ["nose", "main"]})
    m = metrics.run_metrics(series(), ev, engage_s=1.0, gamma_r_rad=GAMMA)
    assert (m["touchdown_x_m"], m["touchdown_sink_mps"], m["first_contact"]) == (120.0, 0.8, "main")
    assert m["touchdown_pitch_deg"] == pytest.approx(math.degrees(0.1))


def test_interval_violations_count_frames_whose_truth_is_outside():
    cols = series(n=10)
    cols["y1_true"] = [0.5] * 7 + [1.5, -0.1, 0.5]          # two frames outside [0, 1]
    cols["theta_true"] = [0.5] * 9 + [1.01]                  # and a third, on another quantity
    cols["detected"] = [1] * 9 + [1]
    m = metrics.run_metrics(cols, events(), engage_s=1.0, gamma_r_rad=GAMMA)
    assert m["interval_violations"] == 3 and m["detected_frames"] == 10
    cols["detected"] = [1] * 7 + [0, 0, 0]                   # undetected frames are not checked
    assert metrics.run_metrics(cols, events(), engage_s=1.0, gamma_r_rad=GAMMA)["interval_violations"] == 0
