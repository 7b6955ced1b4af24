"""Synthetic flights through the model for the estimator's tests."""

from __future__ import annotations

import math
import numpy as np
import harness.estimation.estimator as E
from harness.estimation import model as M
from harness.config import ModelParams, WindConfig
from harness.scenario.sections import Scenario
from harness.vision.measurement import OutputIntervals, OutputTruth
from harness.flight.runner import context_for
from harness.plants.linear import LinearPlant, focal_length_px


#: plausible c172p values at 36 m/s (t_f and C_w are set by the scenario)
DYN = ModelParams(t_f=1.0, C_v_to_v=1.5, C_v_to_q=12.0, C_theta_to_v=1.5, theta_0=0.0,
                  C_theta_to_q=-12.0, C_q_to_q=-4.0, C_de_to_q=-13.0, delta_0=-0.03, C_w=1.0)


def make_data(T_s=7.0, seed=0, drop=0.0):
    sc = Scenario(wind=WindConfig(headwind_mps=5.0))
    plant = LinearPlant(DYN)
    plant.reset(context_for(sc))
    tau = sc.frame_period_s
    n = int(round(T_s / tau))
    xs, us = [plant.x], []
    for k in range(n - 1):
        t = k * tau
        de = sc.excitation.elevator_deg_at(t)
        if t >= 3.0:
            de = sc.excitation.elevator_deg_at(2.3) + math.sin(2 * math.pi * 0.7 * (t - 3.0))
        plant.step(de)
        xs.append(plant.x)
        us.append(math.radians(de))
    xs = np.array(xs)
    Ytrue = np.column_stack([M.outputs(xs), M.width_signal(plant.params, np.arange(n) * tau)])
    rng = np.random.default_rng(seed)
    q = np.array([1 / focal_length_px(sc), 1 / focal_length_px(sc), 1.0])
    phase = rng.uniform(0, 1, 3)
    lo = (np.floor(Ytrue / q - phase) + phase) * q
    hi = lo + q
    missing = rng.uniform(size=n) < drop
    return dict(tau=tau, truth=plant.params, Y=Ytrue, lo=lo, hi=hi, u=np.array(us), missing=missing)


def make(tau, kind="quantized", start_s=2.0, **settings):
    """A built-in estimator of ``kind``, reset for a run at frame period ``tau``."""
    return E.standalone(kind, tau, start_s, **settings)


def run(data, n_frames=None, **cfg):
    est = make(data["tau"], **cfg)
    lo, hi, Y = data["lo"], data["hi"], data["Y"]
    n = len(Y) if n_frames is None else n_frames
    out = []
    for k in range(n):
        iv = None if data["missing"][k] else OutputIntervals(lo[k, 0], hi[k, 0], lo[k, 1], hi[k, 1],
                                                             lo[k, 2], hi[k, 2])
        out.append(est.step(k, iv, data["u"][k - 1] if k else 0.0, OutputTruth(*Y[k])))
    return est, out


def _iv(d, k):
    lo, hi = d["lo"][k], d["hi"][k]
    return OutputIntervals(lo[0], hi[0], lo[1], hi[1], lo[2], hi[2])


def _u(d, n):
    """Elevator history as the estimator stores it (u[k-1] applied over k-1 -> k)."""
    u = np.zeros(n + 1)
    u[:n - 1] = d["u"][:n - 1]
    return u
