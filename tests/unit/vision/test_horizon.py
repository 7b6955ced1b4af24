"""The horizon's bank and pitch bounds (harness/vision/horizon.py).

Randomized containment over 4,000 poses at 160x120 to 1920x1440 (32x24 and 50x37.5-deg
cameras), bank +-15 deg, yaw +-20 deg, pitch -10 to 15 deg, from 1,500 m out down to the
roll-out (camera 0.8 m up, where the runway's far end sits a pixel under the horizon): every
bound holds the true bank and pitch, and at 640x480 the median bank interval is under 0.03 deg
(measured 0.021 deg on these poses; seed 20251225). Cross-checks: the rendered sky is the set
of pixels whose ray points up (an exact test per pixel), the horizon's rows are those of ground
points 10^7 m away, the pairwise slope range is the one a linear program over the same columns
finds, and the runway's readers see, through ``ground``, bit for bit the image a camera
without a horizon renders.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.optimize import linprog

from harness.config import Pose, RunwayConfig
from harness.vision.camera import Camera, CameraConfig, cam_from_runway
from harness.vision.detector import Detector, NotSeen
from harness.vision.faults import FaultInjector, FaultsConfig
from harness.vision.height import END_TILT_EXTRA_RAD, HeightBound
from harness.vision.horizon import (OFF_HORIZON, BOUND_COLUMNS, HorizonBound, horizon_rows,
                                    vanishing_point_meets_horizon)
from harness.vision.lateral_flare import SideLineLateralBound
from harness.vision.pipeline import VisionPipeline
from research.lateral_soundness import sample_poses as lateral_poses
from research.studyio import vfov_deg

N_POSES, SEED = 4000, 20251225
#: low poses for the flare's bounds read with the horizon
N_FLARE_POSES = 1000
RESOLUTIONS = ((160, 120), (320, 240), (640, 480), (1920, 1440))
#: median bank interval width at 640x480 [deg] (measured 0.021)
ROLL_WIDTH_640_DEG = 0.03


def _setup(w, h, hfov=32.0, horizon=True):
    cfg = CameraConfig(width_px=w, height_px=h, hfov_deg=hfov, vfov_deg=hfov * 0.75, horizon=horizon)
    rw = RunwayConfig()
    return cfg, rw, Camera(cfg, rw), HorizonBound(cfg, rw)


def sample_poses(n, seed):
    """(resolution, hfov, pose): a third on the approach, a third low over the runway, a
    third in any attitude of the box at any height."""
    rng = np.random.default_rng(seed)
    for i in range(n):
        w, h = RESOLUTIONS[rng.integers(len(RESOLUTIONS))]
        hfov = (32.0, 50.0)[rng.integers(2)]
        kind = i % 3
        if kind == 0:
            x = -rng.uniform(30, 1500)
            z = -x / 9 * rng.uniform(0.7, 1.3)
        elif kind == 1:
            x, z = rng.uniform(-50, 800), rng.uniform(0.8, 6.0)
        else:
            x, z = rng.uniform(-1500, 900), rng.uniform(0.8, 200.0)
        yield (w, h, hfov), Pose(x_m=x, y_m=rng.uniform(-30, 30), z_m=z,
                                 roll_rad=math.radians(rng.uniform(-15, 15)),
                                 pitch_rad=math.radians(rng.uniform(-10, 15)),
                                 yaw_rad=math.radians(rng.uniform(-20, 20)))


@pytest.fixture(scope="module")
def containment():
    setups, bounded, bad, widths = {}, 0, [], []
    for key, pose in sample_poses(N_POSES, SEED):
        if key not in setups:
            setups[key] = _setup(*key)
        _, _, cam, hb = setups[key]
        b = hb.bound(cam.render(pose))
        if b is None:
            continue
        bounded += 1
        if not (b.roll_lo_rad <= pose.roll_rad <= b.roll_hi_rad and b.pitch_lo_rad <= pose.pitch_rad <= b.pitch_hi_rad):
            bad.append((key, pose, b))
        if key[:2] == (640, 480):
            widths.append(math.degrees(b.roll_hi_rad - b.roll_lo_rad))
    return bounded, bad, widths


def test_every_bound_holds_the_true_bank_and_pitch(containment):
    bounded, bad, _ = containment
    assert not bad, f"{len(bad)} of {bounded} bounds miss the truth, first {bad[0]}"
    # the horizon is in view on most of these poses (not with the nose 12 deg up or more)
    assert bounded > 0.75 * N_POSES


def test_the_bank_interval_is_narrow(containment):
    _, _, widths = containment
    assert len(widths) > 300
    assert float(np.median(widths)) < ROLL_WIDTH_640_DEG


@pytest.mark.parametrize("w,h", RESOLUTIONS)
def test_the_sky_is_every_pixel_whose_ray_points_up(w, h):
    cfg, rw, cam, _ = _setup(w, h)
    rng = np.random.default_rng(7)
    jj, ii = np.mgrid[0:h, 0:w]
    for _ in range(20):
        pose = Pose(x_m=-rng.uniform(0, 1000), y_m=rng.uniform(-20, 20), z_m=rng.uniform(1, 120),
                    roll_rad=math.radians(rng.uniform(-15, 15)), pitch_rad=math.radians(rng.uniform(-10, 10)),
                    yaw_rad=math.radians(rng.uniform(-20, 20)))
        n = cam_from_runway(pose) @ np.array([0.0, 0.0, 1.0])
        up = n[0] * (ii - cfg.cx_px) / cfg.fx_px + n[1] * (jj - cfg.cy_px) / cfg.fy_px + n[2]
        sky = cam.render(pose) == rw.sky_level
        # a ray within rounding of the horizontal may fall either way
        assert not np.any(sky & (up < -1e-12))
        assert not np.any(~sky & (up > 1e-12) & (cam.render(pose) == rw.background_level))


def test_the_horizon_rows_are_the_far_ground_points_rows():
    cfg, _, cam, _ = _setup(640, 480)
    pose = Pose(x_m=-400.0, y_m=3.0, z_m=45.0, roll_rad=math.radians(8.0), pitch_rad=math.radians(-2.0),
                yaw_rad=math.radians(12.0))
    v = horizon_rows(cfg, pose)
    # ground points 1e7 m away in directions around the nose
    az = pose.yaw_rad + np.radians(np.linspace(-14, 14, 9))
    far = np.stack([1e7 * np.cos(az), 1e7 * np.sin(az), np.zeros_like(az)], axis=1)
    uv, depth = cam.project(far, pose)
    assert np.all(depth > 0)
    expect = np.interp(uv[:, 0], np.arange(cfg.width_px), v)
    # a point 1e7 m away lies 45 m / 1e7 m = 4.5e-6 rad under the horizon: well under 0.01 px
    np.testing.assert_allclose(uv[:, 1], expect, atol=0.01)


def test_the_slope_range_is_the_linear_programs():
    """The pairwise intersection against an LP over (slope, offset) on the same columns."""
    cfg, rw, cam, hb = _setup(320, 240)
    rng = np.random.default_rng(3)
    for _ in range(30):
        pose = Pose(x_m=-300.0, y_m=0.0, z_m=30.0, roll_rad=math.radians(rng.uniform(-15, 15)),
                    pitch_rad=math.radians(rng.uniform(-5, 5)), yaw_rad=0.0)
        img = cam.render(pose)
        b = hb.bound(img)
        cols = hb._cols
        run = (img[:, cols] == rw.sky_level).sum(axis=0).astype(float)
        # v_c = c0 + s c within (run - 1, run]: rows s c + c0 <= run and -(s c + c0) <= 1 - run
        A = np.concatenate([np.stack([cols, np.ones_like(cols)], 1), -np.stack([cols, np.ones_like(cols)], 1)])
        ub = np.concatenate([run, 1.0 - run])
        lo = linprog([1, 0], A_ub=A, b_ub=ub, bounds=[(None, None)] * 2).x[0]
        hi = linprog([-1, 0], A_ub=A, b_ub=ub, bounds=[(None, None)] * 2).x[0]
        k = cfg.fx_px / cfg.fy_px
        # the same range, widened by the rows' rounding margin (ROW_EPS_PX) only
        assert -math.atan(hi * k) - 1e-8 < b.roll_lo_rad <= -math.atan(hi * k) + 1e-12
        assert -math.atan(lo * k) - 1e-12 <= b.roll_hi_rad < -math.atan(lo * k) + 1e-8
        assert b.columns == BOUND_COLUMNS


@pytest.mark.parametrize("w,h", ((160, 120), (640, 480)))
def test_the_runway_readers_see_the_image_without_a_horizon(w, h):
    cfg, rw, cam, hb = _setup(w, h)
    _, _, plain, _ = _setup(w, h, horizon=False)
    det = Detector(cfg, rw)
    rng = np.random.default_rng(11)
    seen = 0
    for _ in range(40):
        pose = Pose(x_m=-rng.uniform(40, 500), y_m=rng.uniform(-5, 5), z_m=0.0,
                    roll_rad=math.radians(rng.uniform(-5, 5)), pitch_rad=math.radians(rng.uniform(-4, 6)),
                    yaw_rad=math.radians(rng.uniform(-3, 3)))
        pose = Pose(x_m=pose.x_m, y_m=pose.y_m, z_m=-pose.x_m / 9, roll_rad=pose.roll_rad,
                    pitch_rad=pose.pitch_rad, yaw_rad=pose.yaw_rad)
        ground, old = hb.ground(cam.render(pose)), plain.render(pose)
        np.testing.assert_array_equal(ground, old)
        seen += not isinstance(det.detect(ground), NotSeen)
    assert seen > 10


@pytest.mark.parametrize("fault", [{"noise_sigma": 2.0}, {"blur_px": 1.0}, {"salt_prob": 0.002},
                                   {"occlusion_fraction": 0.3}, {"dropout_prob": 1.0}])
def test_a_faulty_frame_is_bounded_soundly_or_not_at_all(fault):
    cfg, rw, cam, hb = _setup(640, 480)
    inj = FaultInjector(FaultsConfig(**fault), 5, rw)
    rng = np.random.default_rng(5)
    for k in range(30):
        pose = Pose(x_m=-rng.uniform(50, 1000), y_m=0.0, z_m=rng.uniform(2, 100),
                    roll_rad=math.radians(rng.uniform(-15, 15)), pitch_rad=math.radians(rng.uniform(-8, 8)),
                    yaw_rad=math.radians(rng.uniform(-20, 20)))
        b = hb.bound(inj.corrupt(k, cam.render(pose)))
        if b is not None:
            assert b.roll_lo_rad <= pose.roll_rad <= b.roll_hi_rad
            assert b.pitch_lo_rad <= pose.pitch_rad <= b.pitch_hi_rad


def test_no_sky_no_bound():
    cfg, rw, _, hb = _setup(320, 240, horizon=False)
    assert hb.bound(np.full((240, 320), rw.background_level, np.uint8)) is None
    assert hb.bound(np.full((240, 320), rw.sky_level, np.uint8)) is None


#: beside the runway, banked 11.5 deg: the far end, cut by the bottom border, reads as the
#: right side edge; its corner with the left edge is 300 m ahead, 22 px under the horizon
FAR_END_AS_SIDE = ((1920, 1440, 58.8, 32.0),
                   Pose(x_m=665.3, y_m=42.0, z_m=3.08, roll_rad=math.radians(-11.51),
                        pitch_rad=math.radians(9.94), yaw_rad=math.radians(2.23)))


def _flare_setup(w, h, rw_m, hfov):
    cfg = CameraConfig(width_px=w, height_px=h, hfov_deg=hfov, vfov_deg=vfov_deg(hfov, w, h), horizon=True)
    rw = RunwayConfig(width_m=rw_m)
    return Camera(cfg, rw), HorizonBound(cfg, rw), HeightBound(cfg, rw), SideLineLateralBound(cfg, rw)


def test_a_far_end_read_as_a_side_edge_is_refused():
    key, pose = FAR_END_AS_SIDE
    cam, hz, hb, lat = _flare_setup(*key)
    img = cam.render(pose)
    b, ground = hz.bound(img), hz.ground(img)
    roll, pitch = (b.roll_lo_rad, b.roll_hi_rad), (b.pitch_lo_rad, b.pitch_hi_rad)
    slope = math.tan(max(map(abs, roll)) + END_TILT_EXTRA_RAD)
    # skipping the far end's rows by the rows' width reads the far end as the right side edge:
    # two lines leaning the same way, meeting at the far corner, under the horizon
    s = hb.side_lines(ground, far_slope=slope, far_profile=True)
    assert s is not None and s.ql[0] > 0 and s.qr[0] > 0
    assert not vanishing_point_meets_horizon(s.xv, s.yv, roll, pitch)
    # skipped by its span from the top row, no rows are left to read
    assert hb.side_lines(ground, far_slope=slope, far_profile=True, far_span=True) is None
    assert hb.bound(ground, roll=roll, far_profile=True, pitch=pitch) is None
    assert lat.bound(ground, roll=roll, far_profile=True, pitch=pitch) is None


def test_the_flare_bounds_with_the_horizon_hold_the_truth_beside_and_over_the_runway():
    """Low poses (camera 0.8-6 m up, 50 m before the runway to 800 m along it, up to one and a
    half runway widths to the side, bank +-15 deg, yaw +-20 deg; half of them beside the runway
    and banked towards it, where a far end or a near edge reads as a side edge): every height,
    pitch, heading and offset bound read with the horizon's bank and pitch holds the truth."""
    rng = np.random.default_rng(20251226)
    counts = {"h": 0, "side": 0}
    for i in range(N_FLARE_POSES):
        w, h = ((320, 240), (640, 480), (1920, 1440))[rng.integers(3)]
        rw_m, hfov = float(rng.uniform(15, 60)), (32.0, 50.0)[rng.integers(2)]
        cam, hz, hb, lat = _flare_setup(w, h, rw_m, hfov)
        if i % 2:
            x, y, r = rng.uniform(-50, 800), rng.uniform(-1.5, 1.5), rng.uniform(-15, 15)
        else:
            # where misreadings live: beside the runway, banked towards it, far along it
            side = rng.choice((-1.0, 1.0))
            x, y, r = rng.uniform(300, 800), side * rng.uniform(0.5, 1.5), -side * rng.uniform(7, 15)
        pose = Pose(x_m=x, y_m=y * rw_m, z_m=rng.uniform(0.8, 6.0), roll_rad=math.radians(r),
                    pitch_rad=math.radians(rng.uniform(-10, 15)), yaw_rad=math.radians(rng.uniform(-20, 20)))
        img = cam.render(pose)
        b = hz.bound(img)
        if b is None:
            continue
        ground = hz.ground(img)
        roll, pitch = (b.roll_lo_rad, b.roll_hi_rad), (b.pitch_lo_rad, b.pitch_hi_rad)
        hm = hb.bound(ground, roll=roll, far_profile=True, pitch=pitch)
        if hm is not None:
            counts["h"] += 1
            assert hm.h_lo <= pose.z_m <= hm.h_hi, pose
            assert hm.theta_lo <= pose.pitch_rad <= hm.theta_hi, pose
        lb = lat.bound(ground, roll=roll, far_profile=True, pitch=pitch)
        if lb is not None:
            counts["side"] += 1
            assert lb.yaw_lo_rad <= pose.yaw_rad <= lb.yaw_hi_rad, pose
            assert lb.offset_lo_m <= pose.y_m <= lb.offset_hi_m, pose
    # the bounds exist often enough for the check to mean something
    assert counts["h"] >= 60 and counts["side"] >= 60, counts


