"""JSBSim c172p plant: initial conditions, elevator mapping and sign, glide, determinism."""

import math

import numpy as np
import pytest

from harness.errors import PlantError
from harness.plants.jsbsim import JSBSimPlant
from harness.flight.runner import context_for, make_component
from harness.scenario.loader import load_scenario

from testpaths import ROOT
HEADWIND5 = ROOT / "scenarios" / "headwind5.yaml"


def plant(*overrides, frame_steps=2):
    """A reset plant whose step() is ``frame_steps`` physics steps of 0.01 s."""
    fps = {1: "100", 2: "50"}[frame_steps]
    p = JSBSimPlant()
    p.reset(context_for(load_scenario(HEADWIND5, [f"camera.fps={fps}", *overrides])))
    return p


@pytest.mark.parametrize("headwind", [-3.0, 0.0, 5.0, 10.0])
def test_initial_conditions_match_scenario(headwind):
    p = plant(f"wind.headwind_mps={headwind}", frame_steps=1)
    st = p.step(0.0)  # the wind enters at the first step (field-notes recipe)
    tas = p.property("velocities/vt-fps") * 0.3048
    assert tas == pytest.approx(36.0, abs=0.02)
    assert st.vx_mps == pytest.approx(36.0 - headwind, abs=0.02)
    # wind is the velocity of the air mass: a headwind blows toward -x (south)
    assert p.property("atmosphere/wind-north-fps") * 0.3048 == pytest.approx(-headwind, abs=1e-9)
    assert st.pz_m == pytest.approx(250.0 / 9.0, abs=0.01)
    assert st.px_m == pytest.approx(-250.0 + st.vx_mps * 0.01, abs=0.02)
    assert abs(st.vz_mps) < 0.2 and abs(st.theta_rad) < 1e-3 and abs(st.q_radps) < 0.05
    assert p.weight_lb() == pytest.approx(2405.0, abs=1e-6)


def test_initial_state_exact_before_first_step():
    p = JSBSimPlant()
    st = p.reset(context_for(load_scenario(HEADWIND5)))
    assert st.px_m == pytest.approx(-250.0, abs=1e-6)
    assert st.pz_m == pytest.approx(250.0 / 9, abs=1e-6)
    assert st.theta_rad == pytest.approx(0.0, abs=1e-9) and st.q_radps == pytest.approx(0.0, abs=1e-9)
    assert st.camera.x_m == pytest.approx(-250.0 + 1.9, abs=1e-6)  # camera at the nose


@pytest.mark.parametrize("weight", [2200.0, 2550.0])
def test_weight(weight):
    assert plant(f"weight_lb={weight}").weight_lb() == pytest.approx(weight, abs=1e-6)


def test_engine_off():
    p = plant()
    assert p.property("propulsion/engine/set-running") == 0
    assert p.property("fcs/throttle-cmd-norm") == 0


def test_elevator_mapping_and_limits():
    p = plant()
    trim = p.trim_elevator_deg
    assert -12 < trim < 0
    for cmd in (-12.0, -3.0, 0.0, 4.0, 12.0):
        st = p.step(cmd)
        # c172p.xml scales by 0.01745 rad/deg, not pi/180: 2e-4 relative
        assert p.property("fcs/elevator-pos-deg") == pytest.approx(trim + cmd, rel=3e-4)
        assert st.elevator_deg == pytest.approx(cmd, abs=0.01)
    p.step(100.0)  # clipped to the airframe's +23 deg
    assert p.property("fcs/elevator-pos-deg") == pytest.approx(23.0, rel=3e-4)
    p.step(-100.0)
    assert p.property("fcs/elevator-pos-deg") == pytest.approx(-28.0, rel=3e-4)


def test_positive_elevator_pitches_nose_down():
    a, b = plant(), plant()
    for _ in range(50):
        sa = a.step(+4.0)
        sb = b.step(-4.0)
    assert sa.theta_rad < sb.theta_rad - math.radians(3)


def test_open_loop_glide_is_finite_and_descends():
    p = plant()
    heights = []
    for _ in range(150):
        st = p.step(0.0)
        heights.append(st.pz_m)
        assert all(math.isfinite(v) for v in (st.px_m, st.pz_m, st.theta_rad, st.airspeed_mps))
    assert heights[-1] < heights[0] - 3.0
    assert abs(math.degrees(st.roll_rad)) < 1.0 and abs(st.py_m) < 1.0  # lateral hold


