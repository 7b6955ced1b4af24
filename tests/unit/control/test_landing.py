"""The landing controller, the flare and the MPC state after a missed frame."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from harness.control.landing_mpc import PITCH_SET, LandingMPC, LandingMPCSettings
from harness.control.mpc import transformed_state
from harness.estimation import estimator as E
from harness.estimation import model as M
from landing_model import DEG, TAU, GAMMA, P  # noqa: F401  (shared with other tests)



def test_prediction_matches_the_ltv_model():
    """The landing MPC's condensed prediction against stepping the model itself."""
    mpc = LandingMPC(LandingMPCSettings(horizon=60), TAU, 12.0, 24.0, GAMMA)
    k, u_prev = 150, 0.02
    x = np.array([-0.01, 0.004, 0.03, 0.02])            # the model state at k - 1
    U = 0.03 + 0.01 * np.sin(np.arange(60) / 7.0)
    xs = [x, M.step_state(x, u_prev, P, k - 1, TAU)]
    for i in range(60):
        xs.append(M.step_state(xs[-1], U[i], P, k + i, TAU))
    xs = np.array(xs)                                   # frames k - 1 .. k + 60
    f, S, e0 = mpc.predictions(P, transformed_state(P, TAU, k, xs[:2, 0], xs[:2, 2]), u_prev)
    z = f + np.einsum("jcn,n->jc", S, U - e0)
    for j in range(0, 60, 10):                          # z_j = x~(k + 1 + j)
        m = k + 1 + j
        assert abs(z[j, 0] / (P.t_f - (m - 1) * TAU) - xs[j + 2, 0]) < 1e-10
        assert abs(z[j, 1] + P.theta_0 - xs[j + 2, 2]) < 1e-10


def _plan_y1(mpc, k, tp, th, u_prev, plan):
    f, S, e0 = mpc.predictions(P, transformed_state(P, TAU, k, tp, th), u_prev)
    z = f[1:] + np.einsum("jcn,n->jc", S[1:], plan - e0)
    T = P.t_f - (k + np.arange(1, mpc.N + 1)) * TAU
    ok = T >= mpc.cfg.fov_min_tgo_s
    return (z[:, 0] / T - z[:, 1] - P.theta_0)[ok]


def test_fov_rows_keep_the_runway_beginning_in_the_image():
    """Far below the slope the tracking cost alone pitches the runway out of the image's
    bottom; with the field-of-view rows the plan keeps it in."""
    base = LandingMPCSettings(horizon=100, q_p=20.0, r_du=1.0, pitch_band=False, theta_v_band_deg=0.0,
                              fov_penalty=1e4, path_coeff_max=0.0)
    k, tp, th = 100, (2.0 * DEG, 2.0 * DEG), (P.theta_0, P.theta_0)
    free = LandingMPC(dataclasses.replace(base, fov=False), TAU, 12.0, 24.0, GAMMA)
    held = LandingMPC(base, TAU, 12.0, 24.0, GAMMA)
    r_free, r_held = free.step(k, P, tp, th, P.delta_0), held.step(k, P, tp, th, P.delta_0)
    assert r_free.ok and r_held.ok
    assert _plan_y1(free, k, tp, th, P.delta_0, r_free.planned_u_rad).min() < held.y1_min - 0.5 * DEG
    assert _plan_y1(held, k, tp, th, P.delta_0, r_held.planned_u_rad).min() >= held.y1_min - 1e-4 * DEG
    assert held.counters["fov_violations"] == 0


def test_state_after_a_missed_frame_is_propagated_not_stale():
    """A dropout at k - 1: the state comes from (k - 3, k - 2) through the model, not from
    frames (k - 2, k) taken for (k - 1, k). Fails on the code before the fix."""
    k = 200
    u = np.array([0.02 + 0.005 * math.sin(j / 5.0) for j in range(k + 1)])
    states = {150: np.array([-0.004, 0.002, 0.03, 0.01])}
    for j in range(150, k):
        states[j + 1] = M.step_state(states[j], u[j], P, j, TAU)
    est = E.standalone("quantized", TAU)
    for j in range(150, k + 1):
        if j == k - 1:
            continue                                    # not seen
        y = np.array([states[j][0] - states[j][2], states[j][2], 1.0])
        est._store.append(j, y, y, None)
    est._u[:k] = u[:k]
    frames = est.frames
    estimate = E.Estimate(k=k, ok=True, params=P, y_hat=est.Y[-2:], y_hat_frames=(int(frames[-2]), int(frames[-1])),
                          cost=0.0, iterations=0, status=(), a_step_ms=0.0, y_step_ms=0.0, source=est)
    (tp_a, tp_b), (th_a, th_b), how = estimate.state_outputs(0)
    assert how == "propagated"
    assert tp_a == pytest.approx(states[k - 1][0], abs=1e-9) and th_a == pytest.approx(states[k - 1][2], abs=1e-9)
    assert tp_b == pytest.approx(states[k][0], abs=1e-9) and th_b == pytest.approx(states[k][2], abs=1e-9)
    stale = est.Y[-2, 0] + est.Y[-2, 1]                 # what frame k - 2 said, taken for k - 1
    assert abs(stale - states[k - 1][0]) > 1e-6
    # with both frames seen the paper's state stands
    consecutive = dataclasses.replace(estimate, y_hat_frames=(k - 1, k))
    assert consecutive.state_outputs(0)[2] == "estimated"


