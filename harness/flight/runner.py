"""One run: build the components a scenario names, fly the loop, summarize,
and (optionally) write the run folder.

Run folder: ``scenario.yaml`` (the fully resolved scenario, which re-runs
the same bytes), ``timeseries.csv`` (one row per frame), ``timing.csv`` (stage
times), ``summary.json`` (metrics, events, counters, provenance) and figures,
each written atomically.
"""

from __future__ import annotations

import json
import math
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from harness import registry
from harness.estimation.schedule import ScheduledEstimator
from harness.flight import metrics
from harness.runfolder import storage
from harness.flight.loop import Components, Loop, Pacer, observation_intervals
from harness.runfolder.provenance import provenance
from harness.flight.recorders import Progress, TimeseriesRecorder, theta_p_of
from harness.runfolder.folder import RunFolder
from harness.scenario.loader import resolved_settings, scenario_to_yaml, settings_kwargs
from harness.scenario.sections import GivenInstance
from harness.scenario.sections import Scenario
from harness.flight.supervisor import Supervisor
from harness.interfaces import RunContext, member
from harness.vision.detector import ImageTolerance
from harness.vision.faults import FaultInjector
from harness.vision.height import HeightBound
from harness.vision.horizon import HorizonBound
from harness.vision.lateral import LateralModel
from harness.vision.flare_roll import FlareBounds
from harness.vision.lateral_flare import SideLineLateralBound
from harness.vision.measurement import MeasurementModel
from harness.vision.reference_point import ReferencePoint

#: summary keys whose values depend on the machine's speed, not the run
TIMING_KEYS = ("wall_s", "frame_ms_p50", "frame_ms_p99", "frame_ms_max", "frame_cost_ratio_p99",
               "control_path_ratio_p99", "estimator_updates", "controller_plans", "realtime", "stage_ms")
#: the timed stages (the compute is metrics.COMPUTE_STAGES; physics and the estimator's
#: sub-steps are reported apart; y_qp is the part of y_step inside Clarabel)
_STAGES = ("physics", "render", "detect", "measure", "estimate", "a_step", "y_step", "y_qp", "control",
           "estimate_worker", "control_worker", "control_wait")


def context_for(s: Scenario, trim_elevator_deg: float | None = None) -> RunContext:
    """The :class:`RunContext` of scenario ``s`` (what every component's ``reset`` gets)."""
    return RunContext(
        frame_period_s=s.frame_period_s, steps_per_frame=s.steps_per_frame, seed=s.seed,
        camera=s.camera, runway=s.runway, glide_slope=s.glide_slope, wind=s.wind, start=s.start,
        aircraft=s.aircraft, weight_lb=s.weight_lb, sim_dt_s=s.sim.dt_s, faults=s.faults,
        estimator_start_s=s.estimator.start_s, engage_s=s.controller.engage_s,
        elevator_limit_deg=s.controller.elevator_limit_deg,
        flare_elevator_limit_deg=s.flare.elevator_limit_deg, trim_elevator_deg=trim_elevator_deg)


def make_component(section, where=None):
    """The component a scenario section names, constructed from its settings (or the very
    instance the section was given in Python)."""
    if isinstance(section.settings, GivenInstance):
        return section.settings.instance
    cls = registry.resolve(section.ROLE, section.kind, [where] if where else [])
    return cls(**settings_kwargs(resolved_settings(section, where)))


def _reset(role: str, component, context) -> None:
    reset = member(role, component, "reset")
    if reset is not None:
        reset(context)


@dataclass
class RunResult:
    """What :func:`run` returns and :func:`harness.open_run` reads back.

    Attributes
    ----------
    scenario : Scenario
    summary : dict
        what ``summary.json`` holds.
    rows : list of dict
        the timeseries, one mapping per frame (``timeseries.csv``'s columns).
    timings : list of dict
        per-frame stage times [s].
    folder : Path or None
        the run folder, when one was written.
    """

    scenario: Scenario
    summary: dict
    rows: list = field(repr=False, default_factory=list)
    timings: list = field(repr=False, default_factory=list)
    folder: Path | None = None
    _frame: object = field(repr=False, default=None)

    @property
    def timeseries(self):
        """The timeseries as a pandas DataFrame, one row per frame (the CSV's columns)."""
        if self._frame is None:
            import pandas as pd

            self._frame = pd.DataFrame(self.rows, columns=storage.columns_of(self.rows))
        return self._frame