def test_determinism_to_the_bit():
    def trajectory():
        p = plant("wind.turbulence.enabled=true", "wind.turbulence.severity=3",
                  "wind.turbulence.wind_at_20ft_mps=5")
        out = []
        for k in range(100):
            st = p.step(2.0 * math.sin(k / 10))
            out.append((st.px_m, st.pz_m, st.theta_rad, st.q_radps, st.camera.z_m))
        return np.array(out)

    a, b = trajectory(), trajectory()
    assert np.array_equal(a, b)


def test_bad_command_raises():
    p = plant()
    with pytest.raises(PlantError, match="not finite"):
        p.step(float("nan"))
    with pytest.raises(PlantError, match="before reset"):
        JSBSimPlant().step(0.0)


def test_cosine_gust_changes_airspeed_and_height():
    calm, head, up = (plant(f"wind.gusts={g}") for g in (
        "[]", "[{t_s: 0.5, magnitude_mps: 5, direction: head}]",
        "[{t_s: 0.5, magnitude_mps: 3, direction: up}]"))
    for _ in range(60):
        sc, sh, su = calm.step(0.0), head.step(0.0), up.step(0.0)
    # a 5 m/s headwind gust adds about 5 m/s of airspeed once it is steady
    assert sh.airspeed_mps - sc.airspeed_mps == pytest.approx(5.0, abs=0.5)
    assert su.pz_m > sc.pz_m + 0.1  # an updraft lifts the aircraft


def test_bad_gust_direction_is_named():
    from harness.errors import ScenarioError

    with pytest.raises(ScenarioError, match=r"wind.gusts\[0\].direction: expected"):
        load_scenario(HEADWIND5, ["wind.gusts=[{t_s: 1, magnitude_mps: 2, direction: sideways}]"])


@pytest.mark.parametrize("ground_effect", [True, False])
def test_ground_effect_setting(ground_effect):
    """plant.ground_effect: false flies the c172p with kCLge = kCDge = 1 (3.3 m up, h/b = 0.36,
    where the stock tables give 1.052 and 0.856); the stock airframe stays the default."""
    p = JSBSimPlant(ground_effect=ground_effect)
    p.reset(context_for(load_scenario(HEADWIND5, ["start.distance_m=30"])))
    p.step(0.0)
    assert p.property("aero/h_b-mac-ft") == pytest.approx(0.363, abs=0.01)
    kcl, kcd = p.property("aero/function/kCLge"), p.property("aero/function/kCDge")
    if ground_effect:
        assert kcl == pytest.approx(1.052, abs=0.002) and kcd == pytest.approx(0.856, abs=0.005)
    else:
        assert kcl == 1.0 and kcd == 1.0


def test_shipped_no_ground_effect_variant_is_the_stock_file_with_tables_of_one():
    from research.no_ground_effect import variant_path, variant_text

    assert variant_path("c172p").read_text() == variant_text("c172p"), "run scripts/make_no_ground_effect.py"


def test_without_ground_effect_changes_only_the_two_tables():
    from harness.plants.jsbsim import stock_model_xml, without_ground_effect

    stock = stock_model_xml("c172p").read_text()
    new = without_ground_effect(stock)
    changed = [(a, b) for a, b in zip(stock.splitlines(), new.splitlines()) if a != b]
    assert len(stock.splitlines()) == len(new.splitlines()) and len(changed) == 21  # 9 + 12 rows below 1.0
    assert all(b.split()[0] == a.split()[0] and b.split()[1] == "1.0000" for a, b in changed)
    with pytest.raises(PlantError, match="kCLge"):
        without_ground_effect("<fdm_config/>")


def test_seeds_0_and_1_fly_the_same_turbulence_and_2_does_not():
    """JSBSim's generator takes seeds 0 and 1 to one state (the scenario reference says so):
    two scenarios that differ only there fly the same gusts; seed 2 flies others."""
    from harness.control.lateral import reference_command
    from harness.interfaces import Command

    ends = {}
    for seed in (0, 1, 2):
        s = load_scenario("headwind5", [f"seed={seed}", "wind.turbulence.enabled=true",
                                        "wind.turbulence.severity=3", "wind.turbulence.wind_at_20ft_mps=7.7"])
        p = make_component(s.plant)
        st = p.reset(context_for(s))
        hold = reference_command(s.lateral)
        for _ in range(100):
            st = p.step(Command(0.0, hold))
        ends[seed] = (st.px_m, st.pz_m, st.roll_rad)
    assert ends[0] == ends[1] and ends[1] != ends[2]
