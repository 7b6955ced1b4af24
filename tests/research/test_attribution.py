"""The attribution study (research/attribution.py) on fake runs: every arm flies the file's
quantized points with their seeds, and the table counts each arm against the shipped one."""

from __future__ import annotations

import textwrap

import pytest

import sweep_fakes
from research import attribution as at
from testpaths import ROOT

SWEEP = """\
name: tiny-attribution
grid:
  estimator.kind: [quantized]
samples:
  n: 6
  method: lhs
  ranges:
    wind.headwind_mps: [4.0, 10.0]
  choices:
    camera:
      - {width_px: 160, height_px: 120}
      - {width_px: 640, height_px: 480}
"""


def test_arms_are_every_estimator_with_every_controller_variant():
    all_arms = at.arms()
    assert len(all_arms) == len(at.ESTIMATORS) * len(at.VARIANTS)
    assert all_arms["prior/no-kalman"] == ["estimator.kind=prior", "controller.kalman_theta_noise_deg=0"]
    assert all_arms["quantized/shipped"] == ["estimator.kind=quantized"]
    with pytest.raises(SystemExit, match="unknown arm"):
        at.arms(["quantized/everything-off"])


@pytest.mark.timeout(120)
def test_every_arm_flies_the_same_points_and_the_table_counts_them(tmp_path):
    f = tmp_path / "s.yaml"
    f.write_text(f"base: {ROOT / 'scenarios' / 'smoke.yaml'}\n" + textwrap.dedent(SWEEP))
    out = tmp_path / "study"
    chosen = at.arms(["quantized/shipped", "basic/shipped", "prior/no-slope-guard"])
    at.fly_arms(f, out, chosen, run_fn=sweep_fakes.fake_run)
    folders = {n: at.read_rows(out / "arms" / n) for n in chosen}
    ids = sorted(folders["quantized/shipped"])
    assert len(ids) == 6
    for rows in folders.values():       # the same points and seeds in every arm
        assert sorted(rows) == ids
        assert [rows[i]["seed"] for i in ids] == [folders["quantized/shipped"][i]["seed"] for i in ids]
    assert {r["estimator.kind"] for r in folders["prior/no-slope-guard"].values()} == {"prior"}
    # the reference lands everywhere (stub); the 160-px camera never saw the runway (fake)
    reference = {i: "landed" for i in ids}
    rows, md = at.table(out, chosen, reference)
    by_arm = {r["arm"]: r for r in rows}
    q = folders["quantized/shipped"]
    windy = [i for i in ids if float(q[i]["wind.headwind_mps"]) >= 8]
    seen = [i for i in ids if q[i]["camera.width_px"] == "640"]
    # the fake lands quantized always and the others below 8 m/s only
    assert by_arm["quantized/shipped"]["landed"] == 6
    assert by_arm["basic/shipped"]["landed"] == 6 - len(windy)
    assert by_arm["basic/shipped"]["only_reference"] == len(windy) and by_arm["basic/shipped"]["only_arm"] == 0
    assert by_arm["basic/shipped"]["flyable"] == len(seen)
    assert by_arm["basic/shipped"]["landed_flyable"] == sum(i not in windy for i in seen)
    assert "| `prior/no-slope-guard` |" in md and "sign test p" in md
    assert "signed-rank" in md
    # both arms landed where basic did: the paired columns count those points
    assert by_arm["basic/shipped"]["gs_error_rms_deg.n"] == 6 - len(windy)
    assert by_arm["quantized/shipped"]["gs_error_rms_deg.n"] == ""
    # the docs' comparison table reads the written file, every arm a row
    at._write_csv(out / "attribution.csv", rows)
    lines = at.comparison_lines([("tiny", out)])
    assert len(lines) == 2 + len(chosen)
    basic_line = next(line for line in lines if "`basic/shipped`" in line)
    assert by_arm["basic/shipped"]["rate"] in basic_line
    assert f"{len(windy)}, 0, p = {by_arm['basic/shipped']['sign_p']}" in basic_line
    png = at.figure(out, rows)
    assert png == out / "attribution.png" and png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert 0 < len(windy) < 6


