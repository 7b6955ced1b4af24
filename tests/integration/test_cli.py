"""CLI contract: exit codes and one line per problem, never a traceback for bad input."""

import subprocess
import sys

import pytest

from harness.cli import main

from testpaths import ROOT
HEADWIND5 = str(ROOT / "scenarios" / "headwind5.yaml")


def test_validate_ok(capsys):
    assert main(["validate", HEADWIND5]) == 0
    assert "ok" in capsys.readouterr().out


def test_validate_bad_type_exits_2_with_message(capsys):
    assert main(["validate", HEADWIND5, "--set", "wind.headwind_mps=five"]) == 2
    err = capsys.readouterr().err
    assert err.strip() == "error: wind.headwind_mps: expected a number, got 'five'"


BAD_FILES = {
    "unknown_key": "extends: {hw}\nwindd: {{headwind_mps: 1}}\n",
    "wrong_type": "extends: {hw}\nwind: {{headwind_mps: five}}\n",
    "out_of_range": "extends: {hw}\ncamera: {{hfov_deg: 200}}\n",
    "empty": "",
    "syntax": "extends: {hw}\nwind: {{headwind_mps: 1\n",
    "not_mapping": "- a\n- b\n",
    "duplicate": "extends: {hw}\nseed: 1\nseed: 2\n",
    "missing_extends": "extends: nope.yaml\n",
    "self_extends": "extends: self.yaml\n",
    "resolution_zero": "extends: {hw}\ncamera: {{width_px: 0}}\n",
    "fps_not_divisible": "extends: {hw}\ncamera: {{fps: 30}}\n",
    "start_inside_runway": "extends: {hw}\nstart: {{distance_m: -5}}\n",
    "weight_too_high": "extends: {hw}\nweight_lb: 4000\n",
    "nan": "extends: {hw}\nwind: {{headwind_mps: .nan}}\n",
    "fov_negative": "extends: {hw}\ncamera: {{vfov_deg: -3}}\n",
    "bad_kind": "extends: {hw}\nestimator: {{kind: kalman}}\n",
    "section_not_mapping": "extends: {hw}\ncamera: 640\n",
    "bad_aircraft": "extends: {hw}\naircraft: b747\n",
    "list_value": "extends: {hw}\nseed: [1, 2]\n",
    "tailwind_too_strong": "extends: {hw}\nwind: {{headwind_mps: 31}}\n",
    "bool_for_number": "extends: {hw}\nweight_lb: yes\n",
}


@pytest.mark.parametrize("name", sorted(BAD_FILES))
def test_bad_scenarios_exit_2_in_a_few_lines(tmp_path, name):
    path = tmp_path / ("self.yaml" if name == "self_extends" else f"{name}.yaml")
    path.write_text(BAD_FILES[name].format(hw=HEADWIND5))
    proc = subprocess.run([sys.executable, "-m", "harness.cli", "validate", str(path)],
                          capture_output=True, text=True, timeout=60)
    assert proc.returncode == 2, proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert 1 <= len(lines) <= 3, proc.stderr
    assert "Traceback" not in proc.stderr
    assert all(line.startswith("error: ") for line in lines)


def test_run_refuses_to_overwrite(tmp_path, capsys):
    out = tmp_path / "run"
    out.mkdir()
    (out / "summary.json").write_text("{}")
    assert main(["run", HEADWIND5, "--out", str(out), "--quiet"]) == 2
    assert "not overwriting" in capsys.readouterr().err
    assert (out / "summary.json").read_text() == "{}"


def test_closed_stdout_pipe_is_not_an_internal_error(tmp_path):
    """`harness run ... | head -1` with head gone: the run folder is complete, the
    exit is 141 (128 + SIGPIPE) and there is no traceback."""
    import os

    out = tmp_path / "run"
    r, w = os.pipe()
    os.close(r)                                       # nobody will ever read
    try:
        proc = subprocess.run(
            [sys.executable, "-m", "harness.cli", "run", str(ROOT / "scenarios" / "smoke-paper-mpc.yaml"),
             "--out", str(out), "--no-figures", "--set", "stop.max_time_s=1.0"],
            stdout=w, stderr=subprocess.PIPE, text=True, cwd=ROOT)
    finally:
        os.close(w)
    assert "Traceback" not in proc.stderr and "internal error" not in proc.stderr, proc.stderr
    assert proc.returncode == 141
    assert (out / "summary.json").exists()
