"""One closed-loop run: plant -> camera -> detector -> measurement model ->
estimator -> MPC -> plant, at the camera's frame rate.

Phases (``phase`` column of ``timeseries.csv``):

``open_loop``
    the scenario's elevator step sequence, from t = 0;
``estimating``
    the estimator runs (from ``estimator.start_s``), excitation continues;
``mpc``
    the MPC flies (from ``controller.engage_s``);
``disengaged``
    from the frame where the runway's beginning no longer fits in the image
    width: the elevator stays where it was (§VII);
``ground``
    after the first gear contact.

A solver that fails never feeds its result downstream: the MPC holds the last
command, the estimator keeps its last estimate; every such event is counted in
``summary.json``'s ``fallbacks``.
"""

from __future__ import annotations

import json
import math
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from harness.config import PARAM_KEYS, ModelParams, PlantState, Scenario
from harness.errors import HarnessError
from harness.experiment import storage as io
from harness.vision.detector import NotSeen
from harness.vision.measurement import interval_columns

PHASES = ("open_loop", "estimating", "mpc", "disengaged", "ground")
OUTCOMES = ("touchdown", "crash", "lost_runway", "timeout")
#: interval columns ``<q>_lo, <q>_hi, <q>_true`` of timeseries.csv
INTERVAL_QUANTITIES = ("phi_b", "wb", "wbp", "phi_e", "we", "theta", "y1", "z", "y1cg", "zcg")
#: summary keys whose values depend on the machine's speed, not the run
TIMING_KEYS = ("wall_s", "frame_ms_p50", "frame_ms_p99", "frame_ms_max", "stage_ms")


def make_plant(s: Scenario):
    """The plant the scenario names (JSBSim imported only when needed)."""
    if s.plant.kind == "jsbsim":
        from harness.plants.jsbsim import JSBSimPlant

        return JSBSimPlant(s)
    from harness.plants.linear import LinearPlant

    return LinearPlant(s, true_linear_params(s))


def true_linear_params(s: Scenario) -> ModelParams:
    """True parameters of the linear plant: the scenario's, else the airframe's
    identified reduced-order model."""
    params = s.plant.linear.params or s.aircraft.linear_model
    if params is None:
        raise HarnessError(
            f"plant.kind linear needs plant.linear.params or aircraft {s.aircraft.name!r} "
            "linear_model (see scripts/identify_linear_model.py)"
        )
    return params


def theta_p_of(px_m: float, pz_m: float, gamma_r: float) -> float:
    """theta_p = atan(p_z / p_x) - gamma_R (§IV-B); 0 on the slope, < 0 above it."""
    return math.atan(pz_m / px_m) - gamma_r if px_m < 0 else float("nan")


def theta_v_of(vx: float, vz: float, gamma_r: float) -> float:
    return math.atan2(vz, vx) - gamma_r


@dataclass
class Counters:
    fallbacks: dict = field(default_factory=dict)

    def count(self, kind: str, n: int = 1):
        self.fallbacks[kind] = self.fallbacks.get(kind, 0) + n


class Progress:
    """A one-line progress bar on stderr (quiet when disabled)."""

    def __init__(self, enabled: bool, total_s: float, label: str):
        self.enabled = enabled
        self.total = max(total_s, 1e-9)
        self.label = label
        self.tty = sys.stderr.isatty()
        self._last = -1.0

    def update(self, t_s: float, x_m: float, phase: str):
        if not self.enabled:
            return
        step = 0.1 if self.tty else 2.0
        if t_s - self._last < step:
            return
        self._last = t_s
        frac = min(1.0, t_s / self.total)
        bar = "#" * int(30 * frac) + "-" * (30 - int(30 * frac))
        line = f"{self.label} [{bar}] t={t_s:5.1f}s x={x_m:7.1f}m {phase:<10}"
        sys.stderr.write(("\r" + line) if self.tty else (line + "\n"))
        sys.stderr.flush()

    def close(self):
        if self.enabled and self.tty:
            sys.stderr.write("\n")


