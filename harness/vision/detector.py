"""Runway detector: from a rendered image to sound pixel-level intervals (§V).

The detector reads only the image (and the grey levels); it never sees the
geometry. It returns a :class:`Detection` whose intervals provably contain the
true image quantities under OpenCV's real ``fillPoly`` rule, or a
:class:`NotSeen` naming why it cannot.

OpenCV's rule (``modules/imgproc/src/drawing.cpp``, ``CollectPolyEdges`` and
``FillEdgeCollection``; re-checked by ``tests/unit/vision/test_detector.py``):

* a vertex's ``y`` is rounded to a row (``(y + 1/2) >> shift``), its ``x`` keeps
  ``shift`` fractional bits; the edges are the lines between these moved
  vertices, so an edge's ``x`` at a row moves by up to ``k / 2`` px, where ``k``
  is the edge's ``|dx/dy|``;
* row ``y`` is filled from ``ceil(x_left)`` to ``floor(x_right)``;
* an 8-connected Bresenham outline through the vertices rounded to whole pixels
  is painted on top; in a row it reaches up to about ``k / 2 + 1`` px beyond
  the (moved) edge.

Margins used (true edge position ``x`` at a row's centre, first/last lit
column ``L`` / ``R``, ``k`` an upper bound on the side's ``|dx/dy|``)::

    x_left  in [L - 1.1 - 0.55 k,  L + 1.3 + 1.15 k]
    x_right in [R - 1.3 - 1.15 k,  R + 1.1 + 0.55 k]

(fill: ``ceil`` of an edge moved by ``k/2`` gives the inner bound; outline:
vertex rounding ``1/2 + k/2`` plus half a Bresenham run ``k/2 + 1/2`` gives the
outer bound; 0.05-0.15 px slack covers the fixed-point edge stepping and the
slope increase of rounded endpoints). For the near edge (the runway
beginning, ``|dv/du| <= 0.25``) the lowest lit row ``B`` of a column satisfies
``v_true in [B - 1.3, B + 1.8]``.

Lines are bounded from many rows/columns at once with exact pairwise
feasibility (Helly in one dimension): a line through every interval
``[lo_i, hi_i]`` at ``t_i`` has slope ``q`` iff
``(lo_i - hi_j) / (t_i - t_j) <= q <= (hi_i - lo_j) / (t_i - t_j)`` for all
``t_i > t_j``.

Roll is measured from the image: the runway beginning is a world-horizontal
line whose image tilt equals ``-roll`` up to a yaw term ``beta'`` that is
bounded from the image as well (see :func:`_roll_interval`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from types import SimpleNamespace

import cv2
import numpy as np

from harness.config import RunwayConfig
from harness.settings import Settings
from harness.vision.camera import CameraConfig
from harness.interfaces import Detection, NotSeen, Why  # noqa: F401  (the contract's types)

#: near-edge slope |dv/du| beyond which the row selection is not valid (~14 deg roll)
MAX_NEAR_SLOPE = 0.25
#: fewest usable rows / columns for a line fit
MIN_ROWS = 4
MIN_COLS = 4
#: at most this many rows/columns enter the O(n^2) pairwise bounds
MAX_SAMPLES = 48
#: per-row rounding bound of a side edge / the near edge: 1/2 px plus the
#: 1/256-px vertex quantization and floating-point slack
_E = 0.51
#: near edge, columns of the first and last run of equal bottom rows (the
#: pieces next to a corner, whose row OpenCV rounds): |v - B| <= _NE_CORNER + |s|/2
_NE_CORNER = 0.77
#: slack added to every near-edge margin
_NE_EPS = 0.02


def side_extra(k):
    """Extra outward margins ``(m_left, m_right)`` [px] of a side edge whose
    ``|dx/dy|`` is at most ``k``: a Bresenham run of ``n <= floor(k + 1)``
    pixels between two rows puts ``ceil(n/2) - 1`` (left edge) or
    ``floor(n/2)`` (right edge, OpenCV draws left to right) of them into the
    row above/below the rounded vertex."""
    n = np.floor(np.asarray(k, dtype=float) + 1.0 + 1e-6)
    return np.maximum(0.0, np.ceil(n / 2.0) - 1.0), np.floor(n / 2.0)


def far_end_span(mask, L, R, row_any, v_top: int) -> np.ndarray:
    """For each row from ``v_top`` down, the most columns [px] the far end can span above it.

    The far end runs from its higher corner, which lies in the top row's lit run, along lit
    pixels, so down to row ``v`` it spans at most the farthest lit column of rows ``v_top..v``
    from that run (``L``, ``R`` the rows' first and last lit columns, ``row_any`` whether a row
    is lit). Where the lit region widens downward this is at most the row's width; where it
    leans sideways (beside the runway, banked) it is more, and a far-end skip sized by the
    width alone would stop inside the far end.
    """
    run = np.flatnonzero(mask[v_top])
    lit = row_any[v_top:]
    big = mask.shape[0] + mask.shape[1]
    right = np.maximum.accumulate(np.where(lit, R[v_top:], -big))
    left = np.minimum.accumulate(np.where(lit, L[v_top:], big))
    return np.maximum(right - run[0], run[-1] - left) + 1


def side_margins(k):
    """Margins ``(lo_l, hi_l, lo_r, hi_r)``: ``x_left in [L - lo_l, L + hi_l]``,
    ``x_right in [R - lo_r, R + hi_r]`` for a row's first / last lit column."""
    ml, mr = side_extra(k)
    return _E, _E + ml, _E + mr, _E


#: vertex-row rounding bound (1/2 plus fixed-point slack)
_ROUND = 0.51








# ---------------------------------------------------------------------------
# line bounds from intervals


def _subsample(n: int, m: int = MAX_SAMPLES) -> np.ndarray:
    if n <= m:
        return np.arange(n)
    return (np.arange(m) * (n - 1)) // (m - 1)


#: per sample count n: (subsample indices, pair indices i > j of the subsample);
#: the detector calls the pairwise bounds ~7 times a frame, always with few
#: distinct n, so the index arrays are built once
_PAIR_CACHE: dict = {}


def _pairs(n: int):
    c = _PAIR_CACHE.get(n)
    if c is None:
        idx = _subsample(n)
        i, j = np.tril_indices(len(idx), -1)  # row-major, like np.nonzero(dt > 0)
        c = _PAIR_CACHE[n] = (idx, i, j)
    return c


