"""Details of harness.control.mpc that the closed-loop tests cannot see.

The terminal rows are checked against the ORIGINAL LTV model of §VI (simulated
in tests/unit/control/test_mpc.py, not through the transform): for any inputs u, the scaled
residual ``G u - h`` must equal the documented weights times
``(x~(k+n), u(k+n-1) - e~_0)`` of the simulated trajectory. The cost Hessian is
checked against ``2 D'D / limit^2`` built densely, the counters, statuses and
timings of every exit of :meth:`MPC.step` word for word, and
:class:`EstimateController` with a fake estimate.
"""

from __future__ import annotations

import dataclasses
import math
import time
from types import SimpleNamespace

import numpy as np
import pytest

from harness.control import mpc as mpc_mod
from harness.control import qp
from harness.control.mpc import (MPC, MPCController, MPCSettings, lti_matrices, transformed_state)
from harness.errors import SettingsError

from mpc_cases import DEG, K, LIMIT_DEG, PARAMS, TAU, U_PREV, X_PERTURBED, history, simulate


def _x_tilde(p, xs, k):
    """x~(k) from the simulated full states ``xs`` (xs[j] = x(k0 + j)) at frames k-1, k."""
    return transformed_state(p, TAU, k, (xs[-2][0], xs[-1][0]), (xs[-2][2], xs[-1][2]))


@pytest.mark.parametrize("k,n", [(100, 150), (100, 40), (380, 25), (390, 15), (0, 7)])
def test_terminal_rows_are_the_scaled_simulated_terminal_state(k, n):
    # k = 380, 390: T_k = 0.5 s, 0.3 s < 1 s, so the P rows are scaled by 1 s, not T_k
    p = dataclasses.replace(PARAMS, theta_0=0.03)
    ctrl = MPC(MPCSettings(), TAU, LIMIT_DEG)
    x_k, tp, th = history(p, X_PERTURBED, U_PREV, k)
    x0 = transformed_state(p, TAU, k, tp, th)
    G, h = ctrl.terminal_rows(p, k, x0, U_PREV, n)
    assert G.shape == (5, n) and h.shape == (5,)
    _, _, e0 = lti_matrices(p, TAU)
    t_ref = max(p.t_f - k * TAU, 1.0)
    w = np.array([1 / (t_ref * DEG), 1 / DEG, 1 / (t_ref * DEG), 1 / DEG, 1 / DEG])
    rng = np.random.default_rng(k + n)
    for u in (np.zeros(n), np.full(n, e0), rng.normal(0.0, 0.05, n)):
        # the plan's first input u(k) enters x(k+1); x~(k+n) holds x(k+n-1), x(k+n)
        xs = simulate(p, x_k, u, k)
        want = w * np.concatenate([_x_tilde(p, xs, k + n), [u[-1] - e0]])
        got = G @ u - h
        assert np.allclose(got, want, rtol=1e-9, atol=1e-9 * np.abs(want).max())


def test_cost_hessian_is_twice_the_difference_operator_gram():
    ctrl = MPC(MPCSettings(), TAU, LIMIT_DEG)
    for n in (5, 6, 31):
        D = np.eye(n) - np.eye(n, k=-1)          # (D u)_j = u_j - u_{j-1}, u_{-1} fixed outside
        want = 2.0 * D.T @ D / ctrl.limit_rad**2
        P = ctrl._cost_hessian(n)
        assert P.format == "csc" and P.shape == (n, n)
        assert np.allclose(P.toarray(), want, rtol=1e-15, atol=0)
        assert ctrl._cost_hessian(n) is P                 # cached
        S = ctrl._soft_hessian(n)
        assert S.format == "csc" and S.shape == (n + 5, n + 5)
        full = np.zeros((n + 5, n + 5))
        full[:n, :n] = want
        assert np.allclose(S.toarray(), full, rtol=1e-15, atol=0)
        assert ctrl._soft_hessian(n) is S


def spy_on_solver(monkeypatch) -> dict:
    """Replace the MPC's QP solve by a failing stub that records what it was handed
    (P, q and every keyword argument)."""
    seen = {}

    def spy(P, q, **kw):
        seen.update(kw, P=P, q=q)
        return qp.QPResult(None, "MaxIterations", False, float("nan"), 1, 0.0)

    monkeypatch.setattr(mpc_mod.qp, "solve_qp", spy)
    return seen


