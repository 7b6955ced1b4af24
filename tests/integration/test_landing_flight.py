"""Whole flights of the landing work: the headline run and the true-state
reference flights that show the envelope's physical edge. Kept apart from the unit tests
of tests/unit/control/test_landing.py so that mutation testing (make mutate) can leave these out."""

from __future__ import annotations

import numpy as np

import harness


def test_headwind5_lands_on_the_camera_alone():
    """The headline (the landing goals at the paper's point), on the quantized estimator."""
    run = harness.run(harness.load_scenario("headwind5"))
    s, ts = run.summary, run.timeseries
    assert s["outcome"] == "landed" and s["first_contact"] == "main", s["outcome_reason"]
    assert s["touchdown_sink_mps"] <= 1.0
    assert 0.0 <= s["touchdown_pitch_deg"] <= 12.0 and 0.0 <= s["touchdown_x_m"] <= 450.0
    assert s["gs_error_max_deg"] <= 0.5 and abs(s["height_error_at_disengage_m"]) <= 0.5
    assert s["interval_violations"] == 0
    assert "h_lo" in ts.columns and ts["h_lo"].notna().sum() > 50     # the flare's height bound logged
    mpc = ts[ts["phase"] == "mpc"]["elevator_deg"].to_numpy()
    assert np.abs(np.diff(mpc)).sum() <= 438.0 / 4                   # a quarter of the paper MPC's chatter
    assert (ts["phase"] == "flare").any()


def test_true_state_reference_shows_where_the_slope_cannot_be_flown():
    """The envelope's physical edge (not vision): a true-state tracker and flare lands the
    paper's 250 m approach but not 1000 m in the same 5 m/s headwind, where the power-off
    glide's ground ratio (at most about 7.8) cannot hold 1:9; from 1000 m in calm air it lands."""
    from research.reference_flight import glide, track

    assert track([])["x_m"] > 0
    assert track(["start.distance_m=1000"])["x_m"] < -100
    assert track(["start.distance_m=1000", "wind.headwind_mps=0"])["x_m"] > 0
    (steady,) = glide(2405, 5.0, [36.0])
    assert steady["ground_ratio"] < 9.0 < steady["air_ratio"] + 1.0


def test_true_state_reference_flies_the_scenarios_flare_with_warm_filters():
    """The reference steps its flare every frame, as a run does: the schedule's time constant
    matters (before, the flare's filters started cold at take-over, the schedule began at
    zero sink and tau_s changed nothing) and ``flare.*`` overrides reach it in any order."""
    from research.reference_flight import track

    quick, slow = track(["flare.tau_s=1"]), track(["flare.tau_s=4"])
    assert quick["flare_start"]["x_m"] == slow["flare_start"]["x_m"]      # the same approach
    assert slow["x_m"] > quick["x_m"] + 20.0 and slow["sink_mps"] < quick["sink_mps"]
    assert track(["flare.height_m=4", "flare.kind=exp_sink"])["flare_start"]["x_m"] > slow["flare_start"]["x_m"]
