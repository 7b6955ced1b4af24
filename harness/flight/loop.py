"""The closed loop: plant -> camera -> detector -> measurement model ->
estimator -> controller -> plant, once per camera frame.

:func:`fly` is the whole loop. It only moves data between the components
(:class:`Components`), asks the :class:`~harness.flight.supervisor.Supervisor`
for the phase and whether to stop, and hands every frame to the observers
(timeseries, figures, video, progress: :mod:`harness.flight.recorders`).
A solver that fails never feeds its result downstream: the controller returns
None and the last command is held; the estimator keeps its last estimate.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

from harness.config import PlantState
from harness.flight.supervisor import Supervisor
from harness.interfaces import Phase
from harness.interfaces import (NEUTRAL, Command, Estimate, Interval, LateralObservation, NotSeen, Observation,
                                RunContext, Why, member)


@dataclass
class Components:
    """The parts of one run (built by :func:`harness.flight.runner.build_components`)."""

    plant: object
    camera: object
    detector: object
    measurement: object
    reference: object
    estimator: object
    controller: object
    excitation: object
    faults: object = None
    #: the flare and the height bound it flies on (None: no flare, the paper's held elevator)
    flare: object = None
    height: object = None
    #: the lateral axis's component (None: aileron and rudder held neutral)
    lateral: object = None
    #: the image's lateral bounds (harness.vision.lateral) when the lateral component reads them,
    #: and from the side edges alone (harness.vision.lateral_flare) when those give none
    lateral_vision: object = None
    lateral_side_lines: object = None
    #: the bank from the marker bar's edges, and the height and side-line bounds with it in place
    #: of their roll hypotheses (harness.vision.flare_roll), for a lateral component that reads them
    flare_bounds: object = None
    #: the bank and pitch from the sky's edge (harness.vision.horizon) when the camera paints the sky
    horizon: object = None


@dataclass
class Frame:
    """Everything known about frame ``k`` once its command is decided (for observers)."""

    k: int
    t: float
    phase: Phase
    state: PlantState
    image: object
    detection: object
    measurement: object
    outputs: object
    truth: object
    truth_cg: object
    estimate: object
    elevator_deg: float
    controller_log: dict
    timing_s: dict = field(default_factory=dict)
    #: the flare's height and pitch bounds (None: none computed or unbounded) and their truth
    height: object = None
    height_truth: tuple = (float("nan"), float("nan"))
    #: the timeseries row (set by the timeseries recorder, which observes first)
    row: dict | None = None
    #: run time [s] the components' clock starts at (start.wait_for_runway; else 0)
    clock_s: float = 0.0
    #: the image's lateral bounds (None: none computed or unbounded) and the lateral log
    lateral: object = None
    lateral_log: dict = field(default_factory=dict)
    #: the horizon's bank and pitch bounds (None: no horizon painted, or not in view)
    horizon: object = None


@dataclass
class Counters:
    """Events the loop itself counts (stale frames, unbounded measurements)."""

    fallbacks: dict = field(default_factory=dict)

    def count(self, key: str) -> None:
        self.fallbacks[key] = self.fallbacks.get(key, 0) + 1


def observation_intervals(outputs) -> dict | None:
    """The CG-referenced output intervals as the controller sees them (None: not measured)."""
    if outputs is None:
        return None
    return {"y1": Interval(outputs.y1_lo, outputs.y1_hi), "y2": Interval(outputs.y2_lo, outputs.y2_hi),
            "z": Interval(outputs.z_lo, outputs.z_hi)}


def _truth_intervals(truth) -> dict:
    """The true outputs as zero-width intervals: the oracle comparison's measurement."""
    return {"y1": Interval(truth.y1, truth.y1), "y2": Interval(truth.y2, truth.y2), "z": Interval(truth.z, truth.z)}


def _height_intervals(bound) -> dict | None:
    if bound is None:
        return None
    return {"h": Interval(bound.h_lo, bound.h_hi), "theta": Interval(bound.theta_lo, bound.theta_hi)}


def _height_level(bound) -> dict | None:
    if bound is None or bound.h_level is None:
        return None
    return {"h": bound.h_level, "theta": bound.theta_level}


def _log_of(role: str, component) -> dict:
    """The extra timeseries columns ``component`` logged this frame (none without ``log``)."""
    log = member(role, component, "log")
    return log() if log is not None else {}


