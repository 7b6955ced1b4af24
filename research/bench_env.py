"""Steps per second of the Gymnasium environment, per observation mode (part of ``make bench``).

For each observation mode, one episode of the scenario flown through the environment by the
shipped pilot (:class:`harness.envs.pilots.ShippedPilot`: the very frames ``harness run``
flies), timed beside the batch runner flying the same scenario and seed in the same process.
The figure of merit is a same-run ratio, ``env_frames_per_s / batch_frames_per_s`` (1: the
environment costs nothing over the batch runner), with the steps (agent decisions) and frames
per second in absolute terms beside it. Then ``--vector N`` environments in an
``AsyncVectorEnv`` (default 8), each flown by a PD pilot to the end of its first episode.

Usage: python scripts/bench_env.py [--scenario smoke] [--set key=value ...] [--repeats 3] [--vector 8]
       [--out results/bench_env.json]
"""

from __future__ import annotations

import argparse
import json
import time
import warnings

import numpy as np

from harness.flight.runner import fly_scenario
from harness.resources import PACKAGE_PARENT
from harness.runfolder.storage import write_text_atomic
from harness.scenario.loader import load_scenario


#: where ``make bench`` keeps the numbers the docs quote
RESULTS = PACKAGE_PARENT / "results"


def env_episode(scenario, mode: str) -> dict:
    """One shipped-pilot episode through the environment in ``mode``: steps, frames, wall time."""
    import gymnasium

    import harness.envs
    from harness.envs.pilots import ShippedPilot

    env = gymnasium.make(harness.envs.ENV_ID, scenario=scenario, observation=mode)
    pilot = ShippedPilot(env)
    t0 = time.perf_counter()
    obs, info = env.reset(seed=scenario.seed)
    steps, frames, done = 0, info["k"] + 1, False
    while not done:
        obs, _, terminated, truncated, info = env.step(pilot(obs, info))
        steps += 1
        frames += info["frames"]
        done = terminated or truncated
    wall = time.perf_counter() - t0
    rows = len(env.unwrapped.flight.result().rows)
    env.close()
    return {"steps": steps, "frames": rows, "wall_s": wall, "steps_per_s": steps / wall,
            "frames_per_s": rows / wall, "outcome": info["outcome"]}


def batch_run(scenario) -> dict:
    t0 = time.perf_counter()
    result = fly_scenario(scenario)
    wall = time.perf_counter() - t0
    return {"frames": len(result.rows), "wall_s": wall, "frames_per_s": len(result.rows) / wall,
            "outcome": result.summary["outcome"]}


def vector_episodes(scenario, n: int) -> dict:
    """``n`` environments in an AsyncVectorEnv, a PD pilot each, to the end of every first episode."""
    import gymnasium

    import harness.envs
    from harness.envs.pilots import PDPilot

    def make():
        return gymnasium.make(harness.envs.ENV_ID, scenario=scenario, observation="intervals")

    probe = make()
    pilots = [PDPilot.for_env(probe) for _ in range(n)]
    probe.close()
    envs = gymnasium.vector.AsyncVectorEnv([make] * n)
    t0 = time.perf_counter()
    obs, _ = envs.reset(seed=scenario.seed)
    ended = np.zeros(n, dtype=bool)
    outcomes = [None] * n
    steps = 0
    while not ended.all():
        actions = np.stack([p(o) for p, o in zip(pilots, obs)])
        obs, _, terminated, truncated, info = envs.step(actions)
        steps += int((~ended).sum())
        for i in np.flatnonzero((terminated | truncated) & ~ended):
            ended[i] = True
            outcomes[i] = str(info["outcome"][i])
    wall = time.perf_counter() - t0
    envs.close()
    return {"envs": n, "steps": steps, "wall_s": wall, "steps_per_s": steps / wall, "outcomes": outcomes}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenario", default="smoke")
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE")
    ap.add_argument("--modes", nargs="+", default=["intervals", "estimate", "image"])
    ap.add_argument("--repeats", type=int, default=3, help="alternating repeats; each side's fastest counts")
    ap.add_argument("--vector", type=int, default=8, help="environments in the AsyncVectorEnv run (0: none)")
    ap.add_argument("--out", default=str(RESULTS / "bench_env.json"))
    args = ap.parse_args(argv)
    warnings.simplefilter("ignore")
    scenario = load_scenario(args.scenario, args.set)
    batch_run(scenario)                              # warm-up: imports, first solver set-up
    out = {"scenario": scenario.name, "seed": scenario.seed, "modes": {}}
    for mode in args.modes:
        # alternate the two, and keep each one's fastest repeat (the VM's stalls come and go)
        pairs = [(batch_run(scenario), env_episode(scenario, mode)) for _ in range(args.repeats)]
        batch = min((b for b, _ in pairs), key=lambda r: r["wall_s"])
        env = min((e for _, e in pairs), key=lambda r: r["wall_s"])
        env["ratio_to_batch"] = env["frames_per_s"] / batch["frames_per_s"]
        out["modes"][mode] = {"env": env, "batch": batch}
        print(f"{mode:9s}: env {env['steps_per_s']:6.1f} steps/s, {env['frames_per_s']:6.1f} frames/s; "
              f"batch {batch['frames_per_s']:6.1f} frames/s; ratio {env['ratio_to_batch']:.3f} "
              f"({env['frames']} frames, {env['steps']} steps, {env['outcome']})")
    if args.vector:
        vec = vector_episodes(scenario, args.vector)
        out["vector"] = vec
        print(f"AsyncVectorEnv x{vec['envs']}: {vec['steps_per_s']:.1f} steps/s over {vec['steps']} steps, "
              f"outcomes {vec['outcomes']}")
    write_text_atomic(args.out, json.dumps(out, indent=2) + "\n")
    print(f"wrote {args.out}")
    return 0
