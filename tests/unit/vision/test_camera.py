"""Camera: projection against cv2.projectPoints, attitude conventions, and the
OpenCV fill rule the detector relies on."""

from __future__ import annotations

import math

import cv2
import numpy as np
import pytest

from harness.vision.camera import Camera, FILL_SHIFT, body_to_runway, cam_from_runway, split_at_rows
from harness.vision.camera import CameraConfig
from harness.config import Pose, RunwayConfig
from harness.errors import SettingsError


def _random_pose(rng):
    d = rng.uniform(30, 1500)
    return Pose(-d, rng.uniform(-5, 5), d / 9 * rng.uniform(0.7, 1.3),
                rng.uniform(-0.1, 0.1), rng.uniform(-0.2, 0.2), rng.uniform(-0.05, 0.05))


def test_project_matches_cv2_projectpoints():
    """Independent implementation: cv2.projectPoints; tolerance 1e-6 px."""
    rng = np.random.default_rng(0)
    cam = Camera(CameraConfig(), RunwayConfig())
    for _ in range(50):
        pose = _random_pose(rng)
        pts = np.column_stack([rng.uniform(0, 1000, 20), rng.uniform(-30, 30, 20), np.zeros(20)])
        uv, depth = cam.project(pts, pose)
        rot = cam_from_runway(pose)
        tvec = -rot @ np.array([pose.x_m, pose.y_m, pose.z_m])
        rvec, _ = cv2.Rodrigues(rot)
        ref, _ = cv2.projectPoints(pts, rvec, tvec, cam.K, None)
        assert np.all(depth > 0)
        np.testing.assert_allclose(uv, ref.reshape(-1, 2), atol=1e-6, rtol=0)


def test_intrinsics_and_pixel_centres():
    cam = Camera(CameraConfig(width_px=640, height_px=480, hfov_deg=32, vfov_deg=24), RunwayConfig())
    assert cam.cx == 319.5 and cam.cy == 239.5
    assert cam.fx == pytest.approx(320 / math.tan(math.radians(16)), rel=1e-12)
    assert cam.fy == pytest.approx(240 / math.tan(math.radians(12)), rel=1e-12)
    # a point on the optical axis projects to the principal point
    pose = Pose(-100, 0, 0, 0, 0, 0)
    uv, _ = cam.project(np.array([[0.0, 0.0, 0.0]]), pose)
    np.testing.assert_allclose(uv[0], [cam.cx, cam.cy], atol=1e-12)
    # the image edge (u = -0.5) is at hfov / 2 to the left (+y)
    uv, _ = cam.project(np.array([[0.0, 100 * math.tan(math.radians(16)), 0.0]]), pose)
    assert uv[0, 0] == pytest.approx(-0.5, abs=1e-9)


def test_attitude_conventions():
    p, w = 0.1, 0.2
    R = body_to_runway(Pose(0, 0, 0, 0.0, p, w))
    np.testing.assert_allclose(R[:, 0], [math.cos(p) * math.cos(w), math.cos(p) * math.sin(w), math.sin(p)], atol=1e-15)
    # roll positive = right wing (-left axis) down
    R = body_to_runway(Pose(0, 0, 0, 0.1, 0, 0))
    assert -R[2, 1] < 0
    # nose up: a point below the optical axis appears lower (larger v)
    cam = Camera(CameraConfig(), RunwayConfig())
    uv0, _ = cam.project(np.array([[0.0, 0, 0]]), Pose(-200, 0, 20, 0, 0, 0))
    uv1, _ = cam.project(np.array([[0.0, 0, 0]]), Pose(-200, 0, 20, 0, 0.02, 0))
    assert uv1[0, 1] > uv0[0, 1]


def test_render_levels_and_shape():
    rc = RunwayConfig()
    cam = Camera(CameraConfig(), rc)
    img = cam.render(Pose(-250, 0, 250 / 9, 0, 0, 0))
    assert img.dtype == np.uint8 and img.shape == (480, 640)
    assert set(np.unique(img)) == {rc.background_level, rc.runway_level, rc.marker_level}
    # runway behind the camera: nothing drawn, no exception
    img = cam.render(Pose(-250, 0, 30, 0, 0, math.pi))
    assert (img == rc.background_level).all()


