"""Pinhole camera and runway renderer (§V, §VII).

Conventions
-----------
Runway frame: origin at the runway beginning on the centre line, ``x`` along
the runway (runway at ``x >= 0``), ``y`` left, ``z`` up.

Attitude (roll ``r``, pitch ``p``, yaw ``w``) gives the body-to-runway rotation ::

    R = Rz(w) @ Ry(-p) @ Rx(r)

with the right-handed elementary rotations ``Rx, Ry, Rz``. Its columns are the
body axes expressed in the runway frame: forward
``(cos p cos w, cos p sin w, sin p)``, left, up. Pitch is positive nose up
(hence ``Ry(-p)``: a positive rotation about the left axis would lower the
nose), yaw positive to the left (+y), roll positive right wing down (a positive
rotation about the forward axis lifts the left wing).

The camera sits at the pose's position with its optical axis along body
forward (no mount angle). Camera axes (OpenCV): ``x_c`` right = -body left,
``y_c`` down = -body up, ``z_c`` forward.

Pixels: ``u`` to the right, ``v`` down; pixel ``(i, j)`` (column, row) has its
centre at integer coordinates ``(i, j)``, as OpenCV's fill rule assumes, so the
image spans ``[-0.5, W - 0.5] x [-0.5, H - 0.5]`` and the principal point is
``((W - 1) / 2, (H - 1) / 2)``. The focal lengths follow from the full fields
of view over the full image extent: ``fx = (W / 2) / tan(hfov / 2)``,
``fy = (H / 2) / tan(vfov / 2)`` (pixels need not be square).
"""

from __future__ import annotations

import math

import cv2
import numpy as np

from harness.config import CameraConfig, Pose, RunwayConfig
from harness.errors import ScenarioError

#: fractional bits of the vertex coordinates handed to cv2.fillPoly
FILL_SHIFT = 8
#: near clipping plane [m] (optical depth)
NEAR_M = 0.05
#: 2-D clip box margin beyond the outermost pixel centres [px]; clip-created
#: edges then lie outside every pixel centre of the image
CLIP_MARGIN_PX = 0.5

# camera axes from body axes: rows are x_c (right), y_c (down), z_c (forward)
_CAM_FROM_BODY = np.array([[0.0, -1.0, 0.0], [0.0, 0.0, -1.0], [1.0, 0.0, 0.0]])


def body_to_runway(pose: Pose) -> np.ndarray:
    """Rotation matrix ``R`` taking body-axis vectors to the runway frame."""
    cr, sr = math.cos(pose.roll_rad), math.sin(pose.roll_rad)
    cp, sp = math.cos(pose.pitch_rad), math.sin(pose.pitch_rad)
    cw, sw = math.cos(pose.yaw_rad), math.sin(pose.yaw_rad)
    rz = np.array([[cw, -sw, 0.0], [sw, cw, 0.0], [0.0, 0.0, 1.0]])
    ry_neg = np.array([[cp, 0.0, -sp], [0.0, 1.0, 0.0], [sp, 0.0, cp]])  # Ry(-p)
    rx = np.array([[1.0, 0.0, 0.0], [0.0, cr, -sr], [0.0, sr, cr]])
    return rz @ ry_neg @ rx


def cam_from_runway(pose: Pose) -> np.ndarray:
    """Rotation taking runway-frame vectors to OpenCV camera axes."""
    return _CAM_FROM_BODY @ body_to_runway(pose).T


def _clip_near(poly_c: np.ndarray, near: float) -> np.ndarray:
    """Sutherland-Hodgman clip of a camera-frame polygon against z >= near."""
    out = []
    n = len(poly_c)
    for i in range(n):
        a, b = poly_c[i], poly_c[(i + 1) % n]
        ina, inb = a[2] >= near, b[2] >= near
        if ina:
            out.append(a)
        if ina != inb:
            t = (near - a[2]) / (b[2] - a[2])
            out.append(a + t * (b - a))
    return np.array(out) if out else np.zeros((0, 3))