def test_cost_linear_term_ties_the_plan_to_u_prev(monkeypatch):
    # the QP's objective (1/2 u'Pu + q'u) plus the constant u_prev^2/limit^2 is the
    # documented cost sum_j (u(j) - u(j-1))^2 / limit^2 with u(k-1) = u_prev
    ctrl = MPC(MPCSettings(terminal="hard"), TAU, LIMIT_DEG)
    x_k, tp, th = history(PARAMS, X_PERTURBED, U_PREV, K)
    seen = spy_on_solver(monkeypatch)
    ctrl.step(K, PARAMS, tp, th, U_PREV)
    u = np.random.default_rng(3).normal(0.0, 0.05, 150)
    lim2 = ctrl.limit_rad**2
    want = np.sum(np.diff(np.concatenate([[U_PREV], u])) ** 2) / lim2
    P, q = seen["P"].toarray(), np.asarray(seen["q"])
    got = 0.5 * u @ P @ u + q @ u + U_PREV**2 / lim2
    assert got == pytest.approx(want, rel=1e-12)


def test_solved_step_reports_status_timing_and_counters(monkeypatch):
    real = qp.solve_qp
    calls = []

    def timed(*args, **kw):
        res = real(*args, **kw)
        calls.append(res)
        return dataclasses.replace(res, solve_time_s=0.25)  # a distinctive solve time

    monkeypatch.setattr(mpc_mod.qp, "solve_qp", timed)
    ctrl = MPC(MPCSettings(terminal="hard"), TAU, LIMIT_DEG)
    x_k, tp, th = history(PARAMS, X_PERTURBED, U_PREV, K)
    t0 = time.perf_counter()
    res = ctrl.step(K, PARAMS, tp, th, U_PREV)
    outer_ms = (time.perf_counter() - t0) * 1e3
    assert res.ok and res.status == calls[0].status and res.status in ("Solved", "AlmostSolved")
    assert res.solve_ms == 250.0
    assert 0.0 <= res.step_ms <= outer_ms
    assert res.planned_u_rad.shape == (150,) and res.horizon == 150
    assert ctrl.counters == {"steps": 1, "solved": 1, "fallbacks": 0, "solver_failures": 0, "invalid_inputs": 0,
                             "terminal_violations": 0, "horizon_shrunk": 0, "horizon_at_minimum": 0}


def test_solver_failure_keeps_its_status_timing_and_horizon(monkeypatch):
    monkeypatch.setattr(mpc_mod.qp, "solve_qp",
                        lambda *a, **kw: qp.QPResult(None, "PrimalInfeasible", False, float("nan"), 7, 0.125))
    ctrl = MPC(MPCSettings(), TAU, LIMIT_DEG)
    x_k, tp, th = history(PARAMS, X_PERTURBED, U_PREV, K)
    res = ctrl.step(K, PARAMS, tp, th, U_PREV)
    assert (res.ok, res.status, res.fallback) == (False, "PrimalInfeasible", "solver status PrimalInfeasible")
    assert res.solve_ms == 125.0 and res.horizon == 150
    assert math.isnan(res.terminal_violation) and res.planned_u_rad.shape == (0,)
    assert res.elevator_deg == U_PREV / DEG
    assert ctrl.counters["fallbacks"] == 1 and ctrl.counters["solver_failures"] == 1
    assert ctrl.counters["solved"] == 0 and ctrl.counters["invalid_inputs"] == 0


def test_non_finite_plan_is_a_solver_failure(monkeypatch):
    monkeypatch.setattr(mpc_mod.qp, "solve_qp",
                        lambda P, q, **kw: qp.QPResult(np.full(P.shape[0], np.nan), "Solved", True, 0.0, 3, 0.0))
    ctrl = MPC(MPCSettings(), TAU, LIMIT_DEG)
    x_k, tp, th = history(PARAMS, X_PERTURBED, U_PREV, K)
    res = ctrl.step(K, PARAMS, tp, th, U_PREV)
    assert (res.ok, res.status, res.fallback) == (False, "NonFiniteSolution", "non-finite plan")
    assert res.u_rad == U_PREV and res.horizon == 150
    assert ctrl.counters["solver_failures"] == 1 and ctrl.counters["solved"] == 0


