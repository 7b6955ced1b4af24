"""A run's metrics: pure functions of its timeseries and its events.

Everything here can be recomputed from a run folder (``timeseries.csv`` and
the ``events`` of ``summary.json``): :func:`run_metrics` takes the columns as
a mapping of sequences (the recorder's rows or the CSV read back), and
:func:`frame_cost_ratio_p99` the per-frame stage times of ``timing.csv`` with
the timeseries' ``phase`` column.
"""

from __future__ import annotations

import math
from typing import Mapping, Sequence

import numpy as np

from harness.config import PARAM_KEYS
from harness.scenario.procedure import T_EPS

#: interval columns ``<q>_lo, <q>_hi, <q>_true`` of timeseries.csv (``h``, ``htheta``: the
#: flare's height and pitch bounds, present when a flare is configured; ``hz_roll``, ``hz_pitch``:
#: the horizon's, present when the camera paints the sky)
INTERVAL_QUANTITIES = ("phi_b", "wb", "wbp", "phi_e", "we", "theta", "y1", "z", "y1cg", "zcg", "h", "htheta",
                       "lat_roll", "lat_yaw", "lat_y", "hz_roll", "hz_pitch")
#: quantities bounded on every frame the vision bound holds, whatever the detector says
ALWAYS_CHECKED = ("h", "htheta", "lat_roll", "lat_yaw", "lat_y", "hz_roll", "hz_pitch")
#: the glide-slope error is scored from this long after the controller engages [s]
GS_SETTLE_S = 2.0
#: the image pipeline's stages (timing.csv columns): render, detect, measurement model
IMAGE_STAGES = ("render", "detect", "measure")
#: what runs inside the frame: the image pipeline, the estimator's part in the frame (all of
#: it, unless it runs on its own clock: then taking the measurement and any wait for a late
#: update) and the controller (all of it, unless its plan is solved a frame ahead: then the
#: state filter, the guards and any wait for a late plan; physics and the estimator's
#: a_step / y_step split are timed apart)
CONTROL_PATH_STAGES = IMAGE_STAGES + ("estimate", "control")
#: the per-frame compute, wherever it ran: the control path, and the estimator's updates and
#: the controller's plans run off it (``estimate_worker``, ``control_worker``, counted at the
#: frame each takes effect)
COMPUTE_STAGES = CONTROL_PATH_STAGES + ("estimate_worker", "control_worker")
#: phases in which every stage of the per-frame compute runs (estimator and controller)
FULL_PIPELINE_PHASES = ("estimating", "mpc")


def _array(columns: Mapping[str, Sequence], key: str) -> np.ndarray:
    return np.array([np.nan if v is None or v == "" else v for v in columns[key]], dtype=float)


def glide_slope_error(t: np.ndarray, theta_p: np.ndarray, engage_t_s: float,
                      disengage_t_s: float | None) -> tuple[float | None, float | None]:
    """rms and max |theta_p| [deg] from ``engage_t_s + 2 s`` to disengagement (else the end)."""
    t0 = engage_t_s + GS_SETTLE_S
    t1 = disengage_t_s if disengage_t_s is not None else (float(t[-1]) if len(t) else 0.0)
    mask = (t >= t0 - T_EPS) & (t <= t1 + T_EPS) & np.isfinite(theta_p)
    if not mask.any():
        return None, None
    err = np.degrees(theta_p[mask])
    return float(np.sqrt(np.mean(err**2))), float(np.max(np.abs(err)))


def full_pipeline_frames(phase: Sequence[str]) -> np.ndarray:
    """Mask of the frames whose phase is in :data:`FULL_PIPELINE_PHASES`; every frame when none is."""
    mask = np.isin(np.asarray(list(phase), dtype=object), FULL_PIPELINE_PHASES)
    return mask if mask.any() else np.ones(mask.shape, dtype=bool)


def stage_sum(timing: Mapping[str, Sequence], stages: Sequence[str], n: int) -> np.ndarray:
    """Per-frame sum of the ``stages`` columns of ``timing`` over ``n`` frames (a missing cell counts 0)."""
    total = np.zeros(n)
    for key in stages:
        if key in timing:
            total += np.nan_to_num(_array(timing, key)[:n], nan=0.0)
    return total


def frame_cost_ratio_p99(timing: Mapping[str, Sequence], phase: Sequence[str]) -> float | None:
    """Per-frame compute p99 over the image pipeline's p50, on the frames where everything runs.

    The figure of merit of per-frame cost that does not depend on the machine's
    speed: both are measured in the same run.

    Parameters
    ----------
    timing : mapping of stage name -> sequence
        per-frame stage times, one entry per frame, any one unit (``timing.csv``: ms).
    phase : sequence of str
        the timeseries' ``phase`` column (the frames of ``timing``).

    Returns
    -------
    float or None
        p99 over those frames of the sum of :data:`COMPUTE_STAGES` divided by the
        p50 of the sum of :data:`IMAGE_STAGES`, over the frames of
        :func:`full_pipeline_frames`; None without frames or with a zero image time.
    """
    return _ratio_p99(timing, phase, COMPUTE_STAGES)


def _ratio_p99(timing: Mapping[str, Sequence], phase: Sequence[str], stages: Sequence[str]) -> float | None:
    """p99 of the sum of ``stages`` over the image pipeline's p50, on :func:`full_pipeline_frames`."""
    mask = full_pipeline_frames(phase)
    if not mask.size:
        return None
    cost = stage_sum(timing, stages, mask.size)[mask]
    image = stage_sum(timing, IMAGE_STAGES, mask.size)[mask]
    p50 = float(np.percentile(image, 50))
    return float(np.percentile(cost, 99)) / p50 if p50 > 0 else None


