"""Plug-ins: checked against their role before they are built, their settings type-checked
from the constructor, their errors reported as theirs, and refused on request."""

from __future__ import annotations

import json
import textwrap
import uuid

import pytest

import harness
from harness import registry
from harness.cli import main
from harness.errors import PluginError
from harness.interfaces import REQUIRED_METHODS, check_component

PLUGIN_SOURCE = '''
CONSTRUCTED = []


class Boom:
    """A controller whose step raises."""

    def __init__(self, gain: float = 1.0):
        CONSTRUCTED.append(self)
        self.gain = gain

    def step(self, obs):
        return self.gain / 0.0


class Holds:
    """A controller without annotations: its settings are checked against its defaults."""

    def __init__(self, kp=2.0, label="x", anything=None):
        self.kp = kp

    def step(self, obs):
        return None


class NoStep:
    def __init__(self):
        CONSTRUCTED.append(self)


class StepIsData:
    step = 3
'''


@pytest.fixture
def plugin(tmp_path):
    """A plug-in module (named per test, so no test sees another's) and a scenario factory."""
    name = f"plug_{uuid.uuid4().hex[:12]}"
    (tmp_path / f"{name}.py").write_text(PLUGIN_SOURCE)

    def scenario(cls: str, **settings) -> str:
        extra = "".join(f"  {k}: {v}\n" for k, v in settings.items())
        path = tmp_path / f"{cls.lower()}.yaml"
        path.write_text(f"extends: smoke\nname: {cls.lower()}\ncontroller:\n  kind: {name}:{cls}\n{extra}")
        return str(path)

    return name, scenario


def _last_line(text: str) -> str:
    return text.strip().splitlines()[-1]


def test_every_built_in_fills_its_role():
    for role in REQUIRED_METHODS:
        for kind in registry.builtin_kinds(role):
            check_component(role, registry.resolve(role, kind))


@pytest.mark.parametrize("cls", ["NoStep", "StepIsData"])
def test_a_class_without_its_roles_method_is_refused_at_validate(plugin, cls, capsys):
    name, scenario = plugin
    assert main(["validate", scenario(cls)]) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1
    assert f"{name}:{cls} is no controller: it has no method step" in err


def test_a_scenario_naming_popen_runs_nothing(tmp_path, capsys):
    marker = tmp_path / "created"
    path = tmp_path / "popen.yaml"
    path.write_text(textwrap.dedent(f"""\
        extends: smoke
        name: popen
        controller:
          kind: "subprocess:Popen"
          args: ["touch", "{marker}"]
        """))
    for argv in (["validate", str(path)], ["run", str(path), "--out", str(tmp_path / "out"), "--quiet"]):
        assert main(argv) == 2
        err = capsys.readouterr().err
        assert len(err.strip().splitlines()) == 1 and "subprocess:Popen is no controller" in err
    assert not marker.exists() and not (tmp_path / "out").exists()


def test_the_role_check_comes_before_construction(plugin, tmp_path):
    name, _ = plugin
    with pytest.raises(PluginError, match="no method step"):
        registry.resolve("controller", f"{name}:NoStep", [tmp_path])
    import sys

    assert sys.modules[name].CONSTRUCTED == []


@pytest.mark.parametrize("cls, key, value, message", [
    ("Boom", "gain", "abc", "controller.gain: expected a number, got 'abc'"),
    ("Holds", "kp", "abc", "controller.kp: expected a number, got 'abc'"),
    ("Holds", "label", "3", "controller.label: expected a string, got 3"),
])
def test_a_mistyped_plug_in_setting_fails_validation(plugin, cls, key, value, message, capsys):
    _, scenario = plugin
    assert main(["validate", scenario(cls), "--set", f"controller.{key}={value}"]) == 2
    assert _last_line(capsys.readouterr().err) == f"error: {message}"


def test_well_typed_plug_in_settings_pass_and_are_listed(plugin, capsys):
    name, scenario = plugin
    assert main(["validate", scenario("Holds"), "--set", "controller.kp=3", "--set", "controller.anything=[1]"]) == 0
    out = capsys.readouterr().out
    assert f"plug-ins (their code runs on `harness run`): controller {name}:Holds" in out


