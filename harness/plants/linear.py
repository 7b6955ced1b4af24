"""The reduced-order model as a plant (the paper's first §VII run).

The truth is exactly the discrete model the estimator fits (:mod:`harness.model`,
forward Euler at the frame period), so the estimates can be checked against
known parameters. The interface is the JSBSim plant's: ``reset(context)`` and
``step(elevator_deg)``, both returning a :class:`PlantState`.

Geometry (§IV-B): ``d = V_E (t_f - t)`` is the slant distance from the CG to
the runway's beginning, ``V_E`` the ground speed (held constant by the model),
and::

    (px, pz) = d (-cos(theta_p + gamma_R), -sin(theta_p + gamma_R))
    (vx, vz) = V_E (cos(theta_v + gamma_R), sin(theta_v + gamma_R))

Two parameters are properties of the scenario rather than of the airframe,
so they are computed here and override whatever the given ``ModelParams`` say:

* ``t_f = d0 / V_E`` with ``d0`` the slant distance at t = 0, so the geometry
  and the model agree at the start;
* ``C_w = fx * runway.width_m / V_E`` [px s] with ``fx = (width_px / 2) /
  tan(hfov / 2)``: eq. (14) with ``mu = fx * width`` for a pinhole camera,
  ``z = mu / d = C_w / (t_f - t)``.

The other eight (dynamic) parameters are taken from ``params`` as given.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from harness.estimation import model as M
from harness.config import ModelParams, PlantState, Pose
from harness.errors import PlantError
from harness.interfaces import Command, as_command
from harness.settings import Settings, setting


def focal_length_px(scenario) -> float:
    """Horizontal focal length ``fx`` [px] of the scenario's pinhole camera."""
    cam = scenario.camera
    return (cam.width_px / 2.0) / math.tan(math.radians(cam.hfov_deg) / 2.0)


def ground_speed_mps(scenario) -> float:
    """``V_E``: the start airspeed minus the headwind (level flight at t = 0)."""
    return scenario.start.airspeed_mps - scenario.wind.headwind_mps


def start_position_m(scenario) -> tuple[float, float]:
    """CG position ``(px, pz)`` at t = 0 in the runway frame."""
    gamma_r = scenario.glide_slope.gamma_r_rad
    px = -scenario.start.distance_m
    pz = scenario.start.distance_m * math.tan(-gamma_r) + scenario.start.height_offset_m
    return px, pz


def true_params(scenario, params: ModelParams) -> ModelParams:
    """``params`` with ``t_f`` and ``C_w`` replaced by the scenario's values."""
    v_e = ground_speed_mps(scenario)
    if not v_e > 0:
        raise PlantError(f"ground speed {v_e} m/s is not positive")
    px, pz = start_position_m(scenario)
    d0 = math.hypot(px, pz)
    return replace(params, t_f=d0 / v_e,
                   C_w=focal_length_px(scenario) * scenario.runway.width_m / v_e)


@dataclass(frozen=True)
class LinearPlantSettings(Settings):
    """The ``linear`` plant's settings."""

    params: ModelParams | None = setting(
        None, doc="true parameters (mapping of the 10 keys; t_f and C_w follow from the geometry), "
                  "else the airframe's linear_model")


