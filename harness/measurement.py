"""Measurement model (§V): from a detection to bounds on the estimator's signals.

Signals (see the README for the derivation):

* ``y1 = theta_p - theta`` [rad], from the runway beginning's vertical angle (eq. 12);
* ``y2 = theta`` [rad], from width ratios (eq. 13, exact pinhole form);
* ``z`` [px], the width signal of eq. (14).
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class OutputIntervals:
    """Sound bounds on the estimator's outputs for one frame."""

    y1_lo: float
    y1_hi: float
    y2_lo: float
    y2_hi: float
    z_lo: float
    z_hi: float


@dataclass(frozen=True)
class OutputTruth:
    """The true, unquantized outputs for one frame (oracle estimator, checks)."""

    y1: float
    y2: float
    z: float


# ---------------------------------------------------------------------------
# measurement model

import math  # noqa: E402

import numpy as np  # noqa: E402

from harness.config import CameraConfig, GlideSlopeConfig, Pose, RunwayConfig  # noqa: E402
from harness.errors import ScenarioError  # noqa: E402

#: theta sub-intervals for the dependency-reduced interval evaluation of y1, z
THETA_SPLITS = 16
#: outward padding of every final bound (floating-point rounding, ~100 ops)
_PAD = 1e-9


@dataclass(frozen=True)
class Measurement:
    """Sound bounds for one frame: the outputs and the intermediate intervals."""

    outputs: OutputIntervals
    phi_b_lo: float
    phi_b_hi: float
    wb_lo: float
    wb_hi: float
    wbp_lo: float
    wbp_hi: float
    phi_e_lo: float
    phi_e_hi: float
    we_lo: float
    we_hi: float
    theta_lo: float
    theta_hi: float
    #: theta from the two rows of eq. (13) only (w_b' and w_e), for comparison
    theta2_lo: float = float("nan")
    theta2_hi: float = float("nan")
    wbp_row: int = -1


@dataclass(frozen=True)
class Truth:
    """True values for one camera pose (radians, pixels)."""

    phi_b: float
    w_b: float
    w_bp: float
    phi_e: float
    w_e: float
    theta: float
    y1: float
    y2: float
    z: float

    @property
    def outputs(self) -> OutputTruth:
        return OutputTruth(y1=self.y1, y2=self.y2, z=self.z)


# --- interval helpers on (lo, hi) pairs of numpy arrays ----------------------


def _iv(lo, hi):
    return np.asarray(lo, dtype=float), np.asarray(hi, dtype=float)


def _add(a, b):
    return a[0] + b[0], a[1] + b[1]


def _sub(a, b):
    return a[0] - b[1], a[1] - b[0]


def _mul(a, b):
    p, q, r, t = a[0] * b[0], a[0] * b[1], a[1] * b[0], a[1] * b[1]
    return np.minimum(np.minimum(p, q), np.minimum(r, t)), np.maximum(np.maximum(p, q), np.maximum(r, t))


def _div(a, b):
    if np.any((b[0] <= 0) & (b[1] >= 0)):
        raise ZeroDivisionError
    return _mul(a, (1.0 / b[1], 1.0 / b[0]))


def _sq(a):
    lo = np.where((a[0] <= 0) & (a[1] >= 0), 0.0, np.minimum(a[0] ** 2, a[1] ** 2))
    return lo, np.maximum(a[0] ** 2, a[1] ** 2)


def _abs(a):
    lo = np.where((a[0] <= 0) & (a[1] >= 0), 0.0, np.minimum(np.abs(a[0]), np.abs(a[1])))
    return lo, np.maximum(np.abs(a[0]), np.abs(a[1]))


def _sin(a):
    # monotone on [-pi/2, pi/2], where every angle here lies
    return np.sin(a[0]), np.sin(a[1])


def _cos(a):
    # on [-pi/2, pi/2]: maximum 1 at 0
    c0, c1 = np.cos(a[0]), np.cos(a[1])
    hi = np.where((a[0] <= 0) & (a[1] >= 0), 1.0, np.maximum(c0, c1))
    return np.minimum(c0, c1), hi


