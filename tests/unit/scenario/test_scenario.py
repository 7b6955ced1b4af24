"""Scenario loading and validation: each class of bad input, exact messages."""

import dataclasses
import textwrap

import pytest

from harness.errors import ScenarioError
from harness.scenario.loader import load_scenario, scenario_to_yaml
from harness.scenario.sections import Scenario

from testpaths import ROOT
HEADWIND5 = ROOT / "scenarios" / "headwind5.yaml"
PAPER_MPC = ROOT / "scenarios" / "headwind5-paper-mpc.yaml"


def write(tmp_path, name, text):
    p = tmp_path / name
    p.write_text(textwrap.dedent(text))
    return p


def problems_of(path, overrides=()):
    with pytest.raises(ScenarioError) as exc:
        load_scenario(path, overrides)
    return exc.value.problems


@pytest.mark.parametrize("path", [HEADWIND5, PAPER_MPC])
def test_headwind5_is_the_papers_point(path):
    s = load_scenario(path)
    assert s.name == path.stem
    assert s.plant.kind == "jsbsim"
    assert s.wind.headwind_mps == 5.0
    assert s.start.distance_m == 250.0 and s.start.airspeed_mps == 36.0
    assert s.glide_slope.ratio == 9.0 and s.weight_lb == 2405.0
    assert (s.camera.width_px, s.camera.height_px, s.camera.hfov_deg, s.camera.vfov_deg, s.camera.fps) == (
        640, 480, 32.0, 24.0, 50.0)
    assert s.runway.width_m == 20.0 and s.runway.marker_distance_m == 200.0
    assert s.sim.dt_s == 0.01 and s.steps_per_frame == 2
    assert s.controller.elevator_limit_deg == 12.0


def test_headwind5_flies_the_default_landing_controller_and_paper_mpc_the_papers():
    """headwind5 takes every default (the landing MPC, the exp_sink flare, trim until the
    runway is measured) but its headwind and the camera's horizon; headwind5-paper-mpc is the
    same point under the paper's MPC and held elevator, as headwind5 was before the landing
    controller became the default, and without the horizon."""
    s = load_scenario(HEADWIND5)
    assert (s.controller.kind, s.flare.kind, s.start.wait_for_runway) == ("landing_mpc", "exp_sink", True)
    assert s.controller.settings.horizon == 100
    assert s == Scenario(name="headwind5", wind=dataclasses.replace(Scenario().wind, headwind_mps=5.0),
                         camera=dataclasses.replace(Scenario().camera, horizon=True))
    p = load_scenario(PAPER_MPC)
    assert (p.controller.kind, p.flare.kind, p.start.wait_for_runway) == ("paper_mpc", "none", False)
    assert p.controller.settings.horizon == 150 and p.controller.settings.horizon_shrink
    assert not p.camera.horizon


@pytest.mark.parametrize("name", ["base", "headwind5", "headwind5-paper-mpc", "calm", "smoke", "smoke-paper-mpc",
                                  "smoke-basic", "linear-headwind5"])
def test_shipped_scenarios_validate(name):
    load_scenario(ROOT / "scenarios" / f"{name}.yaml")


def test_wrong_type_message_names_key_and_value():
    assert problems_of(HEADWIND5, ["wind.headwind_mps=five"]) == [
        "wind.headwind_mps: expected a number, got 'five'"]


@pytest.mark.parametrize(
    "override, expected",
    [
        ("camera.width_px=0", "camera.width_px: 0 is outside [2, 10000]"),
        ("camera.hfov_deg=180", "camera.hfov_deg: 180.0 is outside (0, 180)"),
        ("camera.vfov_deg=-1", "camera.vfov_deg: -1.0 is outside (0, 180)"),
        ("camera.width_px=64.5", "camera.width_px: expected an integer, got 64.5"),
        ("camera.fps=33", "camera.fps: 33.0 gives a frame period of 0.030303 s, not a whole number of "
                          "physics steps of sim.dt_s = 0.01 s"),
        ("start.distance_m=-10", "start.distance_m: -10.0 puts the aircraft at or past the runway "
                                 "beginning (must be > 0)"),
        ("weight_lb=3000", "weight_lb: 3000.0 is outside the c172p limits [1880, 2600] lb"),
        ("wind.headwind_mps=.nan", "wind.headwind_mps: expected a finite number, got nan"),
        ("wind.headwind_mps=.inf", "wind.headwind_mps: expected a finite number, got inf"),
        ("estimator.kind=magic", "estimator.kind: expected one of 'quantized', 'basic', 'oracle', 'prior' or "
                                 "'package.module:ClassName', got 'magic'"),
        ("plant.kind=xplane", "plant.kind: expected one of 'jsbsim', 'linear' or 'package.module:ClassName', "
                              "got 'xplane'"),
        ("estimator.window=3", "estimator.window: expected 'all' or an integer >= 12 frames, got 3"),
        ("estimator.window=11", "estimator.window: expected 'all' or an integer >= 12 frames, got 11"),
        ("controller.engage_s=1", "controller.engage_s: 1.0 is before estimator.start_s = 2.0 "
                                  "(the MPC needs an estimate)"),
        ("camera.width_px=true", "camera.width_px: expected an integer, got True"),
    ],
)
def test_impossible_values_are_named(override, expected):
    assert problems_of(HEADWIND5, [override]) == [expected]


