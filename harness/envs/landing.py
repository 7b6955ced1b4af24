"""The landing as a Gymnasium environment: ``harness/Landing-v0``.

One episode is one flight of a scenario (:class:`harness.flight.runner.Flight`). The
environment steps on the frames that ask the controller (phase ``mpc``): :meth:`reset` flies
the scenario's open-loop excitation itself and returns the first such frame, and each
:meth:`step` flies the agent's command for one frame, then every frame the agent is not asked
(the flare, when the scenario has one, and the ground roll) until the next one or the end.
``flare: {kind: none}`` gives the agent the whole approach down to the ground.

Observation modes (``observation=``):

``image``
    the camera frame, uint8, ``(camera.height_px, camera.width_px, 1)``.
``intervals``
    float32, 8 entries: ``y1_lo, y1_hi, y2_lo, y2_hi`` [rad], ``z_lo, z_hi`` [px] (the
    measurement's sound bounds at the CG), ``seen`` (1: measured this frame; 0: not, and the six
    bounds hold the last measured values, zeros before the first), ``elevator_deg`` (the last
    command). Never NaN.
``estimate``
    float32: the estimator's ten parameters (:data:`harness.config.PARAM_KEYS`, held from the
    last good estimate, zeros before one), ``ok`` (1: this frame's estimate is good), and
    ``elevator_deg``.

Action: ``elevator``, a float64 array of one command [deg from trim] within
``+-controller.elevator_limit_deg``. float64 so that a harness controller's command passes
through unrounded (the shipped pilot through the environment gives the same bytes as
``harness run``).

Reward (:class:`Reward`), computed from the plant's truth (as the harness's outcomes are;
the truth is never in the observation): ``-glide_slope_weight * theta_p_deg**2 * tau`` on each
frame the agent flies (the glide-slope error theta_p, §IV-B), plus ``landed_bonus`` when the run
ends ``landed`` and minus ``failure_penalty`` when it ends in any other outcome but a timeout.
``terminated`` when the supervisor ends the run with an outcome other than ``timeout``;
``truncated`` on ``timeout``. ``info`` holds ``truth`` (the plant's truth as plain floats, kept
apart), the frame ``k``, ``t_s``, ``phase``, ``outcome`` and ``frames`` (how many the step flew).
A harness controller flown as the agent takes its input from ``env.unwrapped.flight``
(:class:`harness.envs.pilots.ShippedPilot`).

Seeding: ``reset(seed=s)`` flies the scenario with ``seed = s``; ``reset()`` first flies the
scenario's own seed, then seeds drawn from the environment's generator. Same seed, same bytes.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from harness.config import PARAM_KEYS
from harness.flight.runner import Flight
from harness.interfaces import Outcome
from harness.settings import Settings, setting

OBSERVATION_MODES = ("image", "intervals", "estimate")
ACTION_MODES = ("elevator",)
#: the ``intervals`` observation's entries
INTERVAL_ENTRIES = ("y1_lo", "y1_hi", "y2_lo", "y2_hi", "z_lo", "z_hi", "seen", "elevator_deg")
#: the ``estimate`` observation's entries
ESTIMATE_ENTRIES = (*PARAM_KEYS, "ok", "elevator_deg")


@dataclass(frozen=True)
class Reward(Settings):
    """The environment's reward (documented in :mod:`harness.envs.landing`)."""

    glide_slope_weight: float = setting(1.0, unit="1/(deg^2 s)", lo=0, hi=1e6,
                                        doc="weight of the squared glide-slope error per second flown")
    landed_bonus: float = setting(100.0, lo=0, hi=1e6, doc="reward when the run ends landed")
    failure_penalty: float = setting(100.0, lo=0, hi=1e6,
                                     doc="penalty when the run ends in a failure (not landed, not a timeout)")


def _load(scenario, overrides):
    from harness.scenario.loader import load_scenario, parse_override, with_overrides
    from harness.scenario.sections import Scenario

    if isinstance(overrides, dict):
        items = [(str(k).split("."), v) for k, v in overrides.items()]
    else:
        items = [parse_override(o) if isinstance(o, str) else o for o in (overrides or ())]
    if isinstance(scenario, Scenario):
        return with_overrides(scenario, items) if items else scenario
    return load_scenario(scenario, items)


