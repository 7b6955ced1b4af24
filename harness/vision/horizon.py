"""The horizon: the camera's bank and pitch from the sky's edge in the image.

With ``camera.horizon: true`` the pinhole camera paints the sky (``runway.sky_level``) above
the ground plane's vanishing line, the horizon of a flat world: pixel ``(i, j)`` (column, row,
centre at integer coordinates) is sky where its ray points above the horizontal plane, i.e.
``j < v(i)`` with ``v`` the horizon's row at column ``i`` (:func:`horizon_rows`). The runway
and its marker lie on the ground, below it.

Geometry (camera axes of :mod:`harness.vision.camera`: ``x_c`` right, ``y_c`` down, ``z_c``
forward; body forward is the optical axis). The horizon is the set of image rays ``(x_n, y_n, 1)``
(normalized coordinates ``x_n = (u - cx) / fx``, ``y_n = (v - cy) / fy``) orthogonal to the runway
frame's up vector ``n``. For the attitude ``R = Rz(yaw) Ry(-pitch) Rx(roll)`` that vector is, in
camera axes, ``n = (-sin(roll) cos(pitch), -cos(roll) cos(pitch), sin(pitch))``, so ::

    y_n = tan(pitch) / cos(roll) - tan(roll) x_n

a straight line whose slope in normalized coordinates is ``-tan(roll)`` whatever the pitch and
the yaw, and whose height on the optical axis is ``tan(pitch) / cos(roll)``.

Bounds from the image alone (:class:`HorizonBound`): in a column ``i`` where the sky is a run of
``b`` pixels from the top, ``0 < b < H``, and nowhere below it, the horizon's row satisfies
``b - 1 < v(i) <= b`` (row ``b - 1`` is sky, row ``b`` is not), provided row ``b`` is ground
(the background level: a runway far end, a fault's pixel or a blurred edge that ends the run is
not the horizon, and the column is left out). A line meeting every such
interval has, for each pair of columns ``i < j``, a slope in
``[(b_j - 1 - b_i) / (j - i), (b_j - b_i + 1) / (j - i)]``; for a fixed slope an offset exists
exactly when every pair's condition holds, so the intersection over the pairs is the exact set
of slopes the columns allow (the detector's pairwise Helly test in one dimension). The bank
follows as ``-atan(s fx / fy)`` (monotone: the interval's ends map to the bank's), the pitch as
``atan(y_n0 cos(roll))`` with ``y_n0`` the line's height at ``cx`` from the column nearest the
principal point, both by interval arithmetic. No hypothesis enters: no bound on the bank, the
yaw or the height. A column the faults painted over (no sky run from the top, or pixels the
noise or blur moved off the sky's and the ground's levels) is left out; a
frame with fewer than two usable columns, or with their span under a quarter of the width, has
no bound.

What the loop does with it: every horizontal direction's vanishing point lies on the horizon,
so side lines whose vanishing point box cannot meet it are other edges read as side lines
(:func:`vanishing_point_meets_horizon`; :meth:`HorizonBound.check` refuses such a detection,
and the flare's side-edge readers such lines).

What it leaves out: a real horizon lies below the vanishing line by the dip ``sqrt(2 h / R)``
(0.3 deg at 100 m) and terrain or haze move it; the rendered world is flat and clear, so the
bounds hold there, and nowhere else without a margin for both.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import cv2
import numpy as np

from harness.config import Pose, RunwayConfig
from harness.interfaces import NotSeen, Why

#: the reason of a detection the horizon refuses
OFF_HORIZON = "side lines' vanishing point off the horizon"

#: columns read for the bound (evenly spaced, the image's first and last included)
BOUND_COLUMNS = 48
#: rounding margin [px] on each column's row interval (the renderer's rows are floats)
ROW_EPS_PX = 1e-7


def up_in_camera(pose: Pose) -> tuple[float, float, float]:
    """The runway frame's up vector in camera axes (x right, y down, z forward)."""
    cr, sr = math.cos(pose.roll_rad), math.sin(pose.roll_rad)
    cp, sp = math.cos(pose.pitch_rad), math.sin(pose.pitch_rad)
    return -sr * cp, -cr * cp, sp


