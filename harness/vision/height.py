r"""Camera height above the runway from the runway's side edges (for the flare).

Used in the flare, when the runway's beginning may be out of the image: only
rows where both side edges are inside the image are read, with the
detector's own per-row margins (:func:`harness.vision.detector.side_margins`,
OpenCV's fill rule), so every row's width interval ``[w_lo, w_hi]`` contains
the true width along that row.

Geometry at zero roll (runway level, pitch theta nose up, yaw psi from the
runway's direction): a row ``v`` sees the ground at the depth
``Z = h / (tan(phi) cos(theta) - sin(theta))``, ``tan(phi) = (v - c_y)/f_y`` (angle
below the optical axis); the ground line seen by the row is parallel to the image
plane, and the runway crosses it over ``W / cos(psi)``, so the width along the row is::

    w(v) = f_x W (tan(phi) cos(theta) - sin(theta)) / (h cos(psi))
         = f_x W cos(theta) (v - v_0) / (f_y h cos(psi)),     v_0 = c_y + f_y tan(theta)

``v_0`` is the vanishing row of the runway direction: the detector's
:func:`~harness.detector.vanishing_row_bounds` bounds it from the width intervals
(widths linear in ``v``, vanishing at ``v_0``). ``psi`` is bounded by the vanishing
point's column ``u_0`` (the side lines' intersection): ``|tan psi| = |x_0| cos(theta)``,
``x_0 = (u_0 - c_x) / f_x``. Every row, and the width line's slope ``q_w = dw/dv``, bound
``h_0 = f_x W cos(theta) (v - v_0) / (f_y w cos(psi))``, the height at zero roll.

Roll. The camera rolls about its optical axis, so the image is the zero-roll image
turned by the roll ``r`` about the principal point (normalized coordinates
``(x, y) = (cos r x' + sin r y', -sin r x' + cos r y')``). The width along an image row
is still linear in ``v`` and vanishes at the vanishing point's row, so ``v_0``'s bound
holds; the de-rolled vanishing point gives ``theta = atan(sin r x_0 + cos r y_0)`` and
``|x'_0| <= |x_0| + sin|r| |y_0|``; and a side line of image slope ``p = dx/dy`` has the
de-rolled slope ``(p - t)/(1 + p t)``, ``t = tan r``, so that::

    h = h_0 (1 + p_r t)(1 + p_l t) / (1 + t^2)

(:func:`roll_factor_range` bounds the factor over the slopes' and the roll's ranges).
The side lines alone cannot tell the roll (two slopes and the vanishing point, five
unknowns with the height), so the bounds hold for any roll within ``max_roll_deg``
(default 3 deg; the wing leveler holds the c172p within 2 deg over the envelope sweep):
an assumption of the bound, checked every frame with the other intervals (a roll beyond
it would show as an ``h`` or ``htheta`` violation). Near the ground the lines flatten
(``|p|`` large) and the roll's share of the width grows: measured median 6-9 % of the
height over the flare's poses at 320-1280 px, 14 % at 2 m. ``h_level``,
``theta_level`` are the zero-roll bounds' centres, the point estimates the flare flies on.

Measured roll. ``bound(image, roll=(lo, hi))`` takes a roll bound measured from the image
(:class:`harness.vision.flare_roll.FlareRollBound`, from the marker bar's transverse edges)
instead of the hypothesis: every formula above holds for any roll, and the roll enters only
through ``sin r`` (increasing), ``cos r`` (largest at 0), ``tan r`` (the factor's range,
:func:`roll_factor_range`) over ``[lo, hi]``, by interval arithmetic. The far- and near-end
rows skipped then allow those edges an image tilt of ``|roll| + END_TILT_EXTRA_RAD``
(5 deg): a transverse line's tilt is the roll plus the yaw's share
``atan(d / (|x'_T| - |x'|))``, ``d`` its depression below the horizon, ``|x'_T| =
1 / (|tan psi| cos theta)`` the transverse vanishing point's distance; the far end 850 m or
more ahead, 15 m up or lower, ``|yaw| <= 15 deg``, ``hfov <= 50 deg``: below 0.3 deg (a
premise of the reading, not checked). The zero-roll point estimates are unchanged.

Which lines are read, with a measured roll. Banked beside the runway the lit region leans
sideways, and a far end whose lower corner is out of the image (below the bottom row, or off
a side border) spans more columns than any row is wide: the width-based skip would stop inside
it and read the far end as a side edge (seen in ``scripts/horizon_soundness.py``'s study: a
height interval far below the truth). With a measured roll the skip therefore takes the far
end's span from the top row's lit run to the farthest lit column above each row (``far_span``:
if the far end reached a row, its span to that row would be at least the rows it crossed over
the tilt bound, and it runs along lit pixels), and the near end's skip the lit region's whole
column extent. With the horizon's pitch too (``bound(..., pitch=...)``) the side lines'
vanishing point must lie on the horizon
(:func:`~harness.vision.horizon.vanishing_point_meets_horizon`; the lines of a far end and a
side edge meet at a ground point below it), and the pitch bound is intersected with the
horizon's.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from harness.vision.detector import (MIN_ROWS, Detector, _line_values, far_end_span, side_line_bounds,
                                     side_slopes_and_border, vanishing_row_bounds)
from harness.vision.horizon import vanishing_point_meets_horizon
from harness.vision.measurement import _mul

#: with a measured roll, the far- and near-end rows skipped allow those edges an image tilt
#: of the roll's plus this much (the yaw's share, module docstring) [rad]
END_TILT_EXTRA_RAD = math.radians(5.0)
#: the far corner's bound from the column tops (:func:`far_corner_row_bound`): pixel margin
#: besides the tilt's half and the extra margin [px], and rows skipped below that bound
#: (the side edges' pixels beside the corner, as the tilt skip's 3 rows)
FAR_CORNER_MARGIN_PX = 1.5
FAR_CORNER_ROWS_BELOW = 3
#: a measured roll interval reaching beyond this gives no bound [rad]
MAX_MEASURED_ROLL_RAD = math.radians(40.0)


@dataclass(frozen=True)
class HeightInterval:
    """Bounds on the camera's height [m] and pitch [rad] from one image, the rows they
    came from, and the zero-roll point estimates."""

    h_lo: float
    h_hi: float
    theta_lo: float
    theta_hi: float
    rows: int
    #: the centres of the bounds at zero roll (None when that bound is empty): point
    #: estimates for a controller, not bounds
    h_level: float | None = None
    theta_level: float | None = None


@dataclass(frozen=True)
class SideLines:
    """The side edges' line bounds from one image (:meth:`HeightBound.side_lines`).

    Pixel coordinates (``u`` column, ``v`` row); slopes ``q = du/dv`` [px/px]. Under the
    bound's premises every box holds the true value.

    Attributes
    ----------
    rows : int
        side-edge rows read.
    t : ndarray
        those rows [px].
    xl_lo, xl_hi, xr_lo, xr_hi : ndarray
        the left / right side line's column at each row [px].
    w_lo, w_hi : ndarray
        the width between them along each row [px].
    ql, qr, qw : (float, float)
        slope boxes of the left and right side lines and of the width line.
    v0 : (float, float)
        the vanishing row (the width line's zero) [px].
    u0 : (float, float)
        the vanishing column (both side lines at rows ``v0``) [px].
    xv, yv : (float, float)
        the vanishing point in the normalized image, ``((u - c_x) / f_x, (v - c_y) / f_y)``.
    """

    rows: int
    t: np.ndarray
    xl_lo: np.ndarray
    xl_hi: np.ndarray
    xr_lo: np.ndarray
    xr_hi: np.ndarray
    w_lo: np.ndarray
    w_hi: np.ndarray
    ql: tuple
    qr: tuple
    qw: tuple
    v0: tuple
    u0: tuple
    xv: tuple
    yv: tuple


class HeightBound:
    """The flare's height and pitch bound (module docstring).

    Parameters
    ----------
    camera, runway : CameraConfig, RunwayConfig
        the pinhole geometry and the runway (its width ``W``).
    extra_margin_px : float
        widens every edge's pixel margin, besides ``tolerance``'s.
    max_roll_deg : float
        the roll the bounds hold for, ``|roll| <= max_roll_deg`` [deg].
    tolerance : ImageTolerance or None
        the detector's image policy (``faults.robust_detector``), applied here too: None
        (strict), an image with a grey level the rasterizer cannot produce gives no bound;
        otherwise the detector's cleaning and its extra margin. Either way, a side edge
        that is a vertical image line or bends into one (an occluder's boundary, the
        detector's checks) gives no bound; that costs clean bounds with the camera about
        over a side edge (a review sampled 26 of 4,500 clean poses lost, all 9.5-11 m to
        the side of a 20-m runway's centre), never soundness.
    """

    def __init__(self, camera, runway, extra_margin_px: float = 0.0, max_roll_deg: float = 3.0, tolerance=None):
        self.W, self.H = int(camera.width_px), int(camera.height_px)
        self.fx, self.fy, self.cx, self.cy = camera.fx_px, camera.fy_px, camera.cx_px, camera.cy_px
        self.width_m = float(runway.width_m)
        self.background = int(runway.background_level)
        #: the detector whose image policy and occluder checks the bound shares
        self._detector = Detector(camera, runway, tolerance)
        self.e = float(extra_margin_px) + (float(tolerance.extra_margin_px) if tolerance is not None else 0.0)
        #: the roll bound the intervals hold under [rad] (module docstring)
        self.max_roll = math.radians(max_roll_deg)
        #: far-end / near-edge tilt bound |dv/du| for the rows skipped at either end
        self.far_slope = math.tan(self.max_roll)

    def bound(self, image, roll=None, far_profile: bool = False, pitch=None) -> HeightInterval | None:
        """The bounds from ``image``, or None where too few clean side-edge rows are seen.

        Parameters
        ----------
        image : ndarray
            the camera image.
        roll : (float, float) or None
            a bound ``(lo, hi)`` [rad] on the roll measured elsewhere (e.g.
            :class:`harness.vision.flare_roll.FlareRollBound`), used instead of the hypothesis
            ``|roll| <= max_roll_deg`` (module docstring, *Measured roll*). None (default): the
            hypothesis, with outputs unchanged.
        far_profile : bool
            with ``roll``: the far rows skipped also from the column tops
            (:meth:`side_lines`' option); ignored without ``roll``.
        pitch : (float, float) or None
            with ``roll``, both from the horizon (:class:`harness.vision.horizon.HorizonBound`):
            a pitch bound ``(lo, hi)`` [rad]; side lines whose vanishing point is off that
            horizon give no bound (:func:`~harness.vision.horizon.vanishing_point_meets_horizon`),
            and the pitch bound is the intersection of both. Ignored without ``roll``.
        """
        if roll is not None:
            return self._bound_with_roll(image, roll, far_profile, pitch)
        s = self.side_lines(image)
        if s is None:
            return None
        xv, yv = s.xv, s.yv
        # the same with the roll anywhere in [-max_roll, max_roll]
        sr, cr = math.sin(self.max_roll), math.cos(self.max_roll)
        xv_abs, yv_abs = max(abs(xv[0]), abs(xv[1])), max(abs(yv[0]), abs(yv[1]))
        # theta = atan(sin(roll) x_v + cos(roll) y_v), interval arithmetic
        g_lo = -sr * xv_abs + min(cr * yv[0], yv[0])
        g_hi = sr * xv_abs + max(cr * yv[1], yv[1])
        th_lo, th_hi = math.atan(g_lo), math.atan(g_hi)
        # |tan psi| = |x'_v| cos(theta) <= |cos(roll) x_v - sin(roll) y_v|
        return self._interval(s, th_lo, th_hi, xv_abs + sr * yv_abs,
                              (-math.tan(self.max_roll), math.tan(self.max_roll)))

    def _interval(self, s: SideLines, th_lo, th_hi, tpsi, tan_roll) -> HeightInterval | None:
        """The height and pitch interval from the side lines ``s``, the pitch bounds, the bound
        ``tpsi`` on ``|tan psi|`` and the roll's tangent range ``tan_roll`` (module docstring),
        with the zero-roll point estimates."""
        level = self._level(s.t, s.w_lo, s.w_hi, s.qw, s.v0, s.xv, s.yv)
        h0 = self._rows_and_slope(s.t, s.w_lo, s.w_hi, s.qw, s.v0, th_lo, th_hi, tpsi)
        if not (h0[0] <= h0[1]) or not math.isfinite(h0[0]):
            return None
        k_px = self.fy / self.fx
        ql, qr = s.ql, s.qr
        f_lo, f_hi = roll_factor_range((ql[0] * k_px, ql[1] * k_px), (qr[0] * k_px, qr[1] * k_px), *tan_roll)
        lo = h0[0] * f_lo if f_lo > 0.0 else 0.0
        hi = h0[1] * f_hi
        lo, hi = lo * (1 - 1e-9), hi * (1 + 1e-9)
        th_lo, th_hi = th_lo - 1e-12, th_hi + 1e-12
        h_level, th_level = level if level is not None else (None, None)
        return HeightInterval(lo, hi, th_lo, th_hi, s.rows, h_level, th_level)

    def side_lines(self, image, far_slope: float | None = None, far_profile: bool = False,
                   far_span: bool = False) -> SideLines | None:
        """The side edges' line bounds read from ``image`` (module docstring), or None
        where too few clean side-edge rows are seen or the lines give no vanishing point.

        The rows, margins and checks :meth:`bound` uses; every box holds the true value
        under the bound's premises (side edges read row by row with OpenCV's fill rule,
        the far- and near-end rows skipped assuming those edges' image tilt ``|dv/du|`` is
        at most ``far_slope``, by default :attr:`far_slope`, ``tan(max_roll_deg)``).

        ``far_profile=True`` also bounds the far end's lower corner from the lit region's
        column tops (:func:`far_corner_row_bound`, same tilt premise) and starts at the
        higher of the two first rows allowed; False (default) reads exactly as before.

        ``far_span=True`` measures the far end's span for its rows' skip from the top row's
        lit run to the farthest lit column above (not only by the row's width): with the
        lit region leaning sideways (banked, beside the runway) a far end whose lower corner
        is out of the image spans more columns than any row is wide, and would otherwise be
        read as a side edge. False (default) reads exactly as before.
        """
        H, W, e = self.H, self.W, self.e
        d = self._detector
        if image.shape != (H, W):
            return None
        if d.tolerance is not None:
            image = d._clean(image)
            if image is None:
                return None
        mask = image != self.background
        row_any = mask.any(axis=1)
        if not row_any.any():
            return None
        lit = np.flatnonzero(row_any)
        v_top, v_bot = int(lit[0]), int(lit[-1])
        # a foreign grey level is never the background, so it lies in the lit band
        if d.tolerance is None and d._foreign_levels(image[v_top:v_bot + 1]):
            return None
        L = np.argmax(mask, axis=1)
        R = W - 1 - np.argmax(mask[:, ::-1], axis=1)
        counts = mask.sum(axis=1)
        width_obs = np.where(row_any, R - L + 1, 0)
        if far_span:
            width_obs = width_obs.copy()
            width_obs[v_top:] = np.maximum(width_obs[v_top:], far_end_span(mask, L, R, row_any, v_top))
        # the far end (world-horizontal, tilted by roll) occupies the top rows: the
        # smallest f with f >= s (w(v_top + f) + 2) + 3, s = tan(max_roll)
        s_far = self.far_slope if far_slope is None else float(far_slope)
        far = 3
        while v_top + far <= v_bot and far < s_far * (width_obs[v_top + far] + 2) + e + 3:
            far += 1
        top = max(v_top + far, 2)
        if far_profile:
            corner = far_corner_row_bound(mask, v_top, s_far, e)
            if corner is not None:
                # rows below both far corners cross the side edges only (convex polygon)
                top = min(top, max(int(math.floor(corner)) + 1 + int(math.ceil(e)) + FAR_CORNER_ROWS_BELOW, 2))
        if v_bot < H - 1:
            # the runway beginning is in the image: skip the rows it may cross
            # (with far_span, the beginning may span the whole lit extent, as the far end)
            span = int(R[row_any].max() - L[row_any].min() + 1) if far_span else width_obs.max()
            bot = v_bot - int(math.ceil(s_far * (span + 2) + e)) - 4
        else:
            bot = H - 3
        if bot - top + 1 < MIN_ROWS:
            return None
        rows = np.arange(top, bot + 1)
        Lr, Rr = L[rows].astype(float), R[rows].astype(float)
        ok = row_any[rows] & (Lr > 0) & (Rr < W - 1) & (counts[rows] == (Rr - Lr + 1))
        rows, Lr, Rr = rows[ok], Lr[ok], Rr[ok]
        if len(rows) < MIN_ROWS:
            return None
        # keep the longest run of consecutive rows (one side-edge segment each side)
        breaks = np.flatnonzero(np.diff(rows) != 1)
        starts = np.concatenate([[0], breaks + 1])
        ends = np.concatenate([breaks + 1, [len(rows)]])
        i = int(np.argmax(ends - starts))
        sl = slice(starts[i], ends[i])
        rows, Lr, Rr = rows[sl], Lr[sl], Rr[sl]
        if len(rows) < MIN_ROWS:
            return None
        t = rows.astype(float)
        kl, kr, ok = side_slopes_and_border(t, Lr, Rr, e, W)
        rows, Lr, Rr, t = rows[ok], Lr[ok], Rr[ok], t[ok]
        if len(rows) < MIN_ROWS:
            return None
        # an occluder's boundary, not a side edge: the detector's two checks
        if Lr.min() == Lr.max() or Rr.min() == Rr.max():
            return None
        if d._occluder_kink(mask, L, R, row_any, v_top, v_bot, int(rows[0]), int(rows[-1])):
            return None
        xl_lo, xl_hi, xr_lo, xr_hi, w_lo, w_hi, ql, qr, qw = side_line_bounds(t, Lr, Rr, kl, kr, e)
        if ql[0] > ql[1] or qr[0] > qr[1] or qw[0] > qw[1] or qw[1] <= 0.0:
            return None
        v0 = vanishing_row_bounds(t, w_lo, w_hi)
        if not (v0[0] <= v0[1]) or not np.isfinite(v0[0]):
            return None
        # vanishing column: both side lines at rows v0
        x_lo, x_hi = np.stack((xl_lo, xr_lo)), np.stack((xl_hi, xr_hi))
        a, c = _line_values(t, x_lo, x_hi, np.array((ql[0], qr[0])), np.array((ql[1], qr[1])),
                            np.array((v0[0], v0[0])), np.array((v0[1], v0[1])))
        u_lo, u_hi = max(a[0], a[1]), min(c[0], c[1])
        if u_lo > u_hi:
            return None
        xv = ((u_lo - self.cx) / self.fx, (u_hi - self.cx) / self.fx)
        yv = ((v0[0] - self.cy) / self.fy, (v0[1] - self.cy) / self.fy)
        return SideLines(len(rows), t, xl_lo, xl_hi, xr_lo, xr_hi, w_lo, w_hi, tuple(ql), tuple(qr), tuple(qw),
                         tuple(v0), (u_lo, u_hi), xv, yv)

    def _bound_with_roll(self, image, roll, far_profile: bool = False, pitch=None) -> HeightInterval | None:
        """:meth:`bound` with the roll in the measured interval ``roll`` [rad] (module
        docstring, *Measured roll*)."""
        r_lo, r_hi = float(roll[0]), float(roll[1])
        if not (-MAX_MEASURED_ROLL_RAD <= r_lo <= r_hi <= MAX_MEASURED_ROLL_RAD):
            return None
        r_abs = max(abs(r_lo), abs(r_hi))
        s = self.side_lines(image, far_slope=math.tan(r_abs + END_TILT_EXTRA_RAD), far_profile=far_profile,
                            far_span=True)
        if s is None:
            return None
        if pitch is not None and not vanishing_point_meets_horizon(s.xv, s.yv, (r_lo, r_hi), pitch):
            return None
        xv, yv = s.xv, s.yv
        # sin is increasing on [-pi/2, pi/2]; cos peaks at 0
        sin_r = (math.sin(r_lo), math.sin(r_hi))
        cos_r = (min(math.cos(r_lo), math.cos(r_hi)), 1.0 if r_lo <= 0.0 <= r_hi else max(math.cos(r_lo), math.cos(r_hi)))
        sr_abs = max(abs(sin_r[0]), abs(sin_r[1]))
        xv_abs, yv_abs = max(abs(xv[0]), abs(xv[1])), max(abs(yv[0]), abs(yv[1]))
        # theta = atan(sin(roll) x_v + cos(roll) y_v), interval arithmetic
        a, b = _mul(sin_r, xv), _mul(cos_r, yv)
        th_lo, th_hi = math.atan(a[0] + b[0]), math.atan(a[1] + b[1])
        if pitch is not None:
            th_lo, th_hi = max(th_lo, float(pitch[0])), min(th_hi, float(pitch[1]))
        # |tan psi| = |x'_v| cos(theta) <= |cos(roll) x_v - sin(roll) y_v| <= |x_v| + |sin(roll)| |y_v|
        return self._interval(s, th_lo, th_hi, xv_abs + sr_abs * yv_abs, (math.tan(r_lo), math.tan(r_hi)))

    def _rows_and_slope(self, t, w_lo, w_hi, qw, v0, th_lo, th_hi, tpsi):
        """Bound on ``W cos(theta) / (dp cos(psi))`` from every row and the width line's slope.

        ``dp`` is the side lines' slope difference (normalized image), ``theta`` in
        ``[th_lo, th_hi]``, ``|tan psi| <= tpsi``; at zero roll this is the height.
        """
        cth_lo = min(math.cos(th_lo), math.cos(th_hi))
        cth_hi = 1.0 if th_lo <= 0.0 <= th_hi else max(math.cos(th_lo), math.cos(th_hi))
        cpsi_lo = 1.0 / math.sqrt(1.0 + tpsi * tpsi)
        k = self.fx * self.width_m / self.fy
        good = w_lo > 0
        h_lo = k * cth_lo * (t - v0[1]) / w_hi
        h_hi = np.where(good, k * cth_hi * (t - v0[0]) / (np.where(good, w_lo, 1.0) * cpsi_lo), np.inf)
        lo = float(h_lo.max())
        hi = float(h_hi.min())
        # the width line's slope
        lo = max(lo, k * cth_lo / qw[1])
        if qw[0] > 0:
            hi = min(hi, k * cth_hi / (qw[0] * cpsi_lo))
        return lo, hi

    def _level(self, t, w_lo, w_hi, qw, v0, xv, yv):
        """The centres of the height and pitch bounds if the roll were zero, or None
        (the flare's point estimates: the wing leveler holds the roll near zero)."""
        th_lo, th_hi = math.atan(yv[0]), math.atan(yv[1])
        lo, hi = self._rows_and_slope(t, w_lo, w_hi, qw, v0, th_lo, th_hi, max(abs(xv[0]), abs(xv[1])))
        lo, hi = lo * (1 - 1e-9), hi * (1 + 1e-9)
        if not (lo <= hi) or not math.isfinite(lo):
            return None
        return 0.5 * (lo + hi), 0.5 * (th_lo + th_hi)


def far_corner_row_bound(mask, v_top: int, s: float, e: float = 0.0) -> float | None:
    r"""Upper bound on the row of the far end's lower corner from the lit region's column
    tops, or None where the image does not show one.

    Parameters
    ----------
    mask : ndarray of bool
        lit pixels (not background).
    v_top : int
        the first lit row.
    s : float
        the far end's image tilt bound ``|dv/du| <= s`` [px/px] (premise).
    e : float
        extra pixel margin.

    Notes
    -----
    The lit region is the runway's image, a convex polygon; its upper boundary ``T(u)``
    (the first row inside, per column) is a convex function of the column made of the
    side edges and the far edge ``AB`` (``A`` the higher far corner, the minimum of ``T``;
    ``B`` the lower one). Let ``u_t`` be a lit column of row ``v_top`` and ``B`` right of it.
    On ``[u_t, u_B]``, ``T`` is on ``AB`` (slope ``sigma``, ``|sigma| <= s``) or, left of
    ``u_A``, on a side edge descending to ``A``, so ``T(u) <= T(u_t) + s (u - u_t)`` there
    (``T(u_A) <= T(u_t)``). Pixels (OpenCV's fill rule as :mod:`harness.vision.detector`
    reads it, margin ``m = FAR_CORNER_MARGIN_PX + s / 2 + e``): a lit pixel has the region
    within ``m`` rows in its column, so ``T(u_t) <= v_top + m``; a lit column's first lit
    pixel lies within ``1 + m`` below ``T`` (a column thinner than a pixel is lit, if at
    all, within ``1 + m``). Hence a lit column ``u* > u_t`` whose first lit row exceeds
    ``v_top + 2 m + 1 + s (u* - u_t)`` is not in ``[u_t, u_B]``: ``u_B < u*`` and
    ``v_B = T(u_B) < v_top + m + s (u* - u_t)``. The same to the left of the leftmost lit
    column of row ``v_top``; if ``B`` lies between the two ``u_t``, convexity gives ``v_B
    <= v_top + m``. The bound is the larger of the two sides' and needs an exit column on
    both (else None: the image does not show where the far end stops, e.g. side edges
    flatter than ``s``); row 0 lit (the far end maybe cut by the border) gives None too.
    The premises beyond the pixel margin are the tilt bound and the far end in view
    between the two exits (:meth:`SideLineLateralBound.side_edges_unproven
    <harness.vision.lateral_flare.SideLineLateralBound.side_edges_unproven>` checks that
    no lit pixel touches the left or right border in these rows).
    """
    if v_top < 1:
        return None
    H, W = mask.shape
    has = mask.any(axis=0)
    tops = np.where(has, np.argmax(mask, axis=0), H).astype(float)
    row = np.flatnonzero(mask[v_top])
    m = FAR_CORNER_MARGIN_PX + 0.5 * s + e
    spans = []
    for u_t, cols in ((int(row[-1]), np.arange(int(row[-1]) + 1, W)), (int(row[0]), np.arange(int(row[0]) - 1, -1, -1))):
        lit = has[cols]
        exit_ = lit & (tops[cols] > v_top + 2.0 * m + 1.0 + s * np.abs(cols - u_t))
        if not exit_.any():
            return None
        spans.append(abs(int(cols[int(np.argmax(exit_))]) - u_t))
    return v_top + m + s * max(spans)


def roll_factor_range(p_l, p_r, t_lo: float, t_hi: float) -> tuple[float, float]:
    """Range of ``(1 + a t)(1 + b t) / (1 + t^2)`` over ``a`` in ``p_r``, ``b`` in ``p_l``,
    ``t`` in ``[t_lo, t_hi]``.

    The height is this factor (``t = tan(roll)``, ``a``, ``b`` the right and left side
    lines' slopes ``dx/dy`` in the normalized image) times its zero-roll formula. Bilinear
    in ``(a, b)`` for fixed ``t``, so the extremes are at the box's corners; for fixed
    corners at ``t``'s ends or where the derivative's numerator
    ``(a + b) + 2 (a b - 1) t - (a + b) t^2`` vanishes.
    """
    lo, hi = math.inf, -math.inf
    for a in p_r:
        for b in p_l:
            s, m = a + b, a * b - 1.0
            ts = [t_lo, t_hi]
            if s != 0.0:
                d = math.hypot(m, s)
                ts += [(m + d) / s, (m - d) / s]
            elif m != 0.0:
                ts.append(0.0)
            for x in ts:
                if t_lo <= x <= t_hi:
                    f = (1.0 + a * x) * (1.0 + b * x) / (1.0 + x * x)
                    lo, hi = min(lo, f), max(hi, f)
    return lo, hi