class LinearPlant:
    """The reduced-order model stepped exactly once per frame period.

    Parameters
    ----------
    params : ModelParams, optional
        dynamic parameters; ``t_f`` and ``C_w`` are overridden (see the module
        docstring); the parameters actually simulated are :attr:`params`.
        None: the airframe's ``linear_model``.
    """

    kind = "linear"
    Settings = LinearPlantSettings
    #: the reduced-order model is longitudinal: a lateral command is not flown
    lateral_axis = False
    #: the camera sits at the model's reference point
    camera_lever_arm_m = 0.0

    def __init__(self, params: ModelParams | None = None):
        self.settings = LinearPlantSettings(params=params)
        self.scenario = None
        self.params = None
        self._x = None
        self._k = 0
        self._elevator_deg = 0.0

    def info(self) -> dict:
        """Facts for summary.json: the simulated parameters."""
        return {"true_params": self.params.as_dict()}

    @property
    def x(self) -> np.ndarray:
        """The model state ``(theta_p, theta_v, theta, theta_dot)`` (a copy)."""
        if self._x is None:
            raise PlantError("reset() has not been called")
        return self._x.copy()

    @property
    def frame(self) -> int:
        return self._k

    def reset(self, context) -> PlantState:
        """Put the model at the context's initial state."""
        params = self.settings.params or context.aircraft.linear_model
        if params is None:
            raise PlantError(f"the linear plant needs plant.params or aircraft {context.aircraft.name!r} "
                             "linear_model (see scripts/identify_linear_model.py)")
        self.scenario = context
        self.params = true_params(context, params)
        self._a = self.params.as_array()
        self.tau_s = context.frame_period_s
        self.v_e = ground_speed_mps(context)
        self.gamma_r = context.glide_slope.gamma_r_rad
        px, pz = start_position_m(self.scenario)
        theta_p = math.atan2(-pz, -px) - self.gamma_r
        start = self.scenario.start
        self._x = np.array([theta_p, -self.gamma_r, math.radians(start.pitch_deg),
                            math.radians(start.pitch_rate_degps)])
        self._k = 0
        self._elevator_deg = 0.0
        self._arrived = False
        return self.state()

    def step(self, command: Command) -> PlantState:
        """Hold the command's elevator (clipped to the aircraft's range) for one frame period
        (the model is exact only at its own period); the model has no lateral axis, so its
        aileron and rudder are not flown (:attr:`lateral_axis`)."""
        if self._x is None:
            raise PlantError("reset() has not been called")
        elevator_deg = as_command(command).elevator_deg
        if not math.isfinite(elevator_deg):
            raise PlantError(f"elevator command {elevator_deg} is not finite")
        ac = self.scenario.aircraft
        de = min(max(float(elevator_deg), ac.elevator_min_deg), ac.elevator_max_deg)
        t = self._k * self.tau_s
        if not t + self.tau_s < self.params.t_f:
            # The model's path ends at the runway's beginning (d = 0 at t_f): the
            # aircraft has arrived there. Report contact and stop the model.
            self._arrived = True
            self._elevator_deg = de
            return self.state()
        x = M.step_state(self._x, math.radians(de), self._a, self._k, self.tau_s)
        if not np.all(np.isfinite(x)):
            raise PlantError(f"non-finite state {x} at frame {self._k + 1}")
        self._x = x
        self._k += 1
        self._elevator_deg = de
        return self.state()

    def state(self) -> PlantState:
        theta_p, theta_v, theta, q = self._x
        t = self._k * self.tau_s
        d = self.v_e * (self.params.t_f - t)
        phi = theta_p + self.gamma_r
        px, pz = -d * math.cos(phi), -d * math.sin(phi)
        gam = theta_v + self.gamma_r
        vx, vz = self.v_e * math.cos(gam), self.v_e * math.sin(gam)
        # air-relative velocity: the headwind blows against +x
        vax = vx + self.scenario.wind.headwind_mps
        airspeed = math.hypot(vax, vz)
        alpha = theta - math.atan2(vz, vax)
        return PlantState(
            t_s=t, px_m=px, pz_m=pz, vx_mps=vx, vz_mps=vz, theta_rad=theta, q_radps=q,
            airspeed_mps=airspeed, alpha_rad=alpha,
            camera=Pose(px, 0.0, pz, 0.0, theta, 0.0),
            on_ground=pz <= 0.0 or self._arrived, elevator_deg=self._elevator_deg,
            # a point model: its contact counts as the main gear's
            contact_parts=("main",) if pz <= 0.0 or self._arrived else ())
