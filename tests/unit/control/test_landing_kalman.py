"""The landing MPC's Kalman state filter (``kalman_theta_noise_deg``), against
stepping the paper's model itself (:func:`harness.estimation.model.step_state`)."""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest

from harness.control.landing_mpc import LandingMPC, LandingMPCController, LandingMPCSettings, OutputKalman
from harness.control.mpc import lti_matrices
from harness.errors import ConfigError
from harness.estimation import model as M
from harness.interfaces import Interval

from landing_model import DEG, GAMMA, P, TAU  # noqa: F401  (the shared model and frame period)


def _flight(n: int, k0: int = 100, seed: int = 0):
    """Frames k0 .. k0 + n - 1 of the model under a varying elevator: (theta_p, theta, u),
    ``u[i]`` held over frame ``k0 + i -> k0 + i + 1``."""
    rng = np.random.default_rng(seed)
    u = P.delta_0 + 0.02 * np.sin(np.arange(n) / 9.0) + 0.01 * rng.standard_normal(n)
    x = np.array([0.004, 0.002, P.theta_0 + 0.01, 0.0])
    xs = [x]
    for i in range(n - 1):
        xs.append(M.step_state(xs[-1], u[i], P, k0 + i, TAU))
    xs = np.array(xs)
    return xs[:, 0], xs[:, 2], u


def _filter(kf, k, tp, th, u_prev, sd):
    """One update with frame k's measurement (tp[1], th[1]) of noise sd (None: predict)."""
    A, B, e0 = lti_matrices(P, TAU)
    return kf.update(k, P, A, B, e0, u_prev, tp, th, None if sd is None else ((tp[1], th[1]), sd))


def test_prediction_alone_follows_the_model_exactly():
    """Started on the true outputs, with no measurement after that, the filter's outputs are
    the model's own trajectory: the propagation and its input timing (u(k-2)) are right."""
    k0, n = 100, 120
    tp, th, u = _flight(n, k0)
    kf = OutputKalman(TAU, 1e-5 * DEG, 0.05 * DEG)
    assert _filter(kf, k0 + 1, tp[0:2], th[0:2], u[0], (1e-4, 1e-4)) is None     # the start
    for i in range(2, n):
        out = _filter(kf, k0 + i, (np.nan, np.nan), (np.nan, np.nan), u[i - 1], None)
        assert out[0] == pytest.approx((tp[i - 1], tp[i]), abs=1e-11)
        assert out[1] == pytest.approx((th[i - 1], th[i]), abs=1e-11)


def test_filter_cuts_the_pitch_rate_noise_of_interval_estimates():
    """Estimates anywhere in 0.15-deg intervals: the filtered pitch rate's error is well below
    a one-frame difference's (the raw difference's error is 0.15 deg sqrt(2/12) / tau, 3.1 deg/s)."""
    k0, n, w = 20, 370, 0.15 * DEG
    tp, th, u = _flight(n, k0, seed=1)
    rng = np.random.default_rng(2)
    tp_m = tp + w * (rng.random(n) - 0.5)
    th_m = th + w * (rng.random(n) - 0.5)
    kf = OutputKalman(TAU, 5e-4 * DEG, 0.02 * DEG)
    sd = (2 * w / math.sqrt(12), w / math.sqrt(12))
    raw, filt = [], []
    for i in range(1, n):
        out = _filter(kf, k0 + i, tp_m[i - 1:i + 1], th_m[i - 1:i + 1], u[i - 1], sd)
        if out is None or i < 60:       # after the start's transient
            continue
        q_true = (th[i] - th[i - 1]) / TAU
        raw.append((th_m[i] - th_m[i - 1]) / TAU - q_true)
        filt.append((out[1][1] - out[1][0]) / TAU - q_true)
    rms = lambda e: math.sqrt(np.mean(np.square(e))) / DEG    # noqa: E731
    assert 2.8 < rms(raw) < 3.4
    assert rms(filt) < 0.3 * rms(raw)


