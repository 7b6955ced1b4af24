"""Frames built to reach one exit of the vision code (test_detector_exits.py, test_height_exits.py).

Each frame is a rendered pose, optionally stretched horizontally or vertically
about the image centre with nearest-neighbour resampling (which keeps the three
grey levels) or with a background rectangle painted over it: the three
modifications of the randomized search that found the frames.
"""

from __future__ import annotations

import numpy as np

from harness.config import Pose, RunwayConfig
from harness.vision.camera import Camera, CameraConfig

RC = RunwayConfig()
CAMERAS = {"cc": CameraConfig(), "small": CameraConfig(width_px=320, height_px=240, hfov_deg=40.0, vfov_deg=24.0)}


def frame(camera: str, pose: tuple, modification) -> np.ndarray:
    """The rendered image of ``pose`` (x, y, h [m], roll, pitch, yaw [rad]) on camera
    ``camera``, then ``modification``: None, ``("stretch", s)``, ``("vstretch", s)``,
    ``("flip", None)`` (upside down: a lit region that narrows toward the image's bottom) or
    ``("occlude", (x0, x1, y0, y1))``."""
    image = Camera(CAMERAS[camera], RC).render(Pose(*pose))
    if modification is None:
        return image
    kind, arg = modification
    H, W = image.shape
    if kind == "stretch":
        return image[:, np.clip(((np.arange(W) - W / 2) / arg + W / 2).round().astype(int), 0, W - 1)]
    if kind == "flip":
        return image[::-1]
    if kind == "vstretch":
        return image[np.clip(((np.arange(H) - H / 2) / arg + H / 2).round().astype(int), 0, H - 1), :]
    x0, x1, y0, y1 = arg
    image = image.copy()
    image[y0:y1, x0:x1] = RC.background_level
    return image