class LandingEnv(gym.Env):
    """A vision-only landing, one frame that asks the controller per step.

    Parameters
    ----------
    scenario : str, Path, mapping or Scenario
        a shipped name (``"headwind5"``), a file, a mapping or a loaded scenario.
    overrides : mapping or iterable, optional
        ``--set``-style overrides (``{"wind.headwind_mps": 3}``).
    observation : {"image", "intervals", "estimate"}
    action : {"elevator"}
    reward : Reward or mapping, optional
    render_mode : {None, "rgb_array"}
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 50}

    def __init__(self, scenario="headwind5", overrides=None, *, observation: str = "intervals",
                 action: str = "elevator", reward=None, render_mode: str | None = None):
        if observation not in OBSERVATION_MODES:
            raise ValueError(f"observation: expected one of {', '.join(OBSERVATION_MODES)}, got {observation!r}")
        if action not in ACTION_MODES:
            raise ValueError(f"action: expected one of {', '.join(ACTION_MODES)} (the harness flies the "
                             f"elevator only), got {action!r}")
        if render_mode not in (None, *self.metadata["render_modes"]):
            raise ValueError(f"render_mode: expected None or 'rgb_array', got {render_mode!r}")
        self.scenario = _load(scenario, overrides)
        self.observation_mode, self.action_mode, self.render_mode = observation, action, render_mode
        if reward is None:
            reward = Reward()
        elif isinstance(reward, dict):
            unknown = sorted(set(reward) - {f.name for f in dataclasses.fields(Reward)})
            if unknown:
                raise ValueError(f"reward: unknown settings {', '.join(map(str, unknown))} "
                                 f"(known: {', '.join(f.name for f in dataclasses.fields(Reward))})")
            reward = Reward(**reward)      # bounds checked here (SettingsError names the key)
        elif not isinstance(reward, Reward):
            raise ValueError(f"reward: expected a Reward or a mapping of its settings, got {type(reward).__name__}")
        self.reward_settings = reward
        self.metadata = {**self.metadata, "render_fps": round(1.0 / self.scenario.frame_period_s)}
        limit = float(self.scenario.controller.elevator_limit_deg)
        self.action_space = spaces.Box(-limit, limit, shape=(1,), dtype=np.float64)
        cam = self.scenario.camera
        if observation == "image":
            self.observation_space = spaces.Box(0, 255, shape=(cam.height_px, cam.width_px, 1), dtype=np.uint8)
        else:
            n = len(INTERVAL_ENTRIES if observation == "intervals" else ESTIMATE_ENTRIES)
            low = np.full(n, -np.inf, dtype=np.float32)
            high = np.full(n, np.inf, dtype=np.float32)
            flag = n - 2
            low[flag], high[flag] = 0.0, 1.0
            low[-1], high[-1] = -limit, limit
            self.observation_space = spaces.Box(low, high, dtype=np.float32)
        self.flight = Flight(self.scenario)
        self._seed_next = None
        self._held = None
        self._ended = True
        self._seen = None

    # -- the Gymnasium interface
    def reset(self, *, seed: int | None = None, options=None):
        first = self._seed_next is None and seed is None
        super().reset(seed=seed)
        if seed is None:
            seed = self.scenario.seed if first else int(self.np_random.integers(2**31 - 1))
        self._seed_next = seed
        self._held = np.zeros(len(INTERVAL_ENTRIES if self.observation_mode == "intervals" else ESTIMATE_ENTRIES) - 2)
        seen, truth = self.flight.reset(seed=int(seed))
        self._ended = False
        self._seen = seen
        frames = self._advance()
        info = self._info(self.flight.truth, frames)
        if self.flight.done:
            # the run ended before the controller engaged: the first step reports it
            info["ended_before_engagement"] = True
        return self._observe(), info

    def step(self, action):
        if self._ended:
            raise RuntimeError("step() after the episode ended: call reset() first")
        if self.flight.done:
            return self._end_early()
        u = self._check_action(action)
        seen, truth = self.flight.step(elevator_deg=u)
        self._seen = seen
        reward = self._tracking(truth)
        frames = self._advance()
        terminated = truncated = False
        if self.flight.done:
            self._ended = True
            outcome = self.flight.outcome
            truncated = outcome == Outcome.TIMEOUT
            terminated = not truncated
            reward += self._final(outcome)
        return self._observe(), float(reward), terminated, truncated, self._info(self.flight.truth, frames + 1)

    def render(self):
        if self.render_mode != "rgb_array" or self._seen is None:
            return None
        image = np.asarray(self._seen.image, dtype=np.uint8)
        return np.repeat(image[:, :, None], 3, axis=2)

    def close(self):
        self.flight.close()

    # -- outside the Gymnasium interface
    def write_run(self, out_dir):
        """Write the ended episode's run folder (``harness compare`` reads it)."""
        return self.flight.write(out_dir)

    # -- inside
    def _advance(self) -> int:
        """Fly the frames that do not ask the agent (they earn no tracking reward); how many."""
        frames = 0
        while not self.flight.done and not self._seen.asks_controller:
            self._seen, _ = self.flight.step()
            frames += 1
        return frames

    def _end_early(self):
        self._ended = True
        outcome = self.flight.outcome
        truncated = outcome == Outcome.TIMEOUT
        return self._observe(), float(self._final(outcome)), not truncated, truncated, self._info(self.flight.truth, 0)

    def _check_action(self, action) -> float:
        a = np.asarray(action, dtype=np.float64)
        if a.shape not in ((1,), ()):
            raise ValueError(f"action: expected shape (1,) (the elevator command), got shape {a.shape}")
        u = float(a.reshape(-1)[0])
        limit = self.action_space.high[0]
        if not math.isfinite(u) or abs(u) > limit:
            raise ValueError(f"action: elevator {u!r} deg is outside the action space [-{limit:g}, {limit:g}]")
        return u

    def _tracking(self, truth) -> float:
        err = truth.get("glide_slope_error_deg", float("nan"))
        if not math.isfinite(err):
            return 0.0
        return -self.reward_settings.glide_slope_weight * err * err * self.scenario.frame_period_s

    def _final(self, outcome) -> float:
        if outcome == Outcome.LANDED:
            return self.reward_settings.landed_bonus
        if outcome == Outcome.TIMEOUT:
            return 0.0
        return -self.reward_settings.failure_penalty

    def _info(self, truth, frames: int) -> dict:
        seen = self._seen
        return {"k": seen.k, "t_s": seen.t_s, "phase": seen.phase, "outcome": self.flight.outcome,
                "frames": frames, "truth": _plain_truth(truth)}

    def _observe(self):
        seen = self._seen
        if self.observation_mode == "image":
            return np.asarray(seen.image, dtype=np.uint8)[:, :, None].copy()
        if self.observation_mode == "intervals":
            m = seen.measurement
            flag = 0.0
            if m is not None:
                self._held = np.array([m["y1"].lo, m["y1"].hi, m["y2"].lo, m["y2"].hi, m["z"].lo, m["z"].hi])
                flag = 1.0
        else:
            est = seen.estimate
            flag = 0.0
            if est is not None and est.ok and est.params is not None:
                self._held = np.array([getattr(est.params, key) for key in PARAM_KEYS], dtype=np.float64)
                flag = 1.0
        values = np.nan_to_num(self._held, nan=0.0, posinf=np.finfo(np.float32).max, neginf=np.finfo(np.float32).min)
        return np.concatenate((values, [flag, seen.elevator_deg])).astype(np.float32)


