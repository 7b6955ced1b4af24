"""The detector's far-end skip where the lit region leans sideways (beside the runway, banked).

The far end runs from its higher corner along lit pixels; where the region leans, it spans
more columns than the rows below it are wide, and a skip sized by the rows' width stopped
inside it: the first row read crossed the far end, not the side edge, and the vanishing
point's box missed the truth (0.16 px, 338 m out, 1.4 runway widths to the side, banked
11.6 deg; found by ``scripts/lateral_soundness.py``). Cross-checked against the vanishing
point computed from the pose (the runway direction through the intrinsics).
"""

from __future__ import annotations

import numpy as np

from harness.config import Pose, RunwayConfig
from harness.vision.camera import Camera, CameraConfig, cam_from_runway
from harness.vision.detector import Detector, NotSeen
from research.studyio import vfov_deg

W_PX, H_PX, RUNWAY_W_M = 1920, 1440, 34.4
LEANING = Pose(x_m=-337.9195718192755, y_m=48.47781683424704, z_m=43.8111142066456,
               roll_rad=-0.20271193700311418, pitch_rad=0.040823942306613015, yaw_rad=0.02695353040681836)


def _vanishing_point(cfg, pose):
    d = cam_from_runway(pose) @ np.array([1.0, 0.0, 0.0])
    return cfg.fx_px * d[0] / d[2] + cfg.cx_px, cfg.fy_px * d[1] / d[2] + cfg.cy_px


def test_the_far_end_is_skipped_by_its_span_where_the_runway_leans():
    cfg = CameraConfig(width_px=W_PX, height_px=H_PX, hfov_deg=32.0, vfov_deg=vfov_deg(32.0, W_PX, H_PX))
    rc = RunwayConfig(width_m=RUNWAY_W_M)
    d = Detector(cfg, rc).detect(Camera(cfg, rc).render(LEANING))
    assert not isinstance(d, NotSeen)
    u, v = _vanishing_point(cfg, LEANING)
    assert d.uv_v_lo[0] <= u <= d.uv_v_hi[0] and d.uv_v_lo[1] <= v <= d.uv_v_hi[1], (u, v, d.uv_v_lo, d.uv_v_hi)
    # the rows read start below the far end's lower corner (the side edge y = -W/2 ends at
    # row 1012.8 there)
    assert d.rows[0] >= 1013
