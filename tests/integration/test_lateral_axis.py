"""The lateral axis through the JSBSim plant and the loop: the plant flies a whole Command,
the lateral start (offset, heading, bank) is the initial state, a crosswind and a side gust
push the aircraft across the runway, the lateral component is stepped every frame with the
camera's lateral intervals only, and bad lateral input fails validation in one line."""

from __future__ import annotations

import math

import pytest

import harness
from harness.errors import ScenarioError
from harness.flight.runner import context_for, make_component
from harness.interfaces import Command, LateralCommand, LateralObservation
from harness.scenario.loader import load_scenario


def _plant(*overrides):
    s = load_scenario("headwind5", list(overrides))
    p = make_component(s.plant)
    return p, p.reset(context_for(s)), s


def _hold(s):
    from harness.control.lateral import reference_command

    return reference_command(s.lateral)


def test_the_lateral_start_is_the_initial_state():
    """Offset to 1e-6 m, heading and bank to 1e-9 rad (JSBSim's initial condition)."""
    _, st, _ = _plant("start.lateral_offset_m=12.5", "start.heading_deg=4", "start.bank_deg=-7")
    assert st.py_m == pytest.approx(12.5, abs=1e-6)
    assert st.yaw_rad == pytest.approx(math.radians(4), abs=1e-9)
    assert st.roll_rad == pytest.approx(math.radians(-7), abs=1e-9)
    assert st.camera.y_m == pytest.approx(12.5 + 1.9 * math.sin(math.radians(4)), abs=0.05)
    # the air-relative velocity along the nose (no sideslip), the headwind added: 36 m/s * sin(4 deg)
    # across the runway, the airspeed the scenario's
    assert st.vy_mps == pytest.approx(36.0 * math.sin(math.radians(4)), abs=1e-6)
    assert st.airspeed_mps == pytest.approx(36.0, abs=1e-6)


def test_a_crosswind_start_is_crabbed_on_the_centre_line():
    """start.heading_deg 0 in a crosswind: the nose into the wind by asin(crosswind / horizontal
    airspeed) (level power-off: the airspeed; descending in the powered trim: a little more),
    the track along the runway, no sideslip."""
    for power in ("idle", "trim"):
        p, st, s = _plant("wind.crosswind_mps=7.7", f"plant.power={power}")
        if power == "idle":
            assert st.yaw_rad == pytest.approx(-math.asin(7.7 / 36.0), abs=1e-9)
        else:
            assert -math.asin(7.7 / 35.0) < st.yaw_rad < -math.asin(7.7 / 36.0)
        assert st.vy_mps == pytest.approx(0.0, abs=1e-6)
        assert st.airspeed_mps == pytest.approx(36.0, abs=1e-6)
        st = p.step(0.0)
        assert abs(p.property("aero/beta-deg")) < 0.05


def test_the_true_state_hold_brings_the_wings_level_and_the_nose_to_the_axis():
    p, st, s = _plant("start.heading_deg=5", "start.bank_deg=8")
    hold = _hold(s)
    for _ in range(400):
        st = p.step(Command(0.0, hold))
    assert abs(math.degrees(st.roll_rad)) < 1.0 and abs(math.degrees(st.yaw_rad)) < 1.0


def test_a_crosswind_from_the_right_pushes_the_aircraft_left():
    """The true-state hold keeps the nose on the axis and tracks no centre line: 4 m/s from the
    right drifts the aircraft left (+y), by about the crosswind's speed after a few seconds."""
    p, st, s = _plant("wind.crosswind_mps=4")
    hold = _hold(s)
    for _ in range(250):
        st = p.step(Command(0.0, hold))
    assert st.py_m > 5.0 and 2.0 < st.vy_mps < 5.0
    q, st0, _ = _plant("wind.crosswind_mps=-4")
    for _ in range(250):
        st0 = q.step(Command(0.0, hold))
    assert st0.py_m == pytest.approx(-st.py_m, rel=0.1)


def test_a_gust_from_the_left_blows_to_the_right():
    p, st, s = _plant("wind.gusts=[{t_s: 0.2, magnitude_mps: 6, direction: left, ramp_s: 0.3, steady_s: 2}]")
    hold = _hold(s)
    for _ in range(150):
        st = p.step(Command(0.0, hold))
    # (the aircraft weathervanes into it: the drift slows once the gust has turned the nose)
    assert st.py_m < -1.0 and st.vy_mps < -0.5 and st.yaw_rad > 0