def open_run(folder) -> RunResult:
    """Read a run folder (scenario.yaml, summary.json, timeseries.csv) back."""
    run = RunFolder(folder)
    return RunResult(run.scenario(), run.summary(), folder=run.path, _frame=run.frame())


@dataclass(frozen=True)
class Seen:
    """What one frame gives a pilot: the camera, the detector and the estimator, never the truth.

    Attributes
    ----------
    k : int
        the frame (``timeseries.csv``'s row).
    t_s : float
        its time [s].
    phase : str
        its :class:`~harness.interfaces.Phase` (``mpc``: the controller, or the caller, decides
        its command; the excitation, the flare or a held elevator decide the others).
    image : numpy.ndarray
        the camera frame (uint8, ``camera.height_px`` x ``camera.width_px``).
    detection : Detection or NotSeen
        the detector's pixel intervals, or why there are none.
    measurement : dict of str to Interval, or None
        the sound bounds on ``y1``, ``y2``, ``z`` at the CG (None: not seen this frame).
    estimate : Estimate
        the estimator's latest estimate.
    observation : Observation or None
        the controller's input on frames from the controller's engagement on.
    elevator_deg : float
        the last frame's command [deg from trim] (what holding means).
    asks_controller : bool
        whether :meth:`Flight.step` takes a command for this frame.
    """

    k: int
    t_s: float
    phase: str
    image: object
    detection: object
    measurement: dict | None
    estimate: object
    observation: object
    elevator_deg: float
    asks_controller: bool


