"""Details of harness.vision.height (issue #19, mutation testing).

* Pitch exactly 0: the pitch interval straddles 0, where cos(theta)'s upper
  bound is 1 (not the larger end's cosine); the bound must stay as tight as
  elsewhere.
* A row broken by a hole (a pixel the rasterizer cannot leave unlit between two
  lit ones) splits the side edges: only the longest run of consecutive good rows
  is used (one straight segment per side), never rows on both sides of the break.
"""

from __future__ import annotations

import numpy as np
import pytest

from harness.config import Pose, RunwayConfig
from harness.vision.camera import Camera, CameraConfig
from harness.vision.height import HeightBound

CC, RC = CameraConfig(), RunwayConfig()
CAM, HB = Camera(CC, RC), HeightBound(CC, RC)


@pytest.mark.parametrize("h", [2.0, 4.0, 8.0, 12.0])
def test_level_pitch_bound_is_tight(h):
    b = HB.bound(CAM.render(Pose(50.0, 0.5, h, 0.0, 0.0, 0.01)))
    assert b is not None and b.theta_lo < 0.0 < b.theta_hi
    assert b.h_lo <= h <= b.h_hi
    assert (b.h_hi - b.h_lo) / h < 0.03          # measured 1.5-3 %


def test_only_the_longest_run_of_good_rows_is_used():
    pose = Pose(50.0, 0.5, 8.0, 0.0, 0.0, 0.01)
    img = CAM.render(pose)
    clean = HB.bound(img)
    hole_row = 300
    lit = np.flatnonzero(img[hole_row] != RC.background_level)
    img[hole_row, lit[len(lit) // 2]] = RC.background_level      # one unlit pixel inside the runway
    holed = HB.bound(img)
    assert holed is not None and holed.h_lo <= 8.0 <= holed.h_hi
    # the rows below the hole are the longer run (the bottom rows used end at H - 3)
    assert holed.rows <= (CC.height_px - 3) - hole_row < clean.rows
    assert holed.rows >= 0.8 * ((CC.height_px - 3) - hole_row)