def test_render_near_plane_and_border_clipping_is_float():
    """Very close to the runway, vertices lie far outside the image and behind the
    camera; the float clipping keeps the fill equal to the true polygon away
    from its edges (pixel centres more than 2 px inside are lit)."""
    rc = RunwayConfig()
    cam = Camera(CameraConfig(), rc)
    pose = Pose(-5, 0, 3, 0.02, -0.1, 0.01)
    img = cam.render(pose)
    # ground point for every pixel centre
    v, u = np.mgrid[0:480, 0:640]
    rays_c = np.stack([(u - cam.cx) / cam.fx, (v - cam.cy) / cam.fy, np.ones_like(u, float)], -1)
    rays_w = rays_c @ cam_from_runway(pose)  # = R^T ray
    t = -pose.z_m / rays_w[..., 2]
    gx = pose.x_m + t * rays_w[..., 0]
    gy = pose.y_m + t * rays_w[..., 1]
    inside = (t > 0) & (gx > 0) & (gx < rc.length_m) & (np.abs(gy) < rc.width_m / 2)
    # erode by 2 px
    core = cv2.erode(inside.astype(np.uint8), np.ones((5, 5), np.uint8)).astype(bool)
    assert core.sum() > 1000
    assert (img[core] != rc.background_level).all()