@pytest.mark.parametrize("change,status,reason", [
    ({"C_de_to_q": float("nan")}, "InvalidInput", "non-finite params, measurements or u_prev"),
    ({"C_de_to_q": 0.0}, "InvalidInput", "C_de_to_q == 0: no control authority"),
    ({"t_f": K * TAU}, "InvalidInput", "t_f is not in the future"),         # exactly now
    ({"C_v_to_v": -1e6}, "NonFiniteInput", "terminal rows not finite (unstable or degenerate A~)"),
])
def test_invalid_inputs_word_for_word(change, status, reason):
    ctrl = MPC(MPCSettings(), TAU, LIMIT_DEG)
    x_k, tp, th = history(PARAMS, X_PERTURBED, U_PREV, K)
    t0 = time.perf_counter()
    res = ctrl.step(K, dataclasses.replace(PARAMS, **change), tp, th, U_PREV)
    outer_ms = (time.perf_counter() - t0) * 1e3
    assert (res.ok, res.status, res.fallback) == (False, status, reason)
    # the step's own wall time lies inside the time measured around the call
    assert 0.0 <= res.step_ms <= outer_ms
    assert res.solve_ms == 0.0 and res.u_rad == U_PREV
    assert res.horizon == (150 if status == "NonFiniteInput" else 0)
    assert ctrl.counters["invalid_inputs"] == 1 and ctrl.counters["fallbacks"] == 1
    assert ctrl.counters["solver_failures"] == 0


def test_t_f_just_ahead_is_valid():
    # half a frame to go: still in the future, planned at the minimum horizon
    ctrl = MPC(MPCSettings(), TAU, LIMIT_DEG)
    p = dataclasses.replace(PARAMS, t_f=K * TAU + 0.5 * TAU)
    x_k, tp, th = history(p, 0.01 * X_PERTURBED, U_PREV, K)
    res = ctrl.step(K, p, tp, th, U_PREV)
    assert res.status != "InvalidInput" and res.horizon == 25


def test_held_command_is_clipped_on_both_sides():
    ctrl = MPC(MPCSettings(), TAU, LIMIT_DEG)
    bad = dataclasses.replace(PARAMS, C_de_to_q=0.0)
    for u_prev, want in ((1.0, ctrl.limit_rad), (-1.0, -ctrl.limit_rad), (0.1, 0.1)):
        res = ctrl.step(K, bad, (0.0, 0.0), (0.0, 0.0), u_prev)
        assert res.u_rad == want and res.elevator_deg == want / DEG


def test_horizon_counters_count_shrunk_and_minimum_frames():
    ctrl = MPC(MPCSettings(terminal="hard"), TAU, LIMIT_DEG, min_horizon=25)
    p = PARAMS                                  # t_f = 8.1 s = frame 405
    steps = {100: 150, 255: 150, 300: 105, 379: 26, 380: 25, 400: 25}   # k -> horizon
    for k, n in steps.items():
        assert ctrl.horizon_at(k, p.t_f) == n, k
        x_k, tp, th = history(p, 0.01 * X_PERTURBED, U_PREV, k)
        assert ctrl.step(k, p, tp, th, U_PREV).horizon == n
    assert ctrl.counters["horizon_shrunk"] == 4          # 300, 379, 380, 400
    assert ctrl.counters["horizon_at_minimum"] == 2      # 380, 400


def test_horizon_at_counts_whole_frames_despite_rounding():
    ctrl = MPC(MPCSettings(horizon=200), TAU, LIMIT_DEG)
    # 1.1 s / 0.02 s = 55.000000000000007 or 54.99999999999999: 55 whole frames either way
    assert ctrl.horizon_at(0, 1.1) == 55
    assert ctrl.horizon_at(0, 1.1 - 1e-6) == 54
    assert ctrl.horizon_at(10, 10 * TAU + 0.58) == 29          # 28.999999999999996 -> 29


