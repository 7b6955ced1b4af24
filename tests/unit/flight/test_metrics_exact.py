"""Every summary metric of constructed runs, key by key, against values worked out by hand;
the supervisor's events and reasons word for word (they are what summary.json and the
README's tables show)."""

from __future__ import annotations

import math

import pytest

from harness.config import PARAM_KEYS, PlantState, Pose
from harness.flight import metrics
from harness.flight.supervisor import Supervisor, contact_outcome
from harness.interfaces import Outcome, Phase
from harness.scenario.procedure import ExcitationConfig, ExcitationStep, StopConfig
from harness.errors import SettingsError
from harness.vision.detector import NotSeen, Why

GAMMA = -math.atan(1 / 9)
NAN = float("nan")


def columns(n=5, detected=(1, 1, 0, 1, 1), theta_p=(0.0, 0.01, -0.02, 0.03, 0.0), params=True):
    """n frames at t = 0, 1, ..., n - 1 s (engagement at 0 puts the window from 2 s on)."""
    cols = {"t": [float(k) for k in range(n)], "theta_p_rad": list(theta_p), "detected": list(detected)}
    for i, q in enumerate(metrics.INTERVAL_QUANTITIES[:10]):
        cols[f"{q}_lo"] = [0.0] * n
        cols[f"{q}_hi"] = [1.0 + i] * n              # width 1 + i on every detected frame
        cols[f"{q}_true"] = [0.5] * n
    for j, key in enumerate(PARAM_KEYS):
        cols[f"est_{key}"] = [NAN] * (n - 1) + ([float(j + 1)] if params else [NAN])
    cols["est_cost"] = [NAN] * (n - 1) + ([7.5] if params else [NAN])
    return cols


def test_every_metric_of_a_landed_run():
    ev = {"engage_t_s": 0.0, "disengage_t_s": 3.0, "disengage_k": 3, "disengage": {"px_m": -90.0, "pz_m": 9.0},
          "contact_t_s": 4.5, "contact": {"px_m": 12.5, "vz_mps": -0.75, "airspeed_mps": 30.0, "theta_rad": 0.1,
                                          "parts": ["main", "nose"]},
          "outcome": Outcome.LANDED, "outcome_reason": "main gear first"}
    true = {k: float(j + 1) * 2.0 for j, k in enumerate(PARAM_KEYS)}
    true["C_w"] = 0.0
    m = metrics.run_metrics(columns(), ev, engage_s=99.0, gamma_r_rad=GAMMA, true_params=true)
    # the window is t in [2, 3]: theta_p -0.02 and 0.03 rad
    rms = math.degrees(math.sqrt((0.02**2 + 0.03**2) / 2))
    expected = {
        "outcome": "landed", "outcome_reason": "main gear first", "frames": 5, "t_end_s": 4.0,
        "engage_t_s": 0.0, "disengage_t_s": 3.0,
        "gs_error_rms_deg": pytest.approx(rms, rel=1e-12), "gs_error_max_deg": pytest.approx(math.degrees(0.03)),
        "height_error_at_disengage_m": pytest.approx(-1.0), "x_at_disengage_m": -90.0,
        "touchdown_x_m": 12.5, "touchdown_sink_mps": 0.75, "touchdown_airspeed_mps": 30.0,
        "touchdown_pitch_deg": pytest.approx(math.degrees(0.1)), "touchdown_on_runway": True, "first_contact": "main",
        "interval_violations": 0, "detected_frames": 4,
        "mean_interval_width": {q: pytest.approx(1.0 + i) for i, q in enumerate(metrics.INTERVAL_QUANTITIES[:10])},
        "final_params": {k: float(j + 1) for j, k in enumerate(PARAM_KEYS)}, "final_cost": 7.5,
        "true_params": true,
        "param_error": {**{k: pytest.approx(0.5) for k in PARAM_KEYS[:-1]}, "C_w": None},
    }
    assert m == expected