def horizon_rows(camera, pose: Pose) -> np.ndarray | None:
    """The horizon's row ``v(i)`` at every column ``i`` (float, may lie outside the image), or
    None where the sky is not above it (banked beyond 90 deg, or the nose at +-90 deg)."""
    nx, ny, nz = up_in_camera(pose)
    if ny >= -1e-12:
        return None
    x_n = (np.arange(camera.width_px, dtype=float) - camera.cx_px) / camera.fx_px
    y_n = -(nz + nx * x_n) / ny
    return camera.cy_px + camera.fy_px * y_n


def paint_sky(image: np.ndarray, camera, pose: Pose, level: int) -> None:
    """Paint ``level`` over the pixels above the horizon (``row < v(column)``), in place."""
    v = horizon_rows(camera, pose)
    if v is None:
        return
    H = image.shape[0]
    b = np.clip(np.ceil(v), 0, H).astype(np.int64)        # sky rows per column: 0 .. b - 1
    top, bottom = int(b.min()), int(b.max())
    if top:
        image[:top] = level
    if bottom > top:
        rows = np.arange(top, bottom)[:, None]
        band = image[top:bottom]
        band[rows < b[None, :]] = level


@dataclass(frozen=True)
class HorizonInterval:
    """Bounds from the horizon [rad]: the camera's bank and pitch (roll positive right wing
    down, pitch positive nose up), and the columns they were read from."""

    roll_lo_rad: float
    roll_hi_rad: float
    pitch_lo_rad: float
    pitch_hi_rad: float
    columns: int


def vanishing_point_meets_horizon(xv, yv, roll, pitch) -> bool:
    """Whether a horizontal direction's vanishing point can lie on the horizon.

    Every horizontal direction's vanishing point lies on the horizon: de-rolled by the roll
    ``r`` its normalized row is ``tan(pitch)``, so ``sin r x + cos r y = tan(pitch)``. With
    the normalized boxes ``xv``, ``yv`` of a vanishing point and the ``roll`` and ``pitch``
    bounds ``(lo, hi)`` [rad] of a :class:`HorizonInterval`, lines whose vanishing point box
    cannot meet the horizon are not the runway's side edges (a far end, a near edge or the
    runway's beginning read as one: banked, yawed or beside the runway). True side edges
    always pass: their box holds the true vanishing point, the bounds the true roll and pitch.
    """
    sin_r = (math.sin(roll[0]), math.sin(roll[1]))
    cos_r = (min(math.cos(roll[0]), math.cos(roll[1])),
             1.0 if roll[0] <= 0.0 <= roll[1] else max(math.cos(roll[0]), math.cos(roll[1])))
    # (the camera imports this module: the measurement model's interval product would be a circle)
    a = [p * q for p in sin_r for q in xv]
    b = [p * q for p in cos_r for q in yv]
    return min(a) + min(b) <= math.tan(pitch[1]) and math.tan(pitch[0]) <= max(a) + max(b)


