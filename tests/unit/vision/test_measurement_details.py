"""Measurement-model details mutation testing found untested: the row of w_b'
is carried to the Measurement (the truth of w_b' is taken at that row), a
truth exactly on an interval's end is inside it, and interval squaring of an
interval that straddles 0."""

from __future__ import annotations

from dataclasses import replace

import pytest

from harness.vision.camera import CameraConfig
from harness.config import GlideSlopeConfig, Pose, RunwayConfig
from harness.vision import measurement as meas
from harness.vision.camera import Camera
from harness.vision.detector import Detector
from harness.vision.measurement import MeasurementModel, violations

CC, RC = CameraConfig(), RunwayConfig()
MM = MeasurementModel(CC, RC, GlideSlopeConfig())


def _measured(pose):
    d = Detector(CC, RC).detect(Camera(CC, RC).render(pose))
    return d, MM.measure(d)


def test_wbp_row_is_the_detections():
    d, m = _measured(Pose(-150, 0.5, 17, 0.0, 0.01, 0.0))
    assert m.wbp_row == d.wbp_row >= 0


def test_truth_on_an_interval_end_is_inside():
    pose = Pose(-150, 0.5, 17, 0.0, 0.01, 0.0)
    d, m = _measured(pose)
    t = MM.truth(pose, wbp_row=d.wbp_row)
    assert violations(m, t) == []
    at_lo = replace(m, wb_lo=t.w_b, outputs=replace(m.outputs, z_lo=t.z))
    at_hi = replace(m, wb_hi=t.w_b, outputs=replace(m.outputs, z_hi=t.z))
    assert violations(at_lo, t) == [] and violations(at_hi, t) == []


def test_interval_square_straddling_zero():
    assert meas._sq((-3.0, 2.0)) == (0.0, 9.0)
    assert meas._sq((-2.0, 3.0)) == (0.0, 9.0)
    assert meas._sq((-3.0, -2.0)) == (4.0, 9.0)
    assert meas._scale((1.0, 2.0), 0.5) == (0.5, 1.0)
    assert meas._scale((1.0, 2.0), -0.5) == (-1.0, -0.5)


def test_two_row_theta_contains_the_truth():
    """The eq. (13) comparison bound (two rows only) is sound too, and about 10x wider."""
    for pose in (Pose(-150, 0.5, 17, 0.0, 0.01, 0.0), Pose(-80, -1.0, 9, 0.01, -0.05, 0.005)):
        d = Detector(CC, RC).detect(Camera(CC, RC).render(pose))
        m = MM.measure(d, two_row=True)
        t = MM.truth(pose, wbp_row=d.wbp_row)
        assert m.theta2_lo <= t.theta <= m.theta2_hi
        assert m.theta_hi - m.theta_lo <= m.theta2_hi - m.theta2_lo < 0.2


def test_theta_rows_two_puts_the_two_row_bound_in_y2():
    """measurement.theta_rows: two: y2 (and the theta columns) is eq. (13)'s bound from
    w_b' and w_e, the one ``two_row`` reports for comparison; y1 and z stay sound."""
    two = MeasurementModel(CC, RC, GlideSlopeConfig(), meas.MeasurementConfig(theta_rows="two"))
    for pose in (Pose(-150, 0.5, 17, 0.0, 0.01, 0.0), Pose(-250, -1.0, 27, 0.01, -0.05, 0.005)):
        d = Detector(CC, RC).detect(Camera(CC, RC).render(pose))
        ref, m = MM.measure(d, two_row=True), two.measure(d)
        t = MM.truth(pose, wbp_row=d.wbp_row)
        assert violations(m, t) == []
        assert (m.outputs.y2_lo, m.outputs.y2_hi) == pytest.approx((ref.theta2_lo - 1e-9, ref.theta2_hi + 1e-9), abs=1e-15)
        assert m.theta_lo == m.outputs.y2_lo and m.theta_hi == m.outputs.y2_hi
        assert m.theta_hi - m.theta_lo > 3 * (ref.theta_hi - ref.theta_lo)


def test_two_row_theta_needs_the_marker_above_w_b_prime():
    d = Detector(CC, RC).detect(Camera(CC, RC).render(Pose(-150, 0.5, 17, 0.0, 0.01, 0.0)))
    x_v = MM._norm(d.uv_v_lo, d.uv_v_hi)[0]
    roll = (d.roll_lo, d.roll_hi)
    assert MM.two_row_theta(d, x_v, roll) is not None
    assert MM.two_row_theta(replace(d, we_lo=d.wbp_hi, we_hi=d.wbp_hi + 1.0), x_v, roll) is None  # ratio <= 1
    assert MM.two_row_theta(replace(d, wbp_row=0), x_v, roll) is None                            # row above the marker


def test_every_output_end_is_padded_outward_by_the_documented_margin(monkeypatch):
    # the centre's bounds, padded by the module's relative/absolute 1e-9 for the
    # rounding of ~100 interval operations: z's lower end moves down, its upper end up
    d, _ = _measured(Pose(-150, 0.5, 17, 0.0, 0.01, 0.0))
    raw = (-0.03, -0.02, 40.0, 41.0, (0.1, 0.11))
    monkeypatch.setattr(MeasurementModel, "_centre", lambda self, *args: raw)
    out = MM.measure(d).outputs
    assert (out.y1_lo, out.y1_hi) == (raw[0] - 1e-9, raw[1] + 1e-9)
    assert (out.z_lo, out.z_hi) == (40.0 * (1 - 1e-9), 41.0 * (1 + 1e-9))
    assert out.z_lo < 40.0 and out.z_hi > 41.0
