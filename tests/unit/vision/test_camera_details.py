"""Details of harness.vision.camera (mutation testing).

:func:`split_at_rows` against a per-edge reference written from its docstring
(insert a vertex wherever an edge crosses an integer row, exactly on that row;
the polygon's own vertices kept), including polygons with a single crossing
(a vertex lying on a row makes the count odd).
"""

from __future__ import annotations

import math

import numpy as np

from harness.vision.camera import split_at_rows


def reference_split(poly):
    out = []
    n = len(poly)
    for i in range(n):
        (xa, ya), (xb, yb) = poly[i], poly[(i + 1) % n]
        out.append([xa, ya])
        if yb > ya:
            rows = range(math.floor(ya) + 1, math.ceil(yb))          # strictly between ya and yb
        elif yb < ya:
            rows = range(math.ceil(ya) - 1, math.floor(yb), -1)
        else:
            rows = ()
        for r in rows:
            out.append([xa + (xb - xa) * (r - ya) / (yb - ya), float(r)])
    return np.array(out, dtype=float)


def test_a_single_crossing_is_inserted():
    # edges 0.5 -> 1.5 (crosses row 1), 1.5 -> 1.0 and 1.0 -> 0.5 (end on rows): one crossing
    poly = np.array([[0.0, 0.5], [2.0, 1.5], [4.0, 1.0]])
    got = split_at_rows(poly)
    assert np.array_equal(got, [[0.0, 0.5], [1.0, 1.0], [2.0, 1.5], [4.0, 1.0]])
    assert got.dtype == np.float64


def test_split_matches_the_per_edge_reference():
    rng = np.random.default_rng(4)
    for n in (3, 4, 5, 8):
        for _ in range(200):
            poly = rng.uniform(-3.0, 12.0, (n, 2))
            if rng.random() < 0.3:
                poly[rng.integers(n), 1] = float(rng.integers(-3, 12))    # a vertex on a row
            got = split_at_rows(poly)
            want = reference_split(poly.tolist())
            assert got.shape == want.shape
            np.testing.assert_allclose(got, want, rtol=1e-15, atol=1e-12)
            assert np.array_equal(got[:, 1], want[:, 1])        # rows exact, not merely close


def test_no_crossing_returns_the_polygon():
    poly = np.array([[0.0, 0.2], [3.0, 0.4], [1.0, 0.9]])
    assert np.array_equal(split_at_rows(poly), poly)
    assert split_at_rows(poly[:1]).shape == (1, 2)
