r"""Landing MPC (``controller.kind: landing_mpc``): a tracking MPC on the paper's identified model.

Same model, state and solver as :mod:`harness.mpc` (the LTI transform of §VI,
``x~(k) = [P(k), vartheta(k), P(k-1), vartheta(k-1)]``, ``P(k) = T_{k-1} theta_p(k)``,
``vartheta = theta - theta_0``, ``T_j = t_f - j tau``; ``x~(k+1)`` is fixed by the previous
command), a different optimal-control problem, one Clarabel QP per frame over the N inputs
``U = u(k..k+N-1)``, with ``z_j = x~(k+1+j)``, ``m_j = k+1+j``, all terms in degrees::

    minimize  sum_{j=1..N} w_j [ q_p (P(m_j)/p_time_s)^2 + q_v theta_v(m_j-1)^2
                                 + q_q theta_dot(m_j-1)^2 + q_th vartheta(m_j)^2 ]
              + r_du sum_i (u_i - u_{i-1})^2 + r_u sum_i (u_i - e~_0)^2 + rho sum(slacks)
    s.t.      |u_i| <= elevator limit,  optional |u_i - u_{i-1}| <= du_max_deg,
              soft (slack >= 0, exact L1 penalty rho = fov_penalty):
                y1(m_j) = P(m_j)/T_{m_j-1} - vartheta(m_j) - theta_0
                          in [-vfov/2 - gamma_R + margin, vfov/2 - gamma_R - margin]
                          at the frames with T_{m_j-1} >= fov_min_tgo_s   (field of view)
                theta(m_j) in [pitch_min_deg, pitch_max_deg]              (pitch band)
                theta_v(m_j-1) in [-theta_v_band_deg, theta_v_band_deg]   (flight-path band)

``theta_v(m-1) = (P(m-1) - P(m))/tau``, ``theta_dot(m-1) = (vartheta(m) - vartheta(m-1))/tau``,
``w_j = 1`` except ``w_N = 1 + q_term``.

Why it differs from the paper's MPC:

* the slope error enters as ``P / p_time_s`` (``P`` ~ height error / ground speed) with a
  *fixed* time constant, so the closed loop converges with a time constant of about
  ``p_time_s sqrt(q_v / q_p)`` whatever the time to go (a theta_p weight would make it as
  slow as the time to go far out and infinitely stiff near the threshold);
* the horizon is fixed (``N`` frames, not shrunk to the frames left): the P-space model is
  time invariant, so the plan past the threshold is still a prediction of the height error;
  the paper's shrinking horizon with a terminal constraint is what drives the elevator
  limit to limit near the end;
* ``y1 = theta_p - theta`` is the runway beginning's image angle less gamma_R (body-fixed
  camera), linear in the state wherever ``T > 0``: the FOV rows keep it in the image.

Parameter guard: the flight-path coefficients C_v_to_v, C_theta_to_v of a statically stable
airframe are positive; estimates outside ``[path_coeff_min, path_coeff_max]`` are clipped
(``path_fallback: clip``) or replaced by the airframe's offline-identified values
(``airframe``) for the prediction only, keeping the identified offset
``C_theta_to_v theta_0`` and clipping ``theta_0`` into ``[theta0_min_deg, theta0_max_deg]``
(counted ``param_clipped``); or (``hold``) the whole flight-path triple (C_v_to_v,
C_theta_to_v, theta_0) of the latest estimate that was plausible is used instead (the
airframe's triple while none has been), so the plan never mixes coefficients of two fits.

Pitch guard (``pitch_guard``, off by default): the pitch equation of a statically stable
airframe with a conventional elevator has ``C_theta_to_q, C_q_to_q, C_de_to_q < 0``; a fit
with any of them ``>= 0`` plans on the pitch set (:data:`PITCH_SET`) of the latest fit that
had all three negative (the airframe's offline model while none has), counted ``pitch_held``.

View guard (``view_guard_gain``, 3 by default; 0: off): a model-free limit on the plan's first
input. Where the measured runway beginning (the ``y1`` interval's centre) lies ``d`` past the
FOV rows' bounds, or the measured pitch (``y2``) ``d`` past the pitch band, the command is at
least ``g d`` from trim in the direction that brings it back (the elevator's sign is
physics, not the fit), counted ``view_guard``. On a wrong fit the plan drives the elevator
to a limit and the soft rows, which hold on that fit's model, do not keep the runway in view.

Slope guard (``slope_guard_gain``, 10 by default; 0: off): the same kind of limit on the
measured slope error ``theta_p = y1 + y2``: where its interval lies wholly ``d`` beyond
``slope_guard_deg`` below (above) the slope, the command is at least ``g d`` nose-up
(nose-down) of trim, counted ``slope_guard``, from ``slope_guard_after_s`` (2 s by default,
the paper's criterion's own allowance) after the controller's first step; the view guard
acts after it.

Time-to-go schedule (``p_time_tgo_frac``, off by default): the P row's time constant is
``max(p_time_s, f T)`` at each plan frame, so far out the row weighs ``theta_p / f``.

Smoothing (both off by default): ``param_smoothing_s`` plans on a first-order low-pass of
the guarded parameters instead of the latest fit (each frame's refit moves the model, the
plan and its first input); ``state_smoothing_frames`` builds the state from a local quadratic
through the last M frames' output estimates (:class:`OutputHistory`) instead of the latest
two, whose difference carries each estimate's error times ``sqrt(2) / tau`` into the
pitch rate.

Kalman state filter (``kalman_theta_noise_deg``, 0.05 by default, with the path bias
``kalman_path_bias_deg`` 1; 0: off; :class:`OutputKalman`): the
state's outputs are filtered on the plan's own guarded model, the elevator's effect
predicted, on the centres of each frame's intervals (their widths as the measurement noise),
not the estimator's outputs. Besides the pitch
rate it quiets ``theta_v = (P(k-1) - P(k)) / tau``, whose error is the time to go times the
frame-to-frame error of ``theta_p`` over ``tau``: tens of degrees rms far out (replays of
logged envelope runs).

Cheaper QPs (for the per-frame cost; both off by default): ``move_block_frames`` L > 1 holds the plan's
input over blocks of L frames after its first ``move_free_frames`` (the input-change cost is
then from block to block, the input offset cost weighs each block by its length);
``soft_row_frames`` S > 1 puts the soft rows on every S-th plan frame from the first (and the
last), each slack weighed ``S * fov_penalty`` since it stands for S frames (the reported
field-of-view slack and counters then check the soft frames only). With both, the condensed
form has about 120 variables (15 inputs and the slacks) instead of the sparse form's 800.

Failure handling is the paper MPC's: no command from non-finite inputs or a failed solve;
``u_prev`` is held and counted.

The plan one frame ahead (``plan_latency_frames`` 1; 0, the default: inside the frame): the
QP is the control path's costliest part, and it need not wait for the frame's image. After
frame ``k``'s command is decided, its problem for frame ``k + 1`` is built from frame ``k``'s
filtered state, predicted one frame on by the plan's own model (the previous command fixes
``x~(k+1)`` in it already), and frame ``k``'s command; a worker process solves it while the
loop steps the plant and reads frame ``k + 1``'s image. Frame ``k + 1`` flies that plan's first
input, then the slope and view guards on its own measurement, so the frame's measurement
still acts within the frame. The worker takes the solves in frame order and is the only code
that touches the QP's caches, so the run's bytes do not depend on the machine's speed; a plan
not done when its frame asks for it is waited for and counted late. A frame with no plan made
for it (the first the controller is asked, or after a frame that gave no problem) holds the
last command (``mpc_no_plan``), and a plan made for a command other than the one applied (a
caller's command through the stepping API) is not flown (``mpc_plan_stale``).
"""

from __future__ import annotations

import dataclasses
import math
import time
import multiprocessing
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass
from types import MappingProxyType

import numpy as np
import scipy.sparse as sp

from harness.config import ModelParams
from harness.control import qp
from harness.control.mpc import DEG, ControlResult, EstimateController, lti_matrices, transformed_state
from harness.settings import Settings, setting

#: how the plan's flight-path coefficients are kept plausible
PATH_FALLBACKS = ("clip", "airframe", "hold", "hold_all")
#: the pitch equation's parameters, held together by ``pitch_guard``
PITCH_SET = ("C_v_to_q", "C_theta_to_q", "C_q_to_q", "C_de_to_q", "delta_0")


