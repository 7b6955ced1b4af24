"""The command line's exit codes (README, "Command line") and its --seed and
compare, through ``harness.cli.main``: 0 when the command completed, whatever
a run's outcome; 1 on an internal error (a bug: traceback, then one line
saying so); 2 on bad input; and ``harness sweep`` 1 when a run failed."""

from __future__ import annotations

import json
import textwrap

import pytest

from harness.cli import main
from harness.sweep import execute as sw
from harness.runfolder.storage import read_csv

from testpaths import ROOT
SMOKE = str(ROOT / "scenarios" / "smoke-paper-mpc.yaml")
QUICK = ["--no-figures", "--quiet"]


def _run(out, *extra):
    return main(["run", SMOKE, "--out", str(out), *QUICK, *extra])


# --------------------------------------------------------------- internal errors


@pytest.mark.parametrize("exc", [RuntimeError("synthetic bug"), ValueError("synthetic bug"),
                                 ZeroDivisionError("synthetic bug")])
def test_an_exception_inside_a_run_exits_1(tmp_path, monkeypatch, capsys, exc):
    """Not 2: a ValueError from inside the loop is the harness's bug, not bad input."""
    from harness.vision.detector import Detector

    calls = []

    def broken(self, image):
        calls.append(1)
        if len(calls) > 5:
            raise exc
        return real(self, image)

    real = Detector.detect
    monkeypatch.setattr(Detector, "detect", broken)
    code = _run(tmp_path / "r", "--set", "stop.max_time_s=1.0")
    err = capsys.readouterr().err
    assert code == 1, err
    assert "Traceback" in err and "synthetic bug" in err
    assert err.strip().splitlines()[-1] == ("internal error (the traceback above is a bug in the harness) "
                                            "(run folder marked failed; a rerun into it replaces it)")
    assert not (tmp_path / "r" / "summary.json").exists()      # a failed run never looks complete
    assert (tmp_path / "r" / ".failed").is_file()


def test_bad_input_still_exits_2(tmp_path, capsys):
    assert _run(tmp_path / "r", "--set", "stop.max_time_s=-1") == 2
    err = capsys.readouterr().err
    assert "Traceback" not in err and err.startswith("error: stop.max_time_s")


# ----------------------------------------------------- completed runs exit 0


@pytest.fixture(scope="module")
def two_runs(tmp_path_factory):
    """Two completed runs with different outcomes: a 0.5-s time limit, and a
    start 40 m out that meets the ground within 2 s."""
    base = tmp_path_factory.mktemp("runs")
    a, b = base / "timeout", base / "ground"
    codes = (_run(a, "--set", "stop.max_time_s=0.5", "--seed", "3"),
             _run(b, "--set", "start.distance_m=40", "--set", "stop.max_time_s=4"))
    return codes, a, b


def test_completed_runs_exit_0_whatever_the_outcome(two_runs):
    codes, a, b = two_runs
    assert codes == (0, 0)
    sa = json.loads((a / "summary.json").read_text())
    sb = json.loads((b / "summary.json").read_text())
    assert sa["outcome"] != sb["outcome"], (sa["outcome"], sb["outcome"])
    assert sa["outcome_reason"] == "max_time_s reached"
    assert sb["touchdown_x_m"] is not None                      # it did meet the ground


# ------------------------------------------------------------------- --seed


def test_seed_reaches_the_run(two_runs):
    _, a, _ = two_runs
    assert json.loads((a / "summary.json").read_text())["seed"] == 3
    assert "seed: 3" in (a / "scenario.yaml").read_text().splitlines()


def test_seed_changes_the_faults_and_only_the_seed(tmp_path):
    """Dropouts drawn from --seed: two seeds give two patterns, a seed given twice the same."""
    args = ["--set", "stop.max_time_s=0.6", "--set", "faults.dropout_prob=0.3"]
    for name, seed in (("s1", "1"), ("s2", "2"), ("s1b", "1")):
        assert _run(tmp_path / name, *args, "--seed", seed) == 0
    det = {n: read_csv(tmp_path / n / "timeseries.csv")["detected"] for n in ("s1", "s2", "s1b")}
    assert 0 < sum(det["s1"]) < len(det["s1"])
    assert det["s1"] != det["s2"]
    assert (tmp_path / "s1" / "timeseries.csv").read_bytes() == (tmp_path / "s1b" / "timeseries.csv").read_bytes()


# ------------------------------------------------------------------ compare


def test_compare_through_the_cli(two_runs, tmp_path, capsys):
    _, a, b = two_runs
    out = tmp_path / "cmp"
    assert main(["compare", str(a), str(b), "--out", str(out)]) == 0
    assert f"comparison figures: {out}" in capsys.readouterr().out
    for name in ("estimates.png", "trajectory.png", "compare.json"):
        assert (out / name).stat().st_size > 0, name
    meta = json.loads((out / "compare.json").read_text())
    assert [r["outcome"] for r in meta["runs"]] == [
        json.loads((p / "summary.json").read_text())["outcome"] for p in (a, b)]


def test_compare_of_a_missing_run_is_bad_input(two_runs, tmp_path, capsys):
    _, a, _ = two_runs
    code = main(["compare", str(a), str(tmp_path / "nowhere"), "--out", str(tmp_path / "cmp")])
    err = capsys.readouterr().err
    assert code == 2 and "Traceback" not in err and "nowhere" in err


# -------------------------------------------------------------------- sweeps


def _sweep_file(tmp_path, winds):
    p = tmp_path / "sweep.yaml"
    p.write_text(f"base: {SMOKE}\nname: exits\n" + textwrap.dedent(f"""\
        grid:
          wind.headwind_mps: {winds}
        """))
    return p


@pytest.mark.timeout(120)
@pytest.mark.parametrize("winds, code", [([0.0, 1.0], 1), ([0.0, 5.0], 0)])
def test_sweep_exits_1_when_a_run_failed(tmp_path, monkeypatch, capsys, winds, code):
    """A run that raises (sweep_fakes.misbehaving_run at 1 m/s) is recorded and
    the sweep goes on, but the command reports it: exit 1. All runs fine: 0."""
    monkeypatch.setattr(sw, "function_ref", lambda fn: "sweep_fakes:misbehaving_run")
    out = tmp_path / "out"
    got = main(["sweep", str(_sweep_file(tmp_path, winds)), "--out", str(out), "--quiet", "--workers", "2"])
    err = capsys.readouterr().err
    assert got == code, err
    rows = read_csv(out / "summary.csv")
    assert rows["status"] == (["ok", "failed"] if code else ["ok", "ok"])
    if code:
        assert "error: 1 run(s) failed" in err