def test_sparse_and_condensed_problems_have_the_same_minimizer():
    """The sparse QP (states as variables, the model as equality rows) against the condensed
    one (states eliminated), independent builds of one problem: at tight solver tolerances
    their plans agree to 1e-4 deg (at the default tolerances the soft rows' flat optimum lets
    them differ by up to about 0.2 deg)."""
    from harness.control import qp

    tight = qp.default_settings(tol_gap_abs=1e-12, tol_gap_rel=1e-12, tol_feas=1e-12, max_iter=400)
    rng = np.random.default_rng(1)
    for _ in range(5):
        k = int(rng.integers(150, 380))
        tp = tuple(np.radians(rng.uniform(-2, 2, 2)))
        th = tuple(P.theta_0 + np.radians(rng.uniform(-4, 4, 2)))
        u = math.radians(rng.uniform(-5, 5))
        plans = []
        for form in ("sparse", "condensed"):
            r = LandingMPC(LandingMPCSettings(formulation=form), TAU, 12.0, 24.0, GAMMA, settings=tight).step(
                k, P, tp, th, u)
            assert r.ok, r.status
            plans.append(r.planned_u_rad)
        assert np.abs(plans[0] - plans[1]).max() < 1e-4 * DEG


def test_implausible_path_coefficients_are_clipped_replaced_or_held():
    """The parameter guard's three fallbacks, on an estimate whose flight-path coefficients
    went negative (as they do under closed-loop identification far out)."""
    bad = dataclasses.replace(P, C_v_to_v=-2.8, C_theta_to_v=-2.6, theta_0=-0.037)
    airframe = dataclasses.replace(P, C_v_to_v=1.3, C_theta_to_v=1.7)

    def guard(fallback, *estimates):
        mpc = LandingMPC(LandingMPCSettings(path_fallback=fallback), TAU, 12.0, 24.0, GAMMA, prior=airframe)
        return [mpc._plausible(p) for p in estimates], mpc.counters["param_clipped"]

    (clipped,), n = guard("clip", bad)
    assert (clipped.C_v_to_v, clipped.C_theta_to_v, n) == (0.3, 0.3, 1)
    assert clipped.theta_0 == 10.0 * DEG                    # b / 0.3 = 0.32 rad, clipped to the band
    (replaced,), _ = guard("airframe", bad)
    assert (replaced.C_v_to_v, replaced.C_theta_to_v) == (1.3, 1.7)
    assert abs(replaced.theta_0 - (-2.6 * -0.037) / 1.7) < 1e-15   # the identified offset b kept
    good = dataclasses.replace(P, C_v_to_v=1.5, C_theta_to_v=1.9, theta_0=0.02, C_de_to_q=-10.0)
    (first, held, fresh), n = guard("hold", good, bad, P)
    assert first == good and fresh == P and n == 1
    assert (held.C_v_to_v, held.C_theta_to_v, held.theta_0) == (1.5, 1.9, 0.02)   # the last plausible triple
    assert held.C_de_to_q == P.C_de_to_q and held.t_f == bad.t_f       # the rest stays the current estimate
    (first_bad,), _ = guard("hold", bad)                   # nothing plausible yet: the airframe's triple
    assert (first_bad.C_v_to_v, first_bad.C_theta_to_v, first_bad.theta_0) == (1.3, 1.7, P.theta_0)
    wild = dataclasses.replace(P, theta_0=0.5)              # coefficients fine, theta_0 off the band
    (kept, held2), _ = guard("hold", good, wild)
    assert held2.theta_0 == 0.02


@pytest.mark.parametrize("end", ["low", "high"])
def test_the_plausible_band_includes_its_ends(end):
    """An estimate exactly on the band's ends (coefficients and theta_0) is plausible: it is
    used and becomes the held triple."""
    s = LandingMPCSettings(path_fallback="hold")
    coeff = s.path_coeff_min if end == "low" else s.path_coeff_max
    theta_0 = (s.theta0_min_deg if end == "low" else s.theta0_max_deg) * DEG
    edge = dataclasses.replace(P, C_v_to_v=coeff, C_theta_to_v=coeff, theta_0=theta_0)
    mpc = LandingMPC(s, TAU, 12.0, 24.0, GAMMA, prior=P)
    assert mpc._plausible(edge) == edge
    assert mpc.held_path == (coeff, coeff, theta_0) and mpc.counters["param_clipped"] == 0