@dataclass(frozen=True)
class LandingMPCSettings(Settings):
    """Weights and bounds of the landing MPC (module docstring); angles in degrees."""

    horizon: int = setting(100, unit="frames", lo=5, hi=1000, doc="fixed plan length N")
    q_p: float = setting(32.0, lo=0, doc="weight per deg^2 of P / p_time_s (height error over ground speed)")
    q_v: float = setting(1.0, lo=0, doc="weight per deg^2 of theta_v")
    q_q: float = setting(0.1, lo=0, doc="weight per (deg/s)^2 of pitch rate")
    q_th: float = setting(0.3, lo=0, doc="weight per deg^2 of pitch off theta_0")
    r_du: float = setting(200.0, lo=0, lo_open=True, doc="weight per deg^2 of elevator change per frame")
    r_u: float = setting(0.0, lo=0, doc="weight per deg^2 of elevator off its equilibrium")
    q_term: float = setting(0.0, lo=0, doc="extra weight (multiple of a stage) on the last state")
    du_max_deg: float = setting(0.0, unit="deg", lo=0, doc="hard elevator change limit per frame (0: none)")
    p_time_s: float = setting(1.0, unit="s", lo=0, lo_open=True, doc="time constant of the P row")
    p_time_tgo_frac: float = setting(0.0, lo=0, hi=1, doc=(
        "0: off; f: the P row's time constant at each plan frame is max(p_time_s, f T), T its "
        "time to go (far out the row weighs theta_p / f, whose vision error does not grow with T)"))
    fov: bool = setting(True, doc="keep the runway's beginning in the image (soft rows)")
    fov_margin_deg: float = setting(1.5, unit="deg", lo=0, hi=10, doc="margin inside the vertical field of view")
    fov_penalty: float = setting(1.0e3, lo=0, lo_open=True, doc="exact L1 penalty of every soft row, per deg")
    fov_min_tgo_s: float = setting(0.3, unit="s", lo=0, doc="field-of-view rows only where the time to go is larger")
    view_guard_gain: float = setting(3.0, unit="deg/deg", lo=0, hi=100, doc=(
        "0: off; g > 0: while the measured runway beginning (its y1 interval's centre) lies d deg inside "
        "the field-of-view margin at the image's bottom (top) edge, or the measured pitch d deg above "
        "(below) the pitch band, the command is at least g d nose-down (nose-up) of trim, whatever the "
        "plan: a model-free guard for fits that pitch the runway out of view"))
    slope_guard_gain: float = setting(10.0, unit="deg/deg", lo=0, hi=100, doc=(
        "0: off; g > 0: while the measured slope error theta_p = y1 + y2 (its interval) lies wholly "
        "d deg beyond slope_guard_deg below (above) the slope, the command is at least g d nose-up "
        "(nose-down) of trim, whatever the plan: a model-free guard for fits that fly away from the slope"))
    slope_guard_deg: float = setting(0.5, unit="deg", lo=0, hi=10, doc=(
        "slope error the slope guard allows (the paper's criterion is 0.5 deg)"))
    slope_guard_after_s: float = setting(2.0, unit="s", lo=0, hi=60, doc=(
        "the slope guard waits this long after the controller's first step before it acts (the paper's "
        "criterion allows 2 s to converge from the excitation's offset)"))
    pitch_band: bool = setting(True, doc="soft pitch band over the plan")
    pitch_min_deg: float = setting(-4.0, unit="deg", lo=-30, hi=30, doc="pitch band, lower edge")
    pitch_max_deg: float = setting(10.0, unit="deg", lo=-30, hi=30, doc="pitch band, upper edge")
    theta_v_band_deg: float = setting(3.0, unit="deg", lo=0, hi=30, doc="soft band on theta_v (0: none)")
    path_coeff_min: float = setting(0.3, unit="1/s", lo=0, doc="plausible C_v_to_v and C_theta_to_v, lower")
    path_coeff_max: float = setting(6.0, unit="1/s", lo=0, doc="plausible C_v_to_v and C_theta_to_v, upper (0: no guard)")
    path_fallback: str = setting("hold", choices=PATH_FALLBACKS,
                                 doc=("implausible path coefficients: clip, the airframe's offline model, hold the last "
                                      "plausible triple, or hold_all: the last plausible estimate's every parameter but t_f"))
    pitch_guard: bool = setting(False, doc=(
        "the plan's pitch coefficients C_theta_to_q, C_q_to_q, C_de_to_q must be negative; an estimate "
        "with any of them >= 0 plans on the pitch set of the latest estimate that had them negative "
        "(the airframe's offline model while none has)"))
    theta0_min_deg: float = setting(-5.0, unit="deg", lo=-30, hi=30, doc="plausible theta_0, lower")
    theta0_max_deg: float = setting(10.0, unit="deg", lo=-30, hi=30, doc="plausible theta_0, upper")
    move_block_frames: int = setting(1, unit="frames", lo=1, hi=100, doc=(
        "1: every plan frame's input is a variable; L > 1: after the first move_free_frames, the "
        "plan's input is held over blocks of L frames (move blocking: fewer variables per QP)"))
    move_free_frames: int = setting(5, unit="frames", lo=1, hi=1000, doc=(
        "with move_block_frames > 1: the plan's first frames whose inputs are each a variable"))
    soft_row_frames: int = setting(1, unit="frames", lo=1, hi=100, doc=(
        "1: the soft rows (field of view, pitch and flight-path bands) at every plan frame; "
        "S > 1: at every S-th plan frame from the first, and the last, each slack weighed S * fov_penalty "
        "(fewer slacks per QP)"))
    formulation: str = setting("sparse", choices=("condensed", "sparse"), doc=(
        "QP over the inputs alone (condensed, dense) or over inputs and states with the model "
        "as equality rows (sparse): the same minimizer to solver tolerance; sparse is about 4x "
        "faster with every frame's input a variable, condensed 2-3x faster with move blocking"))
    state_lag_frames: int = setting(0, unit="frames", lo=0, hi=500, doc=(
        "0: the state from the latest two output estimates; L: recovered at k - L and predicted"))
    param_smoothing_s: float = setting(0.0, unit="s", lo=0, hi=60, doc=(
        "0: off; T: the plan's model is a first-order low-pass (time constant T) of the "
        "identified parameters after the plausibility guard (t_f is the latest estimate's)"))
    state_smoothing_frames: int = setting(0, unit="frames", lo=0, hi=200, doc=(
        "0: off; M >= 4: the state's outputs at k - 1 and k from a least-squares quadratic "
        "through the last M frames' output estimates (the pitch rate is their difference / tau); "
        "needs kalman_theta_noise_deg: 0"))
    kalman_theta_noise_deg: float = setting(0.05, unit="deg", lo=0, hi=5, doc=(
        "0: off; s > 0: the state's outputs from a Kalman filter on the plan's own (guarded) model, "
        "process noise s on theta per frame, measuring the intervals' centres (their widths as the noise)"))
    kalman_theta_p_noise_deg: float = setting(5e-4, unit="deg", lo=0, hi=5, doc=(
        "the Kalman filter's process noise on theta_p per frame (with kalman_theta_noise_deg > 0)"))
    kalman_path_bias_deg: float = setting(1.0, unit="deg", lo=0, hi=10, doc=(
        "0: none; b > 0: the Kalman filter also estimates a constant error of the plan model's "
        "flight-path angle theta_v (prior standard deviation b), so a wrong path model does not bias theta_p"))

    plan_latency_frames: int = setting(0, unit="frames", lo=0, hi=1, doc=(
        "0: the plan's QP is solved inside the frame; 1: solved on a worker process one frame ahead, "
        "from the previous frame's filtered state predicted one frame on (the frame then flies "
        "that plan's first input and the guards on its own measurement)"))

    def problems(self) -> list[str]:
        out = []
        if self.pitch_min_deg >= self.pitch_max_deg:
            out.append(f"pitch_min_deg: {self.pitch_min_deg!r} must be below pitch_max_deg {self.pitch_max_deg!r}")
        if self.path_coeff_max and self.path_coeff_min > self.path_coeff_max:
            out.append(f"path_coeff_min: {self.path_coeff_min!r} is above path_coeff_max {self.path_coeff_max!r}")
        if self.theta0_min_deg >= self.theta0_max_deg:
            out.append(f"theta0_min_deg: {self.theta0_min_deg!r} must be below theta0_max_deg")
        if 0 < self.state_smoothing_frames < 4:
            out.append(f"state_smoothing_frames: {self.state_smoothing_frames!r} must be 0 (off) or at least 4 "
                       "(a quadratic through 3 frames is no smoothing)")
        if self.state_smoothing_frames and self.kalman_theta_noise_deg > 0:
            out.append(f"state_smoothing_frames: {self.state_smoothing_frames!r} needs kalman_theta_noise_deg: 0 "
                       f"(the Kalman state filter, on at {self.kalman_theta_noise_deg!r}, 0.05 by default, "
                       "is the other state filter)")
        return out


