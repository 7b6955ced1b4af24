"""Sampled sweeps (``samples:``): determinism, coverage, integer ranges,
validation of bad sections, summary.csv's resolved axis columns, the shipped
envelope sweep.

Runs use the fake run functions of tests/helpers/sweep_fakes.py (milliseconds each).
"""

from __future__ import annotations

import csv
import textwrap
from pathlib import Path

import pytest

import sweep_fakes
from harness.cli import main
from harness.errors import ScenarioError
from harness.scenario import sampling
from harness.sweep import execute as sw
from harness.scenario.loader import load_sweep_file

from testpaths import ROOT
SMOKE = ROOT / "scenarios" / "smoke-paper-mpc.yaml"
ENVELOPE = ROOT / "scenarios" / "sweeps" / "envelope.yaml"

SAMPLED = """\
name: sampled
grid:
  estimator.kind: [quantized, basic]
samples:
  n: 7
  method: {method}
  ranges:
    wind.headwind_mps: [-2.5, 7.5]
    start.distance_m: [150, 1500]
    excitation.amplitude_scale: [0.5, 1.5]
  choices:
    camera: [{{width_px: 320, height_px: 240}}, {{width_px: 640, height_px: 480}}]
    wind.turbulence: [{{enabled: false}}, {{enabled: true, severity: 1, wind_at_20ft_mps: 2.0}}]
"""


def write_sweep(tmp_path, body: str, name: str = "sweep.yaml") -> Path:
    p = tmp_path / name
    p.write_text(f"base: {SMOKE}\n" + textwrap.dedent(body))
    return p


def read_rows(path: Path) -> list[dict]:
    with open(path, newline="") as fh:
        return list(csv.DictReader(fh))


def without_timing(rows):
    return [{k: v for k, v in r.items() if not sw.is_timing_column(k)} for r in rows]


