"""Detector under image faults: strict mode never returns an unsound detection;
robust mode (ImageTolerance) meets its measured containment rate.

Poses: distance 35-400 m on the 1:9 slope, pitch -8..5 deg, roll/yaw within
1 deg, lateral offset within 2 m, 640x480 (scripts/fault_containment.py)."""

from __future__ import annotations

import numpy as np
import pytest

from research.fault_containment import count, random_poses

from harness.vision.camera import Camera
from harness.vision.camera import CameraConfig
from harness.vision.faults import FaultsConfig
from harness.config import GlideSlopeConfig, RunwayConfig
from harness.vision.detector import Why, Detector, ImageTolerance, NotSeen
from harness.vision.faults import FaultInjector
from harness.vision.measurement import MeasurementModel
from harness.vision.pipeline import VisionPipeline

CC, RC = CameraConfig(), RunwayConfig()
CAM, MM = Camera(CC, RC), MeasurementModel(CC, RC, GlideSlopeConfig())
POSES = list(random_poses(150, np.random.default_rng(17)))
CLEAN = [CAM.render(p) for p in POSES]

# fault -> (strict-mode detections, least robust-mode share of the poses detected).
# Strict: NONE = exactly none (a grey level or lit pixel the rasterizer cannot
# produce makes the frame "not seen"), else the least share detected. Measured on
# these 150 poses (clean: 147 detected): robust salt 1e-3 116, noise 5 147,
# noise 20 135, blur 0.7 147, blur 1.5 118, occlusion 0.2 143 (strict 143),
# occlusion 0.35 122 (strict 119); salt 1e-2 and occlusion >= 0.5 detect none in
# either mode (no floor claimed). Every robust detection must be sound (the
# measured containment is 100 %; README, 600 poses).
NONE = "none"
CASES = {
    "salt 1e-3": (FaultsConfig(salt_prob=1e-3), NONE, 0.70),
    "salt 1e-2": (FaultsConfig(salt_prob=1e-2), NONE, 0.0),
    "noise 5": (FaultsConfig(noise_sigma=5.0), NONE, 0.93),
    "noise 20": (FaultsConfig(noise_sigma=20.0), NONE, 0.83),
    "blur 0.7": (FaultsConfig(blur_px=0.7), NONE, 0.93),
    "blur 1.5": (FaultsConfig(blur_px=1.5), NONE, 0.72),
    "occlusion 0.2": (FaultsConfig(occlusion_fraction=0.2), 0.90, 0.90),
    "occlusion 0.35": (FaultsConfig(occlusion_fraction=0.35), 0.73, 0.75),
    "occlusion 0.5": (FaultsConfig(occlusion_fraction=0.5), 0.0, 0.0),
    "occlusion 0.65": (FaultsConfig(occlusion_fraction=0.65), 0.0, 0.0),
}
OCCLUSIONS = [name for name in CASES if name.startswith("occlusion")]


def _images(cfg):
    inj = FaultInjector(cfg, 5, RC)
    return [inj.corrupt(k, img) for k, img in enumerate(CLEAN)]


@pytest.mark.parametrize("name", list(CASES))
def test_strict_mode_sound(name):
    cfg, strict, _ = CASES[name]
    det, sound = count(VisionPipeline(CC, RC), _images(cfg), POSES)
    if strict == NONE:
        assert det == 0, f"{name}: strict mode detected {det} corrupted frames"
    else:
        assert det >= strict * len(POSES), f"{name}: strict detected {det}/{len(POSES)} < {strict:.0%}"
    assert sound == det, f"{name}: {det - sound} unsound of {det}"


@pytest.mark.parametrize("name", list(CASES))
def test_robust_mode_containment(name):
    cfg, _, floor = CASES[name]
    det, sound = count(VisionPipeline(CC, RC, tolerance=ImageTolerance.for_faults(cfg)), _images(cfg), POSES)
    print(f"{name}: robust detected {det}/{len(POSES)}, sound {sound}")
    assert det >= floor * len(POSES), f"{name}: robust detected {det}/{len(POSES)} < {floor:.0%}"
    assert sound == det, f"{name}: {det - sound} unsound of {det}"


def test_clean_frames_are_detected():
    """The floors above are shares of poses the clean frames show (147 of 150)."""
    det, sound = count(VisionPipeline(CC, RC), CLEAN, POSES)
    assert det >= 0.97 * len(POSES) and sound == det


@pytest.mark.parametrize("name", OCCLUSIONS)
def test_strict_mode_sound_under_occlusion_600(name):
    """The former gap (an occluder's boundary column crossing a side edge at
    a small angle passed the straight-line and known-size checks: 12 of 12
    strict detections unsound at 0.5 on these 600 poses): strict mode is 100 %
    sound at every occlusion fraction; the kink check names the occluder."""
    cfg = CASES[name][0]
    poses = list(random_poses(600, np.random.default_rng(3)))
    inj = FaultInjector(cfg, 3, RC)
    images = [inj.corrupt(k, CAM.render(p)) for k, p in enumerate(poses)]
    det, sound = count(VisionPipeline(CC, RC), images, poses)
    assert sound == det, f"{name}: {det - sound} unsound of {det}"
    if name == "occlusion 0.5":
        reasons = [getattr(Detector(CC, RC).detect(im), "reason", None) for im in images]
        assert "side edge bends into a vertical image line (occluder?)" in reasons


def test_grey_level_reason():
    img = _images(FaultsConfig(blur_px=0.7))[0]
    assert Detector(CC, RC).detect(img) == NotSeen(Why.IMAGE_CORRUPT, "unexpected grey levels (noise or blur)")


def test_robust_mode_equals_strict_on_clean_frames():
    strict, robust = Detector(CC, RC), Detector(CC, RC, ImageTolerance(True, True, 0.0))
    for img in CLEAN[:40]:
        a, b = strict.detect(img), robust.detect(img)
        assert type(a) is type(b)
        if isinstance(a, NotSeen):
            assert a == b
        else:
            assert (a.wb_lo, a.wb_hi, a.phi_b_lo, a.phi_b_hi) == (b.wb_lo, b.wb_hi, b.phi_b_lo, b.phi_b_hi)
