"""The examples in examples/ run as their docstrings say (the stable-baselines3 one excepted:
it needs PyTorch, no dependency of the harness)."""

from __future__ import annotations

import subprocess
import sys

import pytest

from testpaths import ROOT

pytest.importorskip("gymnasium")

CASES = [
    (["fly_step_by_step.py"], "landed after"),
    (["random_agent.py", "--episodes", "1"], "episode 0: return"),
    (["baselines.py", "--out", "{tmp}"], "pd       return"),
    (["sweep_to_dataframe.py", "--out", "{tmp}", "--workers", "2"], "4 runs, 0 failed"),
]
#: the plug-in examples: each scenario file, the role it fills and its kind
PLUGINS = [("pitch-hold.yaml", "controller", "pitch_hold:PitchHold"),
           ("late-basic.yaml", "estimator", "centre_estimator:LateBasic")]


@pytest.mark.parametrize("args, expected", CASES, ids=[c[0][0] for c in CASES])
def test_an_example_runs(args, expected, tmp_path):
    argv = [a.replace("{tmp}", str(tmp_path / "out")) for a in args]
    done = subprocess.run([sys.executable, str(ROOT / "examples" / argv[0]), *argv[1:]], cwd=tmp_path,
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr[-2000:]
    assert expected in done.stdout


def test_the_notebook_reproduces_the_paper_s_figures(tmp_path, monkeypatch):
    monkeypatch.delenv("MPLBACKEND", raising=False)     # the kernel's inline backend keeps the figures
    nbformat = pytest.importorskip("nbformat")
    nbclient = pytest.importorskip("nbclient")
    nb = nbformat.read(ROOT / "examples" / "paper_figures.ipynb", as_version=4)
    nbclient.NotebookClient(nb, timeout=600, kernel_name="python3", resources={"metadata": {"path": str(tmp_path)}}).execute()
    results = [o["data"]["text/plain"] for c in nb.cells if c.cell_type == "code" for o in c.outputs
               if o.get("output_type") == "execute_result"]
    images = [o for c in nb.cells if c.cell_type == "code" for o in c.outputs if "image/png" in o.get("data", {})]
    assert len(images) == 2                                  # Fig. 1 and Fig. 2
    assert "quantized" in results[1] and "mean relative error" in results[1]


@pytest.mark.parametrize("scenario, role, kind", PLUGINS, ids=[p[0] for p in PLUGINS])
def test_a_plug_in_example_flies_from_its_folder(scenario, role, kind, tmp_path):
    """Run as a user would, from another folder and without PYTHONPATH: the scenario's folder
    is searched for the plug-in's module."""
    env = {k: v for k, v in __import__("os").environ.items() if k != "PYTHONPATH"}
    out = tmp_path / "run"
    done = subprocess.run([sys.executable, "-m", "harness.cli", "run", str(ROOT / "examples" / "plugins" / scenario),
                           "--out", str(out), "--no-figures", "--quiet"], cwd=tmp_path, env=env,
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr[-2000:]
    import json

    summary = json.loads((out / "summary.json").read_text())
    assert summary[role] == kind and summary["interval_violations"] == 0
    assert str(ROOT / "examples" / "plugins") in (out / "scenario.yaml").read_text()   # re-runs anywhere


def test_every_example_is_run_here_or_named_as_left_out():
    shipped = {p.name for p in (ROOT / "examples").iterdir() if p.suffix in (".py", ".ipynb")}
    assert shipped == {c[0][0] for c in CASES} | {"train_ppo.py", "paper_figures.ipynb"}
    plugins = {p.name for p in (ROOT / "examples" / "plugins").glob("*.yaml")}
    assert plugins == {p[0] for p in PLUGINS}
