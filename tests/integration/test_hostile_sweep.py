"""Sweeps under hostile conditions: a killed parent, a second sweep
in the same folder, torn runs on --resume, bad --dask addresses, huge grids."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest

import sweep_fakes
from harness.cli import main
from harness.errors import ScenarioError
from harness.runfolder import storage
from harness.sweep import execute as sw

from testpaths import ROOT
SMOKE = ROOT / "scenarios" / "smoke-paper-mpc.yaml"
from testpaths import HELPERS as TESTS  # sweep_fakes lives there


def write_sweep(tmp_path, body: str, name: str = "sweep.yaml") -> Path:
    p = tmp_path / name
    p.write_text(f"base: {SMOKE}\n" + textwrap.dedent(body))
    return p


def one_error_line(capsys) -> str:
    err = capsys.readouterr().err
    lines = [ln for ln in err.strip().splitlines() if not ln.startswith("warning: ")]
    assert len(lines) == 1, err
    assert lines[0].startswith("error: ") and "Traceback" not in err, err
    return lines[0]


def alive(pid: int) -> bool:
    try:
        with open(f"/proc/{pid}/stat") as fh:
            return fh.read().rsplit(")", 1)[1].split()[0] != "Z"  # a zombie is dead
    except OSError:
        return False


def wait_for(cond, timeout: float) -> bool:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if cond():
            return True
        time.sleep(0.05)
    return cond()


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc")
def test_killed_sweep_parent_takes_its_runs_with_it_and_resume_completes(tmp_path):
    f = write_sweep(tmp_path, "grid:\n  wind.headwind_mps: [0.0, 1.0, 2.0, 3.0, 4.0]\n")
    out = tmp_path / "out"
    driver = (f"import sys; sys.path.insert(0, {str(TESTS)!r}); import sweep_fakes; "
              "from harness.sweep.execute import sweep; "
              f"sweep({str(f)!r}, {str(out)!r}, workers=2, run_fn=sweep_fakes.sleepy_run, progress=False)")
    proc = subprocess.Popen([sys.executable, "-c", driver], stderr=subprocess.DEVNULL, start_new_session=True)
    pids_file = out / "pids.txt"
    pids: list[int] = []
    try:
        assert wait_for(lambda: pids_file.exists() and len(pids_file.read_text().split()) >= 2, 60)
        pids = [int(p) for p in pids_file.read_text().split()]
        os.kill(proc.pid, signal.SIGKILL)
        proc.wait(30)
        # the runs die with their parent instead of writing on, re-parented
        assert wait_for(lambda: not any(alive(p) for p in pids), 20), [p for p in pids if alive(p)]
    finally:
        for p in pids:  # today's code leaves them running: do not leak them
            if alive(p):
                os.kill(p, signal.SIGKILL)
        if proc.poll() is None:
            proc.kill()
    res = sw.sweep(f, out, workers=2, resume=True, run_fn=sweep_fakes.fake_run, progress=False)
    assert res.n_ok == 5 and res.n_failed == 0 and res.n_resumed == 0
    for p in sw.plan_sweep(f).points:
        assert json.loads((out / "runs" / p.run_id / "summary.json").read_text())["outcome"]


def test_a_second_sweep_in_a_locked_folder_refuses_with_one_line(tmp_path, capsys):
    f = write_sweep(tmp_path, "grid: {seed: [1, 2]}\n")
    out = tmp_path / "out"
    out.mkdir()
    with storage.SweepLock(out):
        assert main(["sweep", str(f), "--out", str(out), "--resume", "--quiet"]) == 2
        assert "another sweep is running in it" in one_error_line(capsys)
        with pytest.raises(FileExistsError, match="another sweep"):
            sw.sweep(f, out, resume=True, run_fn=sweep_fakes.fake_run, progress=False)
    assert not (out / "runs").exists()
    # released: the same resume now runs
    assert sw.sweep(f, out, resume=True, run_fn=sweep_fakes.fake_run, progress=False).n_ok == 2


def test_resume_redoes_runs_with_an_empty_summary_or_a_missing_file_and_drops_temporaries(tmp_path):
    f = write_sweep(tmp_path, "grid:\n  wind.headwind_mps: [0.0, 1.0, 2.0, 3.0]\n")
    out = tmp_path / "out"
    sw.sweep(f, out, run_fn=sweep_fakes.fake_run, progress=False)
    ids = [p.run_id for p in sw.plan_sweep(f).points]
    (out / "runs" / ids[0] / "summary.json").write_text("{}")
    (out / "runs" / ids[1] / "timeseries.csv").unlink()
    (out / "runs" / ids[2] / storage.CLAIM_NAME).write_text("12345\n")  # a killed run's claim
    stale = [out / ".summary.csv.abc.tmp", out / "runs" / ids[3] / ".summary.json.x.tmp"]
    for p in stale:
        p.write_text("half")
    (out / "calls.txt").unlink()
    res = sw.sweep(f, out, resume=True, run_fn=sweep_fakes.fake_run, progress=False)
    assert sorted(sweep_fakes_calls(out)) == sorted(ids[:3])
    assert res.n_resumed == 1 and res.n_ok == 4
    assert not any(p.exists() for p in stale)


def sweep_fakes_calls(out: Path) -> list[str]:
    return (out / "calls.txt").read_text().split() if (out / "calls.txt").exists() else []


def test_the_real_runner_declares_what_a_finished_run_holds(tmp_path):
    run = tmp_path / "r"
    run.mkdir()
    for name in ("scenario.yaml", "timeseries.csv", "summary.json"):
        (run / name).write_text("{}" if name == "summary.json" else "x")
    files, keys = sw._completion_rule(sw.execute_run)
    assert "timing.csv" in files and "outcome" in keys
    assert sw.run_is_complete(run, files, keys) is None
    (run / "timing.csv").write_text("x")
    (run / "summary.json").write_text(json.dumps({"scenario": "a", "seed": 1, "outcome": "crash", "frames": 3}))
    assert sw.run_is_complete(run, files, keys)["outcome"] == "crash"


@pytest.mark.parametrize("address, expected", [
    ("not an address", "not a scheduler address"),
    ("tcp://", "not a scheduler address"),
    ("tcp://127.0.0.1:99999", "not a scheduler address"),
    ("tcp://127.0.0.1:1", "cannot connect to the scheduler"),
])
def test_bad_dask_address_exits_2_and_leaves_no_sweep_folder(tmp_path, capsys, address, expected):
    f = write_sweep(tmp_path, "grid: {seed: [1]}\n")
    out = tmp_path / "out"
    t0 = time.monotonic()
    assert main(["sweep", str(f), "--out", str(out), "--dask", address, "--quiet"]) == 2
    assert time.monotonic() - t0 < 10
    assert expected in one_error_line(capsys)
    assert not out.exists()


def test_a_huge_grid_is_counted_and_refused_before_expansion(tmp_path, capsys):
    axis = "[" + ", ".join(str(i) for i in range(100)) + "]"
    f = write_sweep(tmp_path, f"grid:\n  seed: {axis}\n  controller.horizon: {axis}\n"
                              f"  estimator.iterations: {axis}\n  stop.lost_frames: {axis}\n")
    t0 = time.monotonic()
    assert main(["sweep", str(f), "--out", str(tmp_path / "o"), "--quiet"]) == 2
    assert time.monotonic() - t0 < 2
    assert "100,000,000 points, more than the limit of 10,000" in one_error_line(capsys)
    small = write_sweep(tmp_path, "grid: {seed: [1, 2, 3]}\n", "small.yaml")
    with pytest.raises(ScenarioError, match="--max-points"):
        sw.plan_sweep(small, max_points=2)
    assert len(sw.plan_sweep(small, max_points=3).points) == 3


def test_points_that_resolve_alike_are_run_once(tmp_path):
    plan = sw.plan_sweep(write_sweep(tmp_path, "grid:\n  camera.width_px: [320, 320.0, 640]\n"
                                                "  wind.headwind_mps: [5, 5.0]\n"))
    assert [p.resolved["camera"]["width_px"] for p in plan.points] == [320, 640]
    assert [p.index for p in plan.points] == [0, 1]
    assert len(plan.warnings) == 4 and "(dropped)" in plan.warnings[0]


def test_workers_are_capped_at_the_cpus_with_a_warning(capsys):
    n = sw.usable_cpus()
    assert sw.cap_workers(n + 62) == n
    assert "using" in capsys.readouterr().err
    assert sw.cap_workers(1) == 1
    with pytest.raises(ScenarioError):
        sw.cap_workers(0)


@pytest.mark.parametrize("out", ["", "/dev/null", "FILE", "FILE/sub", "/proc/harness-nope"])
def test_sweep_out_that_cannot_be_a_folder_exits_2_before_running(tmp_path, capsys, out):
    (tmp_path / "FILE").write_text("x")
    f = write_sweep(tmp_path, "grid: {seed: [1]}\n")
    out = out.replace("FILE", str(tmp_path / "FILE"))
    assert main(["sweep", str(f), "--out", out, "--quiet"]) == 2
    one_error_line(capsys)
    assert (tmp_path / "FILE").read_text() == "x"


def test_a_base_that_is_a_symlink_loop_is_one_line(tmp_path, capsys):
    (tmp_path / "loop.yaml").symlink_to(tmp_path / "loop.yaml")
    f = tmp_path / "s.yaml"
    f.write_text("base: loop.yaml\ngrid: {seed: [1]}\n")
    assert main(["sweep", str(f), "--out", str(tmp_path / "o"), "--quiet"]) == 2
    assert "symbolic link loop" in one_error_line(capsys)
