"""Detector: NotSeen reasons, per-row margin containment under OpenCV's real
rule, and the pairwise line bounds against brute force."""

from __future__ import annotations

import math

import numpy as np
import pytest

from harness.vision.camera import Camera
from harness.vision.camera import CameraConfig
from harness.config import Pose, RunwayConfig
from harness.vision.detector import Why, Detection, Detector, NotSeen, side_margins, slope_bounds, vanishing_row_bounds

CC, RC = CameraConfig(), RunwayConfig()
CAM, DET = Camera(CC, RC), Detector(CC, RC)


def test_nominal_detection():
    d = DET.detect(CAM.render(Pose(-250, 0, 250 / 9, 0, 0, 0)))
    assert isinstance(d, Detection)
    assert d.phi_b_lo <= d.phi_b_hi and d.wb_lo <= d.wb_hi and d.we_lo <= d.we_hi
    assert len(d.rows) >= 4 and d.roll_lo <= 0 <= d.roll_hi


def test_not_seen_reasons():
    assert DET.detect(np.zeros((480, 640), np.uint8)) == NotSeen(Why.OUT_OF_VIEW, "runway out of view")
    # pitched up so that the beginning drops below the image
    d = DET.detect(CAM.render(Pose(-60, 0, 60 / 9, 0, 0.12, 0)))
    assert isinstance(d, NotSeen) and d.why is Why.BEGINNING_BELOW_IMAGE and "below the image" in d.reason
    # close in: the beginning is wider than the image
    d = DET.detect(CAM.render(Pose(-25, 0, 25 / 9, 0, -0.1, 0)))
    assert isinstance(d, NotSeen) and d.why is Why.BEGINNING_BEYOND_WIDTH and "width" in d.reason
    # marker removed (drawn in the runway level)
    img = CAM.render(Pose(-250, 0, 250 / 9, 0, 0, 0))
    img[img == RC.marker_level] = RC.runway_level
    assert DET.detect(img) == NotSeen(Why.MARKER_NOT_VISIBLE, "marker not found")
    assert isinstance(DET.detect(np.zeros((10, 10), np.uint8)), NotSeen)


def test_row_margins_contain_true_side_edges():
    """For every full row of every detected frame, the true side-edge crossing
    lies within the documented margins of the first/last lit column
    (``side_margins``: 0.51 px plus a Bresenham run for |dx/dy| >= 1)."""
    rng = np.random.default_rng(11)
    n_rows = 0
    for _ in range(300):
        w, h = [(160, 120), (640, 480), (1280, 960)][rng.integers(3)]
        cc = CameraConfig(w, h, 32.0, math.degrees(2 * math.atan(math.tan(math.radians(16)) * h / w)))
        rc = RunwayConfig(width_m=rng.uniform(10, 60))
        cam, det = Camera(cc, rc), Detector(cc, rc)
        dist = math.exp(rng.uniform(math.log(30), math.log(1500)))
        pose = Pose(-dist, rng.uniform(-5, 5), dist / 9 * rng.uniform(0.7, 1.3), math.radians(rng.uniform(-5, 5)),
                    math.radians(rng.uniform(-10, 10)), math.radians(rng.uniform(-2, 2)))  # fmt: skip
        img = cam.render(pose)
        d = det.detect(img)
        if isinstance(d, NotSeen):
            continue
        half = rc.width_m / 2
        uv, _ = cam.project(np.array([[0, half, 0], [10, half, 0], [0, -half, 0], [10, -half, 0]]), pose)
        mask = img != rc.background_level
        for v in d.rows:
            xs, ks = [], []
            for a, b in ((0, 1), (2, 3)):
                k = (uv[b, 0] - uv[a, 0]) / (uv[b, 1] - uv[a, 1])
                xs.append(uv[a, 0] + k * (v - uv[a, 1]))
                ks.append(abs(k))
            il, ir = (0, 1) if xs[0] < xs[1] else (1, 0)
            L = np.argmax(mask[v])
            R = w - 1 - np.argmax(mask[v, ::-1])
            lo_l, hi_l, _, _ = side_margins(ks[il])
            _, _, lo_r, hi_r = side_margins(ks[ir])
            assert L - lo_l <= xs[il] <= L + hi_l
            assert R - lo_r <= xs[ir] <= R + hi_r
            n_rows += 1
    assert n_rows > 1000


def _brute_slope(t, lo, hi, q):
    # a line with slope q fits iff the shifted intervals intersect
    return np.max(lo - q * t) <= np.min(hi - q * t) + 1e-9


def test_slope_bounds_exact_against_brute_force():
    rng = np.random.default_rng(2)
    for _ in range(50):
        t = np.sort(rng.choice(100, 8, replace=False)).astype(float)
        x = 3 + 0.7 * t
        lo, hi = x - rng.uniform(0, 2, 8), x + rng.uniform(0, 2, 8)
        q_lo, q_hi = slope_bounds(t, lo, hi)
        assert q_lo <= 0.7 <= q_hi
        for q in np.linspace(q_lo - 0.2, q_hi + 0.2, 200):
            inside = q_lo - 1e-9 <= q <= q_hi + 1e-9
            assert _brute_slope(t, lo, hi, q) == inside or abs(q - q_lo) < 1e-6 or abs(q - q_hi) < 1e-6


@pytest.mark.parametrize("k, err_px, n_rows", [(0.8, 3.0, 10), (0.02, 0.3, 3)])
def test_vanishing_row_bounds_exact_against_brute_force(k, err_px, n_rows):
    # a nearly constant width over three rows: pairs with 0 < hi_j - lo_i <= 1 px
    # set the upper bound (8 of the 30 draws), as any other pair may
    rng = np.random.default_rng(4)
    for _ in range(30):
        v = np.sort(rng.choice(np.arange(60, 200), n_rows, replace=False)).astype(float)
        v0 = 40.0
        w = k * (v - v0)
        lo, hi = w - rng.uniform(0, err_px, n_rows), w + rng.uniform(0, err_px, n_rows)
        a, b = vanishing_row_bounds(v, lo, hi)
        assert a <= v0 <= b
        for c in np.linspace(a - 10, min(b + 10, v.min() - 1e-3), 100):
            ks_lo, ks_hi = np.max(lo / (v - c)), np.min(hi / (v - c))
            feasible = ks_lo <= ks_hi + 1e-12
            if abs(c - a) > 1e-6 and abs(c - b) > 1e-6:
                assert feasible == (a <= c <= b)
