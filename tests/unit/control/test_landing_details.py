"""Details of harness.control.landing_mpc (mutation testing).

The sparse and the condensed problems are independent builds of the one QP of
the module docstring (test_landing.py checks them equal at the defaults). Here
they are compared with every optional term switched on in turn (input offset
weight, terminal weight, rate limit, an active pitch band, active field-of-view
rows), with the reported field-of-view slack and counters too; and every exit
of :meth:`LandingMPC.step` that holds the last command is checked word for word.
"""

from __future__ import annotations

import dataclasses
import math
import time
from types import SimpleNamespace

import numpy as np
import pytest

from harness.control import qp
from harness.control.landing_mpc import LandingMPC, LandingMPCController, LandingMPCSettings

DEG = math.pi / 180.0
from landing_model import GAMMA, P, TAU  # noqa: E402  (the shared model and frame period)
TIGHT = qp.default_settings(tol_gap_abs=1e-12, tol_gap_rel=1e-12, tol_feas=1e-12, max_iter=400)

CASES = {
    "input offset and terminal weights": dict(r_u=5.0, q_term=3.0),
    "rate limit": dict(du_max_deg=0.05),
    # t_f 8.1 s at k 200: T runs 4.1-2.1 s over the plan, so f T crosses p_time_s inside it
    "time-to-go scheduled P row": dict(p_time_tgo_frac=0.4, p_time_s=1.2),
    "active pitch band": dict(pitch_min_deg=2.5, pitch_max_deg=3.0),
    "active field of view": dict(q_p=20.0, r_du=1.0, pitch_band=False, theta_v_band_deg=0.0, fov_penalty=1e4,
                                 path_coeff_max=0.0),
}
STATE = {  # (k, theta_p at k-1, k, theta at k-1, k, u_prev)
    "input offset and terminal weights": (200, (0.5 * DEG, 0.4 * DEG), (P.theta_0, P.theta_0 + 0.2 * DEG), 0.03),
    # u_prev != 0: the first row's limit is about u_prev on both sides
    "rate limit": (200, (1.0 * DEG, 1.0 * DEG), (P.theta_0, P.theta_0), 0.01),
    "time-to-go scheduled P row": (200, (0.5 * DEG, 0.4 * DEG), (P.theta_0, P.theta_0 + 0.1 * DEG), 0.03),
    "active pitch band": (200, (0.5 * DEG, 0.5 * DEG), (P.theta_0, P.theta_0), P.delta_0),
    "active field of view": (100, (2.0 * DEG, 2.0 * DEG), (P.theta_0, P.theta_0), P.delta_0),
}


@pytest.mark.parametrize("case", list(CASES))
def test_sparse_and_condensed_agree_with_every_term(case):
    k, tp, th, u = STATE[case]
    results, mpcs = [], []
    for form in ("sparse", "condensed"):
        cfg = LandingMPCSettings(formulation=form, **CASES[case])
        mpc = LandingMPC(cfg, TAU, 12.0, 24.0, GAMMA, settings=TIGHT)
        r = mpc.step(k, P, tp, th, u)
        assert r.ok, (form, r.status)
        results.append(r)
        mpcs.append(mpc)
    sparse, condensed = results
    assert np.abs(sparse.planned_u_rad - condensed.planned_u_rad).max() < 1e-4 * DEG
    # the field-of-view slack [deg] each form reports from its own rows
    assert sparse.terminal_violation == pytest.approx(condensed.terminal_violation, abs=1e-5)
    assert mpcs[0].counters == mpcs[1].counters
    # the term changed the plan (else the agreement says nothing about it)
    plain = LandingMPC(LandingMPCSettings(formulation="condensed", **{
        key: val for key, val in CASES[case].items() if key in ("q_p", "r_du", "p_time_s", "pitch_band", "theta_v_band_deg",
                                                                "fov_penalty", "path_coeff_max")}
        | ({"fov": False} if case == "active field of view" else {})), TAU, 12.0, 24.0, GAMMA, settings=TIGHT)
    r0 = plain.step(k, P, tp, th, u)
    assert np.abs(r0.planned_u_rad - condensed.planned_u_rad).max() > 1e-2 * DEG
    if case == "rate limit":
        steps = np.diff(np.concatenate([[u], sparse.planned_u_rad]))
        assert np.abs(steps).max() <= 0.05 * DEG * (1 + 1e-6)
        assert np.abs(steps).max() == pytest.approx(0.05 * DEG, rel=1e-4)       # active
    if case == "active field of view":
        assert mpcs[0].counters["fov_active"] == 1


