"""scripts/terminal_violations.py on constructed timeseries rows."""

from __future__ import annotations

import math

import pytest

from research import terminal_violations as tv


def row(viol, elevator, theta0_deg, ok="1"):
    return {"mpc_ok": ok, "mpc_terminal_violation": str(viol), "elevator_deg": str(elevator),
            "est_theta_0": str(math.radians(theta0_deg)) if theta0_deg != "" else ""}


def test_split_counts_limit_frames_and_theta0_per_group():
    rows = [row(0.5, -12.0, 20.0), row(3.0, 11.995, -6.0), row(1e-7, 12.0, 1.0), row(0.0, 3.0, -2.0),
            row("", "", "", ok="")]          # before engagement: no MPC solve
    res = tv.split(rows)
    assert res["violated"] == {"frames": 2, "at_limit": 2, "theta0_median_deg": pytest.approx(13.0),
                               "theta0_max_deg": pytest.approx(20.0)}
    assert res["met"] == {"frames": 2, "at_limit": 1, "theta0_median_deg": pytest.approx(1.5),
                          "theta0_max_deg": pytest.approx(2.0)}
    text = tv.table(res)
    assert "| terminal constraint violated | 2 | 2 | 13.00 / 20.00 |" in text
    assert "| terminal constraint met | 2 | 1 | 1.50 / 2.00 |" in text


def test_tolerance_and_limit_are_parameters():
    rows = [row(0.5, -11.0, 20.0), row(1e-7, 12.0, 1.0)]
    assert tv.split(rows, tol=1.0)["violated"]["frames"] == 0
    assert tv.split(rows, limit_deg=11.0)["violated"]["at_limit"] == 1
