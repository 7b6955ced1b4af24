"""The model, state and history the paper MPC's tests share."""

from __future__ import annotations

import math
import numpy as np
from harness.config import ModelParams


DEG = math.pi / 180.0


LIMIT_DEG = 12.0


TAU = 0.02


PARAMS = ModelParams(
    t_f=8.1,
    C_v_to_v=1.5,
    C_v_to_q=12.0,
    C_theta_to_v=1.5,
    theta_0=0.0,
    C_theta_to_q=-12.0,
    C_q_to_q=-4.0,
    C_de_to_q=-13.0,
    delta_0=-0.03,
    C_w=720.0,
)


def ltv_step(p: ModelParams, x, u, k):
    """One Euler step of the original LTV model from frame k (u in rad)."""
    tp, tv, th, q = x
    T = p.t_f - k * TAU
    return np.array(
        [
            tp + TAU * (tp - tv) / T,
            tv + TAU * (-p.C_v_to_v * tv + p.C_theta_to_v * (th - p.theta_0)),
            th + TAU * q,
            q + TAU * (p.C_v_to_q * tv + p.C_theta_to_q * th + p.C_q_to_q * q
                       + p.C_de_to_q * (u - p.delta_0)),
        ]
    )


def history(p, x_km1, u_prev, k):
    """Full states at k-1 and k, and the (theta_p, theta) pairs the MPC sees."""
    x_k = ltv_step(p, x_km1, u_prev, k - 1)
    return x_k, (x_km1[0], x_k[0]), (x_km1[2], x_k[2])


def simulate(p, x_k, inputs, k):
    """States x(k), ..., x(k+len(inputs)) of the LTV model."""
    xs = [np.asarray(x_k, float)]
    for i, u in enumerate(inputs):
        xs.append(ltv_step(p, xs[-1], u, k + i))
    return np.array(xs)


X_PERTURBED = np.array([1.0 * DEG, 0.5 * DEG, 2.0 * DEG, 0.0])


U_PREV = -0.03


K = 100