def _ref_fill(poly_fixed, shape, shift):
    """Reference of OpenCV's scanline fill (without the outline): vertex y
    rounded to a row, rows y0 <= y < y1 per edge, ceil(x_left)..floor(x_right)."""
    H, W = shape
    one = 1 << shift
    xs = poly_fixed[:, 0] / one
    ys = np.floor((poly_fixed[:, 1] + one // 2) / one)
    out = np.zeros(shape, bool)
    n = len(xs)
    for y in range(H):
        cross = []
        for i in range(n):
            x0, y0, x1, y1 = xs[i - 1], ys[i - 1], xs[i], ys[i]
            if y0 == y1:
                continue
            if y0 > y1:
                x0, y0, x1, y1 = x1, y1, x0, y0
            if y0 <= y < y1:
                cross.append(x0 + (x1 - x0) * (y - y0) / (y1 - y0))
        cross.sort()
        for a, b in zip(cross[::2], cross[1::2]):
            lo, hi = max(int(math.ceil(a + 1e-6)), 0), min(int(math.floor(b - 1e-6)), W - 1)
            if hi >= lo:
                out[y, lo : hi + 1] = True
    return out


def test_opencv_fill_rule_as_documented():
    """OpenCV fills at least the rounded-row scanline set (up to 1e-6 px ties),
    and every extra (outline) pixel lies within 1 + k/2 + 1/2 px of an edge of
    the rounded polygon in its row (k = |dx/dy| of that edge) -- the rule the
    detector's margins are derived from."""
    rng = np.random.default_rng(5)
    H, W = 60, 80
    for _ in range(200):
        c = rng.uniform([10, 10], [70, 50])
        ang = np.sort(rng.uniform(0, 2 * np.pi, 4))
        rad = rng.uniform(3, 25, 4)
        poly = c + np.column_stack([rad * np.cos(ang), rad * np.sin(ang) * rng.uniform(0.1, 1)])
        # inside the image: OpenCV's integer clipping is avoided by the renderer
        poly = np.clip(poly, [1, 1], [W - 2, H - 2])
        pf = np.round(poly * (1 << FILL_SHIFT)).astype(np.int32)
        img = np.zeros((H, W), np.uint8)
        cv2.fillPoly(img, pf.reshape(1, -1, 2), 255, lineType=cv2.LINE_8, shift=FILL_SHIFT)
        lit = img > 0
        ref = _ref_fill(pf, (H, W), FILL_SHIFT)
        assert not (ref & ~lit).any()
        extra = np.argwhere(lit & ~ref)
        xs = pf[:, 0] / (1 << FILL_SHIFT)
        ys = np.floor((pf[:, 1] + (1 << FILL_SHIFT) // 2) / (1 << FILL_SHIFT))
        for y, x in extra:
            ok = False
            for i in range(len(xs)):
                x0, y0, x1, y1 = xs[i - 1], ys[i - 1], xs[i], ys[i]
                if min(y0, y1) - 1 <= y <= max(y0, y1) + 1:
                    if y0 == y1:
                        ok |= min(x0, x1) - 1.5 <= x <= max(x0, x1) + 1.5
                    else:
                        k = abs((x1 - x0) / (y1 - y0))
                        yy = min(max(y, min(y0, y1)), max(y0, y1))
                        xe = x0 + (x1 - x0) * (yy - y0) / (y1 - y0)
                        ok |= abs(x - xe) <= 1.0 + 0.5 * k + 0.5 + 1e-9
            assert ok, (y, x)


def test_row_split_fill_rule():
    """With the polygon split at integer rows (what Camera.render does), the
    first / last lit column of a row is the rounded edge position, shifted by
    ceil(n/2) - 1 (left edge) or floor(n/2) (right edge) for a Bresenham run of
    n px to the next row -- exactly, up to the 1/256-px vertex quantization.
    The detector's side margins (``side_margins``) follow from this rule."""
    from harness.vision.detector import side_margins

    rng = np.random.default_rng(8)
    H, W = 120, 200
    n_rows = 0
    for _ in range(1500):
        # a trapezoid with a near-horizontal top and bottom and slanted sides
        y0, y1 = rng.uniform(5, 40), rng.uniform(70, 115)
        xl0, xr0 = rng.uniform(60, 95), rng.uniform(105, 140)
        kl, kr = rng.uniform(-4, 1.5), rng.uniform(-1.5, 4)
        tl, tr = rng.uniform(-0.2, 0.2), rng.uniform(-0.2, 0.2)
        pa = np.array([[xl0, y0], [xr0, y0 + tl], [xr0 + kr * (y1 - y0), y1 + tr], [xl0 + kl * (y1 - y0), y1]])
        if pa[:, 0].min() < 2 or pa[:, 0].max() > W - 3 or pa[3, 0] > pa[2, 0] - 10:
            continue
        pf = np.round(split_at_rows(pa) * (1 << FILL_SHIFT)).astype(np.int32)
        img = np.zeros((H, W), np.uint8)
        cv2.fillPoly(img, pf.reshape(1, -1, 2), 255, lineType=cv2.LINE_8, shift=FILL_SHIFT)
        for v in range(int(math.ceil(y0 + 0.2)) + 2, int(math.floor(y1 - 0.2)) - 1):
            row = img[v] > 0  # rows clear of the corners
            L, R = int(np.argmax(row)), W - 1 - int(np.argmax(row[::-1]))
            xl = pa[0, 0] + (pa[3, 0] - pa[0, 0]) * (v - pa[0, 1]) / (pa[3, 1] - pa[0, 1])
            xr = pa[1, 0] + (pa[2, 0] - pa[1, 0]) * (v - pa[1, 1]) / (pa[2, 1] - pa[1, 1])
            lo_l, hi_l, _, _ = side_margins(abs(kl))
            _, _, lo_r, hi_r = side_margins(abs((pa[2, 0] - pa[1, 0]) / (pa[2, 1] - pa[1, 1])))
            assert L - lo_l <= xl <= L + hi_l, (v, L, xl, kl)
            assert R - lo_r <= xr <= R + hi_r, (v, R, xr, kr)
            n_rows += 1
    assert n_rows > 10000


def test_invalid_config_raises():
    """The declared bounds hold for settings built in Python too (not only from YAML)."""
    with pytest.raises(SettingsError, match="hfov_deg"):
        CameraConfig(hfov_deg=0.0)
    with pytest.raises(SettingsError, match="levels"):
        RunwayConfig(marker_level=255)