def test_min_horizon_never_exceeds_the_horizon():
    ctrl = MPC(MPCSettings(horizon=10), TAU, LIMIT_DEG, min_horizon=25)
    assert ctrl.min_horizon == 10 and ctrl.horizon_at(400, PARAMS.t_f) == 10
    x_k, tp, th = history(PARAMS, 0.01 * X_PERTURBED, U_PREV, 400)
    res = ctrl.step(400, PARAMS, tp, th, U_PREV)
    assert res.horizon == 10
    # n == min_horizon but not below the horizon: not "at the minimum", not shrunk
    assert ctrl.counters["horizon_at_minimum"] == 0 and ctrl.counters["horizon_shrunk"] == 0


def test_violation_tolerance_decides_what_counts():
    cfg = MPCSettings(terminal="soft")
    x_big = np.array([3.0 * DEG, 1.0 * DEG, 6.0 * DEG, 0.0])
    x_k, tp, th = history(PARAMS, x_big, U_PREV, K)
    v = MPC(cfg, TAU, 1.0).step(K, PARAMS, tp, th, U_PREV).terminal_violation
    assert v > 1e-3
    strict = MPC(cfg, TAU, 1.0, violation_tol=0.999 * v)
    lax = MPC(cfg, TAU, 1.0, violation_tol=1.001 * v)
    assert strict.step(K, PARAMS, tp, th, U_PREV).terminal_violation == pytest.approx(v, rel=1e-6)
    lax.step(K, PARAMS, tp, th, U_PREV)
    assert strict.counters["terminal_violations"] == 1 and lax.counters["terminal_violations"] == 0
    assert MPC(cfg, TAU, 1.0).violation_tol == 1e-3


def test_terminal_violation_is_the_norm_of_the_scaled_residual():
    ctrl = MPC(MPCSettings(terminal="soft"), TAU, 1.0)
    x_big = np.array([3.0 * DEG, 1.0 * DEG, 6.0 * DEG, 0.0])
    x_k, tp, th = history(PARAMS, x_big, U_PREV, K)
    res = ctrl.step(K, PARAMS, tp, th, U_PREV)
    G, h = ctrl.terminal_rows(PARAMS, K, transformed_state(PARAMS, TAU, K, tp, th), U_PREV, res.horizon)
    assert res.terminal_violation == pytest.approx(float(np.linalg.norm(G @ res.planned_u_rad - h)), rel=1e-12)
    assert np.max(np.abs(res.planned_u_rad)) <= ctrl.limit_rad


def test_plans_are_clipped_to_the_limits(monkeypatch):
    # an iterate a hair outside the box is clipped, not passed on
    def outside(P, q, **kw):
        x = np.zeros(P.shape[0])
        x[:150] = 1.0001 * (12.0 * DEG) * np.where(np.arange(150) % 2, 1, -1)
        return qp.QPResult(x, "Solved", True, 0.0, 3, 0.0)

    monkeypatch.setattr(mpc_mod.qp, "solve_qp", outside)
    ctrl = MPC(MPCSettings(), TAU, LIMIT_DEG)
    x_k, tp, th = history(PARAMS, X_PERTURBED, U_PREV, K)
    res = ctrl.step(K, PARAMS, tp, th, U_PREV)
    assert res.ok and res.u_rad == -ctrl.limit_rad and res.planned_u_rad[1] == ctrl.limit_rad


def test_soft_problem_handed_to_the_solver(monkeypatch):
    seen = spy_on_solver(monkeypatch)
    ctrl = MPC(MPCSettings(terminal="soft", terminal_penalty=321.0), TAU, LIMIT_DEG)
    x_k, tp, th = history(PARAMS, X_PERTURBED, U_PREV, K)
    ctrl.step(K, PARAMS, tp, th, U_PREV)
    G, h = ctrl.terminal_rows(PARAMS, K, transformed_state(PARAMS, TAU, K, tp, th), U_PREV, 150)
    lim = ctrl.limit_rad
    assert np.array_equal(seen["q"][150:], np.full(5, 321.0))
    assert np.array_equal(seen["b_in"], np.concatenate([h, -h]))
    assert np.array_equal(seen["lb"], np.concatenate([np.full(150, -lim), np.full(5, -np.inf)]))
    assert np.array_equal(seen["ub"], np.concatenate([np.full(150, lim), np.full(5, np.inf)]))
    assert np.array_equal(seen["scale"], np.concatenate([np.full(150, lim), np.maximum(1.0, np.abs(h))]))
    assert seen["settings"] is ctrl.settings
    assert "A_eq" not in seen


