"""Per-frame cost benchmark (``make bench``).

Flies the scenario (default headwind5: the defaults, the landing MPC) for every estimator
configuration and start distance, and writes ``bench.json`` with, per case,
the figure of merit, ``frame_cost_ratio_p99`` (per-frame compute
p99 over the image pipeline's p50, :func:`harness.flight.metrics.frame_cost_ratio_p99`:
a ratio measured in one run, so that it does not depend on the machine's
speed), the per-stage p50 / p99 / max [ms] and the repeats' spread; then the
paper MPC's QP solved by the harness's Clarabel path against OSQP warm-started
(:func:`mpc_qp_bench`, on ``--mpc-qp-scenario``, default headwind5-paper-mpc) and, when the
timed scenario flies the landing MPC, that MPC's QP of the timed scenario with ``--set`` at
its own start (:func:`landing_qp_bench`, ``landing_qp`` in bench.json, with that run's solver
floor). ``--floor-configs`` measures the solver floor (:func:`solver_floor`: the ratio a run
would have if every line of Python outside the image pipeline were free, only Clarabel's own
time left) of each named configuration at each start distance (``solver_floor`` in
bench.json).

Each configuration is ``WINDOW[:ITERATIONS]`` (``estimator.window`` and, if
given, ``estimator.iterations``). Each case is flown ``--repeats`` times; the
runs are deterministic (checked), so each frame counts with its fastest
repeat (the repeat with the least compute on that frame, every stage of it):
that takes out the VM's sporadic stalls. Each repeat's own ratio is reported
beside it (``ratio_per_repeat``). A case whose first run takes longer than
:data:`REPEAT_BUDGET_S` (the full batch from 1500 m) is flown once. ``make
bench`` takes about 10 minutes on a 2-core machine, ``--quick`` about 2. Statistics are over the frames where the
estimator runs (:data:`harness.flight.metrics.FULL_PIPELINE_PHASES`).

Start distances beyond :data:`ENGAGE_OUT_M` engage the controller when
:data:`ENGAGE_OUT_M` out (at the start speed over the ground): from 1500 m
with engagement at 3 s the paper's MPC loses the runway within 2 s, and the
bench would time 200 frames instead of an approach. One process, BLAS pinned
to one thread (the Makefile exports the variables), as in a sweep worker.

Usage: python scripts/bench.py [--out bench.json] [--scenario scenarios/headwind5.yaml]
       [--mpc-qp-scenario scenarios/headwind5-paper-mpc.yaml] [--mpc-qp-set key=value ...]
       [--set key=value ...]
       [--configs all 100:3 ...] [--distances 250 500 1500]
       [--repeats 2] [--quick] [--floor-configs 100:3 ...]
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import os
import platform
import time
from pathlib import Path
from typing import NamedTuple

import clarabel
import numpy as np
import scipy.sparse as sp

from harness.control import qp
from harness.control.landing_mpc import LandingMPC, LandingMPCController
from harness.control.mpc import MPC, transformed_state
from harness.flight import metrics
from harness.runfolder import storage
from harness.flight.runner import fly_scenario
from harness.scenario.loader import load_scenario
from harness.resources import PACKAGE_PARENT

ROOT = PACKAGE_PARENT
#: timed stages per frame (``estimate`` includes ``a_step`` and ``y_step``, ``y_step`` its
#: time inside Clarabel, ``y_qp``)
STAGES = ("physics", "render", "detect", "measure", "a_step", "y_step", "y_qp", "estimate", "control",
          "estimate_worker", "control_worker", "control_wait")
#: a start farther out than this engages the controller this far out [m]
ENGAGE_OUT_M = 500.0
#: the default configurations: the paper's full batch (shipped) and the windowed ones
CONFIGS = ("all", "100:3", "100:4")
DISTANCES = (250.0, 500.0, 1500.0)
#: a case whose first run takes longer than this [s] is not repeated
REPEAT_BUDGET_S = 120.0
#: the per-frame cost goals: frame_cost_ratio_p99 at most this at every distance, and the largest
#: over the smallest of a configuration's distances at most FLATNESS_GOAL
RATIO_GOAL = 4.0
FLATNESS_GOAL = 1.2
#: OSQP settings of the MPC comparison: (name, eps_abs = eps_rel)
OSQP_TOLERANCES = (("osqp_1e-3", 1e-3), ("osqp_1e-5", 1e-5))


def _stats(v) -> dict:
    v = np.asarray(v, dtype=float)
    return {"p50": float(np.percentile(v, 50)), "p99": float(np.percentile(v, 99)), "max": float(v.max())}


def config_overrides(config: str) -> list[str]:
    """The estimator overrides of a configuration.

    Parameters
    ----------
    config : str
        ``WINDOW[:ITERATIONS]``, e.g. ``"100:3"`` or ``"all"``.

    Returns
    -------
    list of str
        ``estimator.window=...`` and, if given, ``estimator.iterations=...``.
    """
    window, _, iterations = config.partition(":")
    return [f"estimator.window={window}"] + ([f"estimator.iterations={iterations}"] if iterations else [])


def case_overrides(s, distance_m: float) -> list[str]:
    """``--set`` overrides flying scenario ``s`` from ``distance_m`` (module docstring)."""
    out = [f"start.distance_m={distance_m:g}", "stop.max_time_s=100"]
    if distance_m > ENGAGE_OUT_M:
        vg = s.start.airspeed_mps - s.wind.headwind_mps
        engage = max(s.controller.engage_s, s.controller.engage_s + (distance_m - ENGAGE_OUT_M) / vg)
        out.append(f"controller.engage_s={engage:.1f}")
    return out


def fastest_frames(per_repeat: list[np.ndarray]) -> np.ndarray:
    """Each frame's row from the repeat with the least per-frame compute on it.

    ``per_repeat``: one ``(frames, len(STAGES))`` array [ms] per repeat.
    """
    stack = np.stack(per_repeat)                                     # (repeats, frames, stages)
    cols = [STAGES.index(k) for k in metrics.COMPUTE_STAGES]
    best = stack[:, :, cols].sum(axis=2).argmin(axis=0)              # (frames,)
    return stack[best, np.arange(stack.shape[1])]


def timing_columns(t: np.ndarray) -> dict:
    """A ``(frames, len(STAGES))`` array as the stage columns :mod:`harness.flight.metrics` takes."""
    return {k: t[:, i] for i, k in enumerate(STAGES)}


def bench_one(path, overrides, repeats=2, once_after_s=REPEAT_BUDGET_S, realtime=False) -> dict:
    """Fly the scenario ``repeats`` times and time every stage of every frame.

    A case whose first run takes longer than ``once_after_s`` is flown once (the
    full batch from 1500 m). ``realtime``: each flight paced at the camera's frame rate, as
    ``harness run --realtime`` (the workers then have the rest of each frame, as on the
    aircraft; unpaced, the loop outruns them and waits). Returns the case's entry of
    ``bench.json`` (module docstring).
    """
    s = load_scenario(path, overrides)
    per_repeat, first, paced = [], None, []
    for _ in range(repeats):
        if first is not None and first[1]["wall_s"] > once_after_s:
            break
        run = fly_scenario(s, realtime=True) if realtime else fly_scenario(s)
        if realtime:
            rt = dict(run.summary["realtime"])
            rt.pop("missed_frames", None)
            paced.append({**rt, "estimator_updates_late": run.summary["estimator_updates"]["late"],
                          "plans_late": (run.summary.get("controller_plans") or {}).get("late", 0)})
        rows, summary = run.rows, run.summary
        # every logged value of every frame (state, intervals, estimates, commands;
        # timings are kept apart in run.timings): repeats must agree exactly
        key = json.dumps(rows, sort_keys=True, default=repr) + summary["outcome"]
        if first is None:
            first = (rows, summary, key)
        elif key != first[2]:
            raise RuntimeError(f"{s.name} {overrides}: repeats differ; the run is not deterministic")
        per_repeat.append(np.array([[tm.get(k, 0.0) for k in STAGES] for tm in run.timings]) * 1e3)
    rows, summary, _ = first
    phase = [r["phase"] for r in rows]
    active = metrics.full_pipeline_frames(phase)
    ratios = [metrics.frame_cost_ratio_p99(timing_columns(t), phase) for t in per_repeat]
    best = fastest_frames(per_repeat)
    n = best.shape[0]
    compute = metrics.stage_sum(timing_columns(best), metrics.COMPUTE_STAGES, n)[active]
    image = metrics.stage_sum(timing_columns(best), metrics.IMAGE_STAGES, n)[active]
    stages = {k: _stats(best[active, i]) for i, k in enumerate(STAGES)}
    stages["image_pipeline"] = _stats(image)
    stages["total_compute"] = _stats(compute)
    return {
        "scenario": s.name, "overrides": list(overrides), "start_distance_m": s.start.distance_m,
        "engage_s": s.controller.engage_s, "controller": s.controller.kind,
        "estimator_window": s.estimator.settings.window, "estimator_iterations": s.estimator.settings.iterations,
        "frames": len(rows), "active_frames": int(active.sum()), "outcome": summary["outcome"],
        "repeats": len(per_repeat),
        "frame_cost_ratio_p99": metrics.frame_cost_ratio_p99(timing_columns(best), phase),
        # what runs inside the frame (equal to the above unless the estimator runs on its own clock)
        "control_path_ratio_p99": metrics.control_path_ratio_p99(timing_columns(best), phase),
        "estimator_period_frames": s.estimator.period_frames,
        "estimator_latency_frames": s.estimator.latency_frames,
        "estimator_updates": summary.get("estimator_updates"),
        "controller_plans": summary.get("controller_plans"),
        "realtime_per_repeat": paced if realtime else None,
        "ratio_per_repeat": ratios,
        "control_path_ratio_per_repeat": [metrics.control_path_ratio_p99(timing_columns(t), phase)
                                          for t in per_repeat],
        "ratio_spread": (max(ratios) - min(ratios)) / min(ratios) if len(ratios) > 1 else 0.0,
        "total_p99_per_repeat_ms": [
            float(np.percentile(metrics.stage_sum(timing_columns(t), metrics.COMPUTE_STAGES, n)[active], 99))
            for t in per_repeat],
        "stages_ms": stages,
        "closed_loop": {k: summary.get(k) for k in ("gs_error_rms_deg", "gs_error_max_deg",
                                                    "height_error_at_disengage_m", "touchdown_x_m")},
        "wall_s": summary["wall_s"], "frame_budget_ms": 1e3 * s.frame_period_s,
    }


# ---------------------------------------------------------------------- the MPC's QP


class MPCInputs:
    """Observer: what the controller's :meth:`MPC.step` was given on every MPC frame.

    The state outputs are read from the frame's estimate while the estimator
    still holds that frame's state; the applied command is the last frame's.
    """

    def __init__(self, lag_frames: int):
        self.lag = lag_frames
        self.calls = []                  # (k, params, theta_p, theta, u_prev_rad, elevator_deg)
        self._u_prev_deg = None

    def on_frame(self, frame) -> None:
        est = frame.estimate
        if frame.controller_log and est is not None and est.ok:
            outputs = est.state_outputs(self.lag)
            if outputs is not None:
                self.calls.append((frame.k, est.params, outputs[0], outputs[1],
                                   math.radians(self._u_prev_deg), frame.elevator_deg))
        self._u_prev_deg = frame.elevator_deg


def _osqp_data(P, q, rows):
    """OSQP's ``(P, q, A, l, u)`` of the scaled problem Clarabel gets, and the variable scale."""

    s = rows["scale"]
    Ps, qs, A, b, cones = qp.assemble(P, q, s, rows.get("A_eq"), rows.get("b_eq"), rows.get("A_in"),
                                      rows.get("b_in"), rows.get("lb"), rows.get("ub"))
    n_eq = sum(c.dim for c in cones if type(c).__name__ == "ZeroConeT")
    lo = b.copy()
    lo[n_eq:] = -np.inf
    return sp.csc_matrix(Ps), qs, sp.csc_matrix(A), lo, b, s


