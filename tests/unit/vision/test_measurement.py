"""Measurement model: truth relations (eq. 12-14, exact pinhole form) checked
against the projection, interval_columns and violations."""

from __future__ import annotations

import math

import numpy as np
import pytest

from harness.vision.camera import Camera
from harness.vision.camera import CameraConfig
from harness.config import GlideSlopeConfig, Pose, RunwayConfig
from harness.vision.detector import Detector
from harness.vision.measurement import INTERVAL_COLUMNS, MeasurementModel, OutputTruth, interval_columns, violations

CC, RC, GS = CameraConfig(), RunwayConfig(), GlideSlopeConfig()
MM = MeasurementModel(CC, RC, GS)
CAM = Camera(CC, RC)


def test_y1_equals_phi_b_minus_gamma_with_zero_roll_yaw():
    """Eq. (12) holds exactly (tolerance 1e-12 rad) with zero roll, yaw and offset."""
    for d, th in ((250, 0.0), (800, 0.05), (90, -0.1)):
        t = MM.truth(Pose(-d, 0, d / 8.5, 0, th, 0))
        assert t.y1 == pytest.approx(t.phi_b - GS.gamma_r_rad, abs=1e-12)


def test_exact_width_ratio_relation():
    """Row widths w(v) are linear in tan(phi): w1/w2 = (tan phi1 + tan theta)/(tan phi2 + tan theta)
    (zero roll; holds with yaw and lateral offset); tolerance 1e-9 relative."""
    pose = Pose(-300, 3.0, 35, 0.0, 0.04, 0.015)
    t = MM.truth(pose, wbp_row=300)
    fy, cy = MM.fy, MM.cy
    phi_bp = math.atan((cy - 300) / fy)
    lhs = t.w_bp / t.w_e
    rhs = (math.tan(phi_bp) + math.tan(pose.pitch_rad)) / (math.tan(t.phi_e) + math.tan(pose.pitch_rad))
    assert lhs == pytest.approx(rhs, rel=1e-9)


def test_z_is_wb_cos_phi_b_with_zero_roll_yaw():
    """z = mu / d equals w_b cos(phi_b) exactly for zero roll, yaw and offset (1e-9 rel)."""
    t = MM.truth(Pose(-400, 0, 45, 0, -0.02, 0))
    assert t.z == pytest.approx(t.w_b * math.cos(t.phi_b), rel=1e-9)
    assert t.z == pytest.approx(MM.fx * RC.width_m / math.hypot(400, 45), rel=1e-12)


def test_measure_contains_truth_nominal():
    det = Detector(CC, RC)
    pose = Pose(-250, 1.0, 27, math.radians(1), math.radians(-2), math.radians(0.5))
    d = det.detect(CAM.render(pose))
    m = MM.measure(d)
    t = MM.truth(pose, wbp_row=d.wbp_row)
    assert violations(m, t) == []
    assert isinstance(t.outputs, OutputTruth)
    o = m.outputs
    assert o.y1_lo < t.y1 < o.y1_hi and o.y2_lo < t.y2 < o.y2_hi and o.z_lo < t.z < o.z_hi


def test_interval_columns_and_violations():
    pose = Pose(-250, 0, 27, 0, 0, 0)
    t = MM.truth(pose)
    row = interval_columns(None, t)
    assert tuple(row) == INTERVAL_COLUMNS
    assert row["detected"] == 0.0 and math.isnan(row["z_lo"]) and row["z_true"] == t.z
    d = Detector(CC, RC).detect(CAM.render(pose))
    m = MM.measure(d)
    t = MM.truth(pose, wbp_row=d.wbp_row)
    row = interval_columns(m, t)
    assert row["detected"] == 1.0 and all(np.isfinite(list(row.values())))
    from dataclasses import replace

    bad = replace(m, outputs=replace(m.outputs, z_lo=t.z + 1, z_hi=t.z + 2), wb_lo=t.w_b + 1, wb_hi=t.w_b + 2)
    assert violations(bad, t) == ["wb", "z"]