class Flight:
    """One flight of a scenario, stepped from the caller's loop.

    :meth:`reset` builds the scenario's components and returns the first frame;
    :meth:`step` decides the frame's command and returns the next. Without a command the
    scenario's own controller decides (``harness run`` is exactly this loop); with one, the
    caller flies every frame that asks the controller (:attr:`Seen.asks_controller`), and the
    excitation, the flare and the supervisor go on as the scenario says. Each call returns
    ``(seen, truth)``: what the camera, detector and estimator give, and the plant's truth
    apart (for logging and rewards; never an input of the harness's components).

    Parameters
    ----------
    scenario : Scenario
    observers : sequence
        objects with ``on_frame(frame)``, called with every frame (after the timeseries).
    progress : bool
        show a progress bar.
    realtime : bool
        pace the loop against the wall clock (``harness run --realtime``).

    Examples
    --------
    >>> import harness
    >>> flight = harness.Flight(harness.load_scenario("smoke"))
    >>> seen, truth = flight.reset(seed=0)
    >>> while not flight.done:
    ...     seen, truth = flight.step()
    >>> flight.result().summary["outcome"]
    'landed'
    """

    def __init__(self, scenario: Scenario, observers=(), *, progress: bool = False, where=None,
                 realtime: bool = False):
        self.scenario = scenario
        self._observers, self._progress, self._where, self._realtime = list(observers), progress, where, realtime
        self._loop = None
        self._view = None
        self._result = None
        self._asked = None        # the scenario's controller's answer for this frame, once asked
        self._closers: list = []

    # -- stepping
    def reset(self, seed: int | None = None):
        """Build the components afresh and see the first frame: ``(seen, truth)``.

        ``seed`` replaces the scenario's seed (validated like ``--set seed=N``)."""
        self.close()
        if seed is not None and seed != self.scenario.seed:
            from harness.scenario.loader import with_overrides

            self.scenario = with_overrides(self.scenario, [(["seed"], seed)])
        self._wall0 = time.perf_counter()
        self._result = None
        self._asked = None
        self._build()
        self._view = self._loop.see()
        return self._seen(), self.truth

    def step(self, elevator_deg: float | None = None):
        """Decide this frame's command, fly one frame and see the next: ``(seen, truth)``.

        Parameters
        ----------
        elevator_deg : float, optional
            the command [deg from trim] of a frame that asks the controller (the loop clips
            it to ``controller.elevator_limit_deg``). None: the scenario's controller decides.

        Raises
        ------
        RuntimeError
            the flight has not been reset, or has ended.
        ValueError
            a command for a frame that does not ask the controller, or one that is not finite.
        """
        loop, view = self._require_view()
        if elevator_deg is not None:
            if not view.asks_controller:
                raise ValueError(f"frame {view.k} is in phase {view.phase.value}: the "
                                 f"{'excitation' if view.observation is None else 'flare'} decides its "
                                 "command; call step() without one")
            elevator_deg = float(elevator_deg)
            if not math.isfinite(elevator_deg):
                raise ValueError(f"elevator_deg: expected a finite command, got {elevator_deg!r}")
            command = elevator_deg
        elif self._asked is not None:
            command = self._asked[0]
        else:
            command = loop.pilot(view) if view.asks_controller else None
        self._asked = None
        loop.act(view, command)
        if loop.done:
            self._finish()
            return self._seen(), self.truth
        self._view = loop.see()
        return self._seen(), self.truth

    def pilot(self) -> float | None:
        """The scenario's controller's command for this frame (None: hold), asked once; pass it
        to :meth:`step` (the shipped pilot flown from the caller's loop)."""
        loop, view = self._require_view()
        if self._asked is None:
            self._asked = (loop.pilot(view),)
        return self._asked[0]

    @property
    def done(self) -> bool:
        """Whether the run has ended (the supervisor's outcome is set)."""
        return self._loop is not None and self._loop.done

    @property
    def outcome(self) -> str | None:
        """The run's outcome once it has ended (``landed``, ``crash``, ...), else None."""
        if self._loop is None:
            return None
        outcome = self._loop.sup.events.get("outcome")
        return None if outcome is None else str(outcome)

    @property
    def truth(self) -> dict:
        """The plant's truth at the current frame: ``state`` (PlantState), ``outputs`` (the true
        y1, y2, z at the CG), ``glide_slope_error_deg`` (theta_p, §IV-B: 0 on the slope, negative
        above it, NaN past the aim point)."""
        view = self._view
        if view is None:
            return {}
        gamma_r = self.scenario.glide_slope.gamma_r_rad
        pos = view.state
        return {"state": pos, "outputs": view.truth_cg,
                "glide_slope_error_deg": math.degrees(theta_p_of(pos.px_m, pos.pz_m, gamma_r))}

    @property
    def elevator_deg(self) -> float:
        """The last frame's command [deg from trim] (what holding means)."""
        return self._loop.elevator_deg if self._loop is not None else 0.0

    @property
    def elevator_limit_deg(self) -> float:
        return float(self.scenario.controller.elevator_limit_deg)

    # -- results
    def result(self) -> RunResult:
        """The run's :class:`RunResult` (summary and timeseries) once it has ended."""
        if self._result is None:
            raise RuntimeError("the flight has not ended: step it until done")
        return self._result

    def write(self, out_dir) -> RunFolder:
        """Write the ended run's folder (scenario.yaml, timeseries.csv, timing.csv, summary.json;
        no figures) into ``out_dir``, which must be new or empty."""
        result = self.result()
        folder = RunFolder(out_dir)
        claim = folder.claim()
        try:
            write_run_folder(folder, result)
        except BaseException as exc:
            folder.mark_failed(exc)
            raise
        finally:
            claim.release()
        return folder

    def close(self) -> None:
        """Stop the estimator's worker and the progress bar (a new :meth:`reset` may follow)."""
        while self._closers:
            self._closers.pop()()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    # -- inside
    def _require_view(self):
        if self._loop is None:
            raise RuntimeError("reset() the flight before stepping it")
        if self._loop.done:
            raise RuntimeError(f"the flight has ended ({self.outcome}): reset() it to fly again")
        return self._loop, self._view

    def _seen(self) -> Seen:
        v = self._view
        return Seen(k=v.k, t_s=v.t, phase=v.phase.value, image=v.image, detection=v.detection,
                    measurement=observation_intervals(v.outputs), estimate=v.estimate, observation=v.observation,
                    elevator_deg=self._loop.elevator_deg, asks_controller=v.asks_controller and not self.done)

    def _build(self) -> None:
        s, where = self.scenario, self._where
        plant = make_component(s.plant, where)
        ctx = context_for(s)
        state = plant.reset(ctx)
        ctx = context_for(s, trim_elevator_deg=member("plant", plant, "trim_elevator_deg"))
        camera, detector = make_component(s.camera, where), make_component(s.detector, where)
        estimator, controller = make_component(s.estimator, where), make_component(s.controller, where)
        if s.estimator.on_own_clock:
            estimator = ScheduledEstimator(estimator, s.estimator.period_frames, s.estimator.latency_frames)
            self._closers.append(estimator.close)
        close = member("controller", controller, "close")
        if close is not None:
            self._closers.append(close)
        flare = make_component(s.flare, where)
        flare = flare if member("flare", flare, "active") else None
        lateral = make_component(s.lateral, where)
        for role, component in (("camera", camera), ("detector", detector), ("estimator", estimator),
                                ("controller", controller), ("flare", flare), ("lateral", lateral)):
            if component is not None:
                _reset(role, component, ctx)
        gamma_r = s.glide_slope.gamma_r_rad
        # the flare's height bound reads the image as the detector's robust mode would (faults)
        tolerance = ImageTolerance.for_faults(s.faults) if s.faults.robust_detector else None
        # the model describes the CG; the camera is ahead of it (see reference_point)
        lever = member("plant", plant, "camera_lever_arm_m")
        lever_m = float(s.aircraft.camera_offset_x_m if lever is None else lever)
        parts = Components(
            plant=plant, camera=camera, detector=detector,
            measurement=MeasurementModel(s.camera, s.runway, s.glide_slope, s.measurement),
            reference=ReferencePoint(s.camera, s.runway, gamma_r, lever_m),
            estimator=estimator, controller=controller, excitation=s.excitation.for_seed(s.seed),
            faults=FaultInjector(s.faults, s.seed, s.runway) if s.faults.any_active else None,
            flare=flare, height=HeightBound(s.camera, s.runway, tolerance=tolerance) if flare is not None else None,
            lateral=lateral,
            lateral_vision=LateralModel(s.camera, s.runway) if member("lateral", lateral, "reads_vision") else None,
            lateral_side_lines=(SideLineLateralBound(s.camera, s.runway, tolerance=tolerance)
                                if member("lateral", lateral, "reads_vision") else None),
            flare_bounds=(FlareBounds(s.camera, s.runway, tolerance=tolerance)
                          if member("lateral", lateral, "reads_vision") else None),
            horizon=HorizonBound(s.camera, s.runway) if s.camera.horizon else None)
        supervisor = Supervisor(s.stop, s.estimator.start_s, s.controller.engage_s, s.runway.length_m,
                                flare=flare is not None, wait_for_runway=s.start.wait_for_runway,
                                lateral_geometry=(s.runway.width_m, s.aircraft.main_gear_x_m,
                                                  s.aircraft.main_gear_half_track_m)
                                if member("plant", plant, "lateral_axis") else None)
        columns = {**member("controller", controller, "log_columns"), **member("flare", flare, "log_columns")}
        self._recorder = TimeseriesRecorder(gamma_r, columns, height=parts.height is not None,
                                            state_columns=member("plant", plant, "state_columns"),
                                            lateral_columns=(member("lateral", lateral, "log_columns")
                                                             if parts.lateral_vision is not None else None),
                                            horizon=parts.horizon is not None)
        observers = [self._recorder, *self._observers]
        if self._progress:
            bar = Progress(_expected_time(s), s.name)
            self._closers.append(bar.close)
            observers.append(bar)
        self._pacer = Pacer(ctx.frame_period_s) if self._realtime else None
        self._parts = parts
        self._loop = Loop(parts, ctx, supervisor, state, observers, self._pacer)
        if self._loop.done:
            self._finish()

    def _finish(self) -> None:
        self.close()
        rec, loop = self._recorder, self._loop
        summary = summarize(self.scenario, rec.rows, rec.timings, loop.sup.events, self._parts,
                            loop.counters.fallbacks, time.perf_counter() - self._wall0)
        summary["realtime"] = self._pacer.summary() if self._pacer is not None else None
        self._result = RunResult(self.scenario, summary, rec.rows, rec.timings)


