r"""Lateral-axis bounds from one detection: heading, lateral offset and roll.

From a :class:`~harness.interfaces.Detection` (image quantities only), the camera's
pinhole geometry and the runway's width, never a true state, :class:`LateralModel`
bounds

* the camera's heading relative to the runway axis, ``yaw`` [rad]: the pose's
  ``yaw_rad`` (azimuth of the optical axis, positive to the left, :mod:`harness.vision.camera`);
* the camera's lateral offset from the centre line, ``y`` [m]: the pose's ``y_m``
  (positive to the left);
* the camera's roll [rad]: the detector's own ``roll_lo``/``roll_hi``, narrowed with the
  sign of the yaw term the detector bounds by its modulus (Roll, below).

Conventions
-----------
Normalized image coordinates ``x = (u - c_x) / f_x`` (right), ``y = (v - c_y) / f_y``
(down). The camera rolls about its optical axis (``R = Rz(yaw) Ry(-pitch) Rx(roll)``:
roll acts first, about body forward), so the image is the zero-roll image turned by
the roll; de-rolled coordinates ``x' = x cos r - y sin r``, ``y' = x sin r + y cos r``
(:mod:`harness.vision.measurement` uses the same). In the de-rolled camera (pitch
``theta``, yaw ``psi``) a runway-frame vector ``(a, b, c)`` has camera coordinates::

    x_c = sin(psi) a - cos(psi) b,
    y_c = sin(theta) (cos(psi) a + sin(psi) b) - cos(theta) c,
    z_c = cos(theta) (cos(psi) a + sin(psi) b) + sin(theta) c.

Heading (exact)
---------------
The runway direction ``(1, 0, 0)`` has the de-rolled vanishing point
``x'_V = tan(psi) / cos(theta)``, ``y'_V = tan(theta)``, hence::

    psi = atan(x'_V / sqrt(1 + y'_V^2))

exactly, for any pitch, roll and offset. ``(x'_V, y'_V)`` is bounded by rotating the
detector's vanishing-point box by the roll interval (interval arithmetic: ``cos`` and
``sin`` are monotone pieces on ``[-pi/2, pi/2]``); ``atan(x' / sqrt(1 + y'^2))`` is
increasing in ``x'`` and, for fixed ``x'``, its modulus decreases in ``|y'|``, so its
range over the box is reached at the box's ``x'`` ends with the smallest or largest
``|y'|`` (:func:`heading_range`).

Lateral offset from the side lines (exact)
------------------------------------------
The ground line ``y = y_e`` and the camera at ``(X, Y, Z)`` span a plane of normal
``(0, Z, y_e - Y)``; its image is the line ``n_c . (x', y', 1) = 0``, which is never
horizontal and has the de-rolled slope::

    p_e = dx'/dy' = sin(theta) tan(psi) - k_e cos(theta) / cos(psi),   k_e = (y_e - Y) / Z.

With ``p_0 = sin(theta) tan(psi)`` (the slope of the line ``y = Y`` under the camera),
``a = p_L - p_0``, ``b = p_R - p_0`` for the edges ``y_e = +W/2`` (left in the image)
and ``-W/2``, the height and the attitude's ``cos`` factors cancel in::

    Y / W = (a + b) / (2 (b - a))

(no small-angle step). ``f(a, b) = (a + b) / (2 (b - a))`` has ``df/da = b / (b - a)^2``
and ``df/db = -a / (b - a)^2``: for fixed ``b`` it is monotone in ``a`` and vice versa,
so on a box with ``b > a`` everywhere its extremes are at the box's four corners
(:func:`offset_ratio_range`). The side lines' pixel slopes ``q = du/dv`` come from the
detector (``Detection.side_slope_l/_r``: the exact slope range of lines through every
full row's edge interval); ``p = q f_y / f_x`` in the rolled image, de-rolled by
``p' = (p - t) / (1 + p t)``, ``t = tan(roll)``, which increases in ``p`` (derivative
``(1 + t^2) / (1 + p t)^2``) and decreases in ``t`` (``-(1 + p^2) / (1 + p t)^2``)
wherever ``1 + p t > 0``: checked on the box's corners (bilinear, so on the whole box),
else no bound. ``p_0`` is ``sin`` x ``tan`` of the pitch and heading intervals. The
roll enters ``a`` and ``b`` alike; the roll interval is cut into :data:`ROLL_PIECES`
pieces and the union of the pieces' bounds kept (sound: every roll lies in a piece;
tighter: within a piece the shared roll is decorrelated over a smaller range).

Lateral offset from the near corners (second route)
---------------------------------------------------
A ground point seen at de-rolled ``(x', y')`` lies at ``Z (F, -x'/g)`` ahead / left of the
camera in the level frame aligned with the heading, ``g = y' cos(theta) - sin(theta) > 0``
(below the horizon; checked), ``F = (cos(theta) + y' sin(theta)) / g``. Turned by ``psi``
into the runway frame its lateral coordinate is ``Y - Z rho`` with::

    rho = (cos(psi) x' - sin(psi) (cos(theta) + y' sin(theta))) / g,

so the near corners ``(0, +-W/2, 0)`` give ``W = Z (rho_R - rho_L)`` and again
``Y / W = (rho_L + rho_R) / (2 (rho_R - rho_L))`` (:func:`offset_ratio_range`). The
corners' boxes, the roll, pitch and heading intervals enter by interval arithmetic.
This route does not use the side lines' slopes; its heading interval is the vanishing
point's. The reported offset is the intersection of both routes (each sound on its own).

Heading from the near corners (cross-check only)
------------------------------------------------
In the same level frame the corners differ by ``Z (F_L - F_R, Lat_L - Lat_R) =
W (sin psi, cos psi)`` (``Lat = -x'/g``), so ``tan(psi) = (F_L - F_R) / (Lat_L - Lat_R)``;
wide far out (``F`` is a steep function of the row) and kept out of the reported heading.

Roll
----
The detector's interval (``harness.vision.detector._roll_interval``): the near edge is a
world-horizontal line whose normalized image tilt ``beta_n`` (from the near edge's pixel
slope bound) equals ``beta' - roll``, ``beta'`` the tilt the yaw gives the near edge in
the de-rolled image, ``|beta'| <= atan(B D / (1 - B X))`` with ``B``, ``D``, ``X`` bounded
by norms of the vanishing-point and beginning boxes (valid for any roll, then refined
with the roll bound itself). The detector refuses near-edge slopes beyond
``MAX_NEAR_SLOPE`` (0.25 px/px, about 14 deg of roll): beyond that there is no detection.

The detector bounds ``beta'`` by its modulus (``[-bp, bp]``); once the side lines are
shown to be the side edges (below), :meth:`LateralModel.refined_roll` uses its sign and
value. The near edge passes through the transverse vanishing point
``T = (-1 / (B c), tan theta)``, ``B c = x'_V / (1 + y'_V^2)`` (``c = cos^2 theta``), so at
any near-edge point ``N`` (each near corner's box)::

    tan(beta') = B c (y'_N - y'_V) / (1 + B c x'_N)

exactly (the slope of the line from ``T`` to ``N``). With the roll interval ``R`` the boxes
of ``x'_V``, ``y'_V``, ``x'_N``, ``y'_N`` follow by rotation, ``beta'`` by interval arithmetic
(``1 + B c x'_N > 0`` checked, ``atan`` increasing), and ``roll in beta' - beta_n``; the
result is intersected with ``R`` and the step repeated (:data:`ROLL_STEPS`). Each step
keeps every roll consistent with the boxes, so the truth stays in; an empty result
(impossible unless a premise broke) gives the detector's interval back.

Which lines are the side edges (checked)
----------------------------------------
Everything above reads the detector's two side lines as the runway's side edges and
their meeting point as the runway direction's vanishing point. Banked, yawed and far off
the centre line the detector can be wrong about that: with the near edge cut by the image
border, the lit region's rows may be bounded by a side edge and the near edge, and the
"vanishing point" is then a runway corner outside the image (seen in the study,
``scripts/lateral_soundness.py``: a yaw interval of the wrong sign). :func:`side_edges_identified`
refuses every frame it cannot show to be read right:

1. no lit pixel on the image border (``Detection.border_clear``): the whole runway
   quadrilateral, its four corners included, is in view;
2. the detected lines are not two *adjacent* edges. If they met at a corner ``P``, the
   polygon (convex) would contain the triangle between ``P`` and the top full row's
   boundary points, whose width along a row is ``k (v - v_P)``, ``k`` the width line's
   slope (bounded below from the rows' widths and the side slopes); a row segment at
   least 1 px long holds a pixel centre, which OpenCV fills. So row ``r = top lit row - 1``
   (inside the image) would be lit if ``k_lo (r - v_P,hi) >= 3`` (2 px for the corner
   rounding of ``fillPoly``, half a row of vertex rounding, one more row) and both lines
   lie inside the image's columns at ``r`` (from the corner boxes and the slopes). It is
   not lit, so ``P`` is no corner: the lines are opposite edges;
3. the lines are not the near and far edges (whose meeting point is the transverse
   direction's vanishing point ``T``). The angle ``a`` between the optical axis and the
   direction to an image point ``(x, y)`` has ``cos a = 1 / sqrt(1 + x^2 + y^2)`` (roll
   does not change ``x^2 + y^2``); the runway direction has ``cos a = cos(theta) cos(psi)``,
   the transverse one ``cos(theta) |sin(psi)|``, below ``1 / sqrt 2`` for ``|yaw| < 45 deg``.
   So a meeting-point box with ``x^2 + y^2 <= 1`` on all of it is not ``T``, under the
   envelope hypothesis below (this costs frames with ``cos(theta) cos(psi) < 1/sqrt 2``
   only, far outside the approach). The computed heading must also lie in ``(-45, 45) deg``.

Not covered by the check: a side line that is two nearly collinear edges within the
detector's straightness margins (the detector's own premise for every interval).

Hypotheses
----------
* The camera looks forward along the runway with ``|yaw| < 45 deg`` and
  ``|pitch| < 90 deg`` (``cos(psi) cos(theta) > 0``). The image alone does not show it (a
  camera looking back at the runway from beyond its far end, or across it, renders a
  similar quadrilateral); the approach's envelope does. Every other step checks its own
  condition from the image: the identification above, roll interval within
  ``(-pi/2, pi/2)``, ``1 + p t > 0``, ``b > a``, ``g > 0``; where one fails the bound is
  None, never a guess.
* Flat runway, pinhole camera, the detector's boxes sound (its own containment tests).

Floating point: every final bound is padded outward by :data:`_PAD_REL` (relative) and
:data:`_PAD_ABS_RAD` / ``_PAD_REL * W`` (absolute), far above the rounding of the few
dozen operations.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from harness.config import RunwayConfig
from harness.vision.camera import CameraConfig
import numpy as np

from harness.vision.detector import _slope_bounds_sorted
from harness.vision.measurement import _add, _cos, _div, _mul, _scale, _sin, _sq, _sub

#: pieces the roll interval is cut into for the side-line offset (union of the pieces)
ROLL_PIECES = 8
#: fixed-point steps of the roll refinement
ROLL_STEPS = 4
#: outward padding [rad] of each refinement step (floating-point rounding of ~30 operations
#: on values of order 1: ~1e-15)
_PAD_STEP_RAD = 1e-12
#: relative / absolute outward padding of every final bound (floating-point rounding)
_PAD_REL = 1e-9
_PAD_ABS_RAD = 1e-12


@dataclass(frozen=True)
class LateralIntervals:
    """Bounds on the lateral state of the camera from one image.

    Attributes
    ----------
    yaw_lo_rad, yaw_hi_rad : float
        heading of the optical axis relative to the runway axis (pose ``yaw_rad``,
        positive to the left), from the vanishing point.
    offset_lo_m, offset_hi_m : float
        lateral offset of the camera from the centre line (pose ``y_m``, positive left):
        the intersection of the two routes below.
    roll_lo_rad, roll_hi_rad : float
        camera roll: the detector's ``roll_lo``/``roll_hi`` narrowed by
        :meth:`LateralModel.refined_roll` (the detector's when that gives no bound).
    pitch_lo_rad, pitch_hi_rad : float
        camera pitch from the de-rolled vanishing row (``tan theta = y'_V``), as the
        measurement model's theta.
    offset_lines_m : (float, float) or None
        the offset from the side lines' slopes.
    offset_corners_m : (float, float) or None
        the offset from the near corners' boxes.
    yaw_corners_rad : (float, float) or None
        the heading from the near corners (a cross-check; not in ``yaw_*``).
    """

    yaw_lo_rad: float
    yaw_hi_rad: float
    offset_lo_m: float
    offset_hi_m: float
    roll_lo_rad: float
    roll_hi_rad: float
    pitch_lo_rad: float
    pitch_hi_rad: float
    offset_lines_m: tuple | None = None
    offset_corners_m: tuple | None = None
    yaw_corners_rad: tuple | None = None


def _tan(a):
    # tan is increasing on (-pi/2, pi/2), where the callers' angles lie
    return math.tan(a[0]), math.tan(a[1])


def derolled(x, y, roll):
    """Box of ``(x cos r - y sin r, x sin r + y cos r)`` over boxes ``x``, ``y`` and ``r``
    in ``roll`` (within ``[-pi/2, pi/2]``), by interval arithmetic."""
    cr, sr = _cos(roll), _sin(roll)
    return _sub(_mul(x, cr), _mul(y, sr)), _add(_mul(x, sr), _mul(y, cr))


def heading_range(xp, yp):
    """Exact range of ``atan(x' / sqrt(1 + y'^2))`` over the box ``xp`` x ``yp``.

    ``x' / s`` with ``s = sqrt(1 + y'^2)`` in ``[s_min, s_max]`` (``s > 0``): the least
    value divides ``x'_lo`` by ``s_max`` when ``x'_lo >= 0``, else by ``s_min``; the
    greatest divides ``x'_hi`` by ``s_min`` when ``x'_hi >= 0``, else by ``s_max``.
    ``atan`` is increasing.
    """
    y_abs_hi = max(abs(yp[0]), abs(yp[1]))
    y_abs_lo = 0.0 if yp[0] <= 0.0 <= yp[1] else min(abs(yp[0]), abs(yp[1]))
    s_min, s_max = math.sqrt(1.0 + y_abs_lo * y_abs_lo), math.sqrt(1.0 + y_abs_hi * y_abs_hi)
    lo = xp[0] / (s_max if xp[0] >= 0.0 else s_min)
    hi = xp[1] / (s_min if xp[1] >= 0.0 else s_max)
    return math.atan(lo), math.atan(hi)


def offset_ratio_range(a, b):
    """Range of ``(a + b) / (2 (b - a))`` over the box ``a`` x ``b``, or None unless
    ``b > a`` on the whole box (``b_lo > a_hi``).

    ``d/da = b / (b - a)^2`` and ``d/db = -a / (b - a)^2``: monotone in each argument
    for the other fixed, so the extremes lie at the box's corners.
    """
    if not b[0] > a[1]:
        return None
    vals = [(x + y) / (2.0 * (y - x)) for x in a for y in b]
    return min(vals), max(vals)


def derolled_slope(p, t):
    """Range of ``(p - t) / (1 + p t)`` over boxes ``p`` (the rolled image's
    normalized slope ``dx/dy``) and ``t`` (``tan(roll)``), or None unless
    ``1 + p t > 0`` on the box (bilinear: checked at the corners).

    Increasing in ``p`` and decreasing in ``t`` there (module docstring)."""
    if min(1.0 + pp * tt for pp in p for tt in t) <= 0.0:
        return None
    return (p[0] - t[1]) / (1.0 + p[0] * t[1]), (p[1] - t[0]) / (1.0 + p[1] * t[0])


#: the heading the identification check admits (hypothesis: |yaw| below it) [rad]
MAX_YAW_RAD = math.pi / 4
#: least width [px] the corner triangle of check 2 must have on the row above the lit region
_WEDGE_PX = 3.0


def side_edges_identified(d, camera: CameraConfig) -> bool:
    """True when the detection's side lines are shown to be the runway's side edges
    (checks 1 to 3 of the module docstring; the heading's range is checked in
    :meth:`LateralModel.bound`)."""
    d_fx, d_fy, d_cx, d_cy = camera.fx_px, camera.fy_px, camera.cx_px, camera.cy_px
    width_px = int(camera.width_px)
    if not d.border_clear or d.lit_top_row is None or d.side_slope_l is None or d.side_slope_r is None:
        return False
    r = float(d.lit_top_row) - 1.0
    if r < 0.0:
        return False
    # the width line's slope k = q_R - q_L [px per row], bounded below from the side slopes
    # and from the full rows' widths (any two rows: the least slope of a line through both)
    k_lo = float(d.side_slope_r[0]) - float(d.side_slope_l[1])
    rows = np.asarray(d.rows, dtype=float)
    if len(rows) >= 2:
        q_lo, _ = _slope_bounds_sorted(rows, np.asarray(d.row_w_lo, dtype=float)[None],
                                       np.asarray(d.row_w_hi, dtype=float)[None])
        k_lo = max(k_lo, float(q_lo[0]))
    if not k_lo > 0.0:
        return False
    # check 3: the meeting point's normalized box within the unit circle (not T)
    xs = [(float(u) - d_cx) / d_fx for u in (d.uv_v_lo[0], d.uv_v_hi[0])]
    ys = [(float(v) - d_cy) / d_fy for v in (d.uv_v_lo[1], d.uv_v_hi[1])]
    if max(abs(x) for x in xs) ** 2 + max(abs(y) for y in ys) ** 2 > 1.0:
        return False
    if k_lo * (r - float(d.uv_v_hi[1])) < _WEDGE_PX:
        return False
    # both side lines at row r inside the image's columns: x = u_C + q (r - v_C)
    for (lo, hi), q, side in (((d.corner_l_lo, d.corner_l_hi), d.side_slope_l, 0),
                              ((d.corner_r_lo, d.corner_r_hi), d.side_slope_r, 1)):
        dv = (r - float(hi[1]), r - float(lo[1]))
        x = _add((float(lo[0]), float(hi[0])), _mul((float(q[0]), float(q[1])), dv))
        if x[0] < 0.0 or x[1] > width_px - 1:
            return False
    return True


def _pad_angle(iv):
    return iv[0] - _PAD_ABS_RAD - _PAD_REL * abs(iv[0]), iv[1] + _PAD_ABS_RAD + _PAD_REL * abs(iv[1])


class LateralModel:
    """Heading, lateral offset and roll bounds from a detection (module docstring).

    Parameters
    ----------
    camera : CameraConfig
        the pinhole geometry the detector used.
    runway : RunwayConfig
        the runway (its width ``W`` scales the offset).
    roll_pieces : int
        pieces the roll interval is cut into for the side-line offset.
    """

    def __init__(self, camera: CameraConfig, runway: RunwayConfig, roll_pieces: int = ROLL_PIECES):
        self.fx, self.fy, self.cx, self.cy = camera.fx_px, camera.fy_px, camera.cx_px, camera.cy_px
        self.width_m = float(runway.width_m)
        self.camera = camera
        self.roll_pieces = max(1, int(roll_pieces))

    def _norm(self, lo, hi):
        """Normalized boxes ``(x, y)`` of a pixel box ``(u, v)``-``lo`` .. ``hi``."""
        return (((lo[0] - self.cx) / self.fx, (hi[0] - self.cx) / self.fx),
                ((lo[1] - self.cy) / self.fy, (hi[1] - self.cy) / self.fy))

    def bound(self, detection) -> LateralIntervals | None:
        """The lateral bounds of one detection, or None when the side lines are not shown to
        be the side edges (:func:`side_edges_identified`, the heading check) or the roll
        interval reaches +-90 deg. The offset routes that cannot be bounded are
        None; the offset interval is then the other route's, or unbounded (``-inf, inf``)."""
        d = detection
        if not side_edges_identified(d, self.camera):
            return None
        roll = (float(d.roll_lo), float(d.roll_hi))
        if not (-0.5 * math.pi < roll[0] <= roll[1] < 0.5 * math.pi):
            return None
        # the heading on the detector's roll first: the refinement reads V as the runway's
        yaw, pitch = self.heading(d, roll)
        if not (-MAX_YAW_RAD < yaw[0] <= yaw[1] < MAX_YAW_RAD):
            return None  # outside the envelope hypothesis
        refined = self.refined_roll(d)
        if refined is not None:
            roll = refined
            yaw, pitch = self.heading(d, roll)
        lines = self.offset_from_side_lines(d, yaw, pitch, roll)
        corners = self.offset_from_corners(d, yaw, pitch, roll)
        lo, hi = -math.inf, math.inf
        for r in (lines, corners):
            if r is not None:
                lo, hi = max(lo, r[0]), min(hi, r[1])
        if lo > hi:
            # two sound routes cannot disagree; an empty intersection means a hypothesis
            # broke: give no offset rather than a wrong one
            lo, hi = -math.inf, math.inf
        return LateralIntervals(yaw_lo_rad=yaw[0], yaw_hi_rad=yaw[1], offset_lo_m=lo, offset_hi_m=hi,
                                roll_lo_rad=roll[0], roll_hi_rad=roll[1], pitch_lo_rad=pitch[0],
                                pitch_hi_rad=pitch[1], offset_lines_m=lines, offset_corners_m=corners,
                                yaw_corners_rad=self.heading_from_corners(d, yaw, pitch, roll))

    def refined_roll(self, d, steps: int = ROLL_STEPS):
        """The detector's roll interval narrowed with the signed near-edge tilt (module
        docstring, Roll), or None when a step's condition fails (then the detector's
        interval stands). Every step intersects, so the result lies inside the detector's."""
        roll = (float(d.roll_lo), float(d.roll_hi))
        k = self.fx / self.fy  # dv/du [px/px] -> dy/dx (normalized)
        bn = (math.atan(float(d.near_slope[0]) * k), math.atan(float(d.near_slope[1]) * k))
        x_v, y_v = self._norm(d.uv_v_lo, d.uv_v_hi)
        corners = [self._norm(lo, hi) for lo, hi in ((d.corner_l_lo, d.corner_l_hi), (d.corner_r_lo, d.corner_r_hi))]
        for _ in range(steps):
            xp, yp = derolled(x_v, y_v, roll)
            # B cos^2(theta) = x'_V / (1 + y'_V^2)
            bc = _div(xp, _add((1.0, 1.0), _sq(yp)))
            best = None
            for x, y in corners:
                xb, yb = derolled(x, y, roll)
                den = _add((1.0, 1.0), _mul(bc, xb))
                if not den[0] > 0.0:
                    continue
                t = _div(_mul(bc, _sub(yb, yp)), den)
                bp = (math.atan(t[0]), math.atan(t[1]))
                best = bp if best is None else (max(best[0], bp[0]), min(best[1], bp[1]))
            if best is None:
                return None
            # padded outward each step: at the limit the two corners' intervals shrink to
            # one value, and rounding alone could make them disjoint
            new = (max(roll[0], best[0] - bn[1] - _PAD_STEP_RAD), min(roll[1], best[1] - bn[0] + _PAD_STEP_RAD))
            if new[0] > new[1]:
                return None  # empty: a premise broke; keep the detector's interval
            roll = new
        return roll[0] - _PAD_ABS_RAD, roll[1] + _PAD_ABS_RAD

    def heading(self, d, roll):
        """``(yaw, pitch)`` intervals [rad] from the vanishing-point box and the roll interval."""
        x_v, y_v = self._norm(d.uv_v_lo, d.uv_v_hi)
        xp, yp = derolled(x_v, y_v, roll)
        yaw = heading_range(xp, yp)
        pitch = (math.atan(yp[0]), math.atan(yp[1]))
        return _pad_angle(yaw), _pad_angle(pitch)

    def offset_from_side_lines(self, d, yaw, pitch, roll):
        """Offset interval [m] from the side lines' slopes (module docstring), or None."""
        if d.side_slope_l is None or d.side_slope_r is None:
            return None
        k = self.fy / self.fx  # du/dv [px/px] -> dx/dy (normalized)
        pl = _scale(tuple(map(float, d.side_slope_l)), k)
        pr = _scale(tuple(map(float, d.side_slope_r)), k)
        # p_0 = sin(theta) tan(psi): the image slope of the ground line under the camera
        p0 = _mul(_sin(pitch), _tan(yaw))
        r0, r1 = roll
        n = self.roll_pieces if r1 > r0 else 1
        lo, hi = math.inf, -math.inf
        for i in range(n):
            # piece ends computed so that consecutive pieces share their end exactly
            a_r = r0 + (r1 - r0) * i / n if i else r0
            b_r = r0 + (r1 - r0) * (i + 1) / n if i < n - 1 else r1
            t = (math.tan(a_r), math.tan(b_r))
            dl, dr = derolled_slope(pl, t), derolled_slope(pr, t)
            if dl is None or dr is None:
                return None
            f = offset_ratio_range(_sub(dl, p0), _sub(dr, p0))
            if f is None:
                return None
            lo, hi = min(lo, f[0]), max(hi, f[1])
        return self._offset_m(lo, hi)

    def _derolled_corner(self, lo, hi, roll):
        x, y = self._norm(lo, hi)
        return derolled(x, y, roll)

    def _level_frame(self, d, pitch, roll):
        """Per near corner ``(x', g, c)``: de-rolled column, ``g = y' cos theta - sin theta``
        (> 0, checked) and ``c = cos theta + y' sin theta``; None when a corner is not
        below the horizon on its whole box."""
        ct, st = _cos(pitch), _sin(pitch)
        out = []
        for lo, hi in ((d.corner_l_lo, d.corner_l_hi), (d.corner_r_lo, d.corner_r_hi)):
            xp, yp = self._derolled_corner(lo, hi, roll)
            g = _sub(_mul(yp, ct), st)
            if not g[0] > 0.0:
                return None
            out.append((xp, g, _add(ct, _mul(yp, st))))
        return out

    def offset_from_corners(self, d, yaw, pitch, roll):
        """Offset interval [m] from the near corners' boxes (module docstring), or None."""
        lf = self._level_frame(d, pitch, roll)
        if lf is None:
            return None
        cw, sw = _cos(yaw), _sin(yaw)
        # rho = (cos(psi) x' - sin(psi) c) / g, per corner
        rho = [_div(_sub(_mul(cw, xp), _mul(sw, c)), g) for xp, g, c in lf]
        f = offset_ratio_range(rho[0], rho[1])
        return None if f is None else self._offset_m(*f)

    def heading_from_corners(self, d, yaw, pitch, roll):
        """Heading interval [rad] from the near corners alone (a cross-check), or None."""
        lf = self._level_frame(d, pitch, roll)
        if lf is None:
            return None
        (xl, gl, cl), (xr, gr, cr) = lf
        dF = _sub(_div(cl, gl), _div(cr, gr))
        dLat = _sub(_div(xr, gr), _div(xl, gl))  # Lat_L - Lat_R = x'_R / g_R - x'_L / g_L
        if not dLat[0] > 0.0:
            return None
        r = _div(dF, dLat)
        return _pad_angle((math.atan(r[0]), math.atan(r[1])))

    def _offset_m(self, lo, hi):
        W = self.width_m
        lo, hi = W * lo, W * hi
        return lo - _PAD_REL * (abs(lo) + W), hi + _PAD_REL * (abs(hi) + W)
