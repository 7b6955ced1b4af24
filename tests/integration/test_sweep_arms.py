"""A sweep's ``set`` and ``where`` (``harness sweep --set`` / ``--where``): an arm of a paired
comparison flies the file's own points, seeds and run ids with an override on top, and only
the points asked for."""

from __future__ import annotations

import csv
import textwrap

import pytest

import sweep_fakes
from harness.cli import main
from harness.errors import ScenarioError
from harness.scenario.loader import load_sweep_file
from harness.sweep import execute as sw
from testpaths import ROOT

SMOKE = ROOT / "scenarios" / "smoke-paper-mpc.yaml"

SAMPLED = """\
name: arms
grid:
  estimator.kind: [quantized, basic]
samples:
  n: 4
  method: lhs
  ranges:
    wind.headwind_mps: [0.0, 6.0]
  choices:
    camera:
      - {width_px: 320, height_px: 240}
      - {width_px: 640, height_px: 480}
"""


def write(tmp_path, body: str, name: str = "sweep.yaml"):
    p = tmp_path / name
    p.write_text(f"base: {SMOKE}\n" + textwrap.dedent(body))
    return p


def ids_seeds_overrides(plan):
    return [(p.run_id, p.seed, p.overrides) for p in plan.points]


def test_set_keeps_the_points_seeds_and_run_ids_and_changes_what_is_flown(tmp_path):
    f = write(tmp_path, SAMPLED)
    plain = sw.plan_sweep(f)
    arm = sw.plan_sweep(f, set_texts=["start.distance_m=350", "controller.kind=landing_mpc"])
    assert ids_seeds_overrides(arm) == ids_seeds_overrides(plain)
    assert {p.resolved["start"]["distance_m"] for p in plain.points} == {200.0}
    assert {p.resolved["start"]["distance_m"] for p in arm.points} == {350.0}
    assert {p.resolved["controller"]["kind"] for p in arm.points} == {"landing_mpc"}
    # the sampled and swept values are the file's
    assert [p.resolved["wind"]["headwind_mps"] for p in arm.points] == \
        [p.resolved["wind"]["headwind_mps"] for p in plain.points]
    assert arm.set_overrides == {"start.distance_m": 350, "controller.kind": "landing_mpc"}


def test_the_same_arm_from_the_file_or_the_command_line_is_the_same_plan(tmp_path):
    in_file = sw.plan_sweep(write(tmp_path, SAMPLED + "set:\n  start.distance_m: 350\nwhere:\n"
                                  "  estimator.kind: basic\n", "in-file.yaml"))
    given = sw.plan_sweep(write(tmp_path, SAMPLED, "given.yaml"), set_texts=["start.distance_m=350"],
                          where_texts=["estimator.kind=basic"])
    assert [(p.run_id, p.seed, p.resolved) for p in in_file.points] == \
        [(p.run_id, p.seed, p.resolved) for p in given.points]
    # the command line's sections are written into the plan's text, which plans the same again
    again = tmp_path / "again.yaml"
    again.write_text(given.text)
    assert ids_seeds_overrides(sw.plan_sweep(again)) == ids_seeds_overrides(given)


def test_where_flies_only_the_matching_points_under_their_own_run_ids(tmp_path):
    f = write(tmp_path, SAMPLED)
    plain = sw.plan_sweep(f)
    basic = sw.plan_sweep(f, where_texts=["estimator.kind=basic"])
    assert [p.run_id for p in basic.points] == \
        [p.run_id for p in plain.points if p.overrides["estimator.kind"] == "basic"]
    assert len(basic.points) == 4
    both = sw.plan_sweep(f, where_texts=["estimator.kind=basic", "camera.width_px=[320]"])
    assert [p.run_id for p in both.points] == [p.run_id for p in basic.points
                                               if p.resolved["camera"]["width_px"] == 320]
    # a resolved default is matched too (the points never set start.distance_m)
    assert len(sw.plan_sweep(f, where_texts=["start.distance_m=200.0"]).points) == len(plain.points)
    with pytest.raises(ScenarioError, match="where: no point of the sweep matches estimator.kind="):
        sw.plan_sweep(f, where_texts=["estimator.kind=oracle"])


@pytest.mark.parametrize("extra, expected", [
    ("set: {estimator.kind: basic}\n", "set.estimator.kind: also a grid key"),
    ("set: {wind.headwind_mps: 3}\n", "set.wind.headwind_mps: also sampled"),
    ("set: {camera: {width_px: 160}}\n", "set.camera.width_px: also sampled"),
    ("set: 5\n", "set: expected a non-empty mapping of key paths to values, got 5"),
    ("set: {}\n", "set: expected a non-empty mapping"),
    ("where: []\n", "where: expected a non-empty mapping"),
    ("where: {estimator.kind: []}\n", "where.estimator.kind: empty list"),
    ("where: {estimator..kind: basic}\n", "has an empty part"),
])
def test_bad_set_and_where_sections_name_the_key(tmp_path, extra, expected):
    with pytest.raises(ScenarioError) as exc:
        load_sweep_file(write(tmp_path, SAMPLED + extra))
    assert any(expected in p for p in exc.value.problems), exc.value.problems


def test_a_set_that_breaks_the_points_fails_before_anything_runs(tmp_path, capsys):
    out = tmp_path / "out"
    code = main(["sweep", str(write(tmp_path, SAMPLED)), "--set", "start.distance_m=-5", "--out", str(out),
                 "--quiet"])
    assert code == 2
    err = capsys.readouterr().err
    assert "start.distance_m: -5" in err
    assert not out.exists()


