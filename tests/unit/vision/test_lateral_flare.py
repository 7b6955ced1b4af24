"""Randomized containment of the flare's side-line heading and offset bounds
(harness.vision.lateral_flare), and the formulas against exact projection.

Flare and roll-out poses (:func:`research.lateral_flare_soundness.sample_flare_poses`): camera
height 0.5-15 m, ``x`` from -150 m to +600 m past the runway's beginning, lateral offset within
one runway width, yaw within 10 deg, roll within the bound's 5 deg, pitch -5..+12 deg,
resolutions 160x120 to 1920x1440, runway widths 15-60 m, the default 32 deg horizontal field of
view with the vertical one from the aspect ratio. Every bound returned must hold the true
heading and offset, and the rolls it reports the true roll (zero violations). Widths: the
median over the frames bounded at 640x480 (5,000 poses, seed 20250611: 2,301 bounded, 401 of them
at 640x480) measured 0.82 deg (heading) and 4.75 m, 0.167 runway widths (offset): the roll
hypothesis, not the pixels, sets them (module docstring); the tolerances below are about 20 % above.

The same over yaw within 20 deg and the 32 and 50 deg fields of view, read as the loop reads
the flare (``far_profile``: the far rows skipped from the column tops too).

Cross-check: with the side lines' exact projections as inputs (zero-width boxes) and the roll
fixed at the truth, the heading and offset formulas return the pose to 1e-9, over roll +-10 deg,
yaw +-20 deg, pitch -5..+15 deg and offsets up to 1.5 widths.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from harness.config import Pose, RunwayConfig
from harness.vision.camera import Camera, CameraConfig
from harness.vision.height import HeightBound, SideLines
from harness.vision.lateral_flare import SideLineLateralBound, offset_ratio_range
from research.lateral_flare_soundness import Setups, sample_flare_poses, violations

N_POSES, SEED = 5000, 20250611
#: median width tolerances at 640x480 [deg, m, runway widths]
WIDTH_640 = {"yaw_deg": 1.0, "offset_m": 5.8, "offset_per_width": 0.20}


@pytest.fixture(scope="module")
def sweep():
    setups = Setups(5.0)
    rows = []
    for key, pose in sample_flare_poses(N_POSES, SEED, 5.0):
        cam, lb = setups(key)
        b = lb.bound(cam.render(pose))
        rows.append((key, pose, b))
    return rows


@pytest.fixture(scope="module")
def far_profile_sweep():
    """As the loop reads the flare (``far_profile``), over yaw within 20 deg and the 32 and
    50 deg fields of view; each pose's bound with and without the far profile."""
    setups = Setups(5.0)
    rows = []
    for key, pose in sample_flare_poses(2500, SEED + 1, 5.0, max_yaw_deg=20.0, hfovs_deg=(32.0, 50.0)):
        cam, lb = setups(key)
        img = cam.render(pose)
        rows.append((key, pose, lb.bound(img, far_profile=True), lb.bound(img)))
    return rows


def test_far_profile_bounds_hold_the_truth_and_reach_lower(far_profile_sweep):
    """The far rows skipped from the column tops too: every bound holds the truth, at least
    as many frames are bounded as without, and more below 2 m (where the side edges splay and
    the width-based skip reaches past the rows both edges are in view)."""
    rows = [{"key": k, "pose": p, "bound": b} for k, p, b, _ in far_profile_sweep]
    assert not violations(rows), violations(rows)[:3]
    with_fp = [p for _, p, b, _ in far_profile_sweep if b is not None]
    without = [p for _, p, _, b0 in far_profile_sweep if b0 is not None]
    assert len(with_fp) >= len(without) >= 800
    low = lambda poses: sum(p.z_m < 2.0 for p in poses)  # noqa: E731
    assert low(with_fp) > low(without)


def test_bounds_hold_the_truth(sweep):
    rows = [{"key": k, "pose": p, "bound": b} for k, p, b in sweep]
    bad = violations(rows)
    assert not bad, bad[:3]
    bounded = [(p, b) for _, p, b in sweep if b is not None]
    assert len(bounded) >= 2000
    assert all(b.roll_lo_rad <= p.roll_rad <= b.roll_hi_rad for p, b in bounded)
    # the zero-roll point estimates lie inside their bounds
    assert all(b.yaw_lo_rad <= b.yaw_level_rad <= b.yaw_hi_rad for _, b in bounded if b.yaw_level_rad is not None)


