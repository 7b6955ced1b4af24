"""The model, slope and frame period the landing MPC's tests share."""

from __future__ import annotations

import math
from harness.config import ModelParams


DEG = math.pi / 180.0


TAU = 0.02


GAMMA = -math.atan(1 / 9)


P = ModelParams(t_f=8.1, C_v_to_v=1.47, C_v_to_q=15.4, C_theta_to_v=1.82, theta_0=0.033,
                C_theta_to_q=-18.0, C_q_to_q=-3.5, C_de_to_q=-9.5, delta_0=0.027, C_w=720.0)