def test_field_of_view_slack_is_reported_in_degrees():
    # the plan is pushed out of the image (a tiny penalty): the reported slack is the
    # largest excursion of y1 beyond its band, in degrees, the same in both forms
    kw = dict(q_p=20.0, r_du=1.0, pitch_band=False, theta_v_band_deg=0.0, fov_penalty=1e-3, path_coeff_max=0.0)
    k, tp, th, u = STATE["active field of view"]
    out = []
    for form in ("sparse", "condensed"):
        mpc = LandingMPC(LandingMPCSettings(formulation=form, **kw), TAU, 12.0, 24.0, GAMMA, settings=TIGHT)
        r = mpc.step(k, P, tp, th, u)
        assert r.ok
        out.append((r.terminal_violation, mpc.counters["fov_violations"]))
    assert out[0][0] > 0.5 and out[0][0] == pytest.approx(out[1][0], rel=1e-4)
    assert out[0][1] == out[1][1] == 1


@pytest.mark.parametrize("form", ["sparse", "condensed"])
@pytest.mark.parametrize("change,status,reason,horizon", [
    ({"C_de_to_q": float("nan")}, "InvalidInput", "non-finite params, measurements or u_prev", 0),
    ({"C_de_to_q": 0.0}, "InvalidInput", "C_de_to_q == 0", 0),
    ({"t_f": 100 * TAU}, "InvalidInput", "t_f is not in the future", 0),
    # e~_0 = delta_0 - C_theta_to_q theta_0 / C_de_to_q overflows: no equilibrium to plan about
    ({"C_de_to_q": 1e-300, "C_theta_to_q": 1e10}, "NonFiniteInput", "prediction not finite", 100),
])
def test_held_exits_word_for_word(form, change, status, reason, horizon):
    mpc = LandingMPC(LandingMPCSettings(formulation=form, path_coeff_max=0.0), TAU, 12.0, 24.0, GAMMA)
    for u_prev, held in ((0.05, 0.05), (1.0, 12.0 * DEG), (-1.0, -12.0 * DEG), (float("nan"), 0.0)):
        t_call = time.perf_counter()
        r = mpc.step(100, dataclasses.replace(P, **change), (0.0, 0.0), (P.theta_0, P.theta_0), u_prev)
        call_ms = (time.perf_counter() - t_call) * 1e3
        if math.isnan(u_prev) and status != "InvalidInput":
            continue
        assert (r.ok, r.status, r.fallback) == (False, status if not math.isnan(u_prev) else "InvalidInput",
                                                reason if not math.isnan(u_prev) else
                                                "non-finite params, measurements or u_prev")
        assert r.u_rad == held and r.elevator_deg == held / DEG
        assert r.solve_ms == 0.0 and math.isnan(r.terminal_violation) and r.planned_u_rad.shape == (0,)
        assert r.horizon == (horizon if not math.isnan(u_prev) else 0)
        assert 0.0 < r.step_ms <= call_ms     # the held exit still times the step
    n = mpc.counters["steps"]
    assert mpc.counters["invalid_inputs"] == mpc.counters["fallbacks"] == n
    assert mpc.counters["solved"] == 0 and mpc.counters["solver_failures"] == 0


def test_solver_failure_is_held_and_counted(monkeypatch):
    from harness.control import landing_mpc as L

    monkeypatch.setattr(L.qp, "solve_qp", lambda *a, **kw: qp.QPResult(None, "MaxIterations", False,
                                                                        float("nan"), 9, 0.004))
    mpc = LandingMPC(LandingMPCSettings(), TAU, 12.0, 24.0, GAMMA)
    r = mpc.step(100, P, (0.0, 0.0), (P.theta_0, P.theta_0), 0.02)
    assert (r.ok, r.status, r.fallback, r.horizon) == (False, "MaxIterations", "solver status MaxIterations", 100)
    assert r.solve_ms == 4.0 and r.u_rad == 0.02
    assert mpc.counters["solver_failures"] == 1 and mpc.counters["fallbacks"] == 1


