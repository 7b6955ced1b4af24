"""A controller plug-in: holds the measured pitch at a target with a proportional elevator.

Fly it: .venv/bin/harness run examples/plugins/pitch-hold.yaml
(the scenario's folder is searched for ``pitch_hold``, so no PYTHONPATH is needed).
"""

import math


class PitchHold:
    """Holds the measured pitch at ``target_deg`` with a proportional elevator.

    Parameters
    ----------
    target_deg : float
        the pitch to hold [deg].
    gain : float
        elevator per pitch error [deg/deg]; positive elevator = nose down.
    """

    def __init__(self, target_deg: float = 0.0, gain: float = 2.0):
        self.target_rad = math.radians(target_deg)
        self.gain = gain
        self.frames_unseen = 0

    def step(self, obs):
        if obs.measurement is None:
            self.frames_unseen += 1
            return None                          # runway not seen: hold the last command
        theta = obs.measurement["y2"].mid        # y2 = pitch [rad], a sound interval
        return self.gain * math.degrees(theta - self.target_rad)

    def counters(self):
        """Counted in summary.json's ``fallbacks``."""
        return {"pitch_hold_unseen": self.frames_unseen}
