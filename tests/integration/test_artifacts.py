"""Artifacts on a synthetic approach: PNGs are real, sized and not blank; the
video has every frame; comparisons carry a legend naming the runs.

The data are made up (a straight approach, a trapezoid runway drawn with
cv2.fillPoly), so these tests do not depend on the closed loop.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import cv2
import numpy as np
import pytest

from harness.runfolder import figures as A
from harness.runfolder import storage
from harness.config import PARAM_KEYS
from harness.scenario.sections import Scenario
from harness.scenario.loader import scenario_to_yaml, with_overrides

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
FPS = 50.0
N_FRAMES = 120  # 2.4 s: open loop, estimating, MPC, a few undetected frames


def _scenario(name="synthetic", kind="quantized", plant="linear") -> Scenario:
    s = Scenario(name=name)
    return with_overrides(s, [(["estimator", "kind"], kind), (["plant", "kind"], plant),
                              (["estimator", "start_s"], 0.8), (["controller", "engage_s"], 1.4),
                              (["name"], name)])


TRUE = {k: v for k, v in zip(PARAM_KEYS, (8.0, 1.2, -3.0, 0.9, 0.05, -6.0, -4.0, -20.0, -0.02, 4000.0))}


def _approach(s: Scenario, n: int = N_FRAMES, bias: float = 0.0):
    """Rows and images of a made-up approach consistent with the overlay's
    pixel convention (v = cy - fy tan(phi))."""
    intr = A.intrinsics(s)
    H, W = s.camera.height_px, s.camera.width_px
    rows, images = [], []
    rng = np.random.default_rng(0)
    for k in range(n):
        t = k / FPS
        px = -180.0 + 31.0 * t
        pz = -px / 9.0 + 1.5 * math.sin(1.3 * t)
        theta = math.radians(1.0 * math.sin(2.0 * t))
        phi_b = math.atan2(-pz, -px) - theta  # angle of the runway's beginning below the axis
        v_b = intr.row_of(phi_b)
        r_b = int(math.floor(v_b))
        wb = 20.0 * intr.fx / math.hypot(px, pz)
        detected = 1 if k < n - 5 else 0
        phase = ("open_loop" if t < s.estimator.start_s else
                 "estimating" if t < s.controller.engage_s else "mpc")
        img = np.zeros((H, W), np.uint8)
        if detected:
            # runway: trapezoid from the beginning row up to near the horizon, marker bar across it
            v_top = intr.row_of(-theta) + 4
            cx = intr.cx + 3.0 * math.sin(t)
            pts = np.array([[cx - wb / 2, v_b], [cx + wb / 2, v_b], [cx + 1, v_top], [cx - 1, v_top]])
            cv2.fillPoly(img, [np.round(pts * 256).astype(np.int32)], 255, lineType=cv2.LINE_8, shift=8)
            v_e = v_b + 0.8 * (v_top - v_b)
            we = wb * (v_e - v_top) / (v_b - v_top)
            cv2.fillPoly(img, [np.round(np.array([[cx - we / 2, v_e + 1], [cx + we / 2, v_e + 1],
                                                  [cx + we / 2, v_e - 1], [cx - we / 2, v_e - 1]]) * 256)
                              .astype(np.int32)], 128, lineType=cv2.LINE_8, shift=8)
            phi_e = math.atan((intr.cy - v_e) / intr.fy)
        row = {"t": t, "phase": phase, "k": k, "detected": detected}
        nan = float("nan")

        def iv(name, lo, hi, true):
            row[f"{name}_lo"], row[f"{name}_hi"], row[f"{name}_true"] = (lo, hi, true) if detected else (nan, nan, true)

        # pixel rows [r_b, r_b + 1] as angles (v grows downwards, angle upwards)
        iv("phi_b", math.atan((intr.cy - r_b - 1) / intr.fy), math.atan((intr.cy - r_b) / intr.fy), phi_b)
        iv("wb", wb - 1, wb + 1, wb)
        iv("wbp", wb - 1.5, wb + 0.5, wb - 0.5)
        pe = phi_e if detected else 0.0
        iv("phi_e", pe - 0.5 / intr.fy, pe + 0.5 / intr.fy, pe)
        iv("we", we - 1 if detected else nan, we + 1 if detected else nan, nan)
        iv("theta", theta - 0.004, theta + 0.004, theta)
        y1 = math.atan(pz / px) + math.atan(1 / 9) - theta  # theta_p - theta
        iv("y1", y1 - 0.001, y1 + 0.001, y1)
        iv("z", wb - 1, wb + 1, wb)
        row["detect_reason"] = "" if detected else "runway beginning below the image"
        row.update(px_m=px, pz_m=pz, vx_mps=31.0, vz_mps=-31.0 / 9, theta_rad=theta, q_radps=2 * math.cos(2 * t) * 0.017,
                   theta_p_rad=math.atan(pz / px) + math.atan(1 / 9), theta_v_rad=0.01 * math.sin(t),
                   airspeed_mps=36.0 - t, alpha_rad=0.05, py_m=0.0, roll_rad=0.0, yaw_rad=0.0,
                   elevator_deg=(-3.0 if t < 0.5 else 2.0) if phase != "mpc" else -1.0 + math.sin(5 * t))
        for key in PARAM_KEYS:
            tv = TRUE[key]
            row[f"est_{key}"] = (nan if phase == "open_loop" else
                                 tv * (1 + (0.5 + bias) * math.exp(-2 * (t - s.estimator.start_s))
                                       + 0.02 * rng.standard_normal()))
        row.update(y1_est=y1, y2_est=theta, z_est=wb, est_cost=1.0, mpc_ok=1 if phase == "mpc" else "",
                   mpc_terminal_violation=0.0 if phase == "mpc" else nan)
        rows.append(row)
        images.append(img)
    return rows, images


def _summary(s: Scenario, rows, bias=0.0) -> dict:
    final = {k: rows[-1][f"est_{k}"] for k in PARAM_KEYS}
    return {"scenario": s.name, "seed": s.seed, "plant": s.plant.kind, "estimator": s.estimator.kind,
            "outcome": "timeout", "outcome_reason": "synthetic", "frames": len(rows),
            "engage_t_s": s.controller.engage_s, "disengage_t_s": None, "touchdown_x_m": None,
            "final_params": final, "true_params": dict(TRUE),
            "param_error": {k: abs(final[k] - TRUE[k]) / abs(TRUE[k]) for k in PARAM_KEYS}}


def _check_png(path: Path, size_in: tuple[float, float]):
    data = path.read_bytes()
    assert data[:8] == PNG_SIGNATURE, f"{path.name} is not a PNG"
    img = cv2.imread(str(path), cv2.IMREAD_COLOR)
    assert img is not None
    assert img.shape[:2] == (round(size_in[1] * A.DPI), round(size_in[0] * A.DPI)), img.shape
    assert float(img.std()) > 10.0, f"{path.name} looks blank"
    return img


def _write_run(run_dir: Path, s: Scenario, rows, images, video=False, bias=0.0):
    """A run folder as runner.execute writes it."""
    run_dir.mkdir(parents=True)
    storage.write_text_atomic(run_dir / "scenario.yaml", scenario_to_yaml(s))
    rec = A.FrameRecorder(run_dir, s, video=video)
    for k, (img, row) in enumerate(zip(images, rows)):
        rec.record(k, img, None, row)
    storage.write_csv_atomic(run_dir / "timeseries.csv", rows)
    rec.close()
    summary = _summary(s, rows, bias)
    A.run_figures(run_dir, rows, summary, s)
    storage.write_text_atomic(run_dir / "summary.json", json.dumps(summary, indent=2))
    return rec, summary


def test_run_figures_and_video(tmp_path):
    s = _scenario()
    rows, images = _approach(s)
    rec, _ = _write_run(tmp_path / "run", s, rows, images, video=True)
    run = tmp_path / "run"
    _check_png(run / "estimates.png", A.FIG_ESTIMATES)
    _check_png(run / "trajectory.png", A.FIG_TRAJECTORY)
    _check_png(run / "camera.png", A.FIG_CAMERA)
    # camera.png shows the first detected frame after the MPC engaged
    k, _img, row, _ = rec.representative()
    assert row["phase"] == "mpc" and row["detected"] == 1
    assert all(r["phase"] != "mpc" or r["detected"] != 1 for r in rows[:k])
    # the video: every frame, readable back, no temp file left behind
    video = rec.video_path
    assert video is not None and video.exists() and video.name in ("camera.mp4", "camera.avi")
    assert not list(run.glob(".camera.tmp*"))
    cap = cv2.VideoCapture(str(video))
    assert cap.isOpened()
    assert int(cap.get(cv2.CAP_PROP_FRAME_COUNT)) == N_FRAMES
    n, first = 0, None
    while True:
        ok, frame = cap.read()
        if not ok:
            break
        if first is None:
            first = frame
        n += 1
    cap.release()
    assert n == N_FRAMES
    assert first.shape[:2] == (s.camera.height_px * A.VIDEO_SCALE, s.camera.width_px * A.VIDEO_SCALE)


def test_mp4v_is_the_codec():
    """The opencv-python-headless wheel writes mp4v; if this fails, the
    recorder falls back to MJPG .avi with a warning."""
    s = _scenario()
    intr = A.intrinsics(s)
    assert cv2.VideoWriter_fourcc(*"mp4v") != 0
    assert A.VIDEO_CODECS[0] == ("mp4v", ".mp4")
    assert intr.cy == pytest.approx((s.camera.height_px - 1) / 2)


def test_no_video_without_flag_and_camera_fallback(tmp_path):
    s = _scenario()
    rows, images = _approach(s, n=20)  # never reaches the MPC: the middle detected frame
    rec = A.FrameRecorder(tmp_path, s, video=False)
    for k, (img, row) in enumerate(zip(images, rows)):
        rec.record(k, img, None, row)
    rec.close()
    assert not list(tmp_path.glob("camera.*4")) and not list(tmp_path.glob("camera.avi"))
    k, _, row, _ = rec.representative()
    assert row["detected"] == 1 and k == 7  # 15 detected frames (0..14) -> index 7
    _check_png(tmp_path / "camera.png", A.FIG_CAMERA)


def test_overlay_geometry_matches_image():
    """The phi_b band lands on the runway's bottom row, the widths match."""
    s = _scenario()
    rows, images = _approach(s, n=60)
    intr = A.intrinsics(s)
    row, img = rows[40], images[40]
    geo = {g.name: g for g in A.overlay_geometry(img, row, intr)}
    lit = np.flatnonzero((img != 0).any(axis=1))
    bottom = lit.max()
    assert geo["begin"].v_top == pytest.approx(bottom, abs=1.01)
    assert geo["above"].v_width < geo["begin"].v_top
    cols = np.flatnonzero(img[int(round(geo["above"].v_width))])
    assert geo["above"].u_center == pytest.approx(0.5 * (cols[0] + cols[-1]))
    bgr = A.draw_overlay(img, row, intr)
    assert bgr.shape == (img.shape[0] * A.VIDEO_SCALE, img.shape[1] * A.VIDEO_SCALE, 3)
    # the overlay draws in colour; the grey frame has none
    assert (np.ptp(bgr.astype(int), axis=2) > 50).sum() > 500


