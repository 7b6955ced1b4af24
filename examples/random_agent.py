"""A random agent in the landing environment: the floor any policy should beat.

Run: .venv/bin/python examples/random_agent.py [--episodes 3]
"""

import argparse

import gymnasium

import harness.envs  # noqa: F401  (registers harness/Landing-v0)

ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
ap.add_argument("--episodes", type=int, default=3)
ap.add_argument("--scenario", default="smoke")
args = ap.parse_args()

env = gymnasium.make("harness/Landing-v0", scenario=args.scenario, observation="intervals")
env.action_space.seed(0)
for episode in range(args.episodes):
    obs, info = env.reset(seed=episode)
    total, done = 0.0, False
    while not done:
        obs, reward, terminated, truncated, info = env.step(env.action_space.sample())
        total += reward
        done = terminated or truncated
    print(f"episode {episode}: return {total:8.2f}, outcome {info['outcome']}")
env.close()
