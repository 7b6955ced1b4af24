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
from dataclasses import dataclass

import cv2
import numpy as np

from harness.config import Pose, RunwayConfig
from harness.settings import Settings, setting
from harness.vision.horizon import paint_sky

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


def split_at_rows(poly: np.ndarray) -> np.ndarray:
    """Insert a vertex wherever an edge of a closed image polygon crosses an
    integer row (pixel-centre row), exactly on that row.

    The polygon is unchanged (the new vertices are collinear), but OpenCV's
    rounding of vertex rows then only moves the original corners: every other
    vertex already lies on a row, so each edge piece spans at most one row and
    its fill and outline follow the true edge (see :meth:`Camera.render`).
    """
    if len(poly) < 2:
        return poly
    return _split_rows(np.asarray(poly).tolist())


def _split_rows(pts: list) -> np.ndarray:
    """:func:`split_at_rows` of a polygon given as a list of ``[x, y]`` floats.

    Per-edge row ranges are found in Python scalars (a polygon has few
    edges), then every output vertex is evaluated in one vectorized pass
    instead of ~8 numpy calls per edge. Each output element is the same float
    operation as in the per-edge form, ``a_x + (b_x - a_x) * (row - a_y) /
    (b_y - a_y)`` with integer rows (exact), so the result is bit-identical.
    Slot 0 of each edge's run is the edge's start vertex itself.
    """
    n = len(pts)
    x0s, dxs, y0s, dys, starts, steps, c1s = [], [], [], [], [], [], []
    total = 0
    for i in range(n):
        xa, ya = pts[i]
        xb, yb = pts[(i + 1) % n]
        if yb > ya:
            s, st = math.floor(ya) + 1, 1
            c = math.ceil(yb) - s  # len(np.arange(s, ceil(yb)))
        elif yb < ya:
            s, st = math.ceil(ya) - 1, -1
            c = s - math.floor(yb)  # len(np.arange(s, floor(yb), -1))
        else:
            s, st, c = 0, 1, 0
        if c < 0:
            c = 0
        total += c
        x0s.append(xa)
        dxs.append(xb - xa)
        y0s.append(ya)
        # an edge without inserted rows only emits its vertex (slot 0, taken
        # from x0/y0): a dummy divisor keeps 0/0 warnings away
        dys.append(yb - ya if c else 1.0)
        starts.append(s - st)  # slot j holds row start + (j - 1) * step
        steps.append(st)
        c1s.append(c + 1)
    if total == 0:
        return np.array(pts, dtype=float)
    c1 = np.array(c1s)
    par = np.repeat(np.array((x0s, dxs, y0s, dys)), c1, axis=1)
    ist = np.repeat(np.array((starts, steps)), c1, axis=1)
    j = np.arange(n + total) - np.repeat(np.cumsum(c1) - c1, c1)
    rows = (ist[0] + j * ist[1]).astype(float)
    x = par[0] + par[1] * (rows - par[2]) / par[3]
    vert = j == 0
    out = np.empty((n + total, 2))
    np.copyto(out[:, 0], x)
    np.copyto(out[:, 1], rows)
    np.copyto(out[:, 0], par[0], where=vert)
    np.copyto(out[:, 1], par[2], where=vert)
    return out


