"""Randomized containment of the flare's height and pitch bound (harness.vision.height).

Poses of the flare: camera height 0.5-15 m, pitch -4..12 deg, yaw within 3 deg, lateral
offset within 3 m, from 150 m before the threshold to 300 m past it, roll 0: the bound
takes roll as zero (the wing leveler holds it within about 1 deg), so this is a measured
containment at zero roll, not a proof. Every bound returned must contain the true height
and pitch, and be tight (a loose bound would starve the flare).
"""

import math

import numpy as np
import pytest

from harness.config import Pose, RunwayConfig
from harness.vision.camera import Camera, CameraConfig
from harness.vision.height import HeightBound


@pytest.mark.parametrize("size", [(640, 480), (320, 240), (1280, 960)])
def test_height_bound_contains_the_truth(size):
    cam_cfg = CameraConfig(width_px=size[0], height_px=size[1])
    rw = RunwayConfig()
    cam, hb = Camera(cam_cfg, rw), HeightBound(cam_cfg, rw)
    rng = np.random.default_rng(16)
    widths = []
    for _ in range(300):
        h = rng.uniform(0.5, 15.0)
        th = math.radians(rng.uniform(-4.0, 12.0))
        psi = math.radians(rng.uniform(-3.0, 3.0))
        pose = Pose(rng.uniform(-150.0, 300.0), rng.uniform(-3.0, 3.0), h, 0.0, th, psi)
        b = hb.bound(cam.render(pose))
        if b is None:
            continue
        assert b.h_lo <= h <= b.h_hi, (pose, b)
        assert b.theta_lo <= th <= b.theta_hi, (pose, b)
        widths.append((b.h_hi - b.h_lo) / h)
    assert len(widths) >= 120
    assert np.median(widths) < 0.05          # measured about 1-2 % of the height
