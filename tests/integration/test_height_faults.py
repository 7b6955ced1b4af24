"""The flare's height bound under image faults (harness.vision.height): it reads the image
as the detector would (strict: a grey level the rasterizer cannot produce gives no bound;
robust: the detector's cleaning and margins) and refuses an occluder's boundary for a side
edge, so every bound it gives still contains the true height and pitch; and the loop never
bounds a frame delivered twice against the present pose."""

from __future__ import annotations

import numpy as np
import pytest

import harness
from harness.config import Pose, RunwayConfig
from harness.vision.camera import Camera, CameraConfig
from harness.vision.detector import ImageTolerance
from harness.vision.faults import FaultInjector, FaultsConfig
from harness.vision.height import HeightBound

from height_poses import _poses

FAULTS = {
    "blur 0.7, robust": dict(blur_px=0.7, robust_detector=True),
    "noise 5, robust": dict(noise_sigma=5.0, robust_detector=True),
    "salt 1e-3, robust": dict(salt_prob=0.001, robust_detector=True),
    "noise 20, robust": dict(noise_sigma=20.0, robust_detector=True),
    "salt 1e-3, strict": dict(salt_prob=0.001),
    "dropouts 30 %": dict(dropout_prob=0.3),
    "occlusion 0.2": dict(occlusion_fraction=0.2),
    "occlusion 0.35": dict(occlusion_fraction=0.35),
}


def _bounds(faults: FaultsConfig, n: int, seed: int, tolerance="faults"):
    cam_cfg, rw = CameraConfig(width_px=640, height_px=480), RunwayConfig()
    if tolerance == "faults":
        tolerance = ImageTolerance.for_faults(faults) if faults.robust_detector else None
    cam, hb = Camera(cam_cfg, rw), HeightBound(cam_cfg, rw, tolerance=tolerance)
    inject = FaultInjector(faults, seed, rw)
    out = []
    for k, pose in enumerate(_poses(np.random.default_rng(seed), n, 3.0)):
        out.append((pose, hb.bound(inject.corrupt(k, cam.render(pose)))))
    return out


def _misses(bounds):
    return [(p, b) for p, b in bounds if b is not None and not (
        b.h_lo <= p.z_m <= b.h_hi and b.theta_lo <= p.pitch_rad <= b.theta_hi)]


@pytest.mark.parametrize("name", list(FAULTS))
def test_every_bound_under_a_fault_contains_the_truth(name):
    bounds = _bounds(FaultsConfig(**FAULTS[name]), 400, 23)
    assert _misses(bounds) == []
    # and the fault leaves bounds to check (these poses: 99-349 of 400)
    assert sum(b is not None for _, b in bounds) >= 80, name


@pytest.mark.parametrize("faults", [dict(blur_px=0.7), dict(noise_sigma=5.0)])
def test_a_strict_bound_refuses_grey_levels_the_rasterizer_cannot_produce(faults):
    assert all(b is None for _, b in _bounds(FaultsConfig(**faults), 100, 24))
    # the same poses, clean, are bounded: the refusal is the fault's
    assert sum(b is not None for _, b in _bounds(FaultsConfig(), 100, 24)) >= 50


def test_without_the_blur_margin_the_bound_misses():
    """The robust margin is what keeps a blurred image's bound sound (the loop passed
    none before the robust bound: 504 of 521 frames of a blurred headwind5 run missed)."""
    bounds = _bounds(FaultsConfig(blur_px=0.7, robust_detector=True), 200, 25,
                     tolerance=ImageTolerance(True, True, 0.0))
    assert len(_misses(bounds)) >= 3           # 6 of these 200 poses


def test_an_occluders_vertical_boundary_is_no_side_edge():
    """A pose of a faults-landing run (occlusion 0.2, strict; 1.86 m up, pitched 12.6 deg
    nose down, past the threshold): the occluder's boundary column is the only left edge.
    Read as a side edge, it bounded the height in [2.55, 5.10] m; the detector's
    vertical-edge check refuses it, here as in the detector."""
    cam_cfg, rw = CameraConfig(width_px=640, height_px=480), RunwayConfig()
    pose = Pose(1.4005, -0.0799, 1.8618, -0.0002148, -0.22061, -0.0004163)
    image = FaultInjector(FaultsConfig(occlusion_fraction=0.2), 0, rw).corrupt(0, Camera(cam_cfg, rw).render(pose))
    assert HeightBound(cam_cfg, rw).bound(image) is None
    # unoccluded, the same pose is bounded and contained
    b = HeightBound(cam_cfg, rw).bound(Camera(cam_cfg, rw).render(pose))
    assert b is not None and b.h_lo <= pose.z_m <= b.h_hi


def test_a_duplicated_frame_is_not_bounded_against_the_present_pose():
    s = harness.load_scenario("linear-headwind5", overrides={
        "controller.kind": "landing_mpc", "flare.kind": "exp_sink", "faults.duplicate_prob": 0.3,
        "stop.max_time_s": 2.0})
    run = harness.run(s)
    ts = run.timeseries
    stale = ts["detect_reason"].astype(str).str.startswith("stale frame")
    assert stale.sum() >= 20
    assert ts.loc[stale, "h_lo"].isna().all()
    assert ts.loc[~stale, "h_lo"].notna().sum() >= 20
    assert run.summary["interval_violations"] == 0