def _slope_bounds_sorted(t, lo, hi):
    """:func:`slope_bounds` for strictly increasing ``t`` (the detector's rows
    and columns), for ``k`` interval sets at once: ``lo``, ``hi`` of shape
    ``(k, n)``. Returns lists ``(q_lo[k], q_hi[k])``; same values as
    ``slope_bounds`` row by row (every pair i > j has ``t_i > t_j``, so the
    pairs are the cached lower triangle instead of ``np.nonzero(dt > 0)``)."""
    idx, i, j = _pairs(t.shape[0])
    if len(i) == 0:
        k = lo.shape[0]
        return [-np.inf] * k, [np.inf] * k
    if len(idx) != t.shape[0]:
        t, lo, hi = t[idx], lo.take(idx, axis=1), hi.take(idx, axis=1)
    d = t[i] - t[j]
    # take: ~3x faster than fancy indexing lo[:, i] on 2-D arrays; the
    # ndarray method skips np.take's Python wrapper (~0.7 us a call)
    qlo = (lo.take(i, axis=1) - hi.take(j, axis=1)) / d
    qhi = (hi.take(i, axis=1) - lo.take(j, axis=1)) / d
    return qlo.max(axis=1).tolist(), qhi.min(axis=1).tolist()


def slope_bounds(t, lo, hi):
    """Exact slope range of lines meeting every interval ``[lo_i, hi_i]`` at ``t_i``.

    Returns ``(q_lo, q_hi)``; ``q_lo > q_hi`` means no line fits.
    """
    idx = _subsample(len(t))
    t, lo, hi = t[idx], lo[idx], hi[idx]
    # t is sorted increasing: pairs i > j have t_i > t_j (ties are skipped)
    dt = t[:, None] - t[None, :]
    iu = np.nonzero(dt > 0)
    d = dt[iu]
    qlo = (lo[iu[0]] - hi[iu[1]]) / d
    qhi = (hi[iu[0]] - lo[iu[1]]) / d
    if len(d) == 0:
        return -np.inf, np.inf
    return float(qlo.max()), float(qhi.min())


def line_value(t, lo, hi, q_lo, q_hi, s_lo, s_hi, anchors=None):
    """Enclosure of a bounded line's value over ``s in [s_lo, s_hi]``.

    For each anchor ``i``: ``x(s) = x(t_i) + q (s - t_i)`` with
    ``x(t_i) in [lo_i, hi_i]`` and ``q in [q_lo, q_hi]``; the intersection over
    anchors (all of them when ``anchors`` is None) is returned. With all
    anchors this is exact when ``s`` lies outside the range of ``t``.
    """
    if anchors is not None:
        idx = np.asarray(anchors)
        t, lo, hi = t[idx], lo[idx], hi[idx]
    a = s_lo - t
    b = s_hi - t
    p1, p2, p3, p4 = q_lo * a, q_lo * b, q_hi * a, q_hi * b
    d_lo = np.minimum(np.minimum(p1, p2), np.minimum(p3, p4))
    d_hi = np.maximum(np.maximum(p1, p2), np.maximum(p3, p4))
    return float((lo + d_lo).max()), float((hi + d_hi).min())


def _line_values(t, lo, hi, q_lo, q_hi, s_lo, s_hi):
    """:func:`line_value` (all anchors) for ``k`` lines at once, element by
    element the same arithmetic (so the same floats), in one set of numpy
    calls: ``lo``, ``hi`` of shape ``(k, n)`` or ``(n,)`` (shared), the other
    arguments length-``k`` arrays. Returns lists ``(lo[k], hi[k])``."""
    a = s_lo[:, None] - t
    b = s_hi[:, None] - t
    ql, qh = q_lo[:, None], q_hi[:, None]
    p1, p2, p3, p4 = ql * a, ql * b, qh * a, qh * b
    d_lo = np.minimum(np.minimum(p1, p2), np.minimum(p3, p4))
    d_hi = np.maximum(np.maximum(p1, p2), np.maximum(p3, p4))
    return (lo + d_lo).max(axis=1).tolist(), (hi + d_hi).min(axis=1).tolist()


def _row_counts(m):
    """Lit pixels per row of a 2-D bool array (int32), as
    ``cv2.reduce(m.view(np.uint8), 1, cv2.REDUCE_SUM, dtype=cv2.CV_32S)[:, 0]``.

    Each bool is one 0/1 byte, so the popcount of a row's 8-byte words sums
    to its count: 8x fewer elements, and no cv2 thread hand-off (the
    cv2.reduce call cost 20-45 us inside the detector, ~5 us when warm).
    """
    if _HAS_BITWISE_COUNT and m.ndim == 2 and m.shape[1] % 8 == 0 and m.flags.c_contiguous:
        return np.bitwise_count(m.view(np.uint64)).sum(axis=1, dtype=np.int32)
    return cv2.reduce(m.view(np.uint8), 1, cv2.REDUCE_SUM, dtype=cv2.CV_32S)[:, 0]


def _rows_differ(image, level):
    """``(image != level).any(axis=1)``. For a C-contiguous uint8 image whose
    width is a multiple of 8, compares 8-byte words against the level
    replicated in every byte: a row holds a pixel != level iff one of its
    words differs, so the same booleans from 8x fewer elements."""
    if (image.dtype == np.uint8 and image.ndim == 2 and image.shape[1] % 8 == 0 and image.flags.c_contiguous
            and 0 <= level <= 255):
        return (image.view(np.uint64) != np.uint64(level * 0x0101010101010101)).any(axis=1)
    return (image != level).any(axis=1)


_HAS_BITWISE_COUNT = hasattr(np, "bitwise_count")  # numpy >= 2.0


def vanishing_row_bounds(v, w_lo, w_hi):
    """Exact range of the row ``v0`` where a width line ``w = k (v - v0)``,
    ``k > 0``, meeting every row interval vanishes (all rows below ``v0``).

    For rows i, j the condition ``w_lo_i / (v_i - v0) <= w_hi_j / (v_j - v0)``
    is linear in ``v0``; every pair gives a half-line.
    """
    idx = _pairs(len(v))[0]
    v, lo, hi = v[idx], np.maximum(w_lo[idx], 0.0), w_hi[idx]
    a = hi[None, :] - lo[:, None]  # v0 * a <= b
    b = hi[None, :] * v[:, None] - lo[:, None] * v[None, :]
    # divide only where a != 0 (no warnings to silence); the reductions read
    # only entries with a > 0 / a < 0, the rest of r is never looked at
    pos, neg = a > 0, a < 0
    r = np.divide(b, a, out=np.empty_like(b), where=pos | neg)
    upper = r.min(where=pos, initial=np.inf)
    lower = r.max(where=neg, initial=-np.inf)
    if ((a == 0) & (b < 0)).any():
        return 1.0, 0.0
    upper = min(upper, float(v.min()))
    return float(lower), float(upper)


