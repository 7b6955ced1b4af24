"""Poses of the camera ahead of the CG for the reference point's tests."""

import math
import numpy as np
from harness.config import GlideSlopeConfig, PlantState, Pose


GAMMA = GlideSlopeConfig().gamma_r_rad


LEVER = 1.9


def state_at(px, py, pz, theta, roll=0.0, yaw=0.0, lever=LEVER):
    fwd = np.array([math.cos(theta) * math.cos(yaw), math.cos(theta) * math.sin(yaw), math.sin(theta)])
    cam = np.array([px, py, pz]) + lever * fwd
    return PlantState(t_s=0.0, px_m=px, pz_m=pz, vx_mps=30.0, vz_mps=-3.0, theta_rad=theta, q_radps=0.0,
                      airspeed_mps=36.0, alpha_rad=0.0,
                      camera=Pose(*cam, roll, theta, yaw), py_m=py, roll_rad=roll, yaw_rad=yaw)
