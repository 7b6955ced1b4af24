"""Camera -> CG output intervals: exact geometry and soundness over random poses."""

import math

import numpy as np
import pytest

from harness.vision.camera import Camera
from harness.vision.camera import CameraConfig
from harness.config import GlideSlopeConfig, RunwayConfig
from harness.vision.detector import Detector
from harness.vision.measurement import MeasurementModel, OutputIntervals
from harness.vision.reference_point import ReferencePoint
from reference_states import GAMMA, LEVER, state_at  # noqa: F401  (shared with other tests)





def test_zero_lever_is_identity():
    ref = ReferencePoint(CameraConfig(), RunwayConfig(), GAMMA, 0.0)
    iv = OutputIntervals(-0.01, 0.01, 0.0, 0.02, 100.0, 110.0)
    assert ref.to_cg(iv) is iv


@pytest.mark.parametrize("d, theta_deg", [(40.0, -5.0), (120.0, 2.0), (300.0, 0.0)])
def test_point_intervals_give_the_cg_truth(d, theta_deg):
    """With zero yaw the correction is exact: a point interval maps onto the CG's value."""
    cam, rw = CameraConfig(), RunwayConfig()
    ref = ReferencePoint(cam, rw, GAMMA, LEVER, max_yaw_rad=0.0)
    st = state_at(-d, 0.0, d / 9 + 1.0, math.radians(theta_deg))
    c = st.camera
    y1_cam = math.atan(c.z_m / c.x_m) - GAMMA - c.pitch_rad
    z_cam = ref.mu_px / math.sqrt(c.x_m ** 2 + c.z_m ** 2)
    out = ref.to_cg(OutputIntervals(y1_cam, y1_cam, 0, 0, z_cam, z_cam))
    truth = ref.truth(st)
    # lower end exact (the in-plane distance equals the 3-D one here); the upper end
    # allows the beginning's unknown azimuth: at most 1/cos(16 deg) - 1 = 4 % of the shift
    shift = truth.y1 - y1_cam
    assert out.y1_lo == pytest.approx(truth.y1, abs=1e-10)
    assert truth.y1 <= out.y1_hi <= truth.y1 + 0.045 * abs(shift) + 1e-10
    # z's bound is widened by the unknown off-axis angle: truth inside, width < 0.5 %
    assert out.z_lo <= truth.z <= out.z_hi
    assert (out.z_hi - out.z_lo) / truth.z < 5e-3


def test_sound_over_random_poses():
    """Through the real camera, detector and measurement model: 0 violations."""
    rng = np.random.default_rng(11)
    cam, rw = CameraConfig(), RunwayConfig()
    camera, det = Camera(cam, rw), Detector(cam, rw)
    mm = MeasurementModel(cam, rw, GlideSlopeConfig())
    ref = ReferencePoint(cam, rw, GAMMA, LEVER)
    checked = 0
    widths = []
    for _ in range(1500):
        d = rng.uniform(35.0, 400.0)
        h = d / 9 * rng.uniform(0.7, 1.3)
        st = state_at(-d, rng.uniform(-3, 3), h, math.radians(rng.uniform(-10, 6)),
                      roll=math.radians(rng.uniform(-3, 3)), yaw=math.radians(rng.uniform(-2, 2)))
        detection = det.detect(camera.render(st.camera))
        if getattr(detection, "reason", None):
            continue
        meas = mm.measure(detection)
        if meas is None:
            continue
        out = ref.to_cg(meas.outputs)
        if out is None:
            continue
        truth = ref.truth(st)
        assert out.y1_lo <= truth.y1 <= out.y1_hi, (d, h, st.theta_rad, out, truth)
        assert out.z_lo <= truth.z <= out.z_hi, (d, h, st.theta_rad, out, truth)
        widths.append((out.y1_hi - out.y1_lo) - (meas.outputs.y1_hi - meas.outputs.y1_lo))
        checked += 1
    assert checked > 600
    # the correction costs little width: the mean extra y1 width is under 1e-3 rad
    print(f"\nreference point: {checked} detected poses, mean extra y1 width {np.mean(widths):.2e} rad")
    assert np.mean(widths) < 1e-3
