"""Paper mode: the shipped paper scenarios hold the paper's own choices, whatever the
defaults, and the linear one flies them (sound intervals, H = 150 every frame)."""

from __future__ import annotations

import harness


def test_headwind5_paper_holds_every_paper_choice():
    s = harness.load_scenario("headwind5-paper")
    assert s.plant.kind == "jsbsim" and s.plant.settings.ground_effect is False
    assert s.aircraft.name == "c172p-cg" and s.aircraft.camera_offset_x_m == 0.0 == s.aircraft.camera_offset_z_m
    assert s.measurement.theta_rows == "two"
    est = s.estimator
    assert (est.kind, est.settings.weighting, est.settings.window, est.settings.iterations, est.start_s) == (
        "quantized", "none", "all", 2, 2.0)
    ctl = s.controller
    assert (ctl.kind, ctl.settings.terminal, ctl.settings.horizon, ctl.settings.horizon_shrink) == (
        "paper_mpc", "hard", 150, False)
    assert (ctl.engage_s, ctl.elevator_limit_deg, s.flare.kind) == (3.0, 12.0, "none")
    assert (s.wind.headwind_mps, s.start.distance_m, s.start.airspeed_mps, s.weight_lb) == (5.0, 250.0, 36.0, 2405.0)
    # the harness's defaults stay as they were
    d = harness.load_scenario("headwind5-paper-mpc")
    assert (d.measurement.theta_rows, d.controller.settings.horizon_shrink, d.plant.settings.ground_effect,
            d.aircraft.camera_offset_x_m, d.estimator.settings.weighting) == ("all", True, True, 1.9, "interval")


def test_linear_paper_mode_flies_sound_with_a_fixed_horizon():
    s = harness.load_scenario("linear-headwind5-paper", overrides={"stop.max_time_s": 4.0})
    assert s.plant.kind == "linear" and s.measurement.theta_rows == "two"
    run = harness.run(s)
    assert run.summary["interval_violations"] == 0
    stats = run.summary["controller_stats"]
    assert stats["steps"] > 0 and stats["horizon_shrunk"] == 0
    assert run.summary["mean_interval_width"]["theta"] > 3 * 0.0013   # the two-row bound, not all rows'