@pytest.mark.parametrize("method", sampling.METHODS)
def test_samples_are_deterministic_cover_their_ranges_and_cross_the_grid(tmp_path, method):
    f = write_sweep(tmp_path, SAMPLED.format(method=method))
    plan = sw.plan_sweep(f)
    assert len(plan.points) == 7 * 2
    # the same file gives the same points (ids, seeds, values), whatever reads it
    again = sw.plan_sweep(write_sweep(tmp_path, SAMPLED.format(method=method), "copy.yaml"))
    assert [(p.run_id, p.seed, p.overrides) for p in plan.points] == \
        [(p.run_id, p.seed, p.overrides) for p in again.points]
    # samples outside, grid inside: both estimators fly each drawn sample
    assert [p.sample for p in plan.points] == [i // 2 for i in range(14)]
    for p in plan.points:
        assert -2.5 <= p.overrides["wind.headwind_mps"] <= 7.5
        assert isinstance(p.overrides["start.distance_m"], int) and 150 <= p.overrides["start.distance_m"] <= 1500
        assert 0.5 <= p.resolved["excitation"]["amplitude_scale"] <= 1.5
        assert (p.resolved["camera"]["width_px"], p.resolved["camera"]["height_px"]) in {(320, 240), (640, 480)}
        assert p.resolved["camera"]["hfov_deg"] == 32.0  # a choice mapping merges into its section
        assert p.resolved["wind"]["turbulence"]["severity"] in (0, 1)
    pairs = [plan.points[i:i + 2] for i in range(0, 14, 2)]
    assert all(a.overrides["wind.headwind_mps"] == b.overrides["wind.headwind_mps"] for a, b in pairs)
    assert len({p.overrides["wind.headwind_mps"] for p in plan.points}) == 7
    assert plan.sampled_keys[:3] == ["wind.headwind_mps", "start.distance_m", "excitation.amplitude_scale"]
    # the engine is seeded from the sweep name
    other = sw.plan_sweep(write_sweep(tmp_path, SAMPLED.format(method=method).replace("sampled", "other"), "o.yaml"))
    assert [p.overrides["wind.headwind_mps"] for p in other.points] != \
        [p.overrides["wind.headwind_mps"] for p in plan.points]


def test_latin_hypercube_stratifies_each_range():
    samples = {"n": 10, "method": "lhs", "ranges": {"a": (0.0, 1.0), "b": (0, 9)}, "choices": {"c": [1, 2, 3, 4, 5]}}
    drawn = sampling.draw_samples(samples, "strata")
    assert sorted(int(d["a"] * 10) for d in drawn) == list(range(10))  # one point per tenth
    assert sorted(d["b"] for d in drawn) == list(range(10))             # every integer once
    assert sorted(d["c"] for d in drawn) == [1, 1, 2, 2, 3, 3, 4, 4, 5, 5]


def test_integer_ranges_stay_integers_and_reach_both_ends():
    values = [sampling.scale_range(u / 1000, 3, 5) for u in range(1000)]
    assert set(values) == {3, 4, 5} and all(type(v) is int for v in values)
    assert sampling.scale_range(0.999999999, 3, 5) == 5 and sampling.scale_range(0.0, 3, 5) == 3
    assert sampling.scale_range(0.5, 7, 7) == 7
    # a float bound makes a float range, kept to 6 significant digits, inside the bounds
    assert type(sampling.scale_range(0.5, 3, 5.0)) is float
    assert sampling.scale_range(1 / 3, 0.0, 1.0) == 0.333333
    assert sampling.scale_range(0.9999999999, 0.0, 1.2345678) <= 1.2345678


def test_sobol_prefix_does_not_depend_on_n():
    small = sampling.draw_samples({"n": 8, "method": "sobol", "ranges": {"x": (0.0, 1.0)}, "choices": {}}, "s")
    large = sampling.draw_samples({"n": 32, "method": "sobol", "ranges": {"x": (0.0, 1.0)}, "choices": {}}, "s")
    assert large[:8] == small


def test_sampled_points_are_the_same_with_one_and_two_workers(tmp_path):
    f = write_sweep(tmp_path, SAMPLED.format(method="sobol").replace("n: 7", "n: 3"))
    one, two = tmp_path / "w1", tmp_path / "w2"
    sw.sweep(f, one, workers=1, run_fn=sweep_fakes.fake_run, progress=False)
    sw.sweep(f, two, workers=2, run_fn=sweep_fakes.fake_run, progress=False)
    r1, r2 = read_rows(one / "summary.csv"), read_rows(two / "summary.csv")
    assert len(r1) == 6 and without_timing(r1) == without_timing(r2)
    plan = sw.plan_sweep(f)
    # each sampled value is a column of summary.csv, with its sample index
    for row, p in zip(r1, plan.points):
        assert float(row["wind.headwind_mps"]) == p.overrides["wind.headwind_mps"]
        assert row["start.distance_m"] in (str(p.overrides["start.distance_m"]),
                                           f"{float(p.overrides['start.distance_m'])}")
        assert row["sample"] == str(p.sample)
        assert row["camera.width_px"] in ("320", "640")
        # the severity column holds the default 0 where the 'off' choice leaves it unset
        assert row["wind.turbulence.severity"] in ("0", "1")


def test_summary_csv_holds_resolved_defaults(tmp_path):
    # a points sweep in which each point sets one key: the others show the base's value
    f = write_sweep(tmp_path, """\
        points:
          - {wind.headwind_mps: 2.0}
          - {start.distance_m: 150.0}
          - {weight_lb: 2200.0}
        """)
    out = tmp_path / "out"
    sw.sweep(f, out, run_fn=sweep_fakes.fake_run, progress=False)
    rows = read_rows(out / "summary.csv")
    assert list(rows[0])[:4] == ["run_id", "wind.headwind_mps", "start.distance_m", "weight_lb"]
    from harness.scenario.loader import load_scenario, scenario_to_dict

    base = scenario_to_dict(load_scenario(SMOKE))
    assert [(r["wind.headwind_mps"], r["start.distance_m"], r["weight_lb"]) for r in rows] == [
        ("2.0", str(base["start"]["distance_m"]), str(base["weight_lb"])),
        (str(base["wind"]["headwind_mps"]), "150.0", str(base["weight_lb"])),
        (str(base["wind"]["headwind_mps"]), str(base["start"]["distance_m"]), "2200.0")]
    assert all(r[k] != "" for r in rows for k in ("wind.headwind_mps", "start.distance_m", "weight_lb"))


@pytest.mark.parametrize("section, expected", [
    ("{n: 0, ranges: {seed: [1, 2]}}", "samples.n: expected a positive integer, got 0"),
    ("{n: 2.5, ranges: {seed: [1, 2]}}", "samples.n: expected a positive integer, got 2.5"),
    ("{n: true, ranges: {seed: [1, 2]}}", "samples.n: expected a positive integer, got True"),
    ("{ranges: {seed: [1, 2]}}", "samples.n: missing"),
    ("{n: 3, method: halton, ranges: {seed: [1, 2]}}", "samples.method: 'halton' is not a sampling method"),
    ("{n: 3, ranges: {seed: [2, 1]}}", "samples.ranges.seed: lo 2 is greater than hi 1"),
    ("{n: 3, ranges: {seed: [1]}}", "samples.ranges.seed: expected [lo, hi], two finite numbers, got [1]"),
    ("{n: 3, ranges: {seed: [1, x]}}", "samples.ranges.seed: expected [lo, hi], two finite numbers"),
    ("{n: 3, ranges: {seed: [1, .inf]}}", "samples.ranges.seed: expected [lo, hi], two finite numbers"),
    ("{n: 3, ranges: [seed]}", "samples.ranges: expected a mapping"),
    ("{n: 3, choices: {camera: []}}", "samples.choices.camera: empty list"),
    ("{n: 3, choices: {camera: 5}}", "samples.choices.camera: expected a non-empty list of values, got 5"),
    ("{n: 3, choices: {seed: [1, 1]}}", "samples.choices.seed[1]: 1 repeats samples.choices.seed[0]"),
    ("{n: 3, colour: red, ranges: {seed: [1, 2]}}", "samples.colour: unknown key in samples"),
    ("{n: 3}", "samples: nothing to sample (give ranges or choices)"),
    ("{n: 3, ranges: {wind..headwind_mps: [1, 2]}}", "has an empty part"),
    ("{n: 3, ranges: {camera.width_px: [320, 640]}, choices: {camera: [{height_px: 240}]}}",
     "samples.choices.camera: overlaps samples.ranges.camera.width_px"),
    ("5", "samples: expected a mapping"),
    ("", "samples: empty"),
])
def test_bad_samples_sections_exit_2_with_one_line_naming_the_key(tmp_path, capsys, section, expected):
    f = write_sweep(tmp_path, f"samples: {section}\n")
    with pytest.raises(ScenarioError) as exc:
        load_sweep_file(f)
    assert len(exc.value.problems) == 1 and expected in exc.value.problems[0], exc.value.problems
    out = tmp_path / "out"
    assert main(["sweep", str(f), "--out", str(out), "--quiet"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and expected in err[0], err
    assert not out.exists()


def test_a_sampled_key_set_elsewhere_is_refused(tmp_path):
    f = write_sweep(tmp_path, "grid: {camera: [{width_px: 320}]}\nsamples: {n: 2, ranges: {camera.width_px: [1, 2]}}\n")
    with pytest.raises(ScenarioError, match=r"samples.ranges.camera.width_px: also a grid key \(camera\)"):
        load_sweep_file(f)
    f = write_sweep(tmp_path, "points: [{seed: 1}]\nsamples: {n: 2, choices: {seed: [3, 4]}}\n")
    with pytest.raises(ScenarioError, match=r"samples.choices.seed: also set by points\[0\]"):
        load_sweep_file(f)


def test_sampled_values_that_fail_validation_give_one_line_per_key(tmp_path, capsys):
    f = write_sweep(tmp_path, "samples: {n: 20, method: lhs, ranges: {wind.headwind_mps: [-50.0, 50.0]}}\n")
    out = tmp_path / "out"
    assert main(["sweep", str(f), "--out", str(out), "--quiet"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1, err
    assert err[0].startswith("error: samples.ranges.wind.headwind_mps [-50.0, 50.0]: ")
    assert "of 20 points invalid; first p00" in err[0] and "is outside [-30, 30]" in err[0]
    assert not out.exists()


def test_samples_count_toward_the_point_limit_before_drawing(tmp_path):
    f = write_sweep(tmp_path, "grid: {estimator.kind: [quantized, basic]}\n"
                              "samples: {n: 1000000000000, ranges: {wind.headwind_mps: [0, 1]}}\n")
    with pytest.raises(ScenarioError, match=r"2,000,000,000,000 points, more than the limit"):
        sw.plan_sweep(f)


def test_the_shipped_envelope_sweep_is_valid():
    doc = load_sweep_file(ENVELOPE)
    plan = sw.plan_sweep(ENVELOPE)
    assert doc["samples"]["n"] >= 100
    kinds = {p.resolved["estimator"]["kind"] for p in plan.points}
    assert kinds == {"quantized", "oracle"}
    assert len(plan.points) == doc["samples"]["n"] * 2
    assert plan.base == (ROOT / "scenarios" / "headwind5-paper-mpc.yaml").resolve()
    r = doc["samples"]["ranges"]
    assert r["wind.headwind_mps"] == (-2.5, 7.5) and r["start.distance_m"] == (150, 1500)
    assert r["weight_lb"] == (1900, 2550) and r["excitation.amplitude_scale"] == (0.5, 1.5)
    res = {(p.resolved["camera"]["width_px"], p.resolved["camera"]["height_px"]) for p in plan.points}
    assert res == {(320, 240), (640, 480), (1920, 1440)}
    assert {p.resolved["wind"]["turbulence"]["enabled"] for p in plan.points} == {False, True}
    for p in plan.points:
        assert -2.5 <= p.resolved["wind"]["headwind_mps"] <= 7.5
        assert 150 <= p.resolved["start"]["distance_m"] <= 1500
        assert 1900 <= p.resolved["weight_lb"] <= 2550
        assert 0.5 <= p.resolved["excitation"]["amplitude_scale"] <= 1.5
        # long enough for the farthest start against the strongest headwind
        assert p.resolved["stop"]["max_time_s"] >= 1.6 * p.resolved["start"]["distance_m"] / 30.0