def test_hold_all_keeps_the_whole_latest_plausible_estimate():
    """``path_fallback: hold_all``: an implausible path triple replaces every parameter but t_f
    by the latest plausible estimate's (the airframe's model until one was plausible)."""
    airframe = dataclasses.replace(P, C_v_to_v=1.3, C_theta_to_v=1.7, C_de_to_q=-8.0)
    mpc = LandingMPC(LandingMPCSettings(path_fallback="hold_all"), TAU, 12.0, 24.0, GAMMA, prior=airframe)
    bad = dataclasses.replace(P, C_v_to_v=-2.8, C_theta_to_v=-2.6, C_de_to_q=-30.0, delta_0=0.2, t_f=7.5)
    assert mpc._plausible(bad) == dataclasses.replace(airframe, t_f=7.5)
    good = dataclasses.replace(P, C_v_to_v=1.5, C_theta_to_v=1.9, C_de_to_q=-10.0)
    assert mpc._plausible(good) == good and mpc.held_params == good
    assert mpc._plausible(bad) == dataclasses.replace(good, t_f=7.5)
    assert mpc.counters["param_clipped"] == 2


@pytest.mark.parametrize("name", ["C_theta_to_q", "C_q_to_q", "C_de_to_q"])
def test_pitch_guard_holds_the_pitch_set_of_the_latest_fit_with_negative_coefficients(name):
    """``pitch_guard``: a fit with a pitch coefficient >= 0 plans on the pitch set
    (C_v_to_q, C_theta_to_q, C_q_to_q, C_de_to_q, delta_0) of the latest fit that had all three
    negative, the airframe's until one had; its path parameters and t_f stay its own; 0 counts
    as implausible; off, nothing is replaced."""
    airframe = dataclasses.replace(P, C_v_to_q=11.0, C_theta_to_q=-15.0, C_q_to_q=-4.0, C_de_to_q=-8.0,
                                   delta_0=0.01)
    mpc = LandingMPC(LandingMPCSettings(pitch_guard=True), TAU, 12.0, 24.0, GAMMA, prior=airframe)
    bad = dataclasses.replace(P, C_v_to_q=3.0, C_theta_to_q=-9.0, C_q_to_q=-2.0, C_de_to_q=-7.0,
                              delta_0=0.05, C_v_to_v=1.1, t_f=7.5)
    bad = dataclasses.replace(bad, **{name: 0.0})
    first = mpc._pitch_plausible(bad)
    assert first == dataclasses.replace(bad, **{n: getattr(airframe, n) for n in PITCH_SET})
    good = dataclasses.replace(P, C_v_to_q=14.0, C_theta_to_q=-1e-9, C_q_to_q=-3.0, C_de_to_q=-9.0, delta_0=0.02)
    assert mpc._pitch_plausible(good) == good and mpc.held_pitch == good
    again = mpc._pitch_plausible(dataclasses.replace(bad, **{name: 2.0}))
    assert again == dataclasses.replace(bad, **{n: getattr(good, n) for n in PITCH_SET})   # name is in the set
    assert again.C_v_to_v == 1.1 and again.t_f == 7.5
    assert mpc.counters["pitch_held"] == 2
    off = LandingMPC(LandingMPCSettings(), TAU, 12.0, 24.0, GAMMA, prior=airframe)
    assert off.pitch_prior is None
    r = off.step(200, dataclasses.replace(bad, **{name: 2.0}), (0.5 * DEG, 0.4 * DEG), (P.theta_0, P.theta_0), 0.03)
    assert off.counters["pitch_held"] == 0 and r.ok


def test_pitch_guard_in_step_plans_on_the_held_set():
    """Through :meth:`LandingMPC.step`: a fit with the wrong elevator sign plans exactly as the
    same fit with the airframe's pitch set does."""
    airframe = dataclasses.replace(P, C_de_to_q=-8.0, C_theta_to_q=-15.0)
    wrong = dataclasses.replace(P, C_de_to_q=9.0)
    args = (200, (0.5 * DEG, 0.4 * DEG), (P.theta_0, P.theta_0 + 0.1 * DEG), 0.03)
    guarded = LandingMPC(LandingMPCSettings(pitch_guard=True), TAU, 12.0, 24.0, GAMMA, prior=airframe)
    fixed = LandingMPC(LandingMPCSettings(), TAU, 12.0, 24.0, GAMMA, prior=airframe)
    r = guarded.step(*args[:1], wrong, *args[1:])
    want = fixed.step(*args[:1], dataclasses.replace(wrong, **{n: getattr(airframe, n) for n in PITCH_SET}),
                      *args[1:])
    assert r.ok and np.array_equal(r.planned_u_rad, want.planned_u_rad)
    raw = LandingMPC(LandingMPCSettings(), TAU, 12.0, 24.0, GAMMA, prior=airframe).step(*args[:1], wrong, *args[1:])
    assert np.abs(raw.planned_u_rad - r.planned_u_rad).max() > 0.1 * DEG