def _not_started(k: int) -> Estimate:
    """The estimate of a frame before the components' clock starts (start.wait_for_runway).

    No estimator was called, so its ``k`` is the run's frame ``k``: the components' frames
    (an estimator's own ``k``) start at 0 when the runway is first seen.
    """
    return Estimate(k=k, ok=False, params=None, y_hat=None, y_hat_frames=(), cost=float("nan"), iterations=0,
                    status=("acquiring",), a_step_ms=0.0, y_step_ms=0.0)


class Pacer:
    """Paces the loop against the wall clock at the camera's frame rate (``--realtime``).

    Frame ``k`` starts no earlier than ``k`` frame periods after the first; its command is due
    one period after its start. A frame whose command comes later is a deadline miss. Pacing
    only waits: what a run computes is the same, paced or not.
    """

    def __init__(self, frame_period_s: float, clock=time.perf_counter, sleep=time.sleep):
        self.tau, self._clock, self._sleep = float(frame_period_s), clock, sleep
        self._t0 = None
        self.frames = 0
        self.worst_late_s = 0.0
        #: the frames whose command missed its deadline
        self.missed_frames: list[int] = []

    def start_frame(self, k: int) -> None:
        now = self._clock()
        if self._t0 is None:
            self._t0 = now
        wait = self._t0 + k * self.tau - now
        if wait > 0:
            self._sleep(wait)

    def command_ready(self, k: int) -> None:
        late = self._clock() - (self._t0 + (k + 1) * self.tau)
        self.frames += 1
        if late > 0:
            self.missed_frames.append(int(k))
            self.worst_late_s = max(self.worst_late_s, late)

    def summary(self) -> dict:
        return {"frames": self.frames, "deadline_misses": len(self.missed_frames),
                "worst_late_ms": 1e3 * self.worst_late_s, "frame_period_ms": 1e3 * self.tau,
                "missed_frames": list(self.missed_frames)}


@dataclass
class View:
    """Frame ``k`` up to its command: what the camera, detector and estimator gave, the phase,
    and (on a frame the controller is asked) the controller's :class:`Observation`."""

    k: int
    t: float
    phase: Phase
    state: PlantState
    image: object
    taken_k: int
    detection: object
    measurement: object
    outputs: object
    truth: object
    truth_cg: object
    height: object
    estimate: object
    #: the controller's and the flare's input (None before the controller engages)
    observation: Observation | None
    #: the flare's command this frame (None: the flare does not fly it)
    flare_command: float | None
    #: when each stage ended (perf_counter)
    clock: tuple
    #: the image's lateral bounds (None: not computed, or unbounded), and the flare's bank bound
    lateral: object = None
    flare_roll: object = None
    #: the horizon's bounds, and the bank interval every bank bound of the frame allows [rad]
    horizon: object = None
    bank: tuple | None = None

    @property
    def asks_controller(self) -> bool:
        """Whether the controller decides this frame's command (the excitation, the flare or a
        held elevator decide the others)."""
        return self.phase is Phase.MPC