def split_at_rows(poly: np.ndarray) -> np.ndarray:
    """Insert a vertex wherever an edge of a closed image polygon crosses an
    integer row (pixel-centre row), exactly on that row.

    The polygon is unchanged (the new vertices are collinear), but OpenCV's
    rounding of vertex rows then only moves the original corners: every other
    vertex already lies on a row, so each edge piece spans at most one row and
    its fill and outline follow the true edge (see :meth:`Camera.render`).
    """
    n = len(poly)
    if n < 2:
        return poly
    out = []
    for i in range(n):
        a, b = poly[i], poly[(i + 1) % n]
        out.append(a[None, :])
        ya, yb = a[1], b[1]
        if yb > ya:
            rows = np.arange(math.floor(ya) + 1, math.ceil(yb), dtype=float)
        elif yb < ya:
            rows = np.arange(math.ceil(ya) - 1, math.floor(yb), -1, dtype=float)
        else:
            continue
        if len(rows):
            x = a[0] + (b[0] - a[0]) * (rows - ya) / (yb - ya)
            out.append(np.column_stack([x, rows]))
    return np.concatenate(out)


def _clip_2d(poly: np.ndarray, lo_x: float, hi_x: float, lo_y: float, hi_y: float) -> np.ndarray:
    """Sutherland-Hodgman clip of an image polygon against an axis-aligned box."""
    for axis, bound, keep_ge in ((0, lo_x, True), (0, hi_x, False), (1, lo_y, True), (1, hi_y, False)):
        if len(poly) == 0:
            return poly
        out = []
        n = len(poly)
        for i in range(n):
            a, b = poly[i], poly[(i + 1) % n]
            ina = a[axis] >= bound if keep_ge else a[axis] <= bound
            inb = b[axis] >= bound if keep_ge else b[axis] <= bound
            if ina:
                out.append(a)
            if ina != inb:
                t = (bound - a[axis]) / (b[axis] - a[axis])
                p = a + t * (b - a)
                p[axis] = bound
                out.append(p)
        poly = np.array(out) if out else np.zeros((0, 2))
    return poly


