"""The landing MPC's two smoothing options: the low-passed model
(``param_smoothing_s``) and the state from a local quadratic
(``state_smoothing_frames``), against independent computations."""

from __future__ import annotations

import dataclasses
from types import SimpleNamespace

import numpy as np
import pytest

from harness.control.landing_mpc import LandingMPC, LandingMPCController, LandingMPCSettings, OutputHistory
from harness.errors import ConfigError

from landing_model import DEG, GAMMA, P, TAU  # noqa: F401  (the shared model and frame period)


def test_param_smoothing_is_a_first_order_low_pass_with_the_latest_t_f():
    T = 1.0
    mpc = LandingMPC(LandingMPCSettings(param_smoothing_s=T), TAU, 12.0, 24.0, GAMMA)
    other = dataclasses.replace(P, t_f=7.9, C_v_to_v=1.2, C_theta_to_q=-14.0, C_de_to_q=-8.0)
    assert mpc._smoothed(P) == P                                # the first estimate as it is
    out = mpc._smoothed(other)
    alpha = TAU / (T + TAU)
    for key in ("C_v_to_v", "C_theta_to_q", "C_de_to_q", "C_q_to_q"):
        expect = getattr(P, key) + alpha * (getattr(other, key) - getattr(P, key))
        assert getattr(out, key) == pytest.approx(expect, rel=1e-12)
    assert out.t_f == 7.9
    # a constant estimate: the filter converges to it geometrically, (1 - alpha)^n off
    for _ in range(200):
        out = mpc._smoothed(other)
    gap0 = P.C_v_to_v - other.C_v_to_v
    assert out.C_v_to_v - other.C_v_to_v == pytest.approx(gap0 * (1 - alpha) ** 201, rel=1e-9)


def test_param_smoothing_off_plans_on_the_estimate_itself():
    on = LandingMPC(LandingMPCSettings(param_smoothing_s=2.0), TAU, 12.0, 24.0, GAMMA)
    off = LandingMPC(LandingMPCSettings(), TAU, 12.0, 24.0, GAMMA)
    other = dataclasses.replace(P, C_theta_to_q=-12.0)
    state = (200, (0.5 * DEG, 0.4 * DEG), (P.theta_0, P.theta_0 + 0.2 * DEG), 0.03)
    for mpc in (on, off):
        mpc.step(state[0], P, state[1], state[2], state[3])
    r_on = on.step(state[0], other, state[1], state[2], state[3])
    r_off = off.step(state[0], other, state[1], state[2], state[3])
    fresh = LandingMPC(LandingMPCSettings(), TAU, 12.0, 24.0, GAMMA).step(state[0], other, state[1], state[2], state[3])
    assert np.array_equal(r_off.planned_u_rad, fresh.planned_u_rad)
    assert np.abs(r_on.planned_u_rad - r_off.planned_u_rad).max() > 1e-4 * DEG


def test_output_history_is_exact_for_a_quadratic_and_needs_m_consecutive_frames():
    h = OutputHistory(6)
    tp = lambda j: 0.01 + 2e-4 * j - 3e-6 * j * j       # noqa: E731
    th = lambda j: -0.02 + 1e-4 * j + 5e-6 * j * j      # noqa: E731
    for j in range(100, 105):
        h.add(j, tp(j), th(j))
        assert h.smoothed(j) is None                      # fewer than 6 frames
    h.add(105, tp(105), th(105))
    (a, b), (c, d) = h.smoothed(105)
    assert (a, b) == pytest.approx((tp(104), tp(105)), abs=1e-13)
    assert (c, d) == pytest.approx((th(104), th(105)), abs=1e-13)
    assert h.smoothed(106) is None                        # not the latest frame
    h.add(107, tp(107), th(107))                          # frame 106 missing: start over
    assert h.smoothed(107) is None and len(h.k) == 1


def test_output_history_matches_polyfit_and_cuts_the_rate_noise():
    rng = np.random.default_rng(3)
    M, sigma = 8, 0.1 * DEG
    h = OutputHistory(M)
    raw, fit = [], []
    y = sigma * rng.standard_normal((400, 2))
    for j in range(400):
        h.add(j, y[j, 0], y[j, 1])
        s = h.smoothed(j)
        if s is None:
            continue
        c = np.polyfit(np.arange(-M + 1, 1), y[j - M + 1 : j + 1, 1], 2)
        assert s[1] == pytest.approx((np.polyval(c, -1), np.polyval(c, 0)), abs=1e-14)
        raw.append((y[j, 1] - y[j - 1, 1]) / TAU)
        fit.append((s[1][1] - s[1][0]) / TAU)
    # the endpoint slope of a quadratic through 8 points has 0.345 of a one-frame
    # difference's noise (from the fit's hat matrix); 393 frames pin the ratio to about +-10 %
    ratio = np.std(fit) / np.std(raw)
    assert 0.28 < ratio < 0.42


def test_controller_smooths_only_estimated_consecutive_states():
    ctx = SimpleNamespace(frame_period_s=TAU, elevator_limit_deg=12.0, camera=SimpleNamespace(vfov_deg=24.0),
                          glide_slope=SimpleNamespace(gamma_r_rad=GAMMA), aircraft=SimpleNamespace(linear_model=P))
    c = LandingMPCController(state_smoothing_frames=4, kalman_theta_noise_deg=0.0)
    c.reset(ctx)
    seen = []
    for j in range(10, 16):
        seen.append(c._state(j, (0.0, 0.001 * j), (0.0, 0.002 * j), "estimated"))
    assert seen[2] == ((0.0, 0.012), (0.0, 0.024))       # 3 frames: as given, counted
    assert seen[5][0] == pytest.approx((0.014, 0.015), abs=1e-14)   # a line: exact
    assert c.counters()["mpc_state_unsmoothed"] == 3
    assert c._state(16, (1.0, 2.0), (3.0, 4.0), "propagated") == ((1.0, 2.0), (3.0, 4.0))
    assert c._history.k == []                             # a propagated state starts over


@pytest.mark.parametrize("frames", [1, 2, 3])
def test_state_smoothing_needs_at_least_four_frames(frames):
    with pytest.raises(ConfigError, match="must be 0 .off. or at least 4"):
        LandingMPCSettings(state_smoothing_frames=frames, kalman_theta_noise_deg=0.0)
