"""Pinned outputs of the vision code on fixed poses and faults (mutation testing).

The containment tests (test_detector*.py, test_height.py, test_soundness.py)
check that every interval holds the truth and is tight enough; a change that
keeps the intervals sound but moves them (a margin one pixel wider, a row
skipped, a heuristic threshold changed) passes them. Mutation testing found
many such changes surviving (tests/MUTANTS.md). This file pins what the
renderer, the detector (strict, without the vertical-edge check, robust under
salt, noise, blur and occlusion) and the flare's height bound return on a
fixed set of poses: the sha256 of every rendered image, every Detection field
(arrays by size, sum, index-weighted sum, min and max) or the NotSeen reason,
and every HeightInterval.

Any behavioural change of the vision code fails here. That is the point: a
deliberate change must regenerate the file and say why in its commit
(``PYTHONPATH=.:tests/helpers python tests/unit/vision/test_vision_golden.py --write``), and the shipped scenarios'
timeseries (tests/integration/test_api.py) would change with it. Floats compare to 1e-9
relative (libm's last bit may differ between platforms), everything else exactly.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import math
import sys

import numpy as np
import pytest

from harness.config import Pose, RunwayConfig
from research.fault_containment import random_poses
from harness.vision.camera import Camera, CameraConfig
from harness.vision.detector import Detection, Detector, ImageTolerance, NotSeen
from harness.vision.faults import FaultInjector, FaultsConfig
from harness.vision.height import HeightBound

from testpaths import TESTS

GOLDEN = TESTS / "golden" / "vision_golden.json"
RTOL = 1e-9

CC, RC = CameraConfig(), RunwayConfig()
SMALL = CameraConfig(width_px=320, height_px=240, hfov_deg=40.0, vfov_deg=24.0)


def approach_poses():
    """The fault-containment poses, plus wider roll, offsets and short range (beginning near the bottom)."""
    poses = list(random_poses(60, np.random.default_rng(19)))
    rng = np.random.default_rng(20)
    for _ in range(30):
        d = rng.uniform(15.0, 120.0)
        poses.append(Pose(-d, rng.uniform(-10.0, 10.0), d / 9 * rng.uniform(0.6, 1.4), math.radians(rng.uniform(-12, 12)),
                          math.radians(rng.uniform(-10, 6)), math.radians(rng.uniform(-6, 6))))
    poses.append(Pose(-100.0, 15.0, 11.0, 0.0, 0.0, 0.0))       # right above the left edge
    poses.append(Pose(-5000.0, 0.0, 500.0, 0.0, 0.0, 0.0))       # a speck
    poses.append(Pose(-100.0, 0.0, 11.0, 0.0, 0.5, 0.0))         # looking above the runway
    return poses


def flare_poses():
    """test_height.py's flare poses (roll 0), plus a few with a little roll."""
    rng = np.random.default_rng(21)
    poses = []
    for i in range(70):
        roll = math.radians(rng.uniform(-2.0, 2.0)) if i % 7 == 0 else 0.0
        poses.append(Pose(rng.uniform(-150.0, 300.0), rng.uniform(-3.0, 3.0), rng.uniform(0.5, 15.0), roll,
                          math.radians(rng.uniform(-4.0, 12.0)), math.radians(rng.uniform(-3.0, 3.0))))
    return poses


def high_poses():
    """Approach poses 100-500 m out (camera 10-65 m up, the runway's beginning in the image): the
    height bound's other branch, and width slopes below 1 px per row."""
    rng = np.random.default_rng(22)
    poses = []
    for _ in range(40):
        d = rng.uniform(100.0, 500.0)
        poses.append(Pose(-d, rng.uniform(-3.0, 3.0), d / 9 * rng.uniform(0.7, 1.3), 0.0,
                          math.radians(rng.uniform(-8.0, 2.0)), math.radians(rng.uniform(-3.0, 3.0))))
    return poses


