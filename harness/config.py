"""Frozen configuration dataclasses shared by every component.

These are plain data: no YAML here (``harness.experiment.scenario`` parses and validates
files and builds these objects). Units are in the field names; angles are
radians unless a name ends in ``_deg``.

Frames
------
Runway frame (§IV-A of the paper): origin at the runway's beginning on its
centre line, ``x`` along the runway (the runway is at ``x >= 0``), ``y`` to the
left looking down the runway, ``z`` up. The aircraft approaches from ``x < 0``.
"""

from __future__ import annotations

from dataclasses import dataclass, field, fields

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
class CameraConfig:
    """Pinhole camera; principal point at the image centre."""

    width_px: int = 640
    height_px: int = 480
    hfov_deg: float = 32.0
    vfov_deg: float = 24.0
    fps: float = 50.0

    # Intrinsics, pixel centres at integer coordinates (OpenCV's convention):
    # the principal point is the image centre, (W - 1) / 2, (H - 1) / 2.
    @property
    def fx_px(self) -> float:
        import math

        return (self.width_px / 2.0) / math.tan(math.radians(self.hfov_deg) / 2.0)

    @property
    def fy_px(self) -> float:
        import math

        return (self.height_px / 2.0) / math.tan(math.radians(self.vfov_deg) / 2.0)

    @property
    def cx_px(self) -> float:
        return (self.width_px - 1) / 2.0

    @property
    def cy_px(self) -> float:
        return (self.height_px - 1) / 2.0


@dataclass(frozen=True)
class RunwayConfig:
    """Runway rectangle from x = 0 to ``length_m``, ``width_m`` wide, and a
    transverse marker bar from ``marker_distance_m`` to
    ``marker_distance_m + marker_depth_m``."""

    width_m: float = 20.0
    length_m: float = 1000.0
    marker_distance_m: float = 200.0
    marker_depth_m: float = 4.0
    #: grey levels (0-255) of the background, runway surface and marker bar
    background_level: int = 0
    runway_level: int = 255
    marker_level: int = 128


@dataclass(frozen=True)
class TurbulenceConfig:
    """JSBSim turbulence (``atmosphere/turb-type`` 3, Milspec/Tustin)."""

    enabled: bool = False
    #: ``atmosphere/turbulence/milspec/severity`` (0 off ... 7 extreme)
    severity: int = 0
    #: ``atmosphere/turbulence/milspec/windspeed_at_20ft_AGL-fps`` in m/s
    wind_at_20ft_mps: float = 0.0


@dataclass(frozen=True)
class GustConfig:
    """One JSBSim cosine gust (``atmosphere/cosine-gust/*``, local frame)."""

    #: time the gust starts [s]
    t_s: float
    #: peak speed of the gust [m/s]
    magnitude_mps: float
    #: ``head`` (against the flight), ``tail``, ``up`` or ``down``
    direction: str = "head"
    #: ramp-up, steady and ramp-down durations [s]
    ramp_s: float = 0.5
    steady_s: float = 1.0


@dataclass(frozen=True)
class WindConfig:
    #: steady horizontal wind against the direction of flight; negative = tailwind
    headwind_mps: float = 0.0
    turbulence: TurbulenceConfig = field(default_factory=TurbulenceConfig)
    #: discrete gusts, in time order
    gusts: tuple[GustConfig, ...] = ()


@dataclass(frozen=True)
class StartConfig:
    #: distance along the ground from the aircraft's CG to the runway beginning
    distance_m: float = 250.0
    #: true airspeed at t = 0
    airspeed_mps: float = 36.0
    #: height of the CG above the glide slope at t = 0 (0 = on the slope)
    height_offset_m: float = 0.0
    #: initial pitch and pitch rate
    pitch_deg: float = 0.0
    pitch_rate_degps: float = 0.0


@dataclass(frozen=True)
class GlideSlopeConfig:
    #: 9 means a 1:9 slope (height : ground distance)
    ratio: float = 9.0

    @property
    def gamma_r_rad(self) -> float:
        """The (negative) desired glide-slope angle gamma_R of §IV-B."""
        import math

        return -math.atan(1.0 / self.ratio)


