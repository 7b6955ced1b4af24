"""The package installs: a wheel built from the checkout carries the shipped
scenarios and aircraft, and works from any folder (not only the checkout)."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from testpaths import ROOT
SCENARIOS = sorted(p.stem for p in (ROOT / "scenarios").glob("*.yaml"))


@pytest.fixture(scope="module")
def installed(tmp_path_factory):
    """The wheel installed into a folder of its own; the checkout is not on the path."""
    tmp = tmp_path_factory.mktemp("wheel")
    # built from a copy: pip builds in the source tree (build/, *.egg-info), and two test
    # workers building the checkout at once would share those folders
    source = tmp / "source"
    shutil.copytree(ROOT, source, ignore=shutil.ignore_patterns(
        ".git", ".venv", "build", "*.egg-info", "results", "mutants", "tests", "__pycache__", ".pytest_cache"))
    subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-deps", "-q",
                    "-w", str(tmp / "dist"), str(source)], check=True, capture_output=True, timeout=300)
    (wheel,) = (tmp / "dist").glob("harness-*.whl")
    site = tmp / "site"
    subprocess.run([sys.executable, "-m", "pip", "install", "--no-deps", "-q", "--target", str(site),
                    str(wheel)], check=True, capture_output=True, timeout=300)
    elsewhere = tmp / "elsewhere"
    elsewhere.mkdir()
    env = dict(os.environ, PYTHONPATH=str(site))
    return site, elsewhere, env


def harness_cli(installed, *args):
    site, cwd, env = installed
    return subprocess.run([sys.executable, "-m", "harness.cli", *args], cwd=cwd, env=env,
                          capture_output=True, text=True, timeout=300)


def test_the_installed_package_is_the_wheels(installed):
    site, cwd, env = installed
    out = subprocess.run([sys.executable, "-c", "import harness, harness.resources as r; "
                          "print(harness.__file__); print(r.data_dir('scenarios'))"],
                         cwd=cwd, env=env, capture_output=True, text=True, check=True)
    module, data = out.stdout.split()
    assert Path(module).is_relative_to(site) and Path(data).is_relative_to(site)
    assert not (site / "research").exists()     # the research code is not the product
    assert (site / "harness" / "py.typed").is_file()


def test_list_and_validate_every_shipped_scenario_from_another_folder(installed):
    listed = harness_cli(installed, "list")
    assert listed.returncode == 0, listed.stderr
    for name in SCENARIOS:
        assert f"  {name}\n" in listed.stdout
        proc = harness_cli(installed, "validate", name)
        assert proc.returncode == 0, (name, proc.stderr)


def test_a_short_run_from_another_folder(installed):
    site, cwd, env = installed
    proc = harness_cli(installed, "run", "smoke-paper-mpc", "--out", "run", "--quiet", "--no-figures",
                       "--set", "stop.max_time_s=0.5")
    assert proc.returncode == 0, proc.stderr
    assert (cwd / "run" / "timeseries.csv").is_file() and (cwd / "run" / "summary.json").is_file()