def _scale(a, k):
    return (a[0] * k, a[1] * k) if k >= 0 else (a[1] * k, a[0] * k)


def _hull(a, b):
    return np.minimum(a[0], b[0]), np.maximum(a[1], b[1])


class MeasurementModel:
    """From a :class:`~harness.detector.Detection` to sound bounds on y1, y2, z.

    Derivation (pinhole, flat ground; see the README). Normalized image
    coordinates ``x_n = (u - cx) / fx`` (right), ``y_n = (v - cy) / fy`` (down);
    de-rolled ``x' = x_n cos r - y_n sin r``, ``y' = x_n sin r + y_n cos r``.

    * theta: the vanishing point ``V`` of the runway direction satisfies
      ``tan theta = y'_V`` exactly (for any yaw and lateral offset); ``V`` is
      where the row-width line ``w(v) = k (v - v_V)`` vanishes, bounded from
      every usable row pair at once. With zero roll this is the exact form of
      eq. (13): ``w_1 / w_2 = (tan phi_1 + tan theta) / (tan phi_2 + tan theta)``.
    * A ground point seen at ``(x', y')`` lies at ``h (F, -x' / g, -1)`` in the
      level frame aligned with the camera's heading, with
      ``g = y' cos theta - sin theta`` and ``F = (cos theta + y' sin theta) / g``
      (``F`` decreases in ``y'`` and increases in theta). With the two near
      corners: ``z = mu / d = 2 fx |P_R - P_L| / |P_R + P_L|`` (``h`` cancels),
      and ``tan(theta_p + gamma_R) = p_z / p_x = -1 / X_B`` with
      ``X_B = cos(psi) F_B - sin(psi) Lat_B`` (``tan psi = x'_V cos theta``), so
      ``y1 = atan(p_z / p_x) - theta - gamma_R``.

    All bounds come from interval arithmetic (monotone pieces evaluated at
    their end points, the theta interval split into ``THETA_SPLITS`` pieces to
    tame the dependency on theta) -- no local solver.
    """

    def __init__(self, camera: CameraConfig, runway: RunwayConfig, glide_slope: GlideSlopeConfig):
        if runway.width_m <= 0:
            raise ScenarioError(f"runway.width_m: {runway.width_m} must be positive")
        self.camera = camera
        self.runway = runway
        self.glide_slope = glide_slope
        self.width_px = int(camera.width_px)
        self.height_px = int(camera.height_px)
        self.fx = (self.width_px / 2.0) / math.tan(math.radians(camera.hfov_deg) / 2.0)
        self.fy = (self.height_px / 2.0) / math.tan(math.radians(camera.vfov_deg) / 2.0)
        self.cx = (self.width_px - 1) / 2.0
        self.cy = (self.height_px - 1) / 2.0
        self.gamma_r = glide_slope.gamma_r_rad
        self.mu = self.fx * runway.width_m
        self._camera_obj = None

    # -- bounds --------------------------------------------------------------

    def _norm(self, lo, hi):
        return (
            _iv((lo[0] - self.cx) / self.fx, (hi[0] - self.cx) / self.fx),
            _iv((lo[1] - self.cy) / self.fy, (hi[1] - self.cy) / self.fy),
        )

    def theta_from_rows(self, v, w_lo, w_hi, x_v, roll):
        """theta interval from row widths (any subset of rows) and roll."""
        from harness.detector import vanishing_row_bounds

        vv = vanishing_row_bounds(np.asarray(v, float), np.asarray(w_lo, float), np.asarray(w_hi, float))
        if not (vv[0] <= vv[1]) or not np.isfinite(vv[0]):
            return None
        y_v = _iv((vv[0] - self.cy) / self.fy, (vv[1] - self.cy) / self.fy)
        cr, sr = _cos(roll), _sin(roll)
        t = _add(_mul(y_v, cr), _mul(x_v, sr))
        return float(np.arctan(t[0])), float(np.arctan(t[1]))

    def measure(self, detection, two_row: bool = False) -> Measurement | None:
        """Bounds for one detection; ``None`` if a bound cannot be formed.

        ``two_row`` also bounds theta from w_b' and w_e alone (eq. 13's pair),
        stored in ``theta2_lo/hi`` for the tightness comparison.
        """
        d = detection
        roll = _iv(d.roll_lo, d.roll_hi)
        cr, sr = _cos(roll), _sin(roll)
        x_v, y_v = self._norm(d.uv_v_lo, d.uv_v_hi)
        tan_t = _add(_mul(y_v, cr), _mul(x_v, sr))
        th_lo, th_hi = float(np.arctan(tan_t[0])), float(np.arctan(tan_t[1]))
        xvp = _sub(_mul(x_v, cr), _mul(y_v, sr))  # x'_V

        # two-row theta (eq. 13 with w_b' and w_e only) for the tightness report
        th2 = (float("nan"), float("nan"))
        ve = 0.5 * (self.cy - self.fy * math.tan(d.phi_e_hi) + self.cy - self.fy * math.tan(d.phi_e_lo))
        two = None
        if two_row:
            two = self.theta_from_rows([ve, d.wbp_row], [d.we_lo, d.wbp_lo], [d.we_hi, d.wbp_hi], x_v, roll)
        if two is not None and d.phi_e_hi - d.phi_e_lo < 1e-2:
            # ve is the marker row interval's centre; only use it when narrow
            th2 = two

        # theta split into pieces (arrays of shape (N,))
        edges = np.linspace(th_lo, th_hi, THETA_SPLITS + 1)
        th = _iv(edges[:-1], edges[1:])
        ct, st = _cos(th), _sin(th)
        xl, yl = self._norm(d.corner_l_lo, d.corner_l_hi)
        xr, yr = self._norm(d.corner_r_lo, d.corner_r_hi)

        def derolled(x, y):
            return _sub(_mul(x, cr), _mul(y, sr)), _add(_mul(x, sr), _mul(y, cr))

        xpl, ypl = derolled(xl, yl)
        xpr, ypr = derolled(xr, yr)
        dxn, dyn = _sub(xr, xl), _sub(yr, yl)
        dxp, dyp = derolled(dxn, dyn)

        def g_of(yp):
            # g = y' cos(theta) - sin(theta): increasing in y', decreasing in theta
            return yp[0] * np.cos(th[1]) - np.sin(th[1]), yp[1] * np.cos(th[0]) - np.sin(th[0])

        def f_of(yp):
            # F = cot(-(theta + alpha)), alpha = atan(-y'): decreasing in y', increasing in theta
            def f(y, t):
                return (np.cos(t) + y * np.sin(t)) / (y * np.cos(t) - np.sin(t))

            return f(yp[1], th[0]), f(yp[0], th[1])

        gl, gr = g_of(ypl), g_of(ypr)
        if np.any(gl[0] <= 0) or np.any(gr[0] <= 0):
            return None  # a corner could be at or above the horizon
        fl, fr = f_of(ypl), f_of(ypr)
        sum_f = _add(fl, fr)
        gxi = _hull(gl, gr)
        d_f = _scale(_div(dyp, _sq(gxi)), -1.0)  # mean value theorem, dF/dy' = -1/g^2
        latl = _scale(_div(xpl, gl), -1.0)
        latr = _scale(_div(xpr, gr), -1.0)
        sum_l = _add(latl, latr)
        # Lat_R - Lat_L = -(dx'/g_R - x'_L dy' cos(theta) / (g_R g_L))
        d_l = _scale(_sub(_div(dxp, gr), _div(_mul(_mul(xpl, dyp), ct), _mul(gr, gl))), -1.0)
        tan_psi = _mul(xvp, ct)
        sec_psi = np.sqrt(1.0 + _sq(tan_psi)[0]), np.sqrt(1.0 + _sq(tan_psi)[1])
        # the near edge is perpendicular to the runway: |P_R - P_L| = |Lat_R - Lat_L| sec(psi)
        # (exact); also |P_R - P_L| >= sqrt(dF^2 + dLat^2) bounds it from the
        # tilt -- take the tighter upper bound
        d_abs = _abs(d_l)
        num_lo = (d_abs[0] * sec_psi[0]) ** 2
        num_hi = np.minimum((d_abs[1] * sec_psi[1]) ** 2, _add(_sq(d_f), _sq(d_l))[1])
        num_lo = np.maximum(num_lo, _add(_sq(d_f), _sq(d_l))[0])
        den = _add(_add(_sq(sum_f), _sq(sum_l)), _iv(4.0, 4.0))
        z_lo = float(np.min(2.0 * self.fx * np.sqrt(num_lo / den[1])))
        z_hi = float(np.max(2.0 * self.fx * np.sqrt(num_hi / den[0])))

        c_psi = 1.0 / sec_psi[1], 1.0 / sec_psi[0]
        s_psi = _div(tan_psi, sec_psi)
        x_b = _sub(_mul(c_psi, _scale(sum_f, 0.5)), _mul(s_psi, _scale(sum_l, 0.5)))
        if np.any(x_b[0] <= 0):
            return None
        # atan(p_z / p_x) = -atan(1 / X_B): increasing in X_B
        e_lo, e_hi = -np.arctan(1.0 / x_b[0]), -np.arctan(1.0 / x_b[1])
        y1_lo = float(np.min(e_lo - th[1])) - self.gamma_r
        y1_hi = float(np.max(e_hi - th[0])) - self.gamma_r
        if not all(np.isfinite([z_lo, z_hi, y1_lo, y1_hi, th_lo, th_hi])):
            return None
        out = OutputIntervals(
            y1_lo=y1_lo - _PAD,
            y1_hi=y1_hi + _PAD,
            y2_lo=th_lo - _PAD,
            y2_hi=th_hi + _PAD,
            z_lo=z_lo * (1 - _PAD),
            z_hi=z_hi * (1 + _PAD),
        )
        return Measurement(
            outputs=out,
            phi_b_lo=d.phi_b_lo,
            phi_b_hi=d.phi_b_hi,
            wb_lo=d.wb_lo,
            wb_hi=d.wb_hi,
            wbp_lo=d.wbp_lo,
            wbp_hi=d.wbp_hi,
            phi_e_lo=d.phi_e_lo,
            phi_e_hi=d.phi_e_hi,
            we_lo=d.we_lo,
            we_hi=d.we_hi,
            theta_lo=th_lo - _PAD,
            theta_hi=th_hi + _PAD,
            theta2_lo=th2[0],
            theta2_hi=th2[1],
            wbp_row=d.wbp_row,
        )

    # -- truth ---------------------------------------------------------------

    def _camera(self):
        if self._camera_obj is None:
            from harness.camera import Camera

            self._camera_obj = Camera(self.camera, self.runway)
        return self._camera_obj

    def truth(self, pose: Pose, wbp_row: int | None = None) -> Truth:
        """True values for the camera pose.

        ``w_bp`` is the width along image row ``wbp_row`` (the detector's first
        full row, ``Detection.wbp_row``); without it, the first whole row above
        both near corners.
        """
        cam = self._camera()
        half = self.runway.width_m / 2.0
        m = self.runway.marker_distance_m + self.runway.marker_depth_m / 2.0
        pts = np.array(
            [[0.0, 0.0, 0.0], [m, 0.0, 0.0], [0.0, half, 0.0], [10.0, half, 0.0], [0.0, -half, 0.0], [10.0, -half, 0.0]]
        )
        uv, _ = cam.project(pts, pose)

        def width_at(v):
            def x_at(p, q):
                return p[0] + (q[0] - p[0]) * (v - p[1]) / (q[1] - p[1])

            return abs(x_at(uv[4], uv[5]) - x_at(uv[2], uv[3]))

        v_b, v_e = uv[0, 1], uv[1, 1]
        if wbp_row is None:
            wbp_row = int(math.floor(min(uv[2, 1], uv[4, 1]) - 1e-9))
        px, pz = pose.x_m, pose.z_m
        theta = pose.pitch_rad
        y1 = math.atan(pz / px) - self.gamma_r - theta
        d = math.sqrt(pose.x_m**2 + pose.y_m**2 + pose.z_m**2)
        return Truth(
            phi_b=float(math.atan((self.cy - v_b) / self.fy)),
            w_b=float(width_at(v_b)),
            w_bp=float(width_at(float(wbp_row))),
            phi_e=float(math.atan((self.cy - v_e) / self.fy)),
            w_e=float(width_at(v_e)),
            theta=theta,
            y1=y1,
            y2=theta,
            z=self.mu / d,
        )