def test_a_run_without_contact_estimate_or_outcome():
    ev = {"engage_t_s": None, "disengage_t_s": None, "disengage": None, "contact": None, "outcome": None,
          "outcome_reason": ""}
    cols = columns(params=False, theta_p=(0.0, 0.0, 0.2, 0.1, NAN))
    m = metrics.run_metrics(cols, ev, engage_s=1.0, gamma_r_rad=GAMMA, true_params={"t_f": 1.0})
    assert m["outcome"] == "timeout" and m["engage_t_s"] is None and m["disengage_t_s"] is None
    # engagement falls back to engage_s = 1: window from 3 s to the end, NaN dropped
    assert m["gs_error_max_deg"] == pytest.approx(math.degrees(0.1)) and m["gs_error_rms_deg"] == pytest.approx(
        math.degrees(0.1))
    for key in ("height_error_at_disengage_m", "x_at_disengage_m", "touchdown_x_m", "touchdown_sink_mps",
                "touchdown_airspeed_mps", "touchdown_pitch_deg", "touchdown_on_runway", "first_contact",
                "final_params", "final_cost", "param_error"):
        assert m[key] is None, key
    assert m["true_params"] == {"t_f": 1.0}


def test_an_empty_run_and_an_empty_window():
    cols = {k: [] for k in columns()}
    ev = {"engage_t_s": None, "disengage_t_s": None, "disengage": None, "contact": None, "outcome": None,
          "outcome_reason": ""}
    m = metrics.run_metrics(cols, ev, engage_s=1.0, gamma_r_rad=GAMMA)
    assert (m["frames"], m["t_end_s"], m["gs_error_rms_deg"], m["final_params"]) == (0, 0.0, None, None)
    assert "true_params" not in m and "param_error" not in m
    assert m["mean_interval_width"] == {q: None for q in metrics.INTERVAL_QUANTITIES[:10]}


@pytest.mark.parametrize("parts, first", [(["structure"], "structure"), (["main", "structure"], "structure"),
                                          (["nose"], "nose"), (["main"], "main"), (["nose", "main"], "main")])
def test_first_contact_names_the_part_that_classifies(parts, first):
    assert metrics._first_contact(parts) == first


def test_short_of_the_runway_is_not_on_it():
    ev = {"engage_t_s": 0.0, "disengage_t_s": None, "disengage": None, "outcome": Outcome.UNDERSHOOT,
          "outcome_reason": "", "contact": {"px_m": -0.01, "vz_mps": -1.0, "airspeed_mps": 30.0, "theta_rad": 0.0,
                                            "parts": ["main"]}}
    assert metrics.run_metrics(columns(), ev, engage_s=0.0, gamma_r_rad=GAMMA)["touchdown_on_runway"] is False


def test_blank_cells_read_as_missing():
    assert math.isnan(metrics._array({"a": [None]}, "a")[0]) and math.isnan(metrics._array({"a": [""]}, "a")[0])
    assert metrics._array({"a": [0, 2.5]}, "a").tolist() == [0.0, 2.5]


def test_soundness_checks_a_frame_only_where_lo_and_truth_are_finite():
    cols = columns(detected=(1, 1, 1, 1, 1))
    cols["y1_true"] = [0.5, NAN, 50.0, 0.5, 0.5]         # frame 2 misses; NaN truth is not judged
    cols["z_lo"] = [0.0, 0.0, 0.0, NAN, 0.0]
    cols["z_true"] = [0.5, 0.5, 0.5, -9.0, 0.5]           # no lower bound: not judged
    cols["h_lo"], cols["h_hi"], cols["h_true"] = [0.0] * 5, [1.0] * 5, [0.5, 0.5, 0.5, 0.5, 2.0]
    cols["detected"] = [1, 1, 1, 1, 0]                    # the height bound counts on every frame
    v, det, widths = metrics.soundness(cols)
    assert (v, det) == (2, 4) and widths["h"] == 1.0


def timing(render, detect, measure, estimate, control, physics=None):
    cols = {"render": render, "detect": detect, "measure": measure, "estimate": estimate, "control": control}
    if physics is not None:
        cols["physics"] = physics
    return cols


