"""A ``--realtime`` flight on a loaded machine: late estimator updates and missed deadlines.

Flies a scenario with ``harness run --realtime`` (the loop paced against the wall clock at the
camera's frame rate) while a second, unpaced run of the same scenario keeps another core busy,
each in its own process, as a second sweep worker would; then reads the paced run's
``summary.json``: its estimator updates (period, latency, count, late), its deadline misses,
its outcome, and the same-run ratios. The load run starts first and is restarted if it ends
before the paced run does, so the paced flight is under load from its first frame to its last.

Usage: ``python scripts/realtime_load.py [--scenario headwind5] [--set KEY=VALUE ...]
[--distances 250 500 1500] [--out results/frame-cost/realtime-load.json]``
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from harness.runfolder.storage import write_text_atomic

ENV = {**os.environ, "OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}


def _run(scenario: str, overrides, out: Path, realtime: bool) -> subprocess.Popen:
    cmd = [sys.executable, "-m", "harness.cli", "run", scenario, "--no-figures", "--quiet", "--out", str(out)]
    for kv in overrides:
        cmd += ["--set", kv]
    if realtime:
        cmd.append("--realtime")
    return subprocess.Popen(cmd, env=ENV, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)


def paced_under_load(scenario: str, overrides, work: Path) -> dict:
    """One paced flight with a load run beside it; the paced run's figures."""
    load_i = 0

    def load():
        nonlocal load_i
        load_i += 1
        return _run(scenario, overrides, work / f"load-{load_i}", realtime=False)

    loader = load()
    time.sleep(1.0)                      # the load run past its start-up, into its flight
    paced = _run(scenario, overrides, work / "paced", realtime=True)
    while paced.poll() is None:
        if loader.poll() is not None:
            loader = load()
        time.sleep(0.2)
    loader.terminate()
    loader.wait()
    if paced.returncode != 0:
        raise RuntimeError(f"the paced run failed: {paced.stderr.read()[-400:]}")
    s = json.loads((work / "paced" / "summary.json").read_text())
    rt, upd = s.get("realtime") or {}, s.get("estimator_updates") or {}
    return {"outcome": s["outcome"], "frames": s["frames"], "load_runs": load_i,
            "estimator_updates": {k: upd.get(k) for k in ("period_frames", "latency_frames", "count", "late",
                                                           "ms_p50", "ms_p99")},
            "deadline_misses": rt.get("deadline_misses"), "worst_late_ms": rt.get("worst_late_ms"),
            "control_path_ratio_p99": s.get("control_path_ratio_p99"),
            "frame_cost_ratio_p99": s.get("frame_cost_ratio_p99")}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenario", default="headwind5")
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE")
    ap.add_argument("--distances", nargs="+", type=float, default=[250.0, 500.0, 1500.0])
    ap.add_argument("--out", type=Path, default=Path("results/frame-cost/realtime-load.json"))
    args = ap.parse_args(argv)
    cases = []
    for d in args.distances:
        overrides = list(args.set) + [f"start.distance_m={d:g}"]
        with tempfile.TemporaryDirectory() as tmp:
            case = {"start_distance_m": d, "overrides": overrides, **paced_under_load(args.scenario, overrides, Path(tmp))}
        cases.append(case)
        u = case["estimator_updates"]
        print(f"{args.scenario} from {d:g} m: {case['outcome']}; estimator updates every {u['period_frames']} frames, "
              f"in effect {u['latency_frames']} later: {u['count']} updates, {u['late']} late; "
              f"{case['deadline_misses']} of {case['frames']} frames missed their deadline; "
              f"control_path_ratio_p99 {case['control_path_ratio_p99']:.2f}")
    doc = {"machine": {"cpu_count": os.cpu_count(), "processor": platform.processor() or platform.machine(),
                       "python": platform.python_version()},
           "scenario": args.scenario, "load": "a second, unpaced run of the same scenario and start beside each paced one",
           "cases": cases}
    write_text_atomic(args.out, json.dumps(doc, indent=1) + "\n")
    print(f"wrote {args.out}")
    return 0