def mpc_qp_bench(path, overrides, repeats=2) -> dict:
    """The MPC's QP of every MPC frame of one run: Clarabel (the harness) against OSQP warm-started.

    The run is flown once, recording each :meth:`MPC.step`'s inputs; each is
    re-solved ``repeats`` times by a fresh :class:`MPC` (the harness's path:
    set-up and solve of a new Clarabel solver per frame, as in the loop; its
    command is checked equal to the run's) and, in frame order, by an OSQP
    solver per problem size, updated in place and warm-started from the last
    frame's solution (``warm_start`` default), at each of
    :data:`OSQP_TOLERANCES` with solution polishing and OSQP's other defaults
    (4000 iterations at most; on these QPs, whose terminal rows span many
    orders of magnitude, more iterations, rho and scaling changes did not
    make it converge much more often). Times per QP: each
    frame's fastest repeat. OSQP's set-ups (a new horizon length: the pattern
    changes) are timed apart and counted; the ratio is of the p50s over the
    frames OSQP solved warm.
    """
    s = load_scenario(path, overrides)
    if s.controller.kind != "paper_mpc":
        raise ValueError(f"mpc_qp_bench: {path}: controller.kind is {s.controller.kind!r}; the comparison "
                         "replays the paper's MPC (controller.kind: paper_mpc)")
    import osqp  # noqa: F401  (the optional extra `bench`: fail before flying without it)

    rec = MPCInputs(getattr(s.controller.settings, "state_lag_frames", 0))
    fly_scenario(s, observers=[rec])
    if not rec.calls:
        return {"scenario": s.name, "qps": 0}
    ctx_tau, limit = s.frame_period_s, s.controller.elevator_limit_deg
    clar = np.full((repeats, len(rec.calls)), np.inf)
    mismatch = 0
    for r in range(repeats):
        mpc = MPC(s.controller.settings, ctx_tau, limit)
        for i, (k, params, tp, th, u_prev, elev) in enumerate(rec.calls):
            t0 = time.perf_counter()
            res = mpc.step(k, params, tp, th, u_prev)
            clar[r, i] = time.perf_counter() - t0
            if r == 0 and res.ok and res.elevator_deg != elev:
                mismatch += 1
    problems, plans = [], []
    mpc = MPC(s.controller.settings, ctx_tau, limit)
    for k, params, tp, th, u_prev, _ in rec.calls:
        n = mpc.horizon_at(k, params.t_f)
        with np.errstate(all="ignore"):
            G, h = mpc.terminal_rows(params, k, transformed_state(params, ctx_tau, k, tp, th), u_prev, n)
        P, q, rows = mpc.qp_problem(n, G, h, u_prev)
        problems.append(_osqp_data(P, q, rows))
        plans.append(qp.solve_qp(P, q, **rows, settings=mpc.settings))
    out = {"scenario": s.name, "overrides": list(overrides), "controller": s.controller.kind,
           "qps": len(rec.calls), "repeats": repeats, "run_command_mismatches": mismatch,
           "clarabel_step_ms": _stats(1e3 * clar.min(axis=0)),
           "clarabel_solve_ms": _stats([1e3 * p.solve_time_s for p in plans])}
    out.update(osqp_comparison(problems, plans, 1e3 * clar.min(axis=0), repeats))
    return out