def test_controller_builds_the_landing_mpc_from_the_context():
    prior = dataclasses.replace(P, C_v_to_v=1.1, C_theta_to_v=1.3)
    ctx = SimpleNamespace(frame_period_s=TAU, elevator_limit_deg=10.0, camera=SimpleNamespace(vfov_deg=24.0),
                          glide_slope=SimpleNamespace(gamma_r_rad=GAMMA), aircraft=SimpleNamespace(linear_model=prior))
    c = LandingMPCController(path_fallback="airframe", fov_margin_deg=2.0)
    c.reset(ctx)
    m = c._mpc
    assert isinstance(m, LandingMPC) and m.tau == TAU and m.limit_rad == 10.0 * DEG and m.prior is prior
    assert m.y1_min == pytest.approx(-12.0 * DEG - GAMMA + 2.0 * DEG, rel=1e-15)
    assert m.y1_max == pytest.approx(12.0 * DEG - GAMMA - 2.0 * DEG, rel=1e-15)
    assert c.kind == "landing_mpc" and c.violation_column == "mpc_fov_slack_deg"


def test_sparse_and_condensed_agree_without_any_soft_row():
    # no field of view, pitch band, flight-path band or rate limit: no inequality rows at all
    kw = dict(fov=False, pitch_band=False, theta_v_band_deg=0.0)
    plans = []
    for form in ("sparse", "condensed"):
        r = LandingMPC(LandingMPCSettings(formulation=form, **kw), TAU, 12.0, 24.0, GAMMA, settings=TIGHT).step(
            200, P, (0.5 * DEG, 0.4 * DEG), (P.theta_0, P.theta_0), 0.02)
        assert r.ok and r.terminal_violation == 0.0
        plans.append(r.planned_u_rad)
    assert np.abs(plans[0] - plans[1]).max() < 1e-4 * DEG


def test_stage_rows_read_the_documented_quantities_in_degrees():
    """Each stage row against its meaning in the state z = [P(m), theta(m) - theta_0, P(m-1),
    theta(m-1) - theta_0] (P(m) = P(m-1) - tau theta_v(m-1)): P / p_time_s, theta_v(m-1),
    the pitch rate and the pitch off theta_0, all in degrees; weights below 1 still count."""
    s = LandingMPCSettings(q_p=0.7, q_v=0.6, q_q=0.4, q_th=0.5, p_time_s=1.6)
    mpc = LandingMPC(s, TAU, 12.0, 24.0, GAMMA)
    theta_v, th_prev, th, p_prev = 0.02, 0.01, 0.013, 0.3
    z = np.array([p_prev - TAU * theta_v, th, p_prev, th_prev])
    rows = mpc._stage_rows(TAU)
    assert [w for w, _ in rows] == [0.7, 0.6, 0.4, 0.5]
    values = [float(a @ z) for _, a in rows]
    want = [(p_prev - TAU * theta_v) / 1.6 / DEG, theta_v / DEG, (th - th_prev) / TAU / DEG, th / DEG]
    assert values == pytest.approx(want, rel=1e-12)
    off = LandingMPC(LandingMPCSettings(q_p=0.0, q_v=0.0, q_q=0.0, q_th=0.0), TAU, 12.0, 24.0, GAMMA)
    assert off._stage_rows(TAU) == []


def test_counters_and_solver_settings_are_the_documented_ones():
    mpc = LandingMPC(LandingMPCSettings(), TAU, 12.0, 24.0, GAMMA)
    assert set(mpc.counters) == {"steps", "solved", "fallbacks", "solver_failures", "invalid_inputs",
                                 "terminal_violations", "fov_active", "fov_violations", "param_clipped", "pitch_held",
                                 "kalman_restarts"}
    assert all(v == 0 for v in mpc.counters.values())
    assert mpc.settings is not None and mpc.settings.verbose is False   # qp.default_settings()


def test_equal_pitch_band_ends_are_rejected():
    from harness.errors import SettingsError

    with pytest.raises(SettingsError, match="pitch_min_deg: 3.0 must be below pitch_max_deg 3.0"):
        LandingMPCSettings(pitch_min_deg=3.0, pitch_max_deg=3.0)


