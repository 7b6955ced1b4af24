"""The closed loop and its run folder."""

import json
from pathlib import Path

import numpy as np
import pytest

from harness.flight.runner import TIMING_KEYS, execute
from harness.scenario.loader import load_scenario
from harness.runfolder.storage import read_csv

from testpaths import ROOT
SMOKE = ROOT / "scenarios" / "smoke-paper-mpc.yaml"
#: the CI smoke run: the shipped defaults on a short approach
SMOKE_DEFAULTS = ROOT / "scenarios" / "smoke.yaml"

SUMMARY_KEYS = {
    "outcome", "gs_error_rms_deg", "gs_error_max_deg", "height_error_at_disengage_m", "touchdown_x_m",
    "touchdown_sink_mps", "touchdown_airspeed_mps", "solver_failures", "frames", "interval_violations",
    "mean_interval_width", "final_params", "fallbacks", "frame_ms_p50", "frame_ms_p99", "wall_s",
    "frame_cost_ratio_p99",
}


@pytest.fixture(scope="module")
def smoke_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("smoke") / "run"
    summary = execute(load_scenario(SMOKE_DEFAULTS), out, figures=False).summary
    return out, summary


def test_run_folder_contents(smoke_run):
    out, summary = smoke_run
    for name in ("scenario.yaml", "timeseries.csv", "timing.csv", "summary.json"):
        assert (out / name).is_file(), name
    on_disk = json.loads((out / "summary.json").read_text())
    assert SUMMARY_KEYS <= set(on_disk)
    # the shipped defaults land the short approach on the camera alone, main gear first
    assert on_disk["outcome"] == "landed", on_disk["outcome_reason"]
    assert on_disk["first_contact"] == "main"
    # the summary on disk is the one returned, and names why the run ended
    assert on_disk["outcome"] == summary["outcome"] and on_disk["outcome_reason"]
    assert on_disk["frames"] == summary["frames"] and on_disk["interval_violations"] == 0
    cols = read_csv(out / "timeseries.csv")
    assert list(cols)[:2] == ["t", "phase"]
    assert len(cols["t"]) == summary["frames"]
    assert not list(out.glob(".*.tmp"))  # no temporary files left behind


def test_every_interval_contains_the_truth(smoke_run):
    out, summary = smoke_run
    # seen from the first frame until the flare, where the runway's beginning leaves the image
    # (249 of 402 frames here)
    assert summary["detected_frames"] > 0.5 * summary["frames"]
    assert summary["interval_violations"] == 0
    cols = read_csv(out / "timeseries.csv")
    for q in ("phi_b", "wb", "theta", "y1", "z", "y1cg", "zcg"):
        lo, hi, tr = (np.array(cols[f"{q}_{s}"], dtype=float) for s in ("lo", "hi", "true"))
        ok = np.isfinite(lo)
        assert np.all((lo[ok] <= tr[ok]) & (tr[ok] <= hi[ok])), q


def _glide_slope_errors(out: Path):
    """|theta_p| [deg] over the MPC's first 0.5 s and its last 25 frames, and the engagement time."""
    cols = read_csv(out / "timeseries.csv")
    phase = np.array(cols["phase"])
    t = np.array(cols["t"], dtype=float)
    thp = np.degrees(np.abs(np.array(cols["theta_p_rad"], dtype=float)))
    mpc = phase == "mpc"
    assert mpc.sum() > 50, "the MPC never flew"
    t_engage = t[mpc][0]
    return thp[(t >= t_engage) & (t < t_engage + 0.5)].mean(), thp[mpc][-25:].mean(), t_engage


def test_the_paper_mpc_engages_and_halves_the_glide_slope_error_on_true_outputs(tmp_path):
    """On true outputs (the oracle) the paper's MPC halves the slope error within the short
    approach's 2.4 s of MPC (1.39 -> 0.11 deg). On the quantized estimate how far it gets
    depends on where the first seconds' fit settles, which a last-bit difference between
    processors moves (1.39 -> 1.07 deg on one AMD EPYC, below half on another processor),
    so that is no test; the shipped defaults' landing is (``test_run_folder_contents``)."""
    oracle = tmp_path / "oracle"
    summary = execute(load_scenario(SMOKE, ["estimator.kind=oracle"]), oracle, figures=False).summary
    early, late, t_engage = _glide_slope_errors(oracle)
    assert summary["engage_t_s"] == pytest.approx(t_engage)
    assert late < 0.5 * early, (early, late)


