"""Randomized containment of the lateral bounds (harness/vision/lateral.py), and their formulas
against exact projection.

Poses in the style of test_soundness.py (resolutions 160x120 to 1920x1440, runway widths
10-60 m, distance 30-1500 m, height on the 1:9 slope +-30 %, pitch +-10 deg) with roll
+-5 deg, yaw +-2 deg and a lateral offset up to +-1.5 runway widths. Every frame the
detector detects and the lateral model bounds must hold the true heading, offset and roll
(zero violations, each route separately too), and the intervals must be useful: median
widths at 640x480 below the tolerances in WIDTH_640 (measured on these 5,000 poses, seed
20240611: roll 0.0156 rad, yaw 0.00325 rad (0.19 deg), offset 1.57 m, offset / runway width
0.049; the tolerances are about 30 % above).

Cross-checks by other routes: the offset from the near corners and from the side lines,
and the heading from the near corners and from the vanishing point, must intersect on
every frame; and with exact projections as inputs (zero-width boxes) every formula must
return the true value (no small-angle step), over bank +-15 deg, yaw +-20 deg, offsets up
to 1.5 widths.
"""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest

from harness.config import Pose, RunwayConfig
from harness.vision.camera import Camera, CameraConfig
from harness.vision.detector import Detector, NotSeen
from harness.vision.lateral import LateralModel
from research.lateral_soundness import Setups, _vfov_deg, lateral_checks, sample_poses

N_POSES, SEED = 5000, 20240611
#: median width tolerances at 640x480 [rad, rad, m, runway widths]
WIDTH_640 = {"roll": 0.020, "yaw": 0.0042, "offset": 2.05, "offset_per_width": 0.064}


@pytest.fixture(scope="module")
def sweep():
    setups = Setups(height=False)
    n_det, bounded, bad, widths, disjoint = 0, 0, {}, {}, []
    for key, pose in sample_poses(N_POSES, SEED, roll_deg=5.0, yaw_deg=2.0, offset_widths=1.5):
        pipe, _, lm = setups(key)
        d = pipe.detector.detect(pipe.render(pose))
        if isinstance(d, NotSeen):
            continue
        n_det += 1
        b = lm.bound(d)
        if b is None:
            continue
        bounded += 1
        for q, (lo, hi, t) in lateral_checks(b, pose).items():
            if not (lo <= t <= hi):
                bad.setdefault(q, []).append((key, pose, lo, hi))
            if key[0] == 640:
                widths.setdefault(q, []).append(hi - lo)
        if key[0] == 640:
            widths.setdefault("offset_per_width", []).append((b.offset_hi_m - b.offset_lo_m) / key[2])
        # the refined roll lies inside the detector's
        assert d.roll_lo <= b.roll_lo_rad + 1e-12 and b.roll_hi_rad <= d.roll_hi + 1e-12
        for a, c in ((b.offset_lines_m, b.offset_corners_m), ((b.yaw_lo_rad, b.yaw_hi_rad), b.yaw_corners_rad)):
            if a is not None and c is not None and max(a[0], c[0]) > min(a[1], c[1]):
                disjoint.append((key, pose, a, c))
    return SimpleNamespace(n_det=n_det, bounded=bounded, bad=bad, widths=widths, disjoint=disjoint)


def test_lateral_intervals_hold_the_truth(sweep):
    print(f"\ndetected {sweep.n_det} of {N_POSES}, lateral bounds on {sweep.bounded}")
    assert sweep.n_det > 0.2 * N_POSES           # measured 1,899
    assert sweep.bounded > 0.9 * sweep.n_det     # measured 97 %: the identification check refuses few
    assert not sweep.bad, {q: v[:3] for q, v in sweep.bad.items()}


def test_routes_intersect(sweep):
    assert not sweep.disjoint, sweep.disjoint[:3]


def test_lateral_intervals_are_useful(sweep):
    med = {q: float(np.median(v)) for q, v in sweep.widths.items()}
    print({q: round(v, 5) for q, v in med.items()})
    for q, tol in WIDTH_640.items():
        assert med[q] < tol, (q, med[q], tol)
    # the refined roll is narrower than the detector's alone, the vanishing point's heading
    # far narrower than the corners'
    assert med["yaw"] < 0.1 * med["yaw_corners"]


# ------------------------------------------------------------------ exact projection