def fly_scenario(s: Scenario, observers=(), progress: bool = False, where=None,
                 realtime: bool = False) -> RunResult:
    """Build the scenario's components, fly the loop, return its result (nothing written).

    ``realtime``: pace the loop against the wall clock at the camera's frame rate and report
    deadline misses (``summary["realtime"]``); the results are the same either way."""
    with Flight(s, observers, progress=progress, where=where, realtime=realtime) as flight:
        flight.reset()
        while not flight.done:
            flight.step()
        return flight.result()


def summarize(s: Scenario, rows, timings, events, parts: Components, loop_counts, wall_s) -> dict:
    """summary.json of a run: its metrics, events, counters, timing and provenance."""
    info = member("plant", parts.plant, "info")
    plant_info = dict(info()) if info is not None else {}
    columns = {key: [r.get(key) for r in rows] for key in storage.columns_of(rows)}
    summary = {"scenario": s.name, "seed": s.seed, "plant": s.plant.kind, "estimator": s.estimator.kind,
               "controller": s.controller.kind, "flare": s.flare.kind, "lateral": s.lateral.kind}
    summary.update(metrics.run_metrics(
        columns, events, engage_s=s.controller.engage_s, gamma_r_rad=s.glide_slope.gamma_r_rad,
        true_params=plant_info.pop("true_params", None)))
    summary.update(plant_info)
    fb = dict(loop_counts)
    for role in ("estimator", "controller", "flare", "lateral", "detector", "camera"):
        part = getattr(parts, role)
        counters = member(role, part, "counters") if part is not None else None
        if counters is not None:
            fb.update({k: int(v) for k, v in counters().items() if v})
    summary["fallbacks"] = dict(sorted(fb.items()))
    stats_of = member("controller", parts.controller, "stats")
    stats = stats_of() if stats_of is not None else {}
    summary["controller_stats"] = stats
    summary["solver_failures"] = int(sum(
        v for k, v in fb.items()
        if k.endswith("solver_failures") or k.startswith(("estimator_y_step_", "estimator_a_step_"))))
    summary["terminal_violations"] = int(stats.get("terminal_violations", 0))
    if parts.faults is not None:
        summary["faults"] = parts.faults.counts()
    summary["events"] = {k: (str(v) if k == "outcome" and v is not None else v) for k, v in events.items()}
    summary.update(timing_summary(timings, wall_s, columns.get("phase", [])))
    # from the stage times exactly as timing.csv holds them, so that the run folder recomputes it
    rows_ms = timing_rows(timings)
    timing_ms = {key: [r.get(key) for r in rows_ms] for key in storage.columns_of(rows_ms)}
    summary["frame_cost_ratio_p99"] = metrics.frame_cost_ratio_p99(timing_ms, columns.get("phase", []))
    summary["control_path_ratio_p99"] = metrics.control_path_ratio_p99(timing_ms, columns.get("phase", []))
    summary["estimator_updates"] = _update_summary(parts.estimator)
    plans = member("controller", parts.controller, "plans")
    summary["controller_plans"] = plans() if plans is not None else None
    summary["cores"] = s.cores
    summary["provenance"] = provenance()
    return summary