def test_a_frame_not_stepped_restarts_the_filter_and_is_counted():
    mpc = LandingMPC(LandingMPCSettings(kalman_theta_noise_deg=0.05), TAU, 12.0, 24.0, GAMMA)
    tp, th = (0.5 * DEG, 0.4 * DEG), (P.theta_0, P.theta_0 + 0.1 * DEG)
    sd = (0.05 * DEG, 0.03 * DEG)
    for k in (200, 201, 202, 205):                  # 203 and 204 not stepped
        assert mpc.step(k, P, tp, th, P.delta_0, measured=((tp[1], th[1]), sd)).ok
    assert mpc.counters["kalman_restarts"] == 2      # the first frame and frame 205
    assert mpc.kalman.k == 205


def test_filter_off_plans_on_the_estimate_and_on_restarts_too():
    """On a (re)start the plan is the unfiltered one's, bit for bit."""
    on = LandingMPC(LandingMPCSettings(kalman_theta_noise_deg=0.05), TAU, 12.0, 24.0, GAMMA)
    off = LandingMPC(LandingMPCSettings(kalman_theta_noise_deg=0.0), TAU, 12.0, 24.0, GAMMA)
    args = (200, P, (0.5 * DEG, 0.4 * DEG), (P.theta_0, P.theta_0 + 0.2 * DEG), 0.03)
    r_on, r_off = on.step(*args, measured=((0.4 * DEG, P.theta_0), (1e-3, 1e-3))), off.step(*args)
    assert np.array_equal(r_on.planned_u_rad, r_off.planned_u_rad)
    assert off.kalman is None and off.counters["kalman_restarts"] == 0


def test_the_measurement_is_the_intervals_centre_not_the_estimate():
    """Two filters on the same estimates but different measured centres part ways; equal
    centres give equal outputs whatever the estimates after the start."""
    k0, n = 100, 40
    tp, th, u = _flight(n, k0)
    A, B, e0 = lti_matrices(P, TAU)
    a, b, c = (OutputKalman(TAU, 5e-4 * DEG, 0.05 * DEG) for _ in range(3))
    sd = (0.05 * DEG, 0.03 * DEG)
    for i in range(1, n):
        est = (tp[i - 1:i + 1], th[i - 1:i + 1])
        wrong = (tp[i - 1:i + 1] + 0.3 * DEG, th[i - 1:i + 1] - 0.3 * DEG)   # a poor estimate
        ra = a.update(k0 + i, P, A, B, e0, u[i - 1], *est, ((tp[i], th[i]), sd))
        rb = b.update(k0 + i, P, A, B, e0, u[i - 1], *(est if i == 1 else wrong), ((tp[i], th[i]), sd))
        rc = c.update(k0 + i, P, A, B, e0, u[i - 1], *est, ((tp[i] + 0.2 * DEG, th[i]), sd))
    assert ra == rb
    assert abs(rc[0][1] - ra[0][1]) > 0.05 * DEG


def test_controller_passes_the_interval_centres_and_widths():
    ctx = SimpleNamespace(frame_period_s=TAU, elevator_limit_deg=12.0, camera=SimpleNamespace(vfov_deg=24.0),
                          glide_slope=SimpleNamespace(gamma_r_rad=GAMMA), aircraft=SimpleNamespace(linear_model=P))
    c = LandingMPCController(kalman_theta_noise_deg=0.05)
    c.reset(ctx)
    m = {"y1": Interval(-0.010, -0.007), "y2": Interval(0.020, 0.024), "z": Interval(10.0, 11.0)}
    centre, sd = c._step_options(SimpleNamespace(measurement=m))["measured"]
    assert centre == pytest.approx((-0.0085 + 0.022, 0.022), rel=1e-12)
    assert sd == pytest.approx((0.007 / math.sqrt(12), 0.004 / math.sqrt(12)), rel=1e-12)
    assert c._step_options(SimpleNamespace(measurement=None)) == {"measured": None}
    plain = LandingMPCController(kalman_theta_noise_deg=0.0)
    plain.reset(ctx)
    assert plain._step_options(SimpleNamespace(measurement=m)) == {}