def _signed_rank_p_by_enumeration(d):
    """Two-sided exact p by enumerating every sign pattern (an independent implementation)."""
    import itertools

    ranks = {v: r for r, v in enumerate(sorted(abs(x) for x in d), start=1)}
    w_plus = sum(ranks[abs(x)] for x in d if x > 0)
    total = len(d) * (len(d) + 1) / 2
    observed = min(w_plus, total - w_plus)
    count = sum(min(s, total - s) <= observed
                for signs in itertools.product((0, 1), repeat=len(d))
                for s in [sum(r for r, keep in zip(range(1, len(d) + 1), signs) if keep)])
    return count / 2 ** len(d)


@pytest.mark.parametrize("d", [[0.3, -0.1, 0.25, 0.4, 0.05, 0.6, -0.2, 0.35],
                               [0.11, 0.12, 0.13, -0.01, 0.2, 0.3, 0.45, 0.5, 0.61, 0.7],
                               [-1.0, 2.5, -3.5, 4.0, -5.25]])
def test_signed_rank_p_matches_enumerating_every_sign_pattern(d):
    assert at.signed_rank_p(d) == pytest.approx(_signed_rank_p_by_enumeration(d), rel=1e-9)


def test_signed_rank_p_drops_zeros_and_is_one_without_differences():
    assert at.signed_rank_p([]) == 1.0
    assert at.signed_rank_p([0.0, 0.0]) == 1.0
    assert at.signed_rank_p([0.0, 0.5, 0.7, -0.1]) == at.signed_rank_p([0.5, 0.7, -0.1])


def test_paired_metric_counts_only_points_both_arms_landed():
    base = {"a": {"outcome": "landed", "m": "0.5"}, "b": {"outcome": "landed", "m": "0.4"},
            "c": {"outcome": "undershoot", "m": "0.1"}, "d": {"outcome": "landed", "m": ""}}
    runs = {"a": {"outcome": "landed", "m": "0.2"}, "b": {"outcome": "landed", "m": "0.6"},
            "c": {"outcome": "landed", "m": "9.0"}, "d": {"outcome": "landed", "m": "0.3"},
            "e": {"outcome": "landed", "m": "0.3"}}
    m = at.paired_metric(base, runs, "m")
    assert m["n"] == 2 and m["lower"] == 1
    assert m["median_diff"] == pytest.approx((-0.3 + 0.2) / 2)
    assert m["p"] == pytest.approx(_signed_rank_p_by_enumeration([-0.3, 0.2]))


@pytest.mark.timeout(120)
def test_extra_sets_reach_every_arm_on_the_same_points_and_seeds(tmp_path):
    f = tmp_path / "s.yaml"
    f.write_text(f"base: {ROOT / 'scenarios' / 'smoke.yaml'}\n" + textwrap.dedent("""\
        name: tiny-camera-grid
        grid:
          estimator.kind: [quantized]
          camera.width_px: [160, 640]
        samples:
          n: 3
          method: lhs
          ranges:
            wind.headwind_mps: [4.0, 10.0]
        """))
    chosen = at.arms(["quantized/shipped", "basic/shipped"])
    at.fly_arms(f, tmp_path / "plain", chosen, run_fn=sweep_fakes.fake_run)
    # every point flown at 640 px: the 160-px points keep their run ids and seeds
    at.fly_arms(f, tmp_path / "wide", chosen, run_fn=sweep_fakes.fake_run,
                extra_sets=["camera.width_px=640"],
                extra_wheres=["camera.width_px=160"])
    plain = at.read_rows(tmp_path / "plain" / "arms" / "basic" / "shipped")
    wide = at.read_rows(tmp_path / "wide" / "arms" / "basic" / "shipped")
    narrow = {i: r for i, r in plain.items() if r["camera.width_px"] == "160"}
    assert narrow and sorted(wide) == sorted(narrow)
    assert [wide[i]["seed"] for i in sorted(wide)] == [narrow[i]["seed"] for i in sorted(wide)]
    # the fake sees the runway only from 200 px up: every wide run saw it, no narrow one did
    assert {r["detected_frames"] for r in wide.values()} == {"120"}
    assert {r["detected_frames"] for r in narrow.values()} == {"0"}
