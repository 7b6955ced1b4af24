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


# ------------------------------------------------------------------ the vision controller

from types import SimpleNamespace  # noqa: E402

from harness.control.lateral import VisionLateral  # noqa: E402
from harness.interfaces import Interval, LateralObservation  # noqa: E402

G = 9.80665


def _ctx(lever_m=1.9, speed_mps=36.0, tau=0.02):
    return SimpleNamespace(frame_period_s=tau, aircraft=SimpleNamespace(camera_offset_x_m=lever_m),
                           start=SimpleNamespace(airspeed_mps=speed_mps))


def _obs(k, y_m, yaw_rad, roll_rad, phase="mpc", half=0.01, h_m=None):
    iv = {"roll": Interval(roll_rad - half, roll_rad + half), "yaw": Interval(yaw_rad - half, yaw_rad + half),
          "offset": Interval(y_m - 10 * half, y_m + 10 * half)}
    if h_m is not None:
        iv["h"] = Interval(h_m - 0.1, h_m + 0.1)
    return LateralObservation(t=0.02 * k, k=k, phase=phase, frame_period_s=0.02, intervals=iv)


def _fly(ctrl, y0=10.0, crosswind_mps=0.0, seconds=40.0, phase="mpc", yaw0=0.0):
    """A coordinated-turn point mass: bank from aileron (first order), heading rate -g tan(roll)/V,
    drift V sin(yaw) + crosswind; the controller sees its true state as 0.02-wide intervals."""
    V, tau = 36.0, 0.02
    y, yaw, roll, p = y0, yaw0, 0.0, 0.0
    ctrl.reset(_ctx(lever_m=0.0))
    out = []
    for k in range(int(seconds / tau)):
        cmd = ctrl.step(_obs(k, y, yaw, roll, phase))
        p += (6.0 * cmd.aileron_norm - 2.0 * p) * tau      # roll acceleration from aileron, damped
        roll += p * tau
        yaw += (-G * math.tan(roll) / V - 2.0 * cmd.rudder_norm * (phase != "mpc")) * tau
        y += (V * math.sin(yaw) + crosswind_mps) * tau
        out.append((y, yaw, roll))
    return out


def test_the_vision_controller_returns_to_the_centre_line_and_crabs_into_the_wind():
    """From 10 m left: within 0.5 m after 40 s, banks at most 15 deg; in 7.7 m/s from the right
    (the wind blows +y) the heading settles at the crab, -asin(7.7/36), within 1 deg."""
    path = _fly(VisionLateral())
    assert abs(path[-1][0]) < 0.5
    assert max(abs(r) for _, _, r in path) <= math.radians(15.0) + 1e-3
    path = _fly(VisionLateral(), y0=0.0, crosswind_mps=7.7, seconds=60.0)
    assert abs(path[-1][0]) < 0.5
    assert path[-1][1] == pytest.approx(-math.asin(7.7 / 36.0), abs=math.radians(1.0))


def test_the_vision_controller_signs():
    """Left of the centre line it banks right (positive aileron first); below the decrab height the
    rudder turns a nose that points left back to the right (negative rudder), above it the
    rudder only damps the yaw rate (a held crab)."""
    c = VisionLateral()
    c.reset(_ctx())
    cmds = [c.step(_obs(k, 10.0, 0.0, 0.0)) for k in range(5)]
    assert cmds[-1].aileron_norm > 0
    c.reset(_ctx())
    cmd = [c.step(_obs(k, 0.0, math.radians(5), 0.0, phase="flare", h_m=10.0)) for k in range(5)][-1]
    assert cmd.rudder_norm == pytest.approx(0.0, abs=1e-9)
    cmd = [c.step(_obs(k, 0.0, math.radians(5), 0.0, phase="flare", h_m=2.0)) for k in range(5, 10)][-1]
    assert cmd.rudder_norm < 0


def test_without_intervals_it_holds_the_aileron_and_counts_the_frames():
    """``blind_aileron_time_s: 0``: a frame without bounds holds the last bounded frame's aileron."""
    c = VisionLateral(blind_aileron_time_s=0.0)
    c.reset(_ctx())
    first = [c.step(_obs(k, 5.0, 0.0, 0.0)) for k in range(10)][-1]
    blind = c.step(LateralObservation(t=0.2, k=10, phase="mpc", frame_period_s=0.02, intervals=None))
    assert blind.aileron_norm == first.aileron_norm
    assert c.counters() == {"lateral_unmeasured": 1, "lateral_roll_unmeasured": 1}
    c.reset(_ctx())
    assert c.step(LateralObservation(t=0.0, k=0, phase="mpc", frame_period_s=0.02)) == LateralCommand(0.0, 0.0)


@pytest.mark.parametrize("time_s", [0.2, 1.0, 5.0])
def test_a_frame_without_a_bank_bound_flies_the_mean_aileron(time_s):
    """By default a frame whose bounds hold no bank flies the exponential mean (time constant
    ``blind_aileron_time_s``, one frame's weight ``tau / time_s``) of the bounded frames'
    ailerons, recomputed here from the commands; not the last one, a transient's roll rate."""
    c = VisionLateral(blind_aileron_time_s=time_s)
    c.reset(_ctx())
    rolls = [math.radians(3.0 * math.sin(0.3 * k)) for k in range(60)]
    ailerons = [c.step(_obs(k, 2.0, 0.0, r)).aileron_norm for k, r in enumerate(rolls)]
    g, mean = 0.02 / time_s, ailerons[0]
    for a in ailerons[1:]:
        mean += g * (a - mean)
    iv = {"yaw": Interval(-0.01, 0.01), "offset": Interval(1.9, 2.1)}   # no bank bound
    blind = c.step(LateralObservation(t=1.2, k=60, phase="mpc", frame_period_s=0.02, intervals=iv))
    assert blind.aileron_norm == pytest.approx(mean, abs=1e-12)
    assert abs(blind.aileron_norm - ailerons[-1]) > 1e-3
