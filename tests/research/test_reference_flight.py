"""The true-state reference over a sweep's points (research/reference_flight.py):
which points it flies and how it splits each estimator's rate, with the flights stubbed."""

from __future__ import annotations

import csv

from research import reference_flight as rf

HEAD = ["run_id", "estimator.kind", "wind.headwind_mps", "start.distance_m", "weight_lb",
        "wind.turbulence.enabled", "wind.turbulence.severity", "wind.turbulence.wind_at_20ft_mps",
        "camera.width_px", "detected_frames", "outcome", "outcome_reason"]


def _write(tmp_path, rows):
    with open(tmp_path / "summary.csv", "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(HEAD)
        w.writerows(rows)


def test_overrides_turn_csv_booleans_into_yaml_and_drop_unused_turbulence():
    on = {"wind.headwind_mps": "2.5", "wind.turbulence.enabled": "1", "wind.turbulence.severity": "1"}
    off = {"start.distance_m": "700.0", "wind.turbulence.enabled": "0", "wind.turbulence.severity": "0",
           "weight_lb": ""}
    assert rf._overrides(on) == ["wind.headwind_mps=2.5", "wind.turbulence.enabled=true", "wind.turbulence.severity=1"]
    assert rf._overrides(off) == ["start.distance_m=700.0", "wind.turbulence.enabled=false"]


def test_envelope_flies_each_point_once_and_splits_the_rates(tmp_path, monkeypatch):
    flown = []

    def fake_track(overrides):
        flown.append(tuple(overrides))
        far = "start.distance_m=1500" in overrides
        return {"outcome": "undershoot" if far else "landed", "x_m": -50.0 if far else 40.0, "sink_mps": 0.6}

    monkeypatch.setattr(rf, "track", fake_track)
    near = ["2.5", "300", "2400", "0", "0", "0.0"]
    far = ["2.5", "1500", "2400", "0", "0", "0.0"]
    _write(tmp_path, [
        ["a", "quantized", *near, "320", "900", "landed", "ok"],
        ["b", "oracle", *near, "320", "900", "hard_landing", "sink"],
        ["c", "quantized", *far, "640", "800", "lost_runway", "lost"],
        ["d", "oracle", *far, "640", "800", "undershoot", "short"],
        ["e", "quantized", *near, "320", "0", "lost_runway", "never seen"],
    ])
    text = rf.envelope(tmp_path)
    assert len(flown) == 2                                   # a point per (wind, distance, weight, turbulence)
    # all runs, flyable, beyond the reference, beyond the camera
    assert "| quantized | 1/3 = 0.33 [0.06, 0.79] | 1/1 = 1.00 [0.21, 1.00] | 0/1 = 0.00 [0.00, 0.79] " \
           "| 0/1 = 0.00 [0.00, 0.79] |" in text
    assert "| oracle | 0/2 = 0.00 [0.00, 0.66] | 0/1 = 0.00 [0.00, 0.79] | 0/1 = 0.00 [0.00, 0.79] | – |" in text
    assert "oracle: " in text and "hard_landing (sink)" in text             # a flyable miss is listed
    lines = (tmp_path / "reference.csv").read_text().splitlines()
    assert lines[0].endswith("reference_outcome,reference_x_m,reference_sink_mps") and len(lines) == 3
    assert (tmp_path / "reference.md").read_text() == text


def test_make_report_adds_the_reference_split_to_the_landing_envelope(tmp_path, monkeypatch):
    from types import SimpleNamespace

    from harness.sweep import execute as sw
    from research import make_report

    assert "envelope-landing" in dict(make_report.SWEEPS)
    plan = sw.plan_sweep(make_report.REPO / "scenarios" / "sweeps" / "envelope-landing.yaml")
    rows = [{"run_id": p.run_id, "status": "ok", "outcome": "landed", "error": ""} for p in plan.points]
    seen = []
    monkeypatch.setattr(rf, "envelope", lambda out: seen.append(out) or "# title\n\n| reference | table |\n")
    lines = make_report.envelope_landing_lines(SimpleNamespace(rows=rows), tmp_path)
    assert seen == [tmp_path]
    assert lines[-2:] == ["| reference | table |", ""] and "# title" not in lines
    assert any(line.startswith("| estimator | runs | landed |") for line in lines)


def test_approach_power_lands_where_the_power_off_glide_falls_short():
    """headwind5 from 1,500 m: the true-state reference undershoots power-off (by hundreds of
    metres) and lands with the throttle trimmed for the slope, the lateral axis tracking the
    centre line (the vision law on the true state). The wing leveler and heading hold alone
    (true_state_hold) holds the heading, not the track: under power the aircraft drifts
    across the runway (11.9 m at contact from 1,500 m) and runs off its edge."""
    from research.reference_flight import track

    idle = track(["start.distance_m=1500"])
    trim = track(["start.distance_m=1500", "plant.power=trim", "lateral.kind=vision"])
    assert idle["outcome"] == "undershoot" and idle["x_m"] < -100
    assert trim["outcome"] == "landed" and abs(trim["y_m"]) < 2.0
    held = track(["start.distance_m=1500", "plant.power=trim"])
    assert held["outcome"] == "runway_excursion" and held["y_m"] > 5.0
