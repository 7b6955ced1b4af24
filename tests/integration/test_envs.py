"""The Gymnasium environment and the stepping API it stands on: Gymnasium's own checker, vector
environments, the shipped pilot's bytes through the environment, seeding, and bad use."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

gymnasium = pytest.importorskip("gymnasium")   # the optional extra (the test extra installs it)

import harness  # noqa: E402
import harness.envs  # noqa: E402,F401  (registers the environment)
from gymnasium.utils.env_checker import check_env  # noqa: E402
from harness.envs.landing import ESTIMATE_ENTRIES, INTERVAL_ENTRIES, LandingEnv, Reward  # noqa: E402
from harness.envs.pilots import PDPilot, ShippedPilot, fly_episode  # noqa: E402
from harness.flight.runner import execute  # noqa: E402

#: a short approach: one open-loop step, the controller engaged at 0.6 s
FAST = {"controller.engage_s": 0.6, "estimator.start_s": 0.2,
        "excitation.steps": [{"t_s": 0.0, "elevator_deg": 2.0}]}


def _env(**kwargs):
    kwargs.setdefault("overrides", FAST)
    return gymnasium.make(harness.envs.ENV_ID, scenario="smoke", **kwargs)


@pytest.mark.parametrize("mode", ["intervals", "estimate", "image"])
def test_gymnasium_s_checker_passes_every_observation_mode(mode):
    env = _env(observation=mode, render_mode="rgb_array")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")       # its advice on unbounded boxes and float64 actions
        check_env(env.unwrapped)
    obs, _ = env.reset(seed=1)
    assert env.observation_space.contains(obs)
    assert env.render().shape == (env.unwrapped.scenario.camera.height_px, env.unwrapped.scenario.camera.width_px, 3)
    env.close()


@pytest.mark.parametrize("vector", ["SyncVectorEnv", "AsyncVectorEnv"])
def test_vector_environments_step(vector):
    envs = getattr(gymnasium.vector, vector)([lambda: _env() for _ in range(2)])
    try:
        obs, info = envs.reset(seed=3)
        assert obs.shape == (2, len(INTERVAL_ENTRIES))
        for _ in range(30):
            obs, reward, terminated, truncated, info = envs.step(np.zeros((2, 1)))
            assert np.isfinite(obs).all() and np.isfinite(reward).all()
        assert list(info["phase"]) == ["mpc", "mpc"]
    finally:
        envs.close()


def test_the_shipped_pilot_through_the_environment_gives_harness_run_s_bytes(tmp_path):
    scenario = harness.load_scenario("smoke", FAST)
    execute(scenario, tmp_path / "run", figures=False)
    env = gymnasium.make(harness.envs.ENV_ID, scenario=scenario)
    episode = fly_episode(env, ShippedPilot(env), seed=scenario.seed, out_dir=tmp_path / "env")
    assert episode["outcome"] == "landed"
    for name in ("timeseries.csv", "scenario.yaml"):
        assert (tmp_path / "env" / name).read_bytes() == (tmp_path / "run" / name).read_bytes(), name


def test_the_same_seed_gives_the_same_episode():
    env = _env(overrides={**FAST, "wind.turbulence.enabled": True, "wind.turbulence.severity": 3,
                          "wind.turbulence.wind_at_20ft_mps": 7.7})
    runs = []
    for seed in (5, 5, 6):
        pilot = PDPilot.for_env(env)
        fly_episode(env, pilot, seed=seed)
        runs.append(env.unwrapped.flight.result().timeseries)
    assert runs[0].equals(runs[1])
    assert not runs[0].equals(runs[2])


def test_a_pd_pilot_lands_and_the_reward_is_what_the_docs_say():
    env = _env(overrides={})          # the shipped excitation: the PD pilot engages on a steady approach
    pilot = PDPilot.for_env(env)
    obs, info = env.reset(seed=0)
    total, last = 0.0, None
    tau = env.unwrapped.scenario.frame_period_s
    done = False
    while not done:
        obs, reward, terminated, truncated, info = env.step(pilot(obs))
        err = info["truth"]["glide_slope_error_deg"]
        total += reward
        if not (terminated or truncated):
            # a step that flew only the agent's frame earns exactly the tracking term of the frame it reached
            if info["frames"] == 1 and np.isfinite(err):
                assert reward == pytest.approx(-err * err * tau, rel=1e-12)
        assert np.isfinite(obs).all() and obs[INTERVAL_ENTRIES.index("seen")] in (0.0, 1.0)
        done = terminated or truncated
        last = reward
    assert info["outcome"] == "landed" and terminated and not truncated
    assert last > Reward().landed_bonus - 10          # the bonus arrives with the last step


def test_estimate_observation_holds_the_last_good_estimate():
    env = _env(observation="estimate")
    obs, _ = env.reset(seed=0)
    assert obs.shape == (len(ESTIMATE_ENTRIES),) and np.isfinite(obs).all()


@pytest.mark.parametrize("action, message", [
    (np.array([99.0]), "outside the action space"),
    (np.array([np.nan]), "outside the action space"),
    (np.zeros(3), "expected shape"),
])
def test_an_action_outside_the_space_is_refused(action, message):
    env = _env()
    env.reset(seed=0)
    with pytest.raises(ValueError, match=message):
        env.unwrapped.step(action)


def test_step_after_the_episode_ended_is_refused():
    env = _env(overrides={**FAST, "stop.max_time_s": 0.8})
    env.reset(seed=0)
    done = False
    while not done:
        _, _, terminated, truncated, info = env.step(np.zeros(1))
        done = terminated or truncated
    assert truncated and info["outcome"] == "timeout"
    with pytest.raises(RuntimeError, match="after the episode ended"):
        env.unwrapped.step(np.zeros(1))


@pytest.mark.parametrize("kwargs, message", [
    ({"observation": "pixels"}, "observation: expected one of image, intervals, estimate"),
    ({"action": "throttle"}, "action: expected one of elevator"),
    ({"reward": {"bonus": 1}}, "reward: unknown settings bonus"),
    ({"render_mode": "human"}, "render_mode"),
])
def test_bad_construction_is_refused(kwargs, message):
    with pytest.raises(ValueError, match=message):
        LandingEnv("smoke", **kwargs)


def test_a_reward_out_of_bounds_names_its_key():
    with pytest.raises(harness.errors.SettingsError, match="landed_bonus"):
        LandingEnv("smoke", reward={"landed_bonus": -1})


# --------------------------------------------------------------- the stepping API


def test_flight_steps_with_the_scenario_s_own_pilot_to_harness_run_s_result(tmp_path):
    scenario = harness.load_scenario("smoke", FAST)
    flight = harness.Flight(scenario)
    seen, truth = flight.reset()
    assert seen.phase == "open_loop" and "state" in truth and not hasattr(seen, "truth")
    while not flight.done:
        seen, truth = flight.step()
    flight.write(tmp_path / "flight")
    execute(scenario, tmp_path / "run", figures=False)
    assert (tmp_path / "flight" / "timeseries.csv").read_bytes() == (tmp_path / "run" / "timeseries.csv").read_bytes()
    assert flight.outcome == flight.result().summary["outcome"] == "landed"


def test_flight_refuses_what_it_cannot_do():
    flight = harness.Flight(harness.load_scenario("smoke", {**FAST, "stop.max_time_s": 0.7}))
    with pytest.raises(RuntimeError, match="reset"):
        flight.step()
    with pytest.raises(RuntimeError, match="not ended"):
        flight.reset() and flight.result()
    seen, _ = flight.reset()
    assert not seen.asks_controller
    with pytest.raises(ValueError, match="phase open_loop: the excitation decides"):
        flight.step(elevator_deg=1.0)
    while not seen.asks_controller:
        seen, _ = flight.step()
    with pytest.raises(ValueError, match="finite"):
        flight.step(elevator_deg=float("inf"))
    while not flight.done:
        flight.step(elevator_deg=0.5)
    with pytest.raises(RuntimeError, match="has ended"):
        flight.step()


def test_a_caller_s_command_is_flown_clipped_to_the_limit():
    flight = harness.Flight(harness.load_scenario("smoke", {**FAST, "stop.max_time_s": 1.0}))
    seen, _ = flight.reset()
    while not seen.asks_controller:
        seen, _ = flight.step()
    k = seen.k
    flight.step(elevator_deg=50.0)
    while not flight.done:
        flight.step()
    row = flight.result().rows[k]
    assert row["elevator_deg"] == flight.elevator_limit_deg