def osqp_comparison(problems, plans, clarabel_ms, repeats=2) -> dict:
    """OSQP warm-started on a run's QPs in frame order, against the harness's Clarabel times.

    ``problems``: :func:`_osqp_data` of each QP; ``plans``: Clarabel's result of each (the
    first input is compared); ``clarabel_ms``: the harness's time per QP. One OSQP solver per
    problem size, updated in place and warm-started from the last frame's solution, at each
    of :data:`OSQP_TOLERANCES` with polishing; set-ups (a new pattern) are timed apart and
    counted; the ratio is of the p50s over the frames OSQP solved warm.
    """
    import osqp                          # the optional extra `bench`: never a runtime import

    clarabel_ms = np.asarray(clarabel_ms, dtype=float)
    out = {}
    for name, eps in OSQP_TOLERANCES:
        warm = np.full((repeats, len(problems)), np.inf)
        setup_ms, setups, status, du_deg = [], 0, {}, []
        for r in range(repeats):
            solvers = {}
            for i, (Ps, qs, A, lo, up, scale) in enumerate(problems):
                key = (Ps.shape[0], A.shape[0], A.nnz, Ps.nnz)
                t0 = time.perf_counter()
                solver = solvers.get(key)
                if solver is not None and all(np.array_equal(old, new) for old, new in zip(
                        solver[1:], (A.indices, A.indptr, Ps.indices, Ps.indptr))):
                    solver[0].update(q=qs, l=lo, u=up, Px=Ps.data, Ax=A.data)
                    fresh = False
                else:
                    solver = (osqp.OSQP(), A.indices.copy(), A.indptr.copy(), Ps.indices.copy(), Ps.indptr.copy())
                    solver[0].setup(Ps, qs, A, lo, up, eps_abs=eps, eps_rel=eps, polishing=True,
                                    verbose=False)
                    solvers[key] = solver
                    fresh = True
                t1 = time.perf_counter()
                res = solver[0].solve()
                t2 = time.perf_counter()
                if fresh:
                    if r == 0:
                        setups += 1
                        setup_ms.append(1e3 * (t1 - t0))
                else:
                    warm[r, i] = min(warm[r, i], t2 - t0)
                if r == 0:
                    st = str(res.info.status)
                    status[st] = status.get(st, 0) + 1
                    ref = plans[i]
                    if ref.ok and res.x is not None and np.all(np.isfinite(res.x)):
                        du_deg.append(abs(float(res.x[0] * scale[0]) - float(ref.x[0])) / math.pi * 180.0)
        # the frames OSQP solved warm (no new set-up), Clarabel's on the same frames
        w = 1e3 * warm.min(axis=0)
        same = np.isfinite(w)
        w, c = w[same], clarabel_ms[same]
        out[name] = {"eps": eps, "warm_frames": int(same.sum()),
                     "warm_update_solve_ms": _stats(w) if w.size else None,
                     "clarabel_step_ms_same_frames": _stats(c) if c.size else None,
                     "setups": setups, "setup_ms": _stats(setup_ms) if setup_ms else None,
                     "status": status,
                     "first_input_abs_diff_deg": _stats(du_deg) if du_deg else None,
                     "ratio_clarabel_step_over_osqp_warm_p50": (float(np.median(c) / np.median(w))
                                                               if w.size else None)}
    return out


