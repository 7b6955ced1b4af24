"""The ablation table (scripts/ablation_table.py) on constructed summary.csv rows."""

from __future__ import annotations

import math

import pytest

from research import ablation_table as at

PAPER_ROW = {"estimator.weighting": "none", "measurement.theta_rows": "two", "controller.terminal": "hard",
             "controller.horizon_shrink": "False", "aircraft.camera_offset_x_m": "0.0",
             "plant.ground_effect": "False", "estimator.kind": "quantized", "status": "ok", "plant": "jsbsim"}


def row(**kw):
    r = dict(PAPER_ROW)
    r.update({"outcome": "undershoot", "gs_error_max_deg": "0.4", "height_error_at_disengage_m": "0.1"})
    r.update({k.replace("__", "."): v for k, v in kw.items()})
    return r


def test_configurations_are_named_by_what_differs_from_paper_mode():
    keys = list(at.PAPER)
    assert at.configuration(row(), keys) == "paper"
    assert at.configuration(row(controller__horizon_shrink="true"), keys) == "+shrinking horizon"
    assert at.configuration(row(controller__horizon_shrink="1"), keys) == "+shrinking horizon"  # summary.csv
    assert at.configuration(row(controller__horizon_shrink="0"), keys) == "paper"
    assert at.configuration(row(aircraft__camera_offset_x_m="1.9"), keys) == "+camera ahead of CG"
    assert at.configuration(row(aircraft__camera_offset_x_m="0"), keys) == "paper"   # 0 == 0.0
    everything = row(estimator__weighting="interval", measurement__theta_rows="all", controller__terminal="soft",
                     controller__horizon_shrink="True", aircraft__camera_offset_x_m="1.9",
                     plant__ground_effect="True")
    assert at.configuration(everything, keys) == "all"


@pytest.mark.parametrize("gs, h, status, expected", [
    ("0.5", "0.5", "ok", True), ("0.51", "0.1", "ok", False), ("0.2", "-0.6", "ok", False),
    ("0.2", "", "ok", False),                     # never disengaged
    ("0.2", "0.1", "failed", False)])
def test_tracked_criterion(gs, h, status, expected):
    r = row(gs_error_max_deg=gs, height_error_at_disengage_m=h, status=status)
    assert at.tracked(r, 0.5, 0.5) is expected


def test_rates_percentiles_and_parameter_errors():
    rows = [row(gs_error_max_deg=str(g), outcome="landed" if g < 0.2 else "crash") for g in (0.1, 0.3, 0.6, 0.9)]
    rows += [row(estimator__kind="basic", gs_error_max_deg="", plant="linear",
                 **{f"param_error.{k}": "0.5" for k in ("C_v_to_v", "C_theta_to_v")})]
    q, b = at.summarize(rows)
    assert (q["configuration"], q["estimator"], q["n"], q["tracked"], q["landed"]) == ("paper", "quantized", 4, 2, 1)
    assert q["gs_median_deg"] == pytest.approx(0.45) and q["gs_p90_deg"] == pytest.approx(0.81)
    assert b["gs_n"] == 0 and math.isnan(b["gs_median_deg"]) and b["err_C_v_to_v"] == 0.5
    text = at.table(rows)
    assert "| paper | quantized | 4 | 2/4 = 0.50 [0.15, 0.85] | 1/4 = 0.25 [0.05, 0.70] | 0 | 0.45 / 0.81 (4) |" in text
    assert "median error C_v_to_v" in text and "| 50.0 % | 50.0 % | 50.0 % |" in text


def test_grouping_by_named_columns_instead_of_the_ablation():
    rows = [row(plant__kind=k, controller__theta0_guard_deg=g, gs_error_max_deg=str(v),
                outcome="lost_runway" if v > 1 else "undershoot")
            for k, g, v in (("linear", "0.0", 0.3), ("linear", "0.0", 1.5), ("linear", "20.0", 0.4),
                            ("jsbsim", "0.0", 0.2))]
    entries = at.summarize(rows, by=("plant.kind", "controller.theta0_guard_deg"))
    assert [(e["configuration"], e["n"], e["tracked"], e["lost_runway"]) for e in entries] == [
        ("plant.kind=linear, controller.theta0_guard_deg=0.0", 2, 1, 1),
        ("plant.kind=linear, controller.theta0_guard_deg=20.0", 1, 1, 0),
        ("plant.kind=jsbsim, controller.theta0_guard_deg=0.0", 1, 1, 0)]
    assert at.configuration(rows[0], list(at.PAPER)) == "paper"   # without by: the ablation's names
    text = at.table(rows, by=("plant.kind",))
    assert "| plant.kind=linear | quantized | 3 | 2/3 = 0.67 [0.21, 0.94] | 0/3 = 0.00 [0.00, 0.56] | 1 |" in text
