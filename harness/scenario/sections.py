"""The scenario: the world's settings and one section per component.

Each component section has ``kind`` (a built-in name or
``"package.module:ClassName"``, :mod:`harness.registry`), the keys the loop
itself reads (the controller's engagement time and elevator limit, the
estimator's start, the camera's geometry), and ``settings``: the component's
own keys, built into its ``Settings`` class (or kept as a mapping for a class
without one) and passed to its constructor as keyword arguments.

Every bound lives next to its setting (:func:`harness.settings.setting`);
:meth:`Scenario.problems` holds the checks that span sections.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from types import MappingProxyType
from typing import Any, Mapping

from harness import registry
from harness.config import (AircraftConfig, GlideSlopeConfig, RunwayConfig, SimConfig, StartConfig,
                            WindConfig)
import re

from harness.scenario import limits as L
from harness.scenario.procedure import ExcitationConfig, StopConfig
from harness.settings import Settings, describe, setting
from harness.vision.camera import CameraConfig
from harness.vision.faults import FaultsConfig
from harness.vision.measurement import MeasurementConfig


@dataclass(frozen=True)
class PluginOptions:
    """The settings of a plug-in class that declares no ``Settings``: its
    constructor's keyword arguments, as the scenario gives them."""

    options: Mapping[str, Any] = dataclasses.field(default_factory=dict)

    def as_kwargs(self) -> dict:
        return dict(self.options)


@dataclass(frozen=True)
class GivenInstance:
    """A component handed over already constructed (the Python API's ``{"kind": instance}``):
    the run uses this very object, calling its ``reset`` at the start of each run."""

    instance: Any

    def as_kwargs(self) -> dict:
        return {}


def settings_kwargs(settings) -> dict:
    """The constructor keyword arguments a section's ``settings`` stand for."""
    if settings is None or isinstance(settings, GivenInstance):
        return {}
    if isinstance(settings, PluginOptions):
        return settings.as_kwargs()
    return {f.name: getattr(settings, f.name) for f in dataclasses.fields(settings)}


def resolved_settings(section, where=None):
    """``section.settings``, or the kind's defaults when None (a Scenario built in Python)."""
    if section.settings is not None:
        return section.settings
    component = registry.resolve(section.ROLE, section.kind, [where] if where else [])
    settings_cls = getattr(component, "Settings", None)
    if settings_cls is not None and dataclasses.is_dataclass(settings_cls):
        return settings_cls()
    return PluginOptions()


def _fits_on_request(kind: str) -> bool:
    """Whether the estimator ``kind`` takes a measurement without fitting (``step(..., fit=False)``)."""
    import inspect

    try:
        cls = registry.resolve("estimator", kind)
        return "fit" in inspect.signature(cls.step).parameters
    except (registry.PluginError, TypeError, ValueError):
        return True   # an estimator that does not resolve is reported at its kind


@dataclass(frozen=True)
class PlantSection(Settings):
    ROLE = "plant"
    kind: str = setting("jsbsim", doc="`jsbsim` (c172p), `linear` (reduced-order model) or 'module:Class'")
    settings: Any = None


@dataclass(frozen=True)
class CameraSection(CameraConfig):
    ROLE = "camera"
    kind: str = setting("pinhole", doc="`pinhole` (OpenCV rasterizer) or 'module:Class'")
    settings: Any = None


@dataclass(frozen=True)
class DetectorSection(Settings):
    ROLE = "detector"
    kind: str = setting("interval", doc="`interval` (sound pixel intervals) or 'module:Class'")
    settings: Any = None


@dataclass(frozen=True)
class EstimatorSection(Settings):
    ROLE = "estimator"
    kind: str = setting("quantized", doc=(
        "`quantized`, `basic`, `oracle` (true outputs), `prior` (the aircraft's offline model, no online "
        "estimation of the dynamics) or 'module:Class'"))
    start_s: float = setting(2.0, unit="s", lo=0, doc="estimation starts (data collected from t = 0)")
    period_frames: int = setting(1, unit="frames", lo=1, hi=500, doc=(
        "the estimator's own clock: a fit starts after every period_frames-th frame (1: every frame)"))
    latency_frames: int = setting(0, unit="frames", lo=0, hi=500, doc=(
        "a fit started after frame k takes effect at frame k + latency_frames (0: inside frame k; "
        ">= 1: on a worker process, off the control path; the same bytes on any machine)"))
    settings: Any = None

    @property
    def on_own_clock(self) -> bool:
        """The fits run on the estimator's own clock (:mod:`harness.estimation.schedule`)."""
        return (self.period_frames, self.latency_frames) != (1, 0)


