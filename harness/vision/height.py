r"""Camera height above the runway from the runway's side edges (issue #16, flare).

Used in the flare, when the runway's beginning may be out of the image: only
rows where both side edges are inside the image are read, with the
detector's own per-row margins (:func:`harness.vision.detector.side_margins`,
OpenCV's fill rule), so every row's width interval ``[w_lo, w_hi]`` contains
the true width along that row.

Geometry (runway level, camera roll zero, pitch theta nose up, yaw psi from the
runway's direction): a row ``v`` sees the ground at the depth
``Z = h / (tan(phi) cos(theta) - sin(theta))``, ``tan(phi) = (v - c_y)/f_y`` (angle
below the optical axis); the ground line seen by the row is parallel to the image
plane, and the runway crosses it over ``W / cos(psi)``, so the width along the row is::

    w(v) = f_x W (tan(phi) cos(theta) - sin(theta)) / (h cos(psi))
         = f_x W cos(theta) (v - v_0) / (f_y h cos(psi)),     v_0 = c_y + f_y tan(theta)

``v_0`` is the vanishing row of the runway direction (the horizon): the
detector's :func:`~harness.detector.vanishing_row_bounds` bounds it from the
width intervals (widths linear in ``v``, vanishing at ``v_0``), which bounds
``theta = atan((v_0 - c_y)/f_y)``. ``psi`` is bounded by the vanishing point's
column ``u_0`` (the side lines' intersection): ``|tan psi| = |u_0 - c_x| cos(theta) / f_x
<= |u_0 - c_x| / f_x``. Hence every row bounds ``h``::

    h in [ f_x W cos(theta)_lo (v - v_0,hi) / (f_y w_hi),
           f_x W cos(theta)_hi (v - v_0,lo) / (f_y w_lo cos(psi)_lo) ]

and so does the width line's slope ``q_w = dw/dv`` (``h = f_x W cos(theta) / (f_y q_w cos(psi))``).
The bound returned is the intersection over every row and the slope.

Soundness caveat (prototype): roll is taken as zero (the wing leveler holds it
within about 1 deg; a roll rho tilts the rows and is not yet in the margins);
containment is measured in every run (``flare.h_violations``), not yet proven.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from harness.vision.detector import MIN_ROWS, _line_values, side_line_bounds, side_slopes_and_border, vanishing_row_bounds


@dataclass(frozen=True)
class HeightInterval:
    h_lo: float
    h_hi: float
    theta_lo: float
    theta_hi: float
    rows: int


class HeightBound:
    def __init__(self, camera, runway, extra_margin_px: float = 0.0, max_roll_deg: float = 3.0):
        self.W, self.H = int(camera.width_px), int(camera.height_px)
        self.fx, self.fy, self.cx, self.cy = camera.fx_px, camera.fy_px, camera.cx_px, camera.cy_px
        self.width_m = float(runway.width_m)
        self.background = int(runway.background_level)
        self.e = float(extra_margin_px)
        #: far-end / near-edge tilt bound |dv/du| (roll below max_roll_deg; PROTOTYPE
        #: assumption, the detector allows 14 deg and bounds roll from the image)
        self.far_slope = math.tan(math.radians(max_roll_deg))

    def bound(self, image) -> HeightInterval | None:
        H, W, e = self.H, self.W, self.e
        mask = image != self.background
        row_any = mask.any(axis=1)
        if not row_any.any():
            return None
        lit = np.flatnonzero(row_any)
        v_top, v_bot = int(lit[0]), int(lit[-1])
        L = np.argmax(mask, axis=1)
        R = W - 1 - np.argmax(mask[:, ::-1], axis=1)
        counts = mask.sum(axis=1)
        width_obs = np.where(row_any, R - L + 1, 0)
        # the far end (world-horizontal, tilted by roll) occupies the top rows: the
        # smallest f with f >= s (w(v_top + f) + 2) + 3, s = tan(max_roll)
        s_far = self.far_slope
        far = 3
        while v_top + far <= v_bot and far < s_far * (width_obs[v_top + far] + 2) + e + 3:
            far += 1
        top = max(v_top + far, 2)
        if v_bot < H - 1:
            # the runway beginning is in the image: skip the rows it may cross
            bot = v_bot - int(math.ceil(self.far_slope * (width_obs.max() + 2) + e)) - 4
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
        xl_lo, xl_hi, xr_lo, xr_hi, w_lo, w_hi, ql, qr, qw = side_line_bounds(t, Lr, Rr, kl, kr, e)
        if ql[0] > ql[1] or qr[0] > qr[1] or qw[0] > qw[1] or qw[1] <= 0.0:
            return None
        v0 = vanishing_row_bounds(t, w_lo, w_hi)
        if not (v0[0] <= v0[1]) or not np.isfinite(v0[0]):
            return None
        th_lo = math.atan((v0[0] - self.cy) / self.fy)
        th_hi = math.atan((v0[1] - self.cy) / self.fy)
        cth_lo = min(math.cos(th_lo), math.cos(th_hi))
        cth_hi = 1.0 if th_lo <= 0.0 <= th_hi else max(math.cos(th_lo), math.cos(th_hi))
        # vanishing column: both side lines at rows v0
        x_lo, x_hi = np.stack((xl_lo, xr_lo)), np.stack((xl_hi, xr_hi))
        a, c = _line_values(t, x_lo, x_hi, np.array((ql[0], qr[0])), np.array((ql[1], qr[1])),
                            np.array((v0[0], v0[0])), np.array((v0[1], v0[1])))
        u_lo, u_hi = max(a[0], a[1]), min(c[0], c[1])
        if u_lo > u_hi:
            return None
        tpsi = max(abs(u_lo - self.cx), abs(u_hi - self.cx)) / self.fx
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
        lo, hi = lo * (1 - 1e-9), hi * (1 + 1e-9)
        if not (lo <= hi) or not math.isfinite(lo):
            return None
        return HeightInterval(lo, hi, th_lo, th_hi, len(rows))