def control_path_ratio_p99(timing: Mapping[str, Sequence], phase: Sequence[str]) -> float | None:
    """As :func:`frame_cost_ratio_p99` over :data:`CONTROL_PATH_STAGES`: the p99 of what runs
    inside the frame over the image pipeline's p50 (equal to it when the estimator runs
    inside the frame)."""
    return _ratio_p99(timing, phase, CONTROL_PATH_STAGES)


def soundness(columns: Mapping[str, Sequence]) -> tuple[int, int, dict]:
    """``(violations, detected frames, mean width per quantity)``.

    A frame violates soundness when any finite interval misses its finite truth:
    the detector's quantities on detected frames, the flare's height and pitch
    bounds on every frame that has them.
    """
    detected = _array(columns, "detected") == 1
    bad = np.zeros(detected.shape, dtype=bool)
    widths = {}
    for q in INTERVAL_QUANTITIES:
        if f"{q}_lo" not in columns:
            continue
        rows = np.ones_like(detected) if q in ALWAYS_CHECKED else detected
        lo, hi, tr = (_array(columns, f"{q}_{s}")[rows] for s in ("lo", "hi", "true"))
        miss = np.isfinite(lo) & np.isfinite(tr) & ~((lo <= tr) & (tr <= hi))
        bad[np.flatnonzero(rows)[miss]] = True
        w = hi - lo
        w = w[np.isfinite(w)]
        widths[q] = float(np.mean(w)) if w.size else None
    return int(bad.sum()), int(detected.sum()), widths


def _first_contact(parts) -> str:
    """``structure``, ``main`` or ``nose``: the part whose contact classifies the landing."""
    return "structure" if "structure" in parts else ("main" if "main" in parts else "nose")


def run_metrics(columns: Mapping[str, Sequence], events: Mapping, *, engage_s: float,
                gamma_r_rad: float, true_params: Mapping[str, float] | None = None) -> dict:
    """The summary metrics of one run.

    Parameters
    ----------
    columns : mapping of column name -> sequence
        the timeseries.
    events : mapping
        the supervisor's events (engagement, disengagement, contact, outcome).
    engage_s : float
        the scenario's engagement time, used when the controller never engaged.
    gamma_r_rad : float
        the glide slope (negative).
    true_params : mapping, optional
        the plant's true model parameters (linear plant): adds ``param_error``.
    """
    t = _array(columns, "t")
    out: dict = {"outcome": str(events["outcome"] or "timeout"),
                 "outcome_reason": events["outcome_reason"],
                 "frames": int(t.size), "t_end_s": float(t[-1]) if t.size else 0.0,
                 "engage_t_s": events["engage_t_s"], "disengage_t_s": events["disengage_t_s"]}
    if "acquired_t_s" in events:        # start.wait_for_runway: the first measured frame's time
        out["acquired_t_s"] = events["acquired_t_s"]
    # never engaged: the scenario's engagement time, on the phases' clock (start.wait_for_runway)
    engage = events["engage_t_s"] if events["engage_t_s"] is not None else (
        engage_s + (events.get("acquired_t_s") or 0.0))
    out["gs_error_rms_deg"], out["gs_error_max_deg"] = glide_slope_error(
        t, _array(columns, "theta_p_rad"), engage, events["disengage_t_s"])
    ds = events.get("disengage")
    out["height_error_at_disengage_m"] = (float(ds["pz_m"] - (-ds["px_m"]) * math.tan(-gamma_r_rad))
                                          if ds is not None else None)
    out["x_at_disengage_m"] = float(ds["px_m"]) if ds is not None else None
    cs = events.get("contact")
    out["touchdown_x_m"] = cs["px_m"] if cs else None
    out["touchdown_sink_mps"] = -cs["vz_mps"] if cs else None
    out["touchdown_airspeed_mps"] = cs["airspeed_mps"] if cs else None
    out["touchdown_pitch_deg"] = math.degrees(cs["theta_rad"]) if cs else None
    out["touchdown_on_runway"] = bool(cs["px_m"] >= 0.0) if cs else None
    out["first_contact"] = _first_contact(cs["parts"]) if cs else None
    if cs and "edge_margin_m" in cs:     # a plant with a lateral axis: the contact across the runway
        out["touchdown_y_m"] = cs["py_m"]
        out["touchdown_heading_deg"] = math.degrees(cs["yaw_rad"])
        out["touchdown_bank_deg"] = math.degrees(cs["roll_rad"])
        out["touchdown_drift_mps"] = cs["drift_mps"]
        out["touchdown_edge_margin_m"] = cs["edge_margin_m"]
    out["interval_violations"], out["detected_frames"], out["mean_interval_width"] = soundness(columns)
    final = {k: _array(columns, f"est_{k}")[-1] for k in PARAM_KEYS} if t.size else None
    has_params = final is not None and all(math.isfinite(v) for v in final.values())
    out["final_params"] = {k: float(v) for k, v in final.items()} if has_params else None
    out["final_cost"] = float(_array(columns, "est_cost")[-1]) if has_params else None
    if true_params is not None:
        out["true_params"] = dict(true_params)
        out["param_error"] = {
            k: (abs(out["final_params"][k] - v) / abs(v) if v != 0 else None)
            for k, v in true_params.items()} if has_params else None
    return out