def test_unknown_key_is_rejected_by_path(tmp_path):
    p = write(tmp_path, "s.yaml", """
        extends: %s
        wind:
          headwnd_mps: 3
        """ % HEADWIND5)
    (problem,) = problems_of(p)
    assert problem.startswith("wind.headwnd_mps: unknown key (known keys here: crosswind_mps, gusts, headwind_mps, turbulence)")


def test_several_problems_reported_together():
    probs = problems_of(HEADWIND5, ["camera.width_px=x", "wind.headwind_mps=y"])
    assert len(probs) == 2


def test_duplicate_key(tmp_path):
    p = write(tmp_path, "d.yaml", """
        name: a
        seed: 1
        seed: 2
        """)
    (problem,) = problems_of(p)
    assert "seed: duplicate key (line 3 and line 4)" in problem


def test_yaml_syntax_error(tmp_path):
    p = write(tmp_path, "bad.yaml", "name: [unclosed\n")
    (problem,) = problems_of(p)
    assert "YAML syntax error" in problem and "bad.yaml" in problem


def test_empty_file_and_non_mapping(tmp_path):
    assert "file is empty" in problems_of(write(tmp_path, "e.yaml", ""))[0]
    assert "top level must be a mapping" in problems_of(write(tmp_path, "l.yaml", "- 1\n- 2\n"))[0]


def test_extends_chain_and_override_order(tmp_path):
    write(tmp_path, "a.yaml", f"extends: {HEADWIND5}\nname: a\nwind: {{headwind_mps: 1.0}}\n")
    b = write(tmp_path, "b.yaml", "extends: a.yaml\nname: b\ncamera: {width_px: 800}\n")
    s = load_scenario(b)
    assert s.name == "b" and s.wind.headwind_mps == 1.0 and s.camera.width_px == 800
    assert s.camera.height_px == 480  # merged, not replaced
    s2 = load_scenario(b, ["camera.width_px=320", "wind.headwind_mps=-2.5"])
    assert s2.camera.width_px == 320 and s2.wind.headwind_mps == -2.5


def test_a_kind_override_applies_first_so_no_setting_is_lost():
    """A kind override rebuilds its section, so settings given before it on the command line
    used to vanish without a word (``--set flare.tau_s=4 --set flare.kind=exp_sink``)."""
    for order in (["flare.tau_s=4", "flare.kind=exp_sink"], ["flare.kind=exp_sink", "flare.tau_s=4"]):
        assert load_scenario(PAPER_MPC, order).flare.settings.tau_s == 4.0
    # a setting the new kind does not have is an error in either order, never dropped
    for order in (["controller.q_p=5", "controller.kind=paper_mpc"], ["controller.kind=paper_mpc", "controller.q_p=5"]):
        assert any(p.startswith("controller.q_p: unknown key") for p in problems_of(HEADWIND5, order)), order
    # two values of one key: the last wins, kinds included
    s = load_scenario(PAPER_MPC, ["flare.kind=exp_sink", "flare.tau_s=3", "flare.tau_s=5"])
    assert s.flare.settings.tau_s == 5.0
    assert load_scenario(PAPER_MPC, ["flare.kind=exp_sink", "flare.kind=none"]).flare.kind == "none"
    # a mapping value is its leaves: its kind rebuilds the section as the dotted key does
    as_dict = load_scenario(PAPER_MPC, [(["controller"], {"kind": "landing_mpc"})])
    assert as_dict.controller == load_scenario(PAPER_MPC, ["controller.kind=landing_mpc"]).controller
    assert as_dict.controller.settings.horizon == 100              # not paper_mpc's 150 carried over
    assert load_scenario(PAPER_MPC, [(["flare"], {"tau_s": 4, "kind": "exp_sink"})]).flare.settings.tau_s == 4.0


def test_extends_cycle_and_missing(tmp_path):
    write(tmp_path, "x.yaml", "extends: y.yaml\nname: x\n")
    y = write(tmp_path, "y.yaml", "extends: x.yaml\nname: y\n")
    (problem,) = problems_of(y)
    assert problem.startswith("extends: circular chain y.yaml -> x.yaml -> y.yaml")
    m = write(tmp_path, "m.yaml", "extends: nowhere.yaml\n")
    (problem,) = problems_of(m)
    assert problem.startswith("extends: file not found: 'nowhere.yaml' (from m.yaml; shipped scenarios: ")
    assert "headwind5" in problem and "smoke" in problem


def test_a_scenario_that_is_not_found_lists_the_shipped_names():
    with pytest.raises(ScenarioError, match=r"^'headwnd5': no such file or shipped scenario \(shipped scenarios: "
                                            r"base, calm, crosswind, headwind5"):
        load_scenario("headwnd5")


def test_set_validated_like_file():
    with pytest.raises(ScenarioError):
        load_scenario(HEADWIND5, ["nosuch.key=1"])
    with pytest.raises(ScenarioError, match="expected key.path=value"):
        load_scenario(HEADWIND5, ["camera.width_px"])


def test_resolved_yaml_round_trips(tmp_path):
    s = load_scenario(HEADWIND5, ["camera.width_px=800", "seed=7"])
    p = tmp_path / "resolved.yaml"
    p.write_text(scenario_to_yaml(s))
    assert load_scenario(p) == s


@pytest.mark.parametrize("path", sorted((ROOT / "scenarios").glob("*.yaml")), ids=lambda p: p.name)
def test_every_shipped_scenario_validates(path):
    s = load_scenario(path)
    assert s.name == path.stem or path.stem == "base"