#: frames on which a surviving mutant's output differed from the original's (a differential
#: search over rendered, stretched and occluded frames, tests/MUTANTS.md); with the
#: exit frames of test_detector_exits.py they make the "constructed" key:
#: (camera, pose (x, y, h, roll, pitch, yaw), modification) as in vision_frames.frame
DISCRIMINATING = [
    ("cc", (-212.896947793, 22.075311854, 9.199382109, 0.027117404, 0.067076043, -0.263047081), ("vstretch", 1.203833361)),
    ("cc", (-392.628400961, 28.395291598, 32.81820269, -0.029774142, -0.083100757, -0.256211323), ("vstretch", 0.861437361)),
    ("cc", (-288.639592199, -38.067277026, 43.157293623, 0.189961024, -0.054502396, 0.34757219), None),
    ("small", (-274.960417515, 10.155839886, 19.383614393, -0.143260695, -0.054661502, 0.027146885), None),
    ("cc", (-842.306403916, -36.207410623, 163.946266463, 0.079625604, -0.185935545, -0.005139447), None),
    ("cc", (-1188.601707407, 39.884711252, 146.419643546, -0.113598091, -0.021832694, -0.156684423), ("vstretch", 1.836690931)),
    ("small", (-537.315902346, 6.119410073, 30.740820704, 0.016907572, -0.129498090, -0.104597292), ("vstretch", 1.761912459)),
    ("small", (-196.898371565, -34.023574809, 29.068740947, -0.169770030, -0.228823356, 0.400935715), ("occlude", (203, 207, 103, 121))),
]

FAULTS = {
    "salt 1e-3": FaultsConfig(salt_prob=1e-3),
    "noise 20": FaultsConfig(noise_sigma=20.0),
    "blur 1.5": FaultsConfig(blur_px=1.5),
    "occlusion 0.35": FaultsConfig(occlusion_fraction=0.35),
}


def _num(x):
    return None if x is None else float(x)


def _array(a):
    if a is None:
        return None
    a = np.asarray(a, dtype=float).ravel()
    if a.size == 0:
        return [0]
    return [int(a.size), float(a.sum()), float(np.arange(1, a.size + 1) @ a), float(a.min()), float(a.max())]


def digest_detection(d):
    if isinstance(d, NotSeen):
        return {"why": d.why.value, "reason": d.reason}
    assert isinstance(d, Detection)
    out = {}
    for f in dataclasses.fields(d):
        v = getattr(d, f.name)
        if isinstance(v, np.ndarray) or v is None:
            out[f.name] = _array(v)
        elif isinstance(v, tuple):
            out[f.name] = [float(x) for x in v]
        else:
            out[f.name] = float(v)
    return out


def digest_height(b):
    if b is None:
        return None
    return [b.h_lo, b.h_hi, b.theta_lo, b.theta_hi, int(b.rows)]


def _sha(img):
    return hashlib.sha256(np.ascontiguousarray(img).tobytes()).hexdigest()


