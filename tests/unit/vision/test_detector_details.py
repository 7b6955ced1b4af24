"""Details of harness.vision.detector (mutation testing).

The row helpers against plain numpy on widths that are and are not a multiple
of 8 (their fast path reads 8-byte words); ``side_extra`` at integer slopes,
where ``floor(k + 1)`` must count the full Bresenham run.
"""

from __future__ import annotations

import numpy as np
import pytest

from harness.config import RunwayConfig
from harness.vision.camera import CameraConfig
from harness.vision.detector import Detector, _row_counts, _rows_differ, side_extra


@pytest.mark.parametrize("width", [13, 16, 100, 640])
def test_row_helpers_match_numpy(width):
    rng = np.random.default_rng(width)
    m = rng.random((37, width)) < 0.3
    assert np.array_equal(_row_counts(m), m.sum(axis=1))
    img = np.where(m, 255, 0).astype(np.uint8)
    img[5] = 0                                   # a row without any other level
    for level in (0, 255, 7):
        assert np.array_equal(_rows_differ(img, level), (img != level).any(axis=1))


def test_side_extra_at_integer_slopes():
    # n = floor(k + 1) pixels (k within 1e-6 below an integer counts as that integer):
    # ceil(n/2) - 1 into the left edge's neighbour row, floor(n/2) into the right's
    k = np.array([0.0, 0.5, 1.0 - 1e-9, 1.0, 2.0, 3.0, 3.5])
    n = np.array([1, 1, 2, 2, 3, 4, 4])
    ml, mr = side_extra(k)
    assert np.array_equal(ml, np.maximum(0, np.ceil(n / 2) - 1)) and np.array_equal(mr, np.floor(n / 2))


def _predicted_width_lo(det, vb, vm, v0):
    """Lower end of the known-size width at the beginning, from the docstring's formula
    z_b = x_m cos(a) r / (1 - r): the largest depth takes the largest r, x_m and cos(a)."""
    r_hi = (vm[1] - v0[0]) / (vb[0] - v0[0])
    depressions = np.arctan((det.cy - np.array(v0)) / det.fy)
    cos_hi = 1.0 if depressions.min() <= 0.0 <= depressions.max() else np.cos(depressions).max()
    return det.fx * det.width_m * (1.0 - r_hi) / (det.marker_x[1] * cos_hi * r_hi)


@pytest.mark.parametrize("v0_offset_px", [(-100.0, -99.0), (-0.5, 0.5)], ids=["depressed", "level"])
def test_known_size_lower_bound_uses_the_depression(v0_offset_px):
    # the vanishing row 5 deg above the centre: cos(a) = 0.996 tightens the lower
    # bound by 0.4 %, which the check must keep (a bound without it passes 0.999 p_lo)
    det = Detector(CameraConfig(), RunwayConfig())
    v0 = (det.cy + v0_offset_px[0], det.cy + v0_offset_px[1])
    vm, vb = (det.cy + 20.0, det.cy + 21.0), (det.cy + 60.0, det.cy + 61.0)
    p_lo = _predicted_width_lo(det, vb, vm, v0)
    assert det._size_consistent((p_lo * 0.9, p_lo * 1.000001), vb, vm, v0)
    assert not det._size_consistent((p_lo * 0.9, p_lo * 0.999), vb, vm, v0)


def _band(left_px, bad_tail_rows=0, v_top=10, right0_px=400):
    """Arguments of ``Detector._occluder_kink`` for a lit band starting at row ``v_top``
    whose left edge takes the columns ``left_px`` row by row, the right edge a clean
    staircase (runs of 3), then ``bad_tail_rows`` rows lit from the image's left border."""
    det = Detector(CameraConfig(), RunwayConfig())
    n = len(left_px) + bad_tail_rows
    L = np.zeros(det.height_px, dtype=int)
    R = np.zeros(det.height_px, dtype=int)
    band = np.arange(v_top, v_top + n)
    L[band] = list(left_px) + [0] * bad_tail_rows
    R[band] = right0_px + np.arange(n) // 3
    mask = np.zeros((det.height_px, det.width_px), dtype=bool)
    for v in band:
        mask[v, L[v] : R[v] + 1] = True
    return det, (mask, L, R, mask.any(axis=1), v_top, v_top + n - 1)


def _staircase_then_column(extreme_rows):
    # ten runs of 3 rows, then the occluder's column for extreme_rows rows
    return [100 - i // 3 for i in range(30)] + [90] * extreme_rows


@pytest.mark.parametrize("extreme_rows, kink", [(11, True), (10, False)])
def test_occluder_kink_threshold_counts_the_blocks_last_rows(extreme_rows, kink):
    # longest interior run 3: a kink needs more than 2 * 3 + 4 rows on the extreme
    # column, the last rows of the block included
    left = _staircase_then_column(extreme_rows)
    det, args = _band(left)
    r0, r1 = args[4] + 20, args[4] + len(left) - 1
    assert det._occluder_kink(*args, r0, r1) is kink


def test_occluder_kink_block_ends_at_the_first_bad_row_after_the_full_rows():
    # rows lit from the image border follow the block: they end it, and the kink
    # inside the block is still found
    left = _staircase_then_column(26)
    det, args = _band(left, bad_tail_rows=4)
    r0, r1 = args[4] + 20, args[4] + len(left) - 1
    assert det._occluder_kink(*args, r0, r1)
    assert not det._occluder_kink(*args, r0, r1 + 1)  # a full row that is not good: no verdict


def test_known_size_upper_bound_and_no_verdict_outside_its_geometry():
    det = Detector(CameraConfig(), RunwayConfig())
    v0 = (det.cy - 100.0, det.cy - 99.0)
    vm, vb = (det.cy + 20.0, det.cy + 21.0), (det.cy + 60.0, det.cy + 61.0)
    # the smallest depth: the smallest r, x_m and cos(a)
    r_lo = (vm[0] - v0[1]) / (vb[1] - v0[1])
    cos_lo = np.cos(np.arctan((det.cy - np.array(v0)) / det.fy)).min()
    p_hi = det.fx * det.width_m * (1.0 - r_lo) / (det.marker_x[0] * cos_lo * r_lo)
    assert det._size_consistent((p_hi * 0.999999, p_hi * 2), vb, vm, v0)
    assert not det._size_consistent((p_hi * 1.001, p_hi * 2), vb, vm, v0)
    # marker rows overlapping the beginning's give no verdict, however wide the runway
    assert det._size_consistent((1e6, 2e6), vb, (det.cy + 50.0, det.cy + 62.0), v0)