def test_one_state_filter_at_a_time():
    # the filter is on by default: smoothing alone names the key that turns it off
    with pytest.raises(ConfigError, match=r"state_smoothing_frames: 8 needs kalman_theta_noise_deg: 0"):
        LandingMPCSettings(state_smoothing_frames=8)
    assert LandingMPCSettings(state_smoothing_frames=8, kalman_theta_noise_deg=0.0).state_smoothing_frames == 8


def test_a_path_bias_state_removes_the_drift_of_a_wrong_path_model():
    """The filter's model has the wrong flight-path offset (theta_0 off by 0.5 deg: theta_v's
    equilibrium off, as with held path coefficients in another wind). The four-state filter
    trusts its theta_p model and its theta_p and theta_v drift off; with the bias state
    (``kalman_path_bias_deg``) both stay close."""
    import dataclasses

    k0, n, w = 20, 370, 0.1 * DEG
    tp, th, u = _flight(n, k0, seed=4)
    rng = np.random.default_rng(5)
    tp_m = tp + w * (rng.random(n) - 0.5)
    th_m = th + w * (rng.random(n) - 0.5)
    wrong = dataclasses.replace(P, theta_0=P.theta_0 + 0.5 * DEG)
    A, B, e0 = lti_matrices(wrong, TAU)
    sd = (2 * w / math.sqrt(12), w / math.sqrt(12))
    errs = {}
    for bias_deg in (0.0, 0.5):
        kf = OutputKalman(TAU, 5e-4 * DEG, 0.05 * DEG, bias_deg * DEG)
        e_tp, e_tv = [], []
        for i in range(1, n):
            out = kf.update(k0 + i, wrong, A, B, e0, u[i - 1], tp_m[i - 1:i + 1], th_m[i - 1:i + 1],
                            ((tp_m[i], th_m[i]), sd))
            if out is None or i < 150:
                continue
            T1, T2 = wrong.t_f - (k0 + i - 1) * TAU, wrong.t_f - (k0 + i - 2) * TAU
            tv = lambda a, b: (T2 * a - T1 * b) / TAU          # noqa: E731  theta_v(k-1) from P
            e_tp.append(out[0][1] - tp[i])
            e_tv.append(tv(*out[0]) - tv(tp[i - 1], tp[i]))
        errs[bias_deg] = (abs(np.mean(e_tp)) / DEG, math.sqrt(np.mean(np.square(e_tv))) / DEG)
    assert errs[0.0][0] > 0.01                                    # a real drift without the state
    assert errs[0.5][0] < 0.3 * errs[0.0][0] and errs[0.5][1] < 0.5 * errs[0.0][1]


def test_the_filter_and_its_bias_state_are_on_by_default_and_off_at_zero():
    assert OutputKalman(TAU, 1e-5, 1e-4).n == 4 and OutputKalman(TAU, 1e-5, 1e-4, 1e-3).n == 5
    mpc = LandingMPC(LandingMPCSettings(), TAU, 12.0, 24.0, GAMMA)
    assert mpc.kalman.n == 5 and mpc.kalman.bias_var == pytest.approx((1.0 * DEG) ** 2, rel=1e-12)
    assert mpc.kalman.Q[3, 3] == pytest.approx((0.05 * DEG) ** 2, rel=1e-12)
    assert LandingMPC(LandingMPCSettings(kalman_path_bias_deg=0.0), TAU, 12.0, 24.0, GAMMA).kalman.n == 4
    assert LandingMPC(LandingMPCSettings(kalman_theta_noise_deg=0.0), TAU, 12.0, 24.0, GAMMA).kalman is None
