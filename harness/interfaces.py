"""What a component must provide to fly in the closed loop.

Five roles, one stepping verb each; a scenario names the class of each role
with its section's ``kind`` (a built-in name or ``"package.module:ClassName"``,
see :mod:`harness.registry`). A class is constructed from the other keys of
its section as keyword arguments, then :meth:`reset` receives the
:class:`RunContext` when a run starts.

========== ============================== =====================================
role       verb                           built-ins
========== ============================== =====================================
Plant      ``step(command)``              ``jsbsim``, ``linear``
Camera     ``render(pose)``               ``pinhole``
Detector   ``detect(image)``              ``interval``
Estimator  ``step(k, measurement, u)``    ``quantized``, ``basic``, ``oracle``
Controller ``step(obs)``                  ``paper_mpc``, ``landing_mpc``
Flare      ``step(obs)``                  ``none``, ``exp_sink``
Lateral    ``step(obs)``                  ``true_state_hold``
========== ============================== =====================================

The plant's :class:`Command` carries the whole frame's command: the longitudinal
elevator (from the controller, the flare or the excitation) and the lateral axis's
:class:`LateralCommand` (aileron and rudder, from the ``lateral`` component, every frame).

Optional members the loop uses when a component has them:

``counters() -> Mapping[str, int]``
    events worth counting (fallbacks, solver failures); they appear in
    ``summary.json``'s ``fallbacks``.
``log_columns: Mapping[str, object]`` and ``log() -> Mapping[str, object]``
    (controller) extra ``timeseries.csv`` columns with the value written on
    frames where the controller did not run.
``info() -> Mapping[str, object]``
    (plant) facts for ``summary.json`` (the trim, a linear plant's parameters).
``lateral_axis = False``
    (plant) the plant has no lateral axis (the reduced-order ``linear`` plant): it flies
    the command's elevator and ignores its aileron and rudder.
``trim_elevator_deg`` and ``camera_lever_arm_m``
    (plant, after ``reset``) the trimmed elevator [deg] the run's commands are about, and the
    camera's distance ahead of the CG [m] (default: the aircraft's ``camera_offset_x_m``).
``state_columns: tuple[str, ...]`` and ``start_flare()``
    (plant) extra :class:`~harness.config.PlantState` fields to record in ``timeseries.csv``
    (the throttle and engine speed of a powered approach), and the call the loop makes on
    the flare's first frame (a powered approach closes its throttle).
``stats() -> Mapping[str, object]``
    (controller) solver statistics for ``summary.json``'s ``controller_stats``.
``close()``, ``worker_timing() -> (compute_s, wait_s)`` and ``plans() -> Mapping``
    (controller) a controller that solves off the frame: stop its worker at the run's end; the
    compute of the plan this frame flew and the frame's wait for it (``timing.csv``'s
    ``control_worker`` and ``control_wait``); its plans' statistics (``summary.json``'s
    ``controller_plans``).
``active = False``
    (flare) the flare is configured off: the loop flies without one.
``fitted_frames(keep) -> (frames, Y)``
    (estimator) its last fitted frames and output estimates, for the control path's state
    between updates on the estimator's own clock (:mod:`harness.estimation.schedule`).
``reads_vision = True``
    (lateral) the loop bounds the camera's bank, heading and offset from each image
    (:mod:`harness.vision.lateral`) and hands them over in the
    :class:`LateralObservation`; the timeseries records them beside their truth.
``needs_truth = True``
    (estimator) the comparison ``oracle``: the loop passes it the true outputs, and
    under it the controller's and the flare's :class:`Observation` carries them as its
    ``measurement`` (zero-width intervals), so that an oracle run is flown on true outputs
    throughout. Otherwise no component ever receives a true state.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass, field
from typing import Any, Mapping, NamedTuple, Protocol, runtime_checkable

import numpy as np

from harness.config import (AircraftConfig, GlideSlopeConfig, ModelParams, PlantState, Pose, RunwayConfig,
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


# ------------------------------------------------ a run's phases and outcomes
# (what each means: harness.flight.supervisor, which decides them)


class Phase(enum.StrEnum):
    """The phase of one frame (``timeseries.csv``'s ``phase`` column)."""

    ACQUIRING = "acquiring"
    OPEN_LOOP = "open_loop"
    ESTIMATING = "estimating"
    MPC = "mpc"
    DISENGAGED = "disengaged"
    FLARE = "flare"
    GROUND = "ground"


class Outcome(enum.StrEnum):
    """How a run ended (``summary.json``'s ``outcome``)."""

    LANDED = "landed"
    HARD_LANDING = "hard_landing"
    UNDERSHOOT = "undershoot"
    NOSE_FIRST = "nose_first"
    RUNWAY_EXCURSION = "runway_excursion"
    SIDE_LOAD = "side_load"
    BANKED_CONTACT = "banked_contact"
    CRASH = "crash"
    LOST_RUNWAY = "lost_runway"
    TIMEOUT = "timeout"


#: the outcomes that count as a success in sweeps, tables and the report
SUCCESS_OUTCOMES = (Outcome.LANDED,)


# ------------------------------------------------ what crosses a component boundary


class Why(enum.Enum):
    """Why a frame gave no detection (the supervisor acts on these, never on text)."""

    #: no runway pixel in the image
    OUT_OF_VIEW = "out_of_view"
    #: the runway's beginning is below the image's bottom row
    BEGINNING_BELOW_IMAGE = "beginning_below_image"
    #: the runway's beginning no longer fits in the image width (§VII: the MPC disengages)
    BEGINNING_BEYOND_WIDTH = "beginning_beyond_width"
    #: grey levels or a shape the rasterizer cannot produce (noise, salt, blur)
    IMAGE_CORRUPT = "image_corrupt"
    #: an occluder's edge, or a width the known runway size rules out
    OCCLUDED = "occluded"
    #: the marker bar is missing or cut by the image border
    MARKER_NOT_VISIBLE = "marker_not_visible"
    #: the lit pixels do not bound the geometry soundly (too few rows, crooked edges, ...)
    GEOMETRY_UNBOUNDED = "geometry_unbounded"
    #: a frame delivered again with an old capture stamp
    STALE_FRAME = "stale_frame"


@dataclass(frozen=True)
class NotSeen:
    """No detection: ``why`` for the code that acts on it, ``reason`` for people."""

    why: Why
    reason: str


@dataclass(frozen=True)
class Detection:
    """Sound intervals on image quantities of one frame.

    Angles in radians (vertical angle from the longitudinal axis, negative
    below), widths in pixels along image rows.

    Attributes
    ----------
    phi_b_lo, phi_b_hi : row angle of the runway beginning's centre point.
    wb_lo, wb_hi : runway width (between the side edges) along the image row
        through the beginning's centre point.
    wbp_lo, wbp_hi : width along row ``wbp_row`` (the first full row above the
        beginning).
    phi_e_lo, phi_e_hi, we_lo, we_hi : the same at the marker bar's centre point.
    rows, row_w_lo, row_w_hi : every full runway row and its width interval
        (the multi-row bound of theta uses them).
    roll_lo, roll_hi : camera roll [rad].
    uv_v_lo, uv_v_hi : box (u, v) of the vanishing point of the runway direction.
    corner_l_lo, corner_l_hi, corner_r_lo, corner_r_hi : boxes (u, v) of the two
        near corners of the runway (left/right in the image).
    side_slope_l, side_slope_r : bounds (lo, hi) on the pixel slopes du/dv of the
        left and right side lines (optional; :mod:`harness.vision.lateral` reads them).
    lit_top_row, border_clear : the top lit row and whether the lit pixels keep off the
        image border (optional; the lateral bounds' check that the side lines are the
        runway's side edges).
    """

    phi_b_lo: float
    phi_b_hi: float
    wb_lo: float
    wb_hi: float
    wbp_lo: float
    wbp_hi: float
    wbp_row: int
    phi_e_lo: float
    phi_e_hi: float
    we_lo: float
    we_hi: float
    rows: np.ndarray = field(repr=False)
    row_w_lo: np.ndarray = field(repr=False)
    row_w_hi: np.ndarray = field(repr=False)
    roll_lo: float = 0.0
    roll_hi: float = 0.0
    uv_v_lo: tuple = (0.0, 0.0)
    uv_v_hi: tuple = (0.0, 0.0)
    corner_l_lo: tuple = (0.0, 0.0)
    corner_l_hi: tuple = (0.0, 0.0)
    corner_r_lo: tuple = (0.0, 0.0)
    corner_r_hi: tuple = (0.0, 0.0)
    marker_rows: tuple = (0, 0)
    #: the near edge (runway beginning): columns, bounds on its row there, and
    #: its pixel slope dv/du (the measurement model locates the centre on it)
    near_cols: np.ndarray = field(default=None, repr=False)
    near_v_lo: np.ndarray = field(default=None, repr=False)
    near_v_hi: np.ndarray = field(default=None, repr=False)
    near_slope: tuple = (0.0, 0.0)
    #: bounds ``(lo, hi)`` on the pixel slopes ``du/dv`` of the left and right side lines
    #: (the exact slope range of the lines through every full row's edge interval);
    #: None when the detector did not fill them (the lateral bounds need them)
    side_slope_l: tuple | None = None
    side_slope_r: tuple | None = None
    #: the top lit row, and whether no lit pixel lies on the image border (the whole
    #: runway polygon is in view); None when the detector did not fill them
    lit_top_row: int | None = None
    border_clear: bool | None = None


@dataclass(frozen=True)
class Estimate:
    """What the estimator reports after each frame.

    Attributes
    ----------
    k : int
        frame index of the call.
    ok : bool
        ``params`` is a usable estimate (False before ``start_s`` and until
        enough frames have been measured).
    params : ModelParams or None
        the current parameter estimate; None while ``ok`` is False.
    y_hat : (2, 3) read-only array or None
        estimated ``(y1 [rad], y2 [rad], z [px])`` at the frames
        ``y_hat_frames`` (the latest two measured frames, oldest first;
        ``theta_p = y1 + y2``, ``theta = y2``). Interval centres before
        estimation starts; None before two frames were measured.
    y_hat_frames : tuple of int
        frame indices of the rows of ``y_hat``.
    cost : float
        ``f`` (weighted as configured, arrival cost included) after this call;
        NaN while not estimating.
    iterations : int
        alternations (a-step + Y-step) done in this call (a-steps for
        ``basic`` / ``oracle``).
    status : tuple of str
        one entry per sub-step, e.g. ``"a:ok"``, ``"y:Solved"``,
        ``"y:kept"`` (a step that would not decrease ``f``), ``"collecting"``.
    a_step_ms, y_step_ms : float
        wall time of this call's a-steps / Y-steps.
    fallbacks : mapping str -> int
        cumulative count of failures by kind (``a_step_failed``,
        ``a_step_nonfinite``, ``y_step_<ClarabelStatus>``, ``bad_intervals``).
    n_frames : int
        measured frames in the cost (every measured frame, in both window modes).
    y_qp_ms : float
        the part of ``y_step_ms`` spent inside Clarabel (set-up or update, and solve) on
        the Y-step's QPs: what the Y-step would cost if every line of Python were free.
    worker_ms : float
        compute [ms] this estimate cost off the control path (an update run on the
        estimator's own clock, :mod:`harness.estimation.schedule`), counted at the frame it
        takes effect; 0 when the estimator runs inside the frame.
    """

    k: int
    ok: bool
    params: ModelParams | None
    y_hat: np.ndarray | None
    y_hat_frames: tuple
    cost: float
    iterations: int
    status: tuple
    a_step_ms: float
    y_step_ms: float
    fallbacks: Mapping[str, int] = field(default_factory=dict)
    n_frames: int = 0
    y_qp_ms: float = 0.0
    source: object = field(default=None, repr=False, compare=False)
    worker_ms: float = 0.0

    def state_outputs(self, lag_frames: int = 0):
        """``theta_p`` and ``theta`` [rad] at frames ``k - 1`` and ``k``, for a controller's state.

        ``lag_frames`` 0: from the estimates at frames ``k - 1`` and ``k`` (the paper:
        ``theta_p = y1 + y2``, ``theta = y2``) when both were measured; otherwise
        (a frame not seen) the state is recovered at the latest consecutive pair of
        measured frames and predicted to ``k`` through the estimated model with the
        elevator inputs applied. ``L > 0``: recovered at ``k - L`` (pinned by model
        residuals on both sides) and predicted to ``k``, else as for 0.

        Returns
        -------
        (theta_p, theta, how) : ((float, float), (float, float), str), or None
            ``how`` is ``estimated``, ``lagged`` or ``propagated``; None when there
            is no usable estimate or no consecutive measured pair to start from.
        """
        if not self.ok or self.y_hat is None or self.params is None:
            return None
        if lag_frames > 0:
            lagged = self.source.predicted_state_outputs(self.k, self.params, lag=lag_frames)
            if lagged is not None:
                return lagged[0], lagged[1], "lagged"
        if tuple(self.y_hat_frames) == (self.k - 1, self.k):
            (y1a, y2a, _za), (y1b, y2b, _zb) = self.y_hat
            return (y1a + y2a, y1b + y2b), (y2a, y2b), "estimated"
        propagated = self.source.predicted_state_outputs(self.k, self.params)
        if propagated is None:
            return None
        return propagated[0], propagated[1], "propagated"


class LateralTruth(NamedTuple):
    """The true lateral state a true-state reference law is evaluated on (runway frame,
    :class:`~harness.config.Pose`'s signs): bank [rad, right wing down positive], roll rate
    [rad/s, the same sign], heading from the runway axis [rad, nose left positive] and yaw
    rate [rad/s, the same sign]."""

    roll_rad: float
    roll_rate_radps: float
    yaw_rad: float
    yaw_rate_radps: float


class LateralCommand(NamedTuple):
    """The lateral axis's command for one frame: aileron and rudder, normalized to [-1, 1]
    (JSBSim's signs, measured on the c172p: positive aileron rolls right, positive rudder
    turns the nose left), held over the frame.

    ``law``, when given, replaces the held values: a callable ``law(truth) -> (aileron,
    rudder)`` that the plant evaluates on its own :class:`LateralTruth` at every physics
    step of the frame. Only a component whose name and docs say it is a true-state
    reference returns one (``true_state_hold``).
    """

    aileron_norm: float = 0.0
    rudder_norm: float = 0.0
    law: Any = None


#: aileron and rudder centred: what a plant flies when no lateral component commands it
NEUTRAL = LateralCommand()


class Command(NamedTuple):
    """What the plant flies for one frame: the elevator [deg from trim] and the lateral
    axis's :class:`LateralCommand` (the throttle is the plant's own: its trim and the
    flare's schedule)."""

    elevator_deg: float
    lateral: LateralCommand = NEUTRAL


def as_command(command) -> Command:
    """``command`` as a :class:`Command`: a bare number is an elevator command [deg from trim]
    with the lateral axis neutral (a plant's tests, a script that flies the elevator only)."""
    if isinstance(command, Command):
        return command
    if isinstance(command, (int, float, np.floating, np.integer)) and not isinstance(command, bool):
        return Command(float(command))
    raise TypeError(f"a plant flies a Command (or an elevator in degrees), not {type(command).__name__}: "
                    f"{command!r:.60}")


@dataclass(frozen=True)
class LateralObservation:
    """What the lateral component sees at frame ``k`` (never a true state).

    Attributes
    ----------
    t : float
        time [s] of the frame (the run's own clock: the lateral axis flies from frame 0).
    k : int
        frame index.
    phase : str
        the supervisor's phase.
    frame_period_s : float
        tau [s].
    intervals : Mapping[str, Interval] or None
        the lateral quantities the camera bounded in this frame: ``roll`` [rad] (the
        detector's bank interval); for a component that ``reads_vision``, the image's
        lateral bounds instead: ``roll`` [rad], ``yaw`` [rad] (the camera's heading from the
        runway axis, nose left positive) and ``offset`` [m] (the camera's offset from the
        centre line, left positive; infinite ends where it is not bounded), and with a flare
        ``h`` [m], the flare's bound on the camera's height. None when nothing was bounded.
    """

    t: float
    k: int
    phase: str
    frame_period_s: float
    intervals: Mapping[str, Interval] | None = None


@runtime_checkable
class Plant(Protocol):
    """Flight dynamics. ``step`` flies one frame's :class:`Command` and returns the new state."""

    def reset(self, context: RunContext) -> PlantState: ...

    def step(self, command: Command) -> PlantState: ...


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


@runtime_checkable
class Lateral(Protocol):
    """The lateral axis: aileron and rudder (a :class:`LateralCommand`) for the next frame,
    from a :class:`LateralObservation`, every frame of the run."""

    def step(self, obs: LateralObservation) -> LateralCommand: ...


#: the methods a class must define to fill each role (its stepping verb, and ``reset`` where
#: the loop calls it unconditionally)
REQUIRED_METHODS: Mapping[str, tuple[str, ...]] = {
    "plant": ("reset", "step"),
    "camera": ("render",),
    "detector": ("detect",),
    "estimator": ("step",),
    "controller": ("step",),
    "flare": ("step",),
    "lateral": ("step",),
}


#: the optional members of each role, with what stands in for a component without one (the
#: module docstring says what each is for). :func:`member` is the one place that asks a
#: component whether it has one.
OPTIONAL_MEMBERS: Mapping[str, Mapping[str, Any]] = {
    "plant": {"info": None, "trim_elevator_deg": None, "camera_lever_arm_m": None, "counters": None,
              "state_columns": (), "start_flare": None, "lateral_axis": True},
    "camera": {"reset": None, "counters": None},
    "detector": {"reset": None, "counters": None},
    "estimator": {"reset": None, "counters": None, "needs_truth": False, "fitted_frames": None},
    "controller": {"reset": None, "counters": None, "log": None, "log_columns": {}, "stats": None,
                   "close": None, "worker_timing": None, "plans": None},
    "flare": {"reset": None, "counters": None, "log": None, "log_columns": {}, "active": True},
    "lateral": {"reset": None, "counters": None, "log": None, "log_columns": {}, "reads_vision": False},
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


__all__ = ["Camera", "Command", "Controller", "Detection", "Detector", "Estimate", "Estimator", "Flare", "Interval",
           "Lateral", "LateralCommand", "LateralObservation", "LateralTruth", "NEUTRAL", "Observation", "as_command",
           "OPTIONAL_MEMBERS",
           "NotSeen", "Plant", "REQUIRED_METHODS", "RunContext", "Why", "check_component", "member"]