def test_hard_problem_handed_to_the_solver(monkeypatch):
    seen = spy_on_solver(monkeypatch)
    settings = qp.default_settings()
    ctrl = MPC(MPCSettings(terminal="hard"), TAU, LIMIT_DEG, settings=settings)
    x_k, tp, th = history(PARAMS, X_PERTURBED, U_PREV, K)
    ctrl.step(K, PARAMS, tp, th, U_PREV)
    G, h = ctrl.terminal_rows(PARAMS, K, transformed_state(PARAMS, TAU, K, tp, th), U_PREV, 150)
    lim = ctrl.limit_rad
    assert np.array_equal(seen["A_eq"], G) and np.array_equal(seen["b_eq"], h)
    assert np.array_equal(seen["lb"], np.full(150, -lim)) and np.array_equal(seen["ub"], np.full(150, lim))
    assert np.array_equal(seen["scale"], np.full(150, lim))
    assert seen["settings"] is settings
    assert np.array_equal(seen["q"], np.concatenate([[-2.0 * U_PREV / lim**2], np.zeros(149)]))


@pytest.mark.parametrize("kw,word", [
    ({"elevator_limit_deg": 90.0}, "elevator_limit_deg"),
    ({"elevator_limit_deg": float("nan")}, "elevator_limit_deg"),
    ({"frame_period_s": 0.0}, "frame_period_s"),
    ({"frame_period_s": float("inf")}, "frame_period_s"),
    ({"min_horizon": 4}, "min_horizon"),
    ({"min_horizon": 25.5}, "min_horizon"),
    ({"violation_tol": 0.0}, "violation_tol"),
    ({"violation_tol": float("nan")}, "violation_tol"),
])
def test_impossible_construction_names_the_argument(kw, word):
    args = {"frame_period_s": TAU, "elevator_limit_deg": LIMIT_DEG} | kw
    with pytest.raises(SettingsError, match=word) as err:
        MPC(MPCSettings(), args.pop("frame_period_s"), args.pop("elevator_limit_deg"), **args)
    assert len(err.value.problems) == 1         # one line per problem, only the bad one


def test_boundary_construction_is_accepted():
    ctrl = MPC(MPCSettings(), 1e-3, 89.9, min_horizon=5, violation_tol=1e-12)
    assert ctrl.min_horizon == 5 and ctrl.limit_rad == 89.9 * DEG and ctrl.tau == 1e-3
    assert ctrl.violation_tol == 1e-12 and ctrl.horizon == 150


# ---------------------------------------------------------------- EstimateController

class FakeEstimate:
    def __init__(self, outputs):
        self.params = PARAMS
        self._outputs = outputs
        self.lags = []

    def state_outputs(self, lag):
        self.lags.append(lag)
        return self._outputs


def _obs(k, estimate, elevator_deg=U_PREV / DEG):
    return SimpleNamespace(k=k, estimate=estimate, elevator_deg=elevator_deg)


def _controller(**settings):
    c = MPCController(**settings)
    c.reset(SimpleNamespace(frame_period_s=TAU, elevator_limit_deg=LIMIT_DEG))
    return c


def test_controller_builds_its_mpc_from_the_context():
    c = _controller(horizon=60, terminal="hard", state_lag_frames=3)
    assert isinstance(c._mpc, MPC) and c._mpc.tau == TAU and c._mpc.limit_rad == LIMIT_DEG * DEG
    assert c._mpc.cfg.horizon == 60 and c._mpc.cfg.terminal == "hard"
    assert c.kind == "paper_mpc" and dict(c.log_columns).keys() == {"mpc_ok", "mpc_terminal_violation"}


def test_controller_command_and_log_from_an_estimate():
    c = _controller(state_lag_frames=2)
    x_k, tp, th = history(PARAMS, X_PERTURBED, U_PREV, K)
    est = FakeEstimate((tp, th, "estimated"))
    u = c.step(_obs(K, est))
    direct = MPC(MPCSettings(), TAU, LIMIT_DEG).step(K, PARAMS, tp, th, U_PREV)
    assert est.lags == [2]
    assert u == pytest.approx(direct.elevator_deg, rel=1e-12)
    assert c.log() == {"mpc_ok": 1, "mpc_terminal_violation": pytest.approx(direct.terminal_violation, abs=1e-9)}
    assert c.counters() == {}
    assert c.stats()["steps"] == 1 and c.stats()["solved"] == 1
    c.step(_obs(K, FakeEstimate((tp, th, "propagated"))))
    assert c.counters() == {"mpc_state_propagated": 1}


