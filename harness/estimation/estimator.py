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
``prior``
    No online estimation of the dynamics: the aircraft's offline-identified model, with
    only ``t_f`` and ``C_w`` fitted to the interval centres.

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
``"all"``: every measured frame in both steps (the paper's reference; exact,
unchanged). An integer ``W``: a bounded-cost approximation of the same
minimization. The cost ``f`` keeps every frame's residual (:attr:`Estimate.cost`,
:meth:`Estimator.cost` and ``n_frames`` are over all frames) and:

* the a-step fits ``b`` to every frame, by one damped Gauss-Newton step on the
  10x10 normal equations (:func:`gauss_newton`, :class:`harness.model.OffsetSystem`:
  a few vector operations on O(N) entries, no SciPy least_squares overhead;
  the next a-step goes on from it, see :data:`A_ALTERNATING_ITER`);
* up to ``2 W`` measured frames the Y-step is one block of every frame (the
  full batch's own Y-step, so the two estimators agree there to solver
  tolerance, tested: the
  first seconds decide which local minimum the alternation settles in, and
  a window from the first frame on sent it to a wrong-signed ``C_de_to_q``
  in a JSBSim run at 7.5 m/s headwind that the full batch flew); its QP is
  no larger than the two ``W``-frame blocks that follow;
* beyond that the Y-step re-optimizes the ``y`` of the last ``W`` frames, then of one
  ``W``-frame block of older frames that cycles through the history (each an
  exact block minimization with every other ``y`` held, so ``f`` never
  increases); ``z`` of every frame in closed form. Every other sweep of the
  history starts half a block later, so that no block boundary stays put: the
  ``y`` are coupled along the whole run (a modeling error is a second-order
  recursion in them, and the Y-step's ``P`` has condition numbers of 1e11 and
  more), and block coordinate descent with fixed boundaries converged
  measurably slower. The QP of a block is built
  as dense per-row blocks (:func:`harness.model.y_row_coefficients`) summed into a
  fixed banded pattern with numpy, and solved by a :class:`harness.qp.ReusableQP`
  that Clarabel updates in place (one set-up per block size).