class RecordingLandingMPC(LandingMPCController):
    """The ``landing_mpc`` controller, keeping every QP its plan solves in :attr:`problems`
    (``(P, q, rows, result)``): :func:`landing_qp_bench` flies it as a plug-in
    (``controller.kind: research.bench:RecordingLandingMPC``)."""

    #: the QPs of the latest flight, shared by every instance (:func:`recorded_flights` sets a
    #: new list before each flight and empties it after; a flight outside it appends here)
    problems: list = []

    def _solver(self, context) -> LandingMPC:
        mpc = super()._solver(context)
        solve, problems = mpc._solve, type(self).problems

        def recording(P, q, rows):
            res = solve(P, q, rows)
            problems.append((P, q, rows, res))
            return res

        mpc._solve = recording
        return mpc


class FrameTimes(NamedTuple):
    """One frame of a :class:`SolverFloor`: its phase and times [s]."""

    phase: str
    image_s: float
    estimator_clarabel_s: float
    mpc_clarabel_s: float
    compute_s: float


class SolverFloor:
    """Observer of a :class:`RecordingLandingMPC` flight: per frame, the image pipeline's time
    and the time inside Clarabel, the estimator's Y-step QPs (``y_qp``) and the plan's QPs
    recorded in ``problems`` during the frame (their set-up and solve). :func:`solver_floor`
    turns them into the frame-cost ratio the run would have if every line of Python outside
    the image pipeline cost nothing.

    Parameters
    ----------
    problems : list
        :attr:`RecordingLandingMPC.problems` of the flight (``(P, q, rows, result)``), read as it
        grows: the loop calls the observers after the frame's control step.
    """

    def __init__(self, problems: list):
        self.problems = problems
        self._seen = 0
        #: one :class:`FrameTimes` per frame
        self.rows: list[FrameTimes] = []

    def on_frame(self, frame) -> None:
        """Record ``frame``'s times and the plan QPs recorded since the last frame."""
        new = self.problems[self._seen:]
        self._seen = len(self.problems)
        tm = frame.timing_s
        self.rows.append(FrameTimes(str(frame.phase), sum(tm.get(k, 0.0) for k in metrics.IMAGE_STAGES),
                                    tm.get("y_qp", 0.0), sum(res.solve_time_s for *_, res in new),
                                    sum(tm.get(k, 0.0) for k in metrics.COMPUTE_STAGES)))


