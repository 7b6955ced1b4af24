"""Data types every component shares, and the world's settings.

The world (runway, glide slope, wind, start, airframe, physics step) is read
by several components, so its settings are declared here, with their units
and bounds (:func:`harness.settings.setting`); each component declares its
own settings in its own module. No YAML here (``harness.scenario.loader``
parses files). Units are in the field names; angles are radians unless a name
ends in ``_deg``.

Frames
------
Runway frame (§IV-A of the paper): origin at the runway's beginning on its
centre line, ``x`` along the runway (the runway is at ``x >= 0``), ``y`` to the
left looking down the runway, ``z`` up. The aircraft approaches from ``x < 0``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from harness.settings import Settings, setting

#: Order of the reduced-order model's parameter vector ``a`` (§VI).
PARAM_KEYS = (
    "t_f",
    "C_v_to_v",
    "C_v_to_q",
    "C_theta_to_v",
    "theta_0",
    "C_theta_to_q",
    "C_q_to_q",
    "C_de_to_q",
    "delta_0",
    "C_w",
)


@dataclass(frozen=True)
class ModelParams:
    """Parameters ``a`` of the reduced-order model (§IV-B, §VI).

    ``t_f`` [s] is the time (from the start of the run, t = 0) at which the
    aircraft is expected to reach the runway's beginning. ``theta_0`` [rad] the
    pitch at which the flight path holds the slope. ``delta_0`` [rad] the
    elevator offset. ``C_w`` [px s] the width constant of eq. (14). The other
    coefficients are in 1/s or 1/s^2 as their equation implies (the elevator
    input of the model is in radians).
    """

    t_f: float
    C_v_to_v: float
    C_v_to_q: float
    C_theta_to_v: float
    theta_0: float
    C_theta_to_q: float
    C_q_to_q: float
    C_de_to_q: float
    delta_0: float
    C_w: float

    def as_array(self):
        import numpy as np

        return np.array([getattr(self, k) for k in PARAM_KEYS], dtype=float)

    @classmethod
    def from_array(cls, a) -> "ModelParams":
        return cls(**{k: float(v) for k, v in zip(PARAM_KEYS, a)})

    def as_dict(self) -> dict:
        return {k: float(getattr(self, k)) for k in PARAM_KEYS}


@dataclass(frozen=True)
class RunwayConfig(Settings):
    """Runway rectangle from x = 0 to ``length_m``, ``width_m`` wide, and a
    transverse marker bar from ``marker_distance_m`` to
    ``marker_distance_m + marker_depth_m``."""

    width_m: float = setting(20.0, unit="m", lo=0, lo_open=True, hi=500, doc="runway width")
    length_m: float = setting(1000.0, unit="m", lo=0, lo_open=True, hi=10000,
                              doc="runway length from its beginning (x = 0)")
    marker_distance_m: float = setting(200.0, unit="m", doc="transverse marker bar (phi_e) from the beginning")
    marker_depth_m: float = setting(4.0, unit="m", lo=0, lo_open=True, hi=100, doc="marker bar depth")
    background_level: int = setting(0, lo=0, hi=255, doc="grey level of the ground")
    runway_level: int = setting(255, lo=0, hi=255, doc="grey level of the runway surface")
    marker_level: int = setting(128, lo=0, hi=255, doc="grey level of the marker bar")
    sky_level: int = setting(200, lo=0, hi=255, doc=(
        "grey level of the sky above the horizon (painted with `camera.horizon: true`)"))

    def problems(self) -> list[str]:
        out = []
        if not (0 < self.marker_distance_m < self.length_m - self.marker_depth_m):
            out.append(f"marker_distance_m: {self.marker_distance_m!r} must lie inside the runway "
                       f"(0, {self.length_m - self.marker_depth_m:g}) m")
        levels = {"background_level": self.background_level, "runway_level": self.runway_level,
                  "marker_level": self.marker_level}
        if len(set(levels.values())) != 3:
            out.append(f"levels: background, runway and marker grey levels must differ, got {levels}")
        return out


@dataclass(frozen=True)
class TurbulenceConfig(Settings):
    """JSBSim turbulence (``atmosphere/turb-type`` 3, Milspec/Tustin)."""

    enabled: bool = setting(False, doc="JSBSim Milspec/Tustin turbulence")
    severity: int = setting(0, lo=0, hi=7, doc="``atmosphere/turbulence/milspec/severity`` (0 off ... 7 extreme)")
    wind_at_20ft_mps: float = setting(0.0, unit="m/s", lo=0, hi=40,
                                      doc="wind speed at 20 ft for the turbulence model")


@dataclass(frozen=True)
class GustConfig(Settings):
    """One JSBSim cosine gust (``atmosphere/cosine-gust/*``, local frame)."""

    t_s: float = setting(doc="time the gust starts", unit="s", lo=0)
    magnitude_mps: float = setting(doc="peak speed of the gust", unit="m/s", lo=0, hi=30)
    direction: str = setting("head", choices=("head", "tail", "up", "down", "left", "right"),
                             doc="against the flight, with it, up, down, or across it from the left or the right")
    ramp_s: float = setting(0.5, unit="s", lo=0, lo_open=True, hi=60, doc="ramp-up and ramp-down time")
    steady_s: float = setting(1.0, unit="s", lo=0, hi=60, doc="time at the peak")


@dataclass(frozen=True)
class WindConfig(Settings):
    """The steady wind as its components along and across the runway, turbulence and gusts."""

    headwind_mps: float = setting(0.0, unit="m/s", lo=-30, hi=30,
                                  doc="steady horizontal wind against the flight; negative = tailwind")
    crosswind_mps: float = setting(0.0, unit="m/s", lo=-15, hi=15, doc=(
        "steady horizontal wind across the runway, from the right positive (it blows toward the left, +y); "
        "the c172p's maximum demonstrated crosswind is 7.7 m/s (15 kt)"))
    turbulence: TurbulenceConfig = setting(factory=TurbulenceConfig, doc="JSBSim turbulence")
    gusts: tuple[GustConfig, ...] = setting((), doc="JSBSim cosine gusts, in time order")


@dataclass(frozen=True)
class StartConfig(Settings):
    distance_m: float = setting(250.0, unit="m", hi=20000,
                                doc="ground distance from the CG to the runway beginning (> 0)")
    airspeed_mps: float = setting(36.0, unit="m/s", lo=15, hi=80, doc="true airspeed at t = 0")
    height_offset_m: float = setting(0.0, unit="m", doc="CG height above the glide slope at t = 0")
    pitch_deg: float = setting(0.0, unit="deg", lo=-30, hi=30, doc="initial pitch")
    pitch_rate_degps: float = setting(0.0, unit="deg/s", lo=-30, hi=30, doc="initial pitch rate")
    lateral_offset_m: float = setting(0.0, unit="m", lo=-100, hi=100, doc=(
        "CG offset from the runway's centre line at t = 0, to the left positive (the runway's beginning "
        "must be inside the camera's horizontal field of view)"))
    heading_deg: float = setting(0.0, unit="deg", lo=-20, hi=20,
                                 doc="heading from the runway axis at t = 0, nose left positive")
    bank_deg: float = setting(0.0, unit="deg", lo=-15, hi=15, doc="bank at t = 0, right wing down positive")
    wait_for_runway: bool = setting(True, doc=(
        "false: the phases are timed from t = 0 (the paper); true: the elevator holds trim (phase "
        "acquiring) until the first frame with a measurement, and the excitation, the estimator, the "
        "controller and the flare are timed from that frame (for starts beyond the camera's range; a "
        "runway never measured then ends the run by contact or timeout, not lost_runway)"))

    def problems(self) -> list[str]:
        if self.distance_m <= 0:
            return [f"distance_m: {self.distance_m!r} puts the aircraft at or past the runway "
                    "beginning (must be > 0)"]
        return []


@dataclass(frozen=True)
class GlideSlopeConfig(Settings):
    ratio: float = setting(9.0, lo=2, hi=100, doc="9 means a 1:9 slope (height : ground distance)")

    @property
    def gamma_r_rad(self) -> float:
        """The (negative) desired glide-slope angle gamma_R of §IV-B."""
        return -math.atan(1.0 / self.ratio)


@dataclass(frozen=True)
class SimConfig(Settings):
    dt_s: float = setting(0.01, unit="s", lo=0, lo_open=True, hi=0.1, doc=(
        "physics step; at most 100 steps per camera frame and 1,000,000 per run (`stop.max_time_s` / `sim.dt_s`)"))


@dataclass(frozen=True)
class AircraftConfig(Settings):
    """An airframe. The defaults are JSBSim's stock c172p as flown here;
    ``aircraft/c172p.yaml`` documents the same values (a test keeps them equal)."""

    name: str = setting("c172p", doc="airframe name")
    jsbsim_model: str = setting("c172p", doc="JSBSim aircraft model")
    camera_offset_x_m: float = setting(1.9, unit="m", lo=-20, hi=20,
                                       doc="camera mount ahead of the CG, body x")
    camera_offset_z_m: float = setting(0.0, unit="m", lo=-20, hi=20, doc="camera mount above the CG, body z")
    elevator_min_deg: float = setting(-28.0, unit="deg", doc="elevator at normalized command -1")
    elevator_max_deg: float = setting(23.0, unit="deg", doc="elevator at normalized command +1")
    empty_weight_lb: float = setting(1500.0, unit="lb", lo=0, doc="empty weight")
    fuel_lb: float = setting(200.0, unit="lb", lo=0, doc="fuel carried")
    load_stations: tuple[int, ...] = setting((0, 1), doc="JSBSim point-mass stations that take the load")
    min_weight_lb: float = setting(1880.0, unit="lb", lo=0, doc="lightest flyable total weight")
    max_weight_lb: float = setting(2600.0, unit="lb", lo=0, doc="heaviest flyable total weight")
    cg_height_on_ground_m: float = setting(1.5, unit="m", lo=0, doc="CG height with the gear on the ground")
    main_gear_x_m: float = setting(-0.437, unit="m", lo=-10, hi=10,
                                   doc="main gear ahead of the CG, body x (c172p.xml: 58.2 in vs the CG's 41.0 in)")
    main_gear_half_track_m: float = setting(1.092, unit="m", lo=0, hi=10,
                                            doc="each main wheel's distance from the centre line, body y (c172p.xml: 43 in)")
    linear_model: ModelParams | None = setting(
        factory=lambda: ModelParams(t_f=8.11414, C_v_to_v=1.46534, C_v_to_q=15.4033, C_theta_to_v=1.81655,
                                    theta_0=0.0328818, C_theta_to_q=-18.0005, C_q_to_q=-3.47621,
                                    C_de_to_q=-9.53963, delta_0=0.0272345, C_w=719.982),
        doc="reduced-order model identified against this airframe (scripts/identify_linear_model.py)")

    def problems(self) -> list[str]:
        if self.elevator_min_deg >= 0 or self.elevator_max_deg <= 0:
            return [f"elevator_min_deg: elevator range [{self.elevator_min_deg}, {self.elevator_max_deg}] "
                    "deg must contain 0"]
        return []


@dataclass(frozen=True)
class Pose:
    """Full pose of the camera (or CG) in the runway frame.

    Attitude is roll, pitch, yaw of the body axes relative to the runway
    frame (x forward along the runway, y left, z up): yaw positive to the
    left, pitch positive nose up, roll positive right wing down.
    """

    x_m: float
    y_m: float
    z_m: float
    roll_rad: float
    pitch_rad: float
    yaw_rad: float


@dataclass(frozen=True)
class PlantState:
    """What a plant reports after each step (runway frame, §IV-A)."""

    t_s: float
    px_m: float
    pz_m: float
    vx_mps: float
    vz_mps: float
    theta_rad: float
    q_radps: float
    airspeed_mps: float
    alpha_rad: float
    #: pose of the camera (ahead of the CG); the truth for soundness checks
    camera: Pose
    on_ground: bool = False
    py_m: float = 0.0
    #: velocity across the runway [m/s], to the left positive
    vy_mps: float = 0.0
    roll_rad: float = 0.0
    yaw_rad: float = 0.0
    #: elevator deflection actually applied [deg]
    elevator_deg: float = 0.0
    #: what touches the ground now: any of "main" (main gear), "nose" (nose gear),
    #: "structure" (wing tip, tail, nose skid); empty in the air
    contact_parts: tuple[str, ...] = ()
    #: throttle command [0-1] and engine speed [rpm] (0 power-off)
    throttle: float = 0.0
    engine_rpm: float = 0.0