@dataclass(frozen=True)
class CameraConfig(Settings):
    """Pinhole camera geometry; principal point at the image centre.

    The detector, the measurement model and the camera-to-CG bound read the
    same geometry, so it is the ``camera`` section's, whatever its ``kind``.
    """

    width_px: int = setting(640, unit="px", lo=2, hi=10000, doc="image width")
    height_px: int = setting(480, unit="px", lo=2, hi=10000, doc="image height")
    hfov_deg: float = setting(32.0, unit="deg", lo=0, hi=180, lo_open=True, hi_open=True,
                              doc="horizontal field of view")
    vfov_deg: float = setting(24.0, unit="deg", lo=0, hi=180, lo_open=True, hi_open=True,
                              doc="vertical field of view")
    horizon: bool = setting(False, doc=(
        "paint the sky (`runway.sky_level`) above the horizon of the flat ground, so that the image "
        "bounds the bank and pitch wherever the horizon is in view (harness.vision.horizon)"))
    fps: float = setting(50.0, unit="1/s", lo=0, lo_open=True, hi=1000,
                         doc=(
        "frame rate; its period must be a whole number of `sim.dt_s`; `stop.max_time_s` x fps at most 200,000 frames"))

    # Intrinsics, pixel centres at integer coordinates (OpenCV's convention):
    # the principal point is the image centre, (W - 1) / 2, (H - 1) / 2.
    @property
    def fx_px(self) -> float:
        return (self.width_px / 2.0) / math.tan(math.radians(self.hfov_deg) / 2.0)

    @property
    def fy_px(self) -> float:
        return (self.height_px / 2.0) / math.tan(math.radians(self.vfov_deg) / 2.0)

    @property
    def cx_px(self) -> float:
        return (self.width_px - 1) / 2.0

    @property
    def cy_px(self) -> float:
        return (self.height_px - 1) / 2.0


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
        # per-camera constants of render()
        self._background = np.full((self.height_px, self.width_px), runway.background_level, dtype=np.uint8)
        self._background_level = runway.background_level
        self._runway_level = int(runway.runway_level)
        self._marker_u8 = np.uint8(runway.marker_level)
        self._sky_level = int(runway.sky_level) if camera.horizon else None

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

    def _image_polygon_list(self, pc: np.ndarray):
        """Near-clip, project and box-clip camera-frame points (N, 3); returns a
        list of ``[u, v]`` (possibly empty). The clips run on Python floats:
        for a handful of vertices that is several times faster than numpy
        rows (Sutherland-Hodgman against the near plane, then against a box
        0.5 px outside the outermost pixel centres)."""
        near = NEAR_M
        pts = pc.tolist()
        n = len(pts)
        if all(p[2] >= near for p in pts):
            clipped = pts  # Sutherland-Hodgman keeps every vertex, in order
        else:
            clipped = []
            for i in range(n):
                a, b = pts[i], pts[(i + 1) % n]
                ina, inb = a[2] >= near, b[2] >= near
                if ina:
                    clipped.append(a)
                if ina != inb:
                    t = (near - a[2]) / (b[2] - a[2])
                    clipped.append([a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1]), a[2] + t * (b[2] - a[2])])
        if len(clipped) < 3:
            return []
        fx, fy, cx, cy = self.fx, self.fy, self.cx, self.cy
        poly = [[fx * p[0] / p[2] + cx, fy * p[1] / p[2] + cy] for p in clipped]
        m = CLIP_MARGIN_PX
        for axis, bound, keep_ge in ((0, -0.5 - m, True), (0, self.width_px - 0.5 + m, False),
                                     (1, -0.5 - m, True), (1, self.height_px - 0.5 + m, False)):
            if not poly:
                return poly
            if keep_ge:
                inside = [p[axis] >= bound for p in poly]
            else:
                inside = [p[axis] <= bound for p in poly]
            if all(inside):
                continue  # nothing to clip on this side
            out = []
            n = len(poly)
            for i in range(n):
                a, b = poly[i], poly[(i + 1) % n]
                ina, inb = inside[i], inside[(i + 1) % n]
                if ina:
                    out.append(a)
                if ina != inb:
                    t = (bound - a[axis]) / (b[axis] - a[axis])
                    p = [a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])]
                    p[axis] = bound
                    out.append(p)
            poly = out
        return poly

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
        # a fresh image each call (callers keep frames), copied from a template
        img = self._background.copy()
        if self._sky_level is not None:
            # first: the runway and its marker lie on the ground, below the horizon
            paint_sky(img, self.config, pose, self._sky_level)
        scale = float(1 << FILL_SHIFT)
        # one rotation for both polygons (same function, same matrix)
        rot = cam_from_runway(pose)
        pos = np.array([pose.x_m, pose.y_m, pose.z_m])
        uv = self._image_polygon_list((self._runway_poly - pos) @ rot.T)
        if len(uv) < 3:
            return img
        pts = np.round(_split_rows(uv) * scale).astype(np.int32).reshape(1, -1, 2)
        cv2.fillPoly(img, pts, self._runway_level, lineType=cv2.LINE_8, shift=FILL_SHIFT)
        uv = self._image_polygon_list((self._marker_poly - pos) @ rot.T)
        if len(uv) < 3:
            return img
        vs = [p[1] for p in uv]
        r0 = max(int(math.floor(min(vs))) - 1, 0)
        r1 = min(int(math.ceil(max(vs))) + 2, H)
        if r1 <= r0:
            return img
        band = np.zeros((r1 - r0, W), dtype=np.uint8)
        # same float subtraction as ``uv - [0, r0]`` (x - 0.0 == x)
        mp = _split_rows([[p[0] - 0.0, p[1] - r0] for p in uv])
        pts = np.round(mp * scale).astype(np.int32).reshape(1, -1, 2)
        cv2.fillPoly(band, pts, 1, lineType=cv2.LINE_8, shift=FILL_SHIFT)
        sub = img[r0:r1]
        lit = (sub != self._background_level) if self._sky_level is None else (sub == self._runway_level)
        np.copyto(sub, self._marker_u8, where=(band != 0) & lit)
        return img


@dataclass(frozen=True)
class PinholeSettings(Settings):
    """The ``pinhole`` camera's own settings (none: its geometry is the section's)."""


class PinholeCamera:
    """The ``pinhole`` camera component: renders with :class:`Camera` the
    ``camera`` section's geometry and the scenario's runway."""

    Settings = PinholeSettings

    def __init__(self):
        self._camera: Camera | None = None

    def reset(self, context) -> None:
        self._camera = Camera(context.camera, context.runway)

    def render(self, pose: Pose) -> np.ndarray:
        """The greyscale image seen from ``pose`` (see :meth:`Camera.render`)."""
        return self._camera.render(pose)