def test_same_scenario_and_seed_give_identical_files(tmp_path):
    # 3.4 s: through the estimator's start (2 s) and 20 MPC frames (from 3 s)
    s = load_scenario(SMOKE, ["stop.max_time_s=3.4"])
    a = tmp_path / "a"
    execute(s, a, figures=False)
    mpc_ok = read_csv(a / "timeseries.csv")["mpc_ok"]
    assert sum(v == 1.0 for v in mpc_ok) >= 15, "the MPC never flew: the comparison would not cover it"
    # re-run from the resolved scenario.yaml of the first run
    b = tmp_path / "b"
    execute(load_scenario(a / "scenario.yaml"), b, figures=False)
    assert (a / "timeseries.csv").read_bytes() == (b / "timeseries.csv").read_bytes()
    sa = json.loads((a / "summary.json").read_text())
    sb = json.loads((b / "summary.json").read_text())
    for key in TIMING_KEYS:
        sa.pop(key, None)
        sb.pop(key, None)
    assert sa == sb


def test_refuses_to_overwrite_a_run(tmp_path):
    out = tmp_path / "r"
    out.mkdir()
    (out / "x").write_text("keep")
    with pytest.raises(FileExistsError):
        execute(load_scenario(SMOKE), out, figures=False)
    assert (out / "x").read_text() == "keep"


def test_disengagement_reason_is_the_detectors():
    """Close to the runway its beginning outgrows the image width: the detector's reason
    must be the one the runner disengages on."""
    from harness.vision.camera import Camera
    from harness.vision.camera import CameraConfig
    from harness.config import Pose, RunwayConfig
    from harness.vision.detector import Detector
    from harness.vision.detector import Why

    cam, rw = CameraConfig(), RunwayConfig()
    d = 25.0
    det = Detector(cam, rw).detect(Camera(cam, rw).render(Pose(-d, 0.0, d / 9, 0.0, 0.0, 0.0)))
    assert det.why is Why.BEGINNING_BEYOND_WIDTH


def test_the_compute_per_frame_is_of_the_frames_where_every_stage_runs():
    """frame_ms_* and stage_ms are over the estimating and MPC frames (as the frame-cost
    ratio), not the cheap frames before estimation starts; every frame when none runs."""
    from harness.flight.runner import timing_summary

    timings = [{"render": 1e-3, "physics": 5e-3}, {"render": 1e-3, "estimate": 9e-3},
               {"render": 1e-3, "estimate": 3e-3, "control": 2e-3, "a_step": 1.0, "y_step": 1.0, "y_qp": 1.0}]
    out = timing_summary(timings, 1.0, ["acquiring", "estimating", "mpc"])
    assert out["frame_ms_p50"] == pytest.approx(8.0) and out["frame_ms_max"] == pytest.approx(10.0)
    assert out["stage_ms"]["estimate"]["p50"] == pytest.approx(6.0)
    assert out["stage_ms"]["physics"]["max"] == 0.0
    every = timing_summary(timings, 1.0, ["open_loop"] * 3)
    assert every["frame_ms_p50"] == pytest.approx(6.0)
    with pytest.raises(ValueError, match="2 phases for 3 frames"):
        timing_summary(timings, 1.0, ["mpc", "mpc"])


def test_the_loop_logs_the_estimators_time_inside_clarabel():
    """timing.csv's y_qp is the estimate's y_qp_ms, frame by frame, and part of y_step."""
    from harness.flight.runner import fly_scenario
    from harness.scenario.loader import load_scenario

    seen = []

    class Watch:
        def on_frame(self, frame):
            seen.append((frame.timing_s["y_qp"], frame.timing_s["y_step"], frame.estimate.y_qp_ms))

    fly_scenario(load_scenario("linear-headwind5", ["stop.max_time_s=2.5"]), observers=[Watch()])
    solved = [(q, y, e) for q, y, e in seen if e > 0]
    assert len(solved) >= 20
    assert all(q == e / 1e3 and 0 < q < y for q, y, e in solved)
    assert all(q == 0.0 for q, _, e in seen if e == 0)
