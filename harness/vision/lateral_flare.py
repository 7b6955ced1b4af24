r"""Heading and lateral offset from the runway's side edges alone (flare and roll-out).

In the flare and on the roll-out the runway's beginning has left the image: the detector
gives no :class:`~harness.interfaces.Detection`, so :mod:`harness.vision.lateral` cannot
run. :class:`SideLineLateralBound` bounds the same two quantities from what
:class:`~harness.vision.height.HeightBound` reads, the side edges row by row
(:meth:`~harness.vision.height.HeightBound.side_lines`: the slope boxes ``q_L``, ``q_R``
of both side lines [px/px, ``du/dv``] and the box of their meeting point, the vanishing
point ``(u_0, v_0)``), for **any roll** with ``|roll| <= max_roll_deg``:

* ``yaw`` [rad]: the camera's heading relative to the runway axis (pose ``yaw_rad``,
  positive to the left);
* ``y`` [m]: the camera's lateral offset from the centre line (pose ``y_m``, positive left).

Conventions are :mod:`harness.vision.lateral`'s: normalized image ``x = (u - c_x) / f_x``
(right), ``y = (v - c_y) / f_y`` (down); the camera rolls about its optical axis, so the
image is the zero-roll ("de-rolled") image turned by the roll ``r``:
``x' = x cos r - y sin r``, ``y' = x sin r + y cos r``.

Why the roll is a hypothesis
----------------------------
Two side lines give four numbers (the vanishing point and two slopes); the camera has five
unknowns besides its distance along the runway (pitch, heading, roll, offset, height). For
every roll the four numbers give exactly one pitch, heading, offset and height, so the side
lines alone cannot tell the roll: the bounds are the union over every roll in
``[-max_roll, max_roll]`` (default 5 deg: a decrab flies a wing low). The part of the width
this costs is not pixel error and does not shrink with resolution: at height ``Z`` on the
centre line the offset moves by ``dY/dr = -W / sin(2 a)``, ``tan a = W cos(theta) / (2 Z
cos(psi))``, about ``Z`` per radian high up, ``W^2 / (4 Z)`` near the ground; the heading by
about ``tan(theta)`` per radian of roll. Measured (``results/vision/lateral-flare-soundness.json``,
8,000 poses, roll within 5 deg): median widths 0.94 deg (heading) and 4.7 m, 0.17 runway
widths (offset) over the frames bounded; 0.25 widths at 2-5 m, 0.17 at 5-15 m.

What the image does check: a roll for which a side line's de-rolled direction would point at
or above the horizon (below, *Feasible rolls*) is impossible; such rolls are dropped, and a
frame with no feasible roll within the hypothesis gives no bound (the roll hypothesis is then
contradicted by the image). ``roll_lo_rad``/``roll_hi_rad`` report the feasible rolls.

Heading (exact)
---------------
The runway direction's de-rolled vanishing point is ``x'_V = tan(psi) / cos(theta)``,
``y'_V = tan(theta)``, so ``psi = atan(x'_V / sqrt(1 + y'_V^2))`` exactly, for any pitch,
offset and height (:func:`harness.vision.lateral.heading_range`: increasing in ``x'``, its
modulus decreasing in ``|y'|``; range over a box at the box's ends).

Offset (exact)
--------------
The ground line ``y = y_e`` has the de-rolled image slope ``p'_e = dx'/dy' = p_0 - k_e
cos(theta) / cos(psi)``, ``k_e = (y_e - Y) / Z``, ``p_0 = sin(theta) tan(psi)``
(:mod:`harness.vision.lateral`); with the side edges ``y_e = +W/2`` (left, ``p'_L``) and
``-W/2`` (right, ``p'_R``) the height and the attitude's factors cancel in::

    Y / W = F(p'_L, p'_R, p_0) = (p'_L + p'_R - 2 p_0) / (2 (p'_R - p'_L)),

and ``p_0 = sin(theta) tan(psi) = x'_V y'_V / (1 + y'_V^2)`` is a function of the de-rolled
vanishing point alone. ``p'_R - p'_L = W cos(theta) / (Z cos(psi)) > 0``. Where ``p'_R > p'_L``
on the whole box, ``dF/dp'_L = 4 (p'_R - p_0) / D^2``, ``dF/dp'_R = -4 (p'_L - p_0) / D^2``
(``D = 2 (p'_R - p'_L)``) and ``dF/dp_0 = -2 / D``: ``F`` is monotone in each argument for
the others fixed, so its range over a box is spanned by its values at the box's eight
corners. An end at infinity (below) enters as its limit: ``F -> -1/2`` as ``p'_L -> -inf``
and ``F -> +1/2`` as ``p'_R -> +inf``, whatever the other arguments (moving one coordinate at
a time to its maximizing end, each step's supremum is a corner value or such a limit).
``g(y) = y / (1 + y^2)`` is increasing on ``[-1, 1]`` (``g' = (1 - y^2) / (1 + y^2)^2``), so
``p_0``'s box is ``x'`` times ``g`` of ``y'``'s ends; ``|y'_V| <= 1`` is checked.

Feasible rolls
--------------
A visible ground point is strictly below the horizon in the de-rolled image: with depth
``z_c > 0`` and ``cos(theta) > 0``, ``y' - tan(theta) = Z / (cos(theta) z_c) > 0``. So the
visible part of a side edge is a half-line from ``V`` whose de-rolled direction
``(sin a', cos a')`` has ``a' in (-pi/2, pi/2)``, and ``p' = tan(a')``. The de-rolling turns
directions by ``-r``: ``a' = a - r``, ``a`` the direction in the rolled image. The rows read
have widths that grow downward on the whole width-slope box (``q_w > 0``, checked): they lie
below the vanishing point, so both half-lines point down in the image too, ``a = atan(p)``,
``p = q f_y / f_x`` the rolled normalized slope. Hence, exactly::

    a' = atan(p) - r  in  (-pi/2, pi/2),

and over the boxes ``a'`` lies in ``[atan(p_lo) - r_hi, atan(p_hi) - r_lo]`` clipped to
``(-pi/2, pi/2)``; a clipped end makes ``p'`` unbounded on that side (a line within the roll
of the horizontal: its tilt is the roll's or the offset's). A piece of rolls whose interval
lies wholly outside is infeasible. This is what :func:`harness.vision.lateral.derolled_slope`'s
``1 + p t > 0`` (``cos(a - r) > 0``) expresses, used here to keep the bound finite and to cut
the roll.

The roll is shared by both slopes and the vanishing point; the hypothesis interval is cut into
``roll_pieces`` pieces, each piece bounded by interval arithmetic and the union kept (sound:
every roll lies in a piece; tighter: within a piece the shared roll is decorrelated over a
smaller range only).

Which lines are the side edges (checked)
----------------------------------------
Everything above reads the rows' first and last lit columns as the side edges. Yawed, banked
and far off the centre line that can be wrong (seen in the study,
``scripts/lateral_flare_soundness.py``, before these checks: a heading of the wrong sign from
a near edge, or a far edge cut by the image border, read as a side edge). A frame is refused
(:meth:`SideLineLateralBound.side_edges_unproven`) unless

1. the lit region reaches the image's bottom row (the runway's lowest point is not in view:
   frames showing it are the detector's, :mod:`harness.vision.lateral`);
2. no lit pixel lies on the left or right image border from the top lit row down to the last
   row read: the far end is in view from corner to corner, so the top of the lit region is
   the far edge and the rows below it are bounded by the side edges (the far rows skipped
   as the height bound does);
3. the bottom row is lit in one run, and either across the whole image (then the beginning's
   image line does not meet the image: the runway lies on its far side, which at every image
   column is above it, so a lit bottom-row pixel below a visible part of it is impossible;
   proven, for ``|yaw| + hfov/2 < 90 deg``), or each end of the run inside the image lies
   within the pixel margins of that side line's box extrapolated to the bottom row, and an
   end on the border is reachable by the line. If the beginning cut in above the bottom row,
   the run's end there would lie inside the polygon, off the side line by the two lines'
   divergence from the near corner; this check bounds how far a cut can reach into the rows
   read by the lines' own boxes, but does not exclude a cut smaller than them: checked, not
   proven (zero violations in the study with it; six in 7,000 frames, roll within 5 or 10 deg,
   without checks 1-3, all with the runway's bottom in view).

With a measured roll, besides: the far end's rows are skipped by its span from the top row
(:meth:`HeightBound.side_lines <harness.vision.height.HeightBound.side_lines>`' ``far_span``):
banked beside the runway, a far end leaving the image through the bottom row passes checks 2
and 3 and reads as a side edge; and with the horizon's pitch (``bound(..., pitch=...)``) the
side lines' vanishing point must lie on the horizon
(:func:`~harness.vision.horizon.vanishing_point_meets_horizon`).

Hypotheses
----------
* ``|roll| <= max_roll_deg`` (not checkable from the side lines beyond the feasible rolls above),
  unless ``bound(image, roll=(lo, hi))`` is handed a roll bound measured from the image
  (:class:`harness.vision.flare_roll.FlareRollBound`): every formula above holds for any roll,
  so the pieces then cut ``[lo, hi]`` and the bounds need no roll hypothesis (the skipped end
  rows allow the roll's tilt plus the yaw's share, :mod:`harness.vision.height`).
* The camera looks forward along the runway: ``|yaw| < 45 deg``, ``|pitch| < 45 deg``
  (``|y'_V| <= 1`` checked; a camera looking back along the runway renders a similar image).
* :meth:`~harness.vision.height.HeightBound.side_lines`' premises: flat runway, pinhole
  camera, the rows read bounded by the two side edges (its skipped far- and near-end rows
  assume those edges tilt by at most ``tan(max_roll)``; its occluder checks).

Floating point: every final bound is padded outward (:data:`_PAD_REL`, :data:`_PAD_ABS_RAD`),
far above the rounding of the few dozen operations; the clipping of ``a'`` keeps a margin of
:data:`_PAD_ABS_RAD` before ``tan``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from harness.config import RunwayConfig
from harness.vision.camera import CameraConfig
from harness.vision.detector import line_value, side_margins
from harness.vision.height import END_TILT_EXTRA_RAD, MAX_MEASURED_ROLL_RAD, HeightBound
from harness.vision.horizon import vanishing_point_meets_horizon
from harness.vision.lateral import derolled, heading_range
from harness.vision.measurement import _mul

#: pieces the roll hypothesis interval is cut into (union of the pieces' bounds)
ROLL_PIECES = 24
#: relative / absolute outward padding of every final bound (floating-point rounding)
_PAD_REL = 1e-9
_PAD_ABS_RAD = 1e-12
_HALF_PI = 0.5 * math.pi


@dataclass(frozen=True)
class FlareLateralInterval:
    """Bounds on the camera's heading and lateral offset from the side edges of one image.

    Attributes
    ----------
    yaw_lo_rad, yaw_hi_rad : float
        heading of the optical axis relative to the runway axis (pose ``yaw_rad``, positive
        to the left), for every feasible roll within the hypothesis.
    offset_lo_m, offset_hi_m : float
        lateral offset of the camera from the centre line (pose ``y_m``, positive left);
        ``-inf``/``inf`` when the side lines' boxes cannot separate the lines.
    roll_lo_rad, roll_hi_rad : float
        the rolls within ``[-max_roll, max_roll]`` the image admits (the hull of the feasible
        pieces): the hypothesis, cut only where a side line's direction would reach the horizon.
    rows : int
        side-edge rows read.
    yaw_level_rad, offset_level_m : float or None
        the centres of the bounds at zero roll (None when that roll is infeasible or the
        offset unbounded): point estimates, not bounds.
    """

    yaw_lo_rad: float
    yaw_hi_rad: float
    offset_lo_m: float
    offset_hi_m: float
    roll_lo_rad: float
    roll_hi_rad: float
    rows: int
    yaw_level_rad: float | None = None
    offset_level_m: float | None = None


def _derolled_slope_range(a, r):
    """Box of ``tan(a' )``, ``a' = atan(p) - roll``, over the angle box ``a`` = ``atan`` of the
    slope box and the roll box ``r``, with ``a'`` clipped to ``(-pi/2, pi/2)`` (module
    docstring, Feasible rolls); None when the clipped interval is empty. A clipped end gives
    ``-inf``/``inf``."""
    lo, hi = a[0] - r[1] - _PAD_ABS_RAD, a[1] - r[0] + _PAD_ABS_RAD
    if hi <= -_HALF_PI or lo >= _HALF_PI:
        return None
    p_lo = -math.inf if lo <= -_HALF_PI + _PAD_ABS_RAD else math.tan(lo)
    p_hi = math.inf if hi >= _HALF_PI - _PAD_ABS_RAD else math.tan(hi)
    return p_lo, p_hi


def offset_ratio_range(pl, pr, p0):
    """Range of ``F = (p_L + p_R - 2 p_0) / (2 (p_R - p_L))`` over the box ``pl`` x ``pr`` x
    ``p0`` (``pl[0]`` may be ``-inf``, ``pr[1]`` ``+inf``), or None unless ``p_R > p_L`` on the
    whole box.

    Monotone in each argument for the others fixed (module docstring), so the range is
    spanned by the finite corners' values and the limits ``-1/2`` (``p_L -> -inf``) and
    ``+1/2`` (``p_R -> +inf``).
    """
    if not pr[0] > pl[1]:
        return None
    vals = []
    for a in pl:
        for b in pr:
            if math.isinf(a):
                vals.append(-0.5)
            elif math.isinf(b):
                vals.append(0.5)
            else:
                vals.extend((a + b - 2.0 * c) / (2.0 * (b - a)) for c in p0)
    return min(vals), max(vals)


def _p0_range(xp, yp):
    """Box of ``p_0 = x' y' / (1 + y'^2)`` (``sin(theta) tan(psi)``), or None unless
    ``|y'| <= 1`` on the box (where ``y / (1 + y^2)`` is increasing)."""
    if not (-1.0 <= yp[0] and yp[1] <= 1.0):
        return None
    g = (yp[0] / (1.0 + yp[0] * yp[0]), yp[1] / (1.0 + yp[1] * yp[1]))
    return _mul(xp, g)


class SideLineLateralBound:
    """Heading and lateral-offset bounds from the side edges alone (module docstring).

    Parameters
    ----------
    camera : CameraConfig
        the pinhole geometry.
    runway : RunwayConfig
        the runway (its width ``W`` scales the offset).
    max_roll_deg : float
        the roll hypothesis: the bounds hold for any ``|roll| <= max_roll_deg`` [deg].
    extra_margin_px : float
        widens every side edge's pixel margin (as :class:`~harness.vision.height.HeightBound`).
    tolerance : ImageTolerance or None
        the detector's image policy, as :class:`~harness.vision.height.HeightBound`'s.
    roll_pieces : int
        pieces the roll interval is cut into.
    """

    def __init__(self, camera: CameraConfig, runway: RunwayConfig, max_roll_deg: float = 5.0,
                 extra_margin_px: float = 0.0, tolerance=None, roll_pieces: int = ROLL_PIECES):
        if not 0.0 <= max_roll_deg < 45.0:
            raise ValueError(f"max_roll_deg must lie in [0, 45), got {max_roll_deg!r}")
        #: the side-line reader, with the same roll hypothesis for its skipped end rows
        self.side = HeightBound(camera, runway, extra_margin_px=extra_margin_px, max_roll_deg=max_roll_deg,
                                tolerance=tolerance)
        self.fx, self.fy = camera.fx_px, camera.fy_px
        self.width_m = float(runway.width_m)
        self.max_roll = math.radians(max_roll_deg)
        self.roll_pieces = max(1, int(roll_pieces))
        #: why the last call gave None (a short phrase), or None after a bound
        self.last_reason: str | None = None

    def bound(self, image, roll=None, far_profile: bool = False, pitch=None) -> FlareLateralInterval | None:
        """The bounds from ``image``, or None (reason in :attr:`last_reason`) where the side
        edges are not read, the rows are not shown to lie below the vanishing point, the
        pitch check fails or no roll within the hypothesis fits the image.

        Parameters
        ----------
        image : ndarray
            the camera image.
        roll : (float, float) or None
            a roll bound ``(lo, hi)`` [rad] measured elsewhere
            (:class:`harness.vision.flare_roll.FlareRollBound`), used instead of the
            hypothesis ``|roll| <= max_roll_deg``: the pieces cut ``[lo, hi]``, and the side
            lines' skipped end rows allow a tilt of ``|roll|`` plus
            :data:`harness.vision.height.END_TILT_EXTRA_RAD`. None (default): the hypothesis,
            outputs unchanged.
        far_profile : bool
            the far rows skipped also from the column tops
            (:meth:`HeightBound.side_lines <harness.vision.height.HeightBound.side_lines>`' option,
            under the same tilt premise: the roll hypothesis's, or the measured roll's). Near the
            ground the side edges splay, and without it the far-end skip reaches past the rows
            where both edges are in view (no bound below about 2 m).
        pitch : (float, float) or None
            with ``roll``, both from the horizon (:class:`harness.vision.horizon.HorizonBound`):
            a pitch bound ``(lo, hi)`` [rad]; side lines whose vanishing point is off that
            horizon are not the side edges and give no bound
            (:func:`harness.vision.horizon.vanishing_point_meets_horizon`). Ignored without ``roll``.
        """
        if roll is None:
            s = self.side.side_lines(image, far_profile=far_profile)
        else:
            if not (-MAX_MEASURED_ROLL_RAD <= roll[0] <= roll[1] <= MAX_MEASURED_ROLL_RAD):
                self.last_reason = "measured roll out of range"
                return None
            r_abs = max(abs(roll[0]), abs(roll[1]))
            s = self.side.side_lines(image, far_slope=math.tan(r_abs + END_TILT_EXTRA_RAD), far_profile=far_profile,
                                     far_span=True)
        if s is None:
            self.last_reason = "no side lines"
            return None
        why = self.side_edges_unproven(image, s)
        if why is not None:
            self.last_reason = why
            return None
        if roll is not None and pitch is not None and not vanishing_point_meets_horizon(s.xv, s.yv, roll, pitch):
            self.last_reason = "vanishing point off the horizon"
            return None
        return self.bound_lines(s, roll)

    def side_edges_unproven(self, image, s) -> str | None:
        """Why the rows read are not shown to be bounded by the side edges (module docstring,
        Which lines are the side edges), or None when the checks pass."""
        hb = self.side
        d = hb._detector
        if d.tolerance is not None:
            image = d._clean(image)
            if image is None:
                return "image not cleaned"
        mask = image != hb.background
        H, W = mask.shape
        lit = np.flatnonzero(mask.any(axis=1))
        if lit[-1] != H - 1:
            return "runway bottom in view"
        last = int(s.t[-1])
        if mask[lit[0]:last + 1, 0].any() or mask[lit[0]:last + 1, W - 1].any():
            return "far end not wholly in view"
        bottom = np.flatnonzero(mask[H - 1])
        if bottom[-1] - bottom[0] + 1 != len(bottom):
            return "bottom row not one run"
        if bottom[0] == 0 and bottom[-1] == W - 1:
            return None  # the whole bottom row lit: the beginning is out of view (proven)
        v = float(H - 1)
        for end, lo, hi, q, left in ((bottom[0], s.xl_lo, s.xl_hi, s.ql, True),
                                     (bottom[-1], s.xr_lo, s.xr_hi, s.qr, False)):
            a, c = line_value(s.t, lo, hi, q[0], q[1], v, v)
            k = max(abs(q[0]), abs(q[1]))
            m_lo_l, m_hi_l, m_lo_r, m_hi_r = side_margins(k)
            m_lo, m_hi = (float(m_lo_l), float(m_hi_l)) if left else (float(m_lo_r), float(m_hi_r))
            m_lo, m_hi = m_lo + hb.e, m_hi + hb.e
            at_border = end == 0 if left else end == W - 1
            if at_border:
                # the line must be able to pass at or beyond the border
                if (left and a > m_hi) or (not left and c < W - 1 - m_lo):
                    return "bottom row off the side lines"
            elif c < end - m_lo or a > end + m_hi:
                return "bottom row off the side lines"
        return None

    def bound_lines(self, s, roll=None) -> FlareLateralInterval | None:
        """The bounds from side-line boxes (:class:`~harness.vision.height.SideLines`), for
        every roll within the hypothesis or, when given, within ``roll = (lo, hi)`` [rad]."""
        self.last_reason = None
        if not s.qw[0] > 0.0:
            # the rows may lie above the vanishing point: the directions are not shown
            self.last_reason = "width slope not positive"
            return None
        k = self.fy / self.fx  # du/dv [px/px] -> dx/dy (normalized)
        a_l = (math.atan(s.ql[0] * k), math.atan(s.ql[1] * k))
        a_r = (math.atan(s.qr[0] * k), math.atan(s.qr[1] * k))
        if roll is None:
            r_max, n = self.max_roll, self.roll_pieces if self.max_roll > 0.0 else 1
            r_lo, r_span = -r_max, 2.0 * r_max
            r_hi = r_max
        else:
            r_lo, r_hi = float(roll[0]), float(roll[1])
            r_span, n = r_hi - r_lo, self.roll_pieces if r_hi > r_lo else 1
        yaw = [math.inf, -math.inf]
        off = [math.inf, -math.inf]
        roll = [math.inf, -math.inf]
        for i in range(n):
            # piece ends computed so that consecutive pieces share their end exactly
            # (with the hypothesis, -r_max + 2 r_max i / n as before)
            r0 = r_lo + r_span * i / n if i else r_lo
            r1 = r_lo + r_span * (i + 1) / n if i < n - 1 else r_hi
            piece = self._piece(s, a_l, a_r, (r0, r1))
            if piece is None:
                continue
            if piece == "pitch":
                self.last_reason = "pitch beyond 45 deg"
                return None
            y, f = piece
            yaw = [min(yaw[0], y[0]), max(yaw[1], y[1])]
            roll = [min(roll[0], r0), max(roll[1], r1)]
            if f is None:
                off = [-math.inf, math.inf]
            else:
                off = [min(off[0], f[0]), max(off[1], f[1])]
        if roll[0] > roll[1]:
            self.last_reason = "no feasible roll within the hypothesis"
            return None
        yaw_lv, off_lv = None, None
        level = self._piece(s, a_l, a_r, (0.0, 0.0))
        if level is not None and level != "pitch":
            yaw_lv = 0.5 * (level[0][0] + level[0][1])
            if level[1] is not None:
                off_lv = self.width_m * 0.5 * (level[1][0] + level[1][1])
        W = self.width_m
        o_lo, o_hi = W * off[0], W * off[1]
        return FlareLateralInterval(
            yaw_lo_rad=yaw[0] - _PAD_ABS_RAD - _PAD_REL * abs(yaw[0]),
            yaw_hi_rad=yaw[1] + _PAD_ABS_RAD + _PAD_REL * abs(yaw[1]),
            offset_lo_m=o_lo - _PAD_REL * (abs(o_lo) + W) if math.isfinite(o_lo) else -math.inf,
            offset_hi_m=o_hi + _PAD_REL * (abs(o_hi) + W) if math.isfinite(o_hi) else math.inf,
            roll_lo_rad=roll[0], roll_hi_rad=roll[1], rows=s.rows, yaw_level_rad=yaw_lv, offset_level_m=off_lv)

    def _piece(self, s, a_l, a_r, r):
        """``(yaw, offset ratio or None)`` for the rolls ``r``; None when a side line's
        de-rolled direction cannot point below the horizon (infeasible rolls); ``"pitch"``
        when the de-rolled vanishing row leaves ``[-1, 1]``."""
        pl, pr = _derolled_slope_range(a_l, r), _derolled_slope_range(a_r, r)
        if pl is None or pr is None:
            return None
        xp, yp = derolled(s.xv, s.yv, r)
        p0 = _p0_range(xp, yp)
        if p0 is None:
            return "pitch"
        return heading_range(xp, yp), offset_ratio_range(pl, pr, p0)