def run_cores(latency_frames: int, plan_latency_frames: int = 0) -> int:
    """The CPU cores a run keeps busy: the loop, the estimator's worker when its fits take
    effect later than their own frame (``estimator.latency_frames >= 1``), and the landing
    MPC's plan worker when it solves a frame ahead (``controller.plan_latency_frames >= 1``)."""
    return 1 + (int(latency_frames) >= 1) + (int(plan_latency_frames or 0) >= 1)


@dataclass(frozen=True)
class ControllerSection(Settings):
    ROLE = "controller"
    kind: str = setting("landing_mpc", doc=(
        "`landing_mpc` (tracks the slope to the flare), `paper_mpc` (§VI, the paper's) "
        "or 'module:Class'"))
    engage_s: float = setting(3.0, unit="s", lo=0, doc="the controller takes over from the excitation")
    elevator_limit_deg: float = setting(12.0, unit="deg", lo=0, lo_open=True, hi=30,
                                        doc="limit about trim the loop applies to every command")
    settings: Any = None


@dataclass(frozen=True)
class FlareSection(Settings):
    ROLE = "flare"
    kind: str = setting("exp_sink", doc=(
        "`exp_sink` (an exponential sink-rate schedule on the vision height bound), `none` (the "
        "paper: elevator held after disengagement) or 'module:Class'"))
    elevator_limit_deg: float = setting(20.0, unit="deg", lo=0, lo_open=True, hi=30,
                                        doc="limit about trim the loop applies in the flare")
    settings: Any = None


@dataclass(frozen=True)
class LateralSection(Settings):
    ROLE = "lateral"
    kind: str = setting("true_state_hold", doc=(
        "`true_state_hold` (a TRUE-STATE reference: wing leveler and heading hold on the plant's true "
        "bank and heading), `vision` (centre line, crab and decrab on the camera's lateral bounds) or "
        "'module:Class'"))
    settings: Any = None


#: the component sections, by role
SECTION_CLASSES = MappingProxyType({cls.ROLE: cls for cls in (
    PlantSection, CameraSection, DetectorSection, EstimatorSection, ControllerSection, FlareSection,
    LateralSection)})


