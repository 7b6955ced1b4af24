"""Baseline pilots for the landing environment, on the same footing as a learned policy: each
maps what the environment gives to an action, and its episodes write run folders that
``harness compare`` reads beside the batch runner's.
"""

from __future__ import annotations

import math

import numpy as np

from harness.envs.landing import INTERVAL_ENTRIES, LandingEnv


class ShippedPilot:
    """The scenario's own controller (the quantized estimator's landing MPC by default) flown as
    the agent: its command for the environment's current frame, or the held elevator when it
    holds. Through the environment it gives the same ``timeseries.csv`` as ``harness run`` on the
    same scenario and seed.

    Parameters
    ----------
    env : gymnasium.Env
        the landing environment (wrappers allowed); the pilot reads the frame's harness
        :class:`~harness.interfaces.Observation` through ``env.unwrapped.flight``.
    """

    def __init__(self, env):
        self.env = env.unwrapped
        if not isinstance(self.env, LandingEnv):
            raise TypeError(f"ShippedPilot flies a harness LandingEnv, got {type(self.env).__name__}")

    def __call__(self, observation=None, info=None) -> np.ndarray:
        flight = self.env.flight
        command = flight.pilot()
        held = flight.elevator_deg if command is None else float(command)
        limit = float(self.env.action_space.high[0])
        return np.array([min(max(held, -limit), limit)], dtype=np.float64)


class PDPilot:
    """A proportional-derivative glide-slope pilot on the ``intervals`` observation.

    The glide-slope error seen by the camera is ``theta_p = y1 + y2`` (§IV-B: ``y1 = theta_p -
    theta``, ``y2 = theta``), taken at the centres of the intervals; the command is
    ``trim_deg + kp_deg_per_deg * theta_p_deg + kd_deg_s_per_deg * d theta_p_deg / dt``, held
    on frames where the runway is not seen. ``theta_p < 0`` above the slope, and a positive
    elevator pitches the nose down, so positive gains steer back to the slope.

    Parameters
    ----------
    kp_deg_per_deg, kd_deg_s_per_deg : float
        the gains [deg of elevator per deg of error, and per deg/s].
    trim_deg : float
        the command at zero error [deg from trim].
    frame_period_s : float
        the camera's frame period [s] (the derivative's step).
    limit_deg : float
        the command's bound [deg].
    """

    def __init__(self, kp_deg_per_deg: float = 1.5, kd_deg_s_per_deg: float = 0.6, trim_deg: float = 0.0,
                 frame_period_s: float = 0.02, limit_deg: float = 12.0):
        self.kp, self.kd, self.trim = float(kp_deg_per_deg), float(kd_deg_s_per_deg), float(trim_deg)
        self.tau, self.limit = float(frame_period_s), float(limit_deg)
        self._last = None

    @classmethod
    def for_env(cls, env, **gains) -> "PDPilot":
        """A pilot with the environment's frame period and elevator bound."""
        inner = env.unwrapped
        if inner.observation_mode != "intervals":
            raise ValueError(f"PDPilot flies the 'intervals' observation, not {inner.observation_mode!r}")
        return cls(frame_period_s=inner.scenario.frame_period_s, limit_deg=float(inner.action_space.high[0]),
                   **gains)

    def reset(self) -> None:
        self._last = None

    def __call__(self, observation, info=None) -> np.ndarray:
        obs = np.asarray(observation, dtype=np.float64)
        i = {name: j for j, name in enumerate(INTERVAL_ENTRIES)}
        if obs[i["seen"]] < 0.5:
            return np.array([min(max(obs[i["elevator_deg"]], -self.limit), self.limit)])
        y1 = 0.5 * (obs[i["y1_lo"]] + obs[i["y1_hi"]])
        y2 = 0.5 * (obs[i["y2_lo"]] + obs[i["y2_hi"]])
        err_deg = math.degrees(y1 + y2)
        rate = 0.0 if self._last is None else (err_deg - self._last) / self.tau
        self._last = err_deg
        u = self.trim + self.kp * err_deg + self.kd * rate
        return np.array([min(max(u, -self.limit), self.limit)])


def fly_episode(env, pilot, seed: int | None = None, out_dir=None) -> dict:
    """One episode of ``pilot`` in ``env``: its return, steps and outcome (and the run folder
    written to ``out_dir`` when given)."""
    observation, info = env.reset(seed=seed)
    reset = getattr(pilot, "reset", None)
    if callable(reset):
        reset()
    total, steps = 0.0, 0
    done = False
    while not done:
        observation, reward, terminated, truncated, info = env.step(pilot(observation, info))
        total += reward
        steps += 1
        done = terminated or truncated
    if out_dir is not None:
        env.unwrapped.write_run(out_dir)
    return {"return": total, "steps": steps, "outcome": info["outcome"]}
