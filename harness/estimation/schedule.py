"""Parameter estimation on its own clock, off the control path.

The estimator's fit (the quantized estimator's alternating QPs, the basic estimator's least
squares) is what makes a frame expensive; parameters drift slowly, so it need not run in every
frame. :class:`ScheduledEstimator` takes every frame's measurement, starts a fit every
``period_frames`` frames, and lets the fit started after frame ``k`` (on the frames up to ``k``)
take effect at frame ``k + latency_frames``. Between updates the controller flies on the latest
update's parameters, with the state predicted from its last fitted frames through the model and
the elevator inputs applied since (:func:`~harness.estimation.estimator.predict_state_outputs`).

With ``latency_frames >= 1`` the fits run on one worker while the loop goes on: a process,
which holds its own copy of the estimator as it was after its ``reset`` (an estimator that
cannot be pickled, a plug-in's, runs on a thread instead: the fits' Python then shares the
loop's interpreter lock, which slows both). The worker takes the estimator's calls in frame
order and is the only code that touches the estimator, so what each update computes, and the
frame it takes effect at, do not depend on the machine's speed or load: the run's bytes are
the same on a fast or a slow machine, on a process or a thread. When an update is not done by
its frame the loop waits for it and counts it late (:attr:`ScheduledEstimator.late_updates`).
"""

from __future__ import annotations

import collections
import dataclasses
import multiprocessing
import pickle
from concurrent.futures import Future, ProcessPoolExecutor, ThreadPoolExecutor
from types import MappingProxyType

import numpy as np

from harness.estimation.estimator import predict_state_outputs
from harness.interfaces import Estimate, member

#: the fitted frames an update keeps for the control path's state prediction (the estimator's
#: state_lag_frames are at most 500)
KEPT_FRAMES = 512


@dataclasses.dataclass(frozen=True)
class FittedFrames:
    """What an update leaves for the control path: its last fitted frames and their outputs,
    and the elevator inputs applied so far (the loop's own list, read up to the frame asked)."""

    frames: np.ndarray
    Y: np.ndarray
    inputs_rad: list
    tau: float

    def predicted_state_outputs(self, k: int, params, lag: int | None = None):
        """As :meth:`harness.estimation.estimator.QuantizedEstimator.predicted_state_outputs`,
        from this update's fitted frames."""
        # the inputs are read by index up to k - 1 (the loop has appended them by frame k)
        return predict_state_outputs(self.frames, self.Y, self.inputs_rad, self.tau, k, params, lag)


@dataclasses.dataclass
class _Update:
    k: int
    future: Future


