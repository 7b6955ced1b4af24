"""Tests of harness.plants.linear.LinearPlant."""

import math

import numpy as np
import pytest

from harness.estimation import model as M
from harness.config import ModelParams, StartConfig, WindConfig
from harness.scenario.sections import Scenario
from harness.errors import PlantError
from harness.flight.runner import context_for
from harness.plants.linear import LinearPlant, focal_length_px

PARAMS = ModelParams(t_f=1.0, C_v_to_v=1.5, C_v_to_q=12.0, C_theta_to_v=1.5, theta_0=0.02,
                     C_theta_to_q=-12.0, C_q_to_q=-4.0, C_de_to_q=-13.0, delta_0=-0.03,
                     C_w=1.0)


def scenario(**start):
    return Scenario(wind=WindConfig(headwind_mps=5.0), start=StartConfig(**start))


def test_initial_state_and_overridden_params():
    sc = scenario()
    p = LinearPlant(PARAMS)
    s = p.reset(context_for(sc))
    v_e = 31.0
    d0 = math.hypot(250.0, 250.0 / 9.0)
    assert p.params.t_f == pytest.approx(d0 / v_e, rel=1e-12)
    fx = 320.0 / math.tan(math.radians(16.0))
    assert focal_length_px(sc) == pytest.approx(fx)
    assert p.params.C_w == pytest.approx(fx * 20.0 / v_e, rel=1e-12)
    # dynamic parameters untouched
    assert p.params.C_de_to_q == PARAMS.C_de_to_q
    assert s.px_m == pytest.approx(-250.0, abs=1e-9)
    assert s.pz_m == pytest.approx(250.0 / 9.0, abs=1e-9)
    # velocity parallel to the ground, at the ground speed; airspeed 36 m/s
    assert s.vz_mps == pytest.approx(0.0, abs=1e-12)
    assert s.vx_mps == pytest.approx(v_e)
    assert s.airspeed_mps == pytest.approx(36.0)
    assert p.x[0] == pytest.approx(0.0, abs=1e-12)
    assert p.x[1] == pytest.approx(math.atan(1 / 9))
    assert not s.on_ground


def test_height_offset_and_pitch_start():
    p = LinearPlant(PARAMS)
    s = p.reset(context_for(scenario(height_offset_m=10.0, pitch_deg=2.0, pitch_rate_degps=1.0)))
    assert s.pz_m == pytest.approx(250.0 / 9.0 + 10.0)
    # above the slope the runway appears lower: theta_p = atan(pz/px) - gamma_R < 0
    assert p.x[0] == pytest.approx(math.atan((250.0 / 9.0 + 10.0) / -250.0) + math.atan(1 / 9))
    assert p.x[0] < 0
    assert s.theta_rad == pytest.approx(math.radians(2.0))
    assert s.q_radps == pytest.approx(math.radians(1.0))
    assert s.camera.pitch_rad == s.theta_rad


def test_step_is_the_exact_discrete_model_and_clips():
    sc = scenario()
    p = LinearPlant(PARAMS)
    p.reset(context_for(sc))
    x = p.x
    for k, de in enumerate([0.0, -3.0, 2.0, 50.0, -50.0]):
        s = p.step(de)
        applied = min(max(de, -28.0), 23.0)
        assert s.elevator_deg == applied
        x = M.step_state(x, math.radians(applied), p.params, k, sc.frame_period_s)
        np.testing.assert_array_equal(p.x, x)
        assert s.t_s == pytest.approx((k + 1) * 0.02)
        # geometry follows d = V_E (t_f - t)
        assert math.hypot(s.px_m, s.pz_m) == pytest.approx(31.0 * (p.params.t_f - s.t_s))


def test_bad_steps_refused():
    sc = scenario()
    p = LinearPlant(PARAMS)
    p.reset(context_for(sc))
    with pytest.raises(PlantError):
        p.step(float("nan"))
    with pytest.raises(PlantError):
        LinearPlant(PARAMS).step(0.0)


def test_outputs_match_width_signal():
    """z = C_w/(t_f - t) equals fx * width / d along the trajectory."""
    sc = scenario()
    p = LinearPlant(PARAMS)
    s = p.reset(context_for(sc))
    fx = focal_length_px(sc)
    for _ in range(50):
        s = p.step(-1.0)
    d = math.hypot(s.px_m, s.pz_m)
    assert M.width_signal(p.params, s.t_s) == pytest.approx(fx * 20.0 / d, rel=1e-12)