def snapshot() -> dict:
    out = {}
    cam, small = Camera(CC, RC), Camera(SMALL, RC)
    approach, flare = approach_poses(), flare_poses()
    clean = [cam.render(p) for p in approach]
    flare_imgs = [cam.render(p) for p in flare]
    out["render"] = [_sha(img) for img in clean + flare_imgs]
    out["render_small"] = [_sha(small.render(p)) for p in approach[::3] + flare[::3]]
    strict = Detector(CC, RC)
    out["strict"] = [digest_detection(strict.detect(img)) for img in clean]
    no_vertical = Detector(CC, RC, reject_vertical_edges=False)
    out["no_vertical_check"] = [digest_detection(no_vertical.detect(img)) for img in clean[60:]]
    out["strict_flare"] = [digest_detection(strict.detect(img)) for img in flare_imgs[::2]]
    out["strict_small"] = [digest_detection(Detector(SMALL, RC).detect(small.render(p))) for p in approach[::3]]
    for name, cfg in FAULTS.items():
        inj = FaultInjector(cfg, 7, RC)
        imgs = [inj.corrupt(k, img) for k, img in enumerate(clean)]
        robust = Detector(CC, RC, ImageTolerance.for_faults(cfg))
        out[f"robust {name}"] = [digest_detection(robust.detect(img)) for img in imgs]
        if name.startswith("occlusion"):
            out[f"strict {name}"] = [digest_detection(strict.detect(img)) for img in imgs]
        if name.startswith("blur"):
            out[f"strict {name}"] = [digest_detection(strict.detect(img)) for img in imgs[:20]]
    partial = Detector(CC, RC, ImageTolerance(level_classification=True, salt_filter=False, extra_margin_px=2.0))
    inj = FaultInjector(FAULTS["noise 20"], 8, RC)
    out["robust no salt filter"] = [digest_detection(partial.detect(inj.corrupt(k, img)))
                                    for k, img in enumerate(clean[:40])]
    out["height"] = [digest_height(HeightBound(CC, RC).bound(img)) for img in flare_imgs]
    out["height margin 1"] = [digest_height(HeightBound(CC, RC, extra_margin_px=1.0).bound(img))
                              for img in flare_imgs[::2]]
    out["height roll 1"] = [digest_height(HeightBound(CC, RC, max_roll_deg=1.0).bound(img)) for img in flare_imgs[::2]]
    out["height high"] = [digest_height(HeightBound(CC, RC).bound(cam.render(p))) for p in high_poses()]
    out["height small"] = [digest_height(HeightBound(SMALL, RC).bound(small.render(p))) for p in flare]
    from detector_exit_cases import EXITS
    from vision_frames import CAMERAS, frame

    constructed = [(c, pose, m) for _, c, pose, m in EXITS] + DISCRIMINATING
    tolerant = ImageTolerance(level_classification=True, salt_filter=True, extra_margin_px=1.0)
    out["constructed"] = [[digest_detection(Detector(CAMERAS[c], RC).detect(frame(c, pose, m))),
                           digest_detection(Detector(CAMERAS[c], RC, tolerant).detect(frame(c, pose, m))),
                           digest_height(HeightBound(CAMERAS[c], RC).bound(frame(c, pose, m)))]
                          for c, pose, m in constructed]
    return out


def _compare(got, want, path):
    if isinstance(want, dict):
        assert isinstance(got, dict) and got.keys() == want.keys(), path
        for k in want:
            _compare(got[k], want[k], f"{path}.{k}")
    elif isinstance(want, list):
        assert isinstance(got, list) and len(got) == len(want), path
        for i, (g, w) in enumerate(zip(got, want)):
            _compare(g, w, f"{path}[{i}]")
    elif isinstance(want, float) and not isinstance(want, bool):
        assert isinstance(got, float), path
        if math.isnan(want) or math.isinf(want):
            assert got == want or (math.isnan(got) and math.isnan(want)), (path, got, want)
        else:
            assert got == pytest.approx(want, rel=RTOL, abs=1e-12), (path, got, want)
    else:
        assert got == want, (path, got, want)


@pytest.fixture(scope="module")
def current():
    return json.loads(json.dumps(snapshot()))       # the same float round trip as the file


@pytest.mark.parametrize("key", ["render", "render_small", "strict", "no_vertical_check", "strict_flare",
                                 "strict_small", *(f"robust {n}" for n in FAULTS), "strict occlusion 0.35",
                                 "strict blur 1.5",
                                 "robust no salt filter", "height", "height margin 1", "height roll 1",
                                 "height high", "height small", "constructed"])
def test_vision_output_is_pinned(current, key):
    want = json.loads(GOLDEN.read_text())
    assert set(want) == set(current)
    _compare(current[key], want[key], key)


def test_the_pinned_set_exercises_every_outcome():
    # a golden file of NotSeens only would pin little: the poses must give
    # detections, several reasons, and height bounds
    want = json.loads(GOLDEN.read_text())
    detected = sum("phi_b_lo" in d for d in want["strict"])
    assert 50 <= detected < len(want["strict"])
    whys = {d["why"] for key in want if key.startswith(("strict", "robust")) for d in want[key] if "why" in d}
    assert {"out_of_view", "image_corrupt", "occluded", "geometry_unbounded"} <= whys
    assert sum(b is not None for b in want["height"]) >= 30
    for name in FAULTS:
        assert sum("phi_b_lo" in d for d in want[f"robust {name}"]) >= 20, name


if __name__ == "__main__" and "--write" in sys.argv:
    GOLDEN.parent.mkdir(exist_ok=True)
    GOLDEN.write_text(json.dumps(snapshot(), sort_keys=True, separators=(",", ":")) + "\n")
    print(f"wrote {GOLDEN}")