class Camera:
    """Pinhole camera that projects and renders the runway.

    Parameters
    ----------
    camera : CameraConfig
        Resolution and fields of view.
    runway : RunwayConfig
        Runway and marker geometry and grey levels.
    """

    def __init__(self, camera: CameraConfig, runway: RunwayConfig):
        problems = []
        if camera.width_px < 2 or camera.height_px < 2:
            problems.append(f"camera: resolution {camera.width_px}x{camera.height_px} too small")
        for name in ("hfov_deg", "vfov_deg"):
            val = getattr(camera, name)
            if not (0.0 < val < 179.0):
                problems.append(f"camera.{name}: {val} not in (0, 179)")
        if runway.width_m <= 0 or runway.length_m <= 0 or runway.marker_depth_m <= 0:
            problems.append("runway: width, length and marker depth must be positive")
        if not (0 <= runway.marker_distance_m and runway.marker_distance_m + runway.marker_depth_m <= runway.length_m):
            problems.append("runway: marker must lie on the runway")
        levels = {runway.background_level, runway.runway_level, runway.marker_level}
        if len(levels) != 3:
            problems.append("runway: background, runway and marker grey levels must differ")
        if problems:
            raise ScenarioError(problems)
        self.config = camera
        self.runway = runway
        self.width_px = int(camera.width_px)
        self.height_px = int(camera.height_px)
        self.fx, self.fy, self.cx, self.cy = camera.fx_px, camera.fy_px, camera.cx_px, camera.cy_px
        half = runway.width_m / 2.0
        m0, m1 = runway.marker_distance_m, runway.marker_distance_m + runway.marker_depth_m
        self._runway_poly = np.array(
            [[0.0, half, 0.0], [runway.length_m, half, 0.0], [runway.length_m, -half, 0.0], [0.0, -half, 0.0]]
        )
        self._marker_poly = np.array([[m0, half, 0.0], [m1, half, 0.0], [m1, -half, 0.0], [m0, -half, 0.0]])

    @property
    def K(self) -> np.ndarray:
        """3x3 intrinsic matrix."""
        return np.array([[self.fx, 0.0, self.cx], [0.0, self.fy, self.cy], [0.0, 0.0, 1.0]])

    def to_camera(self, points_runway: np.ndarray, pose: Pose) -> np.ndarray:
        """Runway-frame points (N, 3) to OpenCV camera coordinates (N, 3)."""
        pts = np.asarray(points_runway, dtype=float).reshape(-1, 3)
        rot = cam_from_runway(pose)
        return (pts - np.array([pose.x_m, pose.y_m, pose.z_m])) @ rot.T

    def project(self, points_runway: np.ndarray, pose: Pose):
        """Project runway-frame points.

        Returns
        -------
        uv : (N, 2) ndarray
            Pixel coordinates (NaN-free; points behind the camera project
            through the pinhole with negative depth, check ``depth``).
        depth : (N,) ndarray
            Optical depth ``z_c`` [m].
        """
        pc = self.to_camera(points_runway, pose)
        z = pc[:, 2]
        uv = np.empty((len(pc), 2))
        uv[:, 0] = self.fx * pc[:, 0] / z + self.cx
        uv[:, 1] = self.fy * pc[:, 1] / z + self.cy
        return uv, z

    def _image_polygon(self, poly_runway: np.ndarray, pose: Pose) -> np.ndarray:
        pc = _clip_near(self.to_camera(poly_runway, pose), NEAR_M)
        if len(pc) < 3:
            return np.zeros((0, 2))
        uv = np.empty((len(pc), 2))
        uv[:, 0] = self.fx * pc[:, 0] / pc[:, 2] + self.cx
        uv[:, 1] = self.fy * pc[:, 1] / pc[:, 2] + self.cy
        m = CLIP_MARGIN_PX
        return _clip_2d(uv, -0.5 - m, self.width_px - 0.5 + m, -0.5 - m, self.height_px - 0.5 + m)

    def render(self, pose: Pose) -> np.ndarray:
        """Render the runway and marker into a uint8 image (height_px, width_px).

        Polygons are clipped in floating point against the near plane and a
        box just outside the image, split at every integer row
        (:func:`split_at_rows`), then filled by ``cv2.fillPoly`` with
        ``FILL_SHIFT`` fractional bits (8-connected, OpenCV's own rule). With
        the split, a side edge's lit extent in a row is the row's rounded edge
        position (up to a Bresenham run for edges steeper than 1 px per row)
        and a shallow edge's outline is the rounded edge row: the detector's
        margins (``harness.detector``) rely on this.

        The marker only recolours pixels the runway lit (it is a bar painted on
        the runway), so its own corner rounding cannot widen the runway.
        """
        H, W = self.height_px, self.width_px
        img = np.full((H, W), self.runway.background_level, dtype=np.uint8)
        scale = float(1 << FILL_SHIFT)
        uv = self._image_polygon(self._runway_poly, pose)
        if len(uv) < 3:
            return img
        pts = np.round(split_at_rows(uv) * scale).astype(np.int32).reshape(1, -1, 2)
        cv2.fillPoly(img, pts, int(self.runway.runway_level), lineType=cv2.LINE_8, shift=FILL_SHIFT)
        uv = self._image_polygon(self._marker_poly, pose)
        if len(uv) < 3:
            return img
        r0 = max(int(math.floor(uv[:, 1].min())) - 1, 0)
        r1 = min(int(math.ceil(uv[:, 1].max())) + 2, H)
        if r1 <= r0:
            return img
        band = np.zeros((r1 - r0, W), dtype=np.uint8)
        mp = split_at_rows(uv - np.array([0.0, r0]))
        pts = np.round(mp * scale).astype(np.int32).reshape(1, -1, 2)
        cv2.fillPoly(band, pts, 1, lineType=cv2.LINE_8, shift=FILL_SHIFT)
        sub = img[r0:r1]
        np.copyto(sub, np.uint8(self.runway.marker_level), where=(band != 0) & (sub != self.runway.background_level))
        return img
