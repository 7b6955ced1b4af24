"""Detector under image faults: strict mode never returns an unsound detection;
robust mode (ImageTolerance) meets its measured containment rate.

Poses: distance 35-400 m on the 1:9 slope, pitch -8..5 deg, roll/yaw within
1 deg, lateral offset within 2 m, 640x480 (scripts/fault_containment.py)."""

from __future__ import annotations

import numpy as np
import pytest

from harness.reports.fault_containment import count, random_poses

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

# fault -> least robust-mode containment claimed (measured on 600 poses: 100 %)
CASES = {
    "salt 1e-3": (FaultsConfig(salt_prob=1e-3), 1.0),
    "salt 1e-2": (FaultsConfig(salt_prob=1e-2), 1.0),
    "noise 5": (FaultsConfig(noise_sigma=5.0), 1.0),
    "noise 20": (FaultsConfig(noise_sigma=20.0), 1.0),
    "blur 0.7": (FaultsConfig(blur_px=0.7), 1.0),
    "blur 1.5": (FaultsConfig(blur_px=1.5), 1.0),
    "occlusion 0.2": (FaultsConfig(occlusion_fraction=0.2), 1.0),
    "occlusion 0.35": (FaultsConfig(occlusion_fraction=0.35), 1.0),
    "occlusion 0.5": (FaultsConfig(occlusion_fraction=0.5), 1.0),
    "occlusion 0.65": (FaultsConfig(occlusion_fraction=0.65), 1.0),
}
OCCLUSIONS = [name for name in CASES if name.startswith("occlusion")]


def _images(cfg):
    inj = FaultInjector(cfg, 5, RC)
    return [inj.corrupt(k, img) for k, img in enumerate(CLEAN)]


@pytest.mark.parametrize("name", list(CASES))
def test_strict_mode_sound(name):
    cfg, _ = CASES[name]
    det, sound = count(VisionPipeline(CC, RC), _images(cfg), POSES)
    assert sound == det, f"{name}: {det - sound} unsound of {det}"


@pytest.mark.parametrize("name", list(CASES))
def test_robust_mode_containment(name):
    cfg, claimed = CASES[name]
    det, sound = count(VisionPipeline(CC, RC, tolerance=ImageTolerance.for_faults(cfg)), _images(cfg), POSES)
    print(f"{name}: robust detected {det}/{len(POSES)}, sound {sound}")
    if det:
        assert sound / det >= claimed


@pytest.mark.parametrize("name", OCCLUSIONS)
def test_strict_mode_sound_under_occlusion_600(name):
    """The former gap (an occluder's boundary column crossing a side edge at
    a small angle passed the straight-line and known-size checks: 12 of 12
    strict detections unsound at 0.5 on these 600 poses): strict mode is 100 %
    sound at every occlusion fraction; the kink check names the occluder."""
    cfg, _ = CASES[name]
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