def move_blocks(n: int, block_frames: int, free_frames: int) -> tuple[np.ndarray, np.ndarray]:
    """The block of each of ``n`` plan frames' inputs, and each block's length.

    The first ``free_frames`` frames are a block each; after them blocks of ``block_frames``
    frames (the last one shorter). ``block_frames`` 1: every frame its own block.
    """
    j = np.arange(n)
    if block_frames == 1:
        block = j
    else:
        block = np.where(j < free_frames, j, free_frames + (j - free_frames) // block_frames)
    return block, np.bincount(block).astype(float)


@dataclass(frozen=True)
class PlanProblem:
    """One frame's plan problem, ready for the QP (:meth:`LandingMPC.prepare`).

    ``k``: the frame the plan starts at; ``params``: the guarded model; ``A, B, e0``: its LTI
    transform; ``x0``: the transformed state ``x~(k)``; ``z0 = x~(k+1)``, which the previous
    command ``u_prev_rad`` fixes.
    """

    k: int
    params: ModelParams
    A: np.ndarray
    B: np.ndarray
    e0: float
    x0: np.ndarray
    z0: np.ndarray
    u_prev_rad: float


def _counters():
    return {"steps": 0, "solved": 0, "fallbacks": 0, "solver_failures": 0,
            "invalid_inputs": 0, "terminal_violations": 0, "fov_active": 0,
            "fov_violations": 0, "param_clipped": 0, "pitch_held": 0, "kalman_restarts": 0}


class LandingMPC:
    """Tracking MPC (module docstring); ``step`` has :meth:`harness.control.mpc.MPC.step`'s signature."""

    def __init__(self, cfg: LandingMPCSettings, frame_period_s: float, elevator_limit_deg: float,
                 vfov_deg: float, gamma_r_rad: float, settings=None, prior: ModelParams | None = None):
        self.cfg = cfg
        #: airframe model used for implausible path coefficients (cfg.path_fallback "airframe")
        self.prior = prior if cfg.path_fallback in ("airframe", "hold", "hold_all") else None
        #: (C_v_to_v, C_theta_to_v, theta_0) of the latest plausible estimate (cfg.path_fallback "hold")
        self.held_path: tuple[float, float, float] | None = None
        #: the latest plausible estimate (cfg.path_fallback "hold_all")
        self.held_params: ModelParams | None = None
        #: the airframe's model and the latest estimate with negative pitch coefficients (cfg.pitch_guard)
        self.pitch_prior = prior if cfg.pitch_guard else None
        self.held_pitch: ModelParams | None = None
        #: the low-passed parameter vector (cfg.param_smoothing_s)
        self.filtered: np.ndarray | None = None
        self.tau = float(frame_period_s)
        #: the state's Kalman filter (cfg.kalman_theta_noise_deg)
        self.kalman = (OutputKalman(self.tau, cfg.kalman_theta_p_noise_deg * DEG, cfg.kalman_theta_noise_deg * DEG,
                                    cfg.kalman_path_bias_deg * DEG)
                       if cfg.kalman_theta_noise_deg > 0 else None)
        self.N = int(cfg.horizon)
        #: the block of each plan frame's input (move blocking), and the blocks' lengths
        self.block_of, self.block_len = move_blocks(self.N, cfg.move_block_frames, cfg.move_free_frames)
        self.nu = int(self.block_len.size)
        #: each block's first plan frame, and the frame after its last
        self.block_start = np.flatnonzero(np.r_[True, np.diff(self.block_of) > 0])
        self.block_stop = self.block_start + self.block_len.astype(int)
        #: the plan frames with soft rows
        self.soft_frames = np.unique(np.r_[np.arange(0, self.N, cfg.soft_row_frames), self.N - 1])
        self.limit_rad = elevator_limit_deg * DEG
        half = 0.5 * vfov_deg * DEG
        m = cfg.fov_margin_deg * DEG
        self.y1_min = -half - gamma_r_rad + m
        self.y1_max = half - gamma_r_rad - m
        self.settings = settings if settings is not None else qp.default_settings()
        self.counters = _counters()
        #: the model's terms and the condensed QP's Hessian, kept while the model is the same
        self._terms = None
        self._hessian = None

    def _hold(self, u_prev, status, reason, counter, t0, n=0, solve_ms=0.0, counters=None):
        counters = self.counters if counters is None else counters
        counters["fallbacks"] = counters.get("fallbacks", 0) + 1
        counters[counter] = counters.get(counter, 0) + 1
        u = float(u_prev) if math.isfinite(u_prev) else 0.0
        u = min(max(u, -self.limit_rad), self.limit_rad)
        return ControlResult(u, u / DEG, False, status, solve_ms, float("nan"), np.zeros(0),
                             reason, n, (time.perf_counter() - t0) * 1e3)

    def predictions(self, params: ModelParams, x0, u_prev):
        """Free response f (N+1, 4) and input map S (N+1, 4, n_u) of z_j = x~(k+1+j), j=0..N,
        in ``z_j = f_j + S_j (V - e0)``, V the plan's n_u block inputs (n_u = N without
        move blocking)."""
        A, B, e0 = lti_matrices(params, self.tau)
        Ap, S = self._model_terms(A, B)
        f = Ap @ (A @ x0 + B * (u_prev - e0))
        return f, S, e0

    def _model_terms(self, A, B):
        """The powers ``A^i`` (i = 0..N) and the input map ``S`` of :meth:`predictions`: they
        depend on the model alone, so they are kept while it stays the same (an estimator on
        its own clock holds its parameters for several frames) and computed again, by the same
        operations, when it changes."""
        key = (A.tobytes(), B.tobytes())
        if self._terms is not None and self._terms[0] == key:
            return self._terms[1]
        N = self.N
        # powers A^i, i = 0..N, and the input's responses G_i = A^i B
        Ap = np.empty((N + 1, 4, 4))
        Ap[0] = np.eye(4)
        for i in range(1, N + 1):
            Ap[i] = A @ Ap[i - 1]
        # S_j's block b: the sum of G_{j-1-i} over the block's frames i < j, a difference of
        # the cumulative sums C_t = G_0 + ... + G_t (C_{-1} = 0)
        C = np.zeros((N + 1, 4))
        np.cumsum(Ap[:N] @ B, axis=0, out=C[1:])
        # (frames i < j of block [start, stop): t = j-1-i runs from j-stop to j-1-start)
        jj = np.arange(N + 1)[:, None]
        hi = np.maximum(jj - self.block_start, 0)
        lo = np.maximum(jj - self.block_stop, 0)
        S = (C[hi] - C[lo]).transpose(0, 2, 1)
        self._terms = (key, (Ap, S))
        self._hessian = None
        return Ap, S

    def step(self, k: int, params: ModelParams, theta_p, theta, u_prev_rad: float,
             measured=None) -> ControlResult:
        """:meth:`harness.control.mpc.MPC.step`; ``measured``: for the Kalman filter, frame
        ``k``'s measured ``((theta_p, theta), (sd_theta_p, sd_theta))`` [rad] (None: not
        measured this frame, the filter predicts). :meth:`prepare` then :meth:`solve`."""
        t0 = time.perf_counter()
        problem = self.prepare(k, params, theta_p, theta, u_prev_rad, measured, t0)
        if isinstance(problem, ControlResult):
            return problem
        return self.solve(problem, self.counters, t0)

    def prepare(self, k: int, params: ModelParams, theta_p, theta, u_prev_rad: float,
                measured=None, t0: float | None = None):
        """Frame ``k``'s plan problem (a :class:`PlanProblem`), or the held command's
        :class:`ControlResult` where the inputs give none: the guards on the parameters and
        the Kalman filter's update on frame ``k``'s measurement (everything of :meth:`step`
        but the QP; cheap, and the only part that changes the controller's state)."""
        t0 = time.perf_counter() if t0 is None else t0
        c = self.cfg
        self.counters["steps"] += 1
        u_prev = float(u_prev_rad)
        tp = np.asarray(theta_p, dtype=float).ravel()
        th = np.asarray(theta, dtype=float).ravel()
        vals = np.concatenate([params.as_array(), tp, th, [u_prev]])
        if not np.all(np.isfinite(vals)):
            return self._hold(u_prev, "InvalidInput", "non-finite params, measurements or u_prev", "invalid_inputs", t0)
        if params.C_de_to_q == 0.0:
            return self._hold(u_prev, "InvalidInput", "C_de_to_q == 0", "invalid_inputs", t0)
        if c.pitch_guard:
            params = self._pitch_plausible(params)
        if c.path_coeff_max > 0:
            params = self._plausible(params)
        if c.param_smoothing_s > 0:
            params = self._smoothed(params)
        tau, N = self.tau, self.N
        T_k = params.t_f - k * tau
        if T_k <= 0.0:
            return self._hold(u_prev, "InvalidInput", "t_f is not in the future", "invalid_inputs", t0)
        with np.errstate(all="ignore"):
            A, B, e0 = lti_matrices(params, tau)
        if self.kalman is not None:
            tp, th = self._filtered(k, params, A, B, e0, u_prev, tp, th, measured)
        x0 = transformed_state(params, tau, k, tp, th)
        with np.errstate(all="ignore"):
            z0 = A @ x0 + B * (u_prev - e0)          # x~(k+1): fixed by the previous command
        if not (np.all(np.isfinite(A)) and np.all(np.isfinite(z0)) and math.isfinite(e0)):
            return self._hold(u_prev, "NonFiniteInput", "prediction not finite", "invalid_inputs", t0, N)
        return PlanProblem(k, params, A, B, e0, x0, z0, u_prev)

    def ahead(self, problem: "PlanProblem", u_rad: float) -> "PlanProblem | None":
        """The next frame's problem from ``problem`` (frame ``k``'s) and frame ``k``'s command
        ``u_rad``: the state one frame on by the plan's own model (``x~(k+1)``, which the
        previous command fixes), the same guarded parameters. None where the next frame's
        time to go is not positive or the prediction not finite (counted ``invalid_inputs``)."""
        p = problem
        k = p.k + 1
        u = float(u_rad)
        if not p.params.t_f - k * self.tau > 0.0:
            self.counters["invalid_inputs"] += 1
            return None
        with np.errstate(all="ignore"):
            z0 = p.A @ p.z0 + p.B * (u - p.e0)
        if not (np.all(np.isfinite(z0)) and math.isfinite(u)):
            self.counters["invalid_inputs"] += 1
            return None
        return PlanProblem(k, p.params, p.A, p.B, p.e0, p.z0, z0, u)

    def solve(self, problem: "PlanProblem", counters: dict, t0: float | None = None) -> ControlResult:
        """The plan of ``problem``: its QP solved, the first input (a failure holds
        ``problem.u_prev_rad``). Counts into ``counters`` (:attr:`counters`, or a caller's dict
        where the solve runs on another thread)."""
        t0 = time.perf_counter() if t0 is None else t0
        c, N = self.cfg, self.N
        params, k, A, B, e0, x0, z0, u_prev = (problem.params, problem.k, problem.A, problem.B, problem.e0,
                                               problem.x0, problem.z0, problem.u_prev_rad)
        with np.errstate(all="ignore"):
            if c.formulation == "sparse":
                res, y1_of = self._solve_sparse(params, k, A, B, e0, z0, u_prev)
            else:
                res, y1_of = self._solve_condensed(params, k, x0, u_prev)
        if res is None:
            return self._hold(u_prev, "NonFiniteInput", "prediction not finite", "invalid_inputs", t0, N,
                              counters=counters)
        solve_ms = res.solve_time_s * 1e3
        if not res.ok:
            return self._hold(u_prev, res.status, f"solver status {res.status}", "solver_failures", t0, N, solve_ms,
                              counters=counters)
        plan = np.clip(res.x[:self.nu][self.block_of], -self.limit_rad, self.limit_rad)
        if not np.all(np.isfinite(plan)):
            return self._hold(u_prev, "NonFiniteSolution", "non-finite plan", "solver_failures", t0, N, solve_ms,
                              counters=counters)
        viol = 0.0
        if y1_of is not None:
            y1 = y1_of(res.x)
            over = np.maximum(0.0, np.maximum(y1 - self.y1_max, self.y1_min - y1))
            viol = float(over.max()) / DEG
            if np.any(np.abs(y1 - self.y1_max) < 1e-4) or np.any(np.abs(y1 - self.y1_min) < 1e-4) or viol > 0:
                counters["fov_active"] = counters.get("fov_active", 0) + 1
            if viol > 1e-3:
                counters["fov_violations"] = counters.get("fov_violations", 0) + 1
        counters["solved"] = counters.get("solved", 0) + 1
        u = float(plan[0])
        return ControlResult(u, u / DEG, True, res.status, solve_ms, viol, plan, None, N,
                             (time.perf_counter() - t0) * 1e3)

    def _filtered(self, k, params, A, B, e0, u_prev, tp, th, measured):
        """The Kalman filter's outputs at ``k - 1`` and ``k`` (the estimate's, on a restart)."""
        out = self.kalman.update(k, params, A, B, e0, u_prev, tp, th, measured)
        if out is None:
            self.counters["kalman_restarts"] += 1
            return tp, th
        return out

    def _pitch_plausible(self, params: ModelParams) -> ModelParams:
        """``pitch_guard``: ``params`` with a pitch equation of the right signs.

        A statically stable airframe with a conventional elevator has a restoring pitch
        stiffness, pitch damping and a nose-down elevator (``C_theta_to_q``, ``C_q_to_q``,
        ``C_de_to_q`` all negative; the oracle's fits always have them). A fit of a few seconds'
        quantized outputs can come out with any of them positive; planned on, a positive
        ``C_de_to_q`` drives the elevator to its limit the wrong way and a positive stiffness
        asks for active stabilisation. The pitch set (:data:`PITCH_SET`) is held together, so
        the trim term ``C_de_to_q delta_0`` stays one fit's.
        """
        if params.C_theta_to_q < 0 and params.C_q_to_q < 0 and params.C_de_to_q < 0:
            self.held_pitch = params
            return params
        src = self.held_pitch if self.held_pitch is not None else self.pitch_prior
        if src is None:
            return params
        self.counters["pitch_held"] += 1
        return dataclasses.replace(params, **{name: getattr(src, name) for name in PITCH_SET})

    def _plausible(self, params: ModelParams) -> ModelParams:
        """``params`` with flight-path coefficients the plan can trust (module docstring)."""
        c = self.cfg
        lo, hi = c.path_coeff_min, c.path_coeff_max
        th_lo, th_hi = c.theta0_min_deg * DEG, c.theta0_max_deg * DEG
        cvv = min(max(params.C_v_to_v, lo), hi)
        ctv = min(max(params.C_theta_to_v, lo), hi)
        inside = cvv == params.C_v_to_v and ctv == params.C_theta_to_v and th_lo <= params.theta_0 <= th_hi
        if c.path_fallback == "hold_all":
            # an implausible path triple comes from a fit whose other parameters (pitch
            # dynamics, elevator trim) are as suspect: hold the whole latest plausible estimate
            if inside:
                self.held_params = params
                return params
            held_all = self.held_params if self.held_params is not None else self.prior
            if held_all is not None:
                self.counters["param_clipped"] += 1
                return dataclasses.replace(held_all, t_f=params.t_f)
        if c.path_fallback == "hold":
            if inside:
                self.held_path = (params.C_v_to_v, params.C_theta_to_v, params.theta_0)
                return params
            held = self.held_path
            if held is None and self.prior is not None:
                held = (self.prior.C_v_to_v, self.prior.C_theta_to_v, self.prior.theta_0)
            if held is not None:
                self.counters["param_clipped"] += 1
                return dataclasses.replace(params, C_v_to_v=held[0], C_theta_to_v=held[1], theta_0=held[2])
        if self.prior is not None and (cvv != params.C_v_to_v or ctv != params.C_theta_to_v):
            # path_fallback "airframe": the airframe's offline-identified coefficients
            cvv, ctv = self.prior.C_v_to_v, self.prior.C_theta_to_v
        # the estimator identifies the offset b = C_theta_to_v theta_0 (model.py's offset
        # form); theta_0 = b / C_theta_to_v is wild when C_theta_to_v ~ 0: keep b
        th0 = params.C_theta_to_v * params.theta_0 / ctv
        th0 = min(max(th0, th_lo), th_hi)
        if cvv != params.C_v_to_v or ctv != params.C_theta_to_v or th0 != params.theta_0:
            self.counters["param_clipped"] += 1
            params = dataclasses.replace(params, C_v_to_v=cvv, C_theta_to_v=ctv, theta_0=th0)
        return params

    def _smoothed(self, params: ModelParams) -> ModelParams:
        """``param_smoothing_s``: the low-passed parameters, with ``params``' own t_f.

        The identified parameters move from frame to frame by more than the airframe does
        (the estimator refits every frame on intervals tenths of a degree wide); each move
        re-plans, and the plan's first input jumps with it.
        """
        a = params.as_array()
        if self.filtered is None:
            self.filtered = a
        else:
            self.filtered = self.filtered + self.tau / (self.cfg.param_smoothing_s + self.tau) * (a - self.filtered)
        return dataclasses.replace(ModelParams.from_array(self.filtered), t_f=params.t_f)

    def _stage_rows(self, tau: float, T_prev=None):
        """(weight, a) of every stage row: value = a . z_j in degrees.

        With ``p_time_tgo_frac`` the P row's weight is a vector over the plan frames
        (``T_prev``: their times to go T_{m_j - 1}, as in :meth:`_fov_rows`).
        """
        c = self.cfg
        rows = []
        if c.q_p > 0 and c.p_time_tgo_frac > 0:
            p_eff = np.maximum(c.p_time_s, c.p_time_tgo_frac * np.asarray(T_prev, dtype=float))
            rows.append((c.q_p / p_eff**2, np.array([1.0, 0, 0, 0]) / DEG))
        elif c.q_p > 0:
            rows.append((c.q_p, np.array([1.0 / c.p_time_s, 0, 0, 0]) / DEG))
        if c.q_v > 0:
            rows.append((c.q_v, np.array([-1.0 / tau, 0, 1.0 / tau, 0]) / DEG))
        if c.q_q > 0:
            rows.append((c.q_q, np.array([0, 1.0 / tau, 0, -1.0 / tau]) / DEG))
        if c.q_th > 0:
            rows.append((c.q_th, np.array([0, 1.0, 0, 0]) / DEG))
        return rows

    def _times_to_go(self, params: ModelParams, k: int):
        """T_{m_j - 1} of the plan frames j = 1..N [s] (P(m) = T_{m-1} theta_p(m))."""
        return params.t_f - (k + np.arange(1, self.N + 1)) * self.tau

    def _fov_rows(self, params: ModelParams, k: int):
        """Frames of the plan with field-of-view rows, and each row's a (y1 = a . z_j - theta_0)."""
        T_prev = self._times_to_go(params, k)
        use = self.soft_frames[T_prev[self.soft_frames] >= self.cfg.fov_min_tgo_s]
        a1 = np.zeros((use.size, 4))
        a1[:, 0] = 1.0 / T_prev[use]
        a1[:, 1] = -1.0
        return use, a1

    def _solve(self, P, q, rows: dict):
        """One QP (``rows``: :func:`harness.control.qp.solve_qp`'s keyword arguments) with
        Clarabel; the one place the plan's QP meets the solver (``make bench`` records it here)."""
        return qp.solve_qp(P, q, **rows, settings=self.settings)

    def _solve_sparse(self, params: ModelParams, k: int, A, B, e0: float, z0, u_prev: float):
        """The QP over the inputs and the predicted states, the model as equality rows.

        Variables ``[V (n_u), Z (4N), slacks]`` (V: the block inputs, U = V without move
        blocking); the same minimizer as the condensed
        problem (tested), with a banded, sparse structure Clarabel solves in a few ms.
        The matrices are built from index triplets in one CSC conversion each (building
        them from scipy.sparse blocks cost more than the solve): entry by entry the same
        floating-point values as the block form (tests/unit/control/test_landing_sparse.py compares
        them bit for bit with it).
        """
        c, tau, N, nu = self.cfg, self.tau, self.N, self.nu
        nz = 4 * N
        j = np.arange(N)
        ju = np.arange(nu)
        wj = np.ones(N)
        wj[-1] += c.q_term
        # stage costs: one 4x4 block per plan frame
        Q4 = np.zeros((4, 4))
        w_p = None
        for w, a in self._stage_rows(tau, self._times_to_go(params, k)):
            if np.ndim(w):
                w_p = w              # the scheduled P row: its own weight per plan frame
            else:
                Q4 += w * np.outer(a, a)
        r = c.r_du / DEG**2
        # input change: 2 r D'D (D = I - shift), tridiagonal with diagonal 2 (1 at the end) and -1;
        # held inputs change only from block to block
        dtd = np.full(nu, 2.0)
        dtd[-1] = 1.0
        rows = [ju, ju[:-1], ju[1:]]
        cols = [ju, ju[1:], ju[:-1]]
        vals = [dtd * (2.0 * r), np.full(nu - 1, -1.0 * (2.0 * r)), np.full(nu - 1, -1.0 * (2.0 * r))]
        d = np.zeros(nu)
        d[0] = u_prev
        q_u = -2.0 * r * (d - np.concatenate([d[1:], [0.0]]))       # -2 r D'd
        if c.r_u > 0:
            ru = c.r_u / DEG**2
            rows.append(ju)
            cols.append(ju)
            vals.append((2.0 * ru) * self.block_len)
            q_u = q_u - (2.0 * ru * e0) * self.block_len
        qa, qb = np.nonzero(Q4)
        base = nu + 4 * j[:, None]
        rows.append((base + qa).ravel())
        cols.append((base + qb).ravel())
        vals.append(((2.0 * wj)[:, None] * Q4[qa, qb]).ravel())
        if w_p is not None:
            # on the P entry (index 0) of each plan frame's block
            rows.append(nu + 4 * j)
            cols.append(nu + 4 * j)
            vals.append(2.0 * wj * w_p / DEG**2)
        # model: z_1 - B u_0 = A z_0 - B e0;  z_j - A z_{j-1} - B u_{j-1} = -B e0
        ba = np.flatnonzero(B)
        aa, ab = np.nonzero(A)
        jj = j[1:, None]
        er = [(4 * j[:, None] + ba).ravel(), np.arange(nz), (4 * jj + aa).ravel()]
        ec = [np.repeat(self.block_of, ba.size), nu + np.arange(nz), (nu + 4 * (jj - 1) + ab).ravel()]
        ev = [np.tile(-B[ba], N), np.ones(nz), np.tile(-A[aa, ab], N - 1)]
        b_eq = np.tile(-B * e0, N)
        b_eq[:4] += A @ z0
        # soft rows lo <= g . z <= hi (degrees), one slack each: [g z - s <= hi; -g z - s <= -lo]
        ir, ic, iv, b_rows = [], [], [], []
        n_s = m_in = 0

        def soft(frame, entry, value, h_hi, h_lo):
            """Rows of the plan frames ``frame`` (m), each with the coefficients ``value``
            (m, n) on the entries ``entry`` (n) of its state."""
            nonlocal n_s, m_in
            m = frame.size
            zc = (nu + 4 * frame[:, None] + entry).ravel()
            rr = np.repeat(np.arange(m), entry.size)
            for sign, h in ((1.0, h_hi), (-1.0, -h_lo)):
                ir.extend([m_in + rr, m_in + np.arange(m)])
                ic.extend([zc, nz + nu + n_s + np.arange(m)])
                iv.extend([(sign * value).ravel(), np.full(m, -1.0)])
                b_rows.append(np.broadcast_to(np.asarray(h, dtype=float), (m,)))
                m_in += m
            n_s += m

        G_fov = None
        sj = self.soft_frames
        ns = sj.size
        if c.fov:
            use, a1 = self._fov_rows(params, k)
            if use.size:
                g = a1.ravel() / DEG
                G_fov = sp.csc_matrix((g, (np.repeat(np.arange(use.size), 4), (4 * use[:, None] + np.arange(4)).ravel())),
                                      shape=(use.size, nz))
                # a1's entries 2 and 3 are 0
                soft(use, np.array([0, 1]), g.reshape(-1, 4)[:, :2],
                     self.y1_max / DEG + params.theta_0 / DEG, self.y1_min / DEG + params.theta_0 / DEG)
        if c.pitch_band:
            soft(sj, np.array([1]), np.full((ns, 1), 1.0 / DEG),
                 np.full(ns, c.pitch_max_deg - params.theta_0 / DEG), np.full(ns, c.pitch_min_deg - params.theta_0 / DEG))
        if c.theta_v_band_deg > 0:
            ap = np.array([-1.0 / tau, 0.0, 1.0 / tau, 0.0]) / DEG
            soft(sj, np.array([0, 2]), np.tile(ap[[0, 2]], (ns, 1)),
                 np.full(ns, c.theta_v_band_deg), np.full(ns, -c.theta_v_band_deg))
        if c.du_max_deg > 0:
            dm = c.du_max_deg * DEG
            for sign in (1.0, -1.0):
                ir.extend([m_in + ju, m_in + ju[1:]])
                ic.extend([ju, ju[:-1]])
                iv.extend([np.full(nu, sign * 1.0), np.full(nu - 1, sign * -1.0)])
                m_in += nu
            b_rows += [dm + d, dm - d]
        n = nu + nz + n_s
        P = sp.csc_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))), shape=(n, n))
        q = np.concatenate([q_u, np.zeros(nz), np.full(n_s, c.fov_penalty * c.soft_row_frames)])
        lim = np.full(nu, self.limit_rad)
        lb = np.concatenate([-lim, np.full(nz, -np.inf), np.zeros(n_s)])
        ub = np.concatenate([lim, np.full(nz, np.inf), np.full(n_s, np.inf)])
        scale = np.concatenate([lim, np.full(nz, DEG), np.ones(n_s)])
        A_eq = sp.csc_matrix((np.concatenate(ev), (np.concatenate(er), np.concatenate(ec))), shape=(nz, n))
        A_in = b_in = None
        if m_in:
            A_in = sp.csc_matrix((np.concatenate(iv), (np.concatenate(ir), np.concatenate(ic))), shape=(m_in, n))
            b_in = np.concatenate(b_rows)
        res = self._solve(P, q, dict(A_eq=A_eq, b_eq=b_eq, A_in=A_in, b_in=b_in, lb=lb, ub=ub, scale=scale))
        if G_fov is None:
            return res, None
        return res, (lambda x: (G_fov @ x[nu:nu + nz]) * DEG - params.theta_0)

    def _solve_condensed(self, params: ModelParams, k: int, x0, u_prev: float):
        """The QP over the inputs alone, the states eliminated (dense; the reference)."""
        c, tau, N, nu = self.cfg, self.tau, self.N, self.nu
        f, S, e0 = self.predictions(params, x0, u_prev)
        if not (np.all(np.isfinite(f)) and np.all(np.isfinite(S))):
            return None, None
        row_defs = self._stage_rows(tau, self._times_to_go(params, k))
        # L V + l over all stage rows (V in rad, deviation form V - e0 folded into l)
        fz = f[1:]                     # (N, 4)
        Sz = S[1:]                     # (N, 4, n_u)
        wj = np.ones(N)
        wj[-1] += c.q_term
        g = np.zeros(nu)
        ones = np.ones(nu)
        # the Hessian and the stage rows' maps depend on the model and the weights alone
        # (kept while both are the same, see _model_terms)
        key = tuple((np.asarray(w).tobytes(), a.tobytes()) for w, a in row_defs)
        if self._hessian is None or self._hessian[0] != key:
            H = np.zeros((nu, nu))
            maps = []
            for w, a in row_defs:
                Lr = np.einsum("c,jcn->jn", a, Sz)           # (N, n_u)
                W = w * wj
                H += Lr.T @ (W[:, None] * Lr)
                maps.append(Lr)
            # input change (deg per frame; held inputs change from block to block) and input offset
            D = np.eye(nu) - np.eye(nu, k=-1)
            H += (c.r_du / DEG**2) * D.T @ D
            if c.r_u > 0:
                H += (c.r_u / DEG**2) * np.diag(self.block_len)
            self._hessian = (key, maps, D, 2.0 * H)
        _, maps, D, P = self._hessian
        for (w, a), Lr in zip(row_defs, maps):
            lr = fz @ a - Lr @ (ones * e0)              # value = Lr U + lr
            W = w * wj
            g += Lr.T @ (W * lr)
        d = np.zeros(nu)
        d[0] = u_prev
        r = c.r_du / DEG**2
        g += -r * D.T @ d
        if c.r_u > 0:
            ru = c.r_u / DEG**2
            g += -ru * self.block_len * e0
        q = 2.0 * g

        # soft rows lo <= L V + l <= hi (degrees), one slack each: [L V - s <= hi - l; -L V - s <= l - lo]
        groups = []                    # (L (m, n_u), l (m,), lo, hi), values in degrees
        fov_idx = None
        if c.fov:
            # y1(m) = P(m)/T_{m-1} - vartheta(m) - theta_0, m = k+1+j, T_{m-1} = t_f - (k+j) tau
            use, a1 = self._fov_rows(params, k)
            if use.size:
                Ly = np.einsum("jc,jcn->jn", a1, Sz[use])
                ly = np.einsum("jc,jc->j", a1, fz[use]) - Ly @ (ones * e0) - params.theta_0
                fov_idx = (Ly, ly)
                groups.append((Ly / DEG, ly / DEG, self.y1_min / DEG, self.y1_max / DEG))
        sj = self.soft_frames
        bands = []
        if c.pitch_band:
            # soft pitch band: theta(m) = vartheta(m) + theta_0 in [pitch_min, pitch_max] (deg)
            bands.append((np.array([0.0, 1.0, 0.0, 0.0]), params.theta_0, c.pitch_min_deg, c.pitch_max_deg))
        if c.theta_v_band_deg > 0:
            # soft flight-path band: theta_v(m-1) = (P(m-1) - P(m)) / tau within +-band (deg)
            bands.append((np.array([-1.0 / tau, 0.0, 1.0 / tau, 0.0]), 0.0, -c.theta_v_band_deg, c.theta_v_band_deg))
        for ap, off, lo_deg, hi_deg in bands:
            Lp = np.einsum("c,jcn->jn", ap, Sz[sj])
            lp = fz[sj] @ ap - Lp @ (ones * e0) + off
            groups.append((Lp / DEG, lp / DEG, lo_deg, hi_deg))
        n_s = sum(L.shape[0] for L, *_ in groups)
        n_var = nu + n_s
        # the rows from index triplets in one CSC conversion (small scipy.sparse blocks cost
        # more than the solve)
        ir, ic, iv, b_rows = [], [], [], []
        m_in = s0 = 0
        cu = np.arange(nu)
        for L, l, lo_deg, hi_deg in groups:
            m = L.shape[0]
            rm = np.arange(m)
            for sign, h in ((1.0, hi_deg - l), (-1.0, l - lo_deg)):
                ir += [m_in + np.repeat(rm, nu), m_in + rm]
                ic += [np.tile(cu, m), nu + s0 + rm]
                iv += [sign * L.ravel(), np.full(m, -1.0)]
                b_rows.append(h)
                m_in += m
            s0 += m
        if c.du_max_deg > 0:
            dm = c.du_max_deg * DEG
            for sign in (1.0, -1.0):
                ir += [m_in + cu, m_in + cu[1:]]
                ic += [cu, cu[:-1]]
                iv += [np.full(nu, sign), np.full(nu - 1, -sign)]
                m_in += nu
            b_rows += [dm + d, dm - d]
        lim = np.full(nu, self.limit_rad)
        A_in = b_in = None
        if m_in:
            A_in = sp.csc_matrix((np.concatenate(iv), (np.concatenate(ir), np.concatenate(ic))), shape=(m_in, n_var))
            b_in = np.concatenate(b_rows)
        pr, pc = np.divmod(np.arange(nu * nu), nu)
        P = sp.csc_matrix((P.ravel(), (pr, pc)), shape=(n_var, n_var))
        q = np.concatenate([q, np.full(n_s, c.fov_penalty * c.soft_row_frames)])
        lb = np.concatenate([-lim, np.zeros(n_s)])
        ub = np.concatenate([lim, np.full(n_s, np.inf)])
        scale = np.concatenate([lim, np.ones(n_s)])
        res = self._solve(P, q, dict(A_in=A_in, b_in=b_in, lb=lb, ub=ub, scale=scale))
        if fov_idx is None:
            return res, None
        Ly, ly = fov_idx
        return res, (lambda x: Ly @ x[:nu] + ly)


