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

from harness.config import GlideSlopeConfig, Pose, RunwayConfig  # noqa: E402
from harness.vision.camera import CameraConfig  # noqa: E402
from harness.errors import ScenarioError  # noqa: E402
from harness.settings import Settings, setting  # noqa: E402

#: where the pitch bound comes from (:class:`MeasurementConfig`)
THETA_ROWS = ("all", "two")


@dataclass(frozen=True)
class MeasurementConfig(Settings):
    """The measurement model's settings (the scenario's ``measurement`` section)."""

    theta_rows: str = setting("all", choices=THETA_ROWS, doc=(
        "pitch bound (y2) from every full runway row ('all') or from w_b' and w_e alone ('two', the paper's eq. 13)"))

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
    return float(lo), float(hi)


# scalar interval arithmetic on (lo, hi) float pairs (plain Python: these are
# a few dozen operations per frame, where numpy's per-call cost dominates)


def _add(a, b):
    return a[0] + b[0], a[1] + b[1]


def _sub(a, b):
    return a[0] - b[1], a[1] - b[0]


def _mul(a, b):
    p, q, r, t = a[0] * b[0], a[0] * b[1], a[1] * b[0], a[1] * b[1]
    return min(p, q, r, t), max(p, q, r, t)


def _div(a, b):
    if b[0] <= 0 <= b[1]:
        raise ZeroDivisionError
    return _mul(a, (1.0 / b[1], 1.0 / b[0]))


def _sq(a):
    lo = 0.0 if a[0] <= 0 <= a[1] else min(a[0] * a[0], a[1] * a[1])
    return lo, max(a[0] * a[0], a[1] * a[1])


def _sin(a):
    # monotone on [-pi/2, pi/2], where every angle here lies
    return math.sin(a[0]), math.sin(a[1])


def _cos(a):
    # on [-pi/2, pi/2]: maximum 1 at 0
    c0, c1 = math.cos(a[0]), math.cos(a[1])
    return min(c0, c1), (1.0 if a[0] <= 0 <= a[1] else max(c0, c1))