def test_the_command_line_refuses_a_section_the_file_has(tmp_path, capsys):
    f = write(tmp_path, SAMPLED + "set: {start.distance_m: 300}\n")
    assert main(["sweep", str(f), "--set", "seed=1", "--out", str(tmp_path / "o"), "--quiet"]) == 2
    assert "--set: " in capsys.readouterr().err


@pytest.mark.timeout(120)
def test_an_arm_flown_pairs_row_by_row_with_the_plain_sweep(tmp_path):
    f = write(tmp_path, SAMPLED)
    plain, arm = tmp_path / "plain", tmp_path / "arm"
    sw.sweep(sw.plan_sweep(f), plain, run_fn=sweep_fakes.fake_run, progress=False)
    plan = sw.plan_sweep(f, set_texts=["wind.turbulence.enabled=true"], where_texts=["estimator.kind=quantized"])
    res = sw.sweep(plan, arm, run_fn=sweep_fakes.fake_run, progress=False)
    with open(plain / "summary.csv", newline="") as fh:
        plain_rows = {r["run_id"]: r for r in csv.DictReader(fh)}
    assert len(res.rows) == 4
    for row in res.rows:
        twin = plain_rows[row["run_id"]]
        assert (str(row["seed"]), str(row["wind.headwind_mps"])) == (twin["seed"], twin["wind.headwind_mps"])
    assert "set:\n  wind.turbulence.enabled: true" in (arm / "sweep.yaml").read_text()
    report = (arm / "report.md").read_text()
    assert "`wind.turbulence.enabled=true`" in report and "`estimator.kind` in [\"quantized\"]" in report


def test_an_amended_sweep_gets_a_folder_of_its_own(tmp_path):
    plan = sw.plan_sweep(ROOT / "scenarios" / "sweeps" / "smoke.yaml")
    arm = sw.plan_sweep(ROOT / "scenarios" / "sweeps" / "smoke.yaml", set_texts=["start.distance_m=300"])
    assert sw.default_sweep_dir(plan).name == plan.name
    assert sw.default_sweep_dir(arm).name.startswith(plan.name + "--")
    other = sw.plan_sweep(ROOT / "scenarios" / "sweeps" / "smoke.yaml", set_texts=["start.distance_m=400"])
    assert sw.default_sweep_dir(other) != sw.default_sweep_dir(arm)
    # the arm's saved sweep.yaml (its set as a section) defaults to the arm's folder, not the plain one
    saved = tmp_path / "sweep.yaml"
    saved.write_text(arm.text.replace("base: ../", f"base: {ROOT / 'scenarios'}/"))
    assert sw.default_sweep_dir(sw.plan_sweep(saved)) == sw.default_sweep_dir(arm)


def test_set_may_add_a_leaf_to_a_section_the_grid_sweeps_by_other_leaves(tmp_path):
    f = write(tmp_path, """\
        grid:
          estimator:
            - {window: all, iterations: 2}
            - {window: 100, iterations: 3}
        """)
    plan = sw.plan_sweep(f, set_texts=["estimator.period_frames=5"], where_texts=["estimator.window=100"])
    assert [(p.resolved["estimator"]["window"], p.resolved["estimator"]["period_frames"])
            for p in plan.points] == [(100, 5)]
    with pytest.raises(ScenarioError, match="set.estimator.iterations: also a grid key"):
        sw.plan_sweep(f, set_texts=["estimator.iterations=5"])


def test_an_arm_may_replace_a_pinned_grid_value_on_the_same_points_and_seeds(tmp_path):
    f = write(tmp_path, SAMPLED)
    quantized = sw.plan_sweep(f, where_texts=["estimator.kind=quantized"])
    prior = sw.plan_sweep(f, where_texts=["estimator.kind=quantized"], set_texts=["estimator.kind=prior"])
    assert ids_seeds_overrides(prior) == ids_seeds_overrides(quantized)
    assert {p.resolved["estimator"]["kind"] for p in prior.points} == {"prior"}
    with pytest.raises(ScenarioError, match=r"set.estimator.kind: also a grid key .*with where: "
                                            r"\{estimator.kind: VALUE\} the arm replaces"):
        sw.plan_sweep(f, set_texts=["estimator.kind=prior"])


def test_where_compares_numbers_by_value_and_set_keeps_the_seeds(tmp_path):
    f = write(tmp_path, """\
        grid:
          wind.headwind_mps: [3.0, 5.0]
        """)
    assert [p.resolved["wind"]["headwind_mps"] for p in sw.plan_sweep(f, where_texts=["wind.headwind_mps=5"]).points] \
        == [5.0]
    for key in ("seed=5", "name=other"):
        with pytest.raises(ScenarioError, match="not settable for every point"):
            sw.plan_sweep(f, set_texts=[key])


def test_a_point_that_builds_only_with_the_set_keeps_its_own_identity(tmp_path):
    # estimator.start_s after controller.engage_s does not build; the set moves the engagement
    f = write(tmp_path, """\
        grid:
          estimator.start_s: [4.0, 5.0]
        """)
    plan = sw.plan_sweep(f, set_texts=["controller.engage_s=6.0"])
    assert [p.resolved["estimator"]["start_s"] for p in plan.points] == [4.0, 5.0]
    picked = sw.plan_sweep(f, set_texts=["controller.engage_s=6.0"], where_texts=["estimator.start_s=5.0"])
    assert [p.run_id for p in picked.points] == [plan.points[1].run_id]