def side_slopes_and_border(t, Lr, Rr, e: float, width_px: int):
    """Slope bounds ``(kl, kr)`` of the two side edges over rows ``t`` (see module docstring)
    and the mask of rows far enough from the image's side borders.

    The per-row error is at most ``_E`` below and ``_E + (k + 1) / 2`` above; the border
    pad covers OpenCV clipping outline segments in integer arithmetic.
    """
    dv = t[-1] - t[0]
    kl = (abs(Lr[-1] - Lr[0]) + 2 * (_E + e) + 0.5) / (dv - 0.5)
    kr = (abs(Rr[-1] - Rr[0]) + 2 * (_E + e) + 0.5) / (dv - 0.5)
    pad_l, pad_r = 2.0 + kl + e, 2.0 + kr + e
    return kl, kr, (Lr > pad_l) & (Rr < width_px - 1 - pad_r)


def side_line_bounds(t, Lr, Rr, kl, kr, e):
    """Bounds on both side lines and the width between them at rows ``t``, and on their slopes.

    ``Lr``, ``Rr`` are each row's first and last lit column, ``kl``, ``kr`` the side
    edges' slope bounds (:func:`side_margins`), ``e`` the extra margin [px]. Returns
    ``(xl_lo, xl_hi, xr_lo, xr_hi, w_lo, w_hi, ql, qr, qw)``, each ``q`` a ``(lo, hi)``
    slope bound (empty when ``lo > hi``: the edge is no straight line).
    """
    lo_l, hi_l, _, _ = side_margins(kl)
    _, _, lo_r, hi_r = side_margins(kr)
    xl_lo, xl_hi = Lr - (lo_l + e), Lr + (hi_l + e)
    xr_lo, xr_hi = Rr - (lo_r + e), Rr + (hi_r + e)
    w_lo, w_hi = xr_lo - xl_hi, xr_hi - xl_lo
    q_lo, q_hi = _slope_bounds_sorted(t, np.stack((xl_lo, xr_lo, w_lo)), np.stack((xl_hi, xr_hi, w_hi)))
    return (xl_lo, xl_hi, xr_lo, xr_hi, w_lo, w_hi,
            (q_lo[0], q_hi[0]), (q_lo[1], q_hi[1]), (q_lo[2], q_hi[2]))


def _intersect(a, b):
    return max(a[0], b[0]), min(a[1], b[1])


@dataclass(frozen=True)
class ImageTolerance:
    """Robust mode of the :class:`Detector` (off by default: strict mode).

    Attributes
    ----------
    level_classification : classify every pixel by the nearest known grey
        level (thresholds at the midpoints) instead of rejecting images holding
        other levels. Gaussian noise of ``sigma`` flips a pixel with probability
        ``<= 2 Q(d / sigma)``, ``d`` the smallest half-gap between levels
        (63.5 for 0/128/255): ``< 1e-36`` per pixel for sigma 5, ``~7e-4`` for
        sigma 20 (those flips are then isolated pixels: see ``salt_filter``).
    salt_filter : drop lit pixels with no lit 4-neighbour, and marker pixels
        with no marker 8-neighbour (a real runway row run and a real marker bar
        are >= 2 px wide, or the strict detector rejects the frame anyway).
        Salt attached to the runway's boundary is not removed: it moves a
        boundary by 1 px, covered by ``extra_margin_px >= 1``.
    extra_margin_px : added to every edge margin (side edges, near edge,
        marker rows) and to the distances kept from corners and borders. For
        Gaussian blur of sigma ``s`` use ``>= ceil(2 s)``; for salt/noise 1.
    """

    level_classification: bool = True
    salt_filter: bool = True
    extra_margin_px: float = 1.0

    @classmethod
    def for_faults(cls, faults) -> "ImageTolerance":
        """Tolerance for a ``FaultsConfig``: margin ``max(1, ceil(2 blur_px))``."""
        blur = float(getattr(faults, "blur_px", 0.0) or 0.0)
        return cls(True, True, float(max(1, math.ceil(2.0 * blur))))


