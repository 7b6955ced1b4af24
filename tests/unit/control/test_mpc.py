"""Tests of harness.control.mpc against computations that do not use its transform.

The reference is the ORIGINAL discrete LTV model of §VI,
``x(k+1) = x(k) + tau (A(k tau) x(k) + B u(k) + D)``, simulated forward in
this file. Parameters are plausible c172p values at 36 m/s (see the brief).
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from harness.control import mpc as mpc_mod
from harness.control import qp
from harness.control.mpc import MPCSettings
from harness.config import ModelParams
from harness.errors import SettingsError
from harness.control.mpc import MPC, MPCInputError, equilibrium_input
from mpc_cases import DEG, K, LIMIT_DEG, PARAMS, TAU, U_PREV, X_PERTURBED, history, ltv_step, simulate  # noqa: F401  (shared with other tests)

#: terminal tolerance in the original coordinates [rad, rad/s]
TERMINAL_TOL = 1e-6








def equilibrium(p):
    return np.array([0.0, 0.0, p.theta_0, 0.0])




def test_equilibrium_input_matches_paper_formula():
    # e~_0 = e_0 - C_theta_to_q p_0 / C_de_to_q with e_0 = delta_0, p_0 = theta_0;
    # and it is the elevator that holds the equilibrium of the original model.
    p = dataclasses.replace(PARAMS, theta_0=0.04)
    e0 = equilibrium_input(p)
    assert e0 == pytest.approx(p.delta_0 - p.C_theta_to_q * p.theta_0 / p.C_de_to_q, rel=1e-15)
    x_eq = equilibrium(p)
    assert np.allclose(ltv_step(p, x_eq, e0, 10), x_eq, atol=1e-15)


@pytest.mark.parametrize("mode", ["hard", "soft"])
def test_plan_meets_terminal_constraint_on_ltv_model(mode):
    ctrl = MPC(MPCSettings(terminal=mode), TAU, LIMIT_DEG)
    x_k, tp, th = history(PARAMS, X_PERTURBED, U_PREV, K)
    res = ctrl.step(K, PARAMS, tp, th, U_PREV)
    assert res.ok and res.fallback is None and res.horizon == 150
    assert res.terminal_violation < 1e-6
    xs = simulate(PARAMS, x_k, res.planned_u_rad, K)
    # x(k+H-1) and x(k+H) at the equilibrium: theta_p, theta_v, theta_dot -> 0, theta -> theta_0.
    assert np.max(np.abs(xs[-1] - equilibrium(PARAMS))) < TERMINAL_TOL
    assert np.max(np.abs(xs[-2] - equilibrium(PARAMS))) < TERMINAL_TOL
    assert res.planned_u_rad[-1] == pytest.approx(equilibrium_input(PARAMS), abs=1e-7)
    assert res.u_rad == res.planned_u_rad[0]
    assert res.elevator_deg == pytest.approx(res.u_rad / DEG)


def affine_map(p, x_k, k, n, rows):
    """Linear map u -> selected entries of the LTV trajectory, by superposition."""
    def pick(u):
        xs = simulate(p, x_k, u, k)
        return np.array([xs[j][i] for j, i in rows])

    base = pick(np.zeros(n))
    E = np.column_stack([pick(np.eye(n)[i]) - base for i in range(n)])
    return E, base


def test_matches_equality_constrained_least_squares_kkt():
    n = 150
    ctrl = MPC(MPCSettings(terminal="hard"), TAU, LIMIT_DEG)
    x_k, tp, th = history(PARAMS, X_PERTURBED, U_PREV, K)
    res = ctrl.step(K, PARAMS, tp, th, U_PREV)
    assert res.ok
    # Terminal conditions written in the original coordinates: x(k+n-1) at the
    # equilibrium (4 rows) and theta_dot(k+n) = 0 (the 5th independent row).
    rows = [(n - 1, 0), (n - 1, 1), (n - 1, 2), (n - 1, 3), (n, 3)]
    E, base = affine_map(PARAMS, x_k, K, n, rows)
    target = np.array([0.0, 0.0, PARAMS.theta_0, 0.0, 0.0])
    rs = 1.0 / np.abs(E).max(axis=1)  # row scaling for a well-conditioned KKT
    E_s, f_s = E * rs[:, None], (target - base) * rs
    # cost sum_j (u(j) - u(j-1))^2 with u(k-1) = u_prev: ||D u - d||^2
    D = np.eye(n) - np.eye(n, k=-1)
    d = np.zeros(n)
    d[0] = U_PREV
    kkt = np.block([[2 * D.T @ D, E_s.T], [E_s, np.zeros((5, 5))]])
    sol = np.linalg.solve(kkt, np.concatenate([2 * D.T @ d, f_s]))
    u_ref = sol[:n]
    assert np.max(np.abs(u_ref)) < ctrl.limit_rad  # limits inactive here
    assert np.max(np.abs(res.planned_u_rad - u_ref)) < 1e-6  # rad


def test_limits_respected_when_active():
    free = MPC(MPCSettings(terminal="hard"), TAU, LIMIT_DEG)
    x_k, tp, th = history(PARAMS, X_PERTURBED, U_PREV, K)
    peak = np.max(np.abs(free.step(K, PARAMS, tp, th, U_PREV).planned_u_rad))
    limit_deg = 0.8 * peak / DEG
    ctrl = MPC(MPCSettings(terminal="hard"), TAU, limit_deg)
    res = ctrl.step(K, PARAMS, tp, th, U_PREV)
    assert res.ok
    u = res.planned_u_rad
    assert np.max(np.abs(u)) <= limit_deg * DEG + 1e-12
    assert np.max(np.abs(u)) == pytest.approx(limit_deg * DEG, rel=1e-6)  # active
    xs = simulate(PARAMS, x_k, u, K)
    assert np.max(np.abs(xs[-1] - equilibrium(PARAMS))) < TERMINAL_TOL


def test_soft_terminal_matches_hard_when_feasible():
    x_k, tp, th = history(PARAMS, X_PERTURBED, U_PREV, K)
    hard = MPC(MPCSettings(terminal="hard"), TAU, LIMIT_DEG).step(K, PARAMS, tp, th, U_PREV)
    soft_ctrl = MPC(MPCSettings(terminal="soft"), TAU, LIMIT_DEG)
    soft = soft_ctrl.step(K, PARAMS, tp, th, U_PREV)
    assert np.max(np.abs(soft.planned_u_rad - hard.planned_u_rad)) < 1e-6
    assert soft_ctrl.counters["terminal_violations"] == 0


def test_infeasible_terminal_soft_acts_and_counts_hard_falls_back():
    cfg = MPCSettings(terminal="soft")
    x_big = np.array([3.0 * DEG, 1.0 * DEG, 6.0 * DEG, 0.0])
    x_k, tp, th = history(PARAMS, x_big, U_PREV, K)
    soft_ctrl = MPC(cfg, TAU, 1.0)
    res = soft_ctrl.step(K, PARAMS, tp, th, U_PREV)
    assert res.ok and res.fallback is None
    assert res.terminal_violation > soft_ctrl.violation_tol
    assert soft_ctrl.counters["terminal_violations"] == 1
    assert np.max(np.abs(res.planned_u_rad)) <= 1.0 * DEG + 1e-12

    hard_ctrl = MPC(dataclasses.replace(cfg, terminal="hard"), TAU, 1.0)
    res = hard_ctrl.step(K, PARAMS, tp, th, U_PREV)
    assert not res.ok and res.fallback is not None
    # u_prev (-1.7 deg) is outside this 1 deg limit: the held command is clipped
    assert res.u_rad == -1.0 * DEG
    assert hard_ctrl.counters["solver_failures"] == 1
    res = hard_ctrl.step(K, PARAMS, tp, th, -0.5 * DEG)
    assert not res.ok and res.u_rad == -0.5 * DEG


@pytest.mark.parametrize(
    "change",
    [
        {"C_de_to_q": float("nan")},
        {"C_de_to_q": 0.0},
        {"t_f": K * TAU - 0.5},  # threshold already passed
        {"theta_0": float("inf")},
    ],
)
def test_fallback_on_invalid_params_holds_u_prev(change):
    ctrl = MPC(MPCSettings(), TAU, LIMIT_DEG)
    x_k, tp, th = history(PARAMS, X_PERTURBED, U_PREV, K)
    res = ctrl.step(K, dataclasses.replace(PARAMS, **change), tp, th, U_PREV)
    assert not res.ok and res.fallback
    assert res.u_rad == U_PREV and res.elevator_deg == pytest.approx(U_PREV / DEG)
    assert res.planned_u_rad.size == 0
    assert ctrl.counters["invalid_inputs"] == 1 and ctrl.counters["fallbacks"] == 1


def test_fallback_on_nan_measurement():
    ctrl = MPC(MPCSettings(), TAU, LIMIT_DEG)
    res = ctrl.step(K, PARAMS, (0.0, float("nan")), (0.0, 0.0), U_PREV)
    assert not res.ok and res.u_rad == U_PREV
    res = ctrl.step(K, PARAMS, (0.0, 0.0), (0.0, 0.0), float("nan"))
    assert not res.ok and res.u_rad == 0.0  # nothing finite to hold: zero deflection


def test_wrong_shapes_raise():
    with pytest.raises(MPCInputError):
        MPC(MPCSettings(), TAU, LIMIT_DEG).step(K, PARAMS, (0.0,), (0.0, 0.0), U_PREV)


@pytest.mark.parametrize("status", ["MaxIterations", "NumericalError", "InsufficientProgress"])
def test_fallback_on_bad_solver_status(monkeypatch, status):
    def failing(*args, **kwargs):
        return qp.QPResult(None, status, False, float("nan"), 50, 1e-3)

    monkeypatch.setattr(mpc_mod.qp, "solve_qp", failing)
    ctrl = MPC(MPCSettings(), TAU, LIMIT_DEG)
    x_k, tp, th = history(PARAMS, X_PERTURBED, U_PREV, K)
    res = ctrl.step(K, PARAMS, tp, th, U_PREV)
    assert not res.ok and res.status == status and status in res.fallback
    assert res.u_rad == U_PREV
    assert ctrl.counters["solver_failures"] == 1


def test_horizon_shrinks_to_frames_left_with_a_minimum():
    ctrl = MPC(MPCSettings(terminal="hard"), TAU, LIMIT_DEG, min_horizon=25)
    k = 360  # 0.9 s = 45 frames before t_f = 8.1 s
    x_k, tp, th = history(PARAMS, 0.3 * X_PERTURBED, U_PREV, k)
    res = ctrl.step(k, PARAMS, tp, th, U_PREV)
    assert res.ok and res.horizon == 45 and res.planned_u_rad.size == 45
    xs = simulate(PARAMS, x_k, res.planned_u_rad, k)  # last step at T = tau
    assert np.max(np.abs(xs[-1] - equilibrium(PARAMS))) < TERMINAL_TOL
    assert ctrl.horizon_at(400, PARAMS.t_f) == 25  # 5 frames left: minimum
    assert ctrl.horizon_at(0, PARAMS.t_f) == 150


def test_fixed_horizon_keeps_h_every_frame():
    """horizon_shrink: false (the paper): H = 150 even 45 frames before t_f, and the plan
    still meets the terminal equality rows (A~ is constant, so the plan may run past t_f)."""
    ctrl = MPC(MPCSettings(terminal="hard", horizon_shrink=False), TAU, LIMIT_DEG, min_horizon=25)
    k = 360
    x_k, tp, th = history(PARAMS, 0.3 * X_PERTURBED, U_PREV, k)
    res = ctrl.step(k, PARAMS, tp, th, U_PREV)
    assert res.ok and res.horizon == 150 and res.planned_u_rad.size == 150
    assert res.terminal_violation < 1e-3
    assert ctrl.horizon_at(400, PARAMS.t_f) == ctrl.horizon_at(0, PARAMS.t_f) == 150
    assert ctrl.counters["horizon_shrunk"] == 0 and ctrl.counters["horizon_at_minimum"] == 0


def test_closed_loop_on_the_model_drives_theta_p_to_zero():
    # Engage at 3 s from a perturbed state (1.5 deg below the slope, nose 1 deg
    # low and pitching up at 2 deg/s) and close the loop on the model with the
    # true params until 8.0 s (t_f = 8.1 s).
    # The du-only cost spreads the correction over the whole receding 3 s
    # horizon, so theta_p takes a little longer than H: measured 0.12 deg at
    # 3.0 s after engaging, < 0.04 deg from 3.3 s on; asserted from 3.5 s.
    ctrl = MPC(MPCSettings(), TAU, LIMIT_DEG)  # soft terminal, 12 deg limit, H = 150
    k0 = 150
    x_prev = np.array([1.5 * DEG, 0.5 * DEG, -1.0 * DEG, 2.0 * DEG])
    u_prev = PARAMS.delta_0
    x = ltv_step(PARAMS, x_prev, u_prev, k0 - 1)
    applied, theta_p = [], []
    for k in range(k0, 400):
        res = ctrl.step(k, PARAMS, (x_prev[0], x[0]), (x_prev[2], x[2]), u_prev)
        assert res.ok
        u_prev = res.u_rad
        applied.append(u_prev)
        x_prev, x = x, ltv_step(PARAMS, x, u_prev, k)
        theta_p.append(x[0])  # theta_p at frame k+1
    theta_p = np.abs(theta_p)
    assert np.max(theta_p[k0 + 175 - k0 - 1:]) < 0.1 * DEG  # from 3.5 s after engaging
    assert theta_p[-1] < 0.01 * DEG
    assert abs(x[2] - PARAMS.theta_0) < 0.01 * DEG
    assert applied[-1] == pytest.approx(equilibrium_input(PARAMS), abs=0.1 * DEG)
    assert np.max(np.abs(applied)) <= 12.0 * DEG + 1e-12
    assert ctrl.counters["fallbacks"] == 0
    assert ctrl.counters["horizon_at_minimum"] > 0  # the last frames ran at the minimum


def test_random_params_never_raise_and_respect_limits():
    # Wild estimates (sign flips, unstable A~, C_de_to_q ~ 0): every frame must
    # return a finite command within the limits, planned or held.
    rng = np.random.default_rng(1)
    ctrl = MPC(MPCSettings(), TAU, LIMIT_DEG)
    for i in range(200):
        a = PARAMS.as_array() * np.exp(rng.normal(0.0, 1.5, 10)) * rng.choice([1, -1], 10, p=[0.8, 0.2])
        if i % 40 == 0:
            a[7] = 1e-12
        res = ctrl.step(int(rng.integers(0, 300)), ModelParams.from_array(a),
                        tuple(rng.normal(0, 0.05, 2)), tuple(rng.normal(0, 0.1, 2)), -0.02)
        assert math.isfinite(res.u_rad) and abs(res.u_rad) <= ctrl.limit_rad
        assert res.ok == (res.fallback is None)
        if not res.ok:
            assert res.u_rad == -0.02
    c = ctrl.counters
    assert c["steps"] == 200 and c["solved"] + c["fallbacks"] == 200
    assert c["fallbacks"] == c["solver_failures"] + c["invalid_inputs"]


@pytest.mark.parametrize("bad", [{"horizon": 3}, {"terminal": "squishy"}, {"terminal_penalty": -1.0}])
def test_impossible_settings_raise_settings_error(bad):
    with pytest.raises(SettingsError, match=next(iter(bad))):
        MPCSettings(**bad)


def test_impossible_limit_raises_settings_error():
    with pytest.raises(SettingsError, match="elevator_limit_deg"):
        MPC(MPCSettings(), TAU, 0.0)


def test_soft_rows_match_scipy_bmat():
    import scipy.sparse as sp

    from harness.control.mpc import _soft_rows

    rng = np.random.default_rng(5)
    for n in (5, 30, 150):
        G = rng.normal(size=(5, n)) * (rng.random((5, n)) < 0.7)
        Gs = sp.csc_matrix(G)
        eye = sp.identity(5, format="csc")
        ref = sp.bmat([[Gs, -eye], [-Gs, -eye]], format="csc")
        got = _soft_rows(G)
        ref.sort_indices()
        got.sort_indices()
        assert got.shape == ref.shape
        assert np.array_equal(got.indptr, ref.indptr) and np.array_equal(got.indices, ref.indices)
        assert np.array_equal(got.data, ref.data)


class _Estimate:
    """The part of an Estimate the controller reads: params and the state outputs."""

    def __init__(self, params, theta_p, theta):
        self.params, self._tp, self._th = params, theta_p, theta

    def state_outputs(self, lag_frames=0):
        return self._tp, self._th, "estimated"


@pytest.mark.parametrize("theta_0_deg, guarded", [(1.88, False), (19.9, False), (20.1, True), (-75.6, True)])
def test_theta0_guard_holds_the_command_on_an_implausible_equilibrium(theta_0_deg, guarded):
    """controller.theta0_guard_deg: the linear closed loop's full-deflection frames come with
    theta_0 = b_4 / C_theta_to_v at -76 to +103 deg (C_theta_to_v crossing zero); the guard
    holds the last command there (off by default, the paper)."""
    from types import SimpleNamespace

    ctrl = mpc_mod.MPCController(theta0_guard_deg=20.0)
    ctrl.reset(SimpleNamespace(frame_period_s=TAU, elevator_limit_deg=LIMIT_DEG))
    params = dataclasses.replace(PARAMS, theta_0=math.radians(theta_0_deg))
    _, tp, th = history(params, 0.3 * X_PERTURBED, U_PREV, K)
    obs = SimpleNamespace(k=K, elevator_deg=math.degrees(U_PREV), estimate=_Estimate(params, tp, th))
    command = ctrl.step(obs)
    assert (command is None) is guarded
    assert ctrl.counters().get("mpc_implausible_theta0", 0) == int(guarded)
    assert mpc_mod.MPCController().settings.theta0_guard_deg == 0.0
