r"""Model predictive controller of §VI on the LTI transform of the reduced model.

The reduced-order model (§IV-B, eqs. 9-11), discretized as in §VI with the
frame period tau and t = k tau from the start of the run::

    x(k+1) = x(k) + tau (A(k tau) x(k) + B u(k) + D),   x = (theta_p, theta_v, theta, theta_dot)

    theta_p'   = (theta_p - theta_v) / (t_f - t)
    theta_v'   = -C_v_to_v theta_v + C_theta_to_v (theta - theta_0)
    theta'     = theta_dot
    theta_dot' = C_v_to_q theta_v + C_theta_to_q theta + C_q_to_q theta_dot
                 + C_de_to_q (u - delta_0)

``u`` is the elevator in radians (positive trailing edge down, nose down, so
``C_de_to_q < 0``). ``u(k)`` is the command applied over the frame from k to
k+1.

Derivation of the LTI transform
-------------------------------
Write ``T_k = t_f - k tau`` (time to go at frame k). The theta_p row of the
Euler step is ``theta_p(k+1) = theta_p(k) (1 + tau/T_k) - tau theta_v(k)/T_k``
and ``T_k + tau = T_{k-1}``, so::

    T_k theta_p(k+1) = T_{k-1} theta_p(k) - tau theta_v(k).

Hence ``P(k) = T_{k-1} theta_p(k)`` obeys the time-invariant
``P(k+1) = P(k) - tau theta_v(k)`` (P is about the height error over the
ground speed). With ``vartheta(k) = theta(k) - p_0`` the transformed state of
§VI is::

    x~(k) = [P(k), vartheta(k), P(k-1), vartheta(k-1)]

and it fixes the full state one frame back: ``theta_v(k-1) = (P(k-1) - P(k))/tau``
and ``theta_dot(k-1) = (vartheta(k) - vartheta(k-1))/tau``. Substituting these
into one Euler step of theta_v and theta_dot and then into
``P(k+1) = P(k) - tau theta_v(k)``, ``vartheta(k+1) = vartheta(k) + tau theta_dot(k)``::

    P(k+1)        = (2 - tau C_vv) P(k) - (1 - tau C_vv) P(k-1)
                    - tau^2 C_tv (vartheta(k-1) + p_0 - theta_0)
    vartheta(k+1) = -tau C_vq P(k) + (2 + tau C_qq) vartheta(k) + tau C_vq P(k-1)
                    + (tau^2 C_tq - 1 - tau C_qq) vartheta(k-1)
                    + tau^2 (C_tq p_0 + C_dq (u(k-1) - delta_0))

(C_vv = C_v_to_v, C_tv = C_theta_to_v, C_vq = C_v_to_q, C_tq = C_theta_to_q,
C_qq = C_q_to_q, C_dq = C_de_to_q.) The affine terms vanish, leaving the form
``x~(k+1) = A~ x~(k) + B~ (u - e~_0)`` of the paper, exactly when

* ``p_0 = theta_0`` (the only p_0 that removes the constant from the P row), and
* ``e~_0 = delta_0 - C_tq theta_0 / C_dq``, which is the paper's
  ``e~_0 = e_0 - C_tq p_0 / C_dq`` with ``e_0 = delta_0``: the elevator that
  holds theta = theta_0, theta_dot = 0 (the equilibrium input)::

    A~ = [[2 - tau C_vv,  0,             -(1 - tau C_vv),  -tau^2 C_tv               ],
          [-tau C_vq,     2 + tau C_qq,   tau C_vq,         tau^2 C_tq - 1 - tau C_qq ],
          [1,             0,              0,                0                         ],
          [0,             1,              0,                0                         ]]
    B~ = [0, tau^2 C_dq, 0, 0]'

Input timing. With the Euler discretization, theta has a relative degree of
two frames, so the input that enters the step ``x~(k) -> x~(k+1)`` is
``u(k-1)``, not ``u(k)``: the paper's ``u`` index lags ours by one frame. At
frame k the previously applied command ``u_prev = u(k-1)`` is known, so
``x~(k+1) = A~ x~(k) + B~ (u_prev - e~_0)`` is already determined.

The QP solved at frame k
------------------------
Decision variables: the H inputs ``u(k), ..., u(k+H-1)`` [rad]. In the paper's
index (u_paper(i) = u(i-1)) the cost ``sum_{i=k+1}^{k+H} (u(i) - u(i-1))^2``
and terminal constraint ``x~(k+H) = 0, u(k+H) = e~_0`` read::

    minimize    sum_{j=k}^{k+H-1} (u(j) - u(j-1))^2        with u(k-1) = u_prev
    subject to  x~(k+H) = 0,   u(k+H-1) = e~_0,   |u(j)| <= elevator_limit

``x~(k+H)`` depends on ``u(k), ..., u(k+H-2)``; ``u(k+H-1) = e~_0`` keeps
``x~`` at zero from then on. In the original coordinates the constraint says
``x(k+H-1)`` and ``x(k+H)`` are both the equilibrium
(theta_p = theta_v = theta_dot = 0, theta = theta_0). The first cost term
penalizes the move away from the command actually applied.

Condensed form: ``x~(k+H) = A~^{H-1} x~(k+1) + sum_i A~^{H-2-i} B~ (u(k+i) - e~_0)``,
so the five terminal rows are dense in u and the Hessian is tridiagonal.
Scaling: u is scaled by the limit (the solver sees [-1, 1]); the cost is in
``(du / limit)^2``; the terminal rows are expressed in degree-equivalents
(P rows divided by ``max(T_k, 1 s)`` and 1 deg, the theta and input rows by
1 deg), which are also the units of ``terminal_violation`` and of
``cfg.terminal_penalty``.

Soft terminal constraint (``cfg.terminal == "soft"``): five slacks t >= |G u - h|
(scaled rows) enter the cost as ``terminal_penalty * sum(t)``, an exact L1
penalty: when the hard problem is feasible and the penalty exceeds its
multipliers, the solution is the hard one; otherwise the violation is the
least (weighted L1) one the limits allow. The solver sees each slack scaled by
``max(1, |h_i|)``: a (mildly) unstable A~ estimate makes the terminal rows
huge, and unscaled slacks then made Clarabel report the always-feasible soft
problem PrimalInfeasible. ``"hard"`` uses equality rows and
an infeasible problem becomes a solver failure (fallback).

Horizon policy
--------------
The plan should be on the slope no later than the runway threshold, so the
horizon is shrunk to the frames left: ``H_k = min(H, floor(T_k / tau))``,
which keeps ``T_{k+H_k-1} >= tau`` (the LTV model's ``1/(t_f - t)`` stays
finite over the whole plan); ``horizon_shrink: false`` keeps ``H`` every frame
(the paper's fixed H = 150). It is not shrunk below ``min_horizon`` (default
25 frames = 0.5 s at 50 fps): below that the terminal constraint is mostly
unreachable within the limits and the plan degenerates; since A~ is constant,
the P-space prediction remains valid even past ``t_f`` (only the reading of
P as theta_p loses meaning there). ``t_f <= k tau`` (the estimate says the
threshold is passed) is treated as invalid parameters: fallback.

Failure handling: non-finite or degenerate parameters or measurements
(``C_de_to_q == 0``, ``t_f`` in the past, NaN), a solver status other than
Solved / AlmostSolved, or a non-finite solution never produce a command: the
result holds ``u_prev`` (clipped to the limits; zero deflection if u_prev
itself is not finite), ``ok = False`` and
``fallback`` names the reason. Nothing in :meth:`MPC.step` raises for
numerical trouble.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from types import MappingProxyType

import numpy as np
import scipy.sparse as sp

from harness.control import qp
from harness.config import ModelParams
from harness.errors import HarnessError, SettingsError
from harness.settings import Settings, setting

DEG = math.pi / 180.0
#: terminal modes understood by :class:`MPC`
TERMINAL_MODES = ("soft", "hard")
#: number of terminal rows: x~(k+H) (4) and u(k+H-1) (1)
N_TERMINAL = 5


@dataclass(frozen=True)
class MPCSettings(Settings):
    """Settings of the ``mpc`` controller (§VI)."""

    horizon: int = setting(150, unit="frames", lo=N_TERMINAL, hi=2000,
                           doc="MPC horizon H (shrinks to the frames left, never below 25, unless horizon_shrink is false)")
    horizon_shrink: bool = setting(True, doc="shrink the horizon to the frames left to t_f (false: H every frame, the paper)")
    terminal: str = setting("soft", choices=TERMINAL_MODES,
                            doc="'soft' (exact L1 penalty) or 'hard' terminal constraint")
    terminal_penalty: float = setting(1.0e4, lo=0, lo_open=True,
                                      doc="L1 penalty weight of the soft terminal rows (scaled units)")
    state_lag_frames: int = setting(0, unit="frames", lo=0, hi=500, doc=(
        "0: the state from the latest two output estimates (the paper); L: recovered at k - L "
        "and predicted through the model"))
    theta0_guard_deg: float = setting(0.0, unit="deg", lo=0, hi=90, doc=(
        "hold the last command while the estimate's |theta_0| exceeds this (0: no guard, the paper)"))


class MPCInputError(HarnessError, ValueError):
    """A call to :meth:`MPC.step` with the wrong shape (a programming error,
    unlike numerical trouble, which never raises)."""


def equilibrium_input(params: ModelParams) -> float:
    """Equilibrium elevator e~_0 [rad] = delta_0 - C_theta_to_q theta_0 / C_de_to_q.

    Returns NaN (never raises) when ``C_de_to_q`` is zero or a value is non-finite.
    """
    c_dq = params.C_de_to_q
    if not math.isfinite(c_dq) or c_dq == 0.0:
        return float("nan")
    return params.delta_0 - params.C_theta_to_q * params.theta_0 / c_dq


def lti_matrices(params: ModelParams, frame_period_s: float):
    """A~ (4x4), B~ (4,) and e~_0 [rad] of the transformed model (module docstring).

    Parameters
    ----------
    params : ModelParams
    frame_period_s : float
        tau [s].

    Returns
    -------
    A_t : (4, 4) ndarray
    B_t : (4,) ndarray, in rad (state units) per rad of elevator
    e0_t : float
        Equilibrium input [rad]; NaN if undefined.
    """
    tau = float(frame_period_s)
    c_vv, c_tv = params.C_v_to_v, params.C_theta_to_v
    c_vq, c_tq, c_qq = params.C_v_to_q, params.C_theta_to_q, params.C_q_to_q
    A_t = np.array(
        [
            [2.0 - tau * c_vv, 0.0, -(1.0 - tau * c_vv), -tau * tau * c_tv],
            [-tau * c_vq, 2.0 + tau * c_qq, tau * c_vq, tau * tau * c_tq - 1.0 - tau * c_qq],
            [1.0, 0.0, 0.0, 0.0],
            [0.0, 1.0, 0.0, 0.0],
        ]
    )
    B_t = np.array([0.0, tau * tau * params.C_de_to_q, 0.0, 0.0])
    return A_t, B_t, equilibrium_input(params)


def transformed_state(params: ModelParams, frame_period_s: float, k: int, theta_p, theta) -> np.ndarray:
    """x~(k) from theta_p and theta [rad] at frames (k-1, k).

    ``x~(k) = [T_{k-1} theta_p(k), theta(k) - theta_0, T_{k-2} theta_p(k-1), theta(k-1) - theta_0]``
    with ``T_j = t_f - j tau`` [s]; P components in s rad.
    """
    tau = float(frame_period_s)
    tp_prev, tp_now = float(theta_p[0]), float(theta_p[1])
    th_prev, th_now = float(theta[0]), float(theta[1])
    t_km1 = params.t_f - (k - 1) * tau
    t_km2 = params.t_f - (k - 2) * tau
    return np.array(
        [t_km1 * tp_now, th_now - params.theta_0, t_km2 * tp_prev, th_prev - params.theta_0]
    )


@dataclass(frozen=True)
class ControlResult:
    """Outcome of one :meth:`MPC.step`.

    Attributes
    ----------
    u_rad : float
        Command to apply over the next frame [rad]; ``u_prev`` held on failure.
    elevator_deg : float
        The same in degrees (positive trailing edge down).
    ok : bool
        True iff the command comes from a usable QP solution.
    status : str
        Solver status, or the reason the QP was not attempted.
    solve_ms : float
        Clarabel set-up plus solve time [ms] (0 if not attempted).
    terminal_violation : float
        Euclidean norm of the terminal-constraint residual of the plan in
        scaled (degree-equivalent) units; NaN if no plan.
    planned_u_rad : ndarray
        The planned inputs ``u(k), ..., u(k+H_k-1)`` [rad]; empty if no plan.
    fallback : str or None
        Why the command was held, None when ``ok``.
    horizon : int
        Horizon used this frame [frames] (0 if not attempted).
    step_ms : float
        Wall time of the whole step [ms].
    """

    u_rad: float
    elevator_deg: float
    ok: bool
    status: str
    solve_ms: float
    terminal_violation: float
    planned_u_rad: np.ndarray
    fallback: str | None
    horizon: int = 0
    step_ms: float = 0.0


def _new_counters() -> dict:
    return {
        "steps": 0,
        "solved": 0,
        "fallbacks": 0,
        "solver_failures": 0,
        "invalid_inputs": 0,
        "terminal_violations": 0,
        "horizon_shrunk": 0,
        "horizon_at_minimum": 0,
    }


def _soft_rows(G: np.ndarray) -> sp.csc_matrix:
    """``[[G, -I], [-G, -I]]`` (G's zeros dropped), the soft terminal rows ``|G u - h| <= slack``.

    The same CSC matrix as ``scipy.sparse.bmat`` gives (tests/unit/control/test_mpc.py), from
    one triplet conversion instead of four sparse constructions per frame.
    """
    m, n = G.shape
    r, c = np.nonzero(G)
    v = G[r, c]
    i = np.arange(m)
    rows = np.concatenate([r, r + m, i, i + m])
    cols = np.concatenate([c, c, n + i, n + i])
    vals = np.concatenate([v, -v, -np.ones(m), -np.ones(m)])
    return sp.csc_matrix((vals, (rows, cols)), shape=(2 * m, n + m))


class MPC:
    """Receding-horizon controller of §VI; one Clarabel QP per frame.

    Parameters
    ----------
    cfg : MPCSettings
        Horizon [frames], terminal mode and penalty.
    frame_period_s : float
        tau [s].
    elevator_limit_deg : float
        the command's limit about trim [deg].
    min_horizon : int, optional
        Lower bound [frames] of the shrinking horizon (module docstring).
    violation_tol : float, optional
        A frame counts as a terminal violation when ``terminal_violation``
        exceeds this (degree-equivalent units).
    settings : clarabel.DefaultSettings, optional
        Solver settings; :func:`harness.qp.default_settings` otherwise.

    Raises
    ------
    SettingsError
        For an impossible configuration (not for numerical trouble).
    """

    def __init__(
        self,
        cfg: MPCSettings,
        frame_period_s: float,
        elevator_limit_deg: float,
        *,
        min_horizon: int = 25,
        violation_tol: float = 1e-3,
        settings=None,
    ):
        problems = []
        if not (math.isfinite(elevator_limit_deg) and 0.0 < elevator_limit_deg < 90.0):
            problems.append(f"elevator_limit_deg: {elevator_limit_deg!r} must be in (0, 90)")
        if not (math.isfinite(frame_period_s) and frame_period_s > 0.0):
            problems.append(f"frame_period_s: {frame_period_s!r} must be positive")
        if not (int(min_horizon) == min_horizon and min_horizon >= N_TERMINAL):
            problems.append(f"min_horizon: {min_horizon!r} must be an integer >= {N_TERMINAL}")
        if not (math.isfinite(violation_tol) and violation_tol > 0.0):
            problems.append(f"violation_tol: {violation_tol!r} must be positive")
        if problems:
            raise SettingsError(problems)
        self.cfg = cfg
        self.tau = float(frame_period_s)
        self.horizon = int(cfg.horizon)
        self.min_horizon = min(int(min_horizon), self.horizon)
        self.limit_rad = elevator_limit_deg * DEG
        self.violation_tol = float(violation_tol)
        self.settings = settings if settings is not None else qp.default_settings()
        self.counters = _new_counters()
        self._cost_cache: dict = {}

    # ------------------------------------------------------------------ helpers
    def horizon_at(self, k: int, t_f: float) -> int:
        """Horizon [frames] used at frame k for the threshold time ``t_f`` [s]."""
        if not self.cfg.horizon_shrink:
            return self.horizon
        frames_left = math.floor((t_f - k * self.tau) / self.tau + 1e-9)
        return int(min(self.horizon, max(self.min_horizon, frames_left)))

    def _cost_hessian(self, n: int) -> sp.csc_matrix:
        """2 D'D / limit^2 for the first-difference operator D (n x n), cached per n."""
        P = self._cost_cache.get(n)
        if P is None:
            main = np.full(n, 2.0)
            main[-1] = 1.0
            off = -np.ones(n - 1)
            P = sp.diags([off, main, off], [-1, 0, 1], format="csc") * (2.0 / self.limit_rad**2)
            self._cost_cache[n] = P
        return P

    def _soft_hessian(self, n: int) -> sp.csc_matrix:
        """``block_diag(P, 0)`` over the n inputs and the terminal slacks, cached per n."""
        key = ("soft", n)
        P = self._cost_cache.get(key)
        if P is None:
            P = sp.block_diag([self._cost_hessian(n), sp.csc_matrix((N_TERMINAL, N_TERMINAL))], format="csc")
            self._cost_cache[key] = P
        return P

    def terminal_rows(self, params: ModelParams, k: int, x0: np.ndarray, u_prev: float, n: int):
        """Scaled terminal rows ``G u = h`` over the n inputs u(k..k+n-1) [rad].

        Returns
        -------
        G : (5, n) ndarray
        h : (5,) ndarray
            Rows 0-3: ``x~(k+n) = 0``; row 4: ``u(k+n-1) = e~_0``; all in
            degree-equivalent units (module docstring).
        """
        A_t, B_t, e0 = lti_matrices(params, self.tau)
        x1 = A_t @ x0 + B_t * (u_prev - e0)
        # Columns A~^{n-2-i} B~, built from the last input backwards.
        M = np.zeros((4, n))
        v = B_t.copy()
        for i in range(n - 2, -1, -1):
            M[:, i] = v
            v = A_t @ v
        free = np.linalg.matrix_power(A_t, n - 1) @ x1 - M.sum(axis=1) * e0
        G = np.zeros((N_TERMINAL, n))
        G[:4] = M
        G[4, n - 1] = 1.0
        h = np.concatenate([-free, [e0]])
        t_ref = max(params.t_f - k * self.tau, 1.0)
        w = np.array([1.0 / (t_ref * DEG), 1.0 / DEG, 1.0 / (t_ref * DEG), 1.0 / DEG, 1.0 / DEG])
        return G * w[:, None], h * w

    def qp_problem(self, n: int, G: np.ndarray, h: np.ndarray, u_prev: float):
        """The QP of one frame in :func:`harness.control.qp.solve_qp`'s terms.

        Parameters
        ----------
        n : int
            horizon [frames].
        G, h : ndarray
            the scaled terminal rows of :meth:`terminal_rows`.
        u_prev : float
            the command applied over the last frame [rad].

        Returns
        -------
        (P, q, rows) : (sparse matrix, ndarray, dict)
            ``qp.solve_qp(P, q, **rows)`` solves it: the inputs (and, ``soft``, the
            terminal slacks) with their bounds, constraint rows and scaling.
        """
        P = self._cost_hessian(n)
        q = np.zeros(n)
        q[0] = -2.0 * u_prev / self.limit_rad**2
        lim = np.full(n, self.limit_rad)
        if self.cfg.terminal == "hard":
            return P, q, {"A_eq": G, "b_eq": h, "lb": -lim, "ub": lim, "scale": lim}
        m = N_TERMINAL
        q_full = np.concatenate([q, np.full(m, self.cfg.terminal_penalty)])
        lb = np.concatenate([-lim, np.full(m, -np.inf)])
        ub = np.concatenate([lim, np.full(m, np.inf)])
        # slack magnitudes follow |h| (huge for an unstable A~ estimate)
        scale = np.concatenate([lim, np.maximum(1.0, np.abs(h))])
        return self._soft_hessian(n), q_full, {"A_in": _soft_rows(G), "b_in": np.concatenate([h, -h]),
                                               "lb": lb, "ub": ub, "scale": scale}

    def _hold(self, u_prev: float, status: str, reason: str, counter: str, t0: float, n: int = 0, solve_ms: float = 0.0) -> ControlResult:
        self.counters["fallbacks"] += 1
        self.counters[counter] += 1
        u = float(u_prev) if math.isfinite(u_prev) else 0.0
        u = min(max(u, -self.limit_rad), self.limit_rad)
        return ControlResult(
            u_rad=u,
            elevator_deg=u / DEG,
            ok=False,
            status=status,
            solve_ms=solve_ms,
            terminal_violation=float("nan"),
            planned_u_rad=np.zeros(0),
            fallback=reason,
            horizon=n,
            step_ms=(time.perf_counter() - t0) * 1e3,
        )

    # --------------------------------------------------------------------- step
    def step(self, k: int, params: ModelParams, theta_p, theta, u_prev_rad: float) -> ControlResult:
        """Compute the command for frame k.

        Parameters
        ----------
        k : int
            Index of the latest frame (t = k tau).
        params : ModelParams
            Latest parameter estimate.
        theta_p, theta : (float, float)
            Estimated theta_p and theta [rad] at frames (k-1, k).
        u_prev_rad : float
            Elevator [rad] applied over the frame from k-1 to k.

        Returns
        -------
        ControlResult
        """
        t0 = time.perf_counter()
        self.counters["steps"] += 1
        u_prev = float(u_prev_rad)

        tp_arr = np.asarray(theta_p, dtype=float).ravel()
        th_arr = np.asarray(theta, dtype=float).ravel()
        if tp_arr.size != 2 or th_arr.size != 2:
            raise MPCInputError(
                f"theta_p and theta must hold the values at frames (k-1, k); got sizes {tp_arr.size}, {th_arr.size}"
            )
        values = np.concatenate([params.as_array(), tp_arr, th_arr, [u_prev]])
        if not np.all(np.isfinite(values)):
            return self._hold(u_prev, "InvalidInput", "non-finite params, measurements or u_prev", "invalid_inputs", t0)
        if params.C_de_to_q == 0.0:
            return self._hold(u_prev, "InvalidInput", "C_de_to_q == 0: no control authority", "invalid_inputs", t0)
        if params.t_f - k * self.tau <= 0.0:
            return self._hold(u_prev, "InvalidInput", "t_f is not in the future", "invalid_inputs", t0)

        n = self.horizon_at(k, params.t_f)
        if n < self.horizon:
            self.counters["horizon_shrunk"] += 1
        if n == self.min_horizon and n < self.horizon:
            self.counters["horizon_at_minimum"] += 1

        x0 = transformed_state(params, self.tau, k, theta_p, theta)
        with np.errstate(all="ignore"):
            G, h = self.terminal_rows(params, k, x0, u_prev, n)
        if not (np.all(np.isfinite(G)) and np.all(np.isfinite(h))):
            return self._hold(u_prev, "NonFiniteInput", "terminal rows not finite (unstable or degenerate A~)", "invalid_inputs", t0, n)

        P, q, rows = self.qp_problem(n, G, h, u_prev)
        res = qp.solve_qp(P, q, **rows, settings=self.settings)
        solve_ms = res.solve_time_s * 1e3
        if not res.ok:
            return self._hold(u_prev, res.status, f"solver status {res.status}", "solver_failures", t0, n, solve_ms)

        # Interior-point iterates may sit a hair outside the box: clip.
        plan = np.clip(res.x[:n], -self.limit_rad, self.limit_rad)
        violation = float(np.linalg.norm(G @ plan - h))
        if not math.isfinite(violation):
            return self._hold(u_prev, "NonFiniteSolution", "non-finite plan", "solver_failures", t0, n, solve_ms)
        if violation > self.violation_tol:
            self.counters["terminal_violations"] += 1
        self.counters["solved"] += 1
        u = float(plan[0])
        return ControlResult(
            u_rad=u,
            elevator_deg=u / DEG,
            ok=True,
            status=res.status,
            solve_ms=solve_ms,
            terminal_violation=violation,
            planned_u_rad=plan,
            fallback=None,
            horizon=n,
            step_ms=(time.perf_counter() - t0) * 1e3,
        )


class EstimateController:
    """A controller that solves one problem per frame on the estimator's identified model.

    Each frame it takes ``theta_p`` and ``theta`` at frames ``k - 1`` and ``k``
    from the estimate (:meth:`~harness.estimation.estimator.Estimate.state_outputs`)
    and calls its solver's ``step``; a failed solve holds the last command
    (``None``). Subclasses set ``Settings``, ``log_columns`` and
    :meth:`_solver` (what their ``reset`` builds).
    """

    Settings = None
    #: the timeseries column that carries the solver's :attr:`ControlResult.terminal_violation`
    violation_column = "mpc_terminal_violation"

    def __init__(self, **settings):
        self.settings = self.Settings(**settings)
        self._mpc = None
        self._result: ControlResult | None = None
        self._counts: dict[str, int] = {}

    def _solver(self, context):
        raise NotImplementedError

    def reset(self, context) -> None:
        self._mpc = self._solver(context)
        self._result = None
        self._counts = {}

    def _count(self, key: str) -> None:
        self._counts[key] = self._counts.get(key, 0) + 1

    def step(self, obs) -> float | None:
        """The elevator [deg from trim] for the next frame, or None to hold the last one."""
        self._result = None
        state = self._solver_state(obs)
        if state is None:
            return None
        res = self._mpc.step(obs.k, obs.estimate.params, *state, math.radians(obs.elevator_deg),
                             **self._step_options(obs))
        self._result = res
        if not res.ok:
            self._count(f"mpc_{res.fallback or res.status}")
            return None
        return float(res.elevator_deg)

    def _solver_state(self, obs):
        """``(theta_p, theta)`` at frames ``k - 1`` and ``k`` for the solver, from the estimate
        (None, counted, where there is none to start from)."""
        if obs.estimate is None:
            self._count("mpc_no_estimate")
            return None
        outputs = obs.estimate.state_outputs(self.settings.state_lag_frames)
        if outputs is None:
            self._count("mpc_state_held")        # no consecutive measured pair to start from
            return None
        theta_p, theta, how = outputs
        if how == "propagated":
            self._count("mpc_state_propagated")
        return self._state(obs.k, theta_p, theta, how)

    def _state(self, k: int, theta_p, theta, how: str):
        """The outputs the solver's state is built from (a hook: these as they are)."""
        return theta_p, theta

    def _step_options(self, obs) -> dict:
        """Extra keyword arguments of the solver's ``step`` (a hook: none)."""
        return {}

    def log(self) -> dict:
        """This frame's :attr:`log_columns` (empty when the solver was not called)."""
        res = self._result
        if res is None:
            return {}
        return {"mpc_ok": int(bool(res.ok)), self.violation_column: float(res.terminal_violation)}

    def counters(self) -> dict:
        """Fallbacks by kind, for ``summary.json``."""
        out = dict(self._counts)
        for key in ("solver_failures", "invalid_inputs"):
            if self._mpc is not None and self._mpc.counters.get(key):
                out[f"mpc_{key}"] = int(self._mpc.counters[key])
        return out

    def stats(self) -> dict:
        """The solver's own counters (steps, solves, violations, ...)."""
        return {} if self._mpc is None else {k: int(v) for k, v in sorted(self._mpc.counters.items())}


class MPCController(EstimateController):
    """The ``paper_mpc`` controller (§VI, exactly the paper's): :class:`MPC` on the estimator's identified model."""

    kind = "paper_mpc"
    Settings = MPCSettings
    #: timeseries columns this controller adds, with the value on frames it did not run
    log_columns = MappingProxyType({"mpc_ok": "", "mpc_terminal_violation": float("nan")})

    def _solver(self, context) -> MPC:
        return MPC(self.settings, context.frame_period_s, context.elevator_limit_deg)

    def step(self, obs) -> float | None:
        """:meth:`EstimateController.step`, unless ``theta0_guard_deg`` finds the estimate's
        equilibrium pitch implausible: theta_0 = (C_theta_to_v theta_0) / C_theta_to_v runs off
        as C_theta_to_v crosses zero, and the plan toward it is full deflection."""
        guard = self.settings.theta0_guard_deg
        if guard > 0 and obs.estimate is not None and obs.estimate.params is not None:
            if not abs(obs.estimate.params.theta_0) <= math.radians(guard):
                self._result = None
                self._count("mpc_implausible_theta0")
                return None
        return super().step(obs)
