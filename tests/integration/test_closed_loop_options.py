"""Scenario options in the closed loop, each in a short JSBSim run through the
CLI that reaches the MPC (smoke geometry, 200 m; the MPC engages at 3 s and these
runs stop at 3.5 s, about 25 MPC frames): ``controller.state_lag_frames``,
``estimator.weighting: none``, ``estimator.initial``, dropouts and an occluder.

Assertions are on the run folder (timeseries.csv columns and summary.json keys
of the README), not on the loop's internals."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
import yaml

from harness.cli import main
from harness.config import PARAM_KEYS
from harness.runfolder.storage import read_csv

from testpaths import ROOT
SMOKE = ROOT / "scenarios" / "smoke-paper-mpc.yaml"
T_STOP = 3.5
ENGAGE_S, START_S = 3.0, 2.0


class Run:
    def __init__(self, out: Path):
        self.out = out
        self.cols = read_csv(out / "timeseries.csv")
        self.summary = json.loads((out / "summary.json").read_text())
        self.t = np.array(self.cols["t"], dtype=float)

    def col(self, name):
        return np.array(self.cols[name], dtype=float)

    def params(self):
        return np.column_stack([self.col(f"est_{k}") for k in PARAM_KEYS])

    @property
    def mpc(self):
        """Frames the MPC flew with a usable solve."""
        return np.array([v == 1.0 for v in self.cols["mpc_ok"]])


def fly(out: Path, *sets, scenario: Path = SMOKE) -> Run:
    args = ["run", str(scenario), "--out", str(out), "--no-figures", "--quiet",
            "--set", f"stop.max_time_s={T_STOP}"]
    for s in sets:
        args += ["--set", s]
    assert main(args) == 0
    return Run(out)


@pytest.fixture(scope="module")
def base(tmp_path_factory):
    return fly(tmp_path_factory.mktemp("base") / "run")


def _sound(run: Run):
    assert run.summary["interval_violations"] == 0
    for q in ("y1cg", "zcg", "theta", "z", "y1"):
        lo, hi, tr = run.col(f"{q}_lo"), run.col(f"{q}_hi"), run.col(f"{q}_true")
        ok = np.isfinite(lo)
        assert np.all((lo[ok] <= tr[ok]) & (tr[ok] <= hi[ok])), q


def test_base_run_reaches_the_mpc(base):
    assert base.mpc.sum() >= 20 and np.all(base.t[base.mpc] >= ENGAGE_S - 1e-9)
    assert not base.summary["fallbacks"]
    _sound(base)


def test_state_lag_changes_the_commands_after_engagement_only(base, tmp_path):
    lag = fly(tmp_path / "lag", "controller.state_lag_frames=3")
    before = lag.t < ENGAGE_S - 1e-9
    u0, u1 = base.col("elevator_deg"), lag.col("elevator_deg")
    np.testing.assert_array_equal(u0[before], u1[before])
    assert lag.mpc.sum() >= 20
    assert np.max(np.abs(u0[~before] - u1[~before])) > 1e-6       # the lagged state was used
    # recovered from the outputs 3 frames back every time, never the paper's fallback
    assert "mpc_state_from_latest_outputs" not in lag.summary["fallbacks"]
    assert not lag.summary["fallbacks"]


def test_unweighted_estimator_flies_a_different_fit(base, tmp_path):
    run = fly(tmp_path / "none", "estimator.weighting=none")
    est = run.t >= START_S - 1e-9
    p0, p1 = base.params(), run.params()
    assert np.all(np.isfinite(p1[est]))
    np.testing.assert_array_equal(np.isnan(p0), np.isnan(p1))
    # different from the first estimate on (the weights change the cost, so the fit)
    first = np.flatnonzero(est)[0]
    assert np.max(np.abs(p1[first] / p0[first] - 1)) > 1e-6
    # f is the paper's unweighted sum: the radian residuals are not divided by the
    # ~1e-3-rad interval widths (and z fits inside its interval), so f is ~1e-6 of
    # the weighted one (measured 1.6e-6)
    assert run.summary["final_cost"] < 1e-3 * base.summary["final_cost"]
    assert run.mpc.sum() >= 20
    _sound(run)


def test_initial_guess_seeds_the_estimator(base, tmp_path):
    guess = dict(base.summary["final_params"])
    guess["t_f"] = guess["t_f"] + 0.5
    path = tmp_path / "initial.yaml"
    path.write_text(yaml.safe_dump({"extends": str(SMOKE), "estimator": {"initial": guess}}))
    run = fly(tmp_path / "init", scenario=path)
    assert yaml.safe_load((run.out / "scenario.yaml").read_text())["estimator"]["initial"] == pytest.approx(guess)
    est = run.t >= START_S - 1e-9
    first = np.flatnonzero(est)[0]
    p0, p1 = base.params()[first], run.params()[first]
    # the first a-step started from the guess, not from the data-driven one: not the
    # same bits; and it converged to the same fit (within 1e-4; measured 2e-7)
    assert np.any(p1 != p0)
    assert np.max(np.abs(p1 / p0 - 1)) < 1e-4
    assert np.all(np.isfinite(run.params()[est])) and run.mpc.sum() >= 20


def test_dropouts_skip_frames_and_the_loop_flies_on(tmp_path):
    run = fly(tmp_path / "drop", "faults.dropout_prob=0.08", "faults.dropout_burst_frames=2")
    reasons = run.cols["detect_reason"]
    dropped = np.array([r == "runway out of view" for r in reasons])
    assert run.summary["faults"]["dropout"] == int(dropped.sum()) > 5
    assert np.all(run.col("detected")[dropped] == 0)
    # the estimate stands over a dropout while estimating; the MPC flies on through them
    p = run.params()
    k = np.flatnonzero(dropped & (run.t > START_S + 0.1))
    assert k.size
    np.testing.assert_array_equal(p[k], p[k - 1])
    assert np.all(run.mpc[dropped & (run.t >= ENGAGE_S)])
    assert run.mpc.sum() >= 20
    _sound(run)


def test_occluder_is_contained(tmp_path):
    run = fly(tmp_path / "occ", "faults.occlusion_fraction=0.2")
    det = run.col("detected")
    assert run.summary["faults"]["occlusion"] == len(det)
    assert det.mean() > 0.5
    _sound(run)
    est = run.t >= START_S
    assert np.all(np.isfinite(run.params()[est]))
