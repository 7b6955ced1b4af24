"""The shipped pilot and a PD pilot through the landing environment, on the same scenario and
seed, each episode written as a run folder that ``harness compare`` reads.

Run: .venv/bin/python examples/baselines.py [--scenario headwind5] [--out results/baselines]
then: .venv/bin/harness compare results/baselines/shipped results/baselines/pd --label shipped --label pd
"""

import argparse
import shutil
from pathlib import Path

import gymnasium

import harness.envs  # noqa: F401  (registers harness/Landing-v0)
from harness.envs.pilots import PDPilot, ShippedPilot, fly_episode

ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
ap.add_argument("--scenario", default="smoke")
ap.add_argument("--seed", type=int, default=0)
ap.add_argument("--out", default="results/baselines")
args = ap.parse_args()

env = gymnasium.make("harness/Landing-v0", scenario=args.scenario, observation="intervals")
for name, pilot in (("shipped", ShippedPilot(env)), ("pd", PDPilot.for_env(env))):
    folder = Path(args.out) / name
    shutil.rmtree(folder, ignore_errors=True)
    episode = fly_episode(env, pilot, seed=args.seed, out_dir=folder)
    summary = env.unwrapped.flight.result().summary
    rms = summary["gs_error_rms_deg"]           # None when the approach was too short to judge
    print(f"{name:8s} return {episode['return']:8.2f}  outcome {episode['outcome']:12s} "
          f"glide-slope rms {'-' if rms is None else f'{rms:.3f}'} deg  sink "
          f"{summary['touchdown_sink_mps']:.2f} m/s  -> {folder}")
env.close()