#: 17.6 m beside a 22.2-m runway's edge, 45 m before it, banked 13.9 deg: the detector reads
#: the runway's beginning as a side line and the near side edge as the beginning
BEGINNING_AS_SIDE = ((1920, 1440, 22.2),
                     Pose(x_m=-44.602, y_m=-28.688, z_m=4.178, roll_rad=-0.242013,
                          pitch_rad=0.085063, yaw_rad=0.232510))


def test_a_detection_whose_side_lines_miss_the_horizon_is_refused():
    (w, h, rw_m), pose = BEGINNING_AS_SIDE
    vfov = vfov_deg(32.0, w, h)
    # without the sky the detection stands, and its bank interval misses the truth
    plain = VisionPipeline(CameraConfig(width_px=w, height_px=h, hfov_deg=32.0, vfov_deg=vfov),
                           RunwayConfig(width_m=rw_m))
    d = plain.see(pose).detection
    assert not isinstance(d, NotSeen) and not (d.roll_lo <= pose.roll_rad <= d.roll_hi)
    # with it, the side lines' vanishing point is off the horizon: no detection
    sky = VisionPipeline(CameraConfig(width_px=w, height_px=h, hfov_deg=32.0, vfov_deg=vfov, horizon=True),
                         RunwayConfig(width_m=rw_m))
    seen = sky.see(pose)
    assert seen.horizon is not None and seen.horizon.roll_lo_rad <= pose.roll_rad <= seen.horizon.roll_hi_rad
    assert isinstance(seen.detection, NotSeen) and seen.detection.reason == OFF_HORIZON
    # the image the detector read is the sky-less one, bit for bit
    assert np.array_equal(seen.image, plain.render(pose))


def test_true_side_lines_always_meet_the_horizon():
    """On approach poses banked to 15 deg, yawed to 20 deg and offset to 1.5 runway widths
    (the lateral study's generator), every detection the sky-less image gives passes the
    horizon's check, with the same vanishing point box: the check refuses misreadings only."""
    dets = 0
    for (w, h, rw_m), pose in lateral_poses(1000, 20251227):
        vfov = vfov_deg(32.0, w, h)
        cfg = CameraConfig(width_px=w, height_px=h, hfov_deg=32.0, vfov_deg=vfov, horizon=True)
        cam, hz = Camera(cfg, RunwayConfig(width_m=rw_m)), HorizonBound(cfg, RunwayConfig(width_m=rw_m))
        img = cam.render(pose)
        b = hz.bound(img)
        d = Detector(cfg, RunwayConfig(width_m=rw_m)).detect(hz.ground(img))
        if b is None or isinstance(d, NotSeen):
            continue
        dets += 1
        assert d.roll_lo <= pose.roll_rad <= d.roll_hi, pose
        assert hz.meets(d, b), pose
    assert dets >= 150, dets
