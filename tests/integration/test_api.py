"""The Python API, plug-ins by "module:Class", the key reference and the defaults."""

from __future__ import annotations

import math
import json
import re
import sys

import numpy as np
import pytest

import harness
from harness.cli import main
from harness.config import AircraftConfig
from harness.flight import metrics
from harness.scenario.loader import keys_markdown, load_scenario, load_yaml_mapping
from harness.runfolder.storage import read_csv
from harness.scenario.sections import Scenario

from testpaths import ROOT
README = (ROOT / "README.md").read_text()
#: the scenario reference page, whose key table is generated from the declarations
SCENARIO_DOCS = (ROOT / "docs" / "scenarios.md").read_text()
PLUGIN_DOCS = (ROOT / "docs" / "plugins.md").read_text()
SHORT = {"stop.max_time_s": 4.5}        # through the MPC's engagement at 3 s, a few seconds of run


def _readme_blocks(lang: str) -> list[str]:
    start = README.index("## Python API and plug-ins")
    section = README[start:README.index("\n## ", start + 1)]
    return re.findall(rf"```{lang}\n(.*?)```", section, flags=re.S)


def test_the_plug_in_guide_shows_the_readme_s_controller():
    """The README's controller and scenario are the plug-in guide's (one example, tested here)."""
    assert _readme_blocks("python")[1] in PLUGIN_DOCS and _readme_blocks("yaml")[0] in PLUGIN_DOCS


@pytest.fixture(scope="module")
def plugin_dir(tmp_path_factory):
    """The README's controller and scenario, written as a user would."""
    d = tmp_path_factory.mktemp("plugin")
    (d / "my_controllers.py").write_text(_readme_blocks("python")[1])
    (d / "pitch-hold.yaml").write_text(_readme_blocks("yaml")[0])
    yield d
    sys.modules.pop("my_controllers", None)


def test_readme_controller_flies_through_the_cli(plugin_dir, capsys):
    out = plugin_dir / "cli-run"
    assert main(["run", str(plugin_dir / "pitch-hold.yaml"), "--out", str(out), "--quiet", "--no-figures",
                 "--set", "stop.max_time_s=4.5"]) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["controller"] == "my_controllers:PitchHold"
    assert summary["engage_t_s"] == pytest.approx(3.0)
    resolved = load_yaml_mapping(out / "scenario.yaml")
    assert resolved["controller"] == {"kind": "my_controllers:PitchHold", "engage_s": 3.0,
                                      "elevator_limit_deg": 12.0, "target_deg": -2.0, "gain": 2.0}


def test_readme_controller_flies_through_the_api(plugin_dir):
    s = harness.load_scenario(plugin_dir / "pitch-hold.yaml", overrides=SHORT)
    run = harness.run(s)
    ts = run.timeseries
    mpc = ts[(ts["phase"] == "mpc") & (ts["detected"] == 1)]
    assert len(mpc) > 50
    # the plug-in's law, read back from the log: gain * (pitch interval centre - target), clipped
    law = 2.0 * np.degrees(0.5 * (mpc["theta_lo"] + mpc["theta_hi"]) - math.radians(-2.0))
    np.testing.assert_allclose(mpc["elevator_deg"], np.clip(law, -12.0, 12.0), rtol=0, atol=1e-9)
    assert "mpc_ok" not in ts.columns  # the MPC's own columns belong to the MPC


def test_readme_api_snippet_runs():
    code = _readme_blocks("python")[0]
    short = 'overrides={"wind.headwind_mps": 3, "stop.max_time_s": 1.0}'
    assert 'overrides={"wind.headwind_mps": 3}' in code
    code = code.replace('overrides={"wind.headwind_mps": 3}', short)
    namespace: dict = {}
    exec(compile(code, "README", "exec"), namespace)
    assert namespace["run"].summary["frames"] == len(namespace["run"].timeseries)
    flight = namespace["flight"]
    assert flight.done and flight.result().timeseries.equals(namespace["run"].timeseries)   # one loop, stepped