class HorizonBound:
    """The camera's bank and pitch from the sky's edge (module docstring).

    Parameters
    ----------
    camera : CameraConfig
        the image's geometry.
    runway : RunwayConfig
        the grey levels (``sky_level`` the sky's, ``background_level`` the ground's).
    """

    def __init__(self, camera, runway: RunwayConfig):
        self.camera = camera
        self.sky = int(runway.sky_level)
        self.background = int(runway.background_level)
        W = int(camera.width_px)
        self._cols = np.unique(np.round(np.linspace(0, W - 1, min(W, BOUND_COLUMNS))).astype(np.int64))
        i, j = np.triu_indices(self._cols.size, 1)
        self._pairs = (i, j)
        self._lut = np.arange(256, dtype=np.uint8)
        self._lut[self.sky] = self.background

    def meets(self, detection, bound: HorizonInterval) -> bool:
        """Whether ``detection``'s vanishing point box (its side lines') can lie on the horizon
        ``bound`` (:func:`vanishing_point_meets_horizon`): False, the detector read other
        edges as the side lines."""
        cam = self.camera
        xv = ((detection.uv_v_lo[0] - cam.cx_px) / cam.fx_px, (detection.uv_v_hi[0] - cam.cx_px) / cam.fx_px)
        yv = ((detection.uv_v_lo[1] - cam.cy_px) / cam.fy_px, (detection.uv_v_hi[1] - cam.cy_px) / cam.fy_px)
        return vanishing_point_meets_horizon(xv, yv, (bound.roll_lo_rad, bound.roll_hi_rad),
                                             (bound.pitch_lo_rad, bound.pitch_hi_rad))

    def check(self, detection, bound: HorizonInterval | None):
        """``detection``, or :class:`~harness.interfaces.NotSeen` (reason :data:`OFF_HORIZON`)
        where the horizon ``bound`` shows that its side lines are other edges (:meth:`meets`)."""
        if bound is None or isinstance(detection, NotSeen) or self.meets(detection, bound):
            return detection
        return NotSeen(Why.GEOMETRY_UNBOUNDED, OFF_HORIZON)

    def ground(self, image: np.ndarray) -> np.ndarray:
        """``image`` with the sky painted as ground: what the runway's readers (detector, height
        and side-line bounds) are written for (a new array; ``image`` is not changed)."""
        return cv2.LUT(image, self._lut)

    def bound(self, image: np.ndarray) -> HorizonInterval | None:
        """The bank and pitch intervals from ``image``, or None where it does not give them."""
        H = image.shape[0]
        sky = image[:, self._cols] == self.sky                       # (H, K)
        run = np.where(sky[0], np.argmin(sky, axis=0), 0)            # sky rows from the top
        run = np.where(sky.all(axis=0), H, run)
        # the first pixel below the run must be ground: a runway (or a fault) painted over the
        # sky's last rows would end the run above the horizon
        below = image[np.minimum(run, H - 1), self._cols] == self.background
        usable = (run > 0) & (run < H) & (sky.sum(axis=0) == run) & below
        if np.count_nonzero(usable) < 2:
            return None
        cols = self._cols.astype(float)
        i, j = self._pairs
        keep = usable[i] & usable[j]
        i, j = i[keep], j[keep]
        span = cols[j] - cols[i]
        if span.max() < 0.25 * (self.camera.width_px - 1):
            return None
        b = run.astype(float)
        s_lo = float(np.max((b[j] - 1.0 - b[i] - 2 * ROW_EPS_PX) / span))
        s_hi = float(np.min((b[j] - b[i] + 1.0 + 2 * ROW_EPS_PX) / span))
        if s_lo > s_hi:
            return None          # no straight edge meets the columns: not a horizon
        cam = self.camera
        k_ratio = cam.fx_px / cam.fy_px
        roll_lo, roll_hi = -math.atan(s_hi * k_ratio), -math.atan(s_lo * k_ratio)
        # the line's row at the principal point's column, from the usable column nearest it
        use = np.flatnonzero(usable)
        c = use[np.argmin(np.abs(cols[use] - cam.cx_px))]
        d = cam.cx_px - cols[c]
        ends = (b[c] - 1.0 - ROW_EPS_PX + s_lo * d, b[c] - 1.0 - ROW_EPS_PX + s_hi * d,
                b[c] + ROW_EPS_PX + s_lo * d, b[c] + ROW_EPS_PX + s_hi * d)
        yn_lo, yn_hi = ((min(ends) - cam.cy_px) / cam.fy_px, (max(ends) - cam.cy_px) / cam.fy_px)
        cos_hi = 1.0 if roll_lo <= 0.0 <= roll_hi else max(math.cos(roll_lo), math.cos(roll_hi))
        cos_lo = min(math.cos(roll_lo), math.cos(roll_hi))
        prods = (yn_lo * cos_lo, yn_lo * cos_hi, yn_hi * cos_lo, yn_hi * cos_hi)
        return HorizonInterval(roll_lo, roll_hi, math.atan(min(prods)), math.atan(max(prods)), int(use.size))
