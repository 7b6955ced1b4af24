"""A model and random least-squares problems for the model's tests."""

import numpy as np
from harness.estimation import model as M
from harness.config import ModelParams


TAU = 0.02


#: plausible c172p values at 36 m/s (see scripts/identify_linear_model.py)
PARAMS = ModelParams(t_f=8.2, C_v_to_v=1.5, C_v_to_q=12.0, C_theta_to_v=1.5, theta_0=0.02,
                     C_theta_to_q=-12.0, C_q_to_q=-4.0, C_de_to_q=-13.0, delta_0=-0.03,
                     C_w=720.0)


def _random_problem(seed, n=40, missing=(7, 20, 21)):
    rng = np.random.default_rng(seed)
    frames = np.array([k for k in range(n) if k not in missing])
    Y = np.column_stack([rng.normal(0, 0.05, frames.size), rng.normal(0, 0.05, frames.size),
                         rng.uniform(80, 120, frames.size)])
    u = rng.normal(0, 0.05, n)
    a = PARAMS.as_array() * (1 + 0.2 * rng.standard_normal(10))
    a[M.I_TF] = 8.0 + rng.uniform(0, 1)
    return a, Y, M.build_layout(frames), u