def test_unknown_plugin_key_and_module_exit_2(plugin_dir, capsys):
    scen = str(plugin_dir / "pitch-hold.yaml")
    assert main(["validate", scen, "--set", "controller.gainn=3"]) == 2
    assert capsys.readouterr().err.strip() == (
        "error: controller.gainn: unknown key (known keys here: gain, kind, target_deg)")
    assert main(["validate", scen, "--set", "controller.kind=nowhere:Nothing"]) == 2
    assert "cannot import module 'nowhere'" in capsys.readouterr().err


def test_changing_kind_drops_the_old_kinds_settings():
    """smoke sets controller.horizon (an MPC key); another kind starts from the loop's keys only."""
    s = load_scenario(ROOT / "scenarios" / "smoke-paper-mpc.yaml", ["controller.kind=paper_mpc"])
    assert s.controller.settings.horizon == 100
    with pytest.raises(harness.errors.ScenarioError, match="controller.kind"):
        load_scenario(ROOT / "scenarios" / "smoke-paper-mpc.yaml", ["controller.kind=nowhere:Nothing"])


def test_open_run_reads_back_what_run_wrote(tmp_path):
    s = harness.load_scenario("linear-headwind5", overrides=SHORT)
    written = harness.run(s, out=tmp_path / "run", figures=False)
    back = harness.open_run(tmp_path / "run")
    assert back.scenario == s and back.summary == json.loads((tmp_path / "run" / "summary.json").read_text())
    assert list(back.timeseries.columns) == list(written.timeseries.columns)
    assert back.timeseries["detected"].dtype.kind == "i" and back.timeseries["k"].dtype.kind == "i"
    assert (back.timeseries["t"] == written.timeseries["t"]).all()


def test_metrics_recompute_from_the_run_folder(tmp_path):
    s = harness.load_scenario("smoke-paper-mpc")
    harness.run(s, out=tmp_path / "run", figures=False)
    back = harness.open_run(tmp_path / "run")
    columns = {c: back.timeseries[c].tolist() for c in back.timeseries.columns}
    again = metrics.run_metrics(columns, back.summary["events"], engage_s=s.controller.engage_s,
                                gamma_r_rad=s.glide_slope.gamma_r_rad)
    for key, value in again.items():
        if isinstance(value, float):
            assert back.summary[key] == pytest.approx(value, rel=1e-12), key
        elif isinstance(value, dict):
            assert set(back.summary[key]) == set(value), key
            for k, v in value.items():
                assert back.summary[key][k] == (pytest.approx(v, rel=1e-12) if v is not None else None), (key, k)
        else:
            assert back.summary[key] == value, key
    timing = read_csv(tmp_path / "run" / "timing.csv")
    ratio = metrics.frame_cost_ratio_p99(timing, columns["phase"])
    assert ratio > 1 and back.summary["frame_cost_ratio_p99"] == pytest.approx(ratio, rel=1e-12)


def test_the_scenario_reference_s_key_table_is_the_declarations():
    a, b = SCENARIO_DOCS.index("<!-- keys:start -->\n"), SCENARIO_DOCS.index("<!-- keys:end -->")
    assert SCENARIO_DOCS[a + len("<!-- keys:start -->\n"):b] == keys_markdown(), "run: harness keys --markdown"


def test_python_defaults_are_the_shipped_files():
    """One set of defaults: a Scenario built in Python flies what base.yaml and c172p.yaml say."""
    assert load_scenario(ROOT / "scenarios" / "base.yaml") == Scenario()
    assert load_scenario(ROOT / "scenarios" / "base.yaml").aircraft == AircraftConfig()


def test_scenario_built_in_python_checks_its_bounds():
    with pytest.raises(harness.errors.SettingsError, match="weight_lb"):
        Scenario(weight_lb=5000.0)


def test_provenance_names_the_code_and_stays_equal_across_reruns():
    a = harness.run(harness.load_scenario("smoke-paper-mpc", overrides={"stop.max_time_s": 0.2})).summary
    b = harness.run(harness.load_scenario("smoke-paper-mpc", overrides={"stop.max_time_s": 0.2})).summary
    assert a["provenance"] == b["provenance"]
    p = a["provenance"]
    assert p["harness"] == harness.__version__ and p["libraries"]["jsbsim"] and p["python"]
    assert p["git_commit"] is None or re.fullmatch(r"[0-9a-f]{40}", p["git_commit"])


