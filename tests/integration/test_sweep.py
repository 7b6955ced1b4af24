"""Sweeps: planning and validation, failure isolation, resume, determinism,
Dask, and (once the closed loop exists) a real two-worker smoke sweep.

Fake run functions live in tests/helpers/sweep_fakes.py: each run imports its run
function in a fresh process, so they must be top-level and importable.
"""

from __future__ import annotations

import csv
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
from harness.sweep import execute as sw
from harness.cli import main
from harness.errors import ScenarioError
from harness.scenario.loader import load_sweep_file

from testpaths import ROOT
SMOKE = ROOT / "scenarios" / "smoke-paper-mpc.yaml"
from testpaths import HELPERS as TESTS  # sweep_fakes lives there


def write_sweep(tmp_path, body: str, name: str = "sweep.yaml", base: Path = SMOKE) -> Path:
    p = tmp_path / name
    p.write_text(f"base: {base}\n" + textwrap.dedent(body))
    return p


def read_rows(path: Path) -> list[dict]:
    with open(path, newline="") as fh:
        return list(csv.DictReader(fh))


def without_timing(rows: list[dict]) -> list[dict]:
    return [{k: v for k, v in r.items() if not sw.is_timing_column(k)} for r in rows]


def calls(out: Path) -> list[str]:
    f = out / "calls.txt"
    return f.read_text().split() if f.exists() else []


GRID6 = """\
name: six
grid:
  wind.headwind_mps: [0.0, 5.0, 10.0]
  estimator.kind: [quantized, basic]
"""


# ------------------------------------------------------------------ sweep files


def test_shipped_sweeps_plan_and_validate():
    wr = sw.plan_sweep(ROOT / "scenarios" / "sweeps" / "wind-resolution.yaml")
    assert len(wr.points) == 5 * 4 * 2 * 2
    assert wr.base == (ROOT / "scenarios" / "headwind5-paper-mpc.yaml").resolve()
    first = wr.points[0]
    assert first.overrides == {"wind.headwind_mps": -5.0, "camera.width_px": 320, "camera.height_px": 240,
                               "estimator.kind": "quantized", "excitation.amplitude_scale": 1.0}
    assert first.resolved["camera"]["hfov_deg"] == 32.0  # the rest of the section is kept
    assert {(p.resolved["camera"]["width_px"], p.resolved["camera"]["height_px"]) for p in wr.points} == {
        (320, 240), (640, 480), (1280, 960), (1920, 1440)}
    assert sorted({p.resolved["excitation"]["amplitude_scale"] for p in wr.points}) == [0.8, 1.0]
    assert len({p.seed for p in wr.points}) == len(wr.points)  # derived from each point
    assert sw.choose_heatmap_axes(wr) == ("wind.headwind_mps", "camera.width_px", "estimator.kind")
    smoke = sw.plan_sweep(ROOT / "scenarios" / "sweeps" / "smoke.yaml")
    assert len(smoke.points) == 4
    assert all(p.resolved["start"]["distance_m"] == 200.0 for p in smoke.points)


def test_run_ids_and_derived_seeds_are_stable(tmp_path):
    a = sw.plan_sweep(write_sweep(tmp_path, GRID6, "a.yaml"))
    b = sw.plan_sweep(write_sweep(tmp_path, GRID6, "b.yaml"))
    assert [(p.run_id, p.seed) for p in a.points] == [(p.run_id, p.seed) for p in b.points]
    assert len({p.run_id for p in a.points}) == 6 and len({p.seed for p in a.points}) == 6
    assert all(p.run_id.startswith(f"p{p.index:04d}-") for p in a.points)
    # the seed derives from the sweep name too
    renamed = sw.plan_sweep(write_sweep(tmp_path, GRID6.replace("six", "seven"), "c.yaml"))
    assert [p.seed for p in renamed.points] != [p.seed for p in a.points]


