"""The yaw margin of the camera-to-CG bound (harness/vision/reference_point.py).

With a heading off the runway's axis the in-plane lever arm is ``l cos(yaw)``,
shorter than the correction's corners assume, and the CG's true y1 lies up to
2.6e-5 rad *below* the lower corner (30 m out, 5 deg of yaw; computed over the
poses below). The margin ``(1 - cos(max_yaw)) eps / (1 - eps)`` covers it. With
exact (point) camera intervals: the truth inside at every yaw up to the stated
5 deg, and the lower end no further below it than the corner plus that margin.
"""

from __future__ import annotations

import math

import pytest

from harness.vision.camera import CameraConfig
from harness.config import RunwayConfig
from harness.vision.measurement import OutputIntervals
from harness.vision.reference_point import MAX_YAW_RAD, ReferencePoint

from reference_states import GAMMA, LEVER, state_at

CC, RC = CameraConfig(), RunwayConfig()
POSES = [(d, th, yaw, py) for d in (30.0, 60.0, 120.0) for th in (-3.0, 0.0, 4.0)
         for yaw in (-5.0, -3.0, 3.0, 5.0) for py in (-3.0, 0.0, 3.0)]


def _point_intervals(ref, st):
    c = st.camera
    y1 = math.atan(c.z_m / c.x_m) - GAMMA - c.pitch_rad
    z = ref.mu_px / math.sqrt(c.x_m ** 2 + c.y_m ** 2 + c.z_m ** 2)
    return OutputIntervals(y1, y1, 0.0, 0.0, z, z), z


@pytest.mark.parametrize("d, th, yaw, py", POSES)
def test_truth_inside_at_yaw_up_to_the_assumed_bound(d, th, yaw, py):
    ref = ReferencePoint(CC, RC, GAMMA, LEVER)
    st = state_at(-d, py, d / 9, math.radians(th), yaw=math.radians(yaw))
    iv, z = _point_intervals(ref, st)
    out = ref.to_cg(iv)
    truth = ref.truth(st)
    assert out.y1_lo <= truth.y1 <= out.y1_hi
    assert out.z_lo <= truth.z <= out.z_hi
    # not wider than the corners (eps in [l z / mu, l z / (mu cos(lambda_max))]: at most
    # 1/cos(lambda_max) - 1 = 7 % of the shift apart) and the stated margin on each side
    eps_hi = LEVER * z / (ref.mu_px * ref.cos_lambda_max)
    margin = (1 - math.cos(MAX_YAW_RAD)) * eps_hi / (1 - eps_hi)
    shift = abs(truth.y1 - iv.y1_lo)
    spread = 1.1 * (1 / ref.cos_lambda_max - 1) * shift
    assert out.y1_hi - out.y1_lo <= 2 * margin + spread + 1e-9


def test_margin_is_needed_at_five_degrees():
    """Without the margin (max_yaw 0 gives none) the truth at 5 deg falls outside:
    the poses above do exercise it."""
    no_margin = ReferencePoint(CC, RC, GAMMA, LEVER, max_yaw_rad=0.0)
    outside = 0
    for d, th, yaw, py in POSES:
        st = state_at(-d, py, d / 9, math.radians(th), yaw=math.radians(yaw))
        iv, _ = _point_intervals(no_margin, st)
        out = no_margin.to_cg(iv)
        outside += not (out.y1_lo <= no_margin.truth(st).y1 <= out.y1_hi)
    assert outside >= len(POSES) // 2


def test_far_or_unbounded_inputs():
    ref = ReferencePoint(CC, RC, GAMMA, LEVER)
    assert ref.to_cg(OutputIntervals(0.0, 1e-3, 0.0, 1e-3, 0.0, 10.0)) is None          # z_lo <= 0
    assert ref.to_cg(OutputIntervals(0.0, float("nan"), 0.0, 1e-3, 5.0, 10.0)) is None
    # eps >= 0.5: the camera closer to the beginning than twice the lever arm
    z_near = 0.5 * ref.mu_px * ref.cos_lambda_max / LEVER
    assert ref.to_cg(OutputIntervals(0.0, 1e-3, 0.0, 1e-3, z_near * 0.99, z_near * 1.01)) is None
    assert ref.to_cg(OutputIntervals(0.0, 1e-3, 0.0, 1e-3, z_near * 0.9, z_near * 0.98)) is not None
