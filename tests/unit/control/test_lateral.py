"""The ``true_state_hold`` lateral reference: its law against an independent implementation in
the plant's own signs (JSBSim's heading and yaw rate, positive nose right), its command, and
the gains a reference flight takes from a scenario's ``lateral`` section."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from harness.control.lateral import TrueStateHold, TrueStateHoldSettings, reference_command
from harness.interfaces import LateralCommand, LateralTruth
from harness.scenario.loader import load_scenario


def _jsbsim_signs_law(g, phi, p, psi, r):
    """The wing leveler as written on JSBSim's properties (psi, r positive nose right)."""
    psi_err = math.atan2(math.sin(psi), math.cos(psi))
    roll_ref = -0.5 * psi_err
    aileron = float(np.clip(-(g.roll_p * (phi - roll_ref) + g.roll_d * p), -1, 1))
    rudder = float(np.clip(g.heading_p * psi_err + g.yaw_rate_d * r, -1, 1))
    return aileron, rudder


angle = st.floats(-3.0, 3.0, allow_nan=False)
rate = st.floats(-2.0, 2.0, allow_nan=False)


@settings(max_examples=300, deadline=None)
@given(phi=angle, p=rate, psi=angle, r=rate, gain=st.floats(0.0, 5.0))
def test_the_law_is_the_wing_leveler_bit_for_bit(phi, p, psi, r, gain):
    """Given the runway frame's signs (yaw = -psi wrapped, yaw rate = -r), the law returns
    exactly (==) what the wing leveler computed on JSBSim's: shipped runs keep their bytes."""
    hold = TrueStateHold(roll_p=gain, roll_d=0.5, heading_p=1.0 + gain, yaw_rate_d=0.5)
    truth = LateralTruth(phi, p, -math.atan2(math.sin(psi), math.cos(psi)), -r)
    assert hold.law(truth) == _jsbsim_signs_law(hold, phi, p, psi, r)


def test_it_levels_the_wings_and_turns_the_nose_back():
    hold = TrueStateHold()
    aileron, _ = hold.law(LateralTruth(math.radians(10), 0.0, 0.0, 0.0))
    assert aileron < 0                                  # right wing down: roll left
    _, rudder = hold.law(LateralTruth(0.0, 0.0, math.radians(5), 0.0))
    assert rudder < 0                                   # nose left: yaw right (negative rudder)
    assert hold.law(LateralTruth(3.0, 5.0, 0.0, 0.0))[0] == -1.0   # clipped


def test_its_command_carries_the_law_and_no_held_values():
    hold = TrueStateHold()
    cmd = hold.step(None)
    assert isinstance(cmd, LateralCommand) and cmd.law == hold.law
    assert (cmd.aileron_norm, cmd.rudder_norm) == (0.0, 0.0)


def test_a_reference_flight_takes_the_scenario_s_gains():
    s = load_scenario("headwind5", ["lateral.roll_p=3.5"])
    truth = LateralTruth(0.1, 0.0, 0.0, 0.0)
    assert reference_command(s.lateral).law(truth) == TrueStateHold(roll_p=3.5).law(truth)
    assert reference_command(None).law(truth) == TrueStateHold().law(truth)


def test_the_gains_are_declared_with_bounds():
    fields = {f.name for f in TrueStateHoldSettings.__dataclass_fields__.values()}
    assert fields == {"roll_p", "roll_d", "heading_p", "yaw_rate_d"}
    with pytest.raises(Exception) as err:
        load_scenario("headwind5", ["lateral.roll_p=-1"])
    assert "lateral.roll_p" in str(err.value)
