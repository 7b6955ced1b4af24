"""Golden runs held by value: a forced replay of each agrees with its committed run on
any processor, and a one-line change of results fails it (``golden_runs.py``)."""

from __future__ import annotations

import json
import math

import pytest

import golden_runs as g
from harness.vision import detector

#: a real change must move its column by at least this many times its tolerance
MARGIN = 50.0


def _replay(golden: g.Golden, overrides=()):
    rows = g.read_rows(g.golden_path(golden.name))
    new, summary = g.fly_forced(golden.flown, g.commands_of(rows), tuple(golden.overrides) + tuple(overrides))
    return rows, new, summary


@pytest.mark.parametrize("name", list(g.GOLDEN))
def test_forced_replay_agrees_with_the_golden_run(name):
    golden = g.GOLDEN[name]
    rows, new, summary = _replay(golden)
    problems = g.compare_rows(rows, new, golden)
    assert not problems, "\n".join(map(str, problems))
    expected = json.loads(g.outcome_path(name).read_text())
    assert {k: summary.get(k) for k in expected} == expected


def test_a_one_percent_change_of_a_landing_mpc_weight_fails_the_golden_run():
    golden = g.GOLDEN["smoke-basic"]
    rows, new, _ = _replay(golden, overrides=("controller.q_p=32.32",))   # the default is 32.0
    columns = {d.column for d in g.compare_rows(rows, new, golden) if isinstance(d, g.Difference)}
    assert "elevator_deg" in columns
    used = g.tolerance_used(rows, new, golden)
    assert used["elevator_deg"] >= MARGIN, used["elevator_deg"]


def test_a_hundredth_of_a_pixel_more_interval_margin_fails_the_golden_run(monkeypatch):
    golden = g.GOLDEN["smoke"]
    monkeypatch.setattr(detector, "_E", detector._E + 0.01)
    rows, new, _ = _replay(golden)
    columns = {d.column for d in g.compare_rows(rows, new, golden) if isinstance(d, g.Difference)}
    assert {"wb_lo", "wb_hi"} <= columns
    used = g.tolerance_used(rows, new, golden)
    assert min(used["wb_lo"], used["wb_hi"]) >= MARGIN


def _rows(**columns):
    n = len(next(iter(columns.values())))
    return [{c: v[i] for c, v in columns.items()} for i in range(n)]


def test_compare_rows_holds_numbers_to_their_tolerance_and_text_exactly():
    base = _rows(phase=["estimating", "mpc"], px_m=["1.0", "2.0"], est_theta_0=["0.1", ""])
    assert g.compare_rows(base, base) == []
    within = _rows(phase=["estimating", "mpc"], px_m=["1.0", repr(2.0 + 1e-12)], est_theta_0=["0.1", ""])
    assert g.compare_rows(base, within) == []
    beyond = _rows(phase=["estimating", "mpc"], px_m=["1.0", repr(2.0 + 1e-6)], est_theta_0=["0.1", ""])
    assert [d.column for d in g.compare_rows(base, beyond)] == ["px_m"]
    phase = _rows(phase=["estimating", "flare"], px_m=["1.0", "2.0"], est_theta_0=["0.1", ""])
    assert [d.column for d in g.compare_rows(base, phase)] == ["phase"]
    nan = _rows(phase=["estimating", "mpc"], px_m=["1.0", "2.0"], est_theta_0=["0.1", "0.1"])
    assert [d.column for d in g.compare_rows(base, nan)] == ["est_theta_0"]
    assert any(isinstance(p, str) for p in g.compare_rows(base, base[:1]))


def test_fits_limit_only_the_columns_the_estimator_drives():
    base = _rows(phase=["open_loop", "estimating", "estimating", "mpc"], px_m=["0", "0", "0", "0"],
                 est_theta_0=["", "0.1", "0.1", "0.1"])
    late = _rows(phase=["open_loop", "estimating", "estimating", "mpc"], px_m=["0", "0", "0", "0"],
                 est_theta_0=["", "0.1", "0.1", "0.5"])
    assert g.compare_rows(base, late, g.Golden("t", fits=2)) == []
    assert [d.column for d in g.compare_rows(base, late, g.Golden("t", fits=3))] == ["est_theta_0"]
    plant = _rows(phase=["open_loop", "estimating", "estimating", "mpc"], px_m=["0", "0", "0", "1"],
                  est_theta_0=["", "0.1", "0.1", "0.1"])
    assert [d.column for d in g.compare_rows(base, plant, g.Golden("t", fits=2))] == ["px_m"]


def test_a_golden_runs_own_tolerance_comes_before_the_table():
    own = g.Golden("t", tolerances=(("elevator_deg", g.Tolerance(1.0, 0.0)),))
    assert g.tolerance_of("elevator_deg", own) == g.Tolerance(1.0, 0.0)
    assert g.tolerance_of("elevator_deg") == g.TOLERANCES["elevator_deg"]


def test_tolerance_admits_within_abs_plus_rel_and_nan_only_with_nan():
    tol = g.Tolerance(1e-9, 1e-6)
    assert tol.admits(1.0, 1.0 + 0.9e-6)
    assert not tol.admits(1.0, 1.0 + 2e-6)
    assert tol.admits(0.0, 0.9e-9)
    assert tol.admits(math.nan, math.nan) and not tol.admits(math.nan, 0.0)
    assert not tol.admits(math.inf, 1e308) and tol.admits(math.inf, math.inf)