def test_bounds_are_useful_at_640x480(sweep):
    b640 = [(k, b) for k, _, b in sweep if b is not None and k[:2] == (640, 480)]
    assert len(b640) >= 250
    yaw = np.median([math.degrees(b.yaw_hi_rad - b.yaw_lo_rad) for _, b in b640])
    off = np.median([b.offset_hi_m - b.offset_lo_m for _, b in b640])
    per_w = np.median([(b.offset_hi_m - b.offset_lo_m) / k[2] for k, b in b640])
    assert yaw < WIDTH_640["yaw_deg"] and off < WIDTH_640["offset_m"] and per_w < WIDTH_640["offset_per_width"]


# ------------------------------------------------------------------ exact projection


def _exact_side_lines(cam, cc, pose, width_m):
    """A SideLines of zero-width boxes from the exact projection of ``pose``'s side edges."""
    half, x0 = width_m / 2.0, pose.x_m
    # two points of each side edge ahead of the camera
    pts = np.array([[x0 + 40.0, half, 0.0], [x0 + 90.0, half, 0.0], [x0 + 40.0, -half, 0.0], [x0 + 90.0, -half, 0.0]])
    uv, _ = cam.project(pts, pose)
    d = cam.to_camera(np.array([[1.0, 0.0, 0.0]]), pose)[0] - cam.to_camera(np.array([[0.0, 0.0, 0.0]]), pose)[0]
    u0, v0 = cc.fx_px * d[0] / d[2] + cc.cx_px, cc.fy_px * d[1] / d[2] + cc.cy_px
    ql = (uv[1, 0] - uv[0, 0]) / (uv[1, 1] - uv[0, 1])
    qr = (uv[3, 0] - uv[2, 0]) / (uv[3, 1] - uv[2, 1])
    xv, yv = (u0 - cc.cx_px) / cc.fx_px, (v0 - cc.cy_px) / cc.fy_px
    t = np.array([v0 + 10.0, v0 + 20.0])
    z = np.zeros(2)
    return SideLines(2, t, z, z, z, z, z, z, (ql, ql), (qr, qr), (qr - ql, qr - ql), (v0, v0), (u0, u0),
                     (xv, xv), (yv, yv))


def _rows_below_the_vanishing_point(cam, pose, width_m):
    """Both side edges' visible halves point down the image (the premise of the row reading:
    a roll turning a nearly horizontal line past the horizontal leaves no rows with both)."""
    half, x0 = width_m / 2.0, pose.x_m
    uv, _ = cam.project(np.array([[x0 + 40.0, half, 0.0], [x0 + 90.0, half, 0.0], [x0 + 40.0, -half, 0.0],
                                  [x0 + 90.0, -half, 0.0]]), pose)
    return uv[0, 1] > uv[1, 1] and uv[2, 1] > uv[3, 1]


def test_formulas_are_exact_on_exact_projections():
    rng = np.random.default_rng(5)
    cc = CameraConfig()
    checked = 0
    for _ in range(400):
        rw = RunwayConfig(width_m=float(rng.uniform(15, 60)))
        cam, lb = Camera(cc, rw), SideLineLateralBound(cc, rw)
        pose = Pose(rng.uniform(-150, 600), rng.uniform(-1.5, 1.5) * rw.width_m, rng.uniform(0.5, 15),
                    math.radians(rng.uniform(-10, 10)), math.radians(rng.uniform(-5, 15)),
                    math.radians(rng.uniform(-20, 20)))
        if not _rows_below_the_vanishing_point(cam, pose, rw.width_m):
            continue
        s = _exact_side_lines(cam, cc, pose, rw.width_m)
        k = cc.fy_px / cc.fx_px
        a_l = (math.atan(s.ql[0] * k),) * 2
        a_r = (math.atan(s.qr[0] * k),) * 2
        r = pose.roll_rad
        piece = lb._piece(s, a_l, a_r, (r, r))
        assert piece is not None and piece != "pitch"
        yaw, f = piece
        assert abs(yaw[0] - pose.yaw_rad) < 1e-9 and abs(yaw[1] - pose.yaw_rad) < 1e-9
        assert f is not None
        assert abs(f[0] * rw.width_m - pose.y_m) < 1e-9 * rw.width_m
        assert abs(f[1] * rw.width_m - pose.y_m) < 1e-9 * rw.width_m
        checked += 1
    assert checked >= 300