#: smallest estimator window [frames] that leaves modeling errors to fit the 10 parameters
MIN_ESTIMATOR_WINDOW = 12


@dataclass(frozen=True)
class EstimatorConfig:
    #: ``quantized`` (§II), ``basic`` (interval centres) or ``oracle`` (true y, z)
    kind: str = "quantized"
    #: time [s] at which estimation starts (data are collected from t = 0)
    start_s: float = 2.0
    #: alternating-minimization iterations per new frame
    iterations: int = 2
    #: observability index r of eq. (3)
    observability_index: int = 2
    #: ``"all"`` (full batch, the paper's reference) or a number of frames
    #: (>= :data:`MIN_ESTIMATOR_WINDOW`)
    window: object = "all"
    #: residual weighting: ``"interval"`` (by typical interval width) or ``"none"`` (the paper's sum)
    weighting: str = "interval"
    #: initial parameter guess; None derives one from the first frames
    initial: ModelParams | None = None


@dataclass(frozen=True)
class ControllerConfig:
    #: MPC horizon H in frames (150 = 3 s at 50 fps)
    horizon: int = 150
    #: elevator limit, symmetric about zero deflection [deg]
    elevator_limit_deg: float = 12.0
    #: time [s] at which the MPC takes over from the excitation
    engage_s: float = 3.0
    #: ``"soft"``: terminal constraint with an exact penalty when it cannot be met
    terminal: str = "soft"
    #: exact-penalty weight on the terminal-constraint violation (scaled units)
    terminal_penalty: float = 1.0e4
    #: 0: the MPC's state is the estimator's outputs at the latest two frames (the
    #: paper). L > 0: the state is recovered at frame k - L, where the outputs are
    #: pinned by model residuals on both sides, and predicted to frame k through
    #: the estimated model with the known elevator inputs.
    state_lag_frames: int = 0


@dataclass(frozen=True)
class ExcitationStep:
    t_s: float
    elevator_deg: float


@dataclass(frozen=True)
class ExcitationConfig:
    """Open-loop elevator step sequence (§VII): the elevator takes each
    step's value from its time on, until the next step or the MPC."""

    # Starting level at alpha = 0, below the glide's trim alpha, the c172p
    # pitches up by itself (about 5 deg in 0.5 s at zero deflection), which would
    # push the runway's beginning out of the bottom of a 24-deg-tall image. The
    # sequence therefore opens nose down, then alternates about trim.
    steps: tuple[ExcitationStep, ...] = (
        ExcitationStep(0.0, 4.0),
        ExcitationStep(0.6, 0.0),
        ExcitationStep(1.2, 3.0),
        ExcitationStep(1.8, -1.0),
        ExcitationStep(2.4, 1.0),
    )
    #: scale applied to every step's elevator value (sweeps vary it)
    amplitude_scale: float = 1.0

    def elevator_deg_at(self, t_s: float) -> float:
        value = 0.0
        for step in self.steps:
            if t_s + 1e-9 >= step.t_s:
                value = step.elevator_deg
        return value * self.amplitude_scale


@dataclass(frozen=True)
class SimConfig:
    #: physics time step
    dt_s: float = 0.01


@dataclass(frozen=True)
class StopConfig:
    #: end the run at this time whatever happens
    max_time_s: float = 60.0
    #: keep simulating this long after the first gear contact
    ground_time_s: float = 0.2
    #: a gear contact with a sink rate above this is a crash. The paper's
    #: controller has no flare, so it meets the ground at the slope's own sink
    #: rate (ground speed / 9: 3.4 m/s in a 5 m/s headwind, 4 m/s in calm air),
    #: above the 2.6 m/s FAR-23 limit for the c172's wing loading; such
    #: contacts are reported as ``hard_landing``, and ``crash`` is kept for
    #: contacts well beyond it or a structure touching the ground.
    crash_sink_mps: float = 5.0
    #: contacts above this sink rate are flagged ``hard_landing``
    hard_landing_sink_mps: float = 2.6
    #: end (``lost_runway``) after this many consecutive frames without a detection
    #: while the controller still needs the camera
    lost_frames: int = 50
    #: the CG sinking below this height AGL without gear contact is a crash
    min_height_m: float = -1.0