def test_frame_cost_ratio_is_compute_p99_over_image_p50_on_the_full_pipeline_frames():
    # frame 0 is open loop (left out); frames 1-3 run everything; physics is not compute
    cols = timing(render=[9.0, 1.0, 1.0, 2.0], detect=[9.0, 2.0, 2.0, 2.0], measure=[9.0, 1.0, 1.0, 2.0],
                  estimate=[0.0, 6.0, 10.0, 14.0], control=[0.0, 0.0, 2.0, 4.0], physics=[50.0] * 4)
    phase = ["open_loop", "estimating", "mpc", "mpc"]
    # compute 10, 16, 24: p99 = 16 + 0.98 * 8; image 4, 4, 6: p50 = 4
    assert metrics.frame_cost_ratio_p99(cols, phase) == pytest.approx((16.0 + 0.98 * 8.0) / 4.0, rel=1e-12)


def test_frame_cost_ratio_over_every_frame_without_estimation_and_missing_cells_as_zero():
    cols = timing(render=["1.0", "1.0"], detect=["1.0", "1.0"], measure=["1.0", None], estimate=["0.0", ""],
                  control=["3.0", "1.0"])
    # compute 6, 3 (the blank cells count 0); image 3, 2: p50 2.5
    assert metrics.frame_cost_ratio_p99(cols, ["open_loop", "flare"]) == pytest.approx(
        (3.0 + 0.99 * 3.0) / 2.5, rel=1e-12)


def test_frame_cost_ratio_is_none_without_frames_or_image_time():
    assert metrics.frame_cost_ratio_p99(timing([], [], [], [], []), []) is None
    assert metrics.frame_cost_ratio_p99(timing([0.0], [0.0], [0.0], [1.0], [1.0]), ["mpc"]) is None


# -------------------------------------------------------------------- supervisor

def state(x=-200.0, z=22.0, on_ground=False, parts=(), vz=-0.5, airspeed=33.0, theta=0.04):
    return PlantState(t_s=0.0, px_m=x, pz_m=z, vx_mps=31.0, vz_mps=vz, theta_rad=theta, q_radps=0.0,
                      airspeed_mps=airspeed, alpha_rad=0.05, camera=Pose(x + 1.9, 0.0, z, 0.0, 0.0, 0.0),
                      on_ground=on_ground, contact_parts=parts)


def test_events_of_a_whole_run_word_for_word():
    sup = Supervisor(StopConfig(), estimator_start_s=2.0, engage_s=3.0, runway_length_m=1000.0, flare=True)
    assert sup.phase is Phase.OPEN_LOOP and sup.lost_streak == 0 and sup.flare is True and sup.outcome is None
    assert sup.events == {"engage_t_s": None, "disengage_t_s": None, "disengage_k": None, "disengage": None,
                          "contact_t_s": None, "contact": None, "outcome": None, "outcome_reason": ""}
    sup.phase_at(3.0, 150, state(), object())
    beyond = NotSeen(Why.BEGINNING_BEYOND_WIDTH, "")
    assert sup.phase_at(5.0, 250, state(x=-40.0, z=4.0), beyond) is Phase.FLARE
    sup.after_step(6.0, state(x=20.0, z=0.0, on_ground=True, parts=("main",), vz=-0.6, airspeed=29.0, theta=0.15))
    sup.should_stop(6.0, False, state(on_ground=True))
    assert sup.events == {
        "engage_t_s": 3.0, "disengage_t_s": 5.0, "disengage_k": 250, "disengage": {"px_m": -40.0, "pz_m": 4.0},
        "contact_t_s": 6.0, "contact": {"px_m": 20.0, "vz_mps": -0.6, "airspeed_mps": 29.0, "theta_rad": 0.15,
                                        "parts": ["main"]},
        "outcome": Outcome.LANDED, "outcome_reason": "main gear first, 20.0 m past the threshold, sink 0.60 m/s"}