class ScheduledEstimator:
    """An estimator whose fits run every ``period_frames`` frames and take effect
    ``latency_frames`` frames later (the estimator's own clock).

    Parameters
    ----------
    inner : estimator
        a built-in estimator (its ``step`` takes ``fit=False`` to take a measurement only).
    period_frames : int
        a fit starts after every frame ``k`` with ``k % period_frames == 0``.
    latency_frames : int
        the fit started after frame ``k`` takes effect at frame ``k + latency_frames``; 0: at
        frame ``k`` itself, computed inside the frame; >= 1: on a worker.
    worker : {"process", "thread"}
        with ``latency_frames >= 1``: the worker is a process holding a copy of the estimator
        (a thread where the estimator cannot be pickled or keeps no fitted frames), or a thread.
    """

    def __init__(self, inner, period_frames: int, latency_frames: int, worker: str = "process"):
        if worker not in ("process", "thread"):
            raise ValueError(f"worker: {worker!r} is not 'process' or 'thread'")
        self.inner = inner
        self.period_frames = int(period_frames)
        self.latency_frames = int(latency_frames)
        self.worker = worker
        self.needs_truth = bool(member("estimator", inner, "needs_truth"))
        self._pool = None

    # -- the estimator's verbs
    def reset(self, context) -> None:
        self.inner.reset(context)
        self.close()
        self._tau = float(context.frame_period_s)
        self._inputs: list[float] = []         # elevator [rad] over j -> j + 1, j = 0, 1, ...
        self._pending: collections.deque[_Update] = collections.deque()
        self._current: Estimate | None = None
        self._worker_ms_now = 0.0
        self._error: BaseException | None = None   # the first error a measurement-only call raised
        #: updates that were not done by the frame they take effect at (the loop waited)
        self.late_updates = 0
        #: compute [ms] of every update that fitted, in the order they took effect
        self.update_ms: list[float] = []
        self._counts: dict | None = None
        self.worker_kind = None
        if self.latency_frames >= 1:
            state = None
            if self.worker == "process" and member("estimator", self.inner, "fitted_frames") is not None:
                try:
                    state = pickle.dumps(self.inner)
                except Exception:    # a plug-in that cannot be pickled: a thread
                    state = None
            if state is None:
                self._pool, self.worker_kind = ThreadPoolExecutor(max_workers=1, thread_name_prefix="estimator"), "thread"
            else:
                # spawned: the loop's threads are not forked
                self._pool = ProcessPoolExecutor(max_workers=1, mp_context=multiprocessing.get_context("spawn"),
                                                 initializer=_start_worker, initargs=(state,))
                self.worker_kind = "process"
                # started before the run's first frame, so that its start-up is not the first update's
                self._pool.submit(_worker_counters).result()
        self._unread: collections.deque[Future] = collections.deque()

    def step(self, k: int, measurement, elevator_prev_rad: float, truth=None) -> Estimate:
        """Take frame ``k``'s measurement; the estimate in effect at frame ``k``."""
        if k >= 1:
            self._inputs.append(float(elevator_prev_rad))
        fit = k % self.period_frames == 0
        args = (k, measurement, elevator_prev_rad) + ((truth,) if self.needs_truth else ())
        if self._error is not None:
            raise self._error
        if self._pool is None:
            est = self._call(args, fit)
            if fit:
                self._take(est)
        else:
            self._raise_unread()
            call = self._call if self.worker_kind == "thread" else _worker_call
            future = self._pool.submit(call, args, fit)
            if fit:
                self._pending.append(_Update(k, future))
            else:
                self._unread.append(future)
            while self._pending and self._pending[0].k + self.latency_frames <= k:
                update = self._pending.popleft()
                if not update.future.done():
                    self.late_updates += 1
                self._take(update.future.result())      # waits when late; re-raises the worker's error
        return self._in_effect(k)

    def close(self) -> None:
        """Stop the worker once it has taken every frame given to it (so that what the
        estimator counted does not depend on the machine's speed); a reset starts a new one."""
        if self._pool is not None:
            if self.worker_kind == "process":
                try:
                    self._counts = self._pool.submit(_worker_counters).result()
                except Exception:     # the worker failed: its error was raised, or is raised below
                    self._counts = {}
            self._pool.shutdown(wait=True)
            self._pool = None

    def counters(self) -> dict:
        if self.worker_kind == "process":
            if self._counts is None and self._pool is not None:
                self._counts = self._pool.submit(_worker_counters).result()
            return dict(self._counts or {})
        counts = member("estimator", self.inner, "counters")
        return dict(counts()) if counts is not None else {}

    # -- internals
    def _call(self, args, fit: bool):
        """One call of the inner estimator (inside the frame, or on a worker thread): the
        estimate, and after a fit the estimator's last fitted frames (:func:`_step`)."""
        if self._error is not None:
            raise self._error      # the estimator's state is not to be trusted after an error
        try:
            return _step(self.inner, args, fit)
        except BaseException as exc:
            if self._error is None:
                self._error = exc  # a measurement-only call's future is never read: raised at the next frame
            raise

    def _raise_unread(self) -> None:
        """Raise the error of a measurement-only call the worker has finished, if one failed."""
        while self._unread and self._unread[0].done():
            exc = self._unread.popleft().exception()
            if exc is not None:
                raise exc

    def _take(self, result) -> None:
        """An update takes effect: the estimate in effect from this frame on."""
        est, fitted = result
        if self.worker_kind == "process":
            est = dataclasses.replace(est, fallbacks=MappingProxyType(est.fallbacks))
        if fitted is not None:
            est = dataclasses.replace(est, source=FittedFrames(*fitted, self._inputs, self._tau))
        compute_ms = est.a_step_ms + est.y_step_ms
        if est.iterations > 0:       # a fit ran (not: still collecting, or no new frame)
            self.update_ms.append(compute_ms)
        self._current = est
        self._worker_ms_now = compute_ms if self._pool is not None else 0.0

    def _in_effect(self, k: int) -> Estimate:
        worker_ms, self._worker_ms_now = self._worker_ms_now, 0.0
        cur = self._current
        if cur is None:
            return Estimate(k=k, ok=False, params=None, y_hat=None, y_hat_frames=(), cost=float("nan"),
                            iterations=0, status=("awaiting_update",), a_step_ms=0.0, y_step_ms=0.0,
                            worker_ms=worker_ms)
        # the update's parameters, dated to frame k: its state is predicted from its fitted
        # frames unless they are k - 1 and k (an update taking effect at its own frame)
        held = cur.k != k
        return dataclasses.replace(
            cur, k=k, worker_ms=worker_ms,
            a_step_ms=0.0 if held else cur.a_step_ms, y_step_ms=0.0 if held else cur.y_step_ms,
            y_qp_ms=0.0 if held else cur.y_qp_ms,
            iterations=0 if held else cur.iterations,
            status=("held",) if held else cur.status)


def _step(inner, args, fit: bool):
    """``inner.step(*args, fit=fit)``, and after a fit its last fitted frames and outputs
    (None: it keeps none, or no fit)."""
    est = inner.step(*args, fit=fit)
    fitted = member("estimator", inner, "fitted_frames") if fit else None
    return est, (fitted(KEPT_FRAMES) if fitted is not None else None)


#: the worker process's estimator, and the first error it raised (its state is not to be
#: trusted after one: every later call raises it again)
_WORKER = None
_WORKER_ERROR: BaseException | None = None


def _start_worker(state: bytes) -> None:
    global _WORKER
    _WORKER = pickle.loads(state)


def _worker_call(args, fit: bool):
    """:func:`_step` on the worker process's estimator. The estimate crosses back without its
    ``source`` (the estimator itself; the loop's side dates it with the fitted frames) and
    with its ``fallbacks`` as a plain dict (a read-only view does not pickle)."""
    global _WORKER_ERROR
    if _WORKER_ERROR is not None:
        raise _WORKER_ERROR
    try:
        est, fitted = _step(_WORKER, args, fit)
    except BaseException as exc:
        _WORKER_ERROR = exc
        raise
    return dataclasses.replace(est, source=None, fallbacks=dict(est.fallbacks)), fitted


def _worker_counters() -> dict:
    counts = member("estimator", _WORKER, "counters")
    return dict(counts()) if counts is not None else {}