def test_points_cross_the_grid_and_accept_nested_or_dotted_keys(tmp_path):
    plan = sw.plan_sweep(write_sweep(tmp_path, """\
        grid:
          seed: [3, 4]
        points:
          - {estimator.kind: basic}
          - {estimator: {kind: quantized, iterations: 3}}
        """))
    assert [p.overrides for p in plan.points] == [
        {"seed": 3, "estimator.kind": "basic"}, {"seed": 4, "estimator.kind": "basic"},
        {"seed": 3, "estimator.kind": "quantized", "estimator.iterations": 3},
        {"seed": 4, "estimator.kind": "quantized", "estimator.iterations": 3}]
    assert [p.seed for p in plan.points] == [3, 4, 3, 4]
    assert plan.points[2].resolved["estimator"]["iterations"] == 3


@pytest.mark.parametrize("body, expected", [
    ("grid: {wind.headwind_mps: [1]}\ncolour: red\n", "colour: unknown key in a sweep file"),
    ("grid: {wind.headwind_mps: []}\n", "grid.wind.headwind_mps: empty list"),
    ("grid: {wind.headwind_mps: 5}\n", "grid.wind.headwind_mps: expected a non-empty list of values, got 5"),
    ("grid: {wind.headwind_mps: [1, 2, 1]}\n", "grid.wind.headwind_mps[2]: 1 repeats grid.wind.headwind_mps[0]"),
    ("grid: {camera: [{width_px: 320}], camera.height_px: [240]}\n", "grid.camera.height_px: overlaps grid key"),
    ("grid: {wind..headwind_mps: [1]}\n", "has an empty part"),
    ("name: a/b\ngrid: {seed: [1]}\n", "name: 'a/b' must not contain path separators"),
    ("points: [{seed: 1}, {seed: 1}]\n", "points[1]: repeats points[0]"),
    ("grid: {seed: [1]}\npoints: [{seed: 2}]\n", "points[0].seed: also a grid key"),
    ("name: x\n", "grid: missing (a sweep needs grid, points or samples)"),
])
def test_sweep_file_problems_name_key_and_value(tmp_path, body, expected):
    with pytest.raises(ScenarioError) as exc:
        load_sweep_file(write_sweep(tmp_path, body))
    assert any(expected in p for p in exc.value.problems), exc.value.problems


def test_a_sweep_base_names_a_shipped_scenario_as_extends_does(tmp_path):
    p = tmp_path / "s.yaml"
    p.write_text("base: headwind5\ngrid: {wind.headwind_mps: [1, 2]}\n")
    assert load_sweep_file(p)["base"] == (ROOT / "scenarios" / "headwind5.yaml").resolve()
    p.write_text("base: headwind5.yaml\ngrid: {wind.headwind_mps: [1, 2]}\n")   # a file name: beside the sweep
    with pytest.raises(ScenarioError, match="base: file not found: 'headwind5.yaml'"):
        load_sweep_file(p)


def test_sweep_file_base_must_exist(tmp_path):
    p = tmp_path / "s.yaml"
    p.write_text("base: ../nowhere.yaml\ngrid: {seed: [1]}\n")
    with pytest.raises(ScenarioError, match=r"base: file not found: '../nowhere.yaml' \(from s.yaml; shipped "
                                            r"scenarios: base, calm, crosswind, headwind5"):
        load_sweep_file(p)
    p.write_text("grid: {seed: [1]}\n")
    with pytest.raises(ScenarioError, match="base: missing"):
        load_sweep_file(p)