class _PlanAhead:
    """The plan being solved ahead, and what the plans cost (:class:`LandingMPCController`)."""

    def __init__(self):
        #: (frame it is for, the command it assumes [deg], the worker's future)
        self.pending = None
        #: this frame's problem, for the next frame's plan
        self.problem: PlanProblem | None = None
        self.worker_ms: list[float] = []
        self.late = 0
        self.frame_worker_s = 0.0
        self.frame_wait_s = 0.0

    def take(self, obs, counters: dict):
        """The plan made for frame ``obs.k`` with the command the frame holds, its counters
        merged into ``counters``; else why there is none to fly (``"no_plan"``: none was made
        for this frame, ``"plan_stale"``: it was made for another frame or command)."""
        self.frame_worker_s = self.frame_wait_s = 0.0
        if self.pending is None:
            return "no_plan"
        k, u_deg, future = self.pending
        self.pending = None
        if not future.done():
            self.late += 1
        t0 = time.perf_counter()
        res, counts, worker_s = future.result()   # waits when late; re-raises the worker's error
        self.frame_wait_s = time.perf_counter() - t0
        self.frame_worker_s = worker_s
        self.worker_ms.append(1e3 * worker_s)
        for key, n in counts.items():
            counters[key] = counters.get(key, 0) + n
        if k != obs.k or u_deg != obs.elevator_deg:
            return "plan_stale"
        return res