class Detector:
    """Finds the runway in an image and bounds its image quantities.

    Parameters
    ----------
    camera : CameraConfig
        Intrinsics (to turn rows into angles).
    runway : RunwayConfig
        The grey levels, and the runway width and marker distance for the
        size-consistency check (a one-sided occluder shrinks the width).
    tolerance : ImageTolerance or None
        None (default): strict mode, any grey level other than the three
        known ones gives ``NotSeen("unexpected grey levels (noise or blur)")``.
        An :class:`ImageTolerance`: robust mode (see there).
    reject_vertical_edges : a side edge lit at one image column in every full
        row is taken for an occluder's edge -> NotSeen. A real runway edge is
        that vertical only with the camera right above it (lateral offset =
        half the width); False restores the pre-fault-check behaviour exactly.
        Also switches the kink check (:meth:`_occluder_kink`): a side edge
        that steps like a straight edge and then runs down one image column
        for much longer than its steps allow is an occluder's boundary
        crossing the edge -> ``NotSeen("side edge bends into a vertical image
        line (occluder?)")``. It runs last, so it only ever turns a detection
        into a NotSeen (it changed none of 2,800 clean frames, strict or
        robust).
    """

    def __init__(self, camera: CameraConfig, runway: RunwayConfig, tolerance: "ImageTolerance | None" = None,
                 *, reject_vertical_edges: bool = True):
        self.tolerance = tolerance
        #: a side edge at one image column over every full row is taken for an
        #: occluder's edge (a real one needs the camera right above that edge)
        self.reject_vertical_edges = bool(reject_vertical_edges)
        self._e = float(tolerance.extra_margin_px) if tolerance is not None else 0.0
        self.runway_level = int(runway.runway_level)
        self.width_m = float(runway.width_m)
        self.marker_x = (float(runway.marker_distance_m), float(runway.marker_distance_m + runway.marker_depth_m))
        levels = np.array(sorted({int(runway.background_level), int(runway.runway_level), int(runway.marker_level)}))
        self._levels = levels
        self._levels_list = [int(x) for x in levels]
        self._foreign_lut = np.ones(256, dtype=np.uint8)
        self._foreign_lut[levels] = 0
        # nearest-level lookup table (ties to the lower level)
        g = np.arange(256)
        self._lut = levels[np.argmin(np.abs(g[:, None] - levels[None, :]) * 2 + (levels[None, :] > g[:, None]), axis=1)].astype(np.uint8)
        self.width_px = int(camera.width_px)
        self.height_px = int(camera.height_px)
        self.fx, self.fy, self.cx, self.cy = camera.fx_px, camera.fy_px, camera.cx_px, camera.cy_px
        self.background = int(runway.background_level)
        self.marker = int(runway.marker_level)
        self._mask = np.zeros((self.height_px, self.width_px), dtype=bool)
        self._band = (0, 0)

    def _size_consistent(self, wb, vb, vm, v0) -> bool:
        """Known-size check: with ``r = (v_m - v_0) / (v_b - v_0)`` (rows of the
        marker, the beginning and the vanishing point) the depth of the
        beginning is ``z_b = x_m cos(a) r / (1 - r)`` (``a`` the camera's
        depression, from ``v_0``), so its width is ``fx W / z_b``. Interval
        arithmetic over the boxes; False when the measured width interval
        misses the predicted one (a one-sided occluder halves a width but not
        the rows). The relation is exact for zero roll; it held on every clean
        frame of the soundness sets (22,500 poses, roll up to 5 deg)."""
        if not (v0[1] < vm[0] and vm[1] < vb[0]):
            return True
        r_lo = (vm[0] - v0[1]) / (vb[1] - v0[1])
        r_hi = (vm[1] - v0[0]) / (vb[0] - v0[0])
        if not (0.0 < r_lo <= r_hi < 1.0):
            return True
        a = [math.atan((self.cy - v) / self.fy) for v in v0]
        c_hi = 1.0 if a[0] * a[1] <= 0 else max(math.cos(a[0]), math.cos(a[1]))
        c_lo = min(math.cos(a[0]), math.cos(a[1]))
        k = self.fx * self.width_m
        p_lo = k * (1.0 - r_hi) / (self.marker_x[1] * c_hi * r_hi)
        p_hi = k * (1.0 - r_lo) / (self.marker_x[0] * c_lo * r_lo)
        return wb[1] >= p_lo and wb[0] <= p_hi

    def _occluder_kink(self, mask, L, R, row_any, v_top, v_bot, r0, r1, counts=None) -> bool:
        """True when a side edge runs straight down one image column for far
        longer than the edge's own staircase allows (an occluder's boundary).

        A runway side edge with ``|dx/dy| = k`` is a digital straight line: in
        the rows it bounds, its first (left) / last (right) lit column stays on
        one value for runs of ``floor(1/k)`` or ``ceil(1/k)`` rows, the two end
        runs being partial (shorter). An occluder covering the image from one
        side clips the edge where it crosses the occluder's boundary column:
        from there on the lit region ends on that column, one run as long as
        the rest of the clipped edge, after a staircase of short runs (a
        kink). The runs are read over every lit row that is one run of lit
        pixels away from the image border (the far-end rows included: there
        the far edge can only shorten runs); the run on the side's extreme
        column is compared with the longest run that is neither the first nor
        the last one. ``extreme > 2 * longest + 4`` leaves a real edge's end
        run (at most ``ceil(1/k)`` plus a corner row or two) untouched when
        any full interior run is seen, and is checked only when the extreme
        run reaches the full rows ``[r0, r1]``.
        """
        W = self.width_px
        e = self._e
        band = slice(v_top, v_bot + 1)
        if counts is None:  # lit pixels per band row (_detect passes them in)
            counts = _row_counts(mask[band])
        Lb, Rb = L[band], R[band]
        good = row_any[band] & (counts == Rb - Lb + 1) & (Lb > 0) & (Rb < W - 1)
        # the maximal block of good rows containing the full rows
        i0, i1 = r0 - v_top, r1 - v_top
        if not good[i0 : i1 + 1].all():
            return False
        while i0 > 0 and good[i0 - 1]:
            i0 -= 1
        while i1 < len(good) - 1 and good[i1 + 1]:
            i1 += 1
        for x in (Lb[i0 : i1 + 1], -Rb[i0 : i1 + 1]):
            if e > 0.0 and len(x) >= 3:
                # robust mode: salt attached to the boundary moves single rows
                # by a pixel; a 3-row median restores the staircase
                x = np.concatenate(([x[0]], np.median(np.stack((x[:-2], x[1:-1], x[2:])), axis=0), [x[-1]]))
            ch = np.flatnonzero(np.diff(x) != 0) + 1
            starts = np.concatenate(([0], ch))
            ends = np.concatenate((ch, [len(x)]))  # exclusive
            n = len(starts)
            if n < 3:
                continue
            lengths = ends - starts
            vals = x[starts]
            k_ext = int(np.argmin(vals))
            # the extreme run must reach the full rows
            if i0 + ends[k_ext] - 1 < r0 - v_top or i0 + starts[k_ext] > r1 - v_top:
                continue
            # a run of one row may be a far/near-edge row: not a staircase step
            # Python ints: the comprehension indexed numpy scalars (~1 us each)
            lens = lengths.tolist()
            inner = [lens[k] for k in range(1, n - 1) if k != k_ext and lens[k] >= 2]
            if not inner:
                continue
            if lens[k_ext] > 2 * max(inner) + 4 + 2 * e:
                return True
        return False

    def row_angle(self, v):
        """Vertical angle [rad] of image row ``v`` (decreasing in ``v``)."""
        return np.arctan((self.cy - np.asarray(v, dtype=float)) / self.fy)

    def _clean(self, image):
        tol = self.tolerance
        if tol.level_classification:
            image = self._lut[image] if image.dtype == np.uint8 else self._lut[np.clip(np.rint(image), 0, 255).astype(np.uint8)]
        elif self._foreign_levels(image):
            return None
        if tol.salt_filter:
            image = image.copy()
            lit = image != self.background
            nb = np.zeros(lit.shape, dtype=bool)
            nb[1:] |= lit[:-1]
            nb[:-1] |= lit[1:]
            nb[:, 1:] |= lit[:, :-1]
            nb[:, :-1] |= lit[:, 1:]
            image[lit & ~nb] = self.background
            mk = image == self.marker
            nm = np.zeros(mk.shape, dtype=bool)
            for dy in (-1, 0, 1):
                for dx in (-1, 0, 1):
                    if dy or dx:
                        src = mk[max(dy, 0) : mk.shape[0] + min(dy, 0), max(dx, 0) : mk.shape[1] + min(dx, 0)]
                        nm[max(-dy, 0) : mk.shape[0] + min(-dy, 0), max(-dx, 0) : mk.shape[1] + min(-dx, 0)] |= src
            image[mk & ~nm] = self.runway_level
        return image

    def _foreign_levels(self, image) -> bool:
        if image.dtype == np.uint8:
            # one compare per known level (<= 3) beats cv2.LUT + countNonZero
            f = image != self._levels_list[0]
            for lv in self._levels_list[1:]:
                f &= image != lv
            return bool(f.any())
        return not np.isin(image, self._levels).all()

    def detect(self, image: np.ndarray):
        """Return a :class:`Detection` or a :class:`NotSeen`."""
        H, W = self.height_px, self.width_px
        if image.shape != (H, W):
            return NotSeen(Why.IMAGE_CORRUPT, f"image shape {image.shape} is not {(H, W)}")
        if self.tolerance is not None:
            image = self._clean(image)
            if image is None:
                return NotSeen(Why.IMAGE_CORRUPT, "unexpected grey levels (noise or blur)")
        return self._detect(image)

    def _detect(self, image: np.ndarray):
        # each stage bounds one part of the geometry from the ones before it (kept in
        # ``f``) or says why the frame gives no sound bound
        f = SimpleNamespace()
        for stage in (self._lit_band, self._full_rows, self._side_lines, self._near_edge, self._corners,
                      self._marker_and_roll):
            miss = stage(image, f)
            if miss is not None:
                return miss
        return self._detection(f)

    def _lit_band(self, image: np.ndarray, f: SimpleNamespace):
        """The lit rows and each row's first and last lit column."""
        H, W = self.height_px, self.width_px
        # column sums of the image are cheap; the lit rows bound all later work
        row_any_full = _rows_differ(image, self.background)
        if not row_any_full.any():
            return NotSeen(Why.OUT_OF_VIEW, "runway out of view")
        lit_rows = np.flatnonzero(row_any_full)
        v_top, v_bot = int(lit_rows[0]), int(lit_rows[-1])
        # a foreign grey level is never the background, so it lies in the lit
        # band: checking the band checks the image (cleaned images pass)
        if self._foreign_levels(image[v_top : v_bot + 1]):
            return NotSeen(Why.IMAGE_CORRUPT, "unexpected grey levels (noise or blur)")
        if v_bot >= H - 1:
            return NotSeen(Why.BEGINNING_BELOW_IMAGE, "runway beginning below the image")
        # reuse one buffer: only the previous lit band needs clearing
        mask = self._mask
        mask[self._band[0] : self._band[1]] = False
        np.not_equal(image[v_top : v_bot + 1], self.background, out=mask[v_top : v_bot + 1])
        self._band = (v_top, v_bot + 1)
        row_any = row_any_full
        L = np.zeros(H, dtype=np.int64)
        R = np.zeros(H, dtype=np.int64)
        band = mask[v_top : v_bot + 1]
        L[v_top : v_bot + 1] = np.argmax(band, axis=1)
        # last lit column: argmax on a reversed view walks memory backwards
        # (slow); cv2.flip makes a contiguous mirrored copy of the 0/1 bytes
        R[v_top : v_bot + 1] = W - 1 - np.argmax(cv2.flip(band.view(np.uint8), 1).view(bool), axis=1)
        width_obs = np.where(row_any, R - L + 1, 0)
        w_max = int(width_obs.max())
        f.__dict__.update(v_top=v_top, v_bot=v_bot, mask=mask, row_any=row_any, L=L, R=R, width_obs=width_obs, w_max=w_max)
        return None

    def _full_rows(self, image: np.ndarray, f: SimpleNamespace):
        """The rows that both side edges cross, clear of the near and far edges and the borders."""
        H, W, e = self.height_px, self.width_px, self._e
        v_top, v_bot, mask, row_any, L, R, width_obs, w_max = f.v_top, f.v_bot, f.mask, f.row_any, f.L, f.R, f.width_obs, f.w_max
        # pre-stage: the near edge's slope from the central half of the widest
        # row's columns; the rows it may cross are excluded from the full rows.
        # Checked after the corners are known (see below).
        v_star = int(np.argmax(width_obs))
        span = R[v_star] - L[v_star]
        pc0, pc1 = int(L[v_star] + span // 4), int(R[v_star] - span // 4)
        s_abs = MAX_NEAR_SLOPE
        if pc1 - pc0 + 1 >= MIN_COLS:
            # lowest lit row per column (H - 1 for an empty column, like argmax
            # of all-False); rows above v_top are all False and are skipped
            # Only the MAX_SAMPLES subsampled columns enter the slope bounds,
            # so only they are scanned; a sample of <= MAX_SAMPLES columns is
            # used whole by _slope_bounds_sorted, with the same pairs.
            cols0 = pc0 + _pairs(pc1 - pc0 + 1)[0]
            sub0 = mask[v_top:, cols0]
            bot0 = H - 1 - np.argmax(sub0[::-1], axis=0)
            m_pre = _NE_CORNER + 0.5 * MAX_NEAR_SLOPE + _NE_EPS + e
            qs = _slope_bounds_sorted(cols0.astype(float), (bot0 - m_pre)[None], (bot0 + m_pre)[None])
            s_pre = (qs[0][0], qs[1][0])
            if s_pre[0] <= s_pre[1]:
                s_abs = min(MAX_NEAR_SLOPE, max(abs(s_pre[0]), abs(s_pre[1])))
        # the near edge spans at most the lit columns below the widest row
        ext = int(R[v_star : v_bot + 1].max() - L[v_star : v_bot + 1].min()) + 1
        w_ext = max(w_max, ext)
        near_rows = int(math.ceil(s_abs * (w_ext + 2) + e)) + 4
        full_bot = v_bot - near_rows
        if mask[full_bot:, 0].any() or mask[full_bot:, W - 1].any():
            return NotSeen(Why.BEGINNING_BEYOND_WIDTH, "runway beginning not fully within image width")
        # the far end (also world-horizontal) occupies the top rows: skip its rows by its span
        # (the row's width, or more where the lit region leans: far_end_span)
        far = 3
        span = far_end_span(mask, L, R, row_any, v_top)
        for _ in range(3):
            probe = min(v_top + far, v_bot)
            far = int(math.ceil(MAX_NEAR_SLOPE * (max(width_obs[probe], span[probe - v_top]) + 2) + e)) + 3
        full_top = max(v_top + far, 2)
        if full_bot - full_top + 1 < MIN_ROWS:
            return NotSeen(Why.GEOMETRY_UNBOUNDED, "too few rows")
        rows = np.arange(full_top, full_bot + 1)
        Lr, Rr = L[rows].astype(float), R[rows].astype(float)
        # rows touching the image border (or near it, where OpenCV's integer
        # line clipping acts) are not bounded by the side edges
        ok = row_any[rows] & (Lr > 0) & (Rr < W - 1)
        # contiguity: a full row must be one run of lit pixels
        # counts of the whole lit band, once: the kink check reads them too
        band_counts = _row_counts(mask[v_top : v_bot + 1])
        counts = band_counts[full_top - v_top : full_bot - v_top + 1]
        ok &= counts == (Rr - Lr + 1)
        rows, Lr, Rr = rows[ok], Lr[ok], Rr[ok]
        if len(rows) < MIN_ROWS or rows[-1] - rows[0] < MIN_ROWS - 1:
            return NotSeen(Why.GEOMETRY_UNBOUNDED, "too few rows")
        t = rows.astype(float)
        kl, kr, ok = side_slopes_and_border(t, Lr, Rr, e, W)
        rows, Lr, Rr, t = rows[ok], Lr[ok], Rr[ok], t[ok]
        if len(rows) < MIN_ROWS or t[-1] - t[0] < MIN_ROWS - 1:
            return NotSeen(Why.GEOMETRY_UNBOUNDED, "too few rows")
        if self.reject_vertical_edges and (Lr.min() == Lr.max() or Rr.min() == Rr.max()):
            return NotSeen(Why.OCCLUDED, "side edge is a vertical image line (occluder?)")
        f.__dict__.update(pc0=pc0, pc1=pc1, s_abs=s_abs, w_ext=w_ext, full_bot=full_bot, rows=rows, Lr=Lr, Rr=Rr, band_counts=band_counts, t=t, kl=kl, kr=kr)
        return None

    def _side_lines(self, image: np.ndarray, f: SimpleNamespace):
        """Bounds on the two side lines, the width line and the vanishing point."""
        e = self._e
        Lr, Rr, t, kl, kr = f.Lr, f.Rr, f.t, f.kl, f.kr
        xl_lo, xl_hi, xr_lo, xr_hi, w_lo, w_hi, ql, qr, qw = side_line_bounds(t, Lr, Rr, kl, kr, e)
        if ql[0] > ql[1] or qr[0] > qr[1] or qw[0] > qw[1]:
            return NotSeen(Why.GEOMETRY_UNBOUNDED, "side edges are not straight lines")
        if qw[0] <= 0.0 and qw[1] <= 0.0:
            return NotSeen(Why.GEOMETRY_UNBOUNDED, "runway does not widen toward the beginning")
        # vanishing point of the runway direction
        vv = vanishing_row_bounds(t, w_lo, w_hi)
        if not (vv[0] <= vv[1]) or not np.isfinite(vv[0]):
            return NotSeen(Why.GEOMETRY_UNBOUNDED, "vanishing point cannot be bounded")
        # both side lines at once: rows (left, right)
        x_lo, x_hi = np.stack((xl_lo, xr_lo)), np.stack((xl_hi, xr_hi))
        qx_lo, qx_hi = np.array((ql[0], qr[0])), np.array((ql[1], qr[1]))
        a, c = _line_values(t, x_lo, x_hi, qx_lo, qx_hi, np.array((vv[0], vv[0])), np.array((vv[1], vv[1])))
        uv_u = _intersect((a[0], c[0]), (a[1], c[1]))
        if uv_u[0] > uv_u[1]:
            return NotSeen(Why.GEOMETRY_UNBOUNDED, "side edges inconsistent")
        f.__dict__.update(w_lo=w_lo, w_hi=w_hi, qw=qw, vv=vv, x_lo=x_lo, x_hi=x_hi, qx_lo=qx_lo, qx_hi=qx_hi, uv_u=uv_u)
        return None

    def _near_edge(self, image: np.ndarray, f: SimpleNamespace):
        """Bounds on the near edge (the runway's beginning) from the lowest lit pixel of each column."""
        e = self._e
        v_bot, mask, full_bot, t, kl, kr, x_lo, x_hi, qx_lo, qx_hi = f.v_bot, f.mask, f.full_bot, f.t, f.kl, f.kr, f.x_lo, f.x_hi, f.qx_lo, f.qx_hi
        # near edge from the lowest lit pixel of each column between the corners
        b = len(t) - 1
        a, c = _line_values(t, x_lo, x_hi, qx_lo, qx_hi, np.array((t[b], t[b])), np.array((v_bot + 1.0, v_bot + 1.0)))
        xl_near, xr_near = (a[0], c[0]), (a[1], c[1])
        c0 = int(math.ceil(xl_near[1] + 2.0 + kl + e))
        c1 = int(math.floor(xr_near[0] - 2.0 - kr - e))
        if c1 - c0 + 1 < MIN_COLS:
            return NotSeen(Why.GEOMETRY_UNBOUNDED, "too few columns on the runway beginning")
        cols = np.arange(c0, c1 + 1)
        sub = mask[full_bot : v_bot + 1, c0 : c1 + 1]
        if not sub.any(axis=0).all():
            return NotSeen(Why.GEOMETRY_UNBOUNDED, "runway beginning not contiguous")
        bottoms = full_bot + (sub.shape[0] - 1 - np.argmax(sub[::-1], axis=0))
        tc = cols.astype(float)
        # columns of the first and last run of equal bottoms may belong to a
        # piece next to a corner (rounded row): wider margins there
        ch = np.flatnonzero(bottoms[1:] != bottoms[:-1])
        edge_run = np.zeros(len(cols), dtype=bool)
        if len(ch):
            edge_run[: ch[0] + 1] = True
            edge_run[ch[-1] + 1 :] = True
        else:
            edge_run[:] = True
        m0 = _NE_CORNER + 0.5 * MAX_NEAR_SLOPE + _NE_EPS + e
        qs = _slope_bounds_sorted(tc, (bottoms - m0)[None], (bottoms + m0)[None])
        sn = (qs[0][0], qs[1][0])
        if sn[0] > sn[1]:
            return NotSeen(Why.GEOMETRY_UNBOUNDED, "runway beginning is not a straight line")
        s_abs_n = min(max(abs(sn[0]), abs(sn[1])), MAX_NEAR_SLOPE)
        m_edge = _NE_CORNER + 0.5 * s_abs_n + _NE_EPS + e
        # interior runs: v - B in [-1/2 - max(0, -s)/2, 1/2 + max(0, s)/2]
        m_lo = np.where(edge_run, m_edge, 0.5 + 0.5 * max(0.0, -sn[0]) + _NE_EPS + e)
        m_hi = np.where(edge_run, m_edge, 0.5 + 0.5 * max(0.0, sn[1]) + _NE_EPS + e)
        y_lo, y_hi = bottoms - m_lo, bottoms + m_hi
        qs = _slope_bounds_sorted(tc, y_lo[None], y_hi[None])
        sn = _intersect(sn, (qs[0][0], qs[1][0]))
        if sn[0] > sn[1]:
            return NotSeen(Why.GEOMETRY_UNBOUNDED, "runway beginning is not a straight line")
        if max(abs(sn[0]), abs(sn[1])) > MAX_NEAR_SLOPE:
            return NotSeen(Why.GEOMETRY_UNBOUNDED, "roll too large to bound")
        f.__dict__.update(b=b, tc=tc, y_lo=y_lo, y_hi=y_hi, sn=sn)
        return None

    def _corners(self, image: np.ndarray, f: SimpleNamespace):
        """The near corners (side line x near line), and the a-posteriori checks of the pre-stage."""
        H, W, e = self.height_px, self.width_px, self._e
        v_bot, pc0, pc1, s_abs, w_ext, t, kl, kr, x_lo, x_hi, qx_lo, qx_hi, w_lo, w_hi, b, tc, y_lo, y_hi, sn = f.v_bot, f.pc0, f.pc1, f.s_abs, f.w_ext, f.t, f.kl, f.kr, f.x_lo, f.x_hi, f.qx_lo, f.qx_hi, f.w_lo, f.w_hi, f.b, f.tc, f.y_lo, f.y_hi, f.sn
        # corners: intersect side line and near line, iterating on boxes. The
        # two sides are independent fixed-point iterations; they run in
        # lockstep so each step is one set of numpy calls for both. A side
        # that has converged (or used its 40 steps) is frozen: it is still
        # evaluated but its boxes and checks are no longer updated, so every
        # side follows exactly its own sequence.
        ub = [(-0.5, W - 0.5), (-0.5, W - 0.5)]
        vb = [(float(t[-1]), H - 0.5), (float(t[-1]), H - 0.5)]
        active = [True, True]
        steps = [0, 0]
        sn_lo, sn_hi = np.array((sn[0], sn[0])), np.array((sn[1], sn[1]))
        while active[0] or active[1]:
            a, c = _line_values(tc, y_lo, y_hi, sn_lo, sn_hi, np.array((ub[0][0], ub[1][0])), np.array((ub[0][1], ub[1][1])))
            vb_new = [_intersect(vb[0], (a[0], c[0])), _intersect(vb[1], (a[1], c[1]))]
            a, c = _line_values(t, x_lo, x_hi, qx_lo, qx_hi, np.array((vb_new[0][0], vb_new[1][0])), np.array((vb_new[0][1], vb_new[1][1])))
            for k in (0, 1):
                if not active[k]:
                    continue
                ub_new = _intersect(ub[k], (a[k], c[k]))
                if vb_new[k][0] > vb_new[k][1] or ub_new[0] > ub_new[1]:
                    return NotSeen(Why.GEOMETRY_UNBOUNDED, "runway corners inconsistent")
                u0, v0 = ub[k], vb[k]
                done = abs(ub_new[0] - u0[0]) + abs(ub_new[1] - u0[1]) + abs(vb_new[k][0] - v0[0]) + abs(vb_new[k][1] - v0[1]) < 1e-3
                ub[k], vb[k] = ub_new, vb_new[k]
                steps[k] += 1
                if done or steps[k] == 40:
                    active[k] = False
        corners = list(zip(ub, vb))
        (ul, vl), (ur, vr) = corners
        # a posteriori checks of the pre-stage: full rows lie above both near
        # corners (rounding and outline reach 1.5 rows), the pre-stage columns
        # lie between the corners
        if t[-1] > min(vl[0], vr[0]) - 1.5 - e:
            return NotSeen(Why.GEOMETRY_UNBOUNDED, "runway beginning rows ambiguous")
        if pc1 - pc0 + 1 >= MIN_COLS and s_abs < MAX_NEAR_SLOPE:
            if pc0 < ul[1] + 2.0 + kl + e or pc1 > ur[0] - 2.0 - kr - e:
                return NotSeen(Why.GEOMETRY_UNBOUNDED, "runway beginning columns ambiguous")
            if max(abs(sn[0]), abs(sn[1])) > s_abs + 1e-12 and sn[0] <= sn[1]:
                # the measured slope range must not exceed the one the rows assumed
                s_tight = max(abs(sn[0]), abs(sn[1]))
                if t[-1] > v_bot - (s_tight * (w_ext + 2) + 3 + e):
                    return NotSeen(Why.GEOMETRY_UNBOUNDED, "runway beginning rows ambiguous")
        # the beginning's centre lies on the segment between the corners
        vb_lo, vb_hi = min(vl[0], vr[0]), max(vl[1], vr[1])
        wbp = (float(w_lo[b]), float(w_hi[b]))
        f.__dict__.update(ul=ul, vl=vl, ur=ur, vr=vr, vb_lo=vb_lo, vb_hi=vb_hi, wbp=wbp)
        return None

    def _marker_and_roll(self, image: np.ndarray, f: SimpleNamespace):
        """The marker bar's rows, the widths at the beginning and the marker, the roll, the kink test."""
        H, W, e = self.height_px, self.width_px, self._e
        v_top, v_bot, mask, row_any, L, R, band_counts, rows, t, w_lo, w_hi, qw, vv, uv_u, sn, ul, ur, vb_lo, vb_hi = f.v_top, f.v_bot, f.mask, f.row_any, f.L, f.R, f.band_counts, f.rows, f.t, f.w_lo, f.w_hi, f.qw, f.vv, f.uv_u, f.sn, f.ul, f.ur, f.vb_lo, f.vb_hi
        # marker bar
        mband = image[v_top : v_bot + 1] == self.marker
        mrows = np.flatnonzero(mband.any(axis=1)) + v_top
        if len(mrows) == 0:
            return NotSeen(Why.MARKER_NOT_VISIBLE, "marker not found")
        m_top, m_bot = int(mrows[0]), int(mrows[-1])
        mcols = np.flatnonzero(mband.any(axis=0))
        if m_top < 1 or m_bot > H - 2 or mcols[0] < 1 or mcols[-1] > W - 2:
            return NotSeen(Why.MARKER_NOT_VISIBLE, "marker not fully within image")
        ve_lo, ve_hi = m_top - (_ROUND + e), m_bot + (_ROUND + e)
        # widths at the beginning and at the marker: one call for both lines
        a, c = _line_values(t, w_lo, w_hi, np.array((qw[0], qw[0])), np.array((qw[1], qw[1])),
                            np.array((vb_lo, ve_lo)), np.array((vb_hi, ve_hi)))
        wb, we = (a[0], c[0]), (a[1], c[1])
        if we[0] > we[1] or wb[0] > wb[1]:
            return NotSeen(Why.GEOMETRY_UNBOUNDED, "widths inconsistent")
        if not self._size_consistent(wb, (vb_lo, vb_hi), (ve_lo, ve_hi), vv):
            return NotSeen(Why.OCCLUDED, "runway narrower or wider than its known size allows (occluded?)")

        roll = _roll_interval(
            sn,
            self.fx,
            self.fy,
            ((uv_u[0] - self.cx) / self.fx, (uv_u[1] - self.cx) / self.fx),
            ((vv[0] - self.cy) / self.fy, (vv[1] - self.cy) / self.fy),
            ((min(ul[0], ur[0]) - self.cx) / self.fx, (max(ul[1], ur[1]) - self.cx) / self.fx),
            ((vb_lo - self.cy) / self.fy, (vb_hi - self.cy) / self.fy),
        )
        if roll is None:
            return NotSeen(Why.GEOMETRY_UNBOUNDED, "roll cannot be bounded")
        if self.reject_vertical_edges and self._occluder_kink(mask, L, R, row_any, v_top, v_bot, int(rows[0]), int(rows[-1]),
                                                              counts=band_counts):
            return NotSeen(Why.OCCLUDED, "side edge bends into a vertical image line (occluder?)")
        f.__dict__.update(m_top=m_top, m_bot=m_bot, ve_lo=ve_lo, ve_hi=ve_hi, wb=wb, we=we, roll=roll)
        return None

    def _detection(self, f: SimpleNamespace) -> Detection:
        """The Detection the stages bounded."""
        rows, w_lo, w_hi, vv, uv_u, b, tc, y_lo, y_hi, sn, ul, vl, ur, vr, vb_lo, vb_hi, wbp, m_top, m_bot, ve_lo, ve_hi, wb, we, roll = f.rows, f.w_lo, f.w_hi, f.vv, f.uv_u, f.b, f.tc, f.y_lo, f.y_hi, f.sn, f.ul, f.vl, f.ur, f.vr, f.vb_lo, f.vb_hi, f.wbp, f.m_top, f.m_bot, f.ve_lo, f.ve_hi, f.wb, f.we, f.roll
        return Detection(
            phi_b_lo=float(self.row_angle(vb_hi)),
            phi_b_hi=float(self.row_angle(vb_lo)),
            wb_lo=float(wb[0]),
            wb_hi=float(wb[1]),
            wbp_lo=wbp[0],
            wbp_hi=wbp[1],
            wbp_row=int(rows[b]),
            phi_e_lo=float(self.row_angle(ve_hi)),
            phi_e_hi=float(self.row_angle(ve_lo)),
            we_lo=float(we[0]),
            we_hi=float(we[1]),
            rows=rows,
            row_w_lo=w_lo,
            row_w_hi=w_hi,
            roll_lo=roll[0],
            roll_hi=roll[1],
            uv_v_lo=(float(uv_u[0]), float(vv[0])),
            uv_v_hi=(float(uv_u[1]), float(vv[1])),
            corner_l_lo=(float(ul[0]), float(vl[0])),
            corner_l_hi=(float(ul[1]), float(vl[1])),
            corner_r_lo=(float(ur[0]), float(vr[0])),
            corner_r_hi=(float(ur[1]), float(vr[1])),
            marker_rows=(m_top, m_bot),
            near_cols=tc,
            near_v_lo=y_lo,
            near_v_hi=y_hi,
            near_slope=(float(sn[0]), float(sn[1])),
            side_slope_l=(float(f.qx_lo[0]), float(f.qx_hi[0])),
            side_slope_r=(float(f.qx_lo[1]), float(f.qx_hi[1])),
            lit_top_row=int(f.v_top),
            border_clear=self._border_clear(f),
        )

    def _border_clear(self, f: SimpleNamespace) -> bool:
        """No lit pixel on the image border: the whole runway polygon is in view (read by
        :mod:`harness.vision.lateral`; the detection's other fields do not use it)."""
        band = f.mask[f.v_top : f.v_bot + 1]
        return bool(f.v_top >= 1 and f.v_bot <= self.height_px - 2 and not band[:, 0].any()
                    and not band[:, self.width_px - 1].any())


def _abs_max(iv):
    return max(abs(iv[0]), abs(iv[1]))


def _roll_interval(s_px, fx, fy, xv, yv, xb, yb):
    """Roll interval from the near edge's pixel slope ``s_px``.

    In de-rolled normalized coordinates ``(x', y') = R(roll) (x_n, y_n)`` the
    runway beginning points at the vanishing point of the runway's transverse
    direction, ``(-1 / (B cos^2 theta), tan theta)`` with ``B = x'_V``; its tilt
    is ``beta' = atan(B cos^2(theta) D / (1 + B cos^2(theta) x'_B))``, ``D = y'_B - tan theta``,
    and ``roll = beta' - beta_n`` with ``beta_n`` the tilt in normalized image
    coordinates. ``|B|``, ``|D|``, ``|x'_B|`` are bounded from the image boxes of
    the vanishing point ``V`` and of the beginning ``B`` (first by norms, valid
    for any roll, then refined with the current roll bound).
    """
    k = fx / fy
    bn = (math.atan(s_px[0] * k), math.atan(s_px[1] * k))
    bn_abs = _abs_max(bn)
    xv_a, yv_a, xb_a, yb_a = _abs_max(xv), _abs_max(yv), _abs_max(xb), _abs_max(yb)
    dx = max(abs(xb[1] - xv[0]), abs(xb[0] - xv[1]))
    dy = max(abs(yb[1] - yv[0]), abs(yb[0] - yv[1]))
    Bm = math.hypot(xv_a, yv_a)
    Dm = math.hypot(dx, dy)
    Xm = math.hypot(xb_a, yb_a)
    if Bm * Xm >= 1.0:
        return None
    bp = math.atan(Bm * Dm / (1.0 - Bm * Xm))
    phi_max = bn_abs + bp
    for _ in range(4):
        if phi_max >= 0.5 * math.pi:
            return None
        sphi = math.sin(phi_max)
        Bm = min(Bm, xv_a + yv_a * sphi)
        Dm = min(Dm, dx * sphi + dy)
        Xm = min(Xm, xb_a + yb_a * sphi)
        bp = min(bp, math.atan(Bm * Dm / (1.0 - Bm * Xm)))
        phi_max = min(phi_max, bn_abs + bp)
    lo, hi = -bn[1] - bp, -bn[0] + bp
    return float(lo), float(hi)


@dataclass(frozen=True)
class IntervalDetectorSettings(Settings):
    """The ``interval`` detector's own settings (none yet: robust mode is ``faults.robust_detector``)."""


class IntervalDetector:
    """The ``interval`` detector component: :class:`Detector` on the scenario's
    camera geometry and runway, strict unless ``faults.robust_detector``."""

    Settings = IntervalDetectorSettings

    def __init__(self):
        self._detector: Detector | None = None

    def reset(self, context) -> None:
        faults = context.faults
        tolerance = ImageTolerance.for_faults(faults) if faults.robust_detector else None
        self._detector = Detector(context.camera, context.runway, tolerance)

    def detect(self, image: np.ndarray):
        """A :class:`Detection` of ``image``, or :class:`NotSeen` with its :class:`Why`."""
        return self._detector.detect(image)
