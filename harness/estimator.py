"""Parameter and output estimation from quantized measurements (§II, §VII).

Three estimators share one cost, the ``f`` of eq. (4) built by
:mod:`harness.model`, and differ in what they minimize it over:

``quantized`` (§II)
    For every new frame, ``cfg.iterations`` alternations of the *a-step*
    (``Y`` fixed: ``scipy.optimize.least_squares`` over ``a`` with the
    analytic Jacobian, warm-started) and the *Y-step* (``a`` fixed: a
    box-constrained least-squares QP over ``Y`` inside the measured intervals,
    solved by Clarabel through :mod:`harness.qp`). ``Y`` of a new frame starts
    at its interval centre.
``basic`` (§VII's comparison)
    The a-step alone with ``Y`` at the interval centres.
``oracle``
    The a-step alone with the true, unquantized ``y`` and ``z``.

Safety: a QP whose status is not Solved/AlmostSolved, a failed a-step, or a
non-finite result never feeds downstream: the last estimate is kept, the event
is counted in :attr:`Estimate.fallbacks` by kind, and estimation goes on. A
step that would increase ``f`` is not taken either (the paper's assumption 2
holds exactly, not just up to solver tolerance); that is reported in
:attr:`Estimate.status` but is not a failure.

Weighting (``cfg.weighting``)
-----------------------------
The residual mixes radians (``y``, ~1e-3 per pixel) and pixels (``z``).
``"interval"`` divides each residual row by the typical interval width of
its signal (``e1`` by that of ``y1``, ``e2`` by ``y2``, ``z`` by ``z``): the
median width over the frames recorded before ``start_s``, frozen from then on
so that ``f`` stays one function during the run. A residual of one quantization
step then costs about 1 whatever its unit. ``"none"`` is the paper's
unweighted sum, under which the pixel residuals outweigh the radian ones by
~1e6 and ``t_f``, ``C_w`` are fixed by ``z`` alone. The QP always scales each
``y`` variable by its own interval width (:func:`harness.qp.solve_qp`
``scale``) so that the solver sees boxes of width 1; under ``"none"`` the
Y-step's objective is also multiplied by a constant (which does not move the
minimizer, see ``_y_step``) to bring it to order 1 for Clarabel's tolerances.

Y-step structure
----------------
``z`` enters only its own residual row ``C_w/(t_f - t) - z``, so its part of
the QP is separable and solved exactly in closed form (the clipped model
value); the QP proper is over the ``2 n`` ``y`` variables. Variables that no
modeling error involves (isolated frames around gaps) and degenerate intervals
are held fixed.

Window (``cfg.window``)
-----------------------
``"all"``: every measured frame (the paper's reference; exact). An integer
``N``: the last ``N`` measured frames. When a frame leaves, the residual rows
that involve it (its ``z`` row and the modeling error that starts at it) are
folded into a Gaussian prior on ``a`` by Gauss-Newton linearization at the
current estimate (information form: ``H += J'J``, ``g += J'(J a - r)``),
the arrival cost ``||R (b - b_prior)||^2`` with ``R'R = H`` joins the a-step.
The ``Y`` of departed frames is frozen at its last estimate.

Initialization (``cfg.initial`` is None)
----------------------------------------
At ``start_s``, from the data recorded so far (never from the truth):
``t_f`` and ``C_w`` from a line fit of ``1/z`` (interval centres) against
``t`` (``1/z = (t_f - t)/C_w``); ``theta_0`` = mean pitch (``y2`` centres);
``delta_0`` = mean elevator applied; the rest from a generic prior for a
statically stable light aircraft on approach: ``C_v_to_v = C_theta_to_v = 1``
[1/s], ``C_v_to_q = 0``, ``C_theta_to_q = -10`` [1/s^2], ``C_q_to_q = -3``
[1/s], ``C_de_to_q = -10`` [1/s^2]. The first a-step moves all of them (for
fixed ``t_f`` the cost is a linear least-squares problem in a
re-parametrization of the others, so the prior only seeds the solver).

The a-step works in the offset form ``b`` of :mod:`harness.model` (``C_theta_to_v
theta_0`` and ``C_de_to_q delta_0`` as variables), in which the residual is
linear in everything but ``t_f``: in the original parameters the basic
estimator's ``C_theta_to_v -> 0`` drove ``theta_0`` to infinity and trapped
the solver on a rank-deficient Jacobian. ``t_f`` is bounded below by the
time of the last frame plus two frame periods.

Before ``start_s`` :meth:`Estimator.step` only records data and returns an
Estimate with ``ok=False`` and ``params=None``.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Mapping

import numpy as np
import scipy.linalg as sla
from scipy.optimize import least_squares

from . import model as M
from . import qp
from .config import EstimatorConfig, ModelParams
from .errors import HarnessError
from .measurement import OutputIntervals, OutputTruth

KINDS = ("quantized", "basic", "oracle")
WEIGHTINGS = ("interval", "none")
#: smallest window that leaves modeling errors to fit 10 parameters
MIN_WINDOW = 12
#: least frames before the first a-step (t_f/C_w line fit, some modeling errors)
MIN_FRAMES = 8


class EstimatorInputError(HarnessError, ValueError):
    """The estimator was called out of order or with unusable inputs."""


@dataclass(frozen=True)
class Estimate:
    """What the estimator reports after each frame.

    Attributes
    ----------
    k : int
        frame index of the call.
    ok : bool
        ``params`` is a usable estimate (False before ``start_s`` and until
        enough frames have been measured).
    params : ModelParams or None
        the current parameter estimate; None while ``ok`` is False.
    y_hat : (2, 3) read-only array or None
        estimated ``(y1 [rad], y2 [rad], z [px])`` at the frames
        ``y_hat_frames`` (the latest two measured frames, oldest first;
        ``theta_p = y1 + y2``, ``theta = y2``). Interval centres before
        estimation starts; None before two frames were measured.
    y_hat_frames : tuple of int
        frame indices of the rows of ``y_hat``.
    cost : float
        ``f`` (weighted as configured, arrival cost included) after this call;
        NaN while not estimating.
    iterations : int
        alternations (a-step + Y-step) done in this call (a-steps for
        ``basic`` / ``oracle``).
    status : tuple of str
        one entry per sub-step, e.g. ``"a:ok"``, ``"y:Solved"``,
        ``"y:kept"`` (a step that would not decrease ``f``), ``"collecting"``.
    a_step_ms, y_step_ms : float
        wall time of this call's a-steps / Y-steps.
    fallbacks : mapping str -> int
        cumulative count of failures by kind (``a_step_failed``,
        ``a_step_nonfinite``, ``y_step_<ClarabelStatus>``, ``bad_intervals``).
    n_frames : int
        measured frames in the cost (the window).
    """

    k: int
    ok: bool
    params: ModelParams | None
    y_hat: np.ndarray | None
    y_hat_frames: tuple
    cost: float
    iterations: int
    status: tuple
    a_step_ms: float
    y_step_ms: float
    fallbacks: Mapping[str, int] = field(default_factory=dict)
    n_frames: int = 0


class _Store:
    """Growable per-measured-frame arrays (amortized O(1) append)."""

    def __init__(self, capacity=512):
        self.n = 0
        self.frames = np.zeros(capacity, dtype=np.int64)
        self.lo = np.zeros((capacity, 3))
        self.hi = np.zeros((capacity, 3))
        self.Y = np.zeros((capacity, 3))
        self.truth = np.full((capacity, 3), np.nan)

    def append(self, k, lo, hi, truth):
        if self.n == self.frames.size:
            grow = self.frames.size
            self.frames = np.concatenate([self.frames, np.zeros(grow, dtype=np.int64)])
            self.lo = np.vstack([self.lo, np.zeros((grow, 3))])
            self.hi = np.vstack([self.hi, np.zeros((grow, 3))])
            self.Y = np.vstack([self.Y, np.zeros((grow, 3))])
            self.truth = np.vstack([self.truth, np.full((grow, 3), np.nan)])
        i = self.n
        self.frames[i] = k
        self.lo[i] = lo
        self.hi[i] = hi
        self.Y[i] = 0.5 * (lo + hi)
        if truth is not None:
            self.truth[i] = truth
        self.n += 1


def _interval_arrays(iv: OutputIntervals):
    lo = np.array([iv.y1_lo, iv.y2_lo, iv.z_lo], dtype=float)
    hi = np.array([iv.y1_hi, iv.y2_hi, iv.z_hi], dtype=float)
    return lo, hi


class Estimator:
    """Online estimator of the model parameters and outputs (see the module docstring).

    Parameters
    ----------
    cfg : EstimatorConfig
    frame_period_s : float
        camera frame period ``tau`` [s]; frame ``k`` is at ``t = k tau``.
    """

    def __init__(self, cfg: EstimatorConfig, frame_period_s: float):
        problems = []
        if cfg.kind not in KINDS:
            problems.append(f"estimator.kind {cfg.kind!r} is not one of {KINDS}")
        if cfg.weighting not in WEIGHTINGS:
            problems.append(f"estimator.weighting {cfg.weighting!r} is not one of {WEIGHTINGS}")
        if cfg.observability_index != M.OBSERVABILITY_INDEX:
            problems.append(f"estimator.observability_index must be {M.OBSERVABILITY_INDEX} for this model")
        if not (isinstance(cfg.iterations, int) and cfg.iterations >= 1):
            problems.append(f"estimator.iterations {cfg.iterations!r} must be an integer >= 1")
        window = cfg.window
        if window != "all":
            if isinstance(window, bool) or not isinstance(window, int) or window < MIN_WINDOW:
                problems.append(f"estimator.window {window!r} must be 'all' or an integer >= {MIN_WINDOW}")
        if not (math.isfinite(frame_period_s) and frame_period_s > 0):
            problems.append(f"frame period {frame_period_s!r} must be positive")
        if problems:
            raise EstimatorInputError("; ".join(problems))
        self.cfg = cfg
        self.tau = float(frame_period_s)
        self.window = None if window == "all" else int(window)
        #: per-departed-frame discount of the arrival cost (see the module docstring)
        self.forgetting = 1.0
        self._store = _Store()
        self._u = np.zeros(1024)
        self._last_k = -1
        self._b = None                   # estimate in offset form (see harness.model)
        self._a_out = None               # the same in ModelParams order
        self._weights = None
        self._i0 = 0                     # first stored position in the window
        self._H = np.zeros((M.N_PARAMS, M.N_PARAMS))
        self._g = np.zeros(M.N_PARAMS)
        self._R = None                   # arrival-cost factor, R'R = H
        self._b_prior = None
        self._fallbacks: dict[str, int] = {}
        self._cost = float("nan")

    # ------------------------------------------------------------------
    # public
    # ------------------------------------------------------------------

    @property
    def weights(self):
        """Residual weights ``(w_y1 [rad], w_y2 [rad], w_z [px])``; None before start."""
        return None if self._weights is None else tuple(self._weights)

    @property
    def frames(self) -> np.ndarray:
        """Frame indices of every measured frame so far."""
        return self._store.frames[:self._store.n].copy()

    @property
    def Y(self) -> np.ndarray:
        """Current ``(y1, y2, z)`` estimate of every measured frame (frozen outside the window)."""
        return self._store.Y[:self._store.n].copy()

    def step(self, k: int, intervals: OutputIntervals | None, u_prev_rad: float,
             truth: OutputTruth | None = None) -> Estimate:
        """Take frame ``k``'s measurement and update the estimate.

        Parameters
        ----------
        k : int
            frame index, 0, 1, 2, ... with no gaps (a frame without a
            detection is a call with ``intervals=None``).
        intervals : OutputIntervals or None
            bounds on ``(y1, y2, z)`` at frame ``k``; None = not detected.
        u_prev_rad : float
            elevator [rad] applied over frame ``k-1 -> k`` (ignored at k = 0).
        truth : OutputTruth or None
            true outputs at frame ``k``; required by ``oracle`` with every
            measured frame, ignored otherwise.
        """
        if k != self._last_k + 1:
            raise EstimatorInputError(f"frame {k} follows frame {self._last_k}: calls must be consecutive")
        self._last_k = k
        if k >= 1:
            if not math.isfinite(u_prev_rad):
                raise EstimatorInputError(f"u_prev_rad {u_prev_rad!r} is not finite")
            if k - 1 >= self._u.size:
                self._u = np.concatenate([self._u, np.zeros(self._u.size)])
            self._u[k - 1] = u_prev_rad
        status = []
        if intervals is not None:
            lo, hi = _interval_arrays(intervals)
            if not (np.all(np.isfinite(lo)) and np.all(np.isfinite(hi)) and np.all(lo <= hi)):
                self._count("bad_intervals")
                status.append("bad_intervals")
            else:
                tr = None
                if self.cfg.kind == "oracle":
                    if truth is None:
                        raise EstimatorInputError("the oracle estimator needs the truth of every measured frame")
                    tr = np.array([truth.y1, truth.y2, truth.z], dtype=float)
                    if not np.all(np.isfinite(tr)):
                        raise EstimatorInputError(f"non-finite truth at frame {k}")
                self._store.append(k, lo, hi, tr)
                if tr is not None:
                    self._store.Y[self._store.n - 1] = tr

        t = k * self.tau
        if t < self.cfg.start_s - 1e-9:
            return self._report(k, False, status + ["collecting"], 0, 0.0, 0.0)
        if self._b is None:
            if not self._initialize():
                return self._report(k, False, status + ["waiting_for_data"], 0, 0.0, 0.0)
        if intervals is None or status:
            # nothing new to fit; the estimate stands
            return self._report(k, True, status + ["no_new_frame"], 0, 0.0, 0.0)

        self._slide_window()
        a_ms = y_ms = 0.0
        iters = 1 if self.cfg.kind in ("basic", "oracle") else self.cfg.iterations
        for _ in range(iters):
            t0 = time.perf_counter()
            status.append(self._a_step())
            a_ms += 1e3 * (time.perf_counter() - t0)
            if self.cfg.kind == "quantized":
                t0 = time.perf_counter()
                status.append(self._y_step())
                y_ms += 1e3 * (time.perf_counter() - t0)
        return self._report(k, True, status, iters, a_ms, y_ms)

    def cost(self, a=None) -> float:
        """``f`` of the current window (arrival cost included) at ``a`` (default: the estimate)."""
        b = self._b if a is None else M.to_offset_form(a)
        return self._full_cost(b, self._win_Y())

    # ------------------------------------------------------------------
    # internals
    # ------------------------------------------------------------------

    def _count(self, kind):
        self._fallbacks[kind] = self._fallbacks.get(kind, 0) + 1

    def _report(self, k, estimating, status, iters, a_ms, y_ms) -> Estimate:
        st = self._store
        if st.n >= 2:
            y_hat = st.Y[st.n - 2:st.n].copy()
            y_hat.setflags(write=False)
            frames = (int(st.frames[st.n - 2]), int(st.frames[st.n - 1]))
        else:
            y_hat, frames = None, ()
        ok = estimating and self._b is not None
        if ok:
            self._cost = self._full_cost(self._b, self._win_Y())
            self._a_out = M.from_offset_form(self._b, fallback=self._a_out)
        return Estimate(
            k=k, ok=ok,
            params=ModelParams.from_array(self._a_out) if ok else None,
            y_hat=y_hat, y_hat_frames=frames,
            cost=self._cost if ok else float("nan"),
            iterations=iters, status=tuple(status),
            a_step_ms=a_ms, y_step_ms=y_ms,
            fallbacks=MappingProxyType(dict(self._fallbacks)),
            n_frames=st.n - self._i0,
        )

    def _initialize(self) -> bool:
        st = self._store
        n = st.n
        if n < MIN_FRAMES or M.build_layout(st.frames[:n]).pos.size < 2:
            return False
        lo, hi = st.lo[:n], st.hi[:n]
        centre = 0.5 * (lo + hi)
        width = np.median(hi - lo, axis=0)
        if self.cfg.weighting == "interval":
            # a degenerate typical width (exact data) falls back to a unit weight
            self._weights = np.where(width > 0, width, 1.0)
        else:
            self._weights = np.ones(3)
        if self.cfg.initial is not None:
            a = self.cfg.initial.as_array()
        else:
            a = self._data_driven_guess(centre)
        t_last = st.frames[n - 1] * self.tau
        if not (np.all(np.isfinite(a)) and a[M.I_TF] > t_last + 2 * self.tau):
            raise EstimatorInputError(f"initial parameters {a} are unusable (t_f must exceed t = {t_last})")
        self._a_out = a
        self._b = M.to_offset_form(a)
        return True

    def _data_driven_guess(self, centre) -> np.ndarray:
        st = self._store
        n = st.n
        t = st.frames[:n] * self.tau
        z = centre[:, 2]
        t_last = t[-1]
        good = z > 0
        tf = cw = float("nan")
        if np.count_nonzero(good) >= 2 and np.ptp(t[good]) > 0:
            beta, alpha = np.polyfit(t[good], 1.0 / z[good], 1)
            if beta < 0:
                cw = -1.0 / beta
                tf = alpha * cw
        if not (math.isfinite(tf) and tf > t_last + 1.0):
            # no usable trend: assume 5 s to go at the last width
            tf = t_last + 5.0
            cw = float(z[good][-1]) * 5.0 if np.any(good) else 1.0
        k_last = st.frames[n - 1]
        u_mean = float(np.mean(self._u[:max(k_last, 1)]))
        a = np.array([tf, 1.0, 0.0, 1.0, float(np.mean(centre[:, 1])), -10.0, -3.0, -10.0, u_mean, cw])
        return a

    def _win(self):
        st = self._store
        return slice(self._i0, st.n)

    def _win_Y(self):
        return self._store.Y[self._win()]

    def _layout(self):
        return M.build_layout(self._store.frames[self._win()])

    def _t_f_lower(self):
        return self._store.frames[self._store.n - 1] * self.tau + 2 * self.tau

    def _full_cost(self, a, Y) -> float:
        try:
            res = M.residuals(a, Y, self._layout(), self._u, self.tau, self._weights, offsets=True)
        except M.ModelError:
            return float("inf")
        f = float(res @ res)
        if self._R is not None:
            p = self._R @ (a - self._b_prior)
            f += float(p @ p)
        return f

    def _slide_window(self):
        if self.window is None:
            return
        st = self._store
        new_i0 = max(0, st.n - self.window)
        if new_i0 <= self._i0:
            return
        old_i0 = self._i0
        n_leave = new_i0 - old_i0
        # leaving rows: the z rows of the leaving frames and the modeling errors
        # that start at them (those need the next two frames as well)
        sl = slice(old_i0, min(new_i0 + 2, st.n))
        lay = M.build_layout(st.frames[sl])
        Y = st.Y[sl]
        w = self._weights
        try:
            res = M.residuals(self._b, Y, lay, self._u, self.tau, w, offsets=True)
            J = M.jacobian_a(self._b, Y, lay, self._u, self.tau, w, offsets=True)
        except M.ModelError:
            self._count("arrival_cost_failed")
            self._i0 = new_i0
            return
        m = lay.pos.size
        rows_model = np.flatnonzero(lay.pos - 2 < n_leave)
        rows = np.concatenate([2 * rows_model, 2 * rows_model + 1, 2 * m + np.arange(n_leave)])
        res, J = res[rows], J[rows]
        if not (np.all(np.isfinite(res)) and np.all(np.isfinite(J))):
            self._count("arrival_cost_nonfinite")
            self._i0 = new_i0
            return
        lam = self.forgetting ** n_leave
        self._H = lam * self._H + J.T @ J
        self._g = lam * self._g + J.T @ (J @ self._b - res)
        # prior mean and square-root factor from the information form; the
        # pseudo-inverse keeps directions the departed data did not inform free
        evals, evecs = np.linalg.eigh(self._H)
        tol = evals.max() * 1e-12 if evals.max() > 0 else 0.0
        keep = evals > tol
        inv = (evecs[:, keep] / evals[keep]) @ evecs[:, keep].T
        self._b_prior = inv @ self._g
        # in the uninformed directions keep the prior at the current estimate
        # (their R rows are zero, so the value does not matter for the cost)
        self._R = (np.sqrt(evals[keep])[:, None] * evecs[:, keep].T)
        self._i0 = new_i0

    def _a_step(self) -> str:
        lay = self._layout()
        Y = self._win_Y()
        u, tau, w = self._u, self.tau, self._weights
        R, ap = self._R, self._b_prior
        lb = np.full(M.N_PARAMS, -np.inf)
        lb[M.I_TF] = self._t_f_lower()
        ub = np.full(M.N_PARAMS, np.inf)
        a_old = self._b
        a0 = a_old.copy()
        if a0[M.I_TF] <= lb[M.I_TF]:
            a0[M.I_TF] = lb[M.I_TF] + self.tau
        f_old = self._full_cost(a_old, Y)

        def fun(a):
            r = M.residuals(a, Y, lay, u, tau, w, offsets=True)
            if R is not None:
                r = np.concatenate([r, R @ (a - ap)])
            return r

        def jac(a):
            J = M.jacobian_a(a, Y, lay, u, tau, w, offsets=True)
            if R is not None:
                J = np.vstack([J, R])
            return J

        try:
            sol = least_squares(fun, a0, jac=jac, bounds=(lb, ub), method="trf", x_scale="jac",
                                ftol=1e-10, xtol=1e-10, gtol=1e-10, max_nfev=50)
        except (M.ModelError, ValueError, np.linalg.LinAlgError, FloatingPointError) as exc:
            self._count("a_step_failed")
            return f"a:failed({type(exc).__name__})"
        if sol.status < 0:
            self._count("a_step_failed")
            return f"a:failed(status {sol.status})"
        if not (np.all(np.isfinite(sol.x)) and math.isfinite(sol.cost)):
            self._count("a_step_nonfinite")
            return "a:nonfinite"
        f_new = 2.0 * float(sol.cost)
        if f_new > f_old:
            # least_squares returns its best point, so this only happens when
            # the warm start had to be moved off the t_f bound
            return "a:kept"
        self._b = np.asarray(sol.x, dtype=float)
        return "a:ok"

    def _y_step(self) -> str:
        st = self._store
        win = self._win()
        lay = self._layout()
        Y_old = st.Y[win]
        lo, hi = st.lo[win], st.hi[win]
        a = self._b
        try:
            Q, r = M.linear_form(a, lay, self._u, self.tau, self._weights, offsets=True)
        except M.ModelError:
            self._count("y_step_model_error")
            return "y:model_error"
        n = lay.n_frames
        me = lay.n_model_rows
        # z: separable, exact closed form
        z_new = np.clip(a[M.I_CW] / (a[M.I_TF] - lay.frames * self.tau), lo[:, 2], hi[:, 2])
        # y: box-constrained least squares over the variables some modeling error involves
        Qc = Q[:me].tocsc()
        ycols = np.flatnonzero(np.arange(3 * n) % 3 != 2)
        Qy = Qc[:, ycols]
        y_old = Y_old[:, :2].ravel()
        ylo, yhi = lo[:, :2].ravel(), hi[:, :2].ravel()
        width = yhi - ylo
        used = np.diff(Qy.indptr) > 0
        free = used & (width > 1e-12 * np.maximum(1.0, np.abs(ylo)))
        y_new = y_old.copy()
        status = "y:empty"
        if np.any(free):
            # solve for the move d = y - y_old: the QP's objective is then
            # f_y(y) - f_y(y_old) instead of f_y - ||r||^2, and dividing by
            # sqrt(f_y(y_old)) makes it order 1, so Clarabel's absolute and
            # relative gap tolerances both mean ~1e-8 of f (neither moves the
            # minimizer)
            rhs = r[:me] - Qy @ y_old
            f_y = float(rhs @ rhs)
            if not f_y > 0:
                return "y:optimal"
            g = 1.0 / math.sqrt(f_y)
            Qf = Qy[:, free]
            y0 = y_old[free]
            res = qp.least_squares_qp(Qf * g, rhs * g, lb=ylo[free] - y0, ub=yhi[free] - y0,
                                      scale=width[free])
            if not res.ok:
                self._count(f"y_step_{res.status}")
                return f"y:{res.status}"
            y_new[free] = np.clip(y0 + res.x, ylo[free], yhi[free])
            status = f"y:{res.status}"
        Y_new = np.column_stack([y_new.reshape(n, 2), z_new])
        if not np.all(np.isfinite(Y_new)):
            self._count("y_step_nonfinite")
            return "y:nonfinite"
        if self._full_cost(a, Y_new) > self._full_cost(a, Y_old):
            # interior-point tolerance near the optimum: keep the better point
            return "y:kept"
        st.Y[win] = Y_new
        return status
