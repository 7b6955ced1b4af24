"""Train a PPO policy on the ``intervals`` observation for a few minutes (stable-baselines3),
then fly it beside the shipped pilot on the same seed.

Not part of the harness's dependencies or of ``make test``:
    pip install stable-baselines3      # pulls in PyTorch
    .venv/bin/python examples/train_ppo.py [--timesteps 5000] [--scenario smoke]

The policy sees only what the camera gives (the measured intervals, a seen flag and the last
command); the reward comes from the truth (harness.envs.landing). A few minutes of training
does not make a good pilot: the point is the loop, the seeding and the comparison.
"""

import argparse
import shutil
from pathlib import Path

import gymnasium

try:
    from stable_baselines3 import PPO
except ImportError as exc:
    raise SystemExit("this example needs stable-baselines3: pip install stable-baselines3") from exc

import harness.envs  # noqa: F401  (registers harness/Landing-v0)
from harness.envs.pilots import ShippedPilot, fly_episode

ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
ap.add_argument("--scenario", default="smoke")
ap.add_argument("--timesteps", type=int, default=5_000)
ap.add_argument("--seed", type=int, default=0)
ap.add_argument("--out", default="results/ppo")
args = ap.parse_args()

env = gymnasium.make("harness/Landing-v0", scenario=args.scenario, observation="intervals")
# the intervals are radians and pixels: normalize them for the network
train_env = gymnasium.wrappers.NormalizeObservation(env)
model = PPO("MlpPolicy", train_env, n_steps=512, batch_size=64, seed=args.seed, verbose=1)
model.learn(total_timesteps=args.timesteps)


def learned(observation, info=None):
    """The trained policy, deterministic (it sees the normalized observation it was trained on)."""
    action, _ = model.predict(observation, deterministic=True)
    return action.astype("float64")


train_env.update_running_mean = False      # freeze the normalization for evaluation
for name, pilot in (("ppo", learned), ("shipped", ShippedPilot(train_env))):
    folder = Path(args.out) / name
    shutil.rmtree(folder, ignore_errors=True)
    episode = fly_episode(train_env, pilot, seed=args.seed + 1000, out_dir=folder)
    print(f"{name:8s} return {episode['return']:8.2f}  outcome {episode['outcome']}  -> {folder}")
print(f"compare: harness compare {args.out}/ppo {args.out}/shipped --label ppo --label shipped")
