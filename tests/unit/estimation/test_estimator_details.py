"""Estimator details mutation testing found untested: the data-driven initial
guess (the documented prior), degenerate interval widths, non-finite a-step
results, the weighted Y-step on signals of unequal widths, long runs that
outgrow the first storage, and the error messages."""

from __future__ import annotations

import math

import numpy as np
import pytest

from harness.errors import SettingsError
from scipy.optimize import OptimizeResult, lsq_linear

from harness.scenario.sections import Scenario
from harness.config import StartConfig, WindConfig
from harness.estimation import estimator as E
from harness.estimation import model as M
from harness.vision.measurement import OutputTruth
from harness.vision.measurement import OutputIntervals

from estimator_data import make_data, run
from estimator_data import _iv, _u


def _intervals(lo, hi):
    return OutputIntervals(lo[0], hi[0], lo[1], hi[1], lo[2], hi[2])


def _first_start(monkeypatch, feed):
    """x0 of the first full-batch a-step (offset form) after ``feed(est)``."""
    starts = []
    real = E.least_squares

    def spy(fun, x0, **kw):
        starts.append(np.array(x0, dtype=float))
        return real(fun, x0, **kw)

    monkeypatch.setattr(E, "least_squares", spy)
    est = E.standalone("basic", 0.02)
    feed(est)
    return est, starts[0]


def test_data_driven_guess_is_the_documented_prior(monkeypatch):
    """t_f, C_w from the 1/z line, theta_0 the mean y2 centre, delta_0 the mean
    elevator, the rest the generic prior of the module docstring."""
    tau, tf, cw = 0.02, 6.0, 800.0
    rng = np.random.default_rng(2)
    u = rng.uniform(-0.05, 0.05, 101)
    y2 = rng.uniform(-0.02, 0.02, 101)

    def feed(est):
        for k in range(101):
            z = cw / (tf - k * tau)
            est.step(k, _intervals((0.0, y2[k] - 1e-3, z - 0.5), (1e-3, y2[k] + 1e-3, z + 0.5)),
                     u[k - 1] if k else 0.0)

    _, x0 = _first_start(monkeypatch, feed)
    a = M.from_offset_form(x0)
    assert a[M.I_TF] == pytest.approx(tf, rel=1e-3) and a[M.I_CW] == pytest.approx(cw, rel=1e-3)
    np.testing.assert_allclose(a[[M.I_CVV, M.I_CVQ, M.I_CTV, M.I_CTQ, M.I_CQQ, M.I_CDE]],
                               [1.0, 0.0, 1.0, -10.0, -3.0, -10.0])
    assert a[M.I_TH0] == pytest.approx(np.mean(y2), abs=1e-12)
    assert a[M.I_D0] == pytest.approx(np.mean(u[:100]), abs=1e-12)


def test_no_usable_trend_in_z_assumes_five_seconds_to_go(monkeypatch):
    """z shrinking (the runway receding) gives no t_f: 5 s to go at the last width."""
    def feed(est):
        for k in range(101):
            z = 100.0 - 0.1 * k
            est.step(k, _intervals((0.0, 0.0, z - 0.5), (1e-3, 1e-3, z + 0.5)), 0.0)

    _, x0 = _first_start(monkeypatch, feed)
    assert x0[M.I_TF] == pytest.approx(100 * 0.02 + 5.0)
    assert x0[M.I_CW] == pytest.approx(90.0 * 5.0)


def test_exact_data_falls_back_to_unit_weights():
    """Degenerate (zero-width) intervals: a weight of 1, never 0."""
    d = make_data(T_s=2.2)
    est = E.standalone("basic", d["tau"])
    for k in range(105):
        y = d["Y"][k]
        e = est.step(k, _intervals(y, y), d["u"][k - 1] if k else 0.0)
    assert est.weights == (1.0, 1.0, 1.0)
    assert e.ok and not e.fallbacks
    # the windowed Y-step has nothing to move: its blocks say so
    est = E.standalone("quantized", d["tau"], window=40)
    for k in range(105):
        y = d["Y"][k]
        e = est.step(k, _intervals(y, y), d["u"][k - 1] if k else 0.0)
    assert e.ok and e.status[-1] == "y:empty", e.status


@pytest.mark.parametrize("window", [None, 40])
def test_non_finite_a_step_result_is_counted_and_not_used(monkeypatch, window):
    d = make_data(T_s=3.0)
    cfg = dict(kind="basic") if window is None else dict(kind="basic", window=window)
    est, out = run(d, n_frames=120, **cfg)
    if window is None:
        monkeypatch.setattr(E, "least_squares", lambda fun, x0, **kw: OptimizeResult(
            x=np.full(len(x0), np.nan), cost=np.nan, status=1, success=True))
    else:
        monkeypatch.setattr(E, "gauss_newton", lambda S, b0, lb, max_iter=30, rtol=1e-10: (
            np.full(len(b0), np.nan), math.nan, 1))
    e = est.step(120, _iv(d, 120), d["u"][119])
    assert "a:nonfinite" in e.status
    assert e.fallbacks["a_step_nonfinite"] == 1 and e.params == out[-1].params