def solver_floor(floors: list) -> dict:
    """The solver floor of repeated flights of one deterministic run.

    Parameters
    ----------
    floors : list of SolverFloor
        one per flight, the same frames in each.

    Returns
    -------
    dict
        over the estimating and MPC frames: ``floor_ratio_p99``, the p99 over frames of the
        least (over flights) image pipeline plus Clarabel time, over the largest of the
        flights' image-pipeline p50s. That is at most every flight's own ratio with free
        Python (p99 and p50 are monotone), so it is a lower bound, and the per-frame least
        drops the machine's sporadic stalls. ``run_ratio_p99``: the same of the whole
        compute, for comparison; the per-stage statistics [ms] of the per-frame least;
        ``floor_ratio_per_flight`` and ``run_ratio_per_flight``, each flight's own.
        ``{"frames": 0}`` without frames.
    """
    if not floors or not floors[0].rows:
        return {"frames": 0}
    if any(len(f.rows) != len(floors[0].rows) for f in floors):
        raise ValueError(f"solver_floor: flights of {[len(f.rows) for f in floors]} frames; one run's flights "
                         "have the same frames")
    active = metrics.full_pipeline_frames([r.phase for r in floors[0].rows])
    t = 1e3 * np.array([[r[1:] for r in f.rows] for f in floors])[:, active]   # (flights, frames, 4) [ms]
    image, est_qp, mpc_qp, compute = np.moveaxis(t, 2, 0)                     # each (flights, frames)
    image_p50 = np.median(image, axis=1)
    if not np.all(image_p50 > 0):
        raise ValueError(f"solver_floor: image pipeline p50s {image_p50.tolist()} ms")
    floor = image + est_qp + mpc_qp
    least, p50 = t.min(axis=0), float(image_p50.max())
    return {"frames": int(active.sum()), "flights": len(floors), "image_pipeline_p50_ms": p50,
            "estimator_clarabel_ms": _stats(least[:, 1]), "mpc_clarabel_ms": _stats(least[:, 2]),
            "image_plus_clarabel_ms": _stats(floor.min(axis=0)),
            "floor_ratio_p99": float(np.percentile(floor.min(axis=0), 99)) / p50,
            "run_ratio_p99": float(np.percentile(compute.min(axis=0), 99)) / p50,
            "clarabel_share_of_compute_p50": float(np.median((least[:, 1] + least[:, 2]) / least[:, 3])),
            "floor_ratio_per_flight": (np.percentile(floor, 99, axis=1) / image_p50).tolist(),
            "run_ratio_per_flight": (np.percentile(compute, 99, axis=1) / image_p50).tolist()}


def recording_scenario(path, overrides):
    """The landing_mpc scenario ``path`` with ``overrides``, flown by :class:`RecordingLandingMPC`.

    A new kind starts the controller section from its defaults, so the resolved settings
    are set again and checked equal: the recording flight is the timed one.
    """
    s = load_scenario(path, list(overrides))
    if s.controller.kind != "landing_mpc":
        raise ValueError(f"landing_qp_bench: {path}: controller.kind is {s.controller.kind!r}; the comparison "
                         "replays the landing MPC (controller.kind: landing_mpc)")
    settings = s.controller.settings
    # the values themselves, as (path, value) overrides: no round trip through text
    again = [(["controller", f.name], getattr(settings, f.name)) for f in dataclasses.fields(settings)]
    recording = load_scenario(path, list(overrides) + [f"controller.kind={__name__}:RecordingLandingMPC"] + again)
    if recording.controller.settings != settings:
        raise ValueError(f"landing_qp_bench: the recording controller's settings differ: "
                         f"{recording.controller.settings} != {settings}")
    return recording


def _same_result(a, b) -> bool:
    """Two QP results agree exactly: both failed, or both solved to the same x."""
    return a.ok == b.ok and (not a.ok or np.array_equal(a.x, b.x))


def recorded_flights(path, overrides, repeats=2):
    """Fly a landing_mpc scenario ``repeats`` times by :class:`RecordingLandingMPC`, each
    flight observed by a :class:`SolverFloor` (every case: no :data:`REPEAT_BUDGET_S`).

    Parameters
    ----------
    path : str or Path
        the scenario (its controller must be ``landing_mpc``).
    overrides : list
        ``--set`` overrides of it.
    repeats : int
        flights, at least 1.

    Returns
    -------
    tuple
        the recording scenario, the first flight's recorded QPs (``(P, q, rows, result)``)
        and the :func:`solver_floor` of the flights.

    Raises
    ------
    RuntimeError
        when the flights differ (frames, QPs or plans): the run is not deterministic.
    """
    if repeats < 1:
        raise ValueError(f"repeats {repeats!r}: at least one flight")
    s = recording_scenario(path, overrides)
    floors = []
    try:
        for _ in range(repeats):
            RecordingLandingMPC.problems = []
            floors.append(SolverFloor(RecordingLandingMPC.problems))
            fly_scenario(s, observers=[floors[-1]])
    finally:
        RecordingLandingMPC.problems = []
    recorded = floors[0].problems
    for f in floors[1:]:
        if len(f.rows) != len(floors[0].rows) or len(f.problems) != len(recorded) or not all(
                _same_result(a, b) for (*_, a), (*_, b) in zip(f.problems, recorded)):
            raise RuntimeError(f"{s.name} {overrides}: the recording flights differ; the run is not deterministic")
    return s, recorded, solver_floor(floors)