def _scale(a, k):
    return (a[0] * k, a[1] * k) if k >= 0 else (a[1] * k, a[0] * k)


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
      ``theta_rows: two`` bounds ``V`` from the paper's pair w_b', w_e alone
      (:meth:`two_row_theta`).
    * A ground point seen at ``(x', y')`` lies at ``h (F, -x' / g, -1)`` in the
      level frame aligned with the camera's heading, with
      ``g = y' cos theta - sin theta`` and ``F = (cos theta + y' sin theta) / g``
      (``F`` decreases in ``y'`` and increases in theta). With the two near
      corners: ``z = mu / d = 2 fx |P_R - P_L| / |P_R + P_L|`` (``h`` cancels),
      and ``tan(theta_p + gamma_R) = p_z / p_x = -1 / X_B`` with
      ``X_B = cos(psi) F_B - sin(psi) Lat_B`` (``tan psi = x'_V cos theta``), so
      ``y1 = atan(p_z / p_x) - theta - gamma_R``. Both are evaluated at the
      beginning's centre point in forms where theta cancels exactly up to
      small yaw terms (see :meth:`_centre`), so the theta interval barely
      widens them.

    All bounds come from interval arithmetic (monotone pieces evaluated at
    their end points) -- no local solver.
    """

    def __init__(self, camera: CameraConfig, runway: RunwayConfig, glide_slope: GlideSlopeConfig,
                 config: MeasurementConfig | None = None):
        if runway.width_m <= 0:
            raise ScenarioError(f"runway.width_m: {runway.width_m} must be positive")
        self.camera = camera
        self.runway = runway
        self.glide_slope = glide_slope
        self.width_px = int(camera.width_px)
        self.height_px = int(camera.height_px)
        self.fx, self.fy, self.cx, self.cy = camera.fx_px, camera.fy_px, camera.cx_px, camera.cy_px
        self.gamma_r = glide_slope.gamma_r_rad
        self.mu = self.fx * runway.width_m
        self.theta_rows = (config or MeasurementConfig()).theta_rows
        self._camera_obj = None

    # -- bounds --------------------------------------------------------------

    def _norm(self, lo, hi):
        return (
            _iv((lo[0] - self.cx) / self.fx, (hi[0] - self.cx) / self.fx),
            _iv((lo[1] - self.cy) / self.fy, (hi[1] - self.cy) / self.fy),
        )

    def theta_from_vanishing_row(self, vv, x_v, roll):
        """theta interval from bounds ``vv`` [px] on the vanishing point's row,
        the bounds ``x_v`` on its normalized column and the roll interval."""
        y_v = _iv((vv[0] - self.cy) / self.fy, (vv[1] - self.cy) / self.fy)
        cr, sr = _cos(roll), _sin(roll)
        t = _add(_mul(y_v, cr), _mul(x_v, sr))
        return float(np.arctan(t[0])), float(np.arctan(t[1]))

    def two_row_theta(self, d, x_v, roll):
        """theta from the widths w_b' and w_e alone (eq. 13), or None.

        Both widths lie on the line ``w(v) = k (v - v_V)`` of the image row
        ``v`` (the side edges are straight image lines meeting at the
        vanishing point ``V``), so with ``r = w_b' / w_e`` in
        ``[wbp_lo / we_hi, wbp_hi / we_lo]``, ``v_b'`` the exact row of w_b'
        and ``v_e`` the marker's row in the interval the detector bounds
        (from ``phi_e``), ``v_V = v_e - (v_b' - v_e) / (r - 1)``: increasing in
        ``v_e`` and in ``r``, so its bounds are the values at the interval
        ends. This is eq. (13) in its exact pinhole form (with zero roll,
        ``tan(phi) = (c_y - v) / f_y`` turns it into the paper's ratio); the
        roll and the vanishing point's column enter as in the all-row bound.
        """
        pad = 1e-6  # px: the row round trip through phi_e (atan, tan)
        ve = (self.cy - self.fy * math.tan(d.phi_e_hi) - pad, self.cy - self.fy * math.tan(d.phi_e_lo) + pad)
        vb = float(d.wbp_row)
        if not (d.wbp_lo > 0 and d.we_hi > 0 and vb > ve[1]):
            return None
        r_lo = d.wbp_lo / d.we_hi
        if not r_lo > 1.0:
            return None
        v0_lo = ve[0] - (vb - ve[0]) / (r_lo - 1.0)
        v0_hi = ve[1] if d.we_lo <= 0 else ve[1] - (vb - ve[1]) / (d.wbp_hi / d.we_lo - 1.0)
        if not (math.isfinite(v0_lo) and v0_lo <= v0_hi):
            return None
        return self.theta_from_vanishing_row((v0_lo, v0_hi), x_v, roll)

    def measure(self, detection, two_row: bool = False) -> Measurement | None:
        """Bounds for one detection; ``None`` if a bound cannot be formed.

        theta (y2, and the theta that enters y1 and z) comes from every
        runway row (``theta_rows: all``) or from w_b' and w_e alone
        (``theta_rows: two``, eq. 13; :meth:`two_row_theta`). ``two_row``
        also stores the two-row bound in ``theta2_lo/hi`` for the tightness
        comparison.
        """
        d = detection
        roll = _iv(d.roll_lo, d.roll_hi)
        cr, sr = _cos(roll), _sin(roll)
        x_v, y_v = self._norm(d.uv_v_lo, d.uv_v_hi)
        two = self.two_row_theta(d, x_v, roll) if (two_row or self.theta_rows == "two") else None
        th2 = (float("nan"), float("nan")) if (two is None or not two_row) else two
        if self.theta_rows == "two":
            if two is None:
                return None
            th_lo, th_hi = two
        else:
            tan_t = _add(_mul(y_v, cr), _mul(x_v, sr))
            th_lo, th_hi = float(np.arctan(tan_t[0])), float(np.arctan(tan_t[1]))

        try:
            centre = self._centre(d, roll, th_lo, th_hi, x_v, y_v)
        except ZeroDivisionError:  # a theta interval too wide for y1 and z (two rows, far out)
            return None
        if centre is None:
            return None
        y1_lo, y1_hi, z_lo, z_hi, phi_b = centre
        if not all(math.isfinite(x) for x in (z_lo, z_hi, y1_lo, y1_hi, th_lo, th_hi)) or z_lo <= 0:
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
            phi_b_lo=phi_b[0],
            phi_b_hi=phi_b[1],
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

    def _centre(self, d, roll, th_lo, th_hi, x_v, y_v):
        """y1, z and phi_b from the runway beginning's centre point.

        The centre ``M`` of the near edge projects to
        ``m = p_L + lam (p_R - p_L)`` with ``lam = g_L / (g_L + g_R)`` (depths
        are inversely proportional to ``g = y' cos(theta) - sin(theta)`` on
        the ground plane); its row comes from the near-edge line (tight in the
        middle). With ``alpha = atan(y'_M)``, ``delta = alpha - theta`` and
        ``D = cos(psi) cos(delta) + sin(psi) x'_M cos(alpha)``:

        * ``y1 = -alpha - gamma_R + (delta - atan2(sin delta, D))`` -- exact; the
          bracket vanishes without yaw and is bounded by the mean value theorem;
        * ``z = fx cos(alpha) sec(psi) |x'_R / (1 + e_R) - x'_L / (1 + e_L)| /
          sqrt(1 + x'_M^2 cos^2 alpha)`` with ``e_i = (y'_i - y'_M) cos(theta) / g_M``
          -- exact; theta enters only through the small ``e_i`` and ``psi``.

        Differences along the near edge use its slope bound, not the
        difference of the corner boxes. Returns ``(y1_lo, y1_hi, z_lo, z_hi,
        (phi_b_lo, phi_b_hi))`` or None.
        """
        from harness.vision.detector import line_value

        fx, fy, cx, cy = self.fx, self.fy, self.cx, self.cy
        cr, sr = _cos(roll), _sin(roll)
        th = _iv(th_lo, th_hi)
        ct, st = _cos(th), _sin(th)
        ul, ur = _iv(d.corner_l_lo[0], d.corner_l_hi[0]), _iv(d.corner_r_lo[0], d.corner_r_hi[0])
        vl, vr = _iv(d.corner_l_lo[1], d.corner_l_hi[1]), _iv(d.corner_r_lo[1], d.corner_r_hi[1])
        s_px = _iv(*d.near_slope)
        du = _sub(ur, ul)  # u_R - u_L (> 0)
        if du[0] <= 0:
            return None

        def derolled(x, y):
            return _sub(_mul(x, cr), _mul(y, sr)), _add(_mul(x, sr), _mul(y, cr))

        def norm(u, v):
            return _scale(_add(u, _iv(-cx, -cx)), 1.0 / fx), _scale(_add(v, _iv(-cy, -cy)), 1.0 / fy)

        # corners (for g and the ends of the segment)
        _, ypl = derolled(*norm(ul, vl))
        _, ypr = derolled(*norm(ur, vr))
        # g_L - g_R = (y'_L - y'_R) cos(theta), y'_R - y'_L from the slope
        dxn = _scale(du, 1.0 / fx)
        dyn = _scale(_mul(s_px, du), 1.0 / fy)
        _, dyp = derolled(dxn, dyn)  # y'_R - y'_L
        gl = _sub(_mul(ypl, ct), st)
        gr = _sub(_mul(ypr, ct), st)
        if gl[0] <= 0 or gr[0] <= 0:
            return None
        # lam - 1/2 = (g_L - g_R) / (2 (g_L + g_R))
        lam = _add(_iv(0.5, 0.5), _div(_scale(_mul(dyp, ct), -0.5), _add(gl, gr)))
        lam = (max(float(lam[0]), 0.0), min(float(lam[1]), 1.0))
        # u_M = (1 - lam) u_L + lam u_R: increasing in u_L, u_R; in lam by du > 0
        um = (float((1 - lam[0]) * ul[0] + lam[0] * ur[0]), float((1 - lam[1]) * ul[1] + lam[1] * ur[1]))
        if d.near_cols is None:
            return None
        vm = line_value(d.near_cols, d.near_v_lo, d.near_v_hi, s_px[0], s_px[1], um[0], um[1])
        vm = (max(vm[0], min(vl[0], vr[0])), min(vm[1], max(vl[1], vr[1])))
        if vm[0] > vm[1]:
            return None
        um_iv, vm_iv = _iv(*um), _iv(*vm)
        xpm, ypm = derolled(*norm(um_iv, vm_iv))
        alpha = (math.atan(ypm[0]), math.atan(ypm[1]))
        delta = _sub(alpha, th)
        if delta[0] <= 0:
            return None
        gm = _sub(_mul(ypm, ct), st)
        if gm[0] <= 0:
            return None
        # yaw of the runway relative to the heading
        xvp = _sub(_mul(x_v, cr), _mul(y_v, sr))
        tan_psi = _mul(xvp, ct)
        sec_psi = math.sqrt(1.0 + _sq(tan_psi)[0]), math.sqrt(1.0 + _sq(tan_psi)[1])
        c_psi = 1.0 / sec_psi[1], 1.0 / sec_psi[0]
        s_psi = _div(tan_psi, sec_psi)
        c_al = _cos(alpha)
        # y1 correction c = delta - atan2(sin delta, D) = (1 - rho) tan(delta) / (1 + xi^2),
        # rho = cos(delta) / D, xi between tan(delta) and rho tan(delta)
        cd = _cos(delta)
        e1 = _add(_mul(cd, _sub(c_psi, _iv(1.0, 1.0))), _mul(_mul(s_psi, xpm), c_al))  # D - cos(delta)
        dd = _add(cd, e1)
        if dd[0] <= 0:
            return None
        tdl = math.tan(delta[0]), math.tan(delta[1])
        rho = _div(cd, dd)
        xi_hi = max(float(tdl[1]), float(_mul(rho, tdl)[1]))
        wgt = _iv(1.0 / (1.0 + xi_hi**2), 1.0)
        corr = _mul(_mul(_div(e1, dd), tdl), wgt)
        y1 = _add(_scale(alpha, -1.0), corr)
        y1_lo, y1_hi = float(y1[0]) - self.gamma_r, float(y1[1]) - self.gamma_r
        # z: x'_R - x'_L from the slope; e_i = (y'_i - y'_M) cos(theta) / g_M
        dxp, _ = derolled(dxn, dyn)  # x'_R - x'_L
        xpl, _ = derolled(*norm(ul, vl))
        xpr = _add(xpl, dxp)
        lam_iv = _iv(*lam)
        dy_rm = _mul(_sub(_iv(1.0, 1.0), lam_iv), dyp)  # y'_R - y'_M
        dy_lm = _scale(_mul(lam_iv, dyp), -1.0)  # y'_L - y'_M
        er = _div(_mul(dy_rm, ct), gm)
        el = _div(_mul(dy_lm, ct), gm)
        # x'/(1+e) = x' - x' e/(1+e)
        one = _iv(1.0, 1.0)
        corr_r = _div(_mul(xpr, er), _add(one, er))
        corr_l = _div(_mul(xpl, el), _add(one, el))
        span = _sub(dxp, _sub(corr_r, corr_l))
        if span[0] <= 0:
            return None
        den = math.sqrt(1.0 + _sq(_mul(xpm, c_al))[0]), math.sqrt(1.0 + _sq(_mul(xpm, c_al))[1])
        z = _mul(_mul(_scale(c_al, fx), (sec_psi[0], sec_psi[1])), _div(span, den))
        phi_b = (float(np.arctan((cy - vm[1]) / fy)), float(np.arctan((cy - vm[0]) / fy)))
        phi_b = (max(phi_b[0], d.phi_b_lo), min(phi_b[1], d.phi_b_hi))
        return y1_lo, y1_hi, float(z[0]), float(z[1]), phi_b

    # -- truth ---------------------------------------------------------------

    def _camera(self):
        if self._camera_obj is None:
            from harness.vision.camera import Camera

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
    row: dict[str, float] = {"detected": 0 if measurement is None else 1}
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
