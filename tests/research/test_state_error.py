"""research.state_error on constructed timeseries, against the errors computed by hand."""

from __future__ import annotations

import math

import pytest

from research import state_error

DEG = math.pi / 180.0
COLS = "t,phase,y1_est,y2_est,y1cg_lo,y1cg_hi,theta_lo,theta_hi,theta_p_rad,theta_rad"


def _run(path, rows):
    path.mkdir(parents=True)
    (path / "timeseries.csv").write_text(COLS + "\n" + "\n".join(",".join(map(str, r)) for r in rows) + "\n")
    return path


def test_errors_of_the_estimate_and_of_the_centres(tmp_path):
    # truth theta_p 0.01, theta 0.02 (so y1 = -0.01); the estimate is off by +-e in theta
    # (and y1 by -+e, theta_p exact); the centres are off by c in theta and 0 in y1
    e, c = 0.002, 0.0005
    rows = [(0.0, "estimating", 0, 0, -0.011, -0.009, 0.019, 0.021, 0.01, 0.02)]     # not an MPC frame
    for sign in (1, -1):
        rows.append((0.02, "mpc", -0.01 - sign * e, 0.02 + sign * e, -0.011, -0.009,
                     0.019 + c, 0.021 + c, 0.01, 0.02))
    rows.append((0.06, "mpc", "", "", "nan", "nan", "nan", "nan", 0.01, 0.02))      # not detected
    r = state_error.run_errors(_run(tmp_path / "a", rows))
    assert r["frames"] == 2
    assert r["tp_est"] == pytest.approx(0.0, abs=1e-12)
    assert r["th_est"] == pytest.approx(e / DEG, rel=1e-9)
    assert r["tp_centre"] == pytest.approx(c / DEG, rel=1e-9) and r["th_centre"] == pytest.approx(c / DEG, rel=1e-9)
    md = state_error.table([tmp_path / "a"])
    assert "| a | 2 | 0.000 / 0.029 | 0.00 | 0.115 / 0.029 | 4.00 |" in md
    assert "1 runs; estimate over centre, theta_p: median 0.00" in md


def test_runs_without_mpc_frames_are_left_out(tmp_path):
    d = _run(tmp_path / "b", [(0.0, "estimating", 0, 0, 0, 0, 0, 0, 0, 0)])
    assert state_error.run_errors(d) is None
    assert "runs;" not in state_error.table([d])