#: timeseries columns of :func:`interval_columns`, in order
INTERVAL_COLUMNS = (
    "detected",
    "phi_b_lo", "phi_b_hi", "phi_b_true",
    "wb_lo", "wb_hi", "wb_true",
    "wbp_lo", "wbp_hi", "wbp_true",
    "phi_e_lo", "phi_e_hi", "phi_e_true",
    "we_lo", "we_hi", "we_true",
    "theta_lo", "theta_hi", "theta_true",
    "y1_lo", "y1_hi", "y1_true",
    "z_lo", "z_hi", "z_true",
)  # fmt: skip

# (column prefix, Measurement lo/hi attribute names, Truth attribute)
_QUANTITIES = (
    ("phi_b", "phi_b_lo", "phi_b_hi", "phi_b"),
    ("wb", "wb_lo", "wb_hi", "w_b"),
    ("wbp", "wbp_lo", "wbp_hi", "w_bp"),
    ("phi_e", "phi_e_lo", "phi_e_hi", "phi_e"),
    ("we", "we_lo", "we_hi", "w_e"),
    ("theta", "theta_lo", "theta_hi", "theta"),
)


def interval_columns(measurement: Measurement | None, truth: Truth) -> dict[str, float]:
    """One timeseries row: intervals (NaN when not detected) and true values."""
    nan = float("nan")
    row: dict[str, float] = {"detected": 0.0 if measurement is None else 1.0}
    for name, lo, hi, tr in _QUANTITIES:
        row[f"{name}_lo"] = nan if measurement is None else float(getattr(measurement, lo))
        row[f"{name}_hi"] = nan if measurement is None else float(getattr(measurement, hi))
        row[f"{name}_true"] = float(getattr(truth, tr))
    o = None if measurement is None else measurement.outputs
    row["y1_lo"] = nan if o is None else float(o.y1_lo)
    row["y1_hi"] = nan if o is None else float(o.y1_hi)
    row["y1_true"] = float(truth.y1)
    row["z_lo"] = nan if o is None else float(o.z_lo)
    row["z_hi"] = nan if o is None else float(o.z_hi)
    row["z_true"] = float(truth.z)
    return {k: row[k] for k in INTERVAL_COLUMNS}


def violations(measurement: Measurement, truth: Truth) -> list[str]:
    """Names of every quantity whose true value lies outside its interval."""
    out = []
    for name, lo, hi, tr in _QUANTITIES:
        t = getattr(truth, tr)
        if not (getattr(measurement, lo) <= t <= getattr(measurement, hi)):
            out.append(name)
    o = measurement.outputs
    for name, lo, hi, t in (
        ("y1", o.y1_lo, o.y1_hi, truth.y1),
        ("y2", o.y2_lo, o.y2_hi, truth.y2),
        ("z", o.z_lo, o.z_hi, truth.z),
    ):
        if not (lo <= t <= hi):
            out.append(name)
    return out
