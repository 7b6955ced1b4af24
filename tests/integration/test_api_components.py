"""The Python API takes a scenario as a mapping, and a component as a class or an instance
as well as a ``"module:Class"`` string."""

from __future__ import annotations

import pytest

import harness
from harness.errors import ScenarioError
from harness.scenario.loader import scenario_to_yaml, with_overrides
from harness.scenario.sections import GivenInstance, PluginOptions

#: a short flight: the controller engages at 0.5 s and the run stops at 1 s
SHORT = {"controller.engage_s": 0.5, "estimator.start_s": 0.2, "stop.max_time_s": 1.0}


class Pitch:
    """A controller that holds a fixed elevator, counting its calls."""

    made = []

    def __init__(self, elevator_deg: float = 0.0):
        self.elevator_deg = elevator_deg
        self.resets = self.steps = 0
        Pitch.made.append(self)

    def reset(self, context):
        self.resets += 1

    def step(self, obs):
        self.steps += 1
        return self.elevator_deg


class NoStep:
    made = []

    def __init__(self):
        NoStep.made.append(self)


def test_a_mapping_with_extends_is_the_file_with_overrides():
    assert harness.load_scenario({"extends": "smoke", "seed": 4}) == harness.load_scenario("smoke", {"seed": 4})


def test_a_mapping_without_extends_starts_from_the_declared_defaults():
    assert harness.load_scenario({"name": "base"}) == harness.load_scenario("base")


@pytest.mark.parametrize("mapping, message", [
    ({"extends": "no-such-scenario"}, "extends: file not found: 'no-such-scenario'"),
    ({"extends": 3}, "extends: expected a shipped scenario's name or a file path, got 3"),
    ({"extends": "smoke", "seed": "x"}, "seed:"),
])
def test_a_bad_mapping_is_refused_naming_the_key(mapping, message):
    with pytest.raises(ScenarioError, match=message.replace("(", r"\(")):
        harness.load_scenario(mapping)


def test_a_class_is_constructed_from_its_settings_and_flown():
    Pitch.made.clear()
    s = harness.load_scenario({"extends": "smoke", "controller": {"kind": Pitch, "elevator_deg": 1.5}}, SHORT)
    assert s.controller.kind == f"{__name__}:Pitch"
    assert s.controller.settings == PluginOptions({"elevator_deg": 1.5})
    result = harness.run(s)
    flown = Pitch.made[-1]
    assert flown.elevator_deg == 1.5 and flown.resets == 1 and flown.steps > 0
    assert (result.timeseries["phase"] == "mpc").sum() == flown.steps


def test_a_class_s_settings_are_type_checked_from_its_constructor():
    with pytest.raises(ScenarioError, match="controller.elevator_deg"):
        harness.load_scenario("smoke", {"controller.kind": Pitch, "controller.elevator_deg": "steep"})


def test_an_instance_is_flown_as_it_is_and_its_class_recorded():
    pilot = Pitch(elevator_deg=-0.5)
    s = harness.load_scenario("smoke", {"controller.kind": pilot, **SHORT})
    assert s.controller.settings == GivenInstance(pilot)
    harness.run(s)
    assert pilot.resets == 1 and pilot.steps > 0
    harness.run(s)
    assert pilot.resets == 2                      # the same object, reset at each run's start
    assert f"kind: {__name__}:Pitch" in scenario_to_yaml(s)


def test_an_instance_keeps_itself_through_further_overrides():
    pilot = Pitch()
    s = with_overrides(harness.load_scenario("smoke", {"controller.kind": pilot}), [(["seed"], 9)])
    assert s.seed == 9 and s.controller.settings.instance is pilot


def test_an_instance_takes_no_settings():
    with pytest.raises(ScenarioError, match="controller: elevator_deg: settings given with an instance"):
        harness.load_scenario({"extends": "smoke", "controller": {"kind": Pitch(), "elevator_deg": 1.0}})


@pytest.mark.parametrize("given", [NoStep, "instance"])
def test_a_class_that_does_not_fill_the_role_is_refused_before_construction(given):
    if given == "instance":
        given = object()
    NoStep.made.clear()
    with pytest.raises(ScenarioError, match=r"controller\.kind: .*step"):
        harness.load_scenario("smoke", {"controller.kind": given})
    assert NoStep.made == []


def test_a_class_given_in_python_is_no_file_s_plug_in():
    """--no-plugins guards against files one did not write; a class in one's own code runs."""
    s = harness.load_scenario("smoke", {"controller.kind": Pitch}, plugins=False)
    assert s.controller.kind == f"{__name__}:Pitch"