@dataclass(frozen=True)
class LinearPlantConfig:
    """True parameters of the reduced-order model (``plant.kind: linear``).

    ``None`` fields take the documented identification against the c172p
    (``aircraft/<name>.yaml``'s ``linear_model``).
    """

    params: ModelParams | None = None


@dataclass(frozen=True)
class PlantConfig:
    kind: str = "jsbsim"
    linear: LinearPlantConfig = field(default_factory=LinearPlantConfig)


@dataclass(frozen=True)
class WingLevelerGains:
    """True-state lateral hold (outside the paper's scope)."""

    roll_p: float = 2.0
    roll_d: float = 0.5
    heading_p: float = 1.0
    yaw_rate_d: float = 0.5


@dataclass(frozen=True)
class AircraftConfig:
    name: str = "c172p"
    jsbsim_model: str = "c172p"
    #: camera mount from the CG in body axes (x forward, z up) [m]
    camera_offset_x_m: float = 1.5
    camera_offset_z_m: float = 0.0
    #: elevator deflection at normalized command -1 and +1 (positive = trailing edge down)
    elevator_min_deg: float = -28.0
    elevator_max_deg: float = 23.0
    #: empty weight and fuel the airframe carries
    empty_weight_lb: float = 1500.0
    fuel_lb: float = 200.0
    #: JSBSim point-mass stations that absorb the load to reach ``weight_lb``
    load_stations: tuple[int, ...] = (0, 1)
    min_weight_lb: float = 1880.0
    max_weight_lb: float = 2600.0
    #: height of the CG above the ground with the gear on the ground [m]
    cg_height_on_ground_m: float = 1.5
    wing_leveler: WingLevelerGains = field(default_factory=WingLevelerGains)
    #: identified reduced-order model (see scripts/identify_linear_model.py)
    linear_model: ModelParams | None = None


@dataclass(frozen=True)
class FaultsConfig:
    """Fault injection; everything off by default."""

    dropout_prob: float = 0.0
    dropout_burst_frames: int = 1
    salt_prob: float = 0.0
    noise_sigma: float = 0.0
    blur_px: float = 0.0
    occlusion_fraction: float = 0.0
    duplicate_prob: float = 0.0
    #: the detector's robust mode (nearest-level classification, salt filter,
    #: margins widened by max(1, ceil(2 blur_px)) px): containment is measured,
    #: not proven; off = strict mode, which rejects any non-clean frame
    robust_detector: bool = False


@dataclass(frozen=True)
class Scenario:
    name: str = "base"
    seed: int = 0
    plant: PlantConfig = field(default_factory=PlantConfig)
    aircraft: AircraftConfig = field(default_factory=AircraftConfig)
    wind: WindConfig = field(default_factory=WindConfig)
    start: StartConfig = field(default_factory=StartConfig)
    glide_slope: GlideSlopeConfig = field(default_factory=GlideSlopeConfig)
    weight_lb: float = 2405.0
    camera: CameraConfig = field(default_factory=CameraConfig)
    runway: RunwayConfig = field(default_factory=RunwayConfig)
    estimator: EstimatorConfig = field(default_factory=EstimatorConfig)
    controller: ControllerConfig = field(default_factory=ControllerConfig)
    excitation: ExcitationConfig = field(default_factory=ExcitationConfig)
    sim: SimConfig = field(default_factory=SimConfig)
    stop: StopConfig = field(default_factory=StopConfig)
    faults: FaultsConfig = field(default_factory=FaultsConfig)

    @property
    def frame_period_s(self) -> float:
        return 1.0 / self.camera.fps

    @property
    def steps_per_frame(self) -> int:
        return int(round(self.frame_period_s / self.sim.dt_s))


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
    roll_rad: float = 0.0
    yaw_rad: float = 0.0
    #: elevator deflection actually applied [deg]
    elevator_deg: float = 0.0


def dataclass_field_names(cls) -> tuple[str, ...]:
    return tuple(f.name for f in fields(cls))
