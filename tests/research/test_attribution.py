"""The attribution study (research/attribution.py) on fake runs: every arm flies the file's
quantized points with their seeds, and the table counts each arm against the shipped one."""

from __future__ import annotations

import csv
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
    assert 0 < len(windy) < 6
