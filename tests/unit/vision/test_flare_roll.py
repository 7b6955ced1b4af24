"""Randomized containment of the flare's roll from the marker bar's edges
(harness.vision.flare_roll), and of the height/pitch and heading/offset bounds computed with it
instead of a roll hypothesis; the roll formula and the edge rows against exact projection.

Poses (:func:`research.lateral_flare_roll_soundness.sample_poses`, 3,000, seed 20250620):
camera height 0.5-15 m, ``x`` from -150 m to +150 m past the runway's beginning, offset within
one runway width, yaw and roll within 15 deg, pitch -5..+12 deg, resolutions 160x120 to
1920x1440, runway widths 15-60 m, hfov 32 and 50 deg (vfov from 4:3). Every interval returned
must hold the truth (zero violations). Median widths over the frames bounded, measured on this
sample (535 frames bounded, with the far rows also skipped from the column tops;
results/vision/flare-roll-soundness.json is the same sample): roll 1.09 deg, height 7.7 % of h,
pitch 0.214 deg, heading 0.172 deg, offset 0.62 m; the tolerances are 20 % above them.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from harness.config import Pose, RunwayConfig
from harness.vision.camera import Camera, CameraConfig
from harness.vision.flare_roll import MARGIN_PX, FlareRollBound, tan_roll_range
from harness.vision.height import HeightBound, SideLines, far_corner_row_bound
from harness.vision.lateral_flare import SideLineLateralBound
from research.lateral_flare_roll_soundness import checks, evaluate, sample_poses, violations
from research.studyio import vfov_deg

N_POSES, SEED = 3000, 20250620
#: measured median widths on the sample (roll, htheta, yaw [deg]; h [fraction of h]; offset [m])
MEDIAN = {"roll": 1.09, "h": 0.077, "htheta": 0.214, "yaw": 0.172, "offset": 0.62}
TOLERANCE = {k: 1.2 * v for k, v in MEDIAN.items()}


@pytest.fixture(scope="module")
def sweep():
    return evaluate(sample_poses(N_POSES, SEED), hypothesis=False)


def test_every_bound_holds_the_truth(sweep):
    bad = violations(sweep)
    assert not bad, [(r["key"], vars(r["pose"]), k) for r, k in bad[:3]]
    rolled = [r for r in sweep if r["roll"] is not None]
    assert len(rolled) >= 500
    # with the roll measured, both side-line bounds exist on almost every such frame
    assert sum(r["height"] is not None for r in rolled) >= 0.9 * len(rolled)
    assert sum(r["lateral"] is not None for r in rolled) >= 0.9 * len(rolled)
    # banks beyond the 3- and 5-deg hypotheses are among the frames bounded
    assert sum(abs(r["pose"].roll_rad) > math.radians(8.0) for r in rolled) >= 50


def test_median_widths(sweep):
    for name, tol in TOLERANCE.items():
        w = []
        for r in sweep:
            c = checks(r).get(name)
            if c is None:
                continue
            lo, hi, x = c
            w.append(math.degrees(hi - lo) if name in ("roll", "htheta", "yaw") else (hi - lo) / x if name == "h" else hi - lo)
        w = [x for x in w if math.isfinite(x)]
        assert np.median(w) < tol, (name, np.median(w))


# ------------------------------------------------------------------ exact projection


def _exact_vanishing_and_edge(cam, cc, pose, x_edge, width_m):
    """The runway direction's vanishing point and the transverse line ``x = x_edge``'s slope and
    ``y`` at the vanishing column, normalized, from exact projection."""
    d = cam.to_camera(np.array([[1.0, 0.0, 0.0]]), pose)[0] - cam.to_camera(np.array([[0.0, 0.0, 0.0]]), pose)[0]
    xv, yv = d[0] / d[2], d[1] / d[2]
    uv, z = cam.project(np.array([[x_edge, -width_m / 2, 0.0], [x_edge, width_m / 2, 0.0]]), pose)
    x = (uv[:, 0] - cc.cx_px) / cc.fx_px
    y = (uv[:, 1] - cc.cy_px) / cc.fy_px
    s = (y[1] - y[0]) / (x[1] - x[0])
    return xv, yv, y[0] + s * (xv - x[0]), s, z


def test_roll_formula_is_exact():
    """Zero-width boxes: the formula returns the true roll for any pitch, yaw, offset, height."""
    rng = np.random.default_rng(11)
    cc, rw = CameraConfig(), RunwayConfig()
    cam = Camera(cc, rw)
    worst = 0.0
    for _ in range(2000):
        pose = Pose(rng.uniform(-150, 150), rng.uniform(-1.5, 1.5) * rw.width_m, rng.uniform(0.5, 15),
                    math.radians(rng.uniform(-30, 30)), math.radians(rng.uniform(-10, 20)),
                    math.radians(rng.uniform(-25, 25)))
        xv, yv, ym, s, _ = _exact_vanishing_and_edge(cam, cc, pose, rng.uniform(100, 1000), rw.width_m)
        b = lambda v: (np.array([v]), np.array([v]))  # noqa: E731
        lo, hi = tan_roll_range(b(xv), b(yv), b(ym), b(s))
        worst = max(worst, abs(math.atan(lo[0]) - pose.roll_rad), abs(math.atan(hi[0]) - pose.roll_rad))
    assert worst < 1e-12


def test_tan_roll_range_holds_sampled_boxes():
    """Interval evaluation: every point of a box lies in the range."""
    rng = np.random.default_rng(12)
    for _ in range(200):
        c = rng.uniform([-0.3, -0.3, 0.0, -0.4], [0.3, 0.1, 0.4, 0.4])
        h = rng.uniform(0, 0.02, 4)
        boxes = [(np.array([c[i] - h[i]]), np.array([c[i] + h[i]])) for i in range(4)]
        lo, hi = tan_roll_range(*boxes)
        p = rng.uniform(c - h, c + h, (500, 4))
        t = (p[:, 0] * (p[:, 2] - p[:, 1]) - p[:, 3] * (1 + p[:, 0] ** 2 + p[:, 1] ** 2)) / (1 + p[:, 0] ** 2 + p[:, 1] * p[:, 2])
        assert lo[0] <= t.min() and t.max() <= hi[0]


def test_edge_rows_within_the_margin():
    """On the columns the bound reads, the top/bottom marker pixel lies within MARGIN_PX + |sigma|/2
    of the exactly projected far/near edge (the pixel premise, checked on rendered frames)."""
    seen, worst = 0, 0.0
    for key, pose in sample_poses(400, 14):
        w, h, rwm, hfov = key
        cc = CameraConfig(width_px=w, height_px=h, hfov_deg=hfov, vfov_deg=vfov_deg(hfov, w, h))
        rw = RunwayConfig(width_m=rwm)
        cam, rb = Camera(cc, rw), FlareRollBound(cc, rw)
        img = cam.render(pose)
        s = rb.side.side_lines(img, far_slope=math.tan(math.radians(20.0)))
        if s is None or rb.lateral.side_edges_unproven(img, s) is not None:
            continue
        got = rb._columns(img, s)
        if isinstance(got, str):
            continue
        cols, mk = got
        for x_edge, top in ((rw.marker_distance_m + rw.marker_depth_m, True), (rw.marker_distance_m, False)):
            uv, z = cam.project(np.array([[x_edge, -rwm / 2, 0.0], [x_edge, rwm / 2, 0.0]]), pose)
            if (z <= 0).any():
                continue
            sig = (uv[1, 1] - uv[0, 1]) / (uv[1, 0] - uv[0, 0])
            for c in cols:
                run = np.flatnonzero(mk[:, c])
                if len(run) == 0:
                    continue
                v = run[0] if top else run[-1]
                nb = v - 1 if top else v + 1
                if not (0 <= nb < h) or img[nb, c] != rw.runway_level:
                    continue
                d = abs(uv[0, 1] + sig * (c - uv[0, 0]) - v) - 0.5 * abs(sig)
                worst = max(worst, d)
                seen += 1
    assert seen >= 5000
    assert worst <= MARGIN_PX - 0.15, worst


def _exact_side_lines(cam, cc, pose, width_m):
    half, x0 = width_m / 2.0, pose.x_m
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
                     (xv, xv), (yv, yv)), uv


def test_lateral_with_the_true_roll_is_exact():
    """Exact side lines and the roll given as the truth: heading and offset to 1e-9, rolls to 15 deg."""
    rng = np.random.default_rng(15)
    cc, rw = CameraConfig(), RunwayConfig()
    cam, lb = Camera(cc, rw), SideLineLateralBound(cc, rw)
    checked = 0
    for _ in range(300):
        pose = Pose(rng.uniform(-150, 150), rng.uniform(-1, 1) * rw.width_m, rng.uniform(0.5, 15),
                    math.radians(rng.uniform(-15, 15)), math.radians(rng.uniform(-5, 12)),
                    math.radians(rng.uniform(-15, 15)))
        s, uv = _exact_side_lines(cam, cc, pose, rw.width_m)
        if not (uv[0, 1] > uv[1, 1] and uv[2, 1] > uv[3, 1]):
            continue
        r = pose.roll_rad
        b = lb.bound_lines(s, roll=(r, r))
        assert b is not None
        assert abs(b.yaw_lo_rad - pose.yaw_rad) < 1e-9 and abs(b.yaw_hi_rad - pose.yaw_rad) < 1e-9
        assert abs(b.offset_lo_m - pose.y_m) < 1e-8 * rw.width_m and abs(b.offset_hi_m - pose.y_m) < 1e-8 * rw.width_m
        checked += 1
    assert checked >= 200


def test_given_hypothesis_interval_matches_the_hypothesis():
    """Handing the bounds their own hypothesis interval gives the same floats as without it."""
    cc, rw = CameraConfig(), RunwayConfig()
    cam = Camera(cc, rw)
    lb, hb = SideLineLateralBound(cc, rw), HeightBound(cc, rw)
    pose = Pose(60.0, 3.0, 6.0, math.radians(2.0), math.radians(3.0), math.radians(1.0))
    img = cam.render(pose)
    s = lb.side.side_lines(img)
    r5 = math.radians(5.0)
    assert lb.bound_lines(s, roll=(-r5, r5)) == lb.bound_lines(s)
    assert hb.bound(img) is not None and hb.bound(img, roll=(-math.radians(3.0), math.radians(3.0))) is not None


def test_banked_frame_is_bounded_and_tighter_than_the_hypothesis():
    """12 deg of bank at 14 m: the 3-deg hypothesis's height misses the truth, the measured roll's holds it."""
    cc, rw = CameraConfig(), RunwayConfig(width_m=30.0)
    cam, rb, hb = Camera(cc, rw), FlareRollBound(cc, rw), HeightBound(cc, rw)
    pose = Pose(-60.0, 2.0, 14.0, math.radians(12.0), math.radians(2.0), math.radians(3.0))
    img = cam.render(pose)
    b3 = hb.bound(img)
    assert b3 is not None and not b3.h_lo <= pose.z_m <= b3.h_hi
    r = rb.bound(img)
    assert r is not None, rb.last_reason
    assert r.roll_lo_rad <= pose.roll_rad <= r.roll_hi_rad and r.roll_hi_rad - r.roll_lo_rad < math.radians(2.0)
    b = hb.bound(img, roll=(r.roll_lo_rad, r.roll_hi_rad))
    assert b is not None and b.h_lo <= pose.z_m <= b.h_hi and b.theta_lo <= pose.pitch_rad <= b.theta_hi


def test_runway_bottom_in_view_is_refused():
    cc, rw = CameraConfig(), RunwayConfig()
    cam, rb = Camera(cc, rw), FlareRollBound(cc, rw)
    assert rb.bound(cam.render(Pose(-120.0, 0.0, 12.0, 0.0, math.radians(-2.0), 0.0))) is None
    assert rb.last_reason == "runway bottom in view"


def test_far_corner_row_bound_holds_the_far_corners():
    """The column-top bound on the far end's lower corner lies below both exactly projected far
    corners (tilt premise: |roll| + 5 deg), on every rendered frame where it exists."""
    seen, worst = 0, -math.inf
    for key, pose in sample_poses(300, 21):
        w, h, rwm, hfov = key
        cc = CameraConfig(width_px=w, height_px=h, hfov_deg=hfov, vfov_deg=vfov_deg(hfov, w, h))
        rw = RunwayConfig(width_m=rwm)
        cam = Camera(cc, rw)
        mask = cam.render(pose) != rw.background_level
        lit = np.flatnonzero(mask.any(axis=1))
        if len(lit) == 0:
            continue
        b = far_corner_row_bound(mask, int(lit[0]), math.tan(abs(pose.roll_rad) + math.radians(5.0)))
        if b is None:
            continue
        uv, z = cam.project(np.array([[rw.length_m, -rwm / 2, 0.0], [rw.length_m, rwm / 2, 0.0]]), pose)
        worst = max(worst, float(uv[:, 1].max()) - b)
        seen += 1
    assert seen >= 50
    assert worst < 0.0, worst
