"""The powered approach (plant.power: trim): the throttle that holds the start airspeed on the
slope, a stabilized start, flaps where the path is steeper than the idle glide, the throttle
closed in the flare, and one line where no setting holds the slope."""

from __future__ import annotations

import math

import pytest

from harness.errors import PlantError
from harness.flight.runner import context_for, make_component
from harness.scenario.loader import load_scenario

FT = 0.3048


def _plant(*overrides):
    s = load_scenario("headwind5", ["plant.power=trim", *overrides])
    p = make_component(s.plant)
    return p, p.reset(context_for(s)), s


def test_the_trim_holds_airspeed_and_path_for_seconds():
    """Hands off from the stabilized start: airspeed within 0.5 m/s and the flight path within
    1 deg of the glide slope over 3 s (a start 0.2 m/s off the trim's airspeed, from the
    initial-condition recipe, starts a slow phugoid)."""
    p, st, s = _plant()
    assert 0.0 < p.trim_throttle < 1.0 and p.property("propulsion/engine/set-running") == 1
    gamma = -math.degrees(math.atan(1 / s.glide_slope.ratio))
    for _ in range(150):
        st = p.step(0.0)
        assert abs(st.airspeed_mps - 36.0) < 0.5
        assert abs(math.degrees(math.atan2(st.vz_mps, st.vx_mps)) - gamma) < 1.0
    assert st.throttle == p.trim_throttle and st.engine_rpm > 1000


def test_power_off_starts_level_as_before():
    s = load_scenario("headwind5")
    p = make_component(s.plant)
    st = p.reset(context_for(s))
    assert st.theta_rad == pytest.approx(0.0, abs=1e-9)
    assert p.property("propulsion/engine/set-running") == 0 and p.state_columns == ()
    assert "trim_throttle" not in p.info()


def test_a_steep_path_takes_flaps():
    p, _, _ = _plant("wind.headwind_mps=-5")
    assert p.flaps_deg in (10.0, 20.0, 30.0) and p.property("fcs/flap-pos-deg") == pytest.approx(p.flaps_deg)
    assert p.info()["flaps_deg"] == p.flaps_deg


def test_no_setting_holds_it_and_says_so_in_one_line():
    with pytest.raises(PlantError) as err:
        _plant("wind.headwind_mps=-15", "weight_lb=1900")
    text = str(err.value)
    assert "\n" not in text and text.startswith("plant.power: trim: holding 36 m/s TAS")
    assert "needs less than idle with 30 deg of flaps" in text


def test_a_stabilized_start_refuses_a_start_pitch():
    with pytest.raises(PlantError, match=r"start.pitch_deg \(2\)"):
        _plant("start.pitch_deg=2")


def test_the_throttle_closes_over_its_time_from_the_flare_s_start():
    p, _, s = _plant("plant.throttle_close_s=1.0")
    for _ in range(10):
        p.step(0.0)
    p.start_flare()
    seen = []
    for _ in range(60):                       # 1.2 s at 50 fps
        seen.append(p.step(0.0).throttle)
    assert seen[0] < p.trim_throttle and seen[-1] == 0.0
    assert all(b <= a for a, b in zip(seen, seen[1:]))
    assert seen[24] == pytest.approx(p.trim_throttle * (1 - 0.5), abs=p.trim_throttle * 0.03)


def test_a_powered_run_records_throttle_and_rpm(tmp_path):
    from harness.flight.runner import fly_scenario

    s = load_scenario("smoke", ["plant.power=trim", "stop.max_time_s=1.0"])
    rows = fly_scenario(s).rows
    assert {"throttle", "engine_rpm"} <= set(rows[0])
    plain = fly_scenario(load_scenario("smoke", ["stop.max_time_s=1.0"])).rows
    assert "throttle" not in plain[0]
