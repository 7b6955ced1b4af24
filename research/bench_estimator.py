"""Estimator-only per-frame cost and accuracy benchmark.

Synthetic data from the linear model (harness.plants.linear, headwind5 geometry
at the given start distance): the §VII excitation, then a slow 1-deg, 0.7-Hz
elevator sine from t = 3 s; outputs quantized ideally (y1, y2 in 1/fx-rad bins,
fx ~ 1116 px, z in 1-px bins, random bin phase). The run stops ``--margin-s``
before t_f (z grows as 1/(t_f - t)).

For every (distance, window) it prints p50 / p99 / max of the wall time of
``Estimator.step`` per estimating frame [ms], the a-step / Y-step split, and
the final relative error of each of the 10 parameters vs the truth [%].
BLAS is pinned to one thread, as in a sweep worker.

Usage: python scripts/bench_estimator.py [--distances 250 500] [--windows all 100 150 200]
       [--iterations 2] [--seed 0] [--json out.json]
"""

from __future__ import annotations

import argparse
import json
import math
import time
from pathlib import Path


import numpy as np  # noqa: E402



from harness.estimation import estimator as E  # noqa: E402
from harness.estimation import model as M  # noqa: E402
from harness.config import ModelParams, PARAM_KEYS, StartConfig, WindConfig  # noqa: E402
from harness.scenario.sections import Scenario  # noqa: E402
from harness.vision.measurement import OutputIntervals, OutputTruth  # noqa: E402
from harness.flight.runner import context_for  # noqa: E402
from harness.plants.linear import LinearPlant, focal_length_px  # noqa: E402

DYN = ModelParams(t_f=1.0, C_v_to_v=1.5, C_v_to_q=12.0, C_theta_to_v=1.5, theta_0=0.0,
                  C_theta_to_q=-12.0, C_q_to_q=-4.0, C_de_to_q=-13.0, delta_0=-0.03, C_w=1.0)
SHORT = ("t_f", "Cvv", "Cvq", "Ctv", "th0", "Ctq", "Cqq", "Cde", "d0", "C_w")


def make_data(distance_m=250.0, seed=0, margin_s=0.3, T_s=None):
    """Synthetic run; see the module docstring."""
    sc = Scenario(wind=WindConfig(headwind_mps=5.0), start=StartConfig(distance_m=distance_m))
    plant = LinearPlant(DYN)
    plant.reset(context_for(sc))
    tau = sc.frame_period_s
    if T_s is None:
        T_s = plant.params.t_f - margin_s
    n = int(T_s / tau)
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
    Y = np.column_stack([M.outputs(xs), M.width_signal(plant.params, np.arange(n) * tau)])
    rng = np.random.default_rng(seed)
    q = np.array([1 / focal_length_px(sc), 1 / focal_length_px(sc), 1.0])
    phase = rng.uniform(0, 1, 3)
    lo = (np.floor(Y / q - phase) + phase) * q
    return dict(tau=tau, truth=plant.params, Y=Y, lo=lo, hi=lo + q, u=np.array(us + [0.0]))


def run(data, kind="quantized", **cfg):
    est = E.standalone(kind, data["tau"], **cfg)
    lo, hi, Y, u = data["lo"], data["hi"], data["Y"], data["u"]
    wall, a_ms, y_ms, out = [], [], [], None
    for k in range(len(Y)):
        iv = OutputIntervals(lo[k, 0], hi[k, 0], lo[k, 1], hi[k, 1], lo[k, 2], hi[k, 2])
        t0 = time.perf_counter()
        out = est.step(k, iv, u[k - 1] if k else 0.0, OutputTruth(*Y[k]))
        dt = 1e3 * (time.perf_counter() - t0)
        if out.ok:
            wall.append(dt)
            a_ms.append(out.a_step_ms)
            y_ms.append(out.y_step_ms)
    return est, out, np.array(wall), np.array(a_ms), np.array(y_ms)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--distances", type=float, nargs="+", default=[250.0, 500.0])
    ap.add_argument("--windows", nargs="+", default=["all", "100", "150", "200"])
    ap.add_argument("--iterations", type=int, default=2)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--json", default=None)
    args = ap.parse_args(argv)
    rows = []
    hdr = (f"{'dist':>5} {'win':>5} {'N':>4} {'p50':>6} {'p99':>6} {'max':>6} {'a50':>5} {'a99':>5} "
           f"{'y50':>5} {'y99':>5} {'cost':>9} | " + " ".join(f"{s:>6}" for s in SHORT))
    print("wall time of Estimator.step per estimating frame [ms]; final error vs truth [%] (th0: absolute, mrad)")
    print(hdr)
    for dist in args.distances:
        data = make_data(dist, seed=args.seed)
        truth = data["truth"].as_array()
        for w in args.windows:
            window = w if w == "all" else int(w)
            est, e, wall, a_ms, y_ms = run(data, kind="quantized", window=window,
                                           iterations=args.iterations)
            a_hat = e.params.as_array()
            # relative error [%]; theta_0 (true value 0) as absolute error [mrad]
            err = np.where(truth != 0, 100.0 * (a_hat / np.where(truth != 0, truth, 1.0) - 1.0),
                           1e3 * (a_hat - truth))
            row = dict(distance_m=dist, window=w, frames=len(data["Y"]),
                       p50=float(np.percentile(wall, 50)), p99=float(np.percentile(wall, 99)),
                       max=float(wall.max()), a_p50=float(np.percentile(a_ms, 50)),
                       a_p99=float(np.percentile(a_ms, 99)), y_p50=float(np.percentile(y_ms, 50)),
                       y_p99=float(np.percentile(y_ms, 99)), cost=float(e.cost),
                       rel_err_pct=dict(zip(PARAM_KEYS, map(float, err))),
                       fallbacks=dict(e.fallbacks))
            rows.append(row)
            print(f"{dist:5.0f} {w:>5} {row['frames']:4d} {row['p50']:6.2f} {row['p99']:6.2f} "
                  f"{row['max']:6.1f} {row['a_p50']:5.2f} {row['a_p99']:5.2f} {row['y_p50']:5.2f} "
                  f"{row['y_p99']:5.2f} {row['cost']:9.4g} | " + " ".join(f"{v:6.1f}" for v in err)
                  + (f"  fallbacks={dict(e.fallbacks)}" if e.fallbacks else ""), flush=True)
    if args.json:
        Path(args.json).write_text(json.dumps(rows, indent=2))