@dataclass(frozen=True)
class Scenario(Settings):
    """A complete, validated experiment (what ``scenario.yaml`` of a run folder holds)."""

    name: str = setting("base", doc="scenario name (run folder `results/<name>/`): letters, digits, `.`, `_`, `-`, "
                                     "at most 100 characters, not starting with `.`")
    seed: int = setting(0, lo=0, hi=2**31 - 1, doc=(
        "seed of every random draw (faults; JSBSim's random seeds, which its turbulence follows: JSBSim's "
        "generator takes seeds 0 and 1 to the same state, so their turbulence is the same)"))
    plant: PlantSection = setting(factory=PlantSection, doc="the flight dynamics")
    aircraft: AircraftConfig = setting(factory=AircraftConfig,
                                       doc="a file in `aircraft/` (name) or an inline mapping")
    wind: WindConfig = setting(factory=WindConfig, doc="steady wind, turbulence, gusts")
    start: StartConfig = setting(factory=StartConfig, doc="initial state")
    glide_slope: GlideSlopeConfig = setting(factory=GlideSlopeConfig, doc="the reference path")
    weight_lb: float = setting(2405.0, unit="lb", doc="total weight (within the airframe's limits)")
    camera: CameraSection = setting(factory=CameraSection, doc="camera geometry and renderer")
    detector: DetectorSection = setting(factory=DetectorSection, doc="image to intervals")
    measurement: MeasurementConfig = setting(factory=MeasurementConfig, doc="pixel intervals to y1, y2, z")
    runway: RunwayConfig = setting(factory=RunwayConfig, doc="runway and marker geometry")
    estimator: EstimatorSection = setting(factory=EstimatorSection, doc="parameter and output estimator")
    controller: ControllerSection = setting(factory=ControllerSection, doc="elevator controller")
    flare: FlareSection = setting(factory=FlareSection, doc="from the slope to touchdown")
    lateral: LateralSection = setting(factory=LateralSection, doc="aileron and rudder, every frame")
    excitation: ExcitationConfig = setting(factory=ExcitationConfig, doc="open-loop elevator steps")
    sim: SimConfig = setting(factory=SimConfig, doc="physics")
    stop: StopConfig = setting(factory=StopConfig, doc="end of a run and its outcome")
    faults: FaultsConfig = setting(factory=FaultsConfig, doc="image fault injection")
    plugin_dirs: tuple[str, ...] = setting((), doc=(
        "folders searched for 'module:Class' plug-ins before sys.path (after the file's own folder); "
        "a run folder's scenario.yaml records its plug-ins' folders here"))

    def __post_init__(self):
        # a section built in Python without settings takes its kind's defaults, so
        # that a Scenario equals its own scenario.yaml read back
        for role in SECTION_CLASSES:
            section = getattr(self, role)
            if section.settings is None:
                object.__setattr__(self, role, dataclasses.replace(section, settings=resolved_settings(section)))
        super().__post_init__()

    @property
    def frame_period_s(self) -> float:
        return 1.0 / self.camera.fps

    @property
    def cores(self) -> int:
        """The CPU cores a run of this scenario keeps busy (:func:`run_cores`)."""
        return run_cores(self.estimator.latency_frames,
                         getattr(self.controller.settings, "plan_latency_frames", 0))

    @property
    def steps_per_frame(self) -> int:
        return int(round(self.frame_period_s / self.sim.dt_s))

    def problems(self) -> list[str]:
        """Checks that span sections (each bound of one key is declared with it)."""
        p: list[str] = []
        name = self.name
        if not name.strip():
            p.append("name: must not be empty")
        elif len(name) > L.MAX_NAME_CHARS:
            p.append(f"name: {describe(name)} is longer than {L.MAX_NAME_CHARS} characters")
        elif not re.fullmatch(L.NAME_PATTERN, name):
            p.append(f"name: {describe(name)} is not a safe folder name (letters, digits, '.', '_' "
                     "and '-' only, not starting with '.')")
        cam, dt, t_max = self.camera, self.sim.dt_s, self.stop.max_time_s
        ratio = (1.0 / cam.fps) / dt
        if ratio > L.MAX_STEPS_PER_FRAME * (1 + 1e-9):
            p.append(f"sim.dt_s: {dt!r} gives {ratio:.6g} physics steps per camera frame at "
                     f"camera.fps = {cam.fps!r} (at most {L.MAX_STEPS_PER_FRAME})")
        elif ratio < 1 - 1e-9 or abs(ratio - round(ratio)) > 1e-6:
            p.append(f"camera.fps: {cam.fps!r} gives a frame period of {1.0 / cam.fps:.6g} s, "
                     f"not a whole number of physics steps of sim.dt_s = {dt!r} s")
        elif t_max / dt > L.MAX_PHYSICS_STEPS * (1 + 1e-9):
            p.append(f"sim.dt_s: {dt!r} with stop.max_time_s = {t_max!r} asks for {t_max / dt:.6g} "
                     f"physics steps (at most {L.MAX_PHYSICS_STEPS:,})")
        if t_max * cam.fps > L.MAX_FRAMES * (1 + 1e-9):
            p.append(f"stop.max_time_s: {t_max!r} at camera.fps = {cam.fps!r} asks for {t_max * cam.fps:.6g} "
                     f"camera frames (at most {L.MAX_FRAMES:,})")
        rw = self.runway
        if cam.horizon and rw.sky_level in (rw.background_level, rw.runway_level, rw.marker_level):
            p.append(f"runway.sky_level: {rw.sky_level!r} is also the ground's, the runway's or the marker's grey "
                     "level (camera.horizon paints the sky: its level must differ)")
        st = self.start
        if st.distance_m > 0:
            h0 = st.distance_m / self.glide_slope.ratio + st.height_offset_m
            if h0 <= 2.0:
                p.append(f"start.height_offset_m: {st.height_offset_m!r} puts the aircraft {h0:.3g} m "
                         "above the ground (must be > 2 m)")
            # the runway's beginning in the camera's field of view at t = 0 (a lateral start)
            bearing_deg = math.degrees(math.atan2(-st.lateral_offset_m, st.distance_m)) - st.heading_deg
            half_fov_deg = 0.5 * self.camera.hfov_deg
            if abs(bearing_deg) >= half_fov_deg:
                p.append(f"start.lateral_offset_m: {st.lateral_offset_m!r} with start.heading_deg = {st.heading_deg!r} "
                         f"puts the runway's beginning {bearing_deg:+.3g} deg off the nose at "
                         f"{st.distance_m:g} m (the camera sees +-{half_fov_deg:g} deg)")
        lateral_start = {"wind.crosswind_mps": self.wind.crosswind_mps, "start.lateral_offset_m": st.lateral_offset_m,
                         "start.heading_deg": st.heading_deg, "start.bank_deg": st.bank_deg}
        if self.plant.kind == "linear":
            for key, value in lateral_start.items():
                if value != 0:
                    p.append(f"{key}: {value!r} needs a lateral axis; the linear plant has none (must be 0)")
        ground_speed = st.airspeed_mps - self.wind.headwind_mps
        if ground_speed <= 5:
            p.append(f"wind.headwind_mps: {self.wind.headwind_mps!r} leaves a ground speed of "
                     f"{ground_speed:g} m/s (must be > 5 m/s)")
        ac = self.aircraft
        if not (ac.min_weight_lb <= self.weight_lb <= ac.max_weight_lb):
            p.append(f"weight_lb: {self.weight_lb!r} is outside the {ac.name} limits "
                     f"[{ac.min_weight_lb:g}, {ac.max_weight_lb:g}] lb")
        ctl = self.controller
        if ctl.elevator_limit_deg > min(-ac.elevator_min_deg, ac.elevator_max_deg):
            p.append(f"controller.elevator_limit_deg: {ctl.elevator_limit_deg!r} exceeds the airframe's "
                     f"elevator range [{ac.elevator_min_deg:g}, {ac.elevator_max_deg:g}] deg")
        fl = self.flare
        if fl.kind != "none" and fl.elevator_limit_deg > min(-ac.elevator_min_deg, ac.elevator_max_deg):
            p.append(f"flare.elevator_limit_deg: {fl.elevator_limit_deg!r} exceeds the airframe's "
                     f"elevator range [{ac.elevator_min_deg:g}, {ac.elevator_max_deg:g}] deg")
        if ctl.engage_s < self.estimator.start_s:
            p.append(f"controller.engage_s: {ctl.engage_s!r} is before estimator.start_s = "
                     f"{self.estimator.start_s!r} (the MPC needs an estimate)")
        est = self.estimator
        if est.on_own_clock and not _fits_on_request(est.kind):
            p.append(f"estimator.period_frames: the estimator {describe(est.kind)} cannot run on its own clock "
                     "(its step takes no fit argument); keep period_frames 1 and latency_frames 0")
        ex = self.excitation
        if ex.random.enabled and ex.random.largest_deg * ex.amplitude_scale > ctl.elevator_limit_deg:
            p.append(f"excitation.random: steps up to {ex.random.largest_deg * ex.amplitude_scale:g} deg (scaled) "
                     f"exceed controller.elevator_limit_deg = {ctl.elevator_limit_deg:g}")
        for i, step in enumerate(ex.steps):
            scaled = step.elevator_deg * ex.amplitude_scale
            if abs(scaled) > ctl.elevator_limit_deg:
                p.append(f"excitation.steps[{i}].elevator_deg: {scaled!r} is outside "
                         f"[{-ctl.elevator_limit_deg:g}, {ctl.elevator_limit_deg:g}] (scaled, deg)")
        return p