def test_compare_runs_legend(tmp_path, monkeypatch):
    drawn = []
    real_save = A._save_fig

    def spy(fig, path):
        legends = [lg for lg in fig.legends] + [ax.get_legend() for ax in fig.axes if ax.get_legend()]
        drawn.append((Path(path).name, [t.get_text() for lg in legends for t in lg.get_texts()]))
        return real_save(fig, path)

    s_q, s_b = _scenario(kind="quantized"), _scenario(kind="basic")
    rows_q, images = _approach(s_q)
    rows_b, _ = _approach(s_b, bias=0.4)
    _write_run(tmp_path / "q", s_q, rows_q, images)
    _write_run(tmp_path / "b", s_b, rows_b, images, bias=0.4)
    monkeypatch.setattr(A, "_save_fig", spy)
    out = A.compare_runs([tmp_path / "q", tmp_path / "b"], None)
    assert out.parent == tmp_path.resolve() and out.name.startswith("compare-")
    _check_png(out / "estimates.png", A.FIG_ESTIMATES)
    _check_png(out / "trajectory.png", A.FIG_TRAJECTORY)
    assert (out / "camera.png").read_bytes()[:8] == PNG_SIGNATURE
    texts = dict(drawn)
    for name in ("estimates.png", "trajectory.png"):
        assert "synthetic / quantized" in texts[name] and "synthetic / basic" in texts[name], texts[name]
    meta = json.loads((out / "compare.json").read_text())
    assert [r["label"] for r in meta["runs"]] == ["synthetic / quantized", "synthetic / basic"]