class ClosedLoop:
    """The components of one run and the loop that steps them."""

    def __init__(self, s: Scenario):
        from harness.vision.camera import Camera
        from harness.vision.detector import Detector
        from harness.estimation.estimator import Estimator
        from harness.vision.measurement import MeasurementModel
        from harness.control.mpc import MPC

        self.s = s
        self.tau = s.frame_period_s
        self.n_sub = s.steps_per_frame
        self.gamma_r = s.glide_slope.gamma_r_rad
        self.plant = make_plant(s)
        self.camera = Camera(s.camera, s.runway)
        tolerance = None
        if s.faults.robust_detector:
            from harness.vision.detector import ImageTolerance

            tolerance = ImageTolerance.for_faults(s.faults)
        self.detector = Detector(s.camera, s.runway, tolerance)
        self.measurement = MeasurementModel(s.camera, s.runway, s.glide_slope)
        self.estimator = Estimator(s.estimator, self.tau)
        from harness.vision.reference_point import ReferencePoint, lever_arm_m

        # the model describes the CG; the camera is ahead of it (see reference_point)
        self.reference = ReferencePoint(s.camera, s.runway, self.gamma_r, lever_arm_m(s))
        self.controller = MPC(s.controller, self.tau)
        self.faults = None
        if _faults_active(s):
            from harness.vision.faults import FaultInjector

            self.faults = FaultInjector(s.faults, s.seed, s.runway)
        self.counters = Counters()

    # ---------------------------------------------------------------- the loop

    def run(self, progress: bool = False, on_frame=None) -> tuple[list[dict], dict]:
        s = self.s
        state = self.plant.reset()
        u_deg = s.excitation.elevator_deg_at(0.0)
        u_prev_rad = 0.0
        phase = "open_loop"
        rows: list[dict] = []
        timings: list[dict] = []
        events = {"engage_t_s": None, "disengage_t_s": None, "disengage_k": None,
                  "contact_t_s": None, "contact_state": None, "lost_streak": 0,
                  "outcome": None, "outcome_reason": ""}
        bar = Progress(progress, _expected_time(s), s.name)
        max_frames = int(math.floor(s.stop.max_time_s / self.tau + 1e-9)) + 1
        est = None
        u_hist: list[float] = []  # elevator [rad] applied over frame j -> j + 1
        wall0 = time.perf_counter()
        for k in range(max_frames):
            t = k * self.tau
            tm = {}

            c0 = time.perf_counter()
            image = self.camera.render(state.camera)
            c1 = time.perf_counter()
            taken_k = k
            if self.faults is not None:
                image, taken_k = self.faults.deliver(k, image)
            if taken_k != k:
                # A frame delivered twice bounds the pose of the frame it was taken
                # at, not this one: not a measurement of frame k.
                detection = NotSeen(f"stale frame (taken at frame {taken_k}, delivered again)")
                self.counters.count("stale_frame")
            else:
                detection = self.detector.detect(image)
            c2 = time.perf_counter()
            meas = self.measurement.measure(detection) if _is_detection(detection) else None
            outputs = self.reference.to_cg(meas.outputs) if meas is not None else None
            if meas is not None and outputs is None:
                self.counters.count("reference_point_unbounded")
                meas = None
            seen = meas is not None
            truth = self.measurement.truth(state.camera, wbp_row=getattr(detection, "wbp_row", None))
            truth_cg = self.reference.truth(state)
            c3 = time.perf_counter()
            tm.update(render=c1 - c0, detect=c2 - c1, measure=c3 - c2)

            est = self.estimator.step(k, outputs, u_prev_rad, truth_cg)
            c4 = time.perf_counter()
            tm["estimate"] = c4 - c3
            tm["a_step"] = est.a_step_ms / 1e3
            tm["y_step"] = est.y_step_ms / 1e3

            # --- supervisor: which phase this frame is in
            if state.on_ground or events["contact_t_s"] is not None:
                phase = "ground"
            elif phase == "disengaged":
                pass
            elif t + 1e-9 >= s.controller.engage_s and _beginning_out_of_width(detection):
                phase = "disengaged"
                events["disengage_t_s"], events["disengage_k"] = t, k
                events["disengage_state"] = state
            elif t + 1e-9 >= s.controller.engage_s:
                phase = "mpc"
            elif t + 1e-9 >= s.estimator.start_s:
                phase = "estimating"
            else:
                phase = "open_loop"

            # --- command
            ctrl = None
            if phase in ("open_loop", "estimating"):
                u_deg = s.excitation.elevator_deg_at(t)
            elif phase == "mpc":
                if events["engage_t_s"] is None:
                    events["engage_t_s"] = t
                params = est.params
                if params is None or est.y_hat is None or not est.ok:
                    self.counters.count("mpc_no_estimate")
                else:
                    theta_p_hist, theta_hist = self._mpc_history(k, est, params, u_hist)
                    ctrl = self.controller.step(k, params, theta_p_hist, theta_hist, u_prev_rad)
                    if ctrl.ok:
                        u_deg = float(ctrl.elevator_deg)
                    else:
                        self.counters.count(f"mpc_{ctrl.fallback or ctrl.status}")
            c5 = time.perf_counter()
            tm["control"] = c5 - c4
            u_deg = float(np.clip(u_deg, -s.controller.elevator_limit_deg, s.controller.elevator_limit_deg))

            row = self._row(k, t, phase, state, detection, meas, truth, est, u_deg, ctrl, outputs, truth_cg)
            rows.append(row)
            if on_frame is not None:
                on_frame(k, image, detection, meas, truth, row)

            # --- stop conditions (before stepping the physics past them)
            if seen or phase in ("disengaged", "ground") or t < s.controller.engage_s:
                events["lost_streak"] = 0
            else:
                events["lost_streak"] += 1
            if self._decide_stop(events, state, t, phase, k):
                timings.append(tm)
                break

            p0 = time.perf_counter()
            u_hist.append(math.radians(u_deg))
            state = self.plant.step(u_deg, self.n_sub)
            tm["physics"] = time.perf_counter() - p0
            timings.append(tm)
            u_prev_rad = math.radians(u_deg)
            if state.on_ground and events["contact_t_s"] is None:
                events["contact_t_s"] = t + self.tau
                events["contact_state"] = state
                if self._structure_contact():
                    events["outcome"], events["outcome_reason"] = "crash", "structure touched the ground"
            bar.update(t, state.px_m, phase)
        else:
            if events["outcome"] is None:
                events["outcome"], events["outcome_reason"] = "timeout", "max_time_s reached"
        bar.close()
        wall = time.perf_counter() - wall0
        summary = self._summary(rows, timings, events, est, wall)
        return rows, summary

    # ---------------------------------------------------------------- helpers

    def _mpc_history(self, k, est, params, u_hist):
        """theta_p and theta at frames (k - 1, k) for the MPC's state (see
        ``controller.state_lag_frames``)."""
        lag = self.s.controller.state_lag_frames
        (y1a, y2a, _za), (y1b, y2b, _zb) = est.y_hat
        paper = (y1a + y2a, y1b + y2b), (y2a, y2b)
        if lag == 0:
            return paper
        from harness.estimation import model as M

        frames = self.estimator.frames
        Y = self.estimator.Y
        for L in range(lag, 1, -1):
            j0 = k - L
            i = int(np.searchsorted(frames, j0))
            if i + 1 < frames.size and frames[i] == j0 and frames[i + 1] == j0 + 1:
                break
        else:
            self.counters.count("mpc_state_from_latest_outputs")
            return paper
        try:
            x = M.recover_state(params, Y[i, :2], Y[i + 1, :2], j0, self.tau)
            prev = x
            for j in range(j0, k):
                prev = x
                x = M.step_state(x, u_hist[j], params, j, self.tau)
        except Exception:  # a model error (t_f passed) falls back to the paper's state
            self.counters.count("mpc_state_from_latest_outputs")
            return paper
        if not (np.all(np.isfinite(x)) and np.all(np.isfinite(prev))):
            self.counters.count("mpc_state_from_latest_outputs")
            return paper
        return (float(prev[0]), float(x[0])), (float(prev[2]), float(x[2]))

    def _structure_contact(self) -> bool:
        check = getattr(self.plant, "structure_contact", None)
        return bool(check()) if check else False

    def _decide_stop(self, ev, state: PlantState, t, phase, k) -> bool:
        s = self.s
        if ev["outcome"] == "crash":
            return True
        if ev["contact_t_s"] is not None:
            cs = ev["contact_state"]
            if ev["outcome"] is None:
                sink = -cs.vz_mps
                if sink > s.stop.crash_sink_mps:
                    ev["outcome"], ev["outcome_reason"] = "crash", f"sink rate {sink:.2f} m/s at contact"
                elif ev["disengage_t_s"] is None and cs.px_m < 0.0:
                    # flown into the ground short of the runway while still on the camera
                    ev["outcome"] = "crash"
                    ev["outcome_reason"] = (f"ground contact {-cs.px_m:.1f} m short of the runway "
                                            "before disengagement")
                else:
                    ev["outcome"], ev["outcome_reason"] = "touchdown", "gear contact"
            return t - ev["contact_t_s"] >= s.stop.ground_time_s - 1e-9
        if state.pz_m < s.stop.min_height_m:
            ev["outcome"], ev["outcome_reason"] = "crash", f"height {state.pz_m:.2f} m without gear contact"
            return True
        if ev["lost_streak"] >= s.stop.lost_frames:
            ev["outcome"] = "lost_runway"
            ev["outcome_reason"] = f"no detection for {ev['lost_streak']} frames while the MPC flew"
            return True
        if state.px_m > s.runway.length_m:
            ev["outcome"], ev["outcome_reason"] = "timeout", "flew past the runway's end"
            return True
        return False

    def _row(self, k, t, phase, st: PlantState, detection, meas, truth, est, u_deg, ctrl,
             outputs, truth_cg) -> dict:
        row = {"t": t, "phase": phase, "k": k}
        row.update(interval_columns(meas, truth))
        nan = float("nan")
        # the estimator's (CG-referenced) signals beside their truth
        row.update(
            y1cg_lo=outputs.y1_lo if outputs else nan, y1cg_hi=outputs.y1_hi if outputs else nan,
            y1cg_true=truth_cg.y1,
            zcg_lo=outputs.z_lo if outputs else nan, zcg_hi=outputs.z_hi if outputs else nan,
            zcg_true=truth_cg.z,
        )
        if meas is not None:
            row["detect_reason"] = ""
        elif _is_detection(detection):
            row["detect_reason"] = "measurement could not be bounded"
        else:
            row["detect_reason"] = str(getattr(detection, "reason", "not seen"))
        row.update(
            px_m=st.px_m, pz_m=st.pz_m, vx_mps=st.vx_mps, vz_mps=st.vz_mps,
            theta_rad=st.theta_rad, q_radps=st.q_radps,
            theta_p_rad=theta_p_of(st.px_m, st.pz_m, self.gamma_r),
            theta_v_rad=theta_v_of(st.vx_mps, st.vz_mps, self.gamma_r),
            airspeed_mps=st.airspeed_mps, alpha_rad=st.alpha_rad,
            py_m=st.py_m, roll_rad=st.roll_rad, yaw_rad=st.yaw_rad,
            elevator_deg=u_deg,
        )
        params = est.params
        for key in PARAM_KEYS:
            row[f"est_{key}"] = getattr(params, key) if params is not None else nan
        y_hat = est.y_hat
        if y_hat is not None:
            row["y1_est"], row["y2_est"], row["z_est"] = y_hat[-1]
        else:
            row["y1_est"] = row["y2_est"] = row["z_est"] = float("nan")
        row["est_cost"] = float(est.cost)
        row["mpc_ok"] = "" if ctrl is None else int(bool(ctrl.ok))
        row["mpc_terminal_violation"] = float("nan") if ctrl is None else float(ctrl.terminal_violation)
        return row

    def _summary(self, rows, timings, ev, est, wall) -> dict:
        s = self.s
        gam = self.gamma_r
        t = np.array([r["t"] for r in rows])
        th_p = np.array([r["theta_p_rad"] for r in rows])
        summary: dict = {"scenario": s.name, "seed": s.seed, "plant": s.plant.kind,
                         "estimator": s.estimator.kind}
        summary["outcome"] = ev["outcome"] or "timeout"
        summary["outcome_reason"] = ev["outcome_reason"]
        summary["frames"] = len(rows)
        summary["t_end_s"] = float(t[-1]) if len(t) else 0.0
        summary["engage_t_s"] = ev["engage_t_s"]
        summary["disengage_t_s"] = ev["disengage_t_s"]
        # glide-slope error from MPC engagement + 2 s to disengagement
        t0 = (ev["engage_t_s"] if ev["engage_t_s"] is not None else s.controller.engage_s) + 2.0
        t1 = ev["disengage_t_s"] if ev["disengage_t_s"] is not None else (
            float(t[-1]) if len(t) else 0.0)
        mask = (t >= t0 - 1e-9) & (t <= t1 + 1e-9) & np.isfinite(th_p)
        if mask.any():
            err = np.degrees(th_p[mask])
            summary["gs_error_rms_deg"] = float(np.sqrt(np.mean(err**2)))
            summary["gs_error_max_deg"] = float(np.max(np.abs(err)))
        else:
            summary["gs_error_rms_deg"] = summary["gs_error_max_deg"] = None
        ds = ev.get("disengage_state")
        if ds is not None:
            summary["height_error_at_disengage_m"] = float(ds.pz_m - (-ds.px_m) * math.tan(-gam))
            summary["x_at_disengage_m"] = float(ds.px_m)
        else:
            summary["height_error_at_disengage_m"] = None
            summary["x_at_disengage_m"] = None
        cs = ev["contact_state"]
        summary["touchdown_x_m"] = float(cs.px_m) if cs is not None else None
        summary["touchdown_sink_mps"] = float(-cs.vz_mps) if cs is not None else None
        summary["touchdown_airspeed_mps"] = float(cs.airspeed_mps) if cs is not None else None
        summary["touchdown_pitch_deg"] = float(math.degrees(cs.theta_rad)) if cs is not None else None
        summary["touchdown_on_runway"] = bool(cs.px_m >= 0.0) if cs is not None else None
        summary["hard_landing"] = (bool(-cs.vz_mps > s.stop.hard_landing_sink_mps)
                                   if cs is not None else None)
        # soundness
        viol = 0
        widths = {}
        detected = [r for r in rows if r["detected"] == 1]
        for r in detected:
            bad = False
            for q in INTERVAL_QUANTITIES:
                lo, hi, tr = r[f"{q}_lo"], r[f"{q}_hi"], r[f"{q}_true"]
                if math.isfinite(lo) and math.isfinite(tr) and not (lo <= tr <= hi):
                    bad = True
            viol += int(bad)
        for q in INTERVAL_QUANTITIES:
            w = [r[f"{q}_hi"] - r[f"{q}_lo"] for r in detected if math.isfinite(r[f"{q}_hi"] - r[f"{q}_lo"])]
            widths[q] = float(np.mean(w)) if w else None
        summary["interval_violations"] = viol
        summary["detected_frames"] = len(detected)
        summary["mean_interval_width"] = widths
        # estimates
        params = est.params
        summary["final_params"] = params.as_dict() if params is not None else None
        summary["final_cost"] = float(est.cost) if params is not None else None
        if s.plant.kind == "linear":
            # the plant's own parameters: t_f and C_w follow from the scenario's geometry
            true = self.plant.params
            summary["true_params"] = true.as_dict()
            if params is not None:
                summary["param_error"] = {
                    k: (abs(getattr(params, k) - getattr(true, k)) / abs(getattr(true, k))
                        if getattr(true, k) != 0 else None)
                    for k in PARAM_KEYS
                }
            else:
                summary["param_error"] = None
        if hasattr(self.plant, "trim_elevator_deg"):
            summary["trim_elevator_deg"] = self.plant.trim_elevator_deg
        fb = dict(self.counters.fallbacks)
        for key, val in est.fallbacks.items():
            if val:
                fb[f"estimator_{key}"] = int(val)
        ctl_counters = getattr(self.controller, "counters", {}) or {}
        for key in ("solver_failures", "invalid_inputs"):
            if ctl_counters.get(key):
                fb[f"mpc_{key}"] = int(ctl_counters[key])
        summary["fallbacks"] = dict(sorted(fb.items()))
        summary["mpc_counters"] = {k: int(v) for k, v in sorted(ctl_counters.items())}
        est_fb = est.fallbacks
        summary["solver_failures"] = int(ctl_counters.get("solver_failures", 0)) + int(
            sum(v for k, v in est_fb.items() if k.startswith("y_step_") or k.startswith("a_step_")))
        summary["terminal_violations"] = int(ctl_counters.get("terminal_violations", 0))
        if self.faults is not None:
            summary["faults"] = self.faults.counts()
        # timing (excluded from reproducibility comparisons)
        compute = np.array([sum(v for key, v in tm.items() if key not in ("physics", "a_step", "y_step"))
                            for tm in timings]) * 1e3
        summary["wall_s"] = wall
        summary["frame_ms_p50"] = float(np.percentile(compute, 50)) if compute.size else None
        summary["frame_ms_p99"] = float(np.percentile(compute, 99)) if compute.size else None
        summary["frame_ms_max"] = float(np.max(compute)) if compute.size else None
        stages = {}
        for key in ("physics", "render", "detect", "measure", "estimate", "a_step", "y_step", "control"):
            vals = np.array([tm.get(key, 0.0) for tm in timings]) * 1e3
            if vals.size:
                stages[key] = {"p50": float(np.percentile(vals, 50)), "p99": float(np.percentile(vals, 99)),
                               "max": float(vals.max())}
        summary["stage_ms"] = stages
        self.timings = timings
        return summary


