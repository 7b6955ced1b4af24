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
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from harness.interfaces import LateralCommand, LateralTruth
from harness.settings import Settings, setting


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
