"""Upper bounds on the mean interval widths at 640x480 (the README's table).

Soundness tests pass with any interval wider than the truth needs: a review
widened y1 by 50 mrad and theta by 20 mrad and every measurement, soundness,
camera-to-CG and fault test stayed green. These bound the widths instead, on
the README's realistic approach (``scripts/bench_vision.py --tightness``:
distance 30-300 m, height on the 1:9 slope +-5 %, pitch -10..+6 deg, roll and
yaw +-1 deg, lateral offset +-2 m), 400 poses, seed 1.

Measured on these 400 poses (README, 3,000 poses): theta 0.00172 (0.00174),
y1 0.00104 (0.00108), z 6.41 (6.29) px, phi_b 0.00072 (0.00075), w_b / w_b' / w_e
5.80 / 2.28 / 3.99 (5.78 / 2.27 / 4.00) px, phi_e 0.00189; the CG's y1 is 0.00025
rad wider on average (0.00017 of it the 5-deg yaw margin) and its z 0.15 % wider.
The bounds are 15 % above these: a detector or measurement change that widens
an interval by more fails here and must update the README's figures.
"""

from __future__ import annotations


import numpy as np
import pytest

from research.bench_vision import realistic_poses, tightness

from harness.vision.camera import CameraConfig
from harness.config import GlideSlopeConfig, RunwayConfig  # noqa: E402
from harness.vision.camera import Camera  # noqa: E402
from harness.vision.detector import Detector, NotSeen  # noqa: E402
from harness.vision.measurement import MeasurementModel  # noqa: E402
from harness.vision.reference_point import ReferencePoint  # noqa: E402

N_POSES, SEED = 400, 1
#: measured mean width on the 400 poses [rad or px]; the bound is 1.15x
MEASURED = {"theta": 0.00172, "y1": 0.00104, "z": 6.41, "phi_b": 0.00072, "wb": 5.80, "wbp": 2.28,
            "we": 3.99, "phi_e": 0.00189}
SLACK = 1.15


@pytest.fixture(scope="module")
def widths():
    n_det, bad, _reasons, w = tightness(N_POSES, SEED)
    assert not bad
    assert n_det >= 0.9 * N_POSES          # measured 384 of 400
    return {q: float(np.mean(v)) for q, v in w.items()}


@pytest.fixture(scope="module")
def outputs():
    """The estimator's signals (OutputIntervals) of the same poses."""
    cc, rc, gs = CameraConfig(), RunwayConfig(), GlideSlopeConfig()
    cam, det, mm = Camera(cc, rc), Detector(cc, rc), MeasurementModel(cc, rc, gs)
    out = []
    for pose in realistic_poses(N_POSES, SEED):
        d = det.detect(cam.render(pose))
        if not isinstance(d, NotSeen) and (m := mm.measure(d)) is not None:
            out.append(m.outputs)
    return out


def test_output_signal_widths(outputs):
    """y1, y2 (= theta) and z as the estimator gets them (not only the timeseries columns)."""
    w = {q: float(np.mean([getattr(o, f"{q}_hi") - getattr(o, f"{q}_lo") for o in outputs]))
         for q in ("y1", "y2", "z")}
    assert w["y1"] <= SLACK * MEASURED["y1"]
    assert w["y2"] <= SLACK * MEASURED["theta"]
    assert w["z"] <= SLACK * MEASURED["z"]


@pytest.mark.parametrize("q", sorted(MEASURED))
def test_mean_width_at_most_measured(widths, q):
    assert widths[q] <= SLACK * MEASURED[q], f"{q}: mean width {widths[q]:.5g} > {SLACK} x {MEASURED[q]}"


def test_widths_close_to_the_readme_table(widths):
    """The README's realistic-approach column (3,000 poses) within 15 %."""
    readme = {"theta": 0.00174, "y1": 0.00108, "z": 6.29, "phi_b": 0.00075, "wb": 5.78, "wbp": 2.27,
              "we": 4.00}
    for q, v in readme.items():
        assert widths[q] <= SLACK * v, q


def test_cg_signals_cost_little_width():
    cc, rc, gs = CameraConfig(), RunwayConfig(), GlideSlopeConfig()
    cam, det, mm = Camera(cc, rc), Detector(cc, rc), MeasurementModel(cc, rc, gs)
    ref = ReferencePoint(cc, rc, gs.gamma_r_rad, 1.9)
    y1_extra, z_ratio, y1_cg = [], [], []
    for pose in realistic_poses(N_POSES, SEED):
        d = det.detect(cam.render(pose))
        if isinstance(d, NotSeen):
            continue
        m = mm.measure(d)
        if m is None:
            continue
        o = m.outputs
        c = ref.to_cg(o)
        assert c is not None          # eps < 0.5 everywhere on the approach
        y1_extra.append((c.y1_hi - c.y1_lo) - (o.y1_hi - o.y1_lo))
        z_ratio.append((c.z_hi - c.z_lo) / (o.z_hi - o.z_lo))
        y1_cg.append(c.y1_hi - c.y1_lo)
    assert len(y1_cg) >= 0.9 * N_POSES
    assert np.mean(y1_extra) <= SLACK * 2.48e-4          # measured 2.48e-4 rad
    assert np.min(y1_extra) >= 0.0
    assert np.mean(z_ratio) <= 1.0 + SLACK * 1.46e-3      # measured 1.00145
    assert np.mean(y1_cg) <= SLACK * (MEASURED["y1"] + 2.48e-4)