def _exact_detection(cam, cc, pose, width_m):
    """A detection-like record of zero-width boxes from the exact projection of ``pose``."""
    half = width_m / 2.0
    uv, _ = cam.project(np.array([[0.0, half, 0.0], [80.0, half, 0.0], [0.0, -half, 0.0], [80.0, -half, 0.0]]), pose)
    d = cam.to_camera(np.array([[1.0, 0.0, 0.0]]), pose)[0] - cam.to_camera(np.array([[0.0, 0.0, 0.0]]), pose)[0]
    v = (cc.fx_px * d[0] / d[2] + cc.cx_px, cc.fy_px * d[1] / d[2] + cc.cy_px)
    ql = (uv[1, 0] - uv[0, 0]) / (uv[1, 1] - uv[0, 1])
    qr = (uv[3, 0] - uv[2, 0]) / (uv[3, 1] - uv[2, 1])
    s = (uv[2, 1] - uv[0, 1]) / (uv[2, 0] - uv[0, 0])
    r = pose.roll_rad
    return SimpleNamespace(roll_lo=r - 0.01, roll_hi=r + 0.01, uv_v_lo=v, uv_v_hi=v, near_slope=(s, s),
                           corner_l_lo=tuple(uv[0]), corner_l_hi=tuple(uv[0]),
                           corner_r_lo=tuple(uv[2]), corner_r_hi=tuple(uv[2]),
                           side_slope_l=(ql, ql), side_slope_r=(qr, qr))


def test_formulas_are_exact_on_exact_projections():
    """Heading, both offset routes and the refined roll return the truth from exact inputs."""
    cc = CameraConfig()
    rng = np.random.default_rng(5)
    worst = {"yaw": 0.0, "offset_lines": 0.0, "offset_corners": 0.0, "roll": 0.0}
    n = 0
    refused = {"offset_lines": 0, "offset_corners": 0}
    for _ in range(1500):
        rw = float(rng.uniform(10, 60))
        rc = RunwayConfig(width_m=rw)
        cam, lm = Camera(cc, rc), LateralModel(cc, rc, roll_pieces=1)
        dist = math.exp(rng.uniform(math.log(30.0), math.log(1500.0)))
        pose = Pose(-dist, rng.uniform(-1.5, 1.5) * rw, dist / 9 * rng.uniform(0.7, 1.3),
                    math.radians(rng.uniform(-15, 15)), math.radians(rng.uniform(-10, 10)),
                    math.radians(rng.uniform(-20, 20)))
        d = _exact_detection(cam, cc, pose, rw)
        roll = lm.refined_roll(d, steps=40)
        if roll is None:
            continue
        n += 1
        worst["roll"] = max(worst["roll"], abs(roll[0] - pose.roll_rad), abs(roll[1] - pose.roll_rad))
        exact = (pose.roll_rad, pose.roll_rad)
        yaw, pitch = lm.heading(d, exact)
        worst["yaw"] = max(worst["yaw"], abs(yaw[0] - pose.yaw_rad), abs(yaw[1] - pose.yaw_rad))
        for name, f in (("offset_lines", lm.offset_from_side_lines), ("offset_corners", lm.offset_from_corners)):
            iv = f(d, yaw, pitch, exact)
            if iv is None:  # a side line within the roll of horizontal (1 + p t <= 0): refused
                refused[name] += 1
                continue
            worst[name] = max(worst[name], abs(iv[0] - pose.y_m) / rw, abs(iv[1] - pose.y_m) / rw)
    print(n, refused, worst)
    # refused: poses with a side line within the roll of horizontal (corners far outside
    # the image, which the detector does not detect)
    assert n > 1400 and max(refused.values()) < 0.08 * n
    assert worst["yaw"] < 1e-9 and worst["offset_lines"] < 1e-7 and worst["offset_corners"] < 1e-6
    # the refinement contracts to the truth from +-0.01 rad (to its 1e-12-rad step padding)
    assert worst["roll"] < 1e-9


def test_misread_frame_is_refused():
    """A frame the detector reads wrong (study pose: 1 runway width to the left, 5 m up, 14 deg
    bank, 17 deg yaw; the near edge leaves the image, so the 'vanishing point' is a runway
    corner): the vanishing point's heading would have the wrong sign, and the lateral model
    refuses the frame."""
    cc = CameraConfig(width_px=320, height_px=240, hfov_deg=32.0, vfov_deg=_vfov_deg(32.0, 320, 240))
    rc = RunwayConfig(width_m=51.6)
    pose = Pose(-60.689325, 51.212152, 5.171187, math.radians(13.83), math.radians(4.685), math.radians(-17.082))
    d = Detector(cc, rc).detect(Camera(cc, rc).render(pose))
    assert not isinstance(d, NotSeen)
    lm = LateralModel(cc, rc)
    yaw, _ = lm.heading(d, (d.roll_lo, d.roll_hi))
    assert not (yaw[0] <= pose.yaw_rad <= yaw[1])
    assert not d.border_clear
    assert lm.bound(d) is None


def test_a_detection_without_the_new_fields_gives_no_bound():
    cc, rc = CameraConfig(), RunwayConfig()
    d = Detector(cc, rc).detect(Camera(cc, rc).render(Pose(-400.0, 3.0, 44.0, 0.01, -0.1, 0.01)))
    assert LateralModel(cc, rc).bound(d) is not None
    import dataclasses
    assert LateralModel(cc, rc).bound(dataclasses.replace(d, side_slope_l=None, side_slope_r=None,
                                                          lit_top_row=None, border_clear=None)) is None
