#!/usr/bin/env python
"""Identify the reduced-order model's 8 dynamic parameters against JSBSim.

Flies the scenario on :class:`harness.plants.jsbsim.JSBSimPlant` open loop with
elevator doublets about the trim elevator, records the *true* state once per
camera frame, and fits the discrete model of :mod:`harness.estimation.model` (forward
Euler at the frame period, the model the estimator fits) by linear least
squares on the equation error of its two dynamic rows::

    theta_v(k+1) - theta_v(k) = tau (-C_v_to_v theta_v + C_theta_to_v theta - C_theta_to_v theta_0)
    q(k+1) - q(k)             = tau (C_v_to_q theta_v + C_theta_to_q theta + C_q_to_q q
                                     + C_de_to_q u - C_de_to_q delta_0)

with ``theta_v = atan(vz/vx) - gamma_R`` (ground-relative flight path), ``u`` the
elevator [rad] applied over the frame. ``t_f`` and ``C_w`` depend on the
scenario, not the airframe (LinearPlant recomputes them); the scenario's values
are printed for completeness. Output: YAML for ``aircraft/<name>.yaml``'s
``linear_model:`` mapping, plus the fit's R^2 per row on stderr.

Usage::

    python scripts/identify_linear_model.py [scenarios/headwind5.yaml] [--seconds 6] [--set key=value ...]
"""

from __future__ import annotations

import argparse
import math
import sys

import numpy as np


from harness.flight.runner import context_for  # noqa: E402
from harness.plants.linear import true_params  # noqa: E402
from harness.scenario.loader import load_scenario  # noqa: E402
from harness.config import ModelParams  # noqa: E402
from harness.control.lateral import reference_command  # noqa: E402
from harness.interfaces import Command  # noqa: E402


def doublets(t_s: float, amplitude_deg: float) -> float:
    """Elevator offset [deg]: 1 s doublets of alternating sign, then a 0.6 s one."""
    pattern = ((0.5, -1.0), (1.0, 1.0), (1.6, -0.7), (2.2, 0.7), (3.0, -1.0), (3.6, 1.0),
               (4.4, -0.5), (5.0, 0.5), (5.6, 0.0))
    value = 0.0
    for start, sign in pattern:
        if t_s >= start:
            value = sign * amplitude_deg
    return value


def fly(scenario, seconds: float, amplitude_deg: float):
    from harness.flight.runner import make_component

    plant = make_component(scenario.plant)       # the scenario's plant, its power setting too
    state = plant.reset(context_for(scenario))
    lateral = reference_command(scenario.lateral)   # the run's wing leveler, on the true state
    trim_deg = state.elevator_deg
    gamma_r = scenario.glide_slope.gamma_r_rad
    n = int(round(seconds / scenario.frame_period_s))
    rows, us = [], []
    for k in range(n):
        rows.append((math.atan(state.pz_m / state.px_m) - gamma_r,
                     math.atan2(state.vz_mps, state.vx_mps) - gamma_r,
                     state.theta_rad, state.q_radps))
        de = trim_deg + doublets(k * scenario.frame_period_s, amplitude_deg)
        state = plant.step(Command(de, lateral))
        us.append(math.radians(state.elevator_deg))
        if state.on_ground:
            break
    return np.array(rows), np.array(us)


def fit(x: np.ndarray, u: np.ndarray, tau: float):
    """Least-squares fit of the two dynamic rows; returns (dict, R^2 per row)."""
    n = min(len(x) - 1, len(u))
    xv, th, q = x[:n, 1], x[:n, 2], x[:n, 3]
    one = np.ones(n)
    dv = (x[1:n + 1, 1] - xv) / tau
    dq = (x[1:n + 1, 3] - q) / tau
    Av = np.column_stack([-xv, th, -one])
    cv, *_ = np.linalg.lstsq(Av, dv, rcond=None)
    Aq = np.column_stack([xv, th, q, u[:n], -one])
    cq, *_ = np.linalg.lstsq(Aq, dq, rcond=None)

    def r2(A, c, b):
        return 1.0 - np.sum((A @ c - b) ** 2) / np.sum((b - b.mean()) ** 2)

    params = dict(C_v_to_v=cv[0], C_theta_to_v=cv[1], theta_0=cv[2] / cv[1],
                  C_v_to_q=cq[0], C_theta_to_q=cq[1], C_q_to_q=cq[2], C_de_to_q=cq[3],
                  delta_0=cq[4] / cq[3])
    return params, (r2(Av, cv, dv), r2(Aq, cq, dq))


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("scenario", nargs="?", default="scenarios/headwind5.yaml")
    ap.add_argument("--seconds", type=float, default=6.0)
    ap.add_argument("--amplitude-deg", type=float, default=2.0)
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                    help="scenario overrides (plant.power=trim identifies the powered approach)")
    args = ap.parse_args(argv)
    scenario = load_scenario(args.scenario, args.set)
    x, u = fly(scenario, args.seconds, args.amplitude_deg)
    dyn, r2 = fit(x, u, scenario.frame_period_s)
    full = true_params(scenario, ModelParams(t_f=1.0, C_w=1.0, **dyn))
    print(f"# fitted to {len(x)} frames of {scenario.aircraft.jsbsim_model} ({args.scenario}); "
          f"R^2 theta_v row {r2[0]:.4f}, q row {r2[1]:.4f}", file=sys.stderr)
    print("linear_model:")
    print("  # t_f and C_w are the scenario's (LinearPlant recomputes them)")
    for key, value in full.as_dict().items():
        print(f"  {key}: {value:.6g}")
    return 0
