"""A first contact judged across the runway: the outboard main wheel inside the edge with a
margin, the nose on the axis, no side drift, the wings level; each failure has its own
outcome name and a reason that carries the value and its limit."""

from __future__ import annotations

import math

import pytest

from harness.config import PlantState, Pose
from harness.flight.supervisor import contact_outcome, lateral_contact
from harness.interfaces import Outcome
from harness.scenario.procedure import StopConfig

STOP = StopConfig()
GEOMETRY = (20.0, -0.437, 1.092)       # the default runway's width, c172p's main gear


def _state(py=0.0, yaw_deg=0.0, roll_deg=0.0, vx=30.0, vy=0.0):
    return PlantState(t_s=0.0, px_m=100.0, pz_m=1.5, vx_mps=vx, vz_mps=-0.5, theta_rad=0.1, q_radps=0.0,
                      airspeed_mps=35.0, alpha_rad=0.1, camera=Pose(0, 0, 0, 0, 0, 0), on_ground=True,
                      py_m=py, vy_mps=vy, roll_rad=math.radians(roll_deg), yaw_rad=math.radians(yaw_deg),
                      contact_parts=("main",))


def _outcome(**kw):
    contact = {"parts": ["main"], "vz_mps": -0.5, "px_m": 100.0, **lateral_contact(_state(**kw), *GEOMETRY)}
    return contact_outcome(contact, STOP, 1000.0)


def test_the_wheel_geometry_against_the_corner_of_a_rotated_rectangle():
    """Independent: the two main wheels as points of the body frame rotated by the heading."""
    for py, yaw_deg in ((0.0, 0.0), (5.0, 3.0), (-7.5, -8.0), (8.0, 20.0)):
        st = _state(py=py, yaw_deg=yaw_deg)
        yaw = math.radians(yaw_deg)
        wheels = [py + (-0.437) * math.sin(yaw) + side * 1.092 * math.cos(yaw) for side in (-1, 1)]
        expected = 10.0 - max(abs(w) for w in wheels)
        assert lateral_contact(st, *GEOMETRY)["edge_margin_m"] == pytest.approx(expected, abs=1e-12)


def test_the_drift_is_the_ground_velocity_across_the_nose():
    # crabbed 5 deg left, tracking the axis: the gear slides to the right of its nose
    st = _state(yaw_deg=5.0, vx=30.0, vy=0.0)
    assert lateral_contact(st, *GEOMETRY)["drift_mps"] == pytest.approx(-30.0 * math.sin(math.radians(5)))
    # tracking along the nose: no drift
    st = _state(yaw_deg=5.0, vx=30.0 * math.cos(math.radians(5)), vy=30.0 * math.sin(math.radians(5)))
    assert lateral_contact(st, *GEOMETRY)["drift_mps"] == pytest.approx(0.0, abs=1e-12)


def test_on_the_centre_line_aligned_and_level_is_a_landing():
    assert _outcome(py=1.0, yaw_deg=1.0, roll_deg=2.0)[0] is Outcome.LANDED


@pytest.mark.parametrize("kw, outcome, says", [
    ({"py": 7.5}, Outcome.RUNWAY_EXCURSION, "1.41 m inside the runway's edge"),
    ({"py": -12.0}, Outcome.RUNWAY_EXCURSION, "3.09 m outside the runway's edge"),
    ({"yaw_deg": 6.0, "vx": 30 * math.cos(math.radians(6)), "vy": 30 * math.sin(math.radians(6))},
     Outcome.SIDE_LOAD, "nose 6.0 deg from the runway axis"),
    ({"vy": 1.5}, Outcome.SIDE_LOAD, "drifting sideways at 1.50 m/s"),
    ({"roll_deg": -6.0}, Outcome.BANKED_CONTACT, "banked 6.0 deg at contact (at most 5)"),
])
def test_each_lateral_failure_has_its_name_and_reason(kw, outcome, says):
    got, why = _outcome(**kw)
    assert got is outcome and says in why, why


def test_the_longitudinal_outcomes_come_first():
    contact = {"parts": ["nose"], "vz_mps": -0.5, "px_m": -3.0, **lateral_contact(_state(py=30.0), *GEOMETRY)}
    assert contact_outcome(contact, STOP, 1000.0)[0] is Outcome.UNDERSHOOT
    # a contact without lateral facts (a plant without a lateral axis) is judged along the runway only
    assert contact_outcome({"parts": ["main"], "vz_mps": -0.5, "px_m": 10.0}, STOP, 1000.0)[0] is Outcome.LANDED