def test_bad_points_are_reported_by_id_before_anything_runs(tmp_path, capsys):
    f = write_sweep(tmp_path, """\
        grid:
          wind.headwind_mps: [0.0, -35.0]
          camera: [{width_px: 320}, {width_px: -1}]
        """)
    out = tmp_path / "out"
    assert main(["sweep", str(f), "--out", str(out), "--quiet"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    plan_ids = [f"p{i:04d}-" for i in range(4)]
    assert len(err) == 4, err  # one line per problem: -35 m/s in two points, -1 px in two
    assert all(line.startswith("error: p000") for line in err)
    assert any(line.startswith(f"error: {plan_ids[1]}") and "camera.width_px: -1 is outside [2, 10000]" in line
               for line in err)
    assert any(line.startswith(f"error: {plan_ids[2]}") and "wind.headwind_mps: -35.0 is outside [-30, 30]" in line
               for line in err)
    assert "(wind.headwind_mps=-35.0, camera.width_px=320)" in "\n".join(err)
    assert not out.exists()


def test_clash_between_grid_section_and_point_is_reported(tmp_path):
    f = write_sweep(tmp_path, """\
        grid:
          camera: [{width_px: 320, height_px: 240}]
        points: [{camera.width_px: 640}]
        """)
    with pytest.raises(ScenarioError, match=r"camera.width_px: set twice"):
        sw.plan_sweep(f)


# ---------------------------------------------------------------- running them


@pytest.mark.timeout(120)
def test_failures_are_recorded_and_the_sweep_goes_on(tmp_path):
    f = write_sweep(tmp_path, """\
        grid:
          wind.headwind_mps: [0.0, 1.0, 3.0, 5.0]
        """)
    out = tmp_path / "out"
    res = sw.sweep(f, out, workers=2, run_fn=sweep_fakes.misbehaving_run, progress=False)
    rows = read_rows(out / "summary.csv")
    by_wind = {float(r["wind.headwind_mps"]): r for r in rows}
    assert [r["status"] for r in rows] == ["ok", "failed", "failed", "ok"]
    assert res.n_ok == 2 and res.n_failed == 2
    assert by_wind[1.0]["error"] == "RuntimeError: plant diverged at t = 3.2 s"
    assert by_wind[3.0]["error"].startswith("worker died (exit code 3) without a result")
    assert "segfault imitation" in by_wind[3.0]["error"]
    assert by_wind[0.0]["outcome"] == "landed" and by_wind[1.0]["outcome"] == ""
    # the traceback is in the run's log; completed runs are normal run folders
    log = (out / "logs" / f"{by_wind[1.0]['run_id']}.log").read_text()
    assert "Traceback" in log and "plant diverged" in log
    assert (out / "runs" / by_wind[0.0]["run_id"] / "summary.json").exists()
    assert not (out / "runs" / by_wind[1.0]["run_id"] / "summary.json").exists()
    # figures and report still come out; failed runs count as not landed
    assert (out / "heatmap_success_rate.png").stat().st_size > 1000
    assert (out / "heatmap_gs_error_rms_deg.png").stat().st_size > 1000
    report = (out / "report.md").read_text()
    assert "| 640 | 1 | 1 | 1 | 0 | 0.00 | [0.00, 0.79] | n/a |" in report
    assert "worker died (exit code 3)" in report


@pytest.mark.timeout(120)
def test_a_hung_run_is_killed_at_the_timeout(tmp_path):
    """The run sleeps 120 s, so the 2-s timeout fires however slow the machine
    (the run's process start counts against it, which is why the runs that must
    finish are in the test above, without a timeout)."""
    f = write_sweep(tmp_path, "grid:\n  wind.headwind_mps: [2.0]\n")
    out = tmp_path / "out"
    res = sw.sweep(f, out, workers=1, timeout_s=2.0, run_fn=sweep_fakes.misbehaving_run, progress=False)
    (row,) = read_rows(out / "summary.csv")
    assert res.n_failed == 1 and row["status"] == "failed"
    assert row["error"] == "timeout: no result after 2 s (worker killed)"
    assert float(row["wall_s"]) >= 2.0
    assert "timeout: no result after 2 s" in (out / "report.md").read_text()


def test_summary_csv_columns(tmp_path):
    out = tmp_path / "out"
    sw.sweep(write_sweep(tmp_path, GRID6), out, workers=2, run_fn=sweep_fakes.fake_run, progress=False)
    rows = read_rows(out / "summary.csv")
    cols = list(rows[0])
    assert cols[:5] == ["run_id", "wind.headwind_mps", "estimator.kind", "seed", "outcome"]
    assert cols[-3:] == ["wall_s", "status", "error"]
    assert {"gs_error_rms_deg", "mean_interval_width.y1", "mean_interval_width.z", "stage_ms.render.p50",
            "frame_ms_p50"} <= set(cols)
    assert "warnings" not in cols  # lists are not scalar metrics
    assert [r["run_id"] for r in rows] == [p.run_id for p in sw.plan_sweep(write_sweep(tmp_path, GRID6)).points]
    assert {r["outcome"] for r in rows} == {"landed", "crash"}
    assert all(r["status"] == "ok" and r["error"] == "" for r in rows)


def test_results_do_not_depend_on_the_number_of_workers(tmp_path):
    f = write_sweep(tmp_path, GRID6)
    one, two = tmp_path / "w1", tmp_path / "w2"
    sw.sweep(f, one, workers=1, run_fn=sweep_fakes.fake_run, progress=False)
    sw.sweep(f, two, workers=2, run_fn=sweep_fakes.fake_run, progress=False)
    r1, r2 = read_rows(one / "summary.csv"), read_rows(two / "summary.csv")
    assert list(r1[0]) == list(r2[0])
    assert without_timing(r1) == without_timing(r2)
    assert r1[0]["stage_ms.render.p50"] != r2[0]["stage_ms.render.p50"]  # timing does differ


def test_resume_skips_completed_runs_and_redoes_the_rest(tmp_path):
    f = write_sweep(tmp_path, """\
        grid:
          wind.headwind_mps: [0.0, 1.0, 5.0, 10.0]
        """)
    out = tmp_path / "out"
    res = sw.sweep(f, out, workers=2, run_fn=sweep_fakes.misbehaving_run, progress=False)
    assert res.n_failed == 1
    plan = sw.plan_sweep(f)
    ids = [p.run_id for p in plan.points]
    assert (out / "runs" / ids[1] / "timeseries.csv").exists()  # the failed run's half-written folder
    # a run interrupted before its summary.json, and one whose summary.json is torn
    (out / "runs" / ids[2] / "summary.json").unlink()
    (out / "runs" / ids[3] / "summary.json").write_text('{"outcome": "touch')
    first = read_rows(out / "summary.csv")
    # without --resume a non-empty folder is refused
    with pytest.raises(FileExistsError, match="--resume"):
        sw.sweep(f, out, run_fn=sweep_fakes.fake_run, progress=False)
    (out / "calls.txt").unlink()
    res = sw.sweep(f, out, workers=2, resume=True, run_fn=sweep_fakes.fake_run, progress=False)
    assert sorted(calls(out)) == sorted(ids[1:])
    assert res.n_resumed == 1 and res.n_ok == 4 and res.n_failed == 0
    rows = read_rows(out / "summary.csv")
    assert [r["status"] for r in rows] == ["ok"] * 4
    assert rows[0] == first[0]  # the kept run's row is read back unchanged
    assert (out / "runs" / ids[1] / "summary.json").exists()
    # resuming a finished sweep runs nothing
    (out / "calls.txt").unlink()
    assert sw.sweep(f, out, resume=True, run_fn=sweep_fakes.fake_run, progress=False).n_resumed == 4
    assert calls(out) == []


@pytest.mark.timeout(300)
def test_ctrl_c_then_resume_finishes_the_sweep(tmp_path):
    """Ctrl-C in a known state: the runs below 3 m/s have finished and the two at
    3 and 4 m/s block (sweep_fakes.gated_run) until the interrupt kills them, so
    nothing depends on how fast the machine is."""
    f = write_sweep(tmp_path, """\
        grid:
          wind.headwind_mps: [0.0, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0]
        """)
    out = tmp_path / "out"
    driver = (f"import sys; sys.path.insert(0, {str(TESTS)!r}); import sweep_fakes; "
              "from harness.sweep.execute import sweep; "
              f"sweep({str(f)!r}, {str(out)!r}, workers=2, run_fn=sweep_fakes.gated_run, progress=False)")
    proc = subprocess.Popen([sys.executable, "-c", driver], stderr=subprocess.PIPE, start_new_session=True)

    def finished_rows():
        try:
            return read_rows(out / "summary.csv")
        except (OSError, csv.Error):
            return []

    try:
        while not (len(finished_rows()) == 3 and len(calls(out)) == 5):
            assert proc.poll() is None, proc.stderr.read().decode()
            time.sleep(0.05)
        os.killpg(proc.pid, signal.SIGINT)  # what the terminal's Ctrl-C does
        _, err = proc.communicate(timeout=120)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
    assert proc.returncode != 0 and b"KeyboardInterrupt" in err
    done = read_rows(out / "summary.csv")
    assert [float(r["wind.headwind_mps"]) for r in done] == [0.0, 1.0, 2.0]
    assert all(r["status"] == "ok" for r in done)
    assert sorted(calls(out)) == sorted(p.run_id for p in sw.plan_sweep(f).points[:5])
    res = sw.sweep(f, out, workers=2, resume=True, run_fn=sweep_fakes.fake_run, progress=False)
    assert res.n_resumed == 3 and res.n_ok == 8 and res.n_failed == 0
    rows = read_rows(out / "summary.csv")
    assert [r["status"] for r in rows] == ["ok"] * 8
    assert {r["run_id"]: r for r in rows if r["run_id"] in {d["run_id"] for d in done}} == {
        d["run_id"]: d for d in done}


def test_a_run_function_that_writes_no_summary_fails_its_run(tmp_path):
    out = tmp_path / "out"
    res = sw.sweep(write_sweep(tmp_path, "grid: {seed: [1]}\n"), out, run_fn=sweep_fakes.no_summary_run,
                   progress=False)
    assert res.n_failed == 1
    assert read_rows(out / "summary.csv")[0]["error"] == "run finished without writing a readable summary.json"


def test_run_function_must_be_importable(tmp_path):
    def local(task):
        pass

    with pytest.raises(Exception, match="top-level function"):
        sw.sweep(write_sweep(tmp_path, "grid: {seed: [1]}\n"), tmp_path / "o", run_fn=local, progress=False)


def test_runs_are_pinned_to_one_blas_thread(tmp_path, monkeypatch):
    monkeypatch.setenv("OMP_NUM_THREADS", "8")
    out = tmp_path / "out"
    sw.sweep(write_sweep(tmp_path, "grid: {seed: [1]}\n"), out, run_fn=sweep_fakes.env_run, progress=False)
    row = read_rows(out / "summary.csv")[0]
    assert row["status"] == "ok", row["error"]
    # set in the process's environment at start, so before numpy could load
    assert (row["env.OPENBLAS_NUM_THREADS"], row["env.OMP_NUM_THREADS"], row["env.MKL_NUM_THREADS"]) == ("1",) * 3
    assert row["numpy_loaded_at_start"] == "0"


# ---------------------------------------------------------------------- dask


def test_dask_gives_the_same_rows_as_the_local_pool(tmp_path):
    from distributed import LocalCluster  # in the test extra: a missing install fails here

    f = write_sweep(tmp_path, GRID6)
    local, remote = tmp_path / "local", tmp_path / "dask"
    sw.sweep(f, local, workers=2, run_fn=sweep_fakes.fake_run, progress=False)
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        res = sw.sweep(f, remote, dask_address=cluster.scheduler_address, run_fn=sweep_fakes.fake_run,
                       progress=False)
    assert res.n_ok == 6
    assert without_timing(read_rows(local / "summary.csv")) == without_timing(read_rows(remote / "summary.csv"))


def test_dask_missing_gives_a_clear_error(tmp_path, monkeypatch):
    monkeypatch.setitem(sys.modules, "distributed", None)  # makes the import fail
    with pytest.raises(Exception, match=r"--dask needs the optional cluster extra"):
        sw.sweep(write_sweep(tmp_path, "grid: {seed: [1]}\n"), tmp_path / "o", dask_address="tcp://127.0.0.1:1",
                 run_fn=sweep_fakes.fake_run, progress=False)


# ------------------------------------------------------------ the real runner

def test_a_real_sweep_end_to_end_on_two_workers(tmp_path, capsys):
    """The shipped smoke sweep's grid (2 headwinds x 2 estimators), each run cut at 3.4 s
    (through the estimator's start and 20 MPC frames), on the real runner: one worker and two
    give the same rows and the same bytes of every run's timeseries."""
    base = tmp_path / "short.yaml"
    base.write_text(f"extends: {ROOT / 'scenarios' / 'smoke-paper-mpc.yaml'}\nname: short\n"
                    "stop:\n  max_time_s: 3.4\n")
    grid = (ROOT / "scenarios" / "sweeps" / "smoke.yaml").read_text().replace("base: ../smoke-paper-mpc.yaml",
                                                                             f"base: {base}")
    assert f"base: {base}" in grid
    (tmp_path / "sweep.yaml").write_text(grid)
    out = tmp_path / "smoke"
    code = main(["sweep", str(tmp_path / "sweep.yaml"), "--workers", "2",
                 "--out", str(out), "--timeout", "300", "--quiet"])
    rows = read_rows(out / "summary.csv")
    assert code == 0, [r["error"] for r in rows]
    assert len(rows) == 4 and all(r["status"] == "ok" for r in rows)
    for r in rows:
        run = out / "runs" / r["run_id"]
        assert {"scenario.yaml", "timeseries.csv", "timing.csv", "summary.json"} <= {p.name for p in run.iterdir()}
        # each row is its run's summary.json
        summary = json.loads((run / "summary.json").read_text())
        assert r["outcome"] == summary["outcome"] != ""
        assert float(r["frames"]) == summary["frames"] and float(r["seed"]) == summary["seed"]
    assert (out / "heatmap_success_rate.png").exists() and (out / "report.md").exists()
    assert "runs/min" in capsys.readouterr().out
    # the real loop is as reproducible as the fakes: one worker gives the same rows and bytes
    one = tmp_path / "smoke1"
    assert main(["sweep", str(tmp_path / "sweep.yaml"), "--workers", "1",
                 "--out", str(one), "--timeout", "300", "--quiet"]) == 0
    assert without_timing(read_rows(one / "summary.csv")) == without_timing(rows)
    for r in rows:
        a, b = (d / "runs" / r["run_id"] / "timeseries.csv" for d in (out, one))
        assert a.read_bytes() == b.read_bytes(), r["run_id"]


@pytest.mark.parametrize("path", sorted((ROOT / "scenarios" / "sweeps").glob("*.yaml")), ids=lambda p: p.name)
def test_every_shipped_sweep_plans(path):
    """Every point of every shipped sweep file is a valid scenario (plan_sweep validates all)."""
    plan = sw.plan_sweep(path)
    assert plan.points and len({p.run_id for p in plan.points}) == len(plan.points)


def test_ctrl_c_during_runs_is_noted_by_a_handler_and_raised_by_the_loop():
    """While runs are in flight SIGINT only sets a flag (a KeyboardInterrupt raised inside
    concurrent.futures.wait can leave a future's lock held and hang the shutdown); the old
    handler is back afterwards."""
    before = signal.getsignal(signal.SIGINT)
    with sw._Interrupt() as interrupt:
        assert not interrupt.hit
        os.kill(os.getpid(), signal.SIGINT)
        time.sleep(0.05)                       # the handler runs at the next bytecode
        assert interrupt.hit
    assert signal.getsignal(signal.SIGINT) is before