class LandingMPCController(EstimateController):
    """The ``landing_mpc`` controller: :class:`LandingMPC` on the estimator's identified model."""

    kind = "landing_mpc"
    Settings = LandingMPCSettings
    log_columns = MappingProxyType({"mpc_ok": "", "mpc_fov_slack_deg": float("nan")})
    violation_column = "mpc_fov_slack_deg"
    #: the class of the plan worker's solver (``plan_latency_frames`` 1): the loop's own is
    #: always :class:`LandingMPC`, whose :meth:`LandingMPC.solve` the worker's must equal
    solver_class = LandingMPC

    def __init__(self, **settings):
        super().__init__(**settings)
        self._history = OutputHistory(self.settings.state_smoothing_frames)
        #: frame of the first step since reset, and the slope guard's delay in frames
        #: (slope_guard_after_s; in frames because a difference of two k * tau times can fall
        #: a rounding short)
        self._first_k: int | None = None
        self._slope_delay_frames = 0
        self._pool: ProcessPoolExecutor | None = None
        self._ahead = _PlanAhead()

    def _solver(self, context) -> LandingMPC:
        self._history.clear()
        self._first_k = None
        self._slope_delay_frames = round(self.settings.slope_guard_after_s / context.frame_period_s)
        self.close()
        self._limit_deg = float(context.elevator_limit_deg)
        self._ahead = _PlanAhead()
        args = (self.settings, context.frame_period_s, context.elevator_limit_deg,
                context.camera.vfov_deg, context.glide_slope.gamma_r_rad)
        prior = context.aircraft.linear_model
        if self.settings.plan_latency_frames >= 1:
            # a process, not a thread: the QP's build is Python and would share the loop's
            # interpreter lock; the worker builds its own solver from the same arguments and
            # solves the plans in frame order (spawned: the loop's threads are not forked)
            self._pool = ProcessPoolExecutor(max_workers=1, mp_context=multiprocessing.get_context("spawn"),
                                             initializer=_start_plan_worker, initargs=(self.solver_class, prior, *args))
            # started before the run's first frame, so that its start-up is not the first plan's
            self._pool.submit(_plan_worker_ready).result()
        return LandingMPC(*args, prior=prior)

    def step(self, obs) -> float | None:
        """The plan's first input (:meth:`EstimateController.step`; with
        ``plan_latency_frames`` 1 the plan solved for this frame during the last), then the
        slope guard and the view guard."""
        command = super().step(obs) if self._pool is None else self._planned(obs)
        if self._first_k is None:
            self._first_k = obs.k
        if obs.measurement is not None:
            if self.settings.slope_guard_gain > 0 and obs.k - self._first_k >= self._slope_delay_frames:
                command = self._slope_guarded(obs, command)
            if self.settings.view_guard_gain > 0:
                # last: keeping the runway in view comes before the slope
                command = self._view_guarded(obs, command)
        if self._pool is not None:
            self._plan_next(obs, command)
        return command

    def close(self) -> None:
        """Stop the plan's worker (a plan still being solved is waited for)."""
        if self._pool is not None:
            self._pool.shutdown(wait=True)
            self._pool = None

    def worker_timing(self) -> tuple[float, float]:
        """This frame's ``(plan compute, wait for it)`` [s]: the compute of the plan this frame
        flies, done on the worker, and how long the frame waited for it (0, 0 inside the frame)."""
        return self._ahead.frame_worker_s, self._ahead.frame_wait_s

    def plans(self) -> dict:
        """The plans solved ahead: ``latency_frames``, ``count``, ``late`` (waited for) and
        the worker's compute per plan, ``ms_p50`` and ``ms_p99`` (machine-dependent)."""
        ms = np.array(self._ahead.worker_ms)
        return {"latency_frames": int(self.settings.plan_latency_frames), "count": int(ms.size),
                "late": int(self._ahead.late),
                "ms_p50": float(np.percentile(ms, 50)) if ms.size else None,
                "ms_p99": float(np.percentile(ms, 99)) if ms.size else None}

    def _planned(self, obs) -> float | None:
        """``plan_latency_frames`` 1: the command of the plan made for frame ``obs.k`` (None:
        hold), and this frame's problem prepared for the next (:meth:`_plan_next` submits it)."""
        self._result = None
        ahead = self._ahead
        plan = ahead.take(obs, self._mpc.counters)
        ahead.problem = None
        state = self._solver_state(obs)
        if state is not None:
            problem = self._mpc.prepare(obs.k, obs.estimate.params, *state, math.radians(obs.elevator_deg),
                                        **self._step_options(obs))
            if isinstance(problem, ControlResult):
                self._count(f"mpc_{problem.fallback or problem.status}")
            else:
                ahead.problem = problem
        if isinstance(plan, str):
            self._count(f"mpc_{plan}")
            return None
        self._result = plan
        if not plan.ok:
            self._count(f"mpc_{plan.fallback or plan.status}")
            return None
        return float(plan.elevator_deg)

    def _plan_next(self, obs, command) -> None:
        """Submit the next frame's plan: this frame's problem one frame on, with the command
        the loop will apply (``command`` clipped to the limit as the loop clips it; None holds)."""
        ahead = self._ahead
        if ahead.problem is None:
            return
        u_deg = obs.elevator_deg if command is None else float(command)
        u_deg = min(max(u_deg, -self._limit_deg), self._limit_deg)
        nxt = self._mpc.ahead(ahead.problem, math.radians(u_deg))
        ahead.problem = None
        if nxt is None:             # counted invalid_inputs by the solver (mpc_invalid_inputs)
            return
        ahead.pending = (obs.k + 1, u_deg, self._pool.submit(_solve_in_plan_worker, nxt))

    def _slope_guarded(self, obs, command):
        """``slope_guard_gain``: the command kept from flying away from the slope.

        On a wrong fit (a wrong-signed pitch stiffness, say) the plan can hold the elevator
        nose-down for seconds while the measured slope error grows below the slope. The guard
        reads the measured intervals, not the model: where ``theta_p = y1 + y2`` lies wholly
        ``d`` beyond ``slope_guard_deg`` below (above) the slope, the command is at least
        ``g d`` nose-up (nose-down) of trim (positive elevator: nose down)."""
        cfg = self.settings
        g, d0 = cfg.slope_guard_gain, cfg.slope_guard_deg * DEG
        m = obs.measurement
        below = m["y1"].lo + m["y2"].lo - d0      # theta_p > 0: below the slope
        above = -d0 - (m["y1"].hi + m["y2"].hi)
        u = obs.elevator_deg if command is None else command
        if below > 0 and u > -g * below / DEG:
            self._count("slope_guard")
            return -g * below / DEG
        if above > 0 and u < g * above / DEG:
            self._count("slope_guard")
            return g * above / DEG
        return command

    def _view_guarded(self, obs, command):
        """``view_guard_gain``: the command kept from pitching the runway out of view.

        The field-of-view and pitch-band rows hold the runway's beginning in the image and the
        pitch in its band on the plan's model; where the fit is wrong (a wrong-signed elevator
        or pitch stiffness, far out) the plan drives the elevator to a limit and the beginning
        leaves the image. The guard reads the measured intervals' centres (``y1``, and
        ``y2 = theta``), not the model, and only the elevator's sign (positive: nose down):
        ``d`` deg past an edge (the FOV rows' margin included) the command is at least ``g d``
        from trim in the direction that brings it back."""
        cfg = self.settings
        g = cfg.view_guard_gain
        y1, th = obs.measurement["y1"].mid, obs.measurement["y2"].mid
        # nose-up past an edge: the beginning low in the image, or the pitch above the band
        up = max(self._mpc.y1_min - y1, th - cfg.pitch_max_deg * DEG)
        down = max(y1 - self._mpc.y1_max, cfg.pitch_min_deg * DEG - th)
        u = obs.elevator_deg if command is None else command
        if up > 0 and u < g * up / DEG:
            self._count("view_guard")
            return g * up / DEG
        if down > 0 and u > -g * down / DEG:
            self._count("view_guard")
            return -g * down / DEG
        return command

    def _step_options(self, obs) -> dict:
        """``measured`` for the Kalman filter: the centres of frame ``k``'s intervals,
        ``theta_p = y1 + y2`` (the sum's interval) and ``theta = y2``, each with a uniform
        error over its interval; None when the frame was not measured.

        The centres, not the estimator's outputs: on the envelope's runs the estimate of
        theta_p, a point the Y-step places anywhere in its intervals to fit the model, was
        1.5-4x further from the truth (rms) than the intervals' centres (``scripts/state_error.py``)."""
        if self._mpc.kalman is None:
            return {}
        m = obs.measurement
        if m is None:
            return {"measured": None}
        (lo1, hi1), (lo2, hi2) = m["y1"], m["y2"]
        centre = (0.5 * (lo1 + hi1 + lo2 + hi2), 0.5 * (lo2 + hi2))
        sd = ((hi1 - lo1 + hi2 - lo2) / math.sqrt(12.0), (hi2 - lo2) / math.sqrt(12.0))
        return {"measured": (centre, sd)}

    def _state(self, k: int, theta_p, theta, how: str):
        """``state_smoothing_frames``: the outputs at ``k - 1`` and ``k`` from
        :class:`OutputHistory` once it holds M consecutive estimated frames."""
        if self.settings.state_smoothing_frames == 0:
            return theta_p, theta
        if how != "estimated":
            self._history.clear()      # a propagated state: not an estimate of frame k
            return theta_p, theta
        self._history.add(k, theta_p[1], theta[1])
        smoothed = self._history.smoothed(k)
        if smoothed is None:
            self._count("mpc_state_unsmoothed")
            return theta_p, theta
        return smoothed