def test_a_held_aileron_rolls_and_the_neutral_command_does_not_hold_the_wings():
    """The plant holds a frame's aileron and rudder: no wing leveler is left inside it."""
    p, st, _ = _plant()
    for _ in range(50):
        st = p.step(Command(0.0, LateralCommand(0.2, 0.0)))
    assert math.degrees(st.roll_rad) > 3.0
    with pytest.raises(Exception, match="lateral command is not finite"):
        p.step(Command(0.0, LateralCommand(float("nan"), 0.0)))


class _Recorder:
    """A lateral plug-in: records what it is handed and holds a small left aileron."""

    seen: list = []

    def step(self, obs):
        type(self).seen.append(obs)
        return LateralCommand(-0.1, 0.0)


def test_the_lateral_component_is_stepped_every_frame_with_vision_only():
    _Recorder.seen = []
    s = harness.load_scenario("smoke", {"lateral.kind": _Recorder(), "stop.max_time_s": 2.0})
    run = harness.run(s, figures=False)
    seen = _Recorder.seen
    assert len(seen) == len(run.timeseries)
    assert all(type(o) is LateralObservation for o in seen)
    assert [o.k for o in seen] == list(range(len(seen)))
    measured = [o for o in seen if o.intervals is not None]
    assert measured and all(set(o.intervals) == {"roll"} for o in measured)
    rows = run.timeseries
    for o in measured:   # the detector's bank interval, beside the logged truth
        assert o.intervals["roll"].lo <= rows["roll_rad"].iloc[o.k] <= o.intervals["roll"].hi
    assert run.summary["lateral"].endswith("_Recorder") or run.summary["lateral"]
    assert rows["roll_rad"].iloc[-1] < math.radians(-1.0)       # the held left aileron flew


@pytest.mark.parametrize("key, value, says", [
    ("wind.crosswind_mps", 16, "wind.crosswind_mps: 16"),
    ("start.bank_deg", -20, "start.bank_deg: -20"),
    ("start.heading_deg", 25, "start.heading_deg: 25"),
    ("start.lateral_offset_m", 150, "start.lateral_offset_m: 150"),
])
def test_lateral_values_outside_their_bounds_fail_in_one_line(key, value, says):
    with pytest.raises(ScenarioError) as err:
        load_scenario("headwind5", [f"{key}={value}"])
    text = str(err.value)
    assert text.startswith(says) and "\n" not in text


def test_a_start_that_puts_the_runway_out_of_view_is_refused():
    with pytest.raises(ScenarioError) as err:
        load_scenario("headwind5", ["start.lateral_offset_m=80", "start.distance_m=150"])
    assert "off the nose" in str(err.value) and "\n" not in str(err.value)
    # turned toward the runway it is in view
    load_scenario("headwind5", ["start.lateral_offset_m=80", "start.distance_m=150", "start.heading_deg=-20"])


def test_the_linear_plant_has_no_lateral_axis():
    with pytest.raises(ScenarioError) as err:
        load_scenario("linear-headwind5", ["wind.crosswind_mps=3"])
    assert "the linear plant has none" in str(err.value)


def test_the_vision_lateral_flies_on_the_image_s_bounds_only():
    """smoke from 8 m left of the centre line with ``lateral.kind: vision``: the image's bank,
    heading and offset bounds (the detector's, then the side edges') hold the truth in every
    frame they exist, the controller's offset estimate stays near the truth, and the aircraft is closer
    to the centre line at the end; a true-state-hold run records no lateral columns."""
    import numpy as np

    s = harness.load_scenario("smoke", {"lateral.kind": "vision", "start.lateral_offset_m": 8.0})
    run = harness.run(s, figures=False)
    ts = run.timeseries
    for q in ("lat_roll", "lat_yaw", "lat_y"):
        lo, hi, tr = ts[f"{q}_lo"], ts[f"{q}_hi"], ts[f"{q}_true"]
        bounded = np.isfinite(lo) & np.isfinite(hi)
        assert bounded.sum() > 100, q
        assert ((lo[bounded] <= tr[bounded]) & (tr[bounded] <= hi[bounded])).all(), q
    seen = np.isfinite(ts["lat_y_lo"])
    # the estimate (of the CG) stays within the bound's half width and 0.7 m of the truth (the
    # flare's side-edge bounds are metres wide, the approach's decimetres)
    half = 0.5 * (ts["lat_y_hi"] - ts["lat_y_lo"])[seen]
    assert (abs(ts["lat_y_est_m"][seen] - ts["py_m"][seen]) <= half + 0.7).all()
    assert abs(ts["py_m"].iloc[-1]) < 6.0
    assert run.summary["lateral"] == "vision" and "touchdown_y_m" in run.summary
    plain = harness.run(harness.load_scenario("smoke", {"stop.max_time_s": 1.0}), figures=False)
    assert not [c for c in plain.timeseries.columns if c.startswith("lat_")]