@pytest.mark.parametrize("form", ["sparse", "condensed"])
def test_a_solved_step_word_for_word(form):
    mpc = LandingMPC(LandingMPCSettings(formulation=form), TAU, 12.0, 24.0, GAMMA)
    r = mpc.step(100, P, (0.0, 0.0), (P.theta_0, P.theta_0), 0.02)
    assert (r.ok, r.fallback, r.horizon) == (True, None, mpc.N)
    assert r.status in ("Solved", "AlmostSolved")
    assert r.u_rad == r.planned_u_rad[0] and r.elevator_deg == r.u_rad / DEG and r.planned_u_rad.shape == (mpc.N,)
    assert r.solve_ms > 0.0 and r.step_ms >= r.solve_ms
    assert mpc.counters["solved"] == 1 and mpc.counters["fallbacks"] == 0


@pytest.mark.parametrize("form, change", [
    ("sparse", {"C_de_to_q": 1e-300, "C_theta_to_q": 1e10}),   # overflows in the one-step prediction
    ("condensed", {"C_q_to_q": 1e5}),                          # overflows within the plan's predictions
])
def test_an_overflowing_exit_raises_no_floating_point_warning(form, change):
    """The overflows of the 'prediction not finite' exits happen under np.errstate: no warning."""
    import warnings

    mpc = LandingMPC(LandingMPCSettings(formulation=form), TAU, 12.0, 24.0, GAMMA)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        r = mpc.step(100, dataclasses.replace(P, **change), (0.0, 0.0), (P.theta_0, P.theta_0), 0.02)
    assert r.status == "NonFiniteInput"


def test_condensed_predictions_that_overflow_over_the_plan_are_held():
    """z(k+1) is finite but the free response overflows within the plan (a violently unstable
    pitch mode): the condensed form's own exit, with the horizon."""
    mpc = LandingMPC(LandingMPCSettings(formulation="condensed"), TAU, 12.0, 24.0, GAMMA)
    r = mpc.step(100, dataclasses.replace(P, C_q_to_q=1e5), (0.0, 0.0), (P.theta_0, P.theta_0), 0.02)
    assert (r.ok, r.status, r.fallback, r.horizon) == (False, "NonFiniteInput", "prediction not finite", 100)
    assert r.u_rad == 0.02 and mpc.counters["invalid_inputs"] == mpc.counters["fallbacks"] == 1


@pytest.mark.parametrize("form", ["sparse", "condensed"])
def test_a_solved_but_non_finite_plan_is_held(monkeypatch, form):
    from harness.control import landing_mpc as L

    n = LandingMPCSettings().horizon
    monkeypatch.setattr(L.qp, "solve_qp", lambda P_, q, **kw: qp.QPResult(np.full(q.size, np.nan), "Solved", True,
                                                                           0.0, 7, 0.003))
    mpc = LandingMPC(LandingMPCSettings(formulation=form), TAU, 12.0, 24.0, GAMMA)
    r = mpc.step(100, P, (0.0, 0.0), (P.theta_0, P.theta_0), -0.01)
    assert (r.ok, r.status, r.fallback, r.horizon) == (False, "NonFiniteSolution", "non-finite plan", n)
    assert r.solve_ms == 3.0 and r.u_rad == -0.01
    assert mpc.counters["solver_failures"] == mpc.counters["fallbacks"] == 1


def test_time_to_go_schedule_weighs_theta_p_far_out_and_P_near_the_end():
    """``p_time_tgo_frac`` f: the P row's weight per plan frame is q_p / max(p_time_s, f T)^2
    on the row value P [deg s], i.e. q_p (theta_p / f)^2 where f T > p_time_s."""
    s = LandingMPCSettings(q_p=2.0, p_time_s=1.5, p_time_tgo_frac=0.25)
    mpc = LandingMPC(s, TAU, 12.0, 24.0, GAMMA)
    T = np.array([20.0, 6.0, 5.0, 1.0, -0.5])
    (w, a), *_ = mpc._stage_rows(TAU, T)
    assert np.allclose(w, 2.0 / np.array([5.0, 1.5, 1.5, 1.5, 1.5]) ** 2, rtol=1e-15)
    assert np.array_equal(a, np.array([1.0, 0, 0, 0]) / DEG)
    theta_p = 0.3 * DEG
    assert w[0] * (a[0] * T[0] * theta_p) ** 2 == pytest.approx(2.0 * (0.3 / 0.25) ** 2, rel=1e-12)
    times = mpc._times_to_go(P, 200)
    assert times[0] == pytest.approx(P.t_f - 201 * TAU) and np.allclose(np.diff(times), -TAU)
