"""What a component must provide to fly in the closed loop.

Five roles, one stepping verb each; a scenario names the class of each role
with its section's ``kind`` (a built-in name or ``"package.module:ClassName"``,
see :mod:`harness.registry`). A class is constructed from the other keys of
its section as keyword arguments, then :meth:`reset` receives the
:class:`RunContext` when a run starts.

========== ============================== =====================================
role       verb                           built-ins
========== ============================== =====================================
Plant      ``step(elevator_deg)``         ``jsbsim``, ``linear``
Camera     ``render(pose)``               ``pinhole``
Detector   ``detect(image)``              ``interval``
Estimator  ``step(k, measurement, u)``    ``quantized``, ``basic``, ``oracle``
Controller ``step(obs)``                  ``paper_mpc``, ``landing_mpc``
Flare      ``step(obs)``                  ``none``, ``exp_sink``
========== ============================== =====================================

Optional members the loop uses when a component has them:

``counters() -> Mapping[str, int]``
    events worth counting (fallbacks, solver failures); they appear in
    ``summary.json``'s ``fallbacks``.
``log_columns: Mapping[str, object]`` and ``log() -> Mapping[str, object]``
    (controller) extra ``timeseries.csv`` columns with the value written on
    frames where the controller did not run.
``info() -> Mapping[str, object]``
    (plant) facts for ``summary.json`` (the trim, a linear plant's parameters).
``trim_elevator_deg`` and ``camera_lever_arm_m``
    (plant, after ``reset``) the trimmed elevator [deg] the run's commands are about, and the
    camera's distance ahead of the CG [m] (default: the aircraft's ``camera_offset_x_m``).
``stats() -> Mapping[str, object]``
    (controller) solver statistics for ``summary.json``'s ``controller_stats``.
``active = False``
    (flare) the flare is configured off: the loop flies without one.
``fitted_frames(keep) -> (frames, Y)``
    (estimator) its last fitted frames and output estimates, for the control path's state
    between updates on the estimator's own clock (:mod:`harness.estimation.schedule`).
``needs_truth = True``
    (estimator) the comparison ``oracle``: the loop passes it the true outputs, and
    under it the controller's and the flare's :class:`Observation` carries them as its
    ``measurement`` (zero-width intervals), so that an oracle run is flown on true outputs
    throughout. Otherwise no component ever receives a true state.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Mapping, NamedTuple, Protocol, runtime_checkable

import numpy as np

from harness.config import (AircraftConfig, GlideSlopeConfig, PlantState, Pose, RunwayConfig,
                            StartConfig, WindConfig)


class Interval(NamedTuple):
    """A closed interval ``(lo, hi)`` that contains the true value."""

    lo: float
    hi: float

    @property
    def width(self) -> float:
        return self.hi - self.lo

    @property
    def mid(self) -> float:
        return 0.5 * (self.lo + self.hi)


@dataclass(frozen=True)
class RunContext:
    """What every component may know about the run it is part of.

    Attributes
    ----------
    frame_period_s : float
        camera frame period tau [s]; frame ``k`` is at ``t = k tau``.
    steps_per_frame : int
        physics steps of ``sim_dt_s`` per frame.
    seed : int
        the run's seed (every random draw derives from it).
    camera, runway, glide_slope, wind, start, aircraft, weight_lb, sim_dt_s, faults
        the scenario's shared sections (``camera`` holds the pinhole
        geometry the detector and measurement model use).
    estimator_start_s, engage_s, elevator_limit_deg, flare_elevator_limit_deg : float
        when estimation starts, when the controller takes over, and the
        elevator limits [deg] about trim the loop applies to the controller's
        and the flare's commands.
    trim_elevator_deg : float or None
        the plant's trim (set after the plant's reset; None before).

    A component receives its own settings (its constructor's keyword arguments) and this
    context, never the whole scenario.
    """

    frame_period_s: float
    steps_per_frame: int
    seed: int
    camera: Any
    runway: RunwayConfig
    glide_slope: GlideSlopeConfig
    wind: WindConfig
    start: StartConfig
    aircraft: AircraftConfig
    weight_lb: float
    sim_dt_s: float
    faults: Any
    estimator_start_s: float
    engage_s: float
    elevator_limit_deg: float
    flare_elevator_limit_deg: float = float("nan")
    trim_elevator_deg: float | None = None


@dataclass(frozen=True)
class Observation:
    """What a controller sees at frame ``k`` (never a true state).

    Attributes
    ----------
    t : float
        time [s] of the frame.
    k : int
        frame index.
    phase : str
        the supervisor's phase (``mpc`` whenever the controller is stepped).
    elevator_deg : float
        the last command [deg from trim], applied over frame ``k-1 -> k``.
    estimate : Estimate or None
        the estimator's parameters and output estimates after frame ``k``
        (None before the estimator reports a usable estimate).
    measurement : Mapping[str, Interval] or None
        the CG-referenced ``y1``, ``y2``, ``z`` intervals of frame ``k`` as
        ``(lo, hi)`` pairs (:class:`Interval`); None when the runway was not seen.
        Under the ``oracle`` comparison (an estimator with ``needs_truth``) the
        true outputs of the frames the camera measured, as zero-width intervals.
    frame_period_s : float
        tau [s].
    height : Mapping[str, Interval] or None
        when a flare is configured: the camera's height above the runway ``h`` [m]
        and its pitch ``theta`` [rad], bounded from the runway's side edges
        (:mod:`harness.vision.height`); None when they cannot be bounded.
    height_level : Mapping[str, float] or None
        point estimates of the same ``h`` and ``theta`` if the roll were zero (the
        centres of their zero-roll bounds, inside ``height``'s intervals; not bounds);
        None when ``height`` is or when the zero-roll bounds are empty.
    """

    t: float
    k: int
    phase: str
    elevator_deg: float
    estimate: Any
    measurement: Mapping[str, Interval] | None
    frame_period_s: float
    height: Mapping[str, Interval] | None = None
    height_level: Mapping[str, float] | None = None


@runtime_checkable
class Plant(Protocol):
    """Flight dynamics. ``step`` holds the elevator [deg from trim] for one frame."""

    def reset(self, context: RunContext) -> PlantState: ...

    def step(self, elevator_deg: float) -> PlantState: ...


@runtime_checkable
class Camera(Protocol):
    """Renders the scene seen from a camera pose as a greyscale uint8 image."""

    def reset(self, context: RunContext) -> None: ...

    def render(self, pose: Pose) -> np.ndarray: ...


@runtime_checkable
class Detector(Protocol):
    """Turns an image into sound pixel intervals, or ``NotSeen`` with an enum reason."""

    def reset(self, context: RunContext) -> None: ...

    def detect(self, image: np.ndarray): ...


@runtime_checkable
class Estimator(Protocol):
    """Estimates the model parameters and outputs from interval measurements.

    ``step(k, measurement, elevator_prev_rad)`` is called for every frame
    ``k = 0, 1, 2, ...`` (``measurement`` None when not seen) and returns an
    :class:`harness.estimation.estimator.Estimate`.
    """

    def reset(self, context: RunContext) -> None: ...

    def step(self, k: int, measurement, elevator_prev_rad: float): ...


@runtime_checkable
class Flare(Protocol):
    """Takes over from the controller near the ground: a command [deg from trim], or None
    while it has not started (the controller keeps flying)."""

    def step(self, obs: Observation) -> float | None: ...


@runtime_checkable
class Controller(Protocol):
    """Returns the elevator command [deg from trim] for the next frame, or None to hold.

    The loop clips the command to ``controller.elevator_limit_deg``.
    """

    def step(self, obs: Observation) -> float | None: ...


#: the methods a class must define to fill each role (its stepping verb, and ``reset`` where
#: the loop calls it unconditionally)
REQUIRED_METHODS: Mapping[str, tuple[str, ...]] = {
    "plant": ("reset", "step"),
    "camera": ("render",),
    "detector": ("detect",),
    "estimator": ("step",),
    "controller": ("step",),
    "flare": ("step",),
}


#: the optional members of each role, with what stands in for a component without one (the
#: module docstring says what each is for). :func:`member` is the one place that asks a
#: component whether it has one.
OPTIONAL_MEMBERS: Mapping[str, Mapping[str, Any]] = {
    "plant": {"info": None, "trim_elevator_deg": None, "camera_lever_arm_m": None, "counters": None},
    "camera": {"reset": None, "counters": None},
    "detector": {"reset": None, "counters": None},
    "estimator": {"reset": None, "counters": None, "needs_truth": False, "fitted_frames": None},
    "controller": {"reset": None, "counters": None, "log": None, "log_columns": {}, "stats": None},
    "flare": {"reset": None, "counters": None, "log": None, "log_columns": {}, "active": True},
}


def member(role: str, component, name: str):
    """``component``'s optional member ``name`` of :data:`OPTIONAL_MEMBERS`, or its stand-in.

    Raises ``KeyError`` for a name the contract does not declare for ``role`` (a typo in the
    harness, not a property of the component)."""
    try:
        default = OPTIONAL_MEMBERS[role][name]
    except KeyError:
        raise KeyError(f"{name!r} is no optional member of a {role} (see harness.interfaces)") from None
    return getattr(component, name, default)


def check_component(role: str, cls) -> None:
    """Refuse ``cls`` for ``role`` before it is constructed.

    ``cls`` must be a class that defines every method of :data:`REQUIRED_METHODS` for the
    role as a function (not, say, a property or a data attribute). A class that does not
    is refused without being called, so that a scenario cannot construct an arbitrary class
    (``subprocess:Popen``) by naming it.

    Raises
    ------
    harness.errors.PluginError
        naming the class, the role and the missing methods.
    """
    from harness.errors import PluginError   # errors depends on nothing; kept local to stay a leaf
    import inspect

    if role not in REQUIRED_METHODS:
        raise PluginError(f"unknown role {role!r} (known: {', '.join(REQUIRED_METHODS)})")
    name = f"{getattr(cls, '__module__', '?')}:{getattr(cls, '__qualname__', repr(cls))}"
    if not inspect.isclass(cls):
        raise PluginError(f"{name} is not a class: a {role} must be a class")
    missing = [m for m in REQUIRED_METHODS[role]
               if not callable(inspect.getattr_static(cls, m, None))]
    if missing:
        raise PluginError(f"{name} is no {role}: it has no method {', '.join(missing)} "
                          f"(a {role} defines {', '.join(REQUIRED_METHODS[role])}; see harness.interfaces)")


__all__ = ["Camera", "Controller", "Detector", "Estimator", "Flare", "Interval", "Observation", "OPTIONAL_MEMBERS",
           "Plant", "REQUIRED_METHODS", "RunContext", "check_component", "member"]