def test_weighted_y_step_minimizes_the_weighted_cost(monkeypatch):
    """With y1 and y2 intervals of different widths the weights move the Y-step's
    minimizer: its result must be the weighted problem's (dense BVLS reference)."""
    d = make_data(T_s=2.7, seed=4)
    q = d["hi"] - d["lo"]
    d["hi"] = d["hi"] + np.array([6.0, 0.0, 0.0]) * q          # y1 intervals 7x as wide as y2
    est, out = run(d, n_frames=130, kind="quantized", iterations=1)
    assert est.weights[0] > 5 * est.weights[1]
    monkeypatch.setattr(E, "least_squares", lambda fun, x0, **kw: OptimizeResult(
        x=np.asarray(x0, float), cost=0.5 * float(fun(np.asarray(x0, float)) @ fun(np.asarray(x0, float))),
        status=1, success=True))
    e = est.step(130, _iv(d, 130), d["u"][129])
    assert e.status[-1] in ("y:Solved", "y:AlmostSolved"), e.status
    a = e.params.as_array()
    lay = M.build_layout(est.frames)
    Q, r = M.linear_form(a, lay, _u(d, 131), d["tau"], est.weights)
    Qd = Q.toarray()
    ref = lsq_linear(Qd, r, bounds=(d["lo"][:131].ravel(), d["hi"][:131].ravel()), method="bvls", tol=1e-14)
    f_ref = float(np.sum((Qd @ ref.x - r) ** 2))
    f_est = float(np.sum((Qd @ est.Y.ravel() - r) ** 2))
    assert f_est <= f_ref * (1 + 1e-6) + 1e-12


def test_long_runs_outgrow_the_first_storage():
    """More than 512 measured frames (the store's first capacity): a 500-m approach."""
    sc_kw = dict(wind=WindConfig(headwind_mps=5.0), start=StartConfig(distance_m=500.0))
    from harness.flight.runner import context_for
    from harness.plants.linear import LinearPlant
    from estimator_data import DYN

    sc = Scenario(**sc_kw)
    plant = LinearPlant(DYN)
    plant.reset(context_for(sc))
    est = E.standalone("basic", sc.frame_period_s, window=40)
    prev = 0.0
    for k in range(560):
        x = plant.x
        y = np.concatenate([M.outputs(x[None, :])[0], M.width_signal(plant.params, [k * sc.frame_period_s])])
        e = est.step(k, _intervals(y - 1e-4, y + 1e-4), prev)
        de = sc.excitation.elevator_deg_at(k * sc.frame_period_s)
        plant.step(de)
        prev = math.radians(de)
    assert e.ok and e.n_frames == 560 and est.Y.shape == (560, 3) and np.all(np.isfinite(est.Y))
    np.testing.assert_array_equal(est.frames, np.arange(560))


def test_messages_name_the_problems():
    with pytest.raises(SettingsError) as exc:
        E.standalone("quantized", 0.02, iterations=0, weighting="sqrt")
    assert exc.value.problems == ["iterations: 0 is outside [1, 100]",
                                  "weighting: expected one of 'interval', 'none', got 'sqrt'"]
    est = E.standalone("oracle", 0.02)
    with pytest.raises(E.EstimatorInputError, match="^the oracle estimator needs the truth of every measured frame$"):
        est.step(0, OutputIntervals(0, 1e-3, 0, 1e-3, 100, 101), 0.0)


def test_counters_start_at_zero():
    est = E.standalone("quantized", 0.02, window=40)
    assert est.stats == {"qp_setups": 0, "a_iterations": 0, "a_steps": 0, "y_solves": 0, "y_ipm_iterations": 0}


def test_reports_time_every_iteration_and_oracle_does_one(monkeypatch):
    """a_step_ms / y_step_ms sum over the call's iterations (a clock that ticks 1 ms
    per reading); nothing is timed while collecting; oracle and basic do one a-step."""
    import types

    d = make_data(T_s=2.5)
    est, out = run(d, n_frames=110, kind="quantized", iterations=2)
    assert out[50].a_step_ms == 0.0 and out[50].y_step_ms == 0.0 and out[50].iterations == 0
    ticks = iter(range(10**6))
    monkeypatch.setattr(E, "time", types.SimpleNamespace(perf_counter=lambda: next(ticks) * 1e-3))
    e = est.step(110, _iv(d, 110), d["u"][109])
    assert e.iterations == 2 and e.a_step_ms == e.y_step_ms == 2.0
    skip = est.step(111, None, d["u"][110])
    assert skip.a_step_ms == 0.0 and skip.y_step_ms == 0.0 and "no_new_frame" in skip.status
    monkeypatch.undo()
    _, oracle = run(d, n_frames=105, kind="oracle", iterations=3)
    assert oracle[-1].iterations == 1


