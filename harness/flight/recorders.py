"""Observers of the closed loop: the timeseries, the stage timings, progress.

An observer has ``on_frame(frame)`` (a :class:`~harness.flight.loop.Frame`)
and optionally ``close()``. The figures and the video are observers too
(:class:`harness.runfolder.figures.FrameRecorder`).
"""

from __future__ import annotations

import math
import sys

from harness.config import PARAM_KEYS
from harness.interfaces import NotSeen
from harness.flight.progress import LogLines, is_terminal
from harness.vision.measurement import interval_columns

_NAN = float("nan")


def theta_p_of(px_m: float, pz_m: float, gamma_r: float) -> float:
    """theta_p = atan(p_z / p_x) - gamma_R (§IV-B); 0 on the slope, < 0 above it."""
    return math.atan(pz_m / px_m) - gamma_r if px_m < 0 else _NAN


def theta_v_of(vx: float, vz: float, gamma_r: float) -> float:
    """theta_v = atan2(v_z, v_x) - gamma_R: the flight path's angle to the slope."""
    return math.atan2(vz, vx) - gamma_r


def _height_columns(frame) -> dict:
    """The flare's height and pitch bounds beside their truth (the camera's pose)."""
    b = frame.height
    h_true, th_true = frame.height_truth
    return {"h_lo": b.h_lo if b else _NAN, "h_hi": b.h_hi if b else _NAN, "h_true": h_true,
            "htheta_lo": b.theta_lo if b else _NAN, "htheta_hi": b.theta_hi if b else _NAN, "htheta_true": th_true}


def _horizon_columns(frame) -> dict:
    """The horizon's bank and pitch bounds beside their truth (the camera's pose)."""
    b, cam = frame.horizon, frame.state.camera
    return {"hz_roll_lo": b.roll_lo_rad if b else _NAN, "hz_roll_hi": b.roll_hi_rad if b else _NAN,
            "hz_roll_true": cam.roll_rad,
            "hz_pitch_lo": b.pitch_lo_rad if b else _NAN, "hz_pitch_hi": b.pitch_hi_rad if b else _NAN,
            "hz_pitch_true": cam.pitch_rad}


def _lateral_columns(frame, log_columns) -> dict:
    """The image's lateral bounds (bank, heading, offset of the camera) beside their truth,
    and the lateral component's log."""
    b, cam = frame.lateral, frame.state.camera
    row = {"lat_roll_lo": b.roll_lo_rad if b else _NAN, "lat_roll_hi": b.roll_hi_rad if b else _NAN,
           "lat_roll_true": cam.roll_rad,
           "lat_yaw_lo": b.yaw_lo_rad if b else _NAN, "lat_yaw_hi": b.yaw_hi_rad if b else _NAN,
           "lat_yaw_true": cam.yaw_rad,
           "lat_y_lo": b.offset_lo_m if b else _NAN, "lat_y_hi": b.offset_hi_m if b else _NAN,
           "lat_y_true": cam.y_m}
    for key, missing in log_columns.items():
        row[key] = frame.lateral_log.get(key, missing)
    return row