def test_controller_holds_without_estimate_or_state():
    c = _controller()
    assert c.step(_obs(K, None)) is None and c.log() == {}
    assert c.step(_obs(K, FakeEstimate(None))) is None and c.log() == {}
    assert c.step(_obs(K, None)) is None
    assert c.counters() == {"mpc_no_estimate": 2, "mpc_state_held": 1}
    assert c.stats()["steps"] == 0


def test_controller_counts_fallbacks_by_reason():
    c = _controller()
    x_k, tp, th = history(PARAMS, X_PERTURBED, U_PREV, K)
    est = FakeEstimate((tp, th, "estimated"))
    est.params = dataclasses.replace(PARAMS, C_de_to_q=0.0)
    assert c.step(_obs(K, est)) is None
    assert c.log() == {"mpc_ok": 0, "mpc_terminal_violation": pytest.approx(float("nan"), nan_ok=True)}
    assert c.counters() == {"mpc_C_de_to_q == 0: no control authority": 1, "mpc_invalid_inputs": 1}
    assert c.stats()["invalid_inputs"] == 1 and c.stats()["fallbacks"] == 1
    assert all(type(v) is int for v in c.stats().values())
    assert list(c.stats()) == sorted(c.stats())


def test_controller_counts_solver_failures(monkeypatch):
    monkeypatch.setattr(mpc_mod.qp, "solve_qp",
                        lambda *a, **kw: qp.QPResult(None, "NumericalError", False, float("nan"), 7, 0.0))
    c = _controller()
    x_k, tp, th = history(PARAMS, X_PERTURBED, U_PREV, K)
    assert c.step(_obs(K, FakeEstimate((tp, th, "estimated")))) is None
    assert c.counters() == {"mpc_solver status NumericalError": 1, "mpc_solver_failures": 1}


def test_controller_before_reset_and_after_reset():
    c = MPCController()
    assert c.stats() == {} and c.counters() == {} and c.log() == {}
    c.reset(SimpleNamespace(frame_period_s=TAU, elevator_limit_deg=LIMIT_DEG))
    c.step(_obs(K, None))
    c.reset(SimpleNamespace(frame_period_s=TAU, elevator_limit_deg=LIMIT_DEG))
    assert c.counters() == {} and c.log() == {}


def test_a_missing_value_given_as_none_is_held_not_raised():
    # theta_p / theta are read as floats: None becomes NaN, so a hold, never a TypeError
    ctrl = MPC(MPCSettings(), TAU, LIMIT_DEG)
    for tp, th in (((None, 0.0), (0.0, 0.0)), ((0.0, 0.0), (0.0, None))):
        res = ctrl.step(K, PARAMS, tp, th, U_PREV)
        assert (res.ok, res.status) == (False, "InvalidInput") and res.u_rad == U_PREV
    assert ctrl.counters["invalid_inputs"] == 2


def test_default_solver_settings_are_built_once():
    # documented default: harness.qp.default_settings(), one object for every frame's solve
    import clarabel

    ctrl = MPC(MPCSettings(), TAU, LIMIT_DEG)
    assert isinstance(ctrl.settings, clarabel.DefaultSettings) and ctrl.settings.verbose is False


def test_equilibrium_input_is_nan_without_authority_and_the_formula_otherwise():
    # documented: NaN, never an exception, for C_de_to_q == 0 or a non-finite value
    from harness.control.mpc import equilibrium_input

    for c_dq in (0.0, float("nan"), float("inf")):
        assert math.isnan(equilibrium_input(dataclasses.replace(PARAMS, C_de_to_q=c_dq, theta_0=0.04)))
    p = dataclasses.replace(PARAMS, C_de_to_q=1.0, theta_0=0.04)      # 1.0 is an ordinary gain
    assert equilibrium_input(p) == p.delta_0 - p.C_theta_to_q * 0.04
