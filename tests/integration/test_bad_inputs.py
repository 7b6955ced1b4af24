"""The malformed-input corpus: every file in tests/bad_inputs/ and
every line of tests/bad_inputs/set_values.txt, plus cases that cannot live in
git (FIFOs, devices, symlink loops, huge files), must exit 2 with exactly one
line on stderr, no traceback, within 2 s. Then property-based fuzzing of the
scenario and sweep loaders: never a traceback, always exit 0 or 2."""

from __future__ import annotations

import contextlib
import errno
import io
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from harness.cli import main
from harness.errors import ScenarioError
from harness.sweep import execute as sw

from testpaths import ROOT
from testpaths import TESTS

CORPUS = TESTS / "bad_inputs"
SMOKE = ROOT / "scenarios" / "smoke-paper-mpc.yaml"
NOT_SCENARIOS = {"set_values.txt", "shadow_like.txt"}
FILES = sorted(p.name for p in CORPUS.iterdir() if p.name not in NOT_SCENARIOS)
SET_VALUES = [v for v in (CORPUS / "set_values.txt").read_text().splitlines() if v]


def run_cli(argv) -> tuple[int, str, float]:
    err, out = io.StringIO(), io.StringIO()
    t0 = time.monotonic()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(out):
        code = main(argv)
    return code, err.getvalue(), time.monotonic() - t0


def assert_one_line_exit_2(argv):
    code, err, took = run_cli(argv)
    assert code == 2, (code, err)
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: "), err
    assert "Traceback" not in err
    assert len(lines[0]) <= 400
    assert took < 2.0, took
    return lines[0]


def test_the_corpus_is_large():
    assert len(FILES) + len(SET_VALUES) + len(RUNTIME_CASES) + len(SWEEP_CASES) >= 60


@pytest.mark.parametrize("name", FILES)
def test_bad_file_exits_2_with_one_line(name):
    assert_one_line_exit_2(["validate", str(CORPUS / name)])


@pytest.mark.parametrize("value", SET_VALUES, ids=lambda v: v[:40])
def test_bad_set_value_exits_2_with_one_line(value):
    assert_one_line_exit_2(["validate", str(SMOKE), "--set", value])


def test_a_file_named_by_extends_is_never_echoed():
    line = assert_one_line_exit_2(["validate", str(CORPUS / "extends_shadow_like.yaml")])
    assert "$6$" not in line and "root" not in line and "daemon" not in line


def _fifo(tmp):
    p = tmp / "fifo.yaml"
    os.mkfifo(p)
    return ["validate", str(p)]


def _symlink_loop(tmp):
    (tmp / "loop.yaml").symlink_to(tmp / "loop.yaml")
    return ["validate", str(tmp / "loop.yaml")]


def _extends_symlink_loop(tmp):
    (tmp / "loop.yaml").symlink_to(tmp / "loop.yaml")
    (tmp / "s.yaml").write_text("extends: loop.yaml\n")
    return ["validate", str(tmp / "s.yaml")]


def _extends_fifo(tmp):
    os.mkfifo(tmp / "fifo.yaml")
    (tmp / "s.yaml").write_text("extends: fifo.yaml\n")
    return ["validate", str(tmp / "s.yaml")]


def _two_mib(tmp):
    (tmp / "big.yaml").write_text("#" * (2 << 20))
    return ["validate", str(tmp / "big.yaml")]


def _many_gusts(tmp):
    (tmp / "g.yaml").write_text(f"extends: {SMOKE}\nwind:\n  gusts:\n" + "  - {t_s: 1.0, magnitude_mps: 1.0}\n" * 25000)
    return ["validate", str(tmp / "g.yaml")]


def _long_file_name(tmp):
    return ["validate", str(tmp / ("n" * 300 + ".yaml"))]


def _run_name_escape(tmp):
    return ["run", str(SMOKE), "--set", "name=../../../../tmp/escape", "--quiet"]


def _run_out_file(tmp):
    (tmp / "f").write_text("x")
    return ["run", str(SMOKE), "--out", str(tmp / "f"), "--quiet"]


def _run_out_under_file(tmp):
    (tmp / "f").write_text("x")
    return ["run", str(SMOKE), "--out", str(tmp / "f" / "sub"), "--quiet"]


