"""research.window_table: the windowed-vs-full-batch tables from sweep rows."""

from harness.config import PARAM_KEYS
from research import window_table as T


def _row(window, iterations, engage, seed, err, outcome="landed", p99=10.0):
    r = {"estimator.window": str(window), "estimator.iterations": str(iterations),
         "controller.engage_s": str(engage), "seed": str(seed), "status": "ok", "outcome": outcome,
         "frame_ms_p99": str(p99), "stage_ms.estimate.p99": str(p99 / 2)}
    r.update({f"param_error.{k}": str(err) for k in PARAM_KEYS})
    return r


def test_ratios_and_verdicts():
    rows = []
    for seed in range(3):
        rows.append(_row("all", 2, 3.0, seed, 0.10))
        rows.append(_row(100, 3, 3.0, seed, 0.105))        # 1.05 x: within
        rows.append(_row(100, 4, 3.0, seed, 0.12))         # 1.2 x: over
    text = T.table(rows)
    assert "`100:3` against `all:2`: within 10 % on every parameter" in text
    assert "`100:4` against `all:2`: over (or missing) on " + ", ".join(T.KEYS) in text
    assert "**12.0 % (1.20)**" in text and "10.5 % (1.05)" in text
    assert "open loop" not in text                          # no open-loop rows, no section


def test_failed_runs_drop_their_point_from_every_column():
    rows = [_row("all", 2, 1000.0, 0, 0.2), _row(100, 3, 1000.0, 0, 0.2),
            _row("all", 2, 1000.0, 1, 0.01), dict(_row(100, 3, 1000.0, 1, 5.0), status="failed")]
    text = T.table(rows)
    assert "median over the 1 points (of 2)" in text          # seed 1 is out of both columns
    assert "`100:3` against `all:2`: within 10 %" in text


def test_a_configuration_without_results_is_not_within():
    rows = [_row("all", 2, 3.0, 0, 0.1), dict(_row(100, 3, 3.0, 0, 0.1), status="failed")]
    text = T.table(rows)
    assert "within 10 %" not in text and "over (or missing) on" in text


def test_jsbsim_table_pairs_points_across_configurations():
    axes = ["estimator.window", "estimator.iterations", "wind.headwind_mps"]
    rows = []
    for wind, gs in ((0.0, 1.0), (5.0, 0.5)):
        for w, it, outcome in (("all", 2, "landed"), (100, 3, "crash")):
            rows.append({"estimator.window": str(w), "estimator.iterations": str(it),
                         "wind.headwind_mps": str(wind), "outcome": outcome, "gs_error_max_deg": str(gs),
                         "frame_ms_p99": "12.0", "hard_landing": "False"})
    text = T.jsbsim_table(rows, axes)
    assert "| headwind_mps 0.0 | landed, 1.00 deg | crash, 1.00 deg |" in text
    assert "| landings | 2 | 2 | 0 |" in text
    assert "| gs max [deg] | 2 | 0.75 | 0.75 |" in text
    assert T.sweep_axes(["run_id", *axes, "seed", "outcome"]) == axes
