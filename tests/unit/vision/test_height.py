"""Randomized containment of the flare's height and pitch bound (harness.vision.height).

Poses of the flare: camera height 0.5-15 m, pitch -4..12 deg, yaw within 3 deg, lateral
offset within 3 m, roll within the bound's 3 deg, from 150 m before the threshold to
300 m past it. Every bound returned must contain the true height and pitch. Widths are
checked against what was measured (the roll's few degrees dominate them near the
ground), and the zero-roll point estimates the flare flies on against the truth at zero roll.
"""

import math

import numpy as np
import pytest

from harness.config import Pose, RunwayConfig
from harness.vision.camera import Camera, CameraConfig
from harness.vision.height import HeightBound
from height_poses import _poses  # noqa: F401  (shared with other tests)




def _containment(size, n, seed):
    cam_cfg = CameraConfig(width_px=size[0], height_px=size[1])
    rw = RunwayConfig()
    cam, hb = Camera(cam_cfg, rw), HeightBound(cam_cfg, rw)
    widths = []
    for pose in _poses(np.random.default_rng(seed), n, 3.0):
        b = hb.bound(cam.render(pose))
        if b is None:
            continue
        assert b.h_lo <= pose.z_m <= b.h_hi, (pose, b)
        assert b.theta_lo <= pose.pitch_rad <= b.theta_hi, (pose, b)
        widths.append((b.h_hi - b.h_lo) / pose.z_m)
    return np.array(widths)


@pytest.mark.parametrize("size", [(640, 480), (320, 240), (1280, 960)])
def test_height_bound_contains_the_truth_at_any_roll_within_the_bound(size):
    widths = _containment(size, 500, 16)
    assert len(widths) >= 300
    # measured medians 6-9 % of the height (5.6 % at 1920x1440), 90th percentiles 19-36 %
    assert np.median(widths) < 0.12


@pytest.mark.slow
@pytest.mark.parametrize("size", [(640, 480), (320, 240), (1920, 1440)])
def test_height_bound_contains_the_truth_many_poses(size):
    assert len(_containment(size, 5000, 17)) >= 3000


def test_zero_roll_bounds_miss_the_truth_at_a_small_roll():
    """Why the roll is in the bound: at 1 deg of roll and 2 m off the centre line the
    zero-roll formula's interval (``max_roll_deg=0``) lies 2-4 % below the true height."""
    cc, rw = CameraConfig(), RunwayConfig()
    pose = Pose(50.0, 2.0, 3.0, math.radians(1.0), 0.03, 0.01)
    image = Camera(cc, rw).render(pose)
    level = HeightBound(cc, rw, max_roll_deg=0.0).bound(image)
    assert level.h_hi < 0.99 * pose.z_m
    b = HeightBound(cc, rw).bound(image)
    assert b.h_lo <= pose.z_m <= b.h_hi


@pytest.mark.parametrize("size", [(640, 480), (320, 240)])
def test_zero_roll_estimates_at_zero_roll(size):
    """The flare's point estimates (``h_level``, ``theta_level``) at roll 0 lie inside the
    bounds and close to the truth: median errors measured 0.06 % / 0.16 % of the height and
    0.005 / 0.012 deg (640x480 / 320x240); a bound from few rows is wide, and so is its centre's error."""
    cam_cfg = CameraConfig(width_px=size[0], height_px=size[1])
    rw = RunwayConfig()
    cam, hb = Camera(cam_cfg, rw), HeightBound(cam_cfg, rw)
    h_err, th_err = [], []
    for pose in _poses(np.random.default_rng(18), 200, 0.0):
        b = hb.bound(cam.render(pose))
        if b is None or b.h_level is None:
            continue
        assert b.h_lo <= b.h_level <= b.h_hi and b.theta_lo <= b.theta_level <= b.theta_hi
        h_err.append(abs(b.h_level / pose.z_m - 1.0))
        th_err.append(abs(b.theta_level - pose.pitch_rad))
    assert len(h_err) >= 120
    assert np.median(h_err) < 0.005 and np.median(th_err) < math.radians(0.05)