def test_the_command_line_exits_2_on_a_lateral_value_out_of_bounds(capsys):
    from harness.cli import main

    assert main(["run", "headwind5", "--set", "wind.crosswind_mps=16", "--quiet", "--no-figures"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err == ["error: wind.crosswind_mps: 16.0 is outside [-15, 15]"]


def test_a_run_folder_with_the_old_wing_leveler_key_still_loads():
    """``aircraft.wing_leveler`` (run folders written before the lateral component) reads as
    ``true_state_hold``'s gains; set twice differently, or with another lateral kind, it is refused."""
    s = harness.load_scenario({"extends": "headwind5", "aircraft": {"wing_leveler": {"roll_p": 3.0, "roll_d": 0.5}}})
    assert s.lateral.kind == "true_state_hold" and s.lateral.settings.roll_p == 3.0
    with pytest.raises(ScenarioError, match="set the same gain"):
        harness.load_scenario({"extends": "headwind5", "aircraft": {"wing_leveler": {"roll_p": 3.0}},
                               "lateral": {"roll_p": 2.5}})
    with pytest.raises(ScenarioError, match="lateral.kind 'vision'"):
        harness.load_scenario({"extends": "headwind5", "aircraft": {"wing_leveler": {"roll_p": 3.0}},
                               "lateral": {"kind": "vision"}})


class _BankHolder:
    """A lateral plug-in that reads the image's lateral bounds and holds 4.5 deg of bank on the
    centre of their bank interval (the last aileron where there is none)."""

    reads_vision = True
    bank_rad = math.radians(4.5)

    def __init__(self):
        self.aileron = 0.0

    def step(self, obs):
        roll = (obs.intervals or {}).get("roll")
        if roll is not None:
            self.aileron = max(-1.0, min(1.0, -5.0 * (0.5 * (roll.lo + roll.hi) - self.bank_rad)))
        return LateralCommand(self.aileron, 0.0)


class _DetectorBankHolder(_BankHolder):
    """The same on the detector's bank interval alone (no lateral bounds: ``reads_vision`` False)."""

    reads_vision = False


@pytest.mark.parametrize("holder", [_BankHolder, _DetectorBankHolder])
def test_a_bank_beyond_the_height_bound_s_hypothesis_takes_the_image_s_bank(holder):
    """smoke flown banked 4.5 deg (a plug-in holding it on the image's bank interval, with and
    without the lateral bounds): where the detector's bank interval reaches beyond the height
    bound's 3-deg hypothesis, the height and pitch intervals (``h``, ``htheta``) are the bound
    with that measured bank, and hold the truth in every frame, the banked ones included (with
    the hypothesis they missed it)."""
    import numpy as np

    s = harness.load_scenario("smoke", {"lateral.kind": holder(), "stop.max_time_s": 2.0})
    ts = harness.run(s, figures=False).timeseries
    banked = np.abs(ts["roll_rad"]) > math.radians(3.5)
    for q in ("h", "htheta"):
        lo, hi, tr = ts[f"{q}_lo"], ts[f"{q}_hi"], ts[f"{q}_true"]
        bounded = np.isfinite(lo) & np.isfinite(hi)
        assert (bounded & banked).sum() >= 30, q
        assert ((lo[bounded] <= tr[bounded]) & (tr[bounded] <= hi[bounded])).all(), q


def test_the_horizon_bounds_the_bank_and_keeps_the_flare_sound():
    """smoke flown banked 4.5 deg to the ground (the plug-in holding it on the frame's bank
    interval): without the horizon the flare has no bank bound, its height bound stands on
    the 3-deg hypothesis and misses the truth; with ``camera.horizon`` the sky's edge bounds
    the bank in every frame, the flare's height and pitch bounds take it, and every interval
    of every frame holds the truth."""
    import numpy as np

    def fly(horizon):
        s = harness.load_scenario("smoke", {"lateral.kind": _DetectorBankHolder(), "camera.horizon": horizon})
        return harness.run(s, figures=False)

    off, on = fly(False), fly(True)
    assert off.summary["interval_violations"] > 0
    assert on.summary["interval_violations"] == 0
    ts = on.timeseries
    assert np.isfinite(ts["hz_roll_lo"]).all()
    flare = (ts["phase"] == "flare") & (np.abs(ts["roll_rad"]) > math.radians(3.5))
    bounded = flare & np.isfinite(ts["h_lo"])
    assert flare.sum() >= 20 and bounded.sum() >= 0.5 * flare.sum(), (flare.sum(), bounded.sum())
