"""The reduced-order LTV model of §IV-B / §VI and its modeling error (eq. 3).

State and parameters
--------------------
``x = (theta_p, theta_v, theta, theta_dot)`` [rad, rad, rad, rad/s]; the parameter
vector ``a`` is in :data:`harness.config.PARAM_KEYS` order::

    t_f, C_v_to_v, C_v_to_q, C_theta_to_v, theta_0, C_theta_to_q, C_q_to_q,
    C_de_to_q, delta_0, C_w

Continuous dynamics (eqs. 9-11, ``q = theta_dot``, time ``t`` from the start of
the run)::

    theta_p'   = (theta_p - theta_v) / (t_f - t)
    theta_v'   = -C_v_to_v theta_v + C_theta_to_v (theta - theta_0)
    theta'     = theta_dot
    theta_dot' = C_v_to_q theta_v + C_theta_to_q theta + C_q_to_q theta_dot
                 + C_de_to_q (u - delta_0)

The elevator ``u`` is in radians, positive = trailing edge down (nose down), so
``C_de_to_q < 0``. The discrete model (§VI) is the forward-Euler step at the
frame period ``tau``::

    x(k+1) = x(k) + tau (A(k tau) x(k) + B u(k) + D)

where ``u(k)`` is the elevator held over frame ``k -> k+1``. Outputs::

    y = (theta_p - theta, theta)          [rad]
    z = C_w / (t_f - k tau)               [px]   (eq. 14)

Observability index
-------------------
``r = 2``: ``y(k-2)`` gives ``theta_p(k-2) = y1 + y2`` and ``theta(k-2) = y2``;
``y(k-1)`` adds ``theta(k-1)`` (hence ``theta_dot(k-2) = (theta(k-1) - theta(k-2))/tau``)
and ``theta_p(k-1)``, from which ``theta_v(k-2) = theta_p(k-2) - (t_f - (k-2) tau)/tau
(theta_p(k-1) - theta_p(k-2))`` because the ``theta_p`` row of the Euler step
is ``theta_p(k-1) = theta_p(k-2) + tau (theta_p - theta_v)(k-2) / (t_f - (k-2) tau)``.
One frame is not enough (two outputs, four states), so ``r = 2`` exactly,
as long as ``t_f > (k-2) tau`` (:func:`recover_state` implements this). The
modeling error ``E(k)`` of eq. (3) is then the output predicted from ``x(k-2)``
(recovered from ``y(k-2), y(k-1)``) and ``u(k-2)`` two steps ahead, minus
``y(k)``. ``u(k-1)`` does not enter: it reaches ``theta`` only one step later.

Residual layout
---------------
``Y`` is an ``(n, 3)`` array of ``(y1, y2, z)`` for the ``n`` measured frames
``frames`` (strictly increasing frame indices); flattened row-major it is the
``Y`` of eq. (5). The residual vector is ``[e1(k_0), e2(k_0), e1(k_1), ...,
ez(frames_0), ..., ez(frames_{n-1})]``: two modeling-error rows for every
measured frame ``k`` whose frames ``k-1`` and ``k-2`` were measured too
(residuals touching a missing frame are dropped; the time indexing stays the
frame index), then one ``z`` row per measured frame. Each row is divided by
its weight (``weights = (w_y1, w_y2, w_z)``, 1 for the paper's unweighted sum).

For fixed ``a`` the residual is linear in ``Y``: ``res = Q(a) Y - r(a)``
(:func:`linear_form`), with ``Q`` sparse (6 non-zeros per modeling-error row,
one per ``z`` row); the Jacobian w.r.t. ``Y`` is ``Q``. :func:`jacobian_a` is
the analytic Jacobian w.r.t. ``a``. Everything is vectorized over frames.

Offset form
-----------
``a`` enters the residual bilinearly through ``C_theta_to_v * theta_0`` and
``C_de_to_q * delta_0``; when ``C_theta_to_v`` tends to 0 the pair becomes
degenerate (``theta_0`` runs off to infinity and the Jacobian loses rank).
Every estimation function therefore accepts ``offsets=True``: the array is
then ``b``, equal to ``a`` except ``b[4] = C_theta_to_v theta_0`` [rad/s] and
``b[8] = C_de_to_q delta_0`` [rad/s^2], in which the residual is linear in
every entry but ``t_f`` (:func:`to_offset_form`, :func:`from_offset_form`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

from harness.config import PARAM_KEYS, ModelParams
from harness.errors import HarnessError

#: observability index of the model (see the module docstring)
OBSERVABILITY_INDEX = 2
N_PARAMS = len(PARAM_KEYS)
I_TF, I_CVV, I_CVQ, I_CTV, I_TH0, I_CTQ, I_CQQ, I_CDE, I_D0, I_CW = range(N_PARAMS)


class ModelError(HarnessError, ValueError):
    """Inputs the model cannot evaluate (bad shapes, t >= t_f, wrong r)."""


def _params_array(a) -> np.ndarray:
    if isinstance(a, ModelParams):
        return a.as_array()
    arr = np.asarray(a, dtype=float).ravel()
    if arr.size != N_PARAMS:
        raise ModelError(f"expected {N_PARAMS} parameters, got {arr.size}")
    return arr


# --------------------------------------------------------------------------
# simulation side
# --------------------------------------------------------------------------

def continuous_matrices(a, t_s: float):
    """``A(t)`` (4x4), ``B`` (4,), ``D`` (4,) of the continuous model."""
    a = _params_array(a)
    tf, cvv, cvq, ctv, th0, ctq, cqq, cde, d0, _ = a
    if not t_s < tf:
        raise ModelError(f"t = {t_s} s is not before t_f = {tf} s")
    g = 1.0 / (tf - t_s)
    A = np.array([[g, -g, 0.0, 0.0],
                  [0.0, -cvv, ctv, 0.0],
                  [0.0, 0.0, 0.0, 1.0],
                  [0.0, cvq, ctq, cqq]])
    B = np.array([0.0, 0.0, 0.0, cde])
    D = np.array([0.0, -ctv * th0, 0.0, -cde * d0])
    return A, B, D


def step_state(x, u_rad: float, a, k: int, tau_s: float) -> np.ndarray:
    """One discrete step ``x(k) -> x(k+1)`` with the elevator ``u(k)`` [rad]."""
    A, B, D = continuous_matrices(a, k * tau_s)
    x = np.asarray(x, dtype=float)
    return x + tau_s * (A @ x + B * u_rad + D)


def outputs(x) -> np.ndarray:
    """``y = (theta_p - theta, theta)`` of a state (or an ``(..., 4)`` array)."""
    x = np.asarray(x, dtype=float)
    return np.stack([x[..., 0] - x[..., 2], x[..., 2]], axis=-1)


def width_signal(a, t_s) -> np.ndarray:
    """``z = C_w / (t_f - t)`` [px] (eq. 14)."""
    a = _params_array(a)
    return a[I_CW] / (a[I_TF] - np.asarray(t_s, dtype=float))


def recover_state(a, y_prev, y_last, k_prev: int, tau_s: float) -> np.ndarray:
    """State at frame ``k_prev`` from the outputs at ``k_prev`` and ``k_prev + 1``.

    This is the observability argument of the module docstring; the state at
    ``k_prev + 1`` follows by :func:`step_state` with ``u(k_prev)``.
    """
    a = _params_array(a)
    y_prev = np.asarray(y_prev, dtype=float)
    y_last = np.asarray(y_last, dtype=float)
    g0 = (a[I_TF] - k_prev * tau_s) / tau_s
    if not g0 > 0:
        raise ModelError("frame k_prev is not before t_f")
    p0, t0 = y_prev[0] + y_prev[1], y_prev[1]
    p1, t1 = y_last[0] + y_last[1], y_last[1]
    return np.array([p0, p0 - g0 * (p1 - p0), t0, (t1 - t0) / tau_s])


# --------------------------------------------------------------------------
# estimation side
# --------------------------------------------------------------------------

def to_offset_form(a) -> np.ndarray:
    """``a`` -> ``b`` (see "Offset form" in the module docstring)."""
    b = _params_array(a).copy()
    b[I_TH0] = b[I_CTV] * b[I_TH0]
    b[I_D0] = b[I_CDE] * b[I_D0]
    return b


def from_offset_form(b, fallback=None) -> np.ndarray:
    """``b`` -> ``a``; where a gain is exactly 0 its offset is taken from ``fallback``."""
    a = _params_array(b).copy()
    fb = None if fallback is None else _params_array(fallback)
    for i_gain, i_off in ((I_CTV, I_TH0), (I_CDE, I_D0)):
        if a[i_gain] != 0.0:
            a[i_off] = a[i_off] / a[i_gain]
        else:
            a[i_off] = 0.0 if fb is None else fb[i_off]
    return a


def _products(arr, offsets: bool):
    """Parameters with the two offset products ``C_theta_to_v theta_0``, ``C_de_to_q delta_0``."""
    arr = _params_array(arr)
    if offsets:
        return arr, arr[I_TH0], arr[I_D0]
    return arr, arr[I_CTV] * arr[I_TH0], arr[I_CDE] * arr[I_D0]

@dataclass(frozen=True)
class ResidualLayout:
    """Index structure of the residual for a set of measured frames.

    Attributes
    ----------
    frames : (n,) int array
        measured frame indices, strictly increasing.
    pos : (m,) int array
        positions ``i`` in ``frames`` such that ``frames[i-2], frames[i-1],
        frames[i]`` are consecutive frames ``k-2, k-1, k``; one modeling
        error per entry.
    """

    frames: np.ndarray
    pos: np.ndarray

    @property
    def n_frames(self) -> int:
        return int(self.frames.size)

    @property
    def n_model_rows(self) -> int:
        return 2 * int(self.pos.size)

    @property
    def n_rows(self) -> int:
        return self.n_model_rows + self.n_frames


def build_layout(frames, observability_index: int = OBSERVABILITY_INDEX) -> ResidualLayout:
    """Layout for the measured frames ``frames`` (see :class:`ResidualLayout`)."""
    if observability_index != OBSERVABILITY_INDEX:
        raise ModelError(
            f"this model's observability index is {OBSERVABILITY_INDEX}, "
            f"not {observability_index}")
    frames = np.asarray(frames, dtype=np.int64).ravel()
    if frames.size > 1 and np.any(np.diff(frames) <= 0):
        raise ModelError("frames must be strictly increasing")
    if frames.size < 3:
        pos = np.zeros(0, dtype=np.int64)
    else:
        # strictly increasing integers: a span of 2 over two steps means consecutive
        pos = np.flatnonzero(frames[2:] - frames[:-2] == 2) + 2
    return ResidualLayout(frames, pos)


@dataclass(frozen=True)
class _Coefficients:
    """Per-modeling-error coefficients of eP = theta_p_hat - theta_p(k) and
    eT = theta_hat - theta(k) on (P, T) = (theta_p, theta) at frames k-2, k-1, k."""

    cPP: np.ndarray   # (m, 3) eP on P0, P1, P2
    cPT0: np.ndarray  # (m,)  eP on T0 (eP does not involve T1, T2)
    cP: np.ndarray    # (m,)  eP constant
    cTP: np.ndarray   # (m, 2) eT on P0, P1
    cTT: np.ndarray   # (m, 3) eT on T0, T1, T2
    cT: np.ndarray    # (m,)  eT constant
    s1: np.ndarray
    g0: np.ndarray


def _coefficients(a: np.ndarray, layout: ResidualLayout, u_rad: np.ndarray, tau: float,
                  offsets: bool = False) -> _Coefficients:
    a, c_th, c_de = _products(a, offsets)
    tf, cvv, cvq, ctv, _, ctq, cqq, cde, _, _ = a
    k = layout.frames[layout.pos].astype(float)
    m = k.size
    dt1 = tf - (k - 1.0) * tau
    if m and not np.all(dt1 > 0):
        raise ModelError("a modeling error involves a frame at or after t_f")
    g0 = (tf - (k - 2.0) * tau) / tau          # 1 / s0
    s1 = tau / dt1
    u0 = u_rad[layout.frames[layout.pos] - 2] if m else np.zeros(0)
    alpha = 1.0 - tau * cvv
    beta = tau * ctv
    tau2 = tau * tau
    cPP = np.empty((m, 3))
    cPP[:, 0] = -s1 * alpha * (1.0 + g0)
    cPP[:, 1] = 1.0 + s1 + s1 * alpha * g0
    cPP[:, 2] = -1.0
    cPT0 = -s1 * beta
    cP = s1 * tau * c_th
    cTP = np.empty((m, 2))
    cTP[:, 0] = tau2 * cvq * (1.0 + g0)
    cTP[:, 1] = -tau2 * cvq * g0
    cTT = np.empty((m, 3))
    cTT[:, 0] = -(1.0 + tau * cqq) + tau2 * ctq
    cTT[:, 1] = 2.0 + tau * cqq
    cTT[:, 2] = -1.0
    cT = tau2 * (cde * u0 - c_de)
    return _Coefficients(cPP, cPT0, cP, cTP, cTT, cT, s1, g0)


def _check(Y, layout: ResidualLayout, u_rad, tau):
    Y = np.asarray(Y, dtype=float)
    if Y.shape != (layout.n_frames, 3):
        raise ModelError(f"Y must have shape ({layout.n_frames}, 3), got {Y.shape}")
    u_rad = np.asarray(u_rad, dtype=float).ravel()
    if layout.pos.size and u_rad.size < layout.frames[layout.pos[-1]] - 1:
        raise ModelError("u_rad does not cover every modeling error's u(k-2)")
    if not tau > 0:
        raise ModelError("tau must be positive")
    return Y, u_rad


def _weights(weights):
    w = np.ones(3) if weights is None else np.asarray(weights, dtype=float).ravel()
    if w.size != 3 or not np.all(np.isfinite(w)) or np.any(w <= 0):
        raise ModelError("weights must be three finite positive numbers")
    return w


def modeling_error(a, Y, layout: ResidualLayout, u_rad, tau_s: float, *, offsets: bool = False) -> np.ndarray:
    """Unweighted modeling errors ``E(k)``, shape ``(m, 2)`` (eq. 3)."""
    a = _params_array(a)
    Y, u_rad = _check(Y, layout, u_rad, tau_s)
    c = _coefficients(a, layout, u_rad, tau_s, offsets)
    i = layout.pos
    P = Y[:, 0] + Y[:, 1]
    T = Y[:, 1]
    eP = c.cPP[:, 0] * P[i - 2] + c.cPP[:, 1] * P[i - 1] + c.cPP[:, 2] * P[i] + c.cPT0 * T[i - 2] + c.cP
    eT = (c.cTP[:, 0] * P[i - 2] + c.cTP[:, 1] * P[i - 1]
          + c.cTT[:, 0] * T[i - 2] + c.cTT[:, 1] * T[i - 1] + c.cTT[:, 2] * T[i] + c.cT)
    return np.stack([eP - eT, eT], axis=1)


def residuals(a, Y, layout: ResidualLayout, u_rad, tau_s: float, weights=None, *,
              offsets: bool = False) -> np.ndarray:
    """Weighted residual vector (modeling errors, then ``z`` residuals)."""
    a = _params_array(a)
    w = _weights(weights)
    E = modeling_error(a, Y, layout, u_rad, tau_s, offsets=offsets)
    t = layout.frames * tau_s
    if layout.n_frames and np.any(a[I_TF] - t <= 0):
        raise ModelError("a z residual involves a frame at or after t_f")
    ez = a[I_CW] / (a[I_TF] - t) - np.asarray(Y, dtype=float)[:, 2]
    return np.concatenate([(E / w[:2]).ravel(), ez / w[2]])


def cost(a, Y, layout: ResidualLayout, u_rad, tau_s: float, weights=None, *,
         offsets: bool = False) -> float:
    """The cost ``f`` of eq. (4) (weighted when ``weights`` is given)."""
    res = residuals(a, Y, layout, u_rad, tau_s, weights, offsets=offsets)
    return float(res @ res)


def jacobian_a(a, Y, layout: ResidualLayout, u_rad, tau_s: float, weights=None, *,
               offsets: bool = False) -> np.ndarray:
    """Analytic Jacobian of :func:`residuals` w.r.t. ``a`` (``b`` when ``offsets``), ``(rows, 10)``."""
    w = _weights(weights)
    Y, u_rad = _check(Y, layout, u_rad, tau_s)
    a, c_th, c_de = _products(a, offsets)
    tf, cvv, cvq, ctv, th0, ctq, cqq, cde, d0, cw = a
    tau = tau_s
    c = _coefficients(a, layout, u_rad, tau, offsets)
    i = layout.pos
    m = i.size
    P = Y[:, 0] + Y[:, 1]
    T = Y[:, 1]
    P0, P1, T0, T1 = P[i - 2], P[i - 1], T[i - 2], T[i - 1]
    u0 = u_rad[layout.frames[i] - 2] if m else np.zeros(0)
    alpha = 1.0 - tau * cvv
    beta = tau * ctv
    tau2 = tau * tau
    v0 = (1.0 + c.g0) * P0 - c.g0 * P1
    v1 = alpha * v0 + beta * T0 - tau * c_th
    dv0_dtf = (P0 - P1) / tau
    ds1_dtf = -c.s1 * c.s1 / tau

    JP = np.zeros((m, N_PARAMS))   # d eP / d a
    JP[:, I_TF] = ds1_dtf * (P1 - v1) - c.s1 * alpha * dv0_dtf
    JP[:, I_CVV] = c.s1 * tau * v0
    if offsets:
        JP[:, I_CTV] = -c.s1 * tau * T0
        JP[:, I_TH0] = c.s1 * tau
    else:
        JP[:, I_CTV] = -c.s1 * tau * (T0 - th0)
        JP[:, I_TH0] = c.s1 * beta
    JT = np.zeros((m, N_PARAMS))   # d eT / d a
    JT[:, I_TF] = tau2 * cvq * dv0_dtf
    JT[:, I_CVQ] = tau2 * v0
    JT[:, I_CTQ] = tau2 * T0
    JT[:, I_CQQ] = tau * (T1 - T0)
    if offsets:
        JT[:, I_CDE] = tau2 * u0
        JT[:, I_D0] = -tau2 * np.ones(m)
    else:
        JT[:, I_CDE] = tau2 * (u0 - d0)
        JT[:, I_D0] = -tau2 * cde

    J = np.zeros((layout.n_rows, N_PARAMS))
    J[0:2 * m:2] = (JP - JT) / w[0]
    J[1:2 * m:2] = JT / w[1]
    dt = tf - layout.frames * tau
    J[2 * m:, I_TF] = -cw / (dt * dt) / w[2]
    J[2 * m:, I_CW] = 1.0 / dt / w[2]
    return J


def linear_form(a, layout: ResidualLayout, u_rad, tau_s: float, weights=None, *, offsets: bool = False):
    """``Q(a)`` (sparse CSR, ``rows x 3n``) and ``r(a)`` with ``residuals = Q Y - r``.

    ``Y`` is flattened row-major: column ``3 i + j`` is signal ``j`` (y1, y2, z)
    of measured frame ``i``. ``Q`` is also the Jacobian of the residual w.r.t. Y.
    """
    a = _params_array(a)
    w = _weights(weights)
    u_rad = np.asarray(u_rad, dtype=float).ravel()
    c = _coefficients(a, layout, u_rad, tau_s, offsets)
    i = layout.pos
    m = i.size
    n = layout.n_frames
    # derivative of (eP, eT) w.r.t. y1_j (= d/dP_j) and y2_j (= d/dP_j + d/dT_j)
    # for j = k-2, k-1, k
    zeros = np.zeros(m)
    dP_dP = c.cPP                                          # eP / P
    dP_dT = np.stack([c.cPT0, zeros, zeros], axis=1)       # eP / T
    dT_dP = np.stack([c.cTP[:, 0], c.cTP[:, 1], zeros], axis=1)
    dT_dT = c.cTT
    e1_y1 = (dP_dP - dT_dP) / w[0]
    e1_y2 = (dP_dP + dP_dT - dT_dP - dT_dT) / w[0]
    e2_y1 = dT_dP / w[1]
    e2_y2 = (dT_dP + dT_dT) / w[1]

    frame_pos = np.stack([i - 2, i - 1, i], axis=1)        # (m, 3)
    cols_y1 = 3 * frame_pos
    cols_y2 = 3 * frame_pos + 1
    rows_e1 = np.repeat((2 * np.arange(m))[:, None], 6, axis=1)
    rows_e2 = rows_e1 + 1
    cols6 = np.concatenate([cols_y1, cols_y2], axis=1)
    rows = np.concatenate([rows_e1.ravel(), rows_e2.ravel(), 2 * m + np.arange(n)])
    cols = np.concatenate([cols6.ravel(), cols6.ravel(), 3 * np.arange(n) + 2])
    vals = np.concatenate([np.concatenate([e1_y1, e1_y2], axis=1).ravel(),
                           np.concatenate([e2_y1, e2_y2], axis=1).ravel(),
                           np.full(n, -1.0 / w[2])])
    Q = sp.csr_matrix((vals, (rows, cols)), shape=(2 * m + n, 3 * n))
    const_e1 = (c.cP - c.cT) / w[0]
    const_e2 = c.cT / w[1]
    t = layout.frames * tau_s
    const_z = a[I_CW] / (a[I_TF] - t) / w[2]
    const = np.concatenate([np.stack([const_e1, const_e2], axis=1).ravel(), const_z])
    return Q, -const


# --------------------------------------------------------------------------
# fast paths for the windowed estimator (offset form only)
# --------------------------------------------------------------------------

class OffsetSystem:
    """Residual and Gauss-Newton normal equations in the offset form ``b`` for fixed ``Y``.

    The residual of :func:`residuals` and the normal equations of :func:`jacobian_a`
    with ``offsets=True`` (same row order and weighting), with everything that
    depends on ``Y`` only (the gathers of ``P = y1 + y2``, ``T = y2`` at
    ``k-2, k-1, k``, ``u(k-2)``, the frame times) done once at construction,
    so that an a-step's many evaluations cost a few vector operations on
    ``m + n`` entries each. ``residual(b)`` raises :class:`ModelError` where
    :func:`residuals` would (a frame at or after ``t_f``).
    """

    def __init__(self, layout: ResidualLayout, Y, u_rad, tau_s: float, weights=None):
        w = _weights(weights)
        Y, u_rad = _check(Y, layout, u_rad, tau_s)
        i = layout.pos
        self.m = m = i.size
        self.n = layout.n_frames
        self.tau = tau = float(tau_s)
        self.w = w
        P = Y[:, 0] + Y[:, 1]
        T = Y[:, 1]
        self.P0, self.P1, self.P2 = P[i - 2], P[i - 1], P[i]
        self.T0, self.T1, self.T2 = T[i - 2], T[i - 1], T[i]
        k = layout.frames[i].astype(float)
        self.km1 = (k - 1.0) * tau            # t(k-1)
        self.km2 = (k - 2.0) * tau            # t(k-2)
        self.u0 = u_rad[layout.frames[i] - 2] if m else np.zeros(0)
        self.t = layout.frames * tau
        self.z = Y[:, 2].copy()
        self.dT = self.T1 - self.T0
        self.T_lin = 2.0 * self.T1 - self.T0 - self.T2
        self.dP = self.P0 - self.P1
        self.n_rows = 2 * m + self.n
        # Jacobian columns that do not depend on b
        tau2 = tau * tau
        self._JT_const = (tau2 * self.T0, tau * self.dT, tau2 * self.u0, -tau2 * np.ones(m))

    def _common(self, b):
        tf, cvv, cvq, ctv, c_th, ctq, cqq, cde, c_de, cw = b
        tau = self.tau
        dt1 = tf - self.km1
        if self.m and not np.all(dt1 > 0):
            raise ModelError("a modeling error involves a frame at or after t_f")
        dt = tf - self.t
        if self.n and not np.all(dt > 0):
            raise ModelError("a z residual involves a frame at or after t_f")
        g0 = (tf - self.km2) / tau
        s1 = tau / dt1
        v0 = self.P0 + g0 * self.dP
        v1 = (1.0 - tau * cvv) * v0 + tau * ctv * self.T0 - tau * c_th
        return g0, s1, v0, v1, dt

    def residual(self, b) -> np.ndarray:
        b = np.asarray(b, dtype=float)
        tf, cvv, cvq, ctv, c_th, ctq, cqq, cde, c_de, cw = b
        tau = self.tau
        tau2 = tau * tau
        g0, s1, v0, v1, dt = self._common(b)
        eP = (self.P1 - self.P2) + s1 * (self.P1 - v1)
        eT = self.T_lin + tau * cqq * self.dT + tau2 * (cvq * v0 + ctq * self.T0 + cde * self.u0 - c_de)
        w = self.w
        out = np.empty(self.n_rows)
        m2 = 2 * self.m
        out[0:m2:2] = (eP - eT) / w[0]
        out[1:m2:2] = eT / w[1]
        out[m2:] = (cw / dt - self.z) / w[2]
        return out

    def _blocks(self, b):
        """The Jacobian's blocks: ``(JP - JT) / w_1``, ``JT / w_2`` (``(m, 10)`` each, the
        modeling errors' rows) and the z rows' ``t_f`` and ``C_w`` columns."""
        b = np.asarray(b, dtype=float)
        tf, cvv, cvq, ctv, c_th, ctq, cqq, cde, c_de, cw = b
        tau = self.tau
        tau2 = tau * tau
        g0, s1, v0, v1, dt = self._common(b)
        alpha = 1.0 - tau * cvv
        dv0_dtf = self.dP / tau
        m, w = self.m, self.w
        JP = np.zeros((m, N_PARAMS))
        JP[:, I_TF] = (-s1 * s1 / tau) * (self.P1 - v1) - s1 * alpha * dv0_dtf
        JP[:, I_CVV] = s1 * tau * v0
        JP[:, I_CTV] = -s1 * tau * self.T0
        JP[:, I_TH0] = s1 * tau
        JT = np.zeros((m, N_PARAMS))
        JT[:, I_TF] = tau2 * cvq * dv0_dtf
        JT[:, I_CVQ] = tau2 * v0
        JT[:, I_CTQ], JT[:, I_CQQ], JT[:, I_CDE], JT[:, I_D0] = self._JT_const
        return (JP - JT) / w[0], JT / w[1], -cw / (dt * dt) / w[2], 1.0 / dt / w[2]

    def normal_equations(self, b, r):
        """``(J' J, J' r)`` at ``b`` for the residual ``r`` (10x10 and 10), without forming ``J``.

        ``J`` is :func:`jacobian_a`'s (``offsets=True``): the same sums as ``J.T @ J``
        and ``J.T @ r`` up to rounding, the z rows (non-zero in two columns) as three sums.
        """
        J1, J2, z_tf, z_cw = self._blocks(b)
        m2 = 2 * self.m
        r1, r2, rz = r[0:m2:2], r[1:m2:2], r[m2:]
        H = J1.T @ J1 + J2.T @ J2
        g = J1.T @ r1 + J2.T @ r2
        H[I_TF, I_TF] += z_tf @ z_tf
        H[I_CW, I_CW] += z_cw @ z_cw
        cross = z_tf @ z_cw
        H[I_TF, I_CW] += cross
        H[I_CW, I_TF] += cross
        g[I_TF] += z_tf @ rz
        g[I_CW] += z_cw @ rz
        return H, g


def y_row_coefficients(b, layout: ResidualLayout, u_rad, tau_s: float, weights=None):
    """Per-modeling-error coefficients of the weighted ``(e1, e2)`` on ``y`` (offset form).

    Returns ``C`` of shape ``(m, 2, 6)`` and ``c`` of shape ``(m, 2)`` such that
    the weighted residual rows ``(e1, e2)`` of modeling error ``j`` (at layout
    position ``i = layout.pos[j]``) are ``C[j] @ v + c[j]`` with ``v = (y1, y2)
    at i-2, (y1, y2) at i-1, (y1, y2) at i`` (variable order frame-major, the
    order of a row-major ``(n, 2)`` array of ``y``). These are the entries of
    :func:`linear_form`'s ``Q`` and ``-r`` rearranged as dense blocks.
    """
    b = _params_array(b)
    w = _weights(weights)
    u_rad = np.asarray(u_rad, dtype=float).ravel()
    c = _coefficients(b, layout, u_rad, tau_s, True)
    m = layout.pos.size
    zeros = np.zeros(m)
    dP_dP = c.cPP
    dP_dT = np.stack([c.cPT0, zeros, zeros], axis=1)
    dT_dP = np.stack([c.cTP[:, 0], c.cTP[:, 1], zeros], axis=1)
    dT_dT = c.cTT
    C = np.empty((m, 2, 6))
    C[:, 0, 0::2] = (dP_dP - dT_dP) / w[0]
    C[:, 0, 1::2] = (dP_dP + dP_dT - dT_dP - dT_dT) / w[0]
    C[:, 1, 0::2] = dT_dP / w[1]
    C[:, 1, 1::2] = (dT_dP + dT_dT) / w[1]
    const = np.stack([(c.cP - c.cT) / w[0], c.cT / w[1]], axis=1)
    return C, const
