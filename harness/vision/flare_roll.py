r"""The roll from the marker bar's transverse edges (flare and roll-out).

In the flare and on the roll-out the runway's beginning has left the image, so the
detector's roll (from the beginning's tilt, :func:`harness.vision.detector._roll_interval`)
is gone, and the side edges alone cannot tell the roll (:mod:`harness.vision.lateral_flare`).
The marker bar (``runway.marker_distance_m`` to ``+ marker_depth_m``, 200-204 m past the
beginning) stays ahead of the aircraft through a normal touchdown; its two edges are ground
lines perpendicular to the runway axis. :class:`FlareRollBound` bounds the roll from either
edge and the side lines' vanishing point; :class:`FlareBounds` hands that bound to
:class:`~harness.vision.height.HeightBound` and
:class:`~harness.vision.lateral_flare.SideLineLateralBound` in place of their roll
hypotheses.

Conventions: normalized image ``x = (u - c_x) / f_x`` (right), ``y = (v - c_y) / f_y``
(down); a point ``(x, y)`` is the camera-frame direction ``(x, y, 1)``.

The roll, exactly
-----------------
Let ``d_1 = (x_V, y_V, 1)`` be the runway direction (the side lines' vanishing point ``V``)
and ``l = (s, -1, y_m - s x_V)`` the image line of a transverse edge, ``y = y_m + s (x -
x_V)`` (``s`` its normalized slope ``dy/dx``, ``y_m`` its ``y`` at ``V``'s column). The
transverse direction ``d_2`` lies in the plane through the camera centre and the edge
(``d_2 . l = 0``) and is perpendicular to the runway on the ground (``d_2 . d_1 = 0``;
rotations keep dot products, so this holds in the camera frame whatever the attitude):
``d_2 ~ l x d_1``. The ground's normal is ``n ~ d_1 x d_2 = l |d_1|^2 - d_1 (d_1 . l)``, and
the camera's up direction in its own frame is ``(-cos(theta) sin(r), -cos(theta) cos(r),
sin(theta))`` (:mod:`harness.vision.camera`: roll ``r`` positive right wing down, pitch
``theta``), so ``tan r = n_x / n_y`` for ``|r| < 90 deg``. With ``d_1 . l = y_m - y_V``::

    tan r = (x_V (y_m - y_V) - s (1 + x_V^2 + y_V^2)) / (1 + x_V^2 + y_V y_m)

for any pitch, yaw, offset and height (no small-angle step; checked to 1e-12 against exact
projections by ``tests/unit/vision/test_flare_roll.py``). The denominator is ``-n_y``
(``n_y = -(1 + x_V^2 + y_V^2) - y_V (y_m - y_V)``); ``n_y = 0`` would be a roll of 90 deg.
Its box is required positive (it is whenever ``|y_V y_m| < 1``); a box that is not gives no
bound.

Interval evaluation. ``V``'s box is the side lines' (:meth:`HeightBound.side_lines
<harness.vision.height.HeightBound.side_lines>`); the edge's columns give row intervals
that hold the true edge (below), so its slope box is the exact pairwise one
(:func:`harness.vision.detector._slope_bounds_sorted`) and ``y_m`` over a piece of ``V``'s column
box is the line's enclosure there (:func:`harness.vision.detector.line_value`). Numerator
and denominator are evaluated by interval arithmetic (sums, products, squares; every
operation's range contains every value of its operands' boxes), the quotient with the
denominator's box positive, and ``atan`` is increasing: the roll lies in the result.
``V``'s column box is cut into :data:`X_PIECES` pieces, each with its own ``y_m`` box, and
``V``'s row and the slope into :data:`Y_PIECES` and :data:`S_PIECES` (the union over the
pieces is kept: every true value lies in one piece; smaller pieces lose less of the
dependency between the terms). Both marker edges, where read, give a bound each: the roll
lies in their intersection (an empty one gives None).

The edge's rows (pixel quantization)
------------------------------------
In a column whose marker pixels are bounded by the bar's transverse edge (below), the top
(far edge) or bottom (near edge) marker pixel ``T`` of the column satisfies
``|v_true - T| <= MARGIN_PX + |sigma| / 2`` (``sigma = dv/du`` the edge's pixel slope,
``|sigma| <= MAX_EDGE_SLOPE``): OpenCV's fill rule as the detector reads it for the
runway's beginning (:mod:`harness.vision.detector`: a corner vertex's row rounded by 1/2
plus 1/256-px quantization, the Bresenham outline's half run ``|sigma| / 2``; the detector's
corner margin is 0.79 px + ``|sigma| / 2``), with 0.21 px more; the worst seen over 540,000
columns of rendered bars (both edges, ``|sigma|`` up to 0.5) was 0.76 px + ``|sigma| / 2``.
The marker is filled on its own and only recolours lit runway pixels, so inside the runway
its boundary is its own fill's. The slope box is bounded first with ``|sigma| <=
MAX_EDGE_SLOPE`` in the margin, then with the bound's own ``|sigma|``; an edge steeper than
``MAX_EDGE_SLOPE`` on the first box gives no bound from that edge.

Which pixels are the marker's edges (checked from the image)
------------------------------------------------------------
1. The side lines are the side edges: :meth:`SideLineLateralBound.side_edges_unproven
   <harness.vision.lateral_flare.SideLineLateralBound.side_edges_unproven>`' checks (the
   runway's bottom out of view, the far end wholly in view, the bottom row on the side
   lines), on side lines read with the far-end rows skipped for a far-end image tilt
   ``tau`` (:data:`FAR_TILTS_DEG`, tried in turn: a large ``tau`` skips every row near the
   ground, where the widths grow by more than ``1 / tan(tau)`` px a row).
2. Columns read: at least ``2 + k + e`` px inside both side lines' boxes over every row the
   bar occupies, two rows either side (``k`` the side lines' ``|du/dv|`` bound), and off
   the image border: the bar's polygon is ``runway`` cut by ``m_0 <= x <= m_1``, so within
   the side lines a column meets it between the two transverse edges' image lines only (the
   ground ``x`` is monotone along an image column's ground line).
3. In every such column the marker pixels are one run (else no bound). A column's top is
   read as the far edge only if the pixel above it is runway-level (the bar ends there with
   runway beyond; a top on the image's first row is not read), its bottom as the near edge
   only if the pixel below is runway-level; at least :data:`MIN_EDGE_COLS` columns per edge.
4. The rows are bounded by a straight line (a non-empty slope box) and the two edges'
   bounds agree (a non-empty intersection).
5. The measured roll plus the yaw's share (:data:`harness.vision.height.END_TILT_EXTRA_RAD`)
   lies within the ``tau`` the side lines were read with; the first ``tau`` for which it
   does is kept. This is a consistency check of 1's skipped far rows, not a proof: side
   lines read with too few far rows skipped could move ``V``. The roll's dominant term is the
   edge's own slope ``s``, read without the side lines (they only pick the columns); ``V``
   enters through ``x_V (y_m - y_V)`` and ``N``, so faking a roll 5 deg inside ``tau`` when
   the truth is beyond it would need ``V``'s column off by about ``0.09 / |y_m - y_V|``
   (tens of pixels), which the side lines' boxes, straight on every row read, do not allow
   in the study (zero violations).

Premises: flat rectangular runway with the bar perpendicular to its axis, pinhole camera,
``|roll| < 90 deg``, the far end's image tilt within ``|roll| + END_TILT_EXTRA_RAD`` (1, 5;
the same premise :meth:`HeightBound.bound <harness.vision.height.HeightBound.bound>` and
:meth:`SideLineLateralBound.bound <harness.vision.lateral_flare.SideLineLateralBound.bound>`
read their side lines under when handed the roll). Floating point: the result is padded
outward by :data:`_PAD_REL`, :data:`_PAD_ABS_RAD`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from harness.vision.detector import MIN_COLS, _slope_bounds_sorted, line_value
from harness.vision.height import END_TILT_EXTRA_RAD, HeightBound, HeightInterval, SideLines
from harness.vision.lateral_flare import FlareLateralInterval, SideLineLateralBound

#: per-column margin of a marker edge's row besides |sigma| / 2 and the extra margin [px]
MARGIN_PX = 1.0
#: steepest marker edge read, |dv/du| [px/px] (the margin was checked up to this slope)
MAX_EDGE_SLOPE = 0.5
#: fewest columns an edge is read from
MIN_EDGE_COLS = max(MIN_COLS, 6)
#: pieces of the vanishing point's column box, row box, and of the slope box
X_PIECES, Y_PIECES, S_PIECES = 8, 3, 3
#: far-end image tilts the side lines' skipped far rows are tried with, in turn [deg]
FAR_TILTS_DEG = (3.0, 8.0, 13.0, 18.0, 23.0, 28.0)
#: relative / absolute outward padding of the final bound (floating-point rounding)
_PAD_REL = 1e-9
_PAD_ABS_RAD = 1e-12


@dataclass(frozen=True)
class FlareRollInterval:
    """A bound on the camera's roll from the marker bar's edges in one image.

    Attributes
    ----------
    roll_lo_rad, roll_hi_rad : float
        the roll (pose ``roll_rad``, positive right wing down).
    far_edge_rad, near_edge_rad : (float, float) or None
        the bound from the bar's far (top) and near (bottom) edge, None where that edge
        was not read; the roll bound is their intersection.
    far_cols, near_cols : int
        columns each edge was read from.
    side_lines : SideLines
        the side lines the vanishing point came from.
    """

    roll_lo_rad: float
    roll_hi_rad: float
    far_edge_rad: tuple | None
    near_edge_rad: tuple | None
    far_cols: int
    near_cols: int
    side_lines: SideLines


def _iv_mul(a_lo, a_hi, b_lo, b_hi):
    """Interval product, element by element (numpy arrays)."""
    p = np.stack((a_lo * b_lo, a_lo * b_hi, a_hi * b_lo, a_hi * b_hi))
    return p.min(axis=0), p.max(axis=0)


def _iv_sq(lo, hi):
    """Interval square, element by element."""
    a, b = lo * lo, hi * hi
    sq_lo = np.where((lo <= 0.0) & (hi >= 0.0), 0.0, np.minimum(a, b))
    return sq_lo, np.maximum(a, b)


def _split(lo, hi, n):
    """``n`` pieces covering ``[lo, hi]``, consecutive pieces sharing their ends exactly."""
    e = [lo + (hi - lo) * i / n for i in range(n + 1)]
    e[0], e[-1] = lo, hi
    return np.array(e[:-1]), np.array(e[1:])


def tan_roll_range(xv, yv, ym, s):
    """Enclosure of ``tan r = (x (m - y) - s (1 + x^2 + y^2)) / (1 + x^2 + y m)`` over the
    boxes (element-wise arrays of ``(lo, hi)``): ``xv``, ``yv`` the vanishing point, ``ym``
    the transverse line's ``y`` at the vanishing column, ``s`` its slope ``dy/dx`` (module
    docstring). Returns ``(lo, hi)`` arrays, ``nan`` where the denominator's box is not
    positive."""
    x_lo, x_hi = xv
    y_lo, y_hi = yv
    m_lo, m_hi = ym
    s_lo, s_hi = s
    x2 = _iv_sq(x_lo, x_hi)
    y2 = _iv_sq(y_lo, y_hi)
    p = _iv_mul(x_lo, x_hi, m_lo - y_hi, m_hi - y_lo)
    n_lo, n_hi = 1.0 + x2[0] + y2[0], 1.0 + x2[1] + y2[1]
    q = _iv_mul(s_lo, s_hi, n_lo, n_hi)
    num_lo, num_hi = p[0] - q[1], p[1] - q[0]
    ym_ = _iv_mul(y_lo, y_hi, m_lo, m_hi)
    den_lo, den_hi = 1.0 + x2[0] + ym_[0], 1.0 + x2[1] + ym_[1]
    ok = den_lo > 0.0
    d_lo = np.where(ok, den_lo, 1.0)
    t = np.stack((num_lo / d_lo, num_lo / den_hi, num_hi / d_lo, num_hi / den_hi))
    return np.where(ok, t.min(axis=0), np.nan), np.where(ok, t.max(axis=0), np.nan)


class FlareRollBound:
    """The roll from the marker bar's edges and the side lines (module docstring).

    Parameters
    ----------
    camera, runway : CameraConfig, RunwayConfig
        the pinhole geometry and the runway (its grey levels).
    extra_margin_px : float
        widens every edge's pixel margin (as :class:`~harness.vision.height.HeightBound`).
    tolerance : ImageTolerance or None
        the detector's image policy, as :class:`~harness.vision.height.HeightBound`'s.
    far_tilts_deg : tuple of float
        the far end's image tilts the side lines' skipped far rows allow, tried in turn [deg] (premise).
    far_profile : bool
        skip the far rows also from the lit region's column tops
        (:func:`harness.vision.height.far_corner_row_bound`, the same tilt premise, checked
        from the image); False reads the side lines as before it.
    """

    def __init__(self, camera, runway, extra_margin_px: float = 0.0, tolerance=None,
                 far_tilts_deg: tuple = FAR_TILTS_DEG, far_profile: bool = True):
        #: the side-line reader and its side-edge checks (its roll hypothesis is not used)
        self.lateral = SideLineLateralBound(camera, runway, extra_margin_px=extra_margin_px, tolerance=tolerance)
        self.side: HeightBound = self.lateral.side
        self.far_tilts = tuple(math.radians(t) for t in far_tilts_deg)
        self.far_profile = bool(far_profile)
        self.fx, self.fy, self.cx, self.cy = camera.fx_px, camera.fy_px, camera.cx_px, camera.cy_px
        self.runway_level = int(runway.runway_level)
        self.marker_level = int(runway.marker_level)
        #: why the last call gave None (a short phrase), or None after a bound
        self.last_reason: str | None = None

    def bound(self, image) -> FlareRollInterval | None:
        """The roll bound from ``image``, or None (reason in :attr:`last_reason`).

        The side lines are read with the far rows skipped for each tilt of
        :attr:`far_tilts` in turn; the first whose measured roll plus the yaw's share lies
        within it is returned (module docstring, check 5).
        """
        hb = self.side
        d = hb._detector
        if image.shape != (hb.H, hb.W):
            self.last_reason = "image shape"
            return None
        clean = image
        if d.tolerance is not None:
            clean = d._clean(image)
            if clean is None:
                self.last_reason = "image not cleaned"
                return None
        reason = "no side lines"
        for tilt in self.far_tilts:
            s = hb.side_lines(image, far_slope=math.tan(tilt), far_profile=self.far_profile)
            if s is None:
                continue
            why = self.lateral.side_edges_unproven(image, s)
            if why is not None:
                reason = why
                if why == "runway bottom in view":
                    break  # does not depend on the rows read
                continue
            r = self._from_marker(clean, s)
            if isinstance(r, str):
                reason = r
                continue
            if max(abs(r.roll_lo_rad), abs(r.roll_hi_rad)) + END_TILT_EXTRA_RAD <= tilt:
                self.last_reason = None
                return r
            reason = "roll beyond the far rows' tilt"
        self.last_reason = reason
        return None

    def _columns(self, image, s):
        """The columns clear of both side lines over the bar's rows (check 2), the marker
        mask, or a reason string."""
        H, W = image.shape
        e = self.side.e
        mk = image == self.marker_level
        mrows = np.flatnonzero(mk.any(axis=1))
        if len(mrows) == 0:
            return "marker not in view"
        va, vb = float(mrows[0]) - 2.0, float(mrows[-1]) + 2.0
        kl = max(abs(s.ql[0]), abs(s.ql[1]))
        kr = max(abs(s.qr[0]), abs(s.qr[1]))
        _, left_hi = line_value(s.t, s.xl_lo, s.xl_hi, s.ql[0], s.ql[1], va, vb)
        right_lo, _ = line_value(s.t, s.xr_lo, s.xr_hi, s.qr[0], s.qr[1], va, vb)
        c0 = max(int(math.ceil(left_hi + 2.0 + kl + e)), 1)
        c1 = min(int(math.floor(right_lo - 2.0 - kr - e)), W - 2)
        if c1 - c0 + 1 < MIN_EDGE_COLS:
            return "too few marker columns between the side lines"
        return np.arange(c0, c1 + 1), mk

    def _from_marker(self, image, s):
        H, W = image.shape
        got = self._columns(image, s)
        if isinstance(got, str):
            return got
        cols, mk = got
        sub = mk[:, cols]
        has = sub.any(axis=0)
        top = np.argmax(sub, axis=0)
        bot = H - 1 - np.argmax(sub[::-1], axis=0)
        counts = sub.sum(axis=0)
        # check 3: one run of marker pixels per column
        if (has & (counts != bot - top + 1)).any():
            return "marker not one run per column"
        rw = self.runway_level
        top_ok = has & (top >= 1)
        top_ok[top_ok] = image[top[top_ok] - 1, cols[top_ok]] == rw
        bot_ok = has & (bot <= H - 2)
        bot_ok[bot_ok] = image[bot[bot_ok] + 1, cols[bot_ok]] == rw
        far = self._edge_roll(cols[top_ok].astype(float), top[top_ok].astype(float), s)
        near = self._edge_roll(cols[bot_ok].astype(float), bot[bot_ok].astype(float), s)
        if far is None and near is None:
            return "no marker edge read"
        lo, hi = -math.inf, math.inf
        for b in (far, near):
            if b is not None:
                lo, hi = max(lo, b[0]), min(hi, b[1])
        if lo > hi:
            return "marker edges disagree"
        return FlareRollInterval(lo, hi, far, near, int(top_ok.sum()), int(bot_ok.sum()), s)

    def _edge_roll(self, tc, rows, s):
        """The roll bound from one edge's columns ``tc`` and rows (module docstring), or None."""
        if len(tc) < MIN_EDGE_COLS:
            return None
        e = self.side.e
        m_pre = MARGIN_PX + 0.5 * MAX_EDGE_SLOPE + e
        q = _slope_bounds_sorted(tc, (rows - m_pre)[None], (rows + m_pre)[None])
        sig = (q[0][0], q[1][0])
        if not sig[0] <= sig[1] or max(abs(sig[0]), abs(sig[1])) > MAX_EDGE_SLOPE:
            return None
        m = MARGIN_PX + 0.5 * max(abs(sig[0]), abs(sig[1])) + e
        y_lo, y_hi = rows - m, rows + m
        q = _slope_bounds_sorted(tc, y_lo[None], y_hi[None])
        sig = (max(sig[0], q[0][0]), min(sig[1], q[1][0]))
        if not sig[0] <= sig[1]:
            return None
        # pieces of the vanishing column, each with the edge's row box there
        u_a, u_b = _split(float(s.u0[0]), float(s.u0[1]), X_PIECES)
        v_lo, v_hi = np.empty(X_PIECES), np.empty(X_PIECES)
        for i in range(X_PIECES):
            v_lo[i], v_hi[i] = line_value(tc, y_lo, y_hi, sig[0], sig[1], float(u_a[i]), float(u_b[i]))
        if (v_lo > v_hi).any():
            return None
        fx, fy, cx, cy = self.fx, self.fy, self.cx, self.cy
        x_box = ((u_a - cx) / fx, (u_b - cx) / fx)
        m_box = ((v_lo - cy) / fy, (v_hi - cy) / fy)
        y_a, y_b = _split(float(s.yv[0]), float(s.yv[1]), Y_PIECES)
        k = fx / fy
        s_a, s_b = _split(sig[0] * k, sig[1] * k, S_PIECES)
        # every combination of the pieces
        ix, iy, isl = np.meshgrid(np.arange(X_PIECES), np.arange(Y_PIECES), np.arange(S_PIECES), indexing="ij")
        ix, iy, isl = ix.ravel(), iy.ravel(), isl.ravel()
        t_lo, t_hi = tan_roll_range((x_box[0][ix], x_box[1][ix]), (y_a[iy], y_b[iy]), (m_box[0][ix], m_box[1][ix]),
                                    (s_a[isl], s_b[isl]))
        if np.isnan(t_lo).any():
            return None
        lo, hi = math.atan(float(t_lo.min())), math.atan(float(t_hi.max()))
        return lo - _PAD_ABS_RAD - _PAD_REL * abs(lo), hi + _PAD_ABS_RAD + _PAD_REL * abs(hi)


