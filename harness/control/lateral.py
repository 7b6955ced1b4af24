"""The lateral axis: aileron and rudder, every frame of the run.

A lateral component (section ``lateral``, its own ``kind``) is stepped every frame from
frame 0 to the run's end, in every phase, with a
:class:`~harness.interfaces.LateralObservation` (the lateral intervals the camera bounded in
that frame), and returns a :class:`~harness.interfaces.LateralCommand` the plant holds over
the frame.

``true_state_hold`` (:class:`TrueStateHold`) is a **true-state reference**, not a vision
component: a wing leveler with a heading hold whose law the plant evaluates on its own true
bank, roll rate, heading and yaw rate at every physics step (``LateralCommand.law``)::

    roll_ref = 0.5 * yaw                         (bank gently against the heading error, so
                                                  that the heading hold does not fight the leveler)
    aileron  = clip(-(roll_p (roll - roll_ref) + roll_d p), -1, 1)
    rudder   = clip(-heading_p yaw - yaw_rate_d r, -1, 1)

(``yaw`` the heading from the runway axis, nose left positive, ``r`` its rate). It keeps the
wings level and the nose on the runway axis, so that the paper's longitudinal method flies
alone in the plane it assumes (§IV); paper mode flies it, as every shipped scenario does.
It sees the truth only through the plant's call of its law: no true state reaches it
through the loop.

``vision`` (:class:`VisionLateral`) flies the lateral axis on the camera alone: the loop hands
it the image's bounds on the camera's bank, heading from the runway axis and offset from
the centre line (:mod:`harness.vision.lateral`; ``reads_vision``), and it tracks their
centres with alpha-beta filters (offset and its rate, heading and yaw rate, bank and roll
rate). On the approach it flies the centre line through the bank (a crab emerges in a
crosswind, the track held along the runway)::

    y_cg     = y_camera - camera_offset_x_m sin(yaw)      (the camera is ahead of the CG)
    vy_ref   = clip(-y_cg / offset_time_s, +-max_drift_mps)
    roll_ref = clip(-atan((vy_ref - vy) / (drift_time_s g)), +-max_bank_deg)
               (d vy/dt = -g tan(roll) in a coordinated turn: first order in drift_time_s)
    aileron  = clip(-(roll_p (roll - roll_ref) + roll_d p), -1, 1)
    rudder   = clip(-yaw_rate_d (r - r_turn), -1, 1),  r_turn = -g tan(roll) / V_start

Just before touchdown, once the centre of the image's bound on the camera's height
(``intervals["h"]``, the flare's) is below ``decrab_height_m``, it decrabs: the rudder turns the nose to the runway
axis (``rudder = -heading_p yaw - yaw_rate_d r``) and the bank, within
``decrab_max_bank_deg``, holds the drift (a wing low into the wind); on the ground the rudder
(and the nose wheel it steers) keeps the centre line, ``yaw_ref = atan(-y_cg /
rollout_lookahead_m)``. A frame without a bank bound flies the mean aileron of the bounded
frames before it (over ``blind_aileron_time_s``: the aileron that held the bank, not the last
frame's correction, which held blind is a steady roll rate); one without heading or offset
predicts them with the filters' rates.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from harness.control.flare import AlphaBeta
from harness.interfaces import LateralCommand, LateralTruth
from harness.settings import Settings, setting

G_MPS2 = 9.80665


@dataclass(frozen=True)
class TrueStateHoldSettings(Settings):
    """Gains of the ``true_state_hold`` lateral reference (true state, outside the paper's scope)."""

    roll_p: float = setting(2.0, unit="1/rad", lo=0, hi=100, doc="aileron per rad of bank")
    roll_d: float = setting(0.5, unit="s/rad", lo=0, hi=100, doc="aileron per rad/s of roll rate")
    heading_p: float = setting(1.0, unit="1/rad", lo=0, hi=100, doc="rudder per rad of heading from the runway axis")
    yaw_rate_d: float = setting(0.5, unit="s/rad", lo=0, hi=100, doc="rudder per rad/s of yaw rate")


class TrueStateHold:
    """The ``true_state_hold`` lateral component: a TRUE-STATE REFERENCE wing leveler and
    heading hold (the module docstring has its law).

    Parameters
    ----------
    roll_p, roll_d, heading_p, yaw_rate_d : float
        the gains (:class:`TrueStateHoldSettings`).
    """

    kind = "true_state_hold"
    Settings = TrueStateHoldSettings

    def __init__(self, roll_p: float = 2.0, roll_d: float = 0.5, heading_p: float = 1.0,
                 yaw_rate_d: float = 0.5):
        self.roll_p, self.roll_d = float(roll_p), float(roll_d)
        self.heading_p, self.yaw_rate_d = float(heading_p), float(yaw_rate_d)
        self._command = LateralCommand(law=self.law)

    def step(self, obs) -> LateralCommand:
        """The frame's command: the law, evaluated by the plant on its true state."""
        return self._command

    def law(self, truth: LateralTruth) -> tuple[float, float]:
        """Aileron and rudder [-1, 1] for the true lateral state ``truth``."""
        # the gains act on the plant's own signs (heading and yaw rate positive nose right),
        # negated exactly from the runway frame's
        psi_err = -truth.yaw_rad
        r = -truth.yaw_rate_radps
        roll_ref = -0.5 * psi_err
        aileron = float(np.clip(-(self.roll_p * (truth.roll_rad - roll_ref) + self.roll_d * truth.roll_rate_radps),
                                -1, 1))
        rudder = float(np.clip(self.heading_p * psi_err + self.yaw_rate_d * r, -1, 1))
        return aileron, rudder


def reference_command(section=None) -> LateralCommand:
    """The ``true_state_hold`` law's command for a true-state reference flight (one that steps
    the plant without the loop: ``scripts/reference_flight.py``, the model identification):
    with the gains of ``section`` (a scenario's ``lateral`` section) when it is a
    ``true_state_hold``, else with the default gains."""
    settings = getattr(section, "settings", None)
    if getattr(section, "kind", None) == TrueStateHold.kind and isinstance(settings, TrueStateHoldSettings):
        return TrueStateHold(**{f.name: getattr(settings, f.name) for f in dataclasses.fields(settings)}).step(None)
    return TrueStateHold().step(None)


@dataclass(frozen=True)
class VisionLateralSettings(Settings):
    """Settings of the ``vision`` lateral controller (the module docstring has its law)."""

    offset_time_s: float = setting(8.0, unit="s", lo=0.5, hi=120, doc=(
        "time constant of the return to the centre line (the drift commanded per metre of offset)"))
    drift_time_s: float = setting(2.0, unit="s", lo=0.1, hi=30, doc="time constant of the drift loop through the bank")
    max_drift_mps: float = setting(3.0, unit="m/s", lo=0.1, hi=20, doc="largest drift commanded toward the centre line")
    max_bank_deg: float = setting(15.0, unit="deg", lo=0, lo_open=True, hi=30, doc="largest bank commanded on the approach")
    decrab_max_bank_deg: float = setting(4.5, unit="deg", lo=0, hi=15, doc=(
        "largest bank commanded in the decrab (a wing low into the wind; the touchdown allows 5 deg)"))
    decrab_bank_per_crab: float = setting(0.4, lo=0, hi=2, doc=(
        "bank [deg] commanded into the wind per deg of the crab the decrab starts from (a wing low "
        "at once, before the drift shows; within decrab_max_bank_deg)"))
    decrab_height_m: float = setting(3.0, unit="m", lo=0, hi=30, doc=(
        "the decrab starts when the centre of the image's bound on the camera's height (the flare's) is "
        "below this; "
        "the heading aimed at falls from the crab to the runway axis by decrab_end_height_m"))
    decrab_end_height_m: float = setting(3.0, unit="m", lo=0, hi=30, doc=(
        "camera height [m] by which the nose is aimed along the runway axis (equal to decrab_height_m: "
        "kicked at once)"))
    blind_aileron_time_s: float = setting(1.0, unit="s", lo=0, hi=30, doc=(
        "a frame without a bank bound flies the mean aileron of the bounded frames before it, "
        "averaged over this time constant (0: the last bounded frame's aileron, which is a "
        "transient's roll rate as often as the wings-level trim)"))
    cross_control: float = setting(0.0, lo=0, hi=2, doc=(
        "aileron added per unit of rudder in a decrab frame without a bank bound (the rudder's roll, "
        "countered open loop: the side edges alone do not tell the bank)"))
    roll_p: float = setting(5.0, unit="1/rad", lo=0, hi=100, doc="aileron per rad of bank error")
    roll_d: float = setting(0.5, unit="s/rad", lo=0, hi=100, doc="aileron per rad/s of roll rate")
    heading_p: float = setting(20.0, unit="1/rad", lo=0, hi=100, doc="rudder per rad of heading error (decrab, ground)")
    yaw_rate_d: float = setting(3.0, unit="s/rad", lo=0, hi=100, doc="rudder per rad/s of yaw rate")
    rollout_lookahead_m: float = setting(40.0, unit="m", lo=1, hi=1000, doc=(
        "on the ground the nose is steered at the centre line this far ahead"))
    filter_alpha: float = setting(0.3, lo=0, lo_open=True, hi=1, doc="alpha of the heading and offset filters")
    filter_beta: float = setting(0.03, lo=0, lo_open=True, hi=1, doc="beta of the heading and offset filters")
    roll_filter_alpha: float = setting(0.5, lo=0, lo_open=True, hi=1, doc="alpha of the bank filter")
    roll_filter_beta: float = setting(0.1, lo=0, lo_open=True, hi=1, doc="beta of the bank filter")


class VisionLateral:
    """The ``vision`` lateral controller: centre line, crab, decrab and roll-out on the
    camera's lateral bounds alone (the module docstring has its law).

    Parameters
    ----------
    (the fields of :class:`VisionLateralSettings`)
    """

    kind = "vision"
    Settings = VisionLateralSettings
    #: the loop hands it the image's bounds on bank, heading and offset (harness.vision.lateral)
    reads_vision = True
    #: ``timeseries.csv`` columns of its estimates and commands (NaN before a first estimate)
    log_columns = {"lat_y_est_m": float("nan"), "lat_vy_est_mps": float("nan"),
                   "lat_yaw_est_rad": float("nan"), "lat_roll_est_rad": float("nan"),
                   "lat_roll_ref_rad": float("nan"), "aileron_cmd": float("nan"), "rudder_cmd": float("nan")}

    def __init__(self, **settings):
        self.s = VisionLateralSettings(**settings)
        self._counts = {"lateral_unmeasured": 0, "lateral_roll_unmeasured": 0}

    def reset(self, context) -> None:
        s = self.s
        dt = context.frame_period_s
        self._lever_m = float(context.aircraft.camera_offset_x_m)
        self._speed_mps = max(float(context.start.airspeed_mps), 1.0)
        self._y = AlphaBeta(dt, s.filter_alpha, s.filter_beta)
        self._yaw = AlphaBeta(dt, s.filter_alpha, s.filter_beta)
        self._roll = AlphaBeta(dt, s.roll_filter_alpha, s.roll_filter_beta)
        self._aileron = 0.0
        self._blind_gain = 1.0 if s.blind_aileron_time_s <= 0 else min(dt / s.blind_aileron_time_s, 1.0)
        self._aileron_mean = None
        self._decrab = False
        self._crab0 = 0.0
        self._done = 0.0
        self._log = dict(self.log_columns)
        self._counts = {k: 0 for k in self._counts}

    def counters(self):
        return dict(self._counts)

    def log(self):
        return self._log

    def step(self, obs) -> LateralCommand:
        """The frame's aileron and rudder from the lateral bounds in ``obs.intervals``."""
        s = self.s
        iv = obs.intervals or {}

        def centre(key):
            b = iv.get(key)
            if b is None or not (math.isfinite(b[0]) and math.isfinite(b[1])):
                return None
            return 0.5 * (b[0] + b[1])

        roll_m, yaw_m, y_m = centre("roll"), centre("yaw"), centre("offset")
        h = centre("h")
        if h is not None and h < s.decrab_height_m:
            if not self._decrab:
                self._decrab = True
                self._crab0 = self._yaw.x if self._yaw.x is not None else 0.0
            span = s.decrab_height_m - s.decrab_end_height_m
            self._done = 1.0 if span <= 0 else min(max((s.decrab_height_m - h) / span, self._done), 1.0)
        if yaw_m is None or y_m is None:
            self._counts["lateral_unmeasured"] += 1
        yaw, r = self._yaw.update(yaw_m)
        # the CG's offset: the camera is ahead of it along the heading
        y_cg = None if y_m is None else y_m - self._lever_m * math.sin(yaw or 0.0)
        y, vy = self._y.update(y_cg)
        roll, p = self._roll.update(roll_m)
        if yaw is None or y is None:
            # the runway not seen yet: wings level on a measured bank (the horizon's), else centred
            if roll is not None and roll_m is not None:
                self._aileron = float(np.clip(-(s.roll_p * roll + s.roll_d * p), -1, 1))
                self._log = {**self.log_columns, "lat_roll_est_rad": roll, "lat_roll_ref_rad": 0.0,
                             "aileron_cmd": self._aileron, "rudder_cmd": 0.0}
            return LateralCommand(self._aileron, 0.0)
        phase = obs.phase
        if phase == "ground":
            yaw_ref = math.atan2(-y, s.rollout_lookahead_m)
            rudder = -s.heading_p * (yaw - yaw_ref) - s.yaw_rate_d * r
            roll_ref = 0.0
        else:
            vy_ref = float(np.clip(-y / s.offset_time_s, -s.max_drift_mps, s.max_drift_mps))
            bank_limit = math.radians(s.decrab_max_bank_deg if self._decrab else s.max_bank_deg)
            roll_ref = -math.atan((vy_ref - vy) / (s.drift_time_s * G_MPS2))
            if self._decrab:
                roll_ref -= s.decrab_bank_per_crab * self._crab0 * self._done
            roll_ref = float(np.clip(roll_ref, -bank_limit, bank_limit))
            if self._decrab:
                rudder = -s.heading_p * (yaw - self._crab0 * (1.0 - self._done)) - s.yaw_rate_d * r
            else:
                r_turn = -G_MPS2 * math.tan(roll if roll is not None else 0.0) / self._speed_mps
                rudder = -s.yaw_rate_d * (r - r_turn)
        rudder = float(np.clip(rudder, -1, 1))
        aileron = self._aileron
        if roll_m is None:
            self._counts["lateral_roll_unmeasured"] += 1
            if self._aileron_mean is not None:
                aileron = self._aileron_mean
            if self._decrab:
                aileron = float(np.clip(aileron + s.cross_control * rudder, -1, 1))
        elif roll is not None:
            aileron = self._aileron = float(np.clip(-(s.roll_p * (roll - roll_ref) + s.roll_d * p), -1, 1))
            m, g = self._aileron_mean, self._blind_gain
            self._aileron_mean = aileron if m is None else m + g * (aileron - m)
        self._log = {"lat_y_est_m": y, "lat_vy_est_mps": vy, "lat_yaw_est_rad": yaw,
                     "lat_roll_est_rad": roll if roll is not None else float("nan"),
                     "lat_roll_ref_rad": roll_ref, "aileron_cmd": aileron, "rudder_cmd": rudder}
        return LateralCommand(aileron, rudder)