def _update_summary(estimator) -> dict:
    """The estimator's clock: its period and latency [frames], its worker (``process``,
    ``thread`` or None: inside the frame), its updates' worker compute [ms] and how many were
    late (the loop waited). Machine-dependent, like the timing."""
    if not isinstance(estimator, ScheduledEstimator):
        return {"period_frames": 1, "latency_frames": 0, "worker": None, "count": None, "late": 0,
                "ms_p50": None, "ms_p99": None}
    ms = np.array(estimator.update_ms)
    return {"period_frames": estimator.period_frames, "latency_frames": estimator.latency_frames,
            "worker": estimator.worker_kind,
            "count": int(ms.size), "late": int(estimator.late_updates),
            "ms_p50": float(np.percentile(ms, 50)) if ms.size else None,
            "ms_p99": float(np.percentile(ms, 99)) if ms.size else None}


def timing_summary(timings: list[dict], wall_s: float, phase=()) -> dict:
    """Per-frame compute percentiles [ms] and per-stage statistics (machine-dependent).

    Parameters
    ----------
    timings : list of dict
        each frame's stage times [s].
    wall_s : float
        the run's wall time [s].
    phase : sequence of str, optional
        each frame's phase: the statistics are over the frames where every stage runs
        (:func:`harness.flight.metrics.full_pipeline_frames`, every frame if none does),
        as ``frame_cost_ratio_p99``'s. Empty: every frame.

    Returns
    -------
    dict
        ``wall_s``, ``frame_ms_p50`` / ``_p99`` / ``_max`` (the compute stages,
        :data:`harness.flight.metrics.COMPUTE_STAGES`) and ``stage_ms``.
    """
    if len(phase):
        if len(phase) != len(timings):
            raise ValueError(f"{len(phase)} phases for {len(timings)} frames of timings")
        timings = [tm for tm, a in zip(timings, metrics.full_pipeline_frames(phase)) if a]
    compute = np.array([sum(tm.get(key, 0.0) for key in metrics.COMPUTE_STAGES) for tm in timings]) * 1e3
    out = {"wall_s": wall_s,
           "frame_ms_p50": float(np.percentile(compute, 50)) if compute.size else None,
           "frame_ms_p99": float(np.percentile(compute, 99)) if compute.size else None,
           "frame_ms_max": float(np.max(compute)) if compute.size else None}
    stages = {}
    for key in _STAGES:
        vals = np.array([tm.get(key, 0.0) for tm in timings]) * 1e3
        if vals.size:
            stages[key] = {"p50": float(np.percentile(vals, 50)), "p99": float(np.percentile(vals, 99)),
                           "max": float(vals.max())}
    out["stage_ms"] = stages
    return out