@dataclass(frozen=True)
class FlareBoundsResult:
    """One frame's flare bounds with the measured roll (:class:`FlareBounds`).

    Attributes
    ----------
    roll : FlareRollInterval or None
        the roll bound; None where the marker's edges give none (then so are the others).
    height : HeightInterval or None
        height and pitch with the roll in ``roll`` (no roll hypothesis).
    lateral : FlareLateralInterval or None
        heading and offset with the roll in ``roll`` (no roll hypothesis).
    """

    roll: FlareRollInterval | None
    height: HeightInterval | None
    lateral: FlareLateralInterval | None


class FlareBounds:
    """The flare's height/pitch and heading/offset bounds with the roll measured from the
    marker's edges instead of hypothesised (module docstring).

    Parameters
    ----------
    camera, runway, extra_margin_px, tolerance, far_profile
        as :class:`FlareRollBound`'s (``far_profile`` also for the height and lateral bounds' side lines).
    """

    def __init__(self, camera, runway, extra_margin_px: float = 0.0, tolerance=None, far_profile: bool = True):
        self.far_profile = bool(far_profile)
        self.roll = FlareRollBound(camera, runway, extra_margin_px=extra_margin_px, tolerance=tolerance,
                                   far_profile=far_profile)
        self.height = HeightBound(camera, runway, extra_margin_px=extra_margin_px, tolerance=tolerance)
        self.lateral = SideLineLateralBound(camera, runway, extra_margin_px=extra_margin_px, tolerance=tolerance)

    def bound(self, image) -> FlareBoundsResult:
        """The three bounds from ``image`` (all None where the roll is not bounded)."""
        r = self.roll.bound(image)
        if r is None:
            return FlareBoundsResult(None, None, None)
        roll = (r.roll_lo_rad, r.roll_hi_rad)
        fp = self.far_profile
        return FlareBoundsResult(r, self.height.bound(image, roll=roll, far_profile=fp),
                                 self.lateral.bound(image, roll=roll, far_profile=fp))