#: the plant state's scalars that ``info["truth"]`` carries
_STATE_KEYS = ("t_s", "px_m", "py_m", "pz_m", "vx_mps", "vz_mps", "theta_rad", "q_radps", "airspeed_mps",
               "alpha_rad", "roll_rad", "yaw_rad", "elevator_deg")


def _plain_truth(truth: dict) -> dict:
    """The flight's truth as plain floats (Gymnasium's vector environments copy and compare
    infos): the plant state's scalars, ``on_ground``, the true outputs ``y1``, ``y2``, ``z``
    and ``glide_slope_error_deg``."""
    if not truth:
        return {}
    state, outputs = truth["state"], truth["outputs"]
    out = {key: float(getattr(state, key)) for key in _STATE_KEYS}
    out["on_ground"] = bool(state.on_ground)
    out.update(y1=float(outputs.y1), y2=float(outputs.y2), z=float(outputs.z),
               glide_slope_error_deg=float(truth["glide_slope_error_deg"]))
    return out


def make_env(scenario="headwind5", **kwargs) -> LandingEnv:
    """The environment, unwrapped (``gymnasium.make`` adds the usual wrappers)."""
    return LandingEnv(scenario, **kwargs)


__all__ = ["LandingEnv", "Reward", "make_env", "OBSERVATION_MODES", "ACTION_MODES", "INTERVAL_ENTRIES",
           "ESTIMATE_ENTRIES"]
