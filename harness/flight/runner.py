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
from harness.flight.loop import Components, Pacer, fly
from harness.runfolder.provenance import provenance
from harness.flight.recorders import Progress, TimeseriesRecorder
from harness.runfolder.folder import RunFolder
from harness.scenario.loader import resolved_settings, scenario_to_yaml, settings_kwargs
from harness.scenario.sections import GivenInstance
from harness.scenario.sections import Scenario
from harness.flight.supervisor import Supervisor
from harness.interfaces import RunContext, member
from harness.vision.detector import ImageTolerance
from harness.vision.faults import FaultInjector
from harness.vision.height import HeightBound
from harness.vision.measurement import MeasurementModel
from harness.vision.reference_point import ReferencePoint

#: summary keys whose values depend on the machine's speed, not the run
TIMING_KEYS = ("wall_s", "frame_ms_p50", "frame_ms_p99", "frame_ms_max", "frame_cost_ratio_p99",
               "control_path_ratio_p99", "estimator_updates", "realtime", "stage_ms")
#: the timed stages (the compute is metrics.COMPUTE_STAGES; physics and the estimator's
#: sub-steps are reported apart; y_qp is the part of y_step inside Clarabel)
_STAGES = ("physics", "render", "detect", "measure", "estimate", "a_step", "y_step", "y_qp", "control",
           "estimate_worker")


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


def fly_scenario(s: Scenario, observers=(), progress: bool = False, where=None,
                 realtime: bool = False) -> RunResult:
    """Build the scenario's components, fly the loop, return its result (nothing written).

    ``realtime``: pace the loop against the wall clock at the camera's frame rate and report
    deadline misses (``summary["realtime"]``); the results are the same either way."""
    wall0 = time.perf_counter()
    plant = make_component(s.plant, where)
    ctx = context_for(s)
    state = plant.reset(ctx)
    ctx = context_for(s, trim_elevator_deg=member("plant", plant, "trim_elevator_deg"))
    camera, detector = make_component(s.camera, where), make_component(s.detector, where)
    estimator, controller = make_component(s.estimator, where), make_component(s.controller, where)
    if s.estimator.on_own_clock:
        estimator = ScheduledEstimator(estimator, s.estimator.period_frames, s.estimator.latency_frames)
    flare = make_component(s.flare, where)
    flare = flare if member("flare", flare, "active") else None
    for role, component in (("camera", camera), ("detector", detector), ("estimator", estimator),
                            ("controller", controller), ("flare", flare)):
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
        flare=flare, height=HeightBound(s.camera, s.runway, tolerance=tolerance) if flare is not None else None)
    supervisor = Supervisor(s.stop, s.estimator.start_s, s.controller.engage_s, s.runway.length_m,
                            flare=flare is not None, wait_for_runway=s.start.wait_for_runway)
    columns = {**member("controller", controller, "log_columns"), **member("flare", flare, "log_columns")}
    recorder = TimeseriesRecorder(gamma_r, columns, height=parts.height is not None)
    bar = Progress(_expected_time(s), s.name) if progress else None
    pacer = Pacer(ctx.frame_period_s) if realtime else None
    try:
        counters = fly(parts, ctx, supervisor, state, [recorder, *observers] + ([bar] if bar else []), pacer)
    finally:
        if bar is not None:
            bar.close()
        if isinstance(estimator, ScheduledEstimator):
            estimator.close()
    summary = summarize(s, recorder.rows, recorder.timings, supervisor.events, parts, counters.fallbacks,
                        time.perf_counter() - wall0)
    summary["realtime"] = pacer.summary() if pacer is not None else None
    return RunResult(s, summary, recorder.rows, recorder.timings)


def summarize(s: Scenario, rows, timings, events, parts: Components, loop_counts, wall_s) -> dict:
    """summary.json of a run: its metrics, events, counters, timing and provenance."""
    info = member("plant", parts.plant, "info")
    plant_info = dict(info()) if info is not None else {}
    columns = {key: [r.get(key) for r in rows] for key in storage.columns_of(rows)}
    summary = {"scenario": s.name, "seed": s.seed, "plant": s.plant.kind, "estimator": s.estimator.kind,
               "controller": s.controller.kind, "flare": s.flare.kind}
    summary.update(metrics.run_metrics(
        columns, events, engage_s=s.controller.engage_s, gamma_r_rad=s.glide_slope.gamma_r_rad,
        true_params=plant_info.pop("true_params", None)))
    summary.update(plant_info)
    fb = dict(loop_counts)
    for role in ("estimator", "controller", "flare", "detector", "camera"):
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
    summary["cores"] = s.cores
    summary["provenance"] = provenance()
    return summary


def _update_summary(estimator) -> dict:
    """The estimator's clock: its period and latency [frames], its updates' worker compute
    [ms] and how many were late (the loop waited). Machine-dependent, like the timing."""
    if not isinstance(estimator, ScheduledEstimator):
        return {"period_frames": 1, "latency_frames": 0, "count": None, "late": 0, "ms_p50": None, "ms_p99": None}
    ms = np.array(estimator.update_ms)
    return {"period_frames": estimator.period_frames, "latency_frames": estimator.latency_frames,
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


def summary_json(summary: dict) -> str:
    return json.dumps(_jsonable(summary), indent=2, sort_keys=True) + "\n"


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