RUNTIME_CASES = {
    "fifo": _fifo, "symlink_loop": _symlink_loop, "extends_symlink_loop": _extends_symlink_loop,
    "extends_fifo": _extends_fifo, "two_mib": _two_mib, "many_gusts": _many_gusts,
    "long_file_name": _long_file_name,
    "dev_zero": lambda tmp: ["validate", "/dev/zero"], "dev_null": lambda tmp: ["validate", "/dev/null"],
    "folder": lambda tmp: ["validate", str(tmp)], "missing": lambda tmp: ["validate", str(tmp / "no.yaml")],
    "run_name_escape": _run_name_escape, "run_out_file": _run_out_file, "run_out_under_file": _run_out_under_file,
    "run_out_dev_null": lambda tmp: ["run", str(SMOKE), "--out", "/dev/null", "--quiet"],
    "run_out_proc": lambda tmp: ["run", str(SMOKE), "--out", "/proc/self/harness", "--quiet"],
    "run_out_empty": lambda tmp: ["run", str(SMOKE), "--out", "", "--quiet"],
    "compare_missing": lambda tmp: ["compare", str(tmp / "nope")],
    "compare_empty_folder": lambda tmp: ["compare", str(tmp)],
    "compare_file": lambda tmp: ["compare", str(CORPUS / "empty.yaml")],
}


@pytest.mark.parametrize("case", sorted(RUNTIME_CASES))
def test_bad_path_exits_2_with_one_line(tmp_path, case):
    assert_one_line_exit_2(RUNTIME_CASES[case](tmp_path))
    assert not (ROOT / "results" / "escape").exists() and not Path("/tmp/escape").exists()


@pytest.mark.parametrize("summary", ['{"outcome": "tou', "[]", "{}", "\xff"])
def test_compare_with_a_bad_summary_exits_2(tmp_path, summary):
    run = tmp_path / "run"
    run.mkdir()
    for name in ("timeseries.csv", "scenario.yaml"):
        (run / name).write_text("t\n0\n")
    (run / "summary.json").write_text(summary, encoding="latin-1")
    assert_one_line_exit_2(["compare", str(run)])


SWEEP_CASES = {
    "alias_bomb_grid": "grid:\n  seed: &a [1, 2, 3, 4, 5, 6, 7, 8, 9, 10]\n  x: &b [*a, *a, *a, *a, *a, *a, *a, *a, *a, *a]\n"
                       "  y: &c [*b, *b, *b, *b, *b, *b, *b, *b, *b, *b]\n  z: &d [*c, *c, *c, *c, *c, *c, *c, *c, *c, *c]\n"
                       "  w: [*d, *d, *d, *d, *d, *d, *d, *d, *d, *d, *d, *d]\n",
    "self_referencing_grid_value": "grid:\n  wind.gusts: &g [*g]\n",
    "points_10_to_the_8": "grid:\n" + "".join(f"  k{i}: [" + ", ".join(str(j) for j in range(100)) + "]\n" for i in range(4)),
    "name_traversal": "name: ../../x\ngrid: {seed: [1]}\n",
    "name_300": "name: " + "s" * 300 + "\ngrid: {seed: [1]}\n",
    "grid_list_key": "grid:\n  ? [a]\n  : [1]\n",
    "points_int_key": "points: [{1: 2}]\n",
    "grid_value_scalar": "grid: {seed: 5}\n",
    "grid_deep": "grid: {seed: [" + "[" * 80 + "]" * 80 + "]}\n",
    "grid_int_5000": "grid: {seed: [" + "1" * 5000 + "]}\n",
    "bad_point_values": "grid: {camera.width_px: [-1, -2, -3]}\n",
}


@pytest.mark.parametrize("case", sorted(SWEEP_CASES))
def test_bad_sweep_exits_2_with_one_line(tmp_path, case):
    f = tmp_path / "sweep.yaml"
    f.write_text(f"base: {SMOKE}\n" + SWEEP_CASES[case])
    out = tmp_path / "out"
    code, err, took = run_cli(["sweep", str(f), "--out", str(out), "--quiet"])
    lines = err.strip().splitlines()
    assert code == 2 and "Traceback" not in err and took < 2.0, (code, err, took)
    # one line per problem: these files have one problem, or one per point
    assert len(lines) == (3 if case == "bad_point_values" else 1), err
    assert not out.exists()


def test_sweep_base_dev_zero_and_symlink_loop(tmp_path):
    (tmp_path / "loop.yaml").symlink_to(tmp_path / "loop.yaml")
    for base in ("/dev/zero", "loop.yaml", str(tmp_path)):
        f = tmp_path / "s.yaml"
        f.write_text(f"base: {base}\ngrid: {{seed: [1]}}\n")
        assert_one_line_exit_2(["sweep", str(f), "--out", str(tmp_path / "o"), "--quiet"])


