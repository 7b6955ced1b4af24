"""Fault injection: reproducible, counted, and never a silent unsound interval."""


import numpy as np
import pytest

from harness.vision.camera import Camera
from harness.vision.camera import CameraConfig
from harness.vision.faults import FaultsConfig
from harness.config import Pose, RunwayConfig
from harness.vision.detector import Detector
from harness.vision.faults import FaultInjector
from harness.flight.runner import fly_scenario
from harness.scenario.loader import load_scenario

from testpaths import ROOT
POSE = Pose(-200.0, 0.0, 200.0 / 9, 0.0, 0.0, 0.0)


def frames(cfg, n=30, seed=1):
    cam, rw = CameraConfig(), RunwayConfig()
    camera = Camera(cam, rw)
    inj = FaultInjector(cfg, seed, rw)
    out = [inj.corrupt(k, camera.render(Pose(-200.0 + k, 0.0, (200.0 - k) / 9, 0.0, 0.0, 0.0)))
           for k in range(n)]
    return out, inj.counts()


def test_off_by_default_changes_nothing():
    imgs, counts = frames(FaultsConfig())
    clean, _ = frames(FaultsConfig(), seed=2)
    assert all(np.array_equal(a, b) for a, b in zip(imgs, clean))
    assert sum(counts.values()) == 0


@pytest.mark.parametrize("cfg", [FaultsConfig(salt_prob=0.01), FaultsConfig(noise_sigma=10.0),
                                 FaultsConfig(dropout_prob=0.2, dropout_burst_frames=3)])
def test_reproducible_for_a_seed(cfg):
    a, ca = frames(cfg, seed=5)
    b, cb = frames(cfg, seed=5)
    c, _ = frames(cfg, seed=6)
    assert all(np.array_equal(x, y) for x, y in zip(a, b)) and ca == cb
    assert not all(np.array_equal(x, y) for x, y in zip(a, c))


def test_dropout_bursts_are_blank_and_not_seen():
    imgs, counts = frames(FaultsConfig(dropout_prob=0.15, dropout_burst_frames=4), n=60)
    blank = [not img.any() for img in imgs]
    assert counts["dropout"] == sum(blank) > 0
    # bursts come in runs of the configured length (a run may be cut by the end)
    runs, n = [], 0
    for b in blank + [False]:
        if b:
            n += 1
        elif n:
            runs.append(n)
            n = 0
    assert all(r % 4 == 0 for r in runs[:-1])
    det = Detector(CameraConfig(), RunwayConfig())
    assert all(getattr(det.detect(img), "reason", None) for img, b in zip(imgs, blank) if b)


def test_duplicate_frames_are_stale_in_the_loop():
    s = load_scenario(ROOT / "scenarios" / "smoke-paper-mpc.yaml",
                      ["faults.duplicate_prob=0.2", "stop.max_time_s=1.0", "estimator.start_s=5",
                       "controller.engage_s=5"])
    run = fly_scenario(s)
    rows, summary = run.rows, run.summary
    stale = [r for r in rows if r["detect_reason"].startswith("stale frame")]
    assert summary["faults"]["duplicate"] == len(stale) > 0
    assert summary["fallbacks"]["stale_frame"] == len(stale)
    assert summary["interval_violations"] == 0