def landing_qp_bench(path, overrides, repeats=2) -> dict:
    """The landing MPC's QP of every MPC frame of one run: Clarabel against OSQP warm-started.

    The run is flown ``repeats`` times by :func:`recorded_flights` (``solver_floor`` in the
    result). The first flight's QPs are re-solved ``repeats`` times by
    :func:`harness.control.qp.solve_qp`
    (a new Clarabel solver set up and solved per frame, as in the loop), timed whole and as the
    solver's set-up and solve alone on the assembled data OSQP gets too (the ratio's time), and
    by OSQP (:func:`osqp_comparison`). The QP's build, common to both, is not timed. Times per
    QP: each frame's fastest repeat.
    """
    s, recorded, floor = recorded_flights(path, overrides, repeats)
    if not recorded:
        return {"qps": 0}
    clarabel_settings = qp.default_settings()
    # the harness's path (qp.solve_qp: checks, scaling and assembly, set-up, solve) and the
    # solver alone on the assembled data OSQP gets too (set-up and solve): the like-for-like time
    path_s = np.full((repeats, len(recorded)), np.inf)
    solver_s = np.full((repeats, len(recorded)), np.inf)
    assembled = [qp.assemble(P, q, rows["scale"], rows.get("A_eq"), rows.get("b_eq"), rows.get("A_in"),
                             rows.get("b_in"), rows.get("lb"), rows.get("ub")) for P, q, rows, _ in recorded]
    plans = []
    for r in range(repeats):
        for i, (P, q, rows, _) in enumerate(recorded):
            t0 = time.perf_counter()
            res = qp.solve_qp(P, q, **rows, settings=clarabel_settings)
            path_s[r, i] = time.perf_counter() - t0
            Ps, qs, A, b, cones = assembled[i]
            t0 = time.perf_counter()
            clarabel.DefaultSolver(Ps, qs, A, b, cones, clarabel_settings).solve()
            solver_s[r, i] = time.perf_counter() - t0
            if r == 0:
                plans.append(res)
    mismatch = sum(not _same_result(a, b) for a, (*_, b) in zip(plans, recorded))
    problems = [_osqp_data(P, q, rows) for P, q, rows, _ in recorded]
    n_var = [int(np.size(q)) for _, q, _, _ in recorded]
    out = {"scenario": s.name, "overrides": list(overrides), "controller": "landing_mpc",
           "qps": len(recorded), "variables_p50": float(np.median(n_var)), "repeats": repeats,
           "replay_mismatches": mismatch,
           "clarabel_solve_qp_ms": _stats(1e3 * path_s.min(axis=0)),
           "clarabel_setup_solve_ms": _stats(1e3 * solver_s.min(axis=0)),
           "solver_floor": floor}
    out.update(osqp_comparison(problems, plans, 1e3 * solver_s.min(axis=0), repeats))
    return out


# ---------------------------------------------------------------------- output


def print_osqp(m: dict) -> None:
    """One line per OSQP tolerance of a QP comparison (:func:`osqp_comparison`)."""
    for name, _ in OSQP_TOLERANCES:
        o = m[name]
        if o["warm_update_solve_ms"] is not None:
            print(f"  {name}: warm update + solve p50 {o['warm_update_solve_ms']['p50']:.3f} ms, "
                  f"{o['setups']} set-ups, status {o['status']}, |u0 - Clarabel's| p99 "
                  f"{o['first_input_abs_diff_deg']['p99']:.2g} deg; Clarabel / OSQP "
                  f"{o['ratio_clarabel_step_over_osqp_warm_p50']:.2f}")


def print_floor(f: dict) -> None:
    """The solver floor of a landing QP bench (:class:`SolverFloor`)."""
    if f["frames"]:
        print(f"  solver floor over {f['frames']} frames: Clarabel p50 {f['estimator_clarabel_ms']['p50']:.2f} ms "
              f"(estimator) + {f['mpc_clarabel_ms']['p50']:.2f} ms (MPC), image pipeline p50 "
              f"{f['image_pipeline_p50_ms']:.2f} ms; ratio p99 with free Python, each flight's own "
              f"{min(f['floor_ratio_per_flight']):.2f}-{max(f['floor_ratio_per_flight']):.2f} (bound over the "
              f"flights {f['floor_ratio_p99']:.2f}; the whole compute's {min(f['run_ratio_per_flight']):.2f}-"
              f"{max(f['run_ratio_per_flight']):.2f}; Clarabel {100 * f['clarabel_share_of_compute_p50']:.0f} "
              "% of the compute at p50)")