@pytest.mark.parametrize("window", ["all", 40])
def test_the_time_inside_clarabel_is_the_sum_of_the_calls_y_step_solves(monkeypatch, window):
    """y_qp_ms is the QPs' own solve_time_s summed over the call (every Y-step QP, both
    window modes), 0 on a call without a Y-step, and no more than the Y-step's wall time."""
    from harness.control import qp

    d = make_data(T_s=3.0)
    n = 140
    est, out = run(d, n_frames=n, kind="quantized", iterations=2, window=window)
    assert all(e.y_qp_ms == 0.0 for e in out if e.iterations == 0)
    assert all(0.0 < e.y_qp_ms <= e.y_step_ms for e in out if e.iterations and e.y_step_ms > 0)
    times = []
    solve_qp, reusable_solve = qp.solve_qp, qp.ReusableQP.solve

    def timed(result):
        times.append(result.solve_time_s)
        return result

    # the full batch's QPs go through solve_qp, the window's through ReusableQP.solve
    monkeypatch.setattr(qp, "solve_qp", lambda *a, **k: timed(solve_qp(*a, **k)))
    monkeypatch.setattr(qp.ReusableQP, "solve", lambda self, *a: timed(reusable_solve(self, *a)))
    e = est.step(n, _iv(d, n), d["u"][n - 1])
    assert len(times) >= 2 and e.y_qp_ms == pytest.approx(1e3 * sum(times), rel=1e-12)
    assert est.step(n + 1, None, d["u"][n]).y_qp_ms == 0.0



@pytest.mark.parametrize("kind, settings", [("quantized", {}), ("quantized", {"window": 40, "iterations": 3}),
                                            ("basic", {}), ("oracle", {"window": 40})])
@pytest.mark.parametrize("period", [2, 5])
def test_a_fit_on_the_estimators_clock_is_the_estimate_of_fitting_every_frame(kind, settings, period):
    """A fit after deferred frames replays them in order: its estimate at frame k is, bit for
    bit, the one the estimator fitting every frame gives at k (frames 112 and 113 unmeasured)."""
    d = make_data(T_s=3.0, seed=2)
    d["missing"][[112, 113]] = True

    def fly(p):
        est = E.standalone(kind, d["tau"], **settings)
        out = {}
        for k in range(len(d["Y"])):
            iv = None if d["missing"][k] else _iv(d, k)
            e = est.step(k, iv, d["u"][k - 1] if k else 0.0, OutputTruth(*d["Y"][k]), fit=k % p == 0)
            out[k] = e
        return out

    every, clock = fly(1), fly(period)
    fits = [k for k in clock if k % period == 0 and clock[k].ok]
    assert len(fits) >= 8
    for k in fits:
        assert np.array_equal(clock[k].params.as_array(), every[k].params.as_array()), k
        assert np.array_equal(clock[k].y_hat, every[k].y_hat) and clock[k].cost == every[k].cost
    assert all(not clock[k].ok and clock[k].status == ("deferred",) for k in clock if k % period)
    # the fit reports the work of the frames it replayed
    k = fits[-1]
    assert clock[k].iterations == sum(every[j].iterations for j in range(k - period + 1, k + 1))


def test_a_frame_that_raises_in_a_replay_loses_no_other_frame():
    """An unusable initial guess raises at the first fit; the frames after the one that raised
    stay queued, and the next call must follow the last one given."""
    d = make_data(T_s=3.0, seed=2)
    bad = E.ModelParams.from_array(np.array([0.5, 1, 0, 1, 0, -10, -3, -10, 0, 800.0]))   # t_f in the past
    est = E.standalone("basic", d["tau"], initial=bad)
    for k in range(104):
        est.step(k, _iv(d, k), d["u"][k - 1] if k else 0.0, fit=k < 100)
    with pytest.raises(E.EstimatorInputError, match="unusable"):
        est.step(104, _iv(d, 104), d["u"][103], fit=True)
    assert est._last_k == 104
    assert [a[0] for a in est._deferred] == [101, 102, 103, 104]   # 100 raised; none lost
    with pytest.raises(E.EstimatorInputError, match="follows frame 104"):
        est.step(106, _iv(d, 106), d["u"][105])