def test_figures_survive_missing_data(tmp_path):
    """A run that never estimated (all NaN estimates, no truth) still draws."""
    s = _scenario(plant="jsbsim")
    rows, images = _approach(s, n=30)
    for r in rows:
        for key in PARAM_KEYS:
            r[f"est_{key}"] = float("nan")
    summary = {"outcome": "lost_runway", "engage_t_s": None}
    A.run_figures(tmp_path, rows, summary, s)
    _check_png(tmp_path / "trajectory.png", A.FIG_TRAJECTORY)
    assert (tmp_path / "estimates.png").read_bytes()[:8] == PNG_SIGNATURE


def test_the_estimates_limits_start_on_the_components_clock():
    """Under start.wait_for_runway the estimator starts start_s after the runway is first
    seen, not start_s into the run: the figure's y-limits skip the frames before that."""
    s = _scenario()
    plain = A.RunData("a", {}, {"outcome": "landed"}, s)
    waited = A.RunData("b", {}, {"outcome": "landed", "acquired_t_s": 3.25}, s)
    assert A.estimates_settled_t_s(plain) == pytest.approx(s.estimator.start_s + 0.5)
    assert A.estimates_settled_t_s(waited) == pytest.approx(3.25 + s.estimator.start_s + 0.5)
    assert A.estimates_settled_t_s(A.RunData("c", {}, {"acquired_t_s": None}, s)) == pytest.approx(
        s.estimator.start_s + 0.5)