def print_case(res) -> None:
    print(f"\n{res['scenario']} window {res['estimator_window']}:{res['estimator_iterations']} from "
          f"{res['start_distance_m']:g} m (engage {res['engage_s']:g} s): {res['frames']} frames "
          f"({res['active_frames']} estimating or MPC), outcome {res['outcome']}; "
          f"frame_cost_ratio_p99 {res['frame_cost_ratio_p99']:.2f} (fastest of {res['repeats']} repeats; "
          "each repeat: " + ", ".join(f"{v:.2f}" for v in res["ratio_per_repeat"]) + ")")
    cp, updates = res.get("control_path_ratio_p99"), res.get("estimator_updates") or {}
    if cp is not None and updates.get("count") is not None:
        print(f"  estimator on its own clock (every {res['estimator_period_frames']} frames, in effect "
              f"{res['estimator_latency_frames']} later): control_path_ratio_p99 {cp:.2f}; "
              f"{updates['late']} of {updates['count']} updates late")
    plans = res.get("controller_plans") or {}
    if plans.get("count"):
        print(f"  plans solved a frame ahead: control_path_ratio_p99 {cp:.2f}; {plans['late']} of "
              f"{plans['count']} plans late")
    for i, rt in enumerate(res.get("realtime_per_repeat") or ()):
        print(f"  paced flight {i + 1}: {rt['deadline_misses']} of {rt['frames']} deadlines missed "
              f"(worst {rt['worst_late_ms']:.1f} ms late), {rt['estimator_updates_late']} updates and "
              f"{rt['plans_late']} plans late")
    print(f"  {'stage':<15}{'p50 ms':>9}{'p99 ms':>9}{'max ms':>9}")
    for key, v in res["stages_ms"].items():
        print(f"  {key:<15}{v['p50']:>9.3f}{v['p99']:>9.3f}{v['max']:>9.3f}")


