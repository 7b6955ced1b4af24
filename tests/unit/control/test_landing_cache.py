"""The landing MPC keeps its model's terms (the powers of A, the input map, the condensed
Hessian) while the model stays the same, as it does for several frames when the estimator runs
on its own clock. Kept or computed afresh, every plan must be the same to the last bit."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from harness.config import ModelParams
from harness.control.landing_mpc import LandingMPC, LandingMPCSettings

DEG = math.pi / 180.0
TAU = 0.02
GAMMA = -math.atan(1 / 9)
P1 = ModelParams(t_f=8.1, C_v_to_v=1.47, C_v_to_q=15.4, C_theta_to_v=1.82, theta_0=0.033,
                 C_theta_to_q=-18.0, C_q_to_q=-3.5, C_de_to_q=-9.5, delta_0=0.027, C_w=720.0)
P2 = dataclasses.replace(P1, C_v_to_v=1.6, C_de_to_q=-10.2)


def _sequence():
    """(k, params, theta_p, theta, u_prev): the model held for 3 frames, changed, held, back."""
    rng = np.random.default_rng(7)
    out = []
    for i, params in enumerate([P1, P1, P1, P2, P2, P1, P1]):
        k = 100 + i
        tp = (0.4 + 0.1 * rng.standard_normal(2)) * DEG
        th = (params.theta_0 + (1.0 + 0.3 * rng.standard_normal(2)) * DEG)
        out.append((k, params, tp, th, 0.02 + 0.005 * rng.standard_normal()))
    return out


@pytest.mark.parametrize("settings", [
    dict(formulation="condensed"),
    dict(formulation="condensed", move_block_frames=10, soft_row_frames=3),
    dict(formulation="condensed", p_time_tgo_frac=0.3, r_u=1.0),
    dict(formulation="sparse", move_block_frames=10, soft_row_frames=3),
])
def test_kept_model_terms_give_the_same_plans_bit_for_bit(settings):
    cfg = LandingMPCSettings(horizon=60, kalman_theta_noise_deg=0.0, **settings)
    kept = LandingMPC(cfg, TAU, 12.0, 24.0, GAMMA)
    fresh = LandingMPC(cfg, TAU, 12.0, 24.0, GAMMA)
    hits = 0
    for k, params, tp, th, u_prev in _sequence():
        hits += kept._terms is not None and kept._terms[0][0] == _a_bytes(kept, params)
        fresh._terms = fresh._hessian = None       # everything computed afresh
        a = kept.step(k, params, tp, th, u_prev)
        b = fresh.step(k, params, tp, th, u_prev)
        assert a.ok and b.ok
        assert a.u_rad == b.u_rad and np.array_equal(a.planned_u_rad, b.planned_u_rad)
    if settings["formulation"] == "condensed":
        assert hits == 4          # frames 2, 3, 5 and 7 reuse the terms of the frame before


def _a_bytes(mpc, params):
    from harness.control.mpc import lti_matrices

    return lti_matrices(params, mpc.tau)[0].tobytes()


def test_a_changed_model_is_never_planned_on_with_the_old_terms():
    cfg = LandingMPCSettings(horizon=60, kalman_theta_noise_deg=0.0, formulation="condensed")
    mpc = LandingMPC(cfg, TAU, 12.0, 24.0, GAMMA)
    x0 = np.array([0.01, 0.002, 0.011, 0.001])
    _, S1, _ = mpc.predictions(P1, x0, 0.02)
    _, S2, _ = mpc.predictions(P2, x0, 0.02)
    _, S2_fresh, _ = LandingMPC(cfg, TAU, 12.0, 24.0, GAMMA).predictions(P2, x0, 0.02)
    assert not np.array_equal(S1, S2)
    assert np.array_equal(S2, S2_fresh)
