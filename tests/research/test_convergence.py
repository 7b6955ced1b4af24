"""The convergence replay (scripts/convergence.py): it reproduces the closed loop's estimates
exactly, and its stationarity residuals fall as the final batch is run to convergence."""

from __future__ import annotations

import math

import pytest

import harness
from harness.config import ModelParams
from research import convergence as cv


@pytest.fixture(scope="module")
def recorded():
    s = harness.load_scenario("linear-headwind5", overrides={"stop.max_time_s": 3.4})
    inputs, summary = cv.fly_and_record(s)
    return s, inputs, summary


def _replay(recorded, kind, n, to_convergence=0):
    s, inputs, summary = recorded
    settings = {k: v for k, v in vars(s.estimator.settings).items() if k != "iterations"}
    return cv.replay(inputs, kind, n, s.frame_period_s, s.estimator.start_s, settings,
                     ModelParams(**summary["true_params"]), to_convergence)


def test_replay_with_the_shipped_iterations_is_the_closed_loops_estimate(recorded):
    s, inputs, summary = recorded
    r = _replay(recorded, "quantized", s.estimator.settings.iterations)
    assert r.final["params"].as_dict() == summary["final_params"]           # bit for bit
    assert r.final["f"] == pytest.approx(summary["final_cost"], rel=1e-12)
    assert [row["k"] for row in r.rows] == list(range(100, 171))           # every frame from start_s


def test_running_the_final_batch_to_convergence_lowers_f_and_the_residuals(recorded):
    r = _replay(recorded, "quantized", 2, to_convergence=300)
    c = r.converged
    assert c["f"] <= r.final["f"]
    # each Y-step ends at the QP's optimum for its a (eq. 7 holds to the interior-point
    # tolerance every frame); what two alternations leave is eq. (6)'s residual
    assert max(c["pgrad_y"], r.final["pgrad_y"]) < 1e-6
    assert c["grad_a"] < 0.1 * r.final["grad_a"]
    assert 1 <= c["alternations"] <= 300


def test_basic_has_no_output_residual(recorded):
    r = _replay(recorded, "basic", 1)
    assert math.isnan(r.final["pgrad_y"]) and math.isfinite(r.final["grad_a"]) and not r.converged


def test_csv_and_figure_are_written(recorded, tmp_path):
    r = _replay(recorded, "quantized", 1)
    cv.write_csv(tmp_path / "c.csv", [r])
    cv.write_figure(tmp_path / "c.png", [r], recorded[0].frame_period_s)
    lines = (tmp_path / "c.csv").read_text().splitlines()
    assert lines[0] == "estimator,iterations,k,f,grad_a,pgrad_y" and len(lines) == 1 + len(r.rows)
    assert (tmp_path / "c.png").stat().st_size > 10_000