def test_the_flare_takes_over_from_the_controller():
    sup = Supervisor(StopConfig(), 2.0, 3.0, 1000.0, flare=True)
    sup.phase_at(3.0, 150, state(), object())
    assert sup.start_flare(3.5, 175, state(x=-60.0, z=6.0)) is Phase.FLARE and sup.phase is Phase.FLARE
    assert (sup.events["disengage_t_s"], sup.events["disengage_k"]) == (3.5, 175)
    assert sup.phase_at(3.52, 176, state(), object()) is Phase.FLARE


def test_without_a_flare_disengagement_holds():
    sup = Supervisor(StopConfig(), 2.0, 3.0, 1000.0)
    assert sup.flare is False
    sup.phase_at(3.0, 150, state(), object())
    assert sup.phase_at(4.0, 200, state(), NotSeen(Why.BEGINNING_BEYOND_WIDTH, "")) is Phase.DISENGAGED


@pytest.mark.parametrize("kw, reason", [
    ({"parts": ["structure"]}, "structure touched the ground (structure at first contact)"),
    ({"vz_mps": -5.5}, "sink rate 5.50 m/s at contact"),
    ({"px_m": -3.25}, "first contact 3.2 m short of the runway"),
    ({"px_m": 1012.0}, "first contact 12.0 m past the runway's end"),
    ({"parts": ["nose"]}, "the nose gear touched before the main gear"),
    ({"vz_mps": -3.0}, "sink rate 3.00 m/s at contact"),
])
def test_contact_reasons_word_for_word(kw, reason):
    c = {"px_m": 100.0, "vz_mps": -0.5, "parts": ["main"], **kw}
    assert contact_outcome(c, StopConfig(), 1000.0)[1] == reason


def test_other_endings_word_for_word():
    sup = Supervisor(StopConfig(lost_frames=1), 2.0, 3.0, 1000.0)
    sup.phase_at(3.0, 150, state(), object())
    assert sup.should_stop(3.0, False, state())
    assert sup.events["outcome_reason"] == ("no detection for 1 frames while the MPC flew"
                                            " (the runway was never detected: beyond the camera's range)")
    sup = Supervisor(StopConfig(), 2.0, 3.0, 1000.0)
    sup.should_stop(1.0, True, state(z=-1.5))
    assert (sup.outcome, sup.events["outcome_reason"]) == (Outcome.CRASH, "height -1.50 m without gear contact")
    sup = Supervisor(StopConfig(), 2.0, 3.0, 1000.0)
    sup.should_stop(9.0, True, state(x=1000.5))
    assert sup.events["outcome_reason"] == "flew past the runway's end"
    sup = Supervisor(StopConfig(), 2.0, 3.0, 1000.0)
    sup.time_limit()
    assert (sup.outcome, sup.events["outcome_reason"]) == (Outcome.TIMEOUT, "max_time_s reached")
    sup.events["outcome"] = Outcome.LANDED
    sup.time_limit()                                      # an outcome already decided stands
    assert sup.outcome is Outcome.LANDED


def test_a_later_contact_does_not_replace_the_first():
    sup = Supervisor(StopConfig(), 2.0, 3.0, 1000.0)
    sup.after_step(5.0, state(x=10.0, on_ground=True, parts=("main",)))
    sup.after_step(5.02, state(x=11.0, on_ground=True, parts=("main", "structure")))
    assert sup.events["contact_t_s"] == 5.0 and sup.events["contact"]["px_m"] == 10.0 and sup.outcome is None
    sup.after_step(5.04, state(x=11.0, on_ground=False))
    assert sup.events["contact_t_s"] == 5.0


# -------------------------------------------------------------------- excitation

def test_the_default_excitation_is_the_papers_step_sequence():
    steps = [(s.t_s, s.elevator_deg) for s in ExcitationConfig().steps]
    assert steps == [(0.0, 4.0), (0.6, 0.0), (1.2, 3.0), (1.8, -1.0), (2.4, 1.0)]