def markdown_table(result: dict) -> str:
    """The README's table of a ``bench.json``: per configuration and distance, the ratio
    (each repeat's in brackets), the image pipeline's p50 and total compute p50 / p99 [ms]."""
    lines = ["| configuration | start | frames (estimating or MPC) | outcome | `frame_cost_ratio_p99` (repeats) "
             "| image pipeline p50 [ms] | compute p50 / p99 [ms] | estimator p50 / p99 [ms] | MPC p50 / p99 [ms] |",
             "| --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
    for config, entry in result["configs"].items():
        for d, c in entry["by_distance"].items():
            st = c["stages_ms"]
            reps = ", ".join(f"{v:.1f}" for v in c["ratio_per_repeat"])
            lines.append(
                f"| `{config}` | {d} m | {c['frames']} ({c['active_frames']}) | {c['outcome']} "
                f"| **{c['frame_cost_ratio_p99']:.1f}** ({reps}) | {st['image_pipeline']['p50']:.2f} "
                f"| {st['total_compute']['p50']:.1f} / {st['total_compute']['p99']:.1f} "
                f"| {st['estimate']['p50']:.1f} / {st['estimate']['p99']:.1f} "
                f"| {st['control']['p50']:.2f} / {st['control']['p99']:.2f} |")
        lines.append(f"| `{config}` | largest / smallest | | | {entry['ratio_largest_over_smallest']:.2f} | | | | |")
    return "\n".join(lines) + "\n"


def floor_table(result: dict) -> str:
    """The README's table of a ``bench.json``'s solver floors (``--floor-configs``).

    Parameters
    ----------
    result : dict
        ``bench.json``'s content, with ``solver_floor`` (configuration -> distance -> floor).

    Returns
    -------
    str
        a Markdown table, one row per configuration and distance: each flight's own floor
        (least and most over the flights), the lower bound over the flights
        (``floor_ratio_p99``, which one disturbed flight's slow image pipeline can pull
        down) and each flight's own ratio of the whole compute.
    """
    lines = ["| configuration | start | frames | image pipeline p50 [ms] | Clarabel p50 / p99, estimator [ms] "
             "| Clarabel p50 / p99, MPC [ms] | ratio p99 with free Python: each flight's own, least-most "
             "| the same: lower bound over the flights | the whole compute's ratio p99: each flight's own "
             "| Clarabel's share of the compute, p50 |",
             "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
    for config, by_distance in result["solver_floor"].items():
        for d, f in by_distance.items():
            if not f["frames"]:
                lines.append(f"| `{config}` | {d} m | 0 | | | | | | | |")
                continue
            e, m = f["estimator_clarabel_ms"], f["mpc_clarabel_ms"]
            lines.append(f"| `{config}` | {d} m | {f['frames']} | {f['image_pipeline_p50_ms']:.2f} "
                         f"| {e['p50']:.2f} / {e['p99']:.2f} | {m['p50']:.2f} / {m['p99']:.2f} "
                         f"| **{min(f['floor_ratio_per_flight']):.2f}-{max(f['floor_ratio_per_flight']):.2f}** "
                         f"| {f['floor_ratio_p99']:.2f} "
                         f"| {min(f['run_ratio_per_flight']):.2f}-{max(f['run_ratio_per_flight']):.2f} "
                         f"| {100 * f['clarabel_share_of_compute_p50']:.0f} % |")
    return "\n".join(lines) + "\n"


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--scenario", default=str(ROOT / "scenarios" / "headwind5.yaml"))
    ap.add_argument("--set", action="append", default=[])
    ap.add_argument("--out", default="bench.json")
    ap.add_argument("--repeats", type=int, default=2, help="runs per case; statistics over each frame's fastest")
    ap.add_argument("--configs", nargs="*", default=list(CONFIGS),
                    help="WINDOW[:ITERATIONS] estimator configurations (default: %(default)s)")
    ap.add_argument("--distances", type=float, nargs="+", default=list(DISTANCES),
                    help="start distances [m] (default: %(default)s)")
    ap.add_argument("--quick", action="store_true",
                    help="one repeat, 250 and 500 m only, the full batch and 100:3 (a smoke test of the bench)")
    ap.add_argument("--no-mpc-qp", action="store_true", help="skip the MPC QP comparison with OSQP")
    ap.add_argument("--realtime", action="store_true",
                    help="pace every flight at the camera's frame rate (harness run --realtime) and record "
                         "its deadline misses and late updates and plans")
    ap.add_argument("--floor-configs", nargs="*", default=[], metavar="CONFIG",
                    help="WINDOW[:ITERATIONS] configurations whose solver floor (the ratio with every line "
                         "of Python outside the image pipeline free) is measured at each --distances; "
                         "the scenario must fly the landing MPC")
    ap.add_argument("--mpc-qp-scenario", default=str(ROOT / "scenarios" / "headwind5-paper-mpc.yaml"),
                    help="a paper_mpc scenario whose MPC QPs are compared with OSQP (default: %(default)s)")
    ap.add_argument("--mpc-qp-set", action="append", default=[],
                    help="overrides of --mpc-qp-scenario (--set applies to the timed scenario only)")
    args = ap.parse_args(argv)
    if args.quick:
        args.repeats, args.distances, args.configs = 1, [250.0, 500.0], ["all", "100:3"]
    base = load_scenario(args.scenario, args.set)
    result = {"machine": {"python": platform.python_version(), "cpus": os.cpu_count(),
                          "platform": platform.platform(), "load_average": list(os.getloadavg())},
              "scenario": base.name, "repeats": args.repeats, "configs": {}}
    if args.floor_configs and base.controller.kind != "landing_mpc":
        ap.error(f"--floor-configs: {args.scenario} flies {base.controller.kind!r}; the floor is of the landing MPC")
    for config in args.configs:
        extra = args.set + config_overrides(config)
        cases = {}
        for d in args.distances:
            res = bench_one(args.scenario, extra + case_overrides(base, d), args.repeats, realtime=args.realtime)
            print_case(res)
            cases[f"{d:g}"] = res
        ratios = [c["frame_cost_ratio_p99"] for c in cases.values()]
        spread = max(ratios) / min(ratios)
        print(f"\n{config}: frame_cost_ratio_p99 by start distance "
              + ", ".join(f"{d} m {c['frame_cost_ratio_p99']:.2f}" for d, c in cases.items())
              + f"; largest over smallest {spread:.2f}")
        result["configs"][config] = {"by_distance": cases, "ratio_largest_over_smallest": spread,
                                     "meets_ratio_goal": max(ratios) <= RATIO_GOAL,
                                     "meets_flatness_goal": spread <= FLATNESS_GOAL}
    if args.floor_configs:
        result["solver_floor"] = {}
        for config in args.floor_configs:
            floors = {}
            for d in args.distances:
                _, _, floors[f"{d:g}"] = recorded_flights(
                    args.scenario, args.set + config_overrides(config) + case_overrides(base, d), args.repeats)
                print(f"\nsolver floor, {config} from {d:g} m:")
                print_floor(floors[f"{d:g}"])
            result["solver_floor"][config] = floors
    if not args.no_mpc_qp:
        try:
            import osqp  # noqa: F401
        except ImportError:
            print("\nMPC QP comparison skipped: pip install -e '.[bench]' for OSQP")
            result["mpc_qp"] = None
        else:
            m = mpc_qp_bench(args.mpc_qp_scenario, args.mpc_qp_set, repeats=2)
            result["mpc_qp"] = m
            print(f"\nMPC QP ({m['qps']} QPs of {m['scenario']}): harness Clarabel step p50 "
                  f"{m['clarabel_step_ms']['p50']:.3f} ms (Clarabel set-up + solve "
                  f"{m['clarabel_solve_ms']['p50']:.3f} ms)")
            print_osqp(m)
            if base.controller.kind == "landing_mpc":
                m = landing_qp_bench(args.scenario, args.set, repeats=2)
                result["landing_qp"] = m
                if m["qps"]:
                    print(f"\nLanding MPC QP ({m['qps']} QPs of {m['scenario']}, {m['variables_p50']:.0f} "
                          f"variables at p50): Clarabel set-up + solve p50 {m['clarabel_setup_solve_ms']['p50']:.3f} "
                          f"ms (qp.solve_qp, with the checks and assembly: {m['clarabel_solve_qp_ms']['p50']:.3f} ms), "
                          f"{m['replay_mismatches']} replays unlike the run")
                    print_osqp(m)
                    print_floor(m["solver_floor"])
    result["machine"]["load_average_end"] = list(os.getloadavg())
    if result["configs"]:
        print("\n" + markdown_table(result))
    if result.get("solver_floor"):
        print(floor_table(result))
    storage.write_text_atomic(Path(args.out), json.dumps(result, indent=2) + "\n")
    print(f"wrote {args.out}")
