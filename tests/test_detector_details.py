"""Details of harness.vision.detector (issue #19, mutation testing).

The row helpers against plain numpy on widths that are and are not a multiple
of 8 (their fast path reads 8-byte words); ``side_extra`` at integer slopes,
where ``floor(k + 1)`` must count the full Bresenham run.
"""

from __future__ import annotations

import numpy as np
import pytest

from harness.vision.detector import _row_counts, _rows_differ, side_extra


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