#: the plan worker's solver (one per worker process, :func:`_start_plan_worker`)
_WORKER_MPC: LandingMPC | None = None


def _start_plan_worker(solver_class, prior, *args) -> None:
    global _WORKER_MPC
    _WORKER_MPC = solver_class(*args, prior=prior)


def _plan_worker_ready() -> bool:
    return _WORKER_MPC is not None


def _solve_in_plan_worker(problem: PlanProblem):
    """The worker's solve of ``problem``: ``(result, its counters, compute [s])``."""
    t0 = time.perf_counter()
    counts: dict = {}
    res = _WORKER_MPC.solve(problem, counts, t0)
    return res, counts, time.perf_counter() - t0


class OutputHistory:
    """The last ``M`` frames' estimates of ``theta_p`` and ``theta`` [rad], and a local quadratic.

    Each frame's estimate of its own outputs sits anywhere in its measured interval (tenths of a
    degree wide), so the pitch rate the state carries, a difference over one frame period, is
    that error times ``sqrt(2) / tau``: several deg/s at 50 fps, which the plan answers with the
    elevator. A least-squares quadratic in the frame index through the last ``M`` estimates,
    evaluated at ``k - 1`` and ``k``, keeps a signal's value and slope (no lag for a quadratic)
    and averages the frame-to-frame error.
    """

    def __init__(self, frames: int):
        self.M = int(frames)
        self.k: list[int] = []
        self.y: list[tuple[float, float]] = []
        # the fit's values at k - 1 and k are fixed linear maps of the M estimates (2 x M)
        j = np.arange(-self.M + 1, 1, dtype=float)            # frame index relative to k
        at = np.array([[1.0, -1.0, 1.0], [0.0, 0.0, 1.0]])    # [j^2, j, 1] at j = -1, 0
        self._weights = at @ np.linalg.pinv(np.vander(j, 3)) if self.M else np.zeros((2, 0))

    def clear(self) -> None:
        self.k.clear()
        self.y.clear()

    def add(self, k: int, theta_p: float, theta: float) -> None:
        if self.k and k != self.k[-1] + 1:
            self.clear()                # a frame not measured: start over
        self.k.append(int(k))
        self.y.append((float(theta_p), float(theta)))
        if len(self.k) > self.M:
            del self.k[0], self.y[0]

    def smoothed(self, k: int):
        """``((theta_p(k-1), theta_p(k)), (theta(k-1), theta(k)))`` from the fit, or None
        until ``M`` consecutive frames ending at ``k`` are held."""
        if not self.k or len(self.k) < self.M or self.k[-1] != k:
            return None
        at = self._weights @ np.asarray(self.y)                  # rows: k - 1, k
        return (float(at[0, 0]), float(at[1, 0])), (float(at[0, 1]), float(at[1, 1]))


