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
from harness.interfaces import Estimate, Interval, NotSeen, Observation, RunContext, Why, member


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


@dataclass
class Counters:
    """Events the loop itself counts (stale frames, unbounded measurements)."""

    fallbacks: dict = field(default_factory=dict)

    def count(self, key: str) -> None:
        self.fallbacks[key] = self.fallbacks.get(key, 0) + 1


def _observation_intervals(outputs) -> dict | None:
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


def fly(c: Components, ctx: RunContext, sup: Supervisor, state: PlantState, observers=(),
        pacer: Pacer | None = None) -> Counters:
    """Fly from the plant's reset ``state`` until the supervisor stops the run.

    Returns the loop's own counters; the supervisor holds the events and the
    observers what they recorded. ``pacer``: hold each frame to the wall clock.
    """
    counters = Counters()
    tau = ctx.frame_period_s
    u_deg = c.excitation.elevator_deg_at(0.0)
    u_prev_rad = 0.0
    #: the oracle comparison: the estimator (and the controller's measurement) get the true outputs
    oracle = bool(member("estimator", c.estimator, "needs_truth"))
    #: the frame the components' clock starts at (start.wait_for_runway: the first measured
    #: frame; until then the estimator is not stepped and the elevator holds trim)
    k0 = 0 if sup.origin_s is not None else None
    for k in range(sup.max_frames(tau)):
        t = k * tau
        if pacer is not None:
            pacer.start_frame(k)
        c0 = time.perf_counter()
        image = c.camera.render(state.camera)
        c1 = time.perf_counter()
        taken_k = k
        if c.faults is not None:
            image, taken_k = c.faults.deliver(k, image)
        if taken_k != k:
            # a frame delivered twice bounds the pose of the frame it was taken at, not this one
            detection = NotSeen(Why.STALE_FRAME, f"stale frame (taken at frame {taken_k}, delivered again)")
            counters.count("stale_frame")
        else:
            detection = c.detector.detect(image)
        c2 = time.perf_counter()
        meas = None if isinstance(detection, NotSeen) else c.measurement.measure(detection)
        outputs = c.reference.to_cg(meas.outputs) if meas is not None else None
        if meas is not None and outputs is None:
            counters.count("reference_point_unbounded")
            meas = None
        truth = c.measurement.truth(state.camera, wbp_row=getattr(detection, "wbp_row", None))
        truth_cg = c.reference.truth(state)   # logged beside the estimates; used only by the oracle comparison
        # a frame delivered again bounds the pose it was taken at, not this one
        height = c.height.bound(image) if c.height is not None and taken_k == k else None
        c3 = time.perf_counter()
        if k0 is None and outputs is not None:
            k0 = k
            sup.acquire(t)
        # the components' frame and time: k and t themselves unless the run waited for the runway
        kc = None if k0 is None else k - k0
        tc = None if kc is None else kc * tau
        if kc is None:
            est = _not_started(k)
        elif oracle:
            est = c.estimator.step(kc, outputs, u_prev_rad, truth_cg)
        else:
            est = c.estimator.step(kc, outputs, u_prev_rad)
        c4 = time.perf_counter()

        phase = sup.phase_at(t, k, state, detection)
        log = {}
        if phase is Phase.ACQUIRING:
            u_deg = 0.0
        elif phase in (Phase.OPEN_LOOP, Phase.ESTIMATING):
            u_deg = c.excitation.elevator_deg_at(tc)
        elif phase in (Phase.MPC, Phase.FLARE):
            # the oracle comparison flies on true outputs throughout: its controller's
            # measurement (the landing MPC's state filter and guards read it) too
            seen = _truth_intervals(truth_cg) if oracle and outputs is not None else _observation_intervals(outputs)
            obs = Observation(t=tc, k=kc, phase=phase.value, elevator_deg=u_deg,
                              estimate=est if est.ok else None, measurement=seen,
                              frame_period_s=tau, height=_height_intervals(height),
                              height_level=_height_level(height))
            command = c.flare.step(obs) if c.flare is not None else None
            if command is not None and phase is Phase.MPC:
                phase = sup.start_flare(t, k, state)
            if phase is Phase.MPC:
                command = c.controller.step(obs)
                log = _log_of("controller", c.controller)
            else:
                log = _log_of("flare", c.flare)
            if command is not None:
                u_deg = float(command)
        c5 = time.perf_counter()
        if pacer is not None:
            pacer.command_ready(k)
        limit = ctx.flare_elevator_limit_deg if phase is Phase.FLARE else ctx.elevator_limit_deg
        u_deg = min(max(u_deg, -limit), limit)

        frame = Frame(k, t, phase, state, image, detection, meas, outputs, truth, truth_cg, est, u_deg, log,
                      {"render": c1 - c0, "detect": c2 - c1, "measure": c3 - c2, "estimate": c4 - c3,
                       "a_step": est.a_step_ms / 1e3, "y_step": est.y_step_ms / 1e3,
                       "y_qp": est.y_qp_ms / 1e3, "control": c5 - c4,
                       "estimate_worker": est.worker_ms / 1e3},
                      height=height, height_truth=(state.camera.z_m, state.camera.pitch_rad),
                      clock_s=0.0 if k0 is None else k0 * tau)
        for obs_ in observers:
            obs_.on_frame(frame)
        if sup.should_stop(t, meas is not None, state):
            break
        p0 = time.perf_counter()
        state = c.plant.step(u_deg)
        frame.timing_s["physics"] = time.perf_counter() - p0
        u_prev_rad = math.radians(u_deg)
        sup.after_step(t + tau, state)
    else:
        sup.time_limit()
    return counters