def timing_rows(timings: list[dict]) -> list[dict]:
    """``timing.csv``'s rows: each frame's stage times in ms, as text to 0.1 us."""
    return [{k: f"{v * 1e3:.4f}" for k, v in tm.items()} for tm in timings]


def _expected_time(s: Scenario) -> float:
    vg = s.start.airspeed_mps - s.wind.headwind_mps
    return min(s.stop.max_time_s, s.start.distance_m / max(vg, 1.0) + 1.0)


# -------------------------------------------------------------------- run folder


def default_run_dir(s: Scenario, root: Path = Path("results")) -> Path:
    stamp = time.strftime("%Y%m%d-%H%M%S")
    base = root / s.name / f"{stamp}-seed{s.seed}"
    out, i = base, 1
    while out.exists():
        out = base.with_name(f"{base.name}-{i}")
        i += 1
    return out


def execute(s: Scenario, out_dir: Path, progress: bool = False, video: bool = False,
            figures: bool = True, where=None, realtime: bool = False) -> RunResult:
    """Run a scenario and write its folder: scenario.yaml, timeseries.csv,
    timing.csv, summary.json (each written atomically), and figures.

    The folder is claimed first (:func:`storage.claim_run_dir`): a folder that
    holds anything, or that another run claimed a moment ago, is refused with
    ``FileExistsError`` before anything is written or simulated. A run that raises
    leaves its folder marked failed (``.failed``), and a run into a folder so marked
    replaces what it holds."""
    out_dir = Path(out_dir)
    claim = RunFolder(out_dir).claim()  # atomic: of two runs into one folder, one loses here
    try:
        return _execute_claimed(s, out_dir, progress, video, figures, where, realtime)
    except BaseException as exc:
        RunFolder(out_dir).mark_failed(exc)   # what it holds is incomplete; a rerun replaces it
        raise
    finally:
        claim.release()


def with_plugin_dirs(s: Scenario) -> Scenario:
    """``s`` with the folders of the plug-ins it names added to ``plugin_dirs``, so that its
    scenario.yaml loads in a fresh shell (``compare``, ``open_run``, a re-run) without PYTHONPATH."""
    import dataclasses

    found = [registry.plugin_dir(kind) for _, kind in registry.plugins_of(s)]
    dirs = tuple(dict.fromkeys([*s.plugin_dirs, *(d for d in found if d is not None)]))
    return s if dirs == s.plugin_dirs else dataclasses.replace(s, plugin_dirs=dirs)


