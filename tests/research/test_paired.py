"""Two arms of a sweep compared point by point (research/paired.py): the join on run ids, the
flyable split from reference.csv, the listed changes, and the exact sign test checked against
scipy's binomial test."""

from __future__ import annotations

import csv

import pytest
from scipy import stats

from research import paired

HEAD = ["run_id", "seed", "wind.headwind_mps", "start.distance_m", "camera.width_px", "detected_frames",
        "outcome", "gs_error_rms_deg", "touchdown_sink_mps", "interval_violations", "status"]


def _folder(path, rows, reference=None):
    path.mkdir()
    with open(path / "summary.csv", "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(HEAD)
        w.writerows(rows)
    if reference is not None:
        with open(path / "reference.csv", "w", newline="") as fh:
            w = csv.writer(fh)
            w.writerow(["wind.headwind_mps", "start.distance_m", "reference_outcome", "reference_x_m"])
            w.writerows(reference)
    return path


def _row(i, outcome, wind="1.5", dist="500.0", gs="0.3", detected="100"):
    return [f"p{i:04d}-aa", str(1000 + i), wind, dist, "640", detected, outcome, gs, "0.5", "0", "ok"]


@pytest.mark.parametrize("b, c", [(0, 0), (0, 1), (1, 4), (3, 3), (0, 7), (10, 2), (25, 40)])
def test_sign_test_is_the_exact_binomial_test(b, c):
    expected = 1.0 if b + c == 0 else stats.binomtest(b, b + c, 0.5).pvalue
    assert paired.sign_test_p(b, c) == pytest.approx(expected, rel=1e-12)


def test_compare_counts_the_changes_each_way_and_lists_them(tmp_path):
    base = _folder(tmp_path / "base", [
        _row(0, "landed"), _row(1, "landed"), _row(2, "undershoot"), _row(3, "landed", wind="9.0"),
        _row(4, "lost_runway", detected="0"), _row(5, "landed", gs="0.5")],
        reference=[["1.5", "500", "landed", "50"], ["9.0", "500", "undershoot", "-50"]])
    arm = _folder(tmp_path / "arm", [
        _row(0, "landed", gs="0.2"), _row(1, "undershoot"), _row(2, "landed"), _row(3, "undershoot", wind="9.0"),
        _row(4, "lost_runway", detected="0"), _row(5, "landed", gs="0.4"), _row(6, "landed")])
    text = paired.compare(base, arm, ("old", "new"))
    # 6 joined points (p0006 is the arm's alone); 2 land only in old (p0001, p0003), 1 only in new
    assert "| all points | 6 | 4/6 = 0.67 [0.30, 0.90] | 3/6 = 0.50 [0.19, 0.81] | 2 | 1 | 1 |" in text
    # flyable: the reference lands at 1.5 m/s (p0000-p0002, p0005; p0004 never saw the runway)
    assert "| 4 | 3/4 = 0.75 [0.30, 0.95] | 3/4 = 0.75 [0.30, 0.95] | 1 | 1 | 1 |" in text
    assert "## Points whose outcome differs (3)" in text
    for i, before, after in ((1, "landed", "undershoot"), (2, "undershoot", "landed"), (3, "landed", "undershoot")):
        assert f"| p{i:04d}-aa |" in text and f"| {before} | {after} |" in text
    # paired medians over p0000 and p0005: 0.3 -> 0.2 and 0.5 -> 0.4
    assert "| glide-slope error rms [deg] | 0.4 | 0.3 | -0.1 | 2 of 2 |" in text


def test_compare_refuses_folders_that_are_not_arms_of_one_sweep(tmp_path):
    base = _folder(tmp_path / "base", [_row(0, "landed")])
    other = _folder(tmp_path / "other", [_row(9, "landed")])
    with pytest.raises(SystemExit, match="share no run id"):
        paired.compare(base, other)
    reseeded = _folder(tmp_path / "reseeded", [[*_row(0, "landed")[:1], "7", *_row(0, "landed")[2:]]])
    with pytest.raises(SystemExit, match="different seeds"):
        paired.compare(base, reseeded)


def test_a_reference_of_the_planned_form_joins_on_run_ids(tmp_path):
    """reference_flight plan's rows carry run_id, seed and a reason column summary.csv lacks."""
    base = _folder(tmp_path / "base", [_row(0, "landed"), _row(1, "landed", wind="9.0")])
    with open(base / "reference.csv", "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["run_id", "seed", "wind.headwind_mps", "reference_outcome", "reference_x_m", "reason"])
        w.writerow(["p0000-aa", "1000", "1.5", "landed", "50", "main gear first"])
        w.writerow(["p0001-aa", "1001", "9.0", "undershoot", "-5", "short"])
    arm = _folder(tmp_path / "arm", [_row(0, "undershoot"), _row(1, "landed", wind="9.0")])
    text = paired.compare(base, arm)
    assert "| flyable points (the true-state reference lands; runway detected in both) | 1 | 1/1" in text


def test_booleans_match_whichever_way_a_file_wrote_them():
    assert paired._same("True") == paired._same("1") == paired._same("1.0")
    assert paired._same("False") == paired._same("0")