def test_an_error_inside_a_plug_in_names_the_plug_in(plugin, tmp_path, capsys):
    name, scenario = plugin
    out = tmp_path / "run"
    assert main(["run", scenario("Boom"), "--out", str(out), "--quiet", "--no-figures"]) == 1
    err = capsys.readouterr().err
    assert _last_line(err).startswith(f"error: plug-in '{name}:Boom' raised ZeroDivisionError in step: "
                                      "float division by zero")
    assert "bug in the harness" not in err
    assert f"{name}.py" in err and "harness/flight" not in err   # the plug-in's own traceback


def test_a_failed_run_marks_its_folder_and_a_rerun_replaces_it(plugin, tmp_path, capsys):
    name, scenario = plugin
    out = tmp_path / "run"
    assert main(["run", scenario("Boom"), "--out", str(out), "--quiet", "--no-figures"]) == 1
    assert _last_line(capsys.readouterr().err).endswith("(run folder marked failed; a rerun into it replaces it)")
    assert (out / ".failed").is_file() and not (out / "summary.json").exists()
    assert main(["run", scenario("Holds"), "--out", str(out), "--quiet", "--no-figures",
                 "--set", "stop.max_time_s=0.5"]) == 0
    assert (out / "summary.json").is_file() and not (out / ".failed").exists()
    # a finished run's folder is still never overwritten
    assert main(["run", scenario("Holds"), "--out", str(out), "--quiet", "--no-figures"]) == 2


def test_no_plugins_refuses_every_plug_in_and_no_built_in(plugin, capsys):
    _, scenario = plugin
    assert main(["validate", scenario("Holds"), "--no-plugins"]) == 2
    assert "plug-ins are refused here (--no-plugins)" in capsys.readouterr().err
    assert main(["validate", "smoke", "--no-plugins"]) == 0
    with pytest.raises(harness.errors.ScenarioError, match="plug-ins are refused"):
        harness.load_scenario(scenario("Holds"), plugins=False)
    harness.load_scenario(scenario("Holds"))   # allowed again outside the refusal


def test_a_plug_in_s_run_folder_reads_back_in_a_fresh_shell(plugin, tmp_path):
    """The run folder records the plug-in's folder (scenario.yaml's plugin_dirs): compare,
    open_run and a re-run work from another folder without PYTHONPATH."""
    import os
    import subprocess
    import sys

    name, scenario = plugin
    out = tmp_path / "run"
    assert main(["run", scenario("Holds"), "--out", str(out), "--quiet", "--no-figures",
                 "--set", "stop.max_time_s=0.3"]) == 0
    assert str(tmp_path) in harness.load_scenario(out / "scenario.yaml").plugin_dirs
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    code = ("import harness, sys; r = harness.open_run(sys.argv[1]); print(r.scenario.controller.kind)")
    done = subprocess.run([sys.executable, "-c", code, str(out)], cwd=elsewhere, env=env,
                          capture_output=True, text=True, timeout=120)
    assert done.returncode == 0 and done.stdout.strip() == f"{name}:Holds", done.stderr
    done = subprocess.run([sys.executable, "-m", "harness.cli", "compare", str(out), str(out),
                           "--label", "first", "--label", "second", "--out", str(tmp_path / "cmp")],
                          cwd=elsewhere, env=env, capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    compared = json.loads((tmp_path / "cmp" / "compare.json").read_text())
    assert [r["label"] for r in compared["runs"]] == ["first", "second"]


def test_compare_wants_one_label_per_run(plugin, tmp_path, capsys):
    _, scenario = plugin
    out = tmp_path / "run"
    assert main(["run", scenario("Holds"), "--out", str(out), "--quiet", "--no-figures",
                 "--set", "stop.max_time_s=0.3"]) == 0
    assert main(["compare", str(out), str(out), "--label", "only one"]) == 2
    assert "--label: 1 labels for 2 runs" in capsys.readouterr().err
