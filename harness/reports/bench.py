"""Per-frame cost benchmark (``make bench``).

Flies headwind5 (250 m) and the same approach from 500 m, and prints the
per-stage time per camera frame (physics, render, detect, measurement model,
estimator a-step and Y-step, MPC, total compute) as p50 / p99 / max in ms,
and the real-time factor. Each case is flown ``--repeats`` times (default 3)
and each frame counts with its fastest repeat (see :func:`bench_one`); each
repeat's own total p99 is printed too. Writes ``bench.json``. One process, BLAS pinned to
one thread (the Makefile exports the variables), as in a sweep worker.

Each configuration is ``WINDOW[:ITERATIONS]`` (``estimator.window`` and, if
given, ``estimator.iterations``); the default measures the paper's full batch
as shipped and the 100-frame window at 3 iterations per frame.

Usage: python scripts/bench.py [--out bench.json] [--scenario scenarios/headwind5.yaml]
       [--set key=value ...] [--far-distance 500] [--configs all 100:3 ...] [--repeats 3]
"""

from __future__ import annotations

import argparse
import json
import os
import platform
from pathlib import Path


import numpy as np  # noqa: E402

from harness.resources import PACKAGE_PARENT  # noqa: E402

ROOT = PACKAGE_PARENT

from harness.experiment.runner import fly_scenario  # noqa: E402
from harness.experiment.scenario import load_scenario  # noqa: E402
from harness.experiment import storage  # noqa: E402

STAGES = ("physics", "render", "detect", "measure", "a_step", "y_step", "estimate", "control")


COMPUTE = ("render", "detect", "measure", "estimate", "control")


def _stats(v) -> dict:
    return {"p50": float(np.percentile(v, 50)), "p99": float(np.percentile(v, 99)), "max": float(v.max())}


def bench_one(path, overrides, repeats=3):
    """Fly the scenario ``repeats`` times and time every stage of every frame.

    The runs are deterministic (the same frames do the same work, checked), so
    the statistics are over each frame's fastest repeat: the cost of the work
    with the VM's sporadic stalls (up to 2x a frame's time, at random frames)
    taken out. The p99 of total compute of each single repeat, stalls included,
    is reported beside it (``total_p99_per_repeat_ms``).
    """
    s = load_scenario(path, overrides)
    per_repeat, per_repeat_total, first = [], [], None
    for _ in range(repeats):
        run = fly_scenario(s)
        rows, summary = run.rows, run.summary
        # every logged value of every frame (state, intervals, estimates, commands;
        # timings are kept apart in run.timings): repeats must agree exactly
        key = json.dumps(rows, sort_keys=True, default=repr) + summary["outcome"]
        if first is None:
            first = (rows, summary, key)
        elif key != first[2]:
            raise RuntimeError(f"{s.name} {overrides}: repeats differ; the run is not deterministic")
        # statistics over the frames where the whole pipeline runs (estimator and MPC);
        # open-loop and disengaged frames are cheaper and would dilute the percentiles
        active = [tm for tm, row in zip(run.timings, rows) if row["phase"] in ("estimating", "mpc")]
        timings = active or run.timings
        t = np.array([[tm.get(k, 0.0) for k in STAGES + COMPUTE] for tm in timings]) * 1e3
        per_repeat.append(t)
        per_repeat_total.append(float(np.percentile(t[:, len(STAGES):].sum(axis=1), 99)))
    rows, summary, _ = first
    stack = np.stack(per_repeat)                            # (repeats, frames, columns)
    fastest = stack.min(axis=0)
    total = stack[:, :, len(STAGES):].sum(axis=2).min(axis=0)
    stages = {k: _stats(fastest[:, i]) for i, k in enumerate(STAGES)}
    stages["total_compute"] = _stats(total)
    out = {"scenario": s.name, "overrides": list(overrides), "frames": len(rows),
           "start_distance_m": s.start.distance_m,
           "outcome": summary["outcome"], "estimator_window": s.estimator.window,
           "estimator_iterations": s.estimator.iterations, "repeats": repeats}
    sim_time = len(rows) * s.frame_period_s
    out["stages_ms"] = stages
    out["total_p99_per_repeat_ms"] = per_repeat_total
    out["active_frames"] = int(stack.shape[1])
    out["closed_loop"] = {k: summary.get(k) for k in ("gs_error_rms_deg", "gs_error_max_deg",
                                                       "height_error_at_disengage_m", "touchdown_x_m")}
    out["wall_s"] = summary["wall_s"]
    out["real_time_factor"] = sim_time / summary["wall_s"]
    out["frame_budget_ms"] = 1e3 * s.frame_period_s
    return out


def print_table(res):
    print(f"\n{res['scenario']} {' '.join(res['overrides'])}: {res['frames']} frames "
          f"({res['active_frames']} estimating or MPC, the statistics below), outcome {res['outcome']}, "
          f"real-time factor {res['real_time_factor']:.2f} (budget {res['frame_budget_ms']:.0f} ms/frame); "
          f"each frame's fastest of {res['repeats']} repeats; total p99 of each repeat: "
          + ", ".join(f"{v:.1f}" for v in res["total_p99_per_repeat_ms"]) + " ms")
    print(f"  {'stage':<14}{'p50 ms':>9}{'p99 ms':>9}{'max ms':>9}")
    for key, v in res["stages_ms"].items():
        print(f"  {key:<14}{v['p50']:>9.3f}{v['p99']:>9.3f}{v['max']:>9.3f}")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--scenario", default=str(ROOT / "scenarios" / "headwind5.yaml"))
    ap.add_argument("--set", action="append", default=[])
    ap.add_argument("--far-distance", type=float, default=500.0)
    ap.add_argument("--out", default="bench.json")
    ap.add_argument("--repeats", type=int, default=3, help="runs per case; statistics over each frame's fastest")
    ap.add_argument("--configs", nargs="+", default=["all", "100:3"],
                    help="WINDOW[:ITERATIONS] estimator configurations (default: all 100:3)")
    args = ap.parse_args(argv)
    result = {"machine": {"python": platform.python_version(), "cpus": os.cpu_count(),
                          "platform": platform.platform()}, "configs": {}}
    for config in args.configs:
        window, _, iterations = config.partition(":")
        extra = args.set + [f"estimator.window={window}"]
        if iterations:
            extra.append(f"estimator.iterations={iterations}")
        near = bench_one(args.scenario, extra, args.repeats)
        print_table(near)
        far = bench_one(args.scenario, extra + [f"start.distance_m={args.far_distance}", "stop.max_time_s=60"],
                        args.repeats)
        print_table(far)
        ratio = far["stages_ms"]["total_compute"]["p99"] / near["stages_ms"]["total_compute"]["p99"]
        print(f"\n{config}: p99 total compute, {args.far_distance:g} m start / "
              f"{near['start_distance_m']:g} m start: {ratio:.2f}")
        result["configs"][config] = {"near": near, "far": far, "p99_ratio_far_over_near": ratio}
    storage.write_text_atomic(Path(args.out), json.dumps(result, indent=2) + "\n")
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
