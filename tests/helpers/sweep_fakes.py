"""Fake run functions for tests/integration/test_sweep.py.

Each run imports its run function afresh in its own process, so these live at
the top level of an importable module. They write a run folder the way the
runner does (summary.json last) from the task's scenario mapping, in a few
milliseconds and deterministically, except for the timing fields.
"""

from __future__ import annotations

import json
import os
import time
from pathlib import Path

from harness.runfolder import storage

#: headwinds [m/s] at which :func:`misbehaving_run` misbehaves
RAISE_WIND_MPS = 1.0
HANG_WIND_MPS = 2.0
DIE_WIND_MPS = 3.0
#: from this headwind [m/s] on, :func:`gated_run` never finishes
GATE_WIND_MPS = 3.0


def _record_call(task: dict) -> None:
    """Append the run id to <sweep>/calls.txt (O_APPEND: safe across processes)."""
    calls = Path(task["run_dir"]).parent.parent / "calls.txt"
    fd = os.open(calls, os.O_WRONLY | os.O_APPEND | os.O_CREAT, 0o644)
    try:
        os.write(fd, (task["run_id"] + "\n").encode())
    finally:
        os.close(fd)


def fake_run(task: dict) -> None:
    """A deterministic 'run': outcome and metrics are functions of the scenario."""
    _record_call(task)
    t0 = time.perf_counter()
    sc = task["scenario"]
    wind = float(sc["wind"]["headwind_mps"])
    width = int(sc.get("camera", {}).get("width_px", 640))
    kind = sc.get("estimator", {}).get("kind", "quantized")
    seed = int(sc["seed"])
    run_dir = Path(task["run_dir"])
    run_dir.mkdir(parents=True, exist_ok=False)
    storage.write_text_atomic(run_dir / "scenario.yaml", json.dumps(sc, sort_keys=True))
    storage.write_csv_atomic(run_dir / "timeseries.csv", [{"t": 0.0, "seed": seed}])
    gs = 0.1 * abs(wind) + 100.0 / width + (0.05 if kind == "basic" else 0.0) + (seed % 7) * 1e-3
    summary = {
        "scenario": sc["name"], "seed": seed, "estimator": kind,
        "outcome": "landed" if wind < 8 or kind == "quantized" else "crash",
        "gs_error_rms_deg": gs,
        "detected_frames": 0 if width < 200 else 120,
        "gs_error_max_deg": 2 * gs,
        "mean_interval_width": {"y1": 0.01 * seed, "z": None},
        "fallbacks": {},
        "warnings": ["lists are not scalar metrics"],
        "frame_ms_p50": (time.perf_counter() - t0) * 1e3,
        "stage_ms": {"render": {"p50": time.perf_counter() * 1e-6}},
        "wall_s": time.perf_counter() - t0,
    }
    storage.write_text_atomic(run_dir / "summary.json", json.dumps(summary, indent=2, sort_keys=True))


def misbehaving_run(task: dict) -> None:
    """Raises, hangs or kills its own process at the headwinds named above."""
    wind = float(task["scenario"]["wind"]["headwind_mps"])
    if wind == RAISE_WIND_MPS:
        _record_call(task)
        Path(task["run_dir"]).mkdir(parents=True)
        (Path(task["run_dir"]) / "timeseries.csv").write_text("t\n0.0\n")  # half-written folder
        raise RuntimeError("plant diverged at t = 3.2 s")
    if wind == HANG_WIND_MPS:
        _record_call(task)
        time.sleep(120)
    if wind == DIE_WIND_MPS:
        _record_call(task)
        print("segfault imitation", flush=True)
        os._exit(3)
    fake_run(task)


def slow_run(task: dict) -> None:
    """fake_run after 0.5 s, so a test can interrupt a sweep half-way."""
    time.sleep(0.5)
    fake_run(task)


def gated_run(task: dict) -> None:
    """fake_run below GATE_WIND_MPS; from it on, records the call and blocks until
    killed, so that a test can stop a sweep in a known state, without racing it."""
    if float(task["scenario"]["wind"]["headwind_mps"]) >= GATE_WIND_MPS:
        _record_call(task)
        while True:
            time.sleep(1.0)
    fake_run(task)


def no_summary_run(task: dict) -> None:
    """Returns normally without writing summary.json (a broken run function)."""
    Path(task["run_dir"]).mkdir(parents=True)


def env_run(task: dict) -> None:
    """Records the BLAS thread variables the run's process started with."""
    import sys

    numpy_loaded = "numpy" in sys.modules  # before anything here imports it
    run_dir = Path(task["run_dir"])
    run_dir.mkdir(parents=True)
    summary = {"outcome": "landed", "numpy_loaded_at_start": numpy_loaded,
               "env": {k: os.environ.get(k) for k in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS")}}
    storage.write_text_atomic(run_dir / "summary.json", json.dumps(summary))


# what a finished fake_run folder holds (sweep --resume's completeness rule)
fake_run.run_files = ("scenario.yaml", "timeseries.csv", "summary.json")
fake_run.summary_keys = ("scenario", "seed", "outcome")


def sleepy_run(task: dict) -> None:
    """Records its pid in <sweep>/pids.txt, starts its folder, then sleeps for a minute."""
    pids = Path(task["run_dir"]).parent.parent / "pids.txt"
    Path(task["run_dir"]).mkdir(parents=True)
    (Path(task["run_dir"]) / "timeseries.csv").write_text("t\n")
    fd = os.open(pids, os.O_WRONLY | os.O_APPEND | os.O_CREAT, 0o644)
    try:
        os.write(fd, f"{os.getpid()}\n".encode())
    finally:
        os.close(fd)
    time.sleep(60)
