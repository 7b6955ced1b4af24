"""Randomized proof of soundness of detector + measurement model.

Every true value (phi_b, w_b, w_b', phi_e, w_e, theta = y2, y1, z) must lie in
its interval in 100 % of the detected cases (theta from all rows, and from the
two rows of eq. 13), over poses spanning distance
30-1500 m, height +-30 % of the 1:9 slope, pitch +-10 deg, roll +-5 deg, yaw
+-2 deg, lateral offset +-5 m, resolutions 160x120 to 1920x1440 and runway
widths 10-60 m. Fixed seed. Tolerance: none (a violation is a failure).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from harness.config import GlideSlopeConfig, Pose, RunwayConfig
from harness.vision.camera import CameraConfig
from harness.vision.detector import NotSeen
from harness.vision.measurement import MeasurementConfig
from harness.vision.pipeline import VisionPipeline

RESOLUTIONS = ((160, 120), (320, 240), (640, 480), (1024, 768), (1280, 960), (1920, 1440))
QUANTITIES = ("phi_b", "wb", "wbp", "phi_e", "we", "theta", "y1", "z")


def _vfov_deg(hfov_deg, w, h):
    return math.degrees(2 * math.atan(math.tan(math.radians(hfov_deg) / 2) * h / w))


def run_soundness(n_poses: int, seed: int = 20240611, theta_rows: str = "all"):
    rng = np.random.default_rng(seed)
    gs = GlideSlopeConfig()
    setups = {}
    n_det = 0
    failures = []
    reasons: dict[str, int] = {}
    widths = {q: [] for q in QUANTITIES}
    widths["theta2"] = []
    for i in range(n_poses):
        w, h = RESOLUTIONS[rng.integers(len(RESOLUTIONS))]
        rw = float(np.round(rng.uniform(10, 60), 1))
        key = (w, h, rw)
        if key not in setups:
            cc = CameraConfig(width_px=w, height_px=h, hfov_deg=32.0, vfov_deg=_vfov_deg(32.0, w, h))
            rc = RunwayConfig(width_m=rw)
            setups[key] = VisionPipeline(cc, rc, gs, measurement=MeasurementConfig(theta_rows=theta_rows))
        pipe = setups[key]
        dist = math.exp(rng.uniform(math.log(30.0), math.log(1500.0)))
        height = dist / gs.ratio * rng.uniform(0.7, 1.3)
        pose = Pose(
            x_m=-dist,
            y_m=rng.uniform(-5, 5),
            z_m=height,
            roll_rad=math.radians(rng.uniform(-5, 5)),
            pitch_rad=math.radians(rng.uniform(-10, 10)),
            yaw_rad=math.radians(rng.uniform(-2, 2)),
        )
        seen = pipe.see(pose, two_row=True)
        d, m = seen.detection, seen.measurement
        if isinstance(d, NotSeen):
            reasons[d.reason] = reasons.get(d.reason, 0) + 1
            continue
        if m is None:
            reasons["measure: unbounded"] = reasons.get("measure: unbounded", 0) + 1
            continue
        n_det += 1
        bad = seen.violations
        if bad:
            failures.append((i, key, pose, bad))
        o = m.outputs
        for q, lo, hi in (
            ("phi_b", m.phi_b_lo, m.phi_b_hi),
            ("wb", m.wb_lo, m.wb_hi),
            ("wbp", m.wbp_lo, m.wbp_hi),
            ("phi_e", m.phi_e_lo, m.phi_e_hi),
            ("we", m.we_lo, m.we_hi),
            ("theta", m.theta_lo, m.theta_hi),
            ("y1", o.y1_lo, o.y1_hi),
            ("z", o.z_lo, o.z_hi),
        ):
            widths[q].append((hi - lo, w))
        if np.isfinite(m.theta2_lo):
            widths["theta2"].append((m.theta2_hi - m.theta2_lo, w))
    return n_det, failures, reasons, widths


def _report(n_poses, n_det, failures, reasons, widths):
    print(f"\nposes {n_poses}, detected {n_det}, violations {len(failures)}")
    for r, c in sorted(reasons.items(), key=lambda kv: -kv[1]):
        print(f"  NotSeen {c:6d}  {r}")
    print("mean interval width (all resolutions | 640x480 only)  [rad or px]")
    for q, vals in widths.items():
        if not vals:
            continue
        a = np.array(vals)
        sel = a[a[:, 1] == 640, 0]
        print(f"  {q:6s} {a[:, 0].mean():12.5g} | {sel.mean() if len(sel) else float('nan'):12.5g}  (median {np.median(a[:, 0]):.5g})")
    for f in failures[:10]:
        print("  FAIL", f)


def assert_sound(n, **kw):
    """n random poses: more than 30 % detected, and every interval of every detection holds the truth."""
    n_det, failures, reasons, widths = run_soundness(n, **kw)
    _report(n, n_det, failures, reasons, widths)
    assert n_det > 0.3 * n
    assert not failures
    return widths


def test_soundness_default():
    assert_sound(2500)


def test_soundness_two_row_theta():
    """theta_rows: two (eq. 13 from w_b' and w_e): y2 and everything built on it stay sound."""
    widths = assert_sound(2500, seed=31, theta_rows="two")
    # the two-row comparison bound is the y2 bound itself in this mode
    assert np.allclose([w for w, _ in widths["theta2"]], [w for w, _ in widths["theta"]], rtol=1e-6, atol=1e-8)


@pytest.mark.slow
@pytest.mark.parametrize("theta_rows", ["all", "two"])
def test_soundness_full(theta_rows):
    assert_sound(20000, seed=7, theta_rows=theta_rows)
