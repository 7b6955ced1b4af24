"""Plant states and a stand-in detection for the supervisor's tests."""

from __future__ import annotations

from harness.config import PlantState, Pose


def state(x=-200.0, z=22.0, on_ground=False, parts=(), vz=-0.5):
    return PlantState(t_s=0.0, px_m=x, pz_m=z, vx_mps=31.0, vz_mps=vz, theta_rad=0.0, q_radps=0.0,
                      airspeed_mps=36.0, alpha_rad=0.05, camera=Pose(x + 1.9, 0.0, z, 0.0, 0.0, 0.0),
                      on_ground=on_ground, contact_parts=parts)


SEEN = object()                 # any detection that is not a NotSeen