def _execute_claimed(s: Scenario, out_dir: Path, progress: bool, video: bool, figures: bool,
                     where, realtime: bool = False) -> RunResult:
    folder = RunFolder(out_dir)
    folder.write_scenario(scenario_to_yaml(with_plugin_dirs(s)))
    observers = []
    recorder = None
    if video or figures:
        from harness.runfolder.figures import FrameRecorder

        recorder = FrameRecorder(out_dir, s, video=video)
        observers.append(recorder)
    result = fly_scenario(s, observers, progress=progress, where=where, realtime=realtime)
    folder.write_timeseries(result.rows)
    folder.write_timing(timing_rows(result.timings))
    summary = result.summary
    if recorder is not None:
        recorder.close()
        if figures:
            try:
                from harness.runfolder.figures import run_figures

                run_figures(out_dir, result.rows, summary, s, timings=result.timings)
            except Exception as exc:  # figures must never lose a run's data
                summary.setdefault("warnings", []).append(f"figures failed: {exc}")
    folder.write_summary(summary_json(summary))
    result.folder = out_dir
    return result


def write_run_folder(folder: RunFolder, result: RunResult) -> None:
    """Write a flown run's data files (scenario.yaml, timeseries.csv, timing.csv, summary.json)."""
    folder.write_scenario(scenario_to_yaml(with_plugin_dirs(result.scenario)))
    folder.write_timeseries(result.rows)
    folder.write_timing(timing_rows(result.timings))
    folder.write_summary(summary_json(result.summary))
    result.folder = folder.path


#: summary.json's top-level keys in the order a reader wants them: what flew, how it ended,
#: how it tracked, soundness, estimation, health, then the machine-dependent timing and the
#: provenance; keys not listed follow the health group in alphabetical order
SUMMARY_ORDER = (
    ("scenario", "seed", "plant", "estimator", "controller", "flare", "lateral"),
    ("outcome", "outcome_reason", "first_contact", "touchdown_on_runway", "touchdown_x_m", "touchdown_sink_mps",
     "touchdown_airspeed_mps", "touchdown_pitch_deg", "t_end_s"),
    ("gs_error_rms_deg", "gs_error_max_deg", "height_error_at_disengage_m", "x_at_disengage_m", "acquired_t_s",
     "engage_t_s", "disengage_t_s"),
    ("interval_violations", "mean_interval_width", "frames", "detected_frames"),
    ("final_params", "param_error", "true_params", "final_cost", "trim_elevator_deg"),
    ("solver_failures", "terminal_violations", "fallbacks", "controller_stats", "faults", "warnings"),
    ("events",),
    ("frame_cost_ratio_p99", "control_path_ratio_p99", "frame_ms_p50", "frame_ms_p99", "frame_ms_max", "wall_s",
     "stage_ms", "estimator_updates", "realtime", "cores"),
    ("provenance",),
)


def _ordered(summary: dict) -> dict:
    """``summary`` with its top-level keys in :data:`SUMMARY_ORDER` and every nested mapping's
    keys sorted (the same bytes for the same run, whatever order the keys were set in)."""
    def sort_nested(v):
        if isinstance(v, dict):
            return {k: sort_nested(v[k]) for k in sorted(v, key=str)}
        if isinstance(v, list):
            return [sort_nested(x) for x in v]
        return v

    placed = [k for group in SUMMARY_ORDER for k in group]
    rest = sorted(k for k in summary if k not in placed)
    tail_at = placed.index("warnings") + 1
    order = placed[:tail_at] + rest + placed[tail_at:]
    return {k: sort_nested(summary[k]) for k in order if k in summary}


def summary_json(summary: dict) -> str:
    return json.dumps(_ordered(_jsonable(summary)), indent=2) + "\n"


def _jsonable(v):
    if isinstance(v, dict):
        return {str(k): _jsonable(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [_jsonable(x) for x in v]
    if isinstance(v, (np.floating, float)):
        f = float(v)
        return f if math.isfinite(f) else None
    if isinstance(v, np.integer):
        return int(v)
    if isinstance(v, np.bool_):
        return bool(v)
    return v
