"""Phases and outcomes of a run: the supervisor of the closed loop.

Phases (``phase`` column of ``timeseries.csv``):

``acquiring``
    (``start.wait_for_runway`` only) the elevator at trim until the first frame
    with a measurement; the phases below are timed from that frame;
``open_loop``
    the scenario's elevator step sequence, from t = 0;
``estimating``
    the estimator runs (from ``estimator.start_s``), excitation continues;
``mpc``
    the controller flies (from ``controller.engage_s``);
``disengaged``
    from the frame where the runway's beginning no longer fits in the image
    width (the detector's :attr:`~harness.vision.detector.Why.BEGINNING_BEYOND_WIDTH`):
    the elevator stays where it was (§VII), when no flare is configured;
``flare``
    from the frame where the flare takes over (its own decision, or that
    disengagement) to the first contact; ends the glide-slope window like a
    disengagement;
``ground``
    after the first gear contact.

The supervisor decides the outcome from contact events, heights and
detection streaks; it never sees an estimate. Outcomes (:class:`~harness.interfaces.Outcome`):

``landed``
    the main gear touches first, on the runway (``0 <= x <= runway.length_m``),
    with a sink rate at most ``stop.hard_landing_sink_mps``;
``hard_landing``
    the same with a larger sink rate (up to ``stop.crash_sink_mps``);
``undershoot``
    the first contact is short of the runway;
``runway_excursion``
    the first contact puts the outboard main wheel less than ``stop.edge_margin_m`` inside
    the runway's edge (or outside it);
``nose_first``
    the nose gear touches before the main gear;
``side_load``
    the main gear touches first with the nose more than ``stop.max_contact_heading_deg``
    from the runway axis, or drifting sideways faster than ``stop.max_contact_drift_mps``;
``banked_contact``
    the main gear touches first banked more than ``stop.max_contact_bank_deg``;
``crash``
    a structure contact, a sink rate above ``stop.crash_sink_mps``, a contact
    past the runway's end, or the CG below ``stop.min_height_m``;
``lost_runway``
    ``stop.lost_frames`` frames without a detection while the controller flies;
``timeout``
    ``stop.max_time_s`` reached, or flown past the runway's end in the air.
"""

from __future__ import annotations

import math

from harness.config import PlantState
from harness.interfaces import NotSeen, Outcome, Phase, Why
from harness.scenario.procedure import T_EPS, StopConfig

def contact_outcome(contact: dict, stop: StopConfig, runway_length_m: float) -> tuple[Outcome, str]:
    """The outcome of a first ground contact (``px_m``, ``vz_mps``, ``parts``) and why."""
    parts = tuple(contact["parts"])
    sink = -contact["vz_mps"]
    x = contact["px_m"]
    if "structure" in parts:
        return Outcome.CRASH, f"structure touched the ground ({'+'.join(parts)} at first contact)"
    if sink > stop.crash_sink_mps:
        return Outcome.CRASH, f"sink rate {sink:.2f} m/s at contact"
    if x < 0.0:
        return Outcome.UNDERSHOOT, f"first contact {-x:.1f} m short of the runway"
    if x > runway_length_m:
        return Outcome.CRASH, f"first contact {x - runway_length_m:.1f} m past the runway's end"
    margin = contact.get("edge_margin_m")
    if margin is not None and margin < stop.edge_margin_m:
        where = f"{margin:.2f} m inside" if margin >= 0 else f"{-margin:.2f} m outside"
        return Outcome.RUNWAY_EXCURSION, (f"outboard main wheel {where} the runway's edge at first contact "
                                          f"(at least {stop.edge_margin_m:g} m inside)")
    if "main" not in parts:
        return Outcome.NOSE_FIRST, "the nose gear touched before the main gear"
    if sink > stop.hard_landing_sink_mps:
        return Outcome.HARD_LANDING, f"sink rate {sink:.2f} m/s at contact"
    heading_deg = math.degrees(contact.get("yaw_rad", 0.0))
    drift = contact.get("drift_mps", 0.0)
    if abs(heading_deg) > stop.max_contact_heading_deg:
        return Outcome.SIDE_LOAD, (f"nose {abs(heading_deg):.1f} deg from the runway axis at contact "
                                   f"(at most {stop.max_contact_heading_deg:g})")
    if abs(drift) > stop.max_contact_drift_mps:
        return Outcome.SIDE_LOAD, (f"drifting sideways at {abs(drift):.2f} m/s at contact "
                                   f"(at most {stop.max_contact_drift_mps:g})")
    bank_deg = math.degrees(contact.get("roll_rad", 0.0))
    if abs(bank_deg) > stop.max_contact_bank_deg:
        return Outcome.BANKED_CONTACT, f"banked {abs(bank_deg):.1f} deg at contact (at most {stop.max_contact_bank_deg:g})"
    return Outcome.LANDED, f"main gear first, {x:.1f} m past the threshold, sink {sink:.2f} m/s"