class Loop:
    """The closed loop a frame at a time: :meth:`see` frame ``k``, decide its command
    (:meth:`pilot`, the scenario's controller, or a caller's), :meth:`act` on it.

    :func:`fly` is this loop with the scenario's own controller; the stepping API
    (:class:`harness.flight.runner.Flight`) and the Gymnasium environment are the same loop
    with the caller's command on the frames the controller is asked.
    """

    def __init__(self, c: Components, ctx: RunContext, sup: Supervisor, state: PlantState, observers=(),
                 pacer: Pacer | None = None):
        self.c, self.ctx, self.sup, self.state = c, ctx, sup, state
        self.observers, self.pacer = list(observers), pacer
        self.counters = Counters()
        self.tau = ctx.frame_period_s
        self.k = 0
        self.done = False
        self._frames = sup.max_frames(self.tau)
        self._u_deg = c.excitation.elevator_deg_at(0.0)
        self._u_prev_rad = 0.0
        self._log: dict | None = None
        #: the compute of the plan this frame flew, done off the frame, and the wait for it [s]
        self._plan_timing = (0.0, 0.0)
        self._flaring = False
        #: the oracle comparison: the estimator (and the controller's measurement) get the true outputs
        self.oracle = bool(member("estimator", c.estimator, "needs_truth"))
        #: the frame the components' clock starts at (start.wait_for_runway: the first measured
        #: frame; until then the estimator is not stepped and the elevator holds trim)
        self._k0 = 0 if sup.origin_s is not None else None
        if self._frames <= 0:
            self._stop_at_time_limit()

    @property
    def elevator_deg(self) -> float:
        """The last frame's command [deg from trim]: what holding means."""
        return self._u_deg

    def see(self) -> View:
        """Frame ``k``: render, detect, measure, estimate; the phase, and the flare's decision."""
        if self.done:
            raise RuntimeError("the flight has ended: nothing more to see")
        c, sup, state, k = self.c, self.sup, self.state, self.k
        tau = self.tau
        t = k * tau
        if self.pacer is not None:
            self.pacer.start_frame(k)
        c0 = time.perf_counter()
        image = c.camera.render(state.camera)
        c1 = time.perf_counter()
        taken_k = k
        if c.faults is not None:
            image, taken_k = c.faults.deliver(k, image)
        # the runway's readers are written for a sky-less image: theirs is the sky painted as ground
        ground = image if c.horizon is None else c.horizon.ground(image)
        horizon = c.horizon.bound(image) if c.horizon is not None and taken_k == k else None
        if taken_k != k:
            # a frame delivered twice bounds the pose of the frame it was taken at, not this one
            detection = NotSeen(Why.STALE_FRAME, f"stale frame (taken at frame {taken_k}, delivered again)")
            self.counters.count("stale_frame")
        else:
            detection = c.detector.detect(ground)
            if c.horizon is not None:
                seen = detection
                detection = c.horizon.check(detection, horizon)
                if detection is not seen:    # other edges were read as the side lines
                    self.counters.count("detection_off_horizon")
        c2 = time.perf_counter()
        meas = None if isinstance(detection, NotSeen) else c.measurement.measure(detection)
        outputs = c.reference.to_cg(meas.outputs) if meas is not None else None
        if meas is not None and outputs is None:
            self.counters.count("reference_point_unbounded")
            meas = None
        truth = c.measurement.truth(state.camera, wbp_row=getattr(detection, "wbp_row", None))
        truth_cg = c.reference.truth(state)   # logged beside the estimates; used only by the oracle comparison
        # a frame delivered again bounds the pose it was taken at, not this one
        height = c.height.bound(ground) if c.height is not None and taken_k == k else None
        lateral, flare_roll, height, bank = self._lateral_bounds(ground, detection, height, horizon,
                                                                 fresh=taken_k == k)
        c3 = time.perf_counter()
        if self._k0 is None and outputs is not None:
            self._k0 = k
            sup.acquire(t)
        # the components' frame and time: k and t themselves unless the run waited for the runway
        kc = None if self._k0 is None else k - self._k0
        tc = None if kc is None else kc * tau
        if kc is None:
            est = _not_started(k)
        elif self.oracle:
            est = c.estimator.step(kc, outputs, self._u_prev_rad, truth_cg)
        else:
            est = c.estimator.step(kc, outputs, self._u_prev_rad)
        c4 = time.perf_counter()

        phase = sup.phase_at(t, k, state, detection)
        obs, flare_command = None, None
        if phase is Phase.ACQUIRING:
            self._u_deg = 0.0
        elif phase in (Phase.OPEN_LOOP, Phase.ESTIMATING):
            self._u_deg = c.excitation.elevator_deg_at(tc)
        elif phase in (Phase.MPC, Phase.FLARE):
            # the oracle comparison flies on true outputs throughout: its controller's
            # measurement (the landing MPC's state filter and guards read it) too
            seen = (_truth_intervals(truth_cg) if self.oracle and outputs is not None
                    else observation_intervals(outputs))
            obs = Observation(t=tc, k=kc, phase=phase.value, elevator_deg=self._u_deg,
                              estimate=est if est.ok else None, measurement=seen,
                              frame_period_s=tau, height=_height_intervals(height),
                              height_level=_height_level(height))
            flare_command = c.flare.step(obs) if c.flare is not None else None
            if flare_command is not None and phase is Phase.MPC:
                phase = sup.start_flare(t, k, state)
        self._log = None
        self._plan_timing = (0.0, 0.0)
        return View(k, t, phase, state, image, taken_k, detection, meas, outputs, truth, truth_cg, height, est,
                    obs, flare_command, (c0, c1, c2, c3, c4), lateral, flare_roll, horizon, bank)

    def pilot(self, view: View) -> float | None:
        """The scenario's controller's command for ``view`` (None: hold), its log kept for the
        frame's row. Ask it once per frame, and only on a frame that asks the controller."""
        if not view.asks_controller:
            raise RuntimeError(f"frame {view.k} is in phase {view.phase.value}: the controller is not asked")
        command = self.c.controller.step(view.observation)
        self._log = _log_of("controller", self.c.controller)
        timing = member("controller", self.c.controller, "worker_timing")
        self._plan_timing = timing() if timing is not None else (0.0, 0.0)
        return command

    def act(self, view: View, command: float | None = None) -> None:
        """Frame ``k``'s command: on a frame that asks the controller, ``command`` (None: hold
        the last); otherwise the excitation's, the flare's or the held elevator. Record the
        frame, then step the plant, or end the run."""
        c, sup = self.c, self.sup
        phase = view.phase
        if phase is Phase.MPC:
            log = self._log if self._log is not None else {}
            if command is not None:
                self._u_deg = float(command)
        elif phase is Phase.FLARE:
            log = _log_of("flare", c.flare)
            if view.flare_command is not None:
                self._u_deg = float(view.flare_command)
            if not self._flaring:
                self._flaring = True
                start_flare = member("plant", c.plant, "start_flare")
                if start_flare is not None:
                    start_flare()            # a powered approach closes its throttle
        else:
            log = {}
        lateral, lateral_log = self._lateral(view)
        c5 = time.perf_counter()
        if self.pacer is not None:
            self.pacer.command_ready(view.k)
        limit = self.ctx.flare_elevator_limit_deg if phase is Phase.FLARE else self.ctx.elevator_limit_deg
        u_deg = self._u_deg = min(max(self._u_deg, -limit), limit)

        c0, c1, c2, c3, c4 = view.clock
        est, k0 = view.estimate, self._k0
        frame = Frame(view.k, view.t, phase, view.state, view.image, view.detection, view.measurement,
                      view.outputs, view.truth, view.truth_cg, est, u_deg, log,
                      {"render": c1 - c0, "detect": c2 - c1, "measure": c3 - c2, "estimate": c4 - c3,
                       "a_step": est.a_step_ms / 1e3, "y_step": est.y_step_ms / 1e3,
                       "y_qp": est.y_qp_ms / 1e3, "control": c5 - c4,
                       "estimate_worker": est.worker_ms / 1e3, "control_worker": self._plan_timing[0],
                       "control_wait": self._plan_timing[1]},
                      height=view.height, height_truth=(view.state.camera.z_m, view.state.camera.pitch_rad),
                      clock_s=0.0 if k0 is None else k0 * self.tau, lateral=view.lateral,
                      lateral_log=lateral_log, horizon=view.horizon)
        for obs_ in self.observers:
            obs_.on_frame(frame)
        if sup.should_stop(view.t, view.measurement is not None, view.state):
            self.done = True
            return
        p0 = time.perf_counter()
        self.state = c.plant.step(Command(u_deg, lateral))
        frame.timing_s["physics"] = time.perf_counter() - p0
        self._u_prev_rad = math.radians(u_deg)
        sup.after_step(view.t + self.tau, self.state)
        self.k += 1
        if self.k >= self._frames:
            self._stop_at_time_limit()

    def _lateral_bounds(self, image, detection, height, horizon, fresh: bool):
        """The image's lateral bounds for a lateral component that reads them: the detector's
        (on the approach), else the side edges' with a measured bank where there is one (the
        horizon's, else the marker bar's: the flare, the roll-out), which then replaces the
        flare's height bound too. Where the frame's bank interval (the detector's and the
        horizon's, in every run) reaches beyond the height bound's roll hypothesis, the height
        bound is the measured bank's, or None. Returns ``(lateral, flare_roll, height, bank)``,
        ``bank`` the interval every bank bound of the frame allows (None: none)."""
        c = self.c
        if not fresh:   # a frame delivered again: its detection is NotSeen, its image not this frame's
            return None, None, height, None
        seen = not isinstance(detection, NotSeen)
        sky = None if horizon is None else (horizon.roll_lo_rad, horizon.roll_hi_rad)
        pitch = None if horizon is None else (horizon.pitch_lo_rad, horizon.pitch_hi_rad)
        if c.lateral_vision is None:
            bank = self._meet((detection.roll_lo, detection.roll_hi) if seen else None, sky)
            return None, None, (height if bank is None else self._height_for_roll(image, height, bank, pitch)), bank
        lateral = c.lateral_vision.bound(detection) if seen else None
        if lateral is not None:
            bank = self._meet((lateral.roll_lo_rad, lateral.roll_hi_rad), sky)
            return lateral, None, self._height_for_roll(image, height, bank, pitch), bank
        if sky is not None:
            return (c.lateral_side_lines.bound(image, roll=sky, far_profile=True, pitch=pitch), None,
                    self._height_for_roll(image, height, sky, pitch), sky)
        measured = c.flare_bounds.bound(image)
        if measured.roll is None:
            return c.lateral_side_lines.bound(image, far_profile=True), None, height, None
        if height is not None:
            # the bound with the marker bar's bank; without one, the hypothesis's where the bank allows it
            height = measured.height if measured.height is not None else (
                height if self._within_hypothesis(measured.roll) else None)
        return measured.lateral, measured.roll, height, (measured.roll.roll_lo_rad, measured.roll.roll_hi_rad)

    def _meet(self, a, b):
        """The bank interval two bank bounds allow together (either None: the other). Two
        bounds that do not meet cannot both hold: counted, and their hull is kept."""
        if a is None or b is None:
            return a if b is None else b
        lo, hi = max(a[0], b[0]), min(a[1], b[1])
        if lo > hi:
            self.counters.count("bank_bounds_disjoint")
            return min(a[0], b[0]), max(a[1], b[1])
        return lo, hi

    def _within_hypothesis(self, roll) -> bool:
        """Whether the bank interval ``roll`` [rad] lies within the flare height bound's roll
        hypothesis (``harness.vision.height``: ``|roll| <= max_roll_deg``)."""
        return max(abs(roll[0]), abs(roll[1])) <= self.c.height.max_roll

    def _height_for_roll(self, image, height, roll, pitch=None):
        """The flare's height bound ``height`` (its roll hypothesis's) where the image's bank
        interval ``roll`` [rad] lies within that hypothesis; else the bound with the measured
        bank in its place (checked against the horizon's ``pitch`` where there is one), or
        None where the image gives none: a hypothesis the image contradicts is never used."""
        if height is None or self._within_hypothesis(roll):
            return height
        return self.c.height.bound(image, roll=roll, far_profile=True, pitch=pitch)

    def _lateral(self, view: View):
        """The lateral component's command for frame ``k`` (every frame, every phase), and its log."""
        lat = self.c.lateral
        if lat is None:
            return NEUTRAL, {}
        b = view.lateral
        if self.c.lateral_vision is not None:
            seen = {} if b is None else {"yaw": Interval(b.yaw_lo_rad, b.yaw_hi_rad),
                                         "offset": Interval(b.offset_lo_m, b.offset_hi_m)}
            if view.bank is not None:
                # the detector's, the horizon's or the marker bar's (the side edges alone do not tell it)
                seen["roll"] = Interval(*view.bank)
            if view.height is not None:     # the flare's height bound: when to decrab
                seen["h"] = Interval(view.height.h_lo, view.height.h_hi)
            seen = seen or None
        else:
            # the bank every bound of the frame allows (the detector's; with the horizon, both)
            seen = None if view.bank is None else {"roll": Interval(*view.bank)}
        command = lat.step(LateralObservation(t=view.t, k=view.k, phase=view.phase.value,
                                              frame_period_s=self.tau, intervals=seen))
        return command, _log_of("lateral", lat)

    def _stop_at_time_limit(self) -> None:
        self.sup.time_limit()
        self.done = True


def fly(c: Components, ctx: RunContext, sup: Supervisor, state: PlantState, observers=(),
        pacer: Pacer | None = None) -> Counters:
    """Fly from the plant's reset ``state`` until the supervisor stops the run.

    Returns the loop's own counters; the supervisor holds the events and the
    observers what they recorded. ``pacer``: hold each frame to the wall clock.
    """
    loop = Loop(c, ctx, sup, state, observers, pacer)
    while not loop.done:
        view = loop.see()
        loop.act(view, loop.pilot(view) if view.asks_controller else None)
    return loop.counters
