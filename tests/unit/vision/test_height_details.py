"""Details of harness.vision.height (mutation testing).

* Pitch exactly 0: the pitch interval straddles 0, where cos(theta)'s upper
  bound is 1 (not the larger end's cosine); the bound must stay as tight as
  elsewhere (at zero roll, ``max_roll_deg=0``, where nothing else widens it).
* The roll factor's range against a brute-force grid.
* A row broken by a hole (a pixel the rasterizer cannot leave unlit between two
  lit ones) splits the side edges: only the longest run of consecutive good rows
  is used (one straight segment per side), never rows on both sides of the break.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from harness.config import Pose, RunwayConfig
from harness.vision.camera import Camera, CameraConfig
from harness.vision.height import HeightBound, roll_factor_range

CC, RC = CameraConfig(), RunwayConfig()
CAM, HB = Camera(CC, RC), HeightBound(CC, RC)


@pytest.mark.parametrize("h", [2.0, 4.0, 8.0, 12.0])
def test_level_pitch_bound_is_tight(h):
    pose = Pose(50.0, 0.5, h, 0.0, 0.0, 0.01)
    b = HeightBound(CC, RC, max_roll_deg=0.0).bound(CAM.render(pose))
    assert b is not None and b.theta_lo < 0.0 < b.theta_hi
    assert b.h_lo <= h <= b.h_hi
    assert (b.h_hi - b.h_lo) / h < 0.03          # measured 0.5-2.5 %
    # the default bound holds for any roll within 3 deg: wider, measured 1.5-13.5 %
    wide = HB.bound(CAM.render(pose))
    assert wide.h_lo <= b.h_lo and b.h_hi <= wide.h_hi and (wide.h_hi - wide.h_lo) / h < 0.15


@pytest.mark.parametrize("p_l, p_r", [((-2.3, -2.1), (1.7, 1.9)), ((-12.0, -11.0), (8.0, 9.5)),
                                      ((0.2, 0.4), (3.0, 3.1)), ((-1.0, -1.0), (1.0, 1.0))])
def test_roll_factor_range_against_a_grid(p_l, p_r):
    t_max = math.tan(math.radians(3.0))
    lo, hi = roll_factor_range(p_l, p_r, -t_max, t_max)
    a, b, t = np.meshgrid(np.linspace(*p_r, 21), np.linspace(*p_l, 21), np.linspace(-t_max, t_max, 2001))
    f = (1 + a * t) * (1 + b * t) / (1 + t * t)
    # the grid misses an interior extreme by its spacing (2001 roll steps: below 1e-6)
    assert lo <= f.min() <= lo + 1e-6 and hi - 1e-6 <= f.max() <= hi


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