def test_the_estimates_figure_takes_its_limits_after_the_estimator_starts(tmp_path, monkeypatch):
    """figure_estimates gives _robust_limits the estimates from estimates_settled_t_s on only."""
    s = _scenario()
    t = np.arange(0.0, 8.0, 0.5)
    cols = {"t": t, **{f"est_{key}": t.copy() for key in PARAM_KEYS}}
    got = []
    monkeypatch.setattr(A, "_robust_limits", lambda values, extra=(): got.append(values) or None)
    run = A.RunData("b", cols, {"outcome": "landed", "acquired_t_s": 3.0}, s)
    A.figure_estimates([run], tmp_path / "e.png", "title")
    t0 = 3.0 + s.estimator.start_s + 0.5
    # each parameter: the values of the frames from t0 on (in its display unit)
    assert len(got) == len(PARAM_KEYS) and all(v[0].size == np.sum(t >= t0) == 7 for v in got)


def test_a_dive_at_the_end_is_marked_not_scaled_to():
    """The pitch axis shows the approach; a -70 deg dive at the end is marked with its value."""
    from matplotlib.figure import Figure

    from harness.runfolder.figures import _approach_limits

    t = np.arange(0, 10, 0.02)
    pitch = 3 * np.sin(t) + 2.0
    pitch[-25:] = np.linspace(2, -70, 25)               # the last half second: a dive
    ax = Figure().subplots()
    ax.plot(t, pitch)
    _approach_limits(ax, [(t, pitch)], "deg")
    lo, hi = ax.get_ylim()
    assert -30 < lo < -1 and hi < 10                     # not scaled to the dive
    notes = [x.get_text() for x in ax.texts]
    assert notes == ["beyond the axis: -70 deg at t = 10.0 s"]
    calm = Figure().subplots()
    calm.plot(t, 3 * np.sin(t))
    before = calm.get_ylim()
    _approach_limits(calm, [(t, 3 * np.sin(t))], "deg")
    assert calm.get_ylim() == before and not calm.texts          # nothing beyond: untouched