class OutputKalman:
    """A Kalman filter of ``s = (theta_p(k-1), theta_p(k), theta(k-1), theta(k))`` [rad] on the plan's model.

    The transformed model (:func:`~harness.control.mpc.lti_matrices`) is exact for the
    identified parameters: ``x~(k) = A x~(k-1) + B (u(k-2) - e0)``, ``u(k-2)`` the elevator
    held over frame ``k-2 -> k-1``, and ``x~(k) = D_k s(k) + d`` is affine in ``s``
    (:func:`~harness.control.mpc.transformed_state`), so ``s`` propagates as
    ``s(k) = D_k^-1 (A (D_{k-1} s(k-1) + d) + B (u(k-2) - e0) - d)`` with every frame's
    (guarded) parameters. Process noise on the new ``theta_p(k)`` and ``theta(k)``
    covers the fit's model error; the measurement is frame ``k``'s
    ``(theta_p, theta)`` from its intervals' centres, the widths as its noise. The pitch rate
    the plan sees is the difference of the filtered ``theta`` (model-consistent, with the
    elevator's effect predicted) instead of the difference of two estimates, each
    anywhere in an interval tenths of a degree wide.

    With ``path_bias_rad > 0`` a fifth state ``beta`` (constant, prior standard deviation
    ``path_bias_rad``) is the plan model's error in the flight-path angle: since
    ``P(k) - P(k-1) = -tau theta_v(k-1)``, it enters the prediction of ``P(k)`` as
    ``-tau beta``. Where the path coefficients are wrong (held, or the airframe's in another
    wind) the four-state filter, trusting its ``theta_p`` model, drifts off the centres.
    """

    def __init__(self, frame_period_s: float, theta_p_noise_rad: float, theta_noise_rad: float,
                 path_bias_rad: float = 0.0):
        self.tau = float(frame_period_s)
        self.n = 5 if path_bias_rad > 0 else 4
        self.Q = np.zeros((self.n, self.n))
        self.Q[1, 1], self.Q[3, 3] = theta_p_noise_rad ** 2, theta_noise_rad ** 2
        self.bias_var = float(path_bias_rad) ** 2
        #: the measured components of s
        self.H = np.zeros((2, self.n))
        self.H[0, 1] = self.H[1, 3] = 1.0
        self.clear()

    def clear(self) -> None:
        self.k: int | None = None
        self.s = self.S = None
        self.u_prev = 0.0

    def _D(self, params: ModelParams, k: int):
        tau = self.tau
        D = np.zeros((4, 4))
        D[0, 1] = params.t_f - (k - 1) * tau
        D[1, 3] = 1.0
        D[2, 0] = params.t_f - (k - 2) * tau
        D[3, 2] = 1.0
        return D, np.array([0.0, -params.theta_0, 0.0, -params.theta_0])

    def update(self, k: int, params: ModelParams, A, B, e0: float, u_prev: float, theta_p, theta, measured):
        """Filtered ``((theta_p(k-1), theta_p(k)), (theta(k-1), theta(k)))``, or None when the
        filter (re)starts here from the estimate ``theta_p``, ``theta`` (the first frame, a
        frame not stepped, a non-finite result). ``measured``: frame ``k``'s
        ``((theta_p, theta), (sd_theta_p, sd_theta))``, or None (predict only)."""
        meas_sd = None if measured is None else measured[1]
        restart = self.k is None or k != self.k + 1
        if not restart:
            with np.errstate(all="ignore"):
                D0, d = self._D(params, k - 1)
                D1, _ = self._D(params, k)
                F = np.eye(self.n)
                F[:4, :4] = np.linalg.solve(D1, A @ D0)
                g = np.zeros(self.n)
                g[:4] = np.linalg.solve(D1, A @ d + B * (self.u_prev - e0) - d)
                if self.n == 5:
                    F[:4, 4] = np.linalg.solve(D1, np.array([-self.tau, 0.0, 0.0, 0.0]))
                s = F @ self.s + g
                S = F @ self.S @ F.T + self.Q
                if meas_sd is not None:
                    R = np.diag(np.maximum(np.asarray(meas_sd, dtype=float), 1e-9) ** 2)
                    innovation = np.asarray(measured[0], dtype=float) - self.H @ s
                    K = np.linalg.solve(self.H @ S @ self.H.T + R, self.H @ S).T
                    s = s + K @ innovation
                    S = (np.eye(self.n) - K @ self.H) @ S
                    S = 0.5 * (S + S.T)
            restart = not (np.all(np.isfinite(s)) and np.all(np.isfinite(S)))
        if restart:
            if meas_sd is None:
                self.clear()
                return None
            sd_p, sd_t = (max(float(x), 1e-9) for x in meas_sd)
            s = np.array([theta_p[0], theta_p[1], theta[0], theta[1], 0.0][:self.n], dtype=float)
            S = np.diag([sd_p ** 2, sd_p ** 2, sd_t ** 2, sd_t ** 2, self.bias_var][:self.n])
        self.k, self.s, self.S, self.u_prev = k, s, S, float(u_prev)
        if restart:
            return None
        return (float(s[0]), float(s[1])), (float(s[2]), float(s[3]))
