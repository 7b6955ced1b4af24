"""Per-frame cost benchmark (``make bench``).

Flies headwind5 (250 m) and the same approach from 500 m, and prints the
per-stage time per camera frame (physics, render, detect, measurement model,
estimator a-step and Y-step, MPC, total compute) as p50 / p99 / max in ms,
and the real-time factor. Writes ``bench.json``. One process, BLAS pinned to
one thread (the Makefile exports the variables), as in a sweep worker.

Usage: python scripts/bench.py [--out bench.json] [--scenario scenarios/headwind5.yaml]
       [--set key=value ...] [--far-distance 500]
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import sys
from pathlib import Path

for var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(var, "1")

import numpy as np  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from harness.runner import ClosedLoop  # noqa: E402
from harness.scenario import load_scenario  # noqa: E402
from harness import storage  # noqa: E402

STAGES = ("physics", "render", "detect", "measure", "a_step", "y_step", "estimate", "control")


def bench_one(path, overrides):
    s = load_scenario(path, overrides)
    loop = ClosedLoop(s)
    rows, summary = loop.run(progress=False)
    timings = loop.timings
    out = {"scenario": s.name, "overrides": list(overrides), "frames": len(rows),
           "outcome": summary["outcome"], "estimator_window": s.estimator.window}
    stages = {}
    for key in STAGES:
        v = np.array([tm.get(key, 0.0) for tm in timings]) * 1e3
        stages[key] = {"p50": float(np.percentile(v, 50)), "p99": float(np.percentile(v, 99)),
                       "max": float(v.max())}
    total = np.array([sum(tm.get(k, 0.0) for k in ("render", "detect", "measure", "estimate", "control"))
                      for tm in timings]) * 1e3
    stages["total_compute"] = {"p50": float(np.percentile(total, 50)), "p99": float(np.percentile(total, 99)),
                               "max": float(total.max())}
    sim_time = len(rows) * s.frame_period_s
    out["stages_ms"] = stages
    out["wall_s"] = summary["wall_s"]
    out["real_time_factor"] = sim_time / summary["wall_s"]
    out["frame_budget_ms"] = 1e3 * s.frame_period_s
    return out


def print_table(res):
    print(f"\n{res['scenario']} {' '.join(res['overrides'])}: {res['frames']} frames, outcome {res['outcome']}, "
          f"real-time factor {res['real_time_factor']:.2f} (budget {res['frame_budget_ms']:.0f} ms/frame)")
    print(f"  {'stage':<14}{'p50 ms':>9}{'p99 ms':>9}{'max ms':>9}")
    for key, v in res["stages_ms"].items():
        print(f"  {key:<14}{v['p50']:>9.3f}{v['p99']:>9.3f}{v['max']:>9.3f}")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--scenario", default=str(ROOT / "scenarios" / "headwind5.yaml"))
    ap.add_argument("--set", action="append", default=[])
    ap.add_argument("--far-distance", type=float, default=500.0)
    ap.add_argument("--out", default="bench.json")
    args = ap.parse_args(argv)
    near = bench_one(args.scenario, args.set)
    print_table(near)
    far = bench_one(args.scenario, args.set + [f"start.distance_m={args.far_distance}",
                                               "stop.max_time_s=60"])
    print_table(far)
    ratio = far["stages_ms"]["total_compute"]["p99"] / near["stages_ms"]["total_compute"]["p99"]
    print(f"\np99 total compute, {args.far_distance:g} m start / 250 m start: {ratio:.2f}")
    result = {"machine": {"python": platform.python_version(), "cpus": os.cpu_count(),
                          "platform": platform.platform()},
              "near": near, "far": far, "p99_ratio_far_over_near": ratio}
    storage.write_text_atomic(Path(args.out), json.dumps(result, indent=2) + "\n")
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
