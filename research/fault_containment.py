"""Measured interval containment under each image fault (README's fault table).

For random realistic poses on the approach, renders the runway, corrupts the
frame with one fault at a time, runs the detector (strict mode, and robust mode
``Detector(cam, rw, ImageTolerance.for_faults(faults))``) and the measurement
model, and counts detected frames and frames whose intervals all contain the
truth.

Usage: python scripts/fault_containment.py [--poses 1500] [--seed 3]
"""

from __future__ import annotations

import argparse
import math

import numpy as np


from harness.vision.camera import CameraConfig
from harness.vision.faults import FaultsConfig
from harness.config import GlideSlopeConfig, Pose, RunwayConfig
from harness.vision.detector import ImageTolerance
from harness.vision.faults import FaultInjector
from harness.vision.pipeline import VisionPipeline

FAULTS = {
    "none": FaultsConfig(),
    "salt 1e-3": FaultsConfig(salt_prob=1e-3),
    "salt 1e-2": FaultsConfig(salt_prob=1e-2),
    "noise 5": FaultsConfig(noise_sigma=5.0),
    "noise 20": FaultsConfig(noise_sigma=20.0),
    "blur 0.7": FaultsConfig(blur_px=0.7),
    "blur 1.5": FaultsConfig(blur_px=1.5),
    "occlusion 0.2": FaultsConfig(occlusion_fraction=0.2),
    "occlusion 0.35": FaultsConfig(occlusion_fraction=0.35),
    "occlusion 0.5": FaultsConfig(occlusion_fraction=0.5),
    "occlusion 0.65": FaultsConfig(occlusion_fraction=0.65),
}


def random_poses(n, rng):
    for _ in range(n):
        d = rng.uniform(35, 400)
        h = d / 9 * rng.uniform(0.85, 1.15)
        yield Pose(-d, rng.uniform(-2, 2), h, math.radians(rng.uniform(-1, 1)),
                   math.radians(rng.uniform(-8, 5)), math.radians(rng.uniform(-1, 1)))


def count(pipeline, images, poses):
    """``(detected, sound)`` of ``pipeline`` on the (faulted) renderings of ``poses``."""
    detected = sound = 0
    for image, pose in zip(images, poses):
        seen = pipeline.see(pose, image=image)
        if seen.measurement is None:
            continue
        detected += 1
        sound += int(not seen.violations)
    return detected, sound


def measure(poses_n=1500, seed=3, faults=FAULTS):
    cam, rw, gs = CameraConfig(), RunwayConfig(), GlideSlopeConfig()
    strict = VisionPipeline(cam, rw, gs)
    poses = list(random_poses(poses_n, np.random.default_rng(seed)))
    clean = [strict.render(p) for p in poses]
    results = {}
    for name, cfg in faults.items():
        inj = FaultInjector(cfg, seed, rw)
        images = [inj.corrupt(k, img) for k, img in enumerate(clean)]
        robust = VisionPipeline(cam, rw, gs, ImageTolerance.for_faults(cfg))
        results[name] = count(strict, images, poses) + count(robust, images, poses)
    return len(poses), results


def _rate(ok, det):
    return f"{100 * ok / det:.1f} %" if det else "n/a"


def main(argv=None):
    ap = argparse.ArgumentParser()
    ap.add_argument("--poses", type=int, default=1500)
    ap.add_argument("--seed", type=int, default=3)
    args = ap.parse_args(argv)
    n, res = measure(args.poses, args.seed)
    print(f"| fault | strict detected / {n} | strict sound | robust detected / {n} | robust sound |")
    print("| --- | --- | --- | --- | --- |")
    for name, (d1, s1, d2, s2) in res.items():
        print(f"| {name} | {d1} | {_rate(s1, d1)} | {d2} | {_rate(s2, d2)} |")