def test_exact_inputs_within_the_hypothesis_hold_the_truth():
    """The full bound (every roll within 5 deg) on exact inputs holds the truth, and its
    width is the roll hypothesis's alone."""
    rng = np.random.default_rng(6)
    cc, rw = CameraConfig(), RunwayConfig()
    cam, lb = Camera(cc, rw), SideLineLateralBound(cc, rw)
    checked = 0
    for _ in range(200):
        pose = Pose(rng.uniform(0, 600), rng.uniform(-1, 1) * rw.width_m, rng.uniform(0.5, 15),
                    math.radians(rng.uniform(-5, 5)), math.radians(rng.uniform(-5, 12)),
                    math.radians(rng.uniform(-10, 10)))
        if not _rows_below_the_vanishing_point(cam, pose, rw.width_m):
            continue
        b = lb.bound_lines(_exact_side_lines(cam, cc, pose, rw.width_m))
        assert b is not None
        checked += 1
        assert b.yaw_lo_rad <= pose.yaw_rad <= b.yaw_hi_rad and b.offset_lo_m <= pose.y_m <= b.offset_hi_m
        assert b.roll_lo_rad <= pose.roll_rad <= b.roll_hi_rad
    assert checked >= 150


# ------------------------------------------------------------------ pieces


@pytest.mark.parametrize("pl, pr, p0", [((-2.3, -2.1), (1.7, 1.9), (-0.01, 0.02)),
                                        ((-12.0, -11.0), (8.0, 9.5), (0.0, 0.0)),
                                        ((0.2, 0.4), (3.0, 3.1), (-0.03, 0.03))])
def test_offset_ratio_range_against_a_grid(pl, pr, p0):
    lo, hi = offset_ratio_range(pl, pr, p0)
    a, b, c = np.meshgrid(np.linspace(*pl, 31), np.linspace(*pr, 31), np.linspace(*p0, 5))
    f = (a + b - 2 * c) / (2 * (b - a))
    assert lo <= f.min() + 1e-15 and f.max() <= hi + 1e-15
    assert f.min() - lo < 1e-12 and hi - f.max() < 1e-12  # corners: exact


def test_offset_ratio_range_with_an_unbounded_slope():
    """A side line within the roll of the horizontal: its slope unbounded on one side; the
    range must hold every finite sample and reach the limit -1/2."""
    lo, hi = offset_ratio_range((-math.inf, -5.0), (4.0, 6.0), (-0.01, 0.01))
    a, b, c = np.meshgrid(-np.logspace(np.log10(5.0), 8, 60), np.linspace(4, 6, 11), np.linspace(-0.01, 0.01, 3))
    f = (a + b - 2 * c) / (2 * (b - a))
    assert lo <= f.min() and f.max() <= hi and lo == -0.5
    assert offset_ratio_range((-1.0, 2.0), (1.5, 3.0), (0.0, 0.0)) is None  # boxes overlap


def test_rolls_beyond_the_horizon_are_dropped():
    """Low over the runway a side line is within a few degrees of the horizontal: rolls that
    would turn its de-rolled direction past the horizontal are infeasible and the reported
    rolls shrink (exact inputs: 1.5 m up, 10 m left of a 45-m runway's centre line, roll -4 deg:
    measured -5..+2.9 deg); the truth stays inside."""
    cc, rw = CameraConfig(), RunwayConfig(width_m=45.0)
    cam, lb = Camera(cc, rw), SideLineLateralBound(cc, rw)
    pose = Pose(300.0, 10.0, 1.5, math.radians(-4.0), math.radians(4.0), math.radians(-2.0))
    b = lb.bound_lines(_exact_side_lines(cam, cc, pose, rw.width_m))
    assert b is not None
    assert b.roll_lo_rad <= pose.roll_rad <= b.roll_hi_rad < math.radians(3.0)
    assert b.yaw_lo_rad <= pose.yaw_rad <= b.yaw_hi_rad and b.offset_lo_m <= pose.y_m <= b.offset_hi_m


def test_runway_bottom_in_view_is_refused():
    """The runway's beginning in the image: the detector's frame, not the flare's."""
    cc, rw = CameraConfig(), RunwayConfig()
    cam, lb = Camera(cc, rw), SideLineLateralBound(cc, rw)
    pose = Pose(-120.0, 0.0, 12.0, 0.0, math.radians(-2.0), 0.0)
    assert lb.bound(cam.render(pose)) is None and lb.last_reason == "runway bottom in view"


def test_same_side_lines_as_the_height_bound():
    """The side-line reader is the height bound's, with the same roll hypothesis."""
    cc, rw = CameraConfig(), RunwayConfig()
    cam = Camera(cc, rw)
    pose = Pose(120.0, 3.0, 6.0, math.radians(2.0), math.radians(3.0), math.radians(1.0))
    img = cam.render(pose)
    lb, hb = SideLineLateralBound(cc, rw, max_roll_deg=3.0), HeightBound(cc, rw)
    a, b = lb.side.side_lines(img), hb.side_lines(img)
    assert a.ql == b.ql and a.qr == b.qr and a.v0 == b.v0 and a.u0 == b.u0 and a.rows == b.rows
    with pytest.raises(ValueError):
        SideLineLateralBound(cc, rw, max_roll_deg=60.0)