def timeseries_row(frame, gamma_r: float, log_columns, height: bool = False, state_columns=(),
                   lateral_columns=None, horizon: bool = False) -> dict:
    """One ``timeseries.csv`` row of ``frame`` (column order is the file's)."""
    row = {"t": frame.t, "phase": frame.phase.value, "k": frame.k}
    meas, outputs, truth_cg, st = frame.measurement, frame.outputs, frame.truth_cg, frame.state
    row.update(interval_columns(meas, frame.truth))
    # the estimator's (CG-referenced) signals beside their truth
    row.update(
        y1cg_lo=outputs.y1_lo if outputs else _NAN, y1cg_hi=outputs.y1_hi if outputs else _NAN,
        y1cg_true=truth_cg.y1,
        zcg_lo=outputs.z_lo if outputs else _NAN, zcg_hi=outputs.z_hi if outputs else _NAN,
        zcg_true=truth_cg.z,
    )
    if meas is not None:
        row["detect_reason"] = ""
    elif not isinstance(frame.detection, NotSeen):
        row["detect_reason"] = "measurement could not be bounded"
    else:
        row["detect_reason"] = frame.detection.reason
    row.update(
        px_m=st.px_m, pz_m=st.pz_m, vx_mps=st.vx_mps, vz_mps=st.vz_mps,
        theta_rad=st.theta_rad, q_radps=st.q_radps,
        theta_p_rad=theta_p_of(st.px_m, st.pz_m, gamma_r),
        theta_v_rad=theta_v_of(st.vx_mps, st.vz_mps, gamma_r),
        airspeed_mps=st.airspeed_mps, alpha_rad=st.alpha_rad,
        py_m=st.py_m, roll_rad=st.roll_rad, yaw_rad=st.yaw_rad,
        elevator_deg=frame.elevator_deg,
    )
    for key in state_columns:
        row[key] = getattr(st, key)
    est = frame.estimate
    params = est.params
    for key in PARAM_KEYS:
        row[f"est_{key}"] = getattr(params, key) if params is not None else _NAN
    if params is not None and frame.clock_s:
        # the estimator's t_f is on its own clock (start.wait_for_runway); the column is the run's
        row["est_t_f"] += frame.clock_s
    if est.y_hat is not None:
        row["y1_est"], row["y2_est"], row["z_est"] = est.y_hat[-1]
    else:
        row["y1_est"] = row["y2_est"] = row["z_est"] = _NAN
    row["est_cost"] = float(est.cost)
    if height:
        row.update(_height_columns(frame))
    for key, missing in log_columns.items():
        row[key] = frame.controller_log.get(key, missing)
    if lateral_columns is not None:
        row.update(_lateral_columns(frame, lateral_columns))
    if horizon:
        row.update(_horizon_columns(frame))
    return row


class TimeseriesRecorder:
    """Keeps every frame's row (and its stage timings) in memory."""

    def __init__(self, gamma_r: float, log_columns=None, height: bool = False, state_columns=(),
                 lateral_columns=None, horizon: bool = False):
        self.gamma_r = gamma_r
        #: whether the horizon's bounds are recorded (the camera paints the sky)
        self.horizon = bool(horizon)
        #: the lateral component's log columns when the image's lateral bounds are recorded (else None)
        self.lateral_columns = None if lateral_columns is None else dict(lateral_columns)
        self.log_columns = dict(log_columns or {})
        self.height = height
        self.state_columns = tuple(state_columns)
        self.rows: list[dict] = []
        self.frames: list = []

    def on_frame(self, frame) -> None:
        row = timeseries_row(frame, self.gamma_r, self.log_columns, self.height, self.state_columns,
                             self.lateral_columns, self.horizon)
        frame.row = row
        self.rows.append(row)
        self.frames.append(frame.timing_s)

    @property
    def timings(self) -> list[dict]:
        """Per-frame stage times [s] (``physics`` is added after the frame is observed)."""
        return self.frames


class Progress:
    """Progress of one run on stderr, by simulated time: a bar with an ETA in a terminal, plain
    lines in a log (:mod:`harness.flight.progress`). ``total_s`` is the expected flight time;
    a run that flies longer stretches it."""

    def __init__(self, total_s: float, label: str, stream=None):
        stream = stream if stream is not None else sys.stderr
        self._total = max(round(total_s, 2), 0.01)
        self._lines = None
        self._bar = None
        if is_terminal(stream):
            from tqdm import tqdm

            self._bar = tqdm(total=self._total, desc=label, unit="s", file=stream,
                             bar_format="{desc} {percentage:3.0f}%|{bar:30}| t={n:.1f}/{total:.1f} s "
                                        "[{elapsed}<{remaining}] {postfix}",
                             mininterval=0.2, leave=True)
        else:
            self._lines = LogLines(label, self._total, "s", stream)

    def on_frame(self, frame) -> None:
        t = round(frame.t, 2)
        if t > self._total:                 # longer than expected (a long flare, a ground roll)
            self._total = round(t * 1.1, 2)
            if self._bar is not None:
                self._bar.total = self._total
            else:
                self._lines.total = self._total
        note = f"x={frame.state.px_m:7.1f} m {frame.phase.value}"
        if self._lines is not None:
            self._lines.update_to(t, note.strip())
            return
        self._bar.n = t
        self._bar.set_postfix_str(note, refresh=False)
        if frame.k % 10 == 0:
            self._bar.refresh()

    def close(self) -> None:
        if self._lines is not None:
            self._lines.total = max(self._lines.n, 0.01)     # the run is over: all of it flown
            self._lines.close()
            return
        self._bar.total = self._bar.n or self._bar.total
        self._bar.refresh()
        self._bar.close()