def test_excitation_holds_each_step_from_its_time_and_scales():
    ex = ExcitationConfig(steps=(ExcitationStep(0.5, 2.0), ExcitationStep(1.0, -1.0)), amplitude_scale=1.5)
    assert [ex.elevator_deg_at(t) for t in (0.0, 0.5 - 1e-12, 0.5, 0.99, 1.0, 5.0)] == [0.0, 3.0, 3.0, 3.0, -1.5, -1.5]
    assert ExcitationConfig(steps=()).elevator_deg_at(3.0) == 0.0


def test_excitation_times_must_not_go_back():
    with pytest.raises(SettingsError) as exc:
        ExcitationConfig(steps=(ExcitationStep(1.0, 1.0), ExcitationStep(0.5, 0.0)))
    assert exc.value.problems == ["steps: times must be non-decreasing, got [1.0, 0.5]"]
    ExcitationConfig(steps=(ExcitationStep(1.0, 1.0), ExcitationStep(1.0, 0.0)))    # equal times are fine


# ------------------------------------------------------------ boundaries (mutation survivors)

def test_window_runs_to_the_last_frame_without_disengagement():
    cols = columns(theta_p=(0.0, 0.0, 0.0, 0.0, 0.05))
    ev = {"engage_t_s": 0.0, "disengage_t_s": None, "disengage": None, "contact": None, "outcome": None,
          "outcome_reason": ""}
    assert metrics.run_metrics(cols, ev, engage_s=0.0, gamma_r_rad=GAMMA)["gs_error_max_deg"] == pytest.approx(
        math.degrees(0.05))


def test_truth_on_an_interval_end_is_inside_and_widths_are_hi_minus_lo():
    cols = columns(detected=(1, 1, 1, 1, 1))
    cols["y1_lo"], cols["y1_hi"], cols["y1_true"] = [2.0] * 5, [3.0] * 5, [2.0, 3.0, 2.5, 2.0, 3.0]
    v, _, widths = metrics.soundness(cols)
    assert v == 0 and widths["y1"] == pytest.approx(1.0)


def test_a_missing_quantity_does_not_stop_the_others_being_checked():
    cols = columns(detected=(1, 1, 1, 1, 1))
    for s in ("lo", "hi", "true"):
        del cols[f"wbp_{s}"]
    cols["z_true"] = [0.5, 0.5, 99.0, 0.5, 0.5]
    v, _, widths = metrics.soundness(cols)
    assert v == 1 and "wbp" not in widths and "z" in widths


def test_contact_on_the_threshold_is_on_the_runway():
    for x in (0.0, 0.5):
        ev = {"engage_t_s": 0.0, "disengage_t_s": None, "disengage": None, "outcome": Outcome.LANDED,
              "outcome_reason": "", "contact": {"px_m": x, "vz_mps": -1.0, "airspeed_mps": 30.0, "theta_rad": 0.0,
                                                "parts": ["main"]}}
        assert metrics.run_metrics(columns(), ev, engage_s=0.0, gamma_r_rad=GAMMA)["touchdown_on_runway"] is True


def test_structure_reason_lists_every_part():
    c = {"px_m": 100.0, "vz_mps": -0.5, "parts": ["main", "structure"]}
    assert contact_outcome(c, StopConfig(), 1000.0)[1] == "structure touched the ground (main+structure at first contact)"


def test_on_the_ground_is_ground_before_the_contact_is_recorded():
    sup = Supervisor(StopConfig(), 2.0, 3.0, 1000.0)
    assert sup.phase_at(4.0, 200, state(on_ground=True), object()) is Phase.GROUND


def test_exactly_at_min_height_and_at_the_runway_end_the_run_goes_on():
    sup = Supervisor(StopConfig(min_height_m=-1.0), 2.0, 3.0, 1000.0)
    assert not sup.should_stop(1.0, True, state(z=-1.0))
    assert not sup.should_stop(1.0, True, state(x=1000.0))
    assert sup.outcome is None