@pytest.mark.parametrize("argv", [
    ["validate", str(CORPUS / "alias_bomb_in_window.yaml")],
    ["validate", str(CORPUS / "deep_flow.yaml")],
    ["validate", "/dev/zero"],
    ["validate", str(SMOKE), "--set", "sim.dt_s=1.0e-9"],
    ["run", str(SMOKE), "--set", "name=../../../../tmp/escape"],
], ids=["alias_bomb", "deep", "dev_zero", "dt", "name_escape"])
def test_bad_input_through_a_real_process(argv):
    t0 = time.monotonic()
    proc = subprocess.run([sys.executable, "-m", "harness.cli", *argv], capture_output=True, text=True,
                          timeout=60, cwd=ROOT)
    assert proc.returncode == 2, proc.stderr
    assert len(proc.stderr.strip().splitlines()) == 1 and "Traceback" not in proc.stderr
    assert time.monotonic() - t0 < 10  # interpreter start-up included


def test_disk_full_is_exit_1_with_one_line_and_nothing_partial(tmp_path, monkeypatch):
    out = tmp_path / "run"
    real_fsync, calls = os.fsync, []

    def fsync(fd):
        calls.append(fd)
        if len(calls) == 4:  # scenario.yaml, timeseries.csv, timing.csv, then summary.json fails
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))
        return real_fsync(fd)

    monkeypatch.setattr(os, "fsync", fsync)
    code, err, _ = run_cli(["run", str(SMOKE), "--out", str(out), "--no-figures", "--quiet",
                            "--set", "stop.max_time_s=0.5"])
    assert code == 1, err
    (line,) = err.strip().splitlines()
    assert "summary.json" in line and "No space left on device" in line and "Traceback" not in err
    assert line.endswith("(run folder marked failed; a rerun into it replaces it)")
    names = sorted(p.name for p in out.iterdir())
    # whole files only, and the mark that a rerun replaces them
    assert names == [".failed", "scenario.yaml", "timeseries.csv", "timing.csv"], names


# ------------------------------------------------------------------ fuzzing

SCALARS = (st.none() | st.booleans() | st.integers(min_value=-10**30, max_value=10**30)
           | st.floats(allow_nan=True, allow_infinity=True) | st.text(max_size=12))
VALUES = st.recursive(SCALARS, lambda c: st.lists(c, max_size=3) | st.dictionaries(st.text(max_size=8), c, max_size=3),
                      max_leaves=12)
KEY_PARTS = ["wind", "headwind_mps", "camera", "fps", "width_px", "seed", "name", "estimator", "window",
             "kind", "gusts", "sim", "dt_s", "stop", "max_time_s", "aircraft", "extends", "0", "x", ""]
KEY_PATHS = st.lists(st.sampled_from(KEY_PARTS), min_size=1, max_size=3).map(".".join)
FUZZ = settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow], database=None,
                derandomize=True)


def _tmp_file(text: str) -> Path:
    fd, name = tempfile.mkstemp(suffix=".yaml")
    with os.fdopen(fd, "w") as fh:
        fh.write(text)
    return Path(name)


@FUZZ
@given(tree=st.dictionaries(st.sampled_from(KEY_PARTS) | st.text(max_size=6), VALUES, max_size=4))
def test_fuzz_scenario_trees(tree):
    path = _tmp_file(yaml.safe_dump({"extends": str(SMOKE), **tree}))
    try:
        code, err, took = run_cli(["validate", str(path)])
    finally:
        path.unlink()
    assert code in (0, 2) and "Traceback" not in err and took < 2.0, err
    assert all(ln.startswith("error: ") for ln in err.strip().splitlines())


@FUZZ
@given(text=st.text(max_size=200))
def test_fuzz_scenario_text(text):
    path = _tmp_file(text)
    try:
        code, err, took = run_cli(["validate", str(path)])
    finally:
        path.unlink()
    assert code in (0, 2) and "Traceback" not in err and took < 2.0, err


@FUZZ
@given(sets=st.lists(st.tuples(KEY_PATHS, st.text(max_size=30)), max_size=3))
def test_fuzz_set_overrides(sets):
    argv = ["validate", str(SMOKE)]
    for key, value in sets:
        argv += ["--set", f"{key}={value}"]
    code, err, took = run_cli(argv)
    assert code in (0, 2) and "Traceback" not in err and took < 2.0, err


@FUZZ
@given(grid=st.dictionaries(KEY_PATHS, st.lists(VALUES, max_size=3) | VALUES, max_size=3),
       points=st.none() | st.lists(st.dictionaries(KEY_PATHS, VALUES, max_size=2), max_size=2))
def test_fuzz_sweep_files(grid, points):
    doc = {"base": str(SMOKE), "grid": grid}
    if points is not None:
        doc["points"] = points
    path = _tmp_file(yaml.safe_dump(doc))
    t0 = time.monotonic()
    try:
        sw.plan_sweep(path)
    except ScenarioError as exc:
        assert exc.problems and all(isinstance(p, str) and len(p) < 2000 for p in exc.problems)
    finally:
        path.unlink()
    assert time.monotonic() - t0 < 5.0