Holding the older ``y`` fixed for good (without the cycling block) biased the
a-step badly: ``y`` fitted under the early, poor estimates stayed in the cost
(scripts/bench_estimator.py, 500 m: f 40x the full batch's, C_v_to_v -80 %).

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
import dataclasses
from dataclasses import dataclass
from types import MappingProxyType, SimpleNamespace

import clarabel
import numpy as np
import scipy.sparse as sp
from scipy.optimize import least_squares

from harness.estimation import model as M
from harness.control import qp
from harness.config import ModelParams
from harness.errors import HarnessError
from harness.settings import Settings, describe, setting
from harness.vision.measurement import OutputIntervals, OutputTruth
from harness.interfaces import Estimate  # noqa: F401  (the contract's type)

WEIGHTINGS = ("interval", "none")
#: smallest window [frames] that leaves modeling errors to fit the 10 parameters
MIN_WINDOW = 12
#: least frames before the first a-step (t_f/C_w line fit, some modeling errors)
MIN_FRAMES = 8


class EstimatorInputError(HarnessError, ValueError):
    """The estimator was called out of order or with unusable inputs."""


@dataclass(frozen=True)
class EstimatorSettings(Settings):
    """Settings of the built-in estimators (``basic`` and ``oracle`` do one a-step
    per frame, whatever ``iterations``)."""

    iterations: int = setting(2, lo=1, hi=100, doc="alternating iterations per new frame")
    observability_index: int = setting(2, lo=2, hi=2, doc="r of eq. (3) (2 for this model)")
    window: object = setting("all", unit="frames", doc=(
        f"'all' (full batch, the paper) or a window length W >= {MIN_WINDOW} (bounded per-frame cost)"))
    weighting: str = setting("interval", choices=WEIGHTINGS,
                             doc="'interval' (residuals weighted by interval widths) or 'none' (the paper's sum)")
    initial: ModelParams | None = setting(None, doc="initial parameter guess (mapping), else data-driven")

    def problems(self) -> list[str]:
        w = self.window
        if not (w == "all" or (isinstance(w, int) and not isinstance(w, bool) and w >= MIN_WINDOW)):
            return [f"window: expected 'all' or an integer >= {MIN_WINDOW} frames, got {describe(w)}"]
        return []




def predict_state_outputs(frames: np.ndarray, Y: np.ndarray, u: np.ndarray, tau: float, k: int,
                          params: ModelParams, lag: int | None = None):
    """``theta_p`` and ``theta`` at ``k - 1`` and ``k`` predicted through the model.

    The state is recovered at a pair of consecutive measured frames ``(j0, j0 + 1)`` of
    ``frames`` (increasing, with output estimates ``Y``): with ``lag``, the largest
    ``L <= lag`` with ``j0 = k - L``; without, the latest pair with ``j0 + 1 <= k``; then
    stepped to ``k`` with the elevator inputs ``u[j]`` [rad] (applied over ``j -> j + 1``).
    None if there is no such pair or the model cannot be evaluated (``t_f`` passed).
    """
    if lag is not None:
        for L in range(lag, 1, -1):
            j0 = k - L
            i = int(np.searchsorted(frames, j0))
            if i + 1 < frames.size and frames[i] == j0 and frames[i + 1] == j0 + 1:
                break
        else:
            return None
    else:
        pairs = np.flatnonzero((frames[1:] == frames[:-1] + 1) & (frames[1:] <= k))
        if not pairs.size:
            return None
        i = int(pairs[-1])
        j0 = int(frames[i])
    try:
        x = M.recover_state(params, Y[i, :2], Y[i + 1, :2], j0, tau)
        prev = x
        for j in range(j0, k):
            prev = x
            x = M.step_state(x, u[j], params, j, tau)
    except M.ModelError:        # t_f passed
        return None
    if not (np.all(np.isfinite(x)) and np.all(np.isfinite(prev))):
        return None
    return (float(prev[0]), float(x[0])), (float(prev[2]), float(x[2]))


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

    Constructed from the ``estimator`` section's settings
    (:class:`EstimatorSettings`) as keyword arguments; :meth:`reset` starts a
    run. This class is ``quantized``; :class:`BasicEstimator` and
    :class:`OracleEstimator` are the comparisons.
    """

    #: the name this class is registered under (harness.registry)
    kind = "quantized"
    #: alternate a-steps with Y-steps (False: the a-step alone on fixed outputs)
    alternating = True
    #: receives the true outputs (the oracle comparison only)
    needs_truth = False
    Settings = EstimatorSettings

    def __init__(self, **settings):
        self.cfg = EstimatorSettings(**settings)
        self.window = None if self.cfg.window == "all" else int(self.cfg.window)
        self.tau = None
        self.start_s = None

    def reset(self, context) -> None:
        """Start a run: the frame period and the estimation start time from ``context``."""
        tau = float(context.frame_period_s)
        if not (math.isfinite(tau) and tau > 0):
            raise EstimatorInputError(f"frame period {tau!r} must be positive")
        self.tau = tau
        self.start_s = float(context.estimator_start_s)
        self._steps = FullBatchSteps(self) if self.window is None else WindowedSteps(self, self.window)
        self._store = _Store()
        self._u = np.zeros(1024)
        self._last_k = -1
        #: the calls deferred to the next fit (estimator.period_frames), in frame order
        self._deferred: list[tuple] = []
        self._b = None                   # estimate in offset form (see harness.estimation.model)
        self._a_out = None               # the same in ModelParams order
        self._weights = None
        self._layout_cache = (-1, None)
        #: per-run counters of the windowed path (solver set-ups, a-step iterations)
        self.stats = {"qp_setups": 0, "a_iterations": 0, "a_steps": 0,
                      "y_solves": 0, "y_ipm_iterations": 0}
        self._fallbacks: dict[str, int] = {}
        self._cost = float("nan")
        self._qp_s = 0.0                 # this call's time inside Clarabel (Estimate.y_qp_ms)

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
        """Current ``(y1, y2, z)`` estimate of every measured frame."""
        return self._store.Y[:self._store.n].copy()

    def step(self, k: int, intervals: OutputIntervals | None, u_prev_rad: float,
             truth: OutputTruth | None = None, fit: bool = True) -> Estimate:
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
        fit : bool
            False: take the measurement and defer its processing to the next call with
            ``fit=True`` (the estimator's own clock, :mod:`harness.estimation.schedule`); the
            estimate is not ``ok``. That call processes every deferred frame in order, exactly
            as if each had been fitted in its own frame, and then its own: the estimate it
            gives at frame ``k`` is, bit for bit, the one fitting every frame gives at ``k``.
            The work is replayed, not merged, because the alternation's result depends on the
            order it sees the frames in (merged fits of five frames at once, with five frames'
            iterations, left the parameters 2-4 times further from the truth on synthetic
            flights).
        """
        if k != self._last_k + 1:
            raise EstimatorInputError(f"frame {k} follows frame {self._last_k}: calls must be consecutive")
        if k >= 1 and not math.isfinite(u_prev_rad):
            raise EstimatorInputError(f"u_prev_rad {u_prev_rad!r} is not finite")
        if self.needs_truth and intervals is not None and truth is None:
            raise EstimatorInputError("the oracle estimator needs the truth of every measured frame")
        self._last_k = k
        self._deferred.append((k, intervals, u_prev_rad, truth))
        if not fit:
            return self._report(k, False, ["deferred"], 0, 0.0, 0.0)
        a_ms = y_ms = qp_s = 0.0
        iters = 0
        # one frame at a time off the front of the queue: a frame that raises leaves the frames
        # after it queued, none processed twice and none lost
        while len(self._deferred) > 1:
            e = self._process(*self._deferred.pop(0))
            a_ms, y_ms, qp_s, iters = a_ms + e.a_step_ms, y_ms + e.y_step_ms, qp_s + self._qp_s, iters + e.iterations
        e = self._process(*self._deferred.pop(0))
        if not (a_ms or y_ms or qp_s or iters):
            return e
        return dataclasses.replace(e, a_step_ms=e.a_step_ms + a_ms, y_step_ms=e.y_step_ms + y_ms,
                                   y_qp_ms=e.y_qp_ms + 1e3 * qp_s, iterations=e.iterations + iters)

    def _process(self, k: int, intervals, u_prev_rad: float, truth) -> Estimate:
        """Frame ``k``'s measurement taken and fitted (what :meth:`step` does for a frame)."""
        self._qp_s = 0.0
        if k >= 1:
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
                if self.needs_truth:
                    if truth is None:
                        raise EstimatorInputError("the oracle estimator needs the truth of every measured frame")
                    tr = np.array([truth.y1, truth.y2, truth.z], dtype=float)
                    if not np.all(np.isfinite(tr)):
                        raise EstimatorInputError(f"non-finite truth at frame {k}")
                self._store.append(k, lo, hi, tr)
                if tr is not None:
                    self._store.Y[self._store.n - 1] = tr

        t = k * self.tau
        if t < self.start_s - 1e-9:
            return self._report(k, False, status + ["collecting"], 0, 0.0, 0.0)
        if self._b is None:
            if not self._initialize():
                return self._report(k, False, status + ["waiting_for_data"], 0, 0.0, 0.0)
        if intervals is None or status:
            # nothing new to fit; the estimate stands
            return self._report(k, True, status + ["no_new_frame"], 0, 0.0, 0.0)

        steps = self._steps
        steps.slide()
        a_ms = y_ms = 0.0
        iters = self.cfg.iterations if self.alternating else 1
        for _ in range(iters):
            t0 = time.perf_counter()
            status.append(steps.a_step())
            a_ms += 1e3 * (time.perf_counter() - t0)
            if self.alternating:
                t0 = time.perf_counter()
                status.append(steps.y_step())
                y_ms += 1e3 * (time.perf_counter() - t0)
        return self._report(k, True, status, iters, a_ms, y_ms)

    def predicted_state_outputs(self, k: int, params: ModelParams, lag: int | None = None):
        """``theta_p`` and ``theta`` at ``k - 1`` and ``k`` predicted through the model
        (:func:`predict_state_outputs` over every measured frame so far)."""
        st = self._store
        return predict_state_outputs(st.frames[:st.n], st.Y[:st.n], self._u, self.tau, k, params, lag)

    def fitted_frames(self, keep: int) -> tuple[np.ndarray, np.ndarray]:
        """Copies of the last ``keep`` measured frames' indices and their output estimates
        ``(y1, y2, z)`` (what an update on the estimator's own clock hands the control path)."""
        st = self._store
        i0 = max(0, st.n - int(keep))
        return st.frames[i0:st.n].copy(), st.Y[i0:st.n].copy()

    def cost(self, a=None) -> float:
        """``f`` over every measured frame at ``a`` (default: the estimate)."""
        b = self._b if a is None else M.to_offset_form(a)
        return self._full_cost(b, self._cost_Y())

    # ------------------------------------------------------------------
    # internals
    # ------------------------------------------------------------------

    def counters(self) -> dict:
        """Fallbacks by kind so far, for ``summary.json`` (``estimator_<kind>``)."""
        return {f"estimator_{k}": int(v) for k, v in self._fallbacks.items()}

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
            self._cost = self._full_cost(self._b, self._cost_Y())
            self._a_out = M.from_offset_form(self._b, fallback=self._a_out)
        return Estimate(
            k=k, ok=ok,
            params=ModelParams.from_array(self._a_out) if ok else None,
            y_hat=y_hat, y_hat_frames=frames,
            cost=self._cost if ok else float("nan"),
            iterations=iters, status=tuple(status),
            a_step_ms=a_ms, y_step_ms=y_ms,
            fallbacks=MappingProxyType(dict(self._fallbacks)),
            n_frames=st.n, y_qp_ms=1e3 * self._qp_s, source=self,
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

    def _cost_Y(self):
        return self._store.Y[:self._store.n]

    def _layout(self):
        """Layout of every measured frame (the cost's), cached per frame count."""
        n = self._store.n
        if self._layout_cache[0] != n:
            self._layout_cache = (n, M.build_layout(self._store.frames[:n]))
        return self._layout_cache[1]

    def _t_f_lower(self):
        return self._store.frames[self._store.n - 1] * self.tau + 2 * self.tau

    def _full_cost(self, a, Y) -> float:
        try:
            res = M.residuals(a, Y, self._layout(), self._u, self.tau, self._weights, offsets=True)
        except M.ModelError:
            return float("inf")
        return float(res @ res)

class QuantizedEstimator(Estimator):
    """§II: alternating minimization over the parameters and over the outputs
    inside their intervals."""


class BasicEstimator(Estimator):
    """The paper's basic estimator: the a-step alone with the outputs at the interval centres."""

    kind = "basic"
    alternating = False


class OracleEstimator(Estimator):
    """The a-step alone on the true, unquantized outputs: the comparison that
    shows what quantization costs (the one component that sees the truth)."""

    kind = "oracle"
    alternating = False
    needs_truth = True


class PriorEstimator(Estimator):
    """No online estimation of the dynamics: the eight dynamic parameters are the aircraft's
    offline-identified model (``aircraft.linear_model``), held for the whole run; only the
    approach's geometry, ``t_f`` and ``C_w``, is fitted (the a-step over those two, with the
    outputs at the interval centres, as the basic estimator takes them). The arm that shows
    what online estimation adds to a landing. Its fit is over every measured frame whatever
    ``window`` says (two parameters: a few vector operations per frame)."""

    kind = "prior"
    alternating = False
    #: the entries of ``b`` (offset form) the fit moves
    FREE = (M.I_TF, M.I_CW)

    def reset(self, context) -> None:
        prior = getattr(getattr(context, "aircraft", None), "linear_model", None)
        if prior is None:
            raise EstimatorInputError("the prior estimator needs the aircraft's linear_model (aircraft file)")
        super().reset(context)
        self._prior_b = M.to_offset_form(prior.as_array())
        self._steps = PriorSteps(self)

    def _initialize(self) -> bool:
        if not super()._initialize():
            return False
        b = self._prior_b.copy()
        b[list(self.FREE)] = self._b[list(self.FREE)]      # the data-driven (or given) t_f and C_w
        self._b = b
        self._a_out = M.from_offset_form(b)
        return True


#: the built-in estimators by kind
KINDS = {cls.kind: cls for cls in (QuantizedEstimator, BasicEstimator, OracleEstimator, PriorEstimator)}


def standalone(kind: str, frame_period_s: float, start_s: float = 2.0, **settings) -> Estimator:
    """A built-in estimator of ``kind`` ready for frame 0, outside the closed loop
    (benchmarks and tests feed it recorded data)."""
    est = KINDS[kind](**settings)
    est.reset(SimpleNamespace(frame_period_s=frame_period_s, estimator_start_s=start_s))
    return est


class FullBatchSteps:
    """The paper's full batch: both steps over every measured frame."""

    def __init__(self, est: "Estimator"):
        self.est = est

    def slide(self) -> None:
        """Nothing to move: the batch is every frame."""

    def a_step(self) -> str:
        est = self.est
        lay = est._layout()
        Y = est._store.Y[:est._store.n]
        u, tau, w = est._u, est.tau, est._weights
        lb = np.full(M.N_PARAMS, -np.inf)
        lb[M.I_TF] = est._t_f_lower()
        ub = np.full(M.N_PARAMS, np.inf)
        a_old = est._b
        a0 = a_old.copy()
        if a0[M.I_TF] <= lb[M.I_TF]:
            a0[M.I_TF] = lb[M.I_TF] + est.tau
        f_old = est._full_cost(a_old, Y)

        def fun(a):
            return M.residuals(a, Y, lay, u, tau, w, offsets=True)

        def jac(a):
            return M.jacobian_a(a, Y, lay, u, tau, w, offsets=True)

        try:
            sol = least_squares(fun, a0, jac=jac, bounds=(lb, ub), method="trf", x_scale="jac",
                                ftol=1e-10, xtol=1e-10, gtol=1e-10, max_nfev=50)
        except (M.ModelError, ValueError, np.linalg.LinAlgError, FloatingPointError) as exc:
            est._count("a_step_failed")
            return f"a:failed({type(exc).__name__})"
        if sol.status < 0:
            est._count("a_step_failed")
            return f"a:failed(status {sol.status})"
        if not (np.all(np.isfinite(sol.x)) and math.isfinite(sol.cost)):
            est._count("a_step_nonfinite")
            return "a:nonfinite"
        f_new = 2.0 * float(sol.cost)
        if f_new > f_old:
            # least_squares returns its best point, so this only happens when
            # the warm start had to be moved off the t_f bound
            return "a:kept"
        est._b = np.asarray(sol.x, dtype=float)
        return "a:ok"

    def y_step(self) -> str:
        est = self.est
        st = est._store
        win = slice(0, est._store.n)
        lay = est._layout()
        Y_old = st.Y[win]
        lo, hi = st.lo[win], st.hi[win]
        a = est._b
        try:
            Q, r = M.linear_form(a, lay, est._u, est.tau, est._weights, offsets=True)
        except M.ModelError:
            est._count("y_step_model_error")
            return "y:model_error"
        n = lay.n_frames
        me = lay.n_model_rows
        # z: separable, exact closed form
        z_new = np.clip(a[M.I_CW] / (a[M.I_TF] - lay.frames * est.tau), lo[:, 2], hi[:, 2])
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
            est._qp_s += res.solve_time_s
            if not res.ok:
                est._count(f"y_step_{res.status}")
                return f"y:{res.status}"
            y_new[free] = np.clip(y0 + res.x, ylo[free], yhi[free])
            status = f"y:{res.status}"
        Y_new = np.column_stack([y_new.reshape(n, 2), z_new])
        if not np.all(np.isfinite(Y_new)):
            est._count("y_step_nonfinite")
            return "y:nonfinite"
        if est._full_cost(a, Y_new) > est._full_cost(a, Y_old):
            # interior-point tolerance near the optimum: keep the better point
            return "y:kept"
        st.Y[win] = Y_new
        return status


class PriorSteps(FullBatchSteps):
    """:class:`PriorEstimator`'s a-step: ``t_f`` and ``C_w`` over every measured frame, the
    rest of ``b`` held at the prior."""

    def a_step(self) -> str:
        est = self.est
        free = list(PriorEstimator.FREE)
        lay = est._layout()
        Y = est._store.Y[:est._store.n]
        u, tau, w = est._u, est.tau, est._weights
        x0 = est._b[free].copy()
        t_lo = est._t_f_lower()
        if x0[0] <= t_lo:
            x0[0] = t_lo + est.tau
        f_old = est._full_cost(est._b, Y)

        def full(x):
            b = est._prior_b.copy()
            b[free] = x
            return b

        def fun(x):
            return M.residuals(full(x), Y, lay, u, tau, w, offsets=True)

        def jac(x):
            return M.jacobian_a(full(x), Y, lay, u, tau, w, offsets=True)[:, free]

        try:
            sol = least_squares(fun, x0, jac=jac, bounds=([t_lo, -np.inf], [np.inf, np.inf]), method="trf",
                                x_scale="jac", ftol=1e-10, xtol=1e-10, gtol=1e-10, max_nfev=50)
        except (M.ModelError, ValueError, np.linalg.LinAlgError, FloatingPointError) as exc:
            est._count("a_step_failed")
            return f"a:failed({type(exc).__name__})"
        if sol.status < 0 or not (np.all(np.isfinite(sol.x)) and math.isfinite(sol.cost)):
            est._count("a_step_failed")
            return "a:failed(status)"
        if 2.0 * float(sol.cost) > f_old:
            return "a:kept"
        est._b = full(np.asarray(sol.x, dtype=float))
        return "a:ok"


class WindowedSteps:
    """The bounded-cost approximation (``window`` an integer W): see "Window" in
    the module docstring."""

    def __init__(self, est: "Estimator", window: int):
        self.est = est
        self.window = int(window)
        self.i0 = 0                      # first stored position in the Y-step window
        self._qps = {}                   # reusable QPs by size
        self._refresh = 0                # next history position the Y-step refreshes
        self._phase = 0                  # 0 / 1: history blocks start at 0 / W/2 mod W

    def slide(self) -> None:
        """Move the window's start to keep the last W frames."""
        self.i0 = max(0, self.est._store.n - self.window)

    def a_step(self) -> str:
        """The a-step over every frame: damped Gauss-Newton steps on the 10x10 normal equations
        (:data:`A_ALTERNATING_ITER` of them between Y-steps beyond 2 W frames, else up to
        :data:`A_MAX_ITER`)."""
        est = self.est
        st = est._store
        n = st.n
        Y = st.Y[:n]
        lb = est._t_f_lower()
        try:
            S = M.OffsetSystem(est._layout(), Y, est._u, est.tau, est._weights)
            f_old = _sq(S, est._b)
            b0 = est._b.copy()
            if b0[M.I_TF] <= lb:
                b0[M.I_TF] = lb + est.tau
            # to convergence while the estimator is the full batch (up to 2 W frames) or
            # without Y-steps; one step between Y-steps after that
            short = est.alternating and n > 2 * self.window
            b, f_new, nit = gauss_newton(S, b0, lb, max_iter=A_ALTERNATING_ITER if short else A_MAX_ITER)
        except (M.ModelError, ValueError, np.linalg.LinAlgError, FloatingPointError) as exc:
            est._count("a_step_failed")
            return f"a:failed({type(exc).__name__})"
        est.stats["a_iterations"] += nit
        est.stats["a_steps"] += 1
        if not (np.all(np.isfinite(b)) and math.isfinite(f_new)):
            est._count("a_step_nonfinite")
            return "a:nonfinite"
        if not f_new <= f_old:
            return "a:kept"
        est._b = b
        return "a:ok"

    def _window_qp(self, nv: int, tol: float | None) -> qp.ReusableQP:
        """The Y-step QP for ``nv`` variables: banded upper-triangular P, box rows [I; -I];
        ``tol`` the duality-gap tolerance (None: Clarabel's default)."""
        est = self.est
        key = (nv, tol)
        if key not in self._qps:
            if len(self._qps) >= 3:
                self._qps.pop(next(iter(self._qps)))
            indptr, indices = band_pattern(nv, Y_BANDWIDTH)
            eye = sp.identity(nv, format="csc")
            A = sp.vstack([eye, -eye], format="csc")
            # the variables are scaled to unit boxes and the objective to O(1)
            # here, so Clarabel's own equilibration (which update() would keep
            # from the first problem) is off; so is iterative refinement (the
            # move is checked against f below): together ~2x faster per solve
            gaps = {} if tol is None else {"tol_gap_abs": tol, "tol_gap_rel": tol}
            settings = qp.default_settings(equilibrate_enable=False, iterative_refinement_enable=False, **gaps)
            self._qps[key] = qp.ReusableQP(indptr, indices, A, [clarabel.NonnegativeConeT(2 * nv)], settings)
            est.stats["qp_setups"] += 1
        return self._qps[key]

    def y_step(self) -> str:
        """The windowed Y-step: the last ``W`` frames' ``y``, then a ``W``-frame block of older ones.

        Each block is an exact minimization over its ``y`` with every other
        ``y`` held, so ``f`` does not increase; ``z`` of every frame is set
        in closed form with the first block. The older block cycles through
        the history, so every ``y`` keeps being re-optimized (a frozen ``y``
        fitted under an early, poor ``a`` would otherwise bias the a-step).
        """
        est = self.est
        st = est._store
        n, i0, W = st.n, self.i0, self.window
        if n <= 2 * W:
            # one block of every frame, the full batch's own Y-step, at the
            # cost of the two W-frame blocks that follow
            return self._y_block(0, n, update_z=True)
        status = self._y_block(i0, n, update_z=True)
        if i0 > 0 and status in ("y:Solved", "y:AlmostSolved", "y:kept", "y:empty", "y:optimal"):
            c = self._refresh
            if c + W > i0:
                c = max(0, i0 - W)
            self._y_block(c, min(c + W, i0), update_z=False)
            if c + W < i0:
                self._refresh = c + W
            else:
                # one sweep of the history done: the next starts half a block
                # later, so that the block boundaries, across which the coupled
                # y are held, move (with fixed boundaries f ended 5-18 % higher at
                # 3 iterations per frame and 21-28 % at 4, on scripts/bench_estimator.py's
                # data from 250 and 500 m)
                self._phase ^= 1
                self._refresh = (W // 2) * self._phase
        return status

    def _y_block(self, i0: int, i1: int, update_z: bool) -> str:
        """Minimize ``f`` over the ``y`` of stored positions ``i0 .. i1-1`` (and every ``z``).

        ``z`` enters only its own rows, so its closed-form update is exact on
        its own. The ``y`` block changes only the modeling errors that involve
        a block frame; the move is kept only if their sum of squares does not
        increase (an exact test of ``f`` not increasing, at O(W) cost).
        """
        est = self.est
        st = est._store
        n = st.n
        a = est._b
        tf, cw = a[M.I_TF], a[M.I_CW]
        if update_z:
            t = st.frames[:n] * est.tau
            if not np.all(tf - t > 0):
                est._count("y_step_model_error")
                return "y:model_error"
            st.Y[:n, 2] = np.clip(cw / (tf - t), st.lo[:n, 2], st.hi[:n, 2])
        # modeling errors that involve a block frame: positions i0 .. i1 + 1
        s0 = max(0, i0 - 2)
        e0 = min(n, i1 + 2)
        off = i0 - s0
        lay = M.build_layout(st.frames[s0:e0])
        try:
            C, c = M.y_row_coefficients(a, lay, est._u, est.tau, est._weights)
        except M.ModelError:
            est._count("y_step_model_error")
            return "y:model_error"
        nw = i1 - i0
        nv = 2 * nw
        if not lay.pos.size:
            return "y:empty"
        y_all = st.Y[s0:e0, :2].ravel()           # frame-major (y1, y2), from s0
        y_old = y_all[2 * off:2 * off + nv]
        lo, hi = st.lo[i0:i1, :2].ravel(), st.hi[i0:i1, :2].ravel()
        width = hi - lo
        v = 2 * (lay.pos - 2 - off)[:, None] + np.arange(6)      # (m, 6) block variable
        res0 = np.einsum("mej,mj->me", C, y_all[v + 2 * off]) + c
        f_y = float(np.sum(res0 * res0))
        inside = (v >= 0) & (v < nv)
        vi = np.where(inside, v, 0)
        used = np.bincount(v[inside], minlength=nv) > 0
        free = used & (width > 1e-12 * np.maximum(1.0, np.abs(lo)))
        if not np.any(free):
            return "y:empty"
        if not f_y > 0:
            return "y:optimal"
        # the move d = y - y_old in units of the interval width, objective
        # divided by f_y (order 1): neither moves the minimizer
        g = 1.0 / math.sqrt(f_y)
        s = np.where(free, width, 1.0)
        live = inside & free[vi]
        Cs = C * (g * np.where(live, s[vi], 0.0))[:, None, :]     # (m, 2, 6)
        r0 = g * res0
        indptr, _ = band_pattern(nv, Y_BANDWIDTH)
        ti, tj = _PAIRS
        # P = 2 sum_rows Cs' Cs on the band; (v_i, v_j) with v_i <= v_j (pairs
        # outside the block carry weight 0 wherever their index lands)
        vals = 2.0 * np.einsum("mep,mep->mp", Cs[:, :, ti], Cs[:, :, tj])
        col, row = vi[:, tj], vi[:, ti]
        idx = indptr[col] + row - np.maximum(0, col - Y_BANDWIDTH)
        P_data = np.bincount(idx.ravel(), weights=vals.ravel(), minlength=int(indptr[-1]))
        q = np.bincount(vi.ravel(), weights=2.0 * np.einsum("mej,me->mj", Cs, r0).ravel(), minlength=nv)
        # held variables: a unit box and no objective (Clarabel needs a non-empty interior)
        lb_s = np.where(free, (lo - y_old) / s, -1.0)
        ub_s = np.where(free, (hi - y_old) / s, 1.0)
        # Clarabel's default tolerance while the Y-step is the full batch's (up to 2 W frames)
        tol = Y_QP_TOL if n > 2 * self.window else None
        res = self._window_qp(nv, tol).solve(P_data, q, np.concatenate([ub_s, -lb_s]))
        est._qp_s += res.solve_time_s
        est.stats["y_solves"] += 1
        est.stats["y_ipm_iterations"] += res.iterations
        if not res.ok:
            est._count(f"y_step_{res.status}")
            return f"y:{res.status}"
        y_new = np.where(free, np.clip(y_old + res.x * s, lo, hi), y_old)
        if not np.all(np.isfinite(y_new)):
            est._count("y_step_nonfinite")
            return "y:nonfinite"
        y_all_new = y_all.copy()
        y_all_new[2 * off:2 * off + nv] = y_new
        res1 = np.einsum("mej,mj->me", C, y_all_new[v + 2 * off]) + c
        if float(np.sum(res1 * res1)) > f_y:
            # solver tolerance near the optimum: keep the better point
            return "y:kept"
        st.Y[i0:i1, :2] = y_new.reshape(nw, 2)
        return f"y:{res.status}"


#: half-bandwidth of the windowed Y-step's P: a modeling error couples the
#: (y1, y2) of three consecutive frames, variables v .. v + 5
Y_BANDWIDTH = 5
#: (i, j), i <= j, pairs of a modeling error's six variables
_PAIRS = tuple(np.array(x) for x in zip(*[(i, j) for j in range(6) for i in range(j + 1)]))
#: Gauss-Newton iterations of a windowed a-step without Y-steps (basic, oracle: one a-step
#: per frame) or up to 2 W frames (where the windowed estimator is the full batch); it stops
#: earlier when converged
A_MAX_ITER = 30
#: ... and of a windowed a-step between Y-steps beyond 2 W frames (quantized): one. The next a-step
#: (of this frame's alternations or the next frame's) goes on from it; iterating every a-step
#: to convergence (2.7 iterations on average) gave the same final f within 1 % at more than
#: twice the a-step's cost (scripts/bench_estimator.py, 250 and 500 m, 3 iterations per frame)
A_ALTERNATING_ITER = 1
#: duality-gap tolerance (absolute and relative) of the windowed Y-step's QPs beyond 2 W frames,
#: whose objective is scaled to order 1: Clarabel's default 1e-8 took 10.5 interior-point iterations per solve,
#: 1e-6 takes 9.4 for the same final f to 4 digits (and a move that would raise f is not taken)
Y_QP_TOL = 1e-6


def band_pattern(n: int, bw: int):
    """CSC ``(indptr, indices)`` of the upper triangle of an ``n x n`` band of half-width ``bw``."""
    key = (n, bw)
    hit = _BAND_CACHE.get(key)
    if hit is None:
        cols = np.arange(n)
        first = np.maximum(0, cols - bw)
        counts = cols - first + 1
        indptr = np.concatenate([[0], np.cumsum(counts)])
        indices = np.arange(int(counts.sum())) - np.repeat(indptr[:-1] - first, counts)
        hit = (indptr.astype(np.int64), indices.astype(np.int64))
        if len(_BAND_CACHE) >= 4:
            _BAND_CACHE.pop(next(iter(_BAND_CACHE)))
        _BAND_CACHE[key] = hit
    return hit


_BAND_CACHE: dict = {}


def _sq(S, b) -> float:
    r = S.residual(b)
    return float(r @ r)


def gauss_newton(S, b0, tf_lower: float, max_iter: int = 30, rtol: float = 1e-10):
    """Minimize ``||S.residual(b)||^2`` over ``b`` with ``b[t_f] >= tf_lower``, from ``b0``.

    ``S`` has ``residual(b)`` and ``normal_equations(b, r)`` (``J'J``, ``J'r``), as
    :class:`harness.estimation.model.OffsetSystem`.
    Levenberg-Marquardt on the column-scaled 10x10 normal equations; a step
    is taken only if it lowers the cost (so the result's cost never exceeds
    ``b0``'s). A step that would cross the ``t_f`` bound is recomputed with
    ``t_f`` on the bound. Stops when an accepted step lowers the cost by less
    than ``rtol`` relative, or when no damping gives a decrease.

    Returns ``(b, f, iterations)``.
    """
    b = np.asarray(b0, dtype=float).copy()
    r = S.residual(b)
    f = float(r @ r)
    mu = 0.0
    it = 0
    eye = np.eye(b.size)
    for it in range(1, max_iter + 1):
        H, gr = S.normal_equations(b, r)
        d = np.sqrt(np.diag(H))
        d[d == 0] = 1.0
        Hs = H / np.outer(d, d)
        gs = gr / d
        accepted = False
        for _ in range(12):
            step = np.linalg.solve(Hs + mu * eye, -gs) / d
            if b[M.I_TF] + step[M.I_TF] < tf_lower:
                # t_f on its bound, the rest re-solved with that t_f step fixed
                dtf = tf_lower - b[M.I_TF]
                k = np.arange(b.size) != M.I_TF
                Hk = Hs[np.ix_(k, k)] + mu * eye[:-1, :-1]
                sk = np.linalg.solve(Hk, -gs[k] - Hs[k, M.I_TF] * (dtf * d[M.I_TF]))
                step = np.zeros_like(b)
                step[k] = sk / d[k]
                step[M.I_TF] = dtf
            b_new = b + step
            try:
                r_new = S.residual(b_new)
                f_new = float(r_new @ r_new)
            except M.ModelError:
                f_new = math.inf
            if f_new < f:
                accepted = True
                break
            mu = max(10.0 * mu, 1e-8)
        if not accepted:
            break
        df = f - f_new
        b, r, f = b_new, r_new, f_new
        mu = 0.0 if mu <= 1e-6 else 0.1 * mu
        if df <= rtol * f:
            break
    return b, f, it