def lateral_contact(state: PlantState, runway_width_m: float, main_gear_x_m: float,
                    half_track_m: float) -> dict:
    """The lateral facts of a first contact: offset, heading, bank, the gear's sideways drift
    (ground velocity across the nose) and the outboard main wheel's distance inside the
    runway's edge (negative outside). The wheels are placed by heading only: a bank of a few
    degrees moves them by centimetres."""
    c, s_ = math.cos(state.yaw_rad), math.sin(state.yaw_rad)
    gear_y = state.py_m + main_gear_x_m * s_
    outboard = abs(gear_y) + half_track_m * c
    return {"py_m": float(state.py_m), "yaw_rad": float(state.yaw_rad), "roll_rad": float(state.roll_rad),
            "drift_mps": float(state.vy_mps * c - state.vx_mps * s_),
            "edge_margin_m": float(0.5 * runway_width_m - outboard)}


def _state_facts(state: PlantState, *keys: str) -> dict:
    return {key: float(getattr(state, key)) for key in keys}


class Supervisor:
    """The phase machine and the stop rules of one run.

    Its :attr:`events` (plain numbers, written to ``summary.json``) are what
    the metrics need beside the timeseries.
    """

    def __init__(self, stop: StopConfig, estimator_start_s: float, engage_s: float,
                 runway_length_m: float, flare: bool = False, wait_for_runway: bool = False,
                 lateral_geometry: tuple[float, float, float] | None = None):
        self.stop = stop
        #: (runway width, main gear ahead of the CG, main gear half track) [m]: a first
        #: contact is judged across the runway too (None: along it only)
        self.lateral_geometry = lateral_geometry
        #: time [s] the phases are timed from: 0, or None until :meth:`acquire` (wait_for_runway)
        self.origin_s: float | None = None if wait_for_runway else 0.0
        #: a flare takes over at disengagement (else the elevator is held, §VII)
        self.flare = bool(flare)
        self.estimator_start_s = float(estimator_start_s)
        self.engage_s = float(engage_s)
        self.runway_length_m = float(runway_length_m)
        self.phase = Phase.OPEN_LOOP
        self.lost_streak = 0
        #: frames with a detection so far (a runway never seen is out of the camera's range)
        self.seen_frames = 0
        self.events = {"engage_t_s": None, "disengage_t_s": None, "disengage_k": None,
                       "disengage": None, "contact_t_s": None, "contact": None,
                       "outcome": None, "outcome_reason": ""}
        if wait_for_runway:
            self.events["acquired_t_s"] = None

    @property
    def outcome(self) -> Outcome | None:
        return self.events["outcome"]

    def _end(self, outcome: Outcome, reason: str) -> None:
        self.events["outcome"], self.events["outcome_reason"] = outcome, reason

    def acquire(self, t: float) -> None:
        """``start.wait_for_runway``: frame ``t`` is the first with a measurement; the
        phases are timed from it."""
        if self.origin_s is None:
            self.origin_s = t
            self.events["acquired_t_s"] = t

    def phase_at(self, t: float, k: int, state: PlantState, detection) -> Phase:
        """The phase of frame ``k`` (and the events it starts; their times are the run's)."""
        ev = self.events
        # the phases' own clock (t itself unless wait_for_runway moved its origin)
        tp = None if self.origin_s is None else t - self.origin_s
        if state.on_ground or ev["contact_t_s"] is not None:
            phase = Phase.GROUND
        elif self.phase in (Phase.DISENGAGED, Phase.FLARE):
            phase = self.phase
        elif tp is None:
            phase = Phase.ACQUIRING
        elif tp + T_EPS >= self.engage_s and isinstance(detection, NotSeen) \
                and detection.why is Why.BEGINNING_BEYOND_WIDTH:
            phase = Phase.FLARE if self.flare else Phase.DISENGAGED
            self._disengage(t, k, state)
        elif tp + T_EPS >= self.engage_s:
            phase = Phase.MPC
            if ev["engage_t_s"] is None:
                ev["engage_t_s"] = t
        elif tp + T_EPS >= self.estimator_start_s:
            phase = Phase.ESTIMATING
        else:
            phase = Phase.OPEN_LOOP
        self.phase = phase
        return phase

    def _disengage(self, t: float, k: int, state: PlantState) -> None:
        ev = self.events
        ev["disengage_t_s"], ev["disengage_k"] = t, k
        ev["disengage"] = _state_facts(state, "px_m", "pz_m")

    def start_flare(self, t: float, k: int, state: PlantState) -> Phase:
        """The flare took over at frame ``k`` (from the controller's phase)."""
        self._disengage(t, k, state)
        self.phase = Phase.FLARE
        return self.phase

    def should_stop(self, t: float, seen: bool, state: PlantState) -> bool:
        """After frame ``t`` is logged: does the run end before the next physics step?"""
        ev, so = self.events, self.stop
        self.seen_frames += bool(seen)
        # the streak is of the frames the MPC flies (this frame's phase_at, with its tolerance
        # on the engagement time)
        if seen or self.phase is not Phase.MPC:
            self.lost_streak = 0
        else:
            self.lost_streak += 1
        if ev["outcome"] is Outcome.CRASH and ev["contact_t_s"] is not None:
            return True             # a structure contact: no ground roll to watch
        if ev["contact_t_s"] is not None:
            if ev["outcome"] is None:
                self._end(*contact_outcome(ev["contact"], so, self.runway_length_m))
            return t - ev["contact_t_s"] >= so.ground_time_s - T_EPS
        if state.pz_m < so.min_height_m:
            self._end(Outcome.CRASH, f"height {state.pz_m:.2f} m without gear contact")
            return True
        if self.lost_streak >= so.lost_frames:
            why = "" if self.seen_frames else " (the runway was never detected: beyond the camera's range)"
            self._end(Outcome.LOST_RUNWAY, f"no detection for {self.lost_streak} frames while the MPC flew{why}")
            return True
        if state.px_m > self.runway_length_m:
            self._end(Outcome.TIMEOUT, "flew past the runway's end")
            return True
        return False

    def max_frames(self, frame_period_s: float) -> int:
        """Frames up to ``stop.max_time_s`` (the frame at the limit included)."""
        return int(math.floor(self.stop.max_time_s / frame_period_s + T_EPS)) + 1

    def after_step(self, t_next: float, state: PlantState) -> None:
        """Record the first ground contact of the physics step that ended at ``t_next``."""
        ev = self.events
        if state.on_ground and ev["contact_t_s"] is None:
            ev["contact_t_s"] = t_next
            ev["contact"] = _state_facts(state, "px_m", "vz_mps", "airspeed_mps", "theta_rad")
            ev["contact"]["parts"] = list(state.contact_parts)
            if self.lateral_geometry is not None:
                ev["contact"].update(lateral_contact(state, *self.lateral_geometry))
            if "structure" in state.contact_parts:
                self._end(*contact_outcome(ev["contact"], self.stop, self.runway_length_m))

    def time_limit(self) -> None:
        """The loop ran out of frames."""
        if self.events["outcome"] is None:
            self._end(Outcome.TIMEOUT, "max_time_s reached")