def _faults_active(s: Scenario) -> bool:
    f = s.faults
    return any(getattr(f, k) for k in ("dropout_prob", "salt_prob", "noise_sigma", "blur_px",
                                       "occlusion_fraction", "duplicate_prob"))


def _expected_time(s: Scenario) -> float:
    vg = s.start.airspeed_mps - s.wind.headwind_mps
    return min(s.stop.max_time_s, s.start.distance_m / max(vg, 1.0) + 1.0)


def _is_detection(d) -> bool:
    return not isinstance(d, NotSeen)


#: the detector's reason when the runway's beginning no longer fits in the image width (§VII's
#: disengagement condition)
DISENGAGE_REASON = "runway beginning not fully within image width"


def _beginning_out_of_width(d) -> bool:
    """The detector's own word that the runway's beginning overflows the image width."""
    return not _is_detection(d) and getattr(d, "reason", None) == DISENGAGE_REASON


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
            figures: bool = True) -> dict:
    """Run a scenario and write its folder: scenario.yaml, timeseries.csv,
    timing.csv, summary.json (each written atomically), and figures.

    The folder is claimed first (:func:`storage.claim_run_dir`): a folder that
    holds anything, or that another run claimed a moment ago, is refused with
    ``FileExistsError`` before anything is written or simulated."""
    out_dir = Path(out_dir)
    claim = io.claim_run_dir(out_dir)  # atomic: of two runs into one folder, one loses here
    try:
        return _execute_claimed(s, out_dir, progress, video, figures)
    finally:
        claim.release()


def _execute_claimed(s: Scenario, out_dir: Path, progress: bool, video: bool, figures: bool) -> dict:
    from harness.experiment.scenario import scenario_to_yaml

    io.write_text_atomic(out_dir / "scenario.yaml", scenario_to_yaml(s))
    loop = ClosedLoop(s)
    recorder = None
    if video or figures:
        from harness.experiment.artifacts import FrameRecorder

        recorder = FrameRecorder(out_dir, s, video=video)
    rows, summary = loop.run(progress=progress, on_frame=recorder.on_frame if recorder else None)
    io.write_csv_atomic(out_dir / "timeseries.csv", rows)
    io.write_csv_atomic(out_dir / "timing.csv", [{k: f"{v * 1e3:.4f}" for k, v in tm.items()}
                                                for tm in loop.timings])
    if recorder is not None:
        recorder.close()
        if figures:
            try:
                from harness.experiment.artifacts import run_figures

                run_figures(out_dir, rows, summary, s)
            except Exception as exc:  # figures must never lose a run's data
                summary.setdefault("warnings", []).append(f"figures failed: {exc}")
    io.write_text_atomic(out_dir / "summary.json", json.dumps(_jsonable(summary), indent=2, sort_keys=True) + "\n")
    return summary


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
