"""The per-frame cost benchmark's bookkeeping (research/bench.py); never a timing."""

from __future__ import annotations

import json

import numpy as np
import pytest

from harness.control.mpc import MPC, MPCSettings
from harness.config import ModelParams
from harness.flight import metrics
from harness.flight.runner import fly_scenario
from harness.scenario.loader import load_scenario
from research import bench


def _frame(**stages):
    return [stages.get(k, 0.0) for k in bench.STAGES]


def test_each_frame_comes_whole_from_its_fastest_repeat():
    # frame 0: repeat 1 has the least compute (physics does not count); frame 1: repeat 0
    r0 = np.array([_frame(render=2.0, estimate=5.0, physics=0.1), _frame(render=1.0, estimate=1.0, a_step=0.7)])
    r1 = np.array([_frame(render=1.0, estimate=4.0, physics=9.0), _frame(render=1.0, estimate=3.0)])
    best = bench.fastest_frames([r0, r1])
    np.testing.assert_array_equal(best, np.array([r1[0], r0[1]]))
    cols = bench.timing_columns(best)
    assert set(cols) == set(bench.STAGES)
    assert metrics.stage_sum(cols, metrics.COMPUTE_STAGES, 2).tolist() == [5.0, 2.0]


def test_far_starts_engage_the_controller_500_m_out():
    s = load_scenario("headwind5")
    assert bench.case_overrides(s, 250.0) == ["start.distance_m=250", "stop.max_time_s=100"]
    assert bench.case_overrides(s, 500.0) == ["start.distance_m=500", "stop.max_time_s=100"]
    far = bench.case_overrides(s, 1500.0)
    assert far[:2] == ["start.distance_m=1500", "stop.max_time_s=100"]
    assert far[2] == f"controller.engage_s={3.0 + 1000.0 / 31.0:.1f}"


@pytest.mark.parametrize("terminal", ["soft", "hard"])
def test_osqp_form_is_the_problem_clarabel_gets(terminal):
    p = ModelParams(t_f=8.1, C_v_to_v=1.45, C_v_to_q=13.7, C_theta_to_v=1.74, theta_0=0.037,
                    C_theta_to_q=-16.8, C_q_to_q=-3.94, C_de_to_q=-9.26, delta_0=0.0246, C_w=719.0)
    m = MPC(MPCSettings(terminal=terminal), 0.02, 12.0)
    n = m.horizon_at(150, p.t_f)
    G, h = m.terminal_rows(p, 150, np.array([0.01, 0.002, 0.011, 0.001]), 0.01, n)
    P, q, rows = m.qp_problem(n, G, h, 0.01)
    Ps, qs, A, lo, up, scale = bench._osqp_data(P, q, rows)
    n_eq = 5 if terminal == "hard" else 0
    np.testing.assert_array_equal(lo[:n_eq], up[:n_eq])             # the terminal equalities
    assert np.all(np.isneginf(lo[n_eq:])) and np.all(np.isfinite(up))
    # the inputs scaled by the elevator limit, as the harness's solve sees them
    assert A.shape == (up.size, qs.size) and Ps.shape == (qs.size, qs.size)
    assert scale[:n].tolist() == [m.limit_rad] * n


def test_recorded_mpc_inputs_replay_the_runs_commands():
    s = load_scenario("smoke-paper-mpc", ["stop.max_time_s=3.4"])
    rec = bench.MPCInputs(s.controller.settings.state_lag_frames)
    fly_scenario(s, observers=[rec])
    assert len(rec.calls) >= 15
    mpc = MPC(s.controller.settings, s.frame_period_s, s.controller.elevator_limit_deg)
    for k, params, theta_p, theta, u_prev, elevator_deg in rec.calls:
        res = mpc.step(k, params, theta_p, theta, u_prev)
        assert res.ok and res.elevator_deg == elevator_deg, k


def _fake_run(wall_s, scale):
    from types import SimpleNamespace

    rows = [{"phase": p, "x": i} for i, p in enumerate(["open_loop", "estimating", "mpc", "mpc"])]
    timings = [{"render": 1e-3 * scale, "detect": 1e-3, "measure": 1e-3, "estimate": (i + 1) * 1e-3,
                "control": 0.0} for i in range(4)]
    return SimpleNamespace(rows=rows, timings=timings, summary={"outcome": "landed", "wall_s": wall_s})


def test_a_case_is_repeated_unless_its_first_run_is_too_long(monkeypatch):
    runs = iter([_fake_run(1.0, 2.0), _fake_run(1.0, 1.0), _fake_run(1.0, 3.0)])
    monkeypatch.setattr(bench, "fly_scenario", lambda s: next(runs))
    res = bench.bench_one("smoke-paper-mpc", [], repeats=3, once_after_s=10.0)
    assert res["repeats"] == 3 and len(res["ratio_per_repeat"]) == 3
    # the fastest repeat on every frame is the second (render 1 ms): on the estimating and MPC
    # frames compute 5, 6, 7 ms over an image pipeline of 3 ms
    assert res["frame_cost_ratio_p99"] == pytest.approx((6.0 + 0.98 * 1.0) / 3.0, rel=1e-9)
    assert res["ratio_spread"] == pytest.approx(max(res["ratio_per_repeat"]) / min(res["ratio_per_repeat"]) - 1)
    monkeypatch.setattr(bench, "fly_scenario", lambda s: _fake_run(500.0, 1.0))
    assert bench.bench_one("smoke-paper-mpc", [], repeats=3, once_after_s=120.0)["repeats"] == 1


def test_a_paced_bench_paces_every_flight_and_records_its_deadlines(monkeypatch):
    calls = []

    def paced(s, realtime=False):
        calls.append(realtime)
        run = _fake_run(1.0, 1.0)
        run.summary.update(realtime={"frames": 4, "deadline_misses": len(calls), "worst_late_ms": 0.5,
                                     "frame_period_ms": 20.0, "missed_frames": [3]},
                           estimator_updates={"late": 0}, controller_plans={"late": 2 * len(calls)})
        return run

    monkeypatch.setattr(bench, "fly_scenario", paced)
    res = bench.bench_one("smoke-paper-mpc", [], repeats=2, realtime=True)
    assert calls == [True, True]
    assert [r["deadline_misses"] for r in res["realtime_per_repeat"]] == [1, 2]
    assert [r["plans_late"] for r in res["realtime_per_repeat"]] == [2, 4]
    assert all("missed_frames" not in r for r in res["realtime_per_repeat"])
    assert len(res["control_path_ratio_per_repeat"]) == 2


def test_repeats_that_differ_are_refused(monkeypatch):
    a, b = _fake_run(1.0, 1.0), _fake_run(1.0, 1.0)
    b.rows[1]["x"] = 99
    runs = iter([a, b])
    monkeypatch.setattr(bench, "fly_scenario", lambda s: next(runs))
    with pytest.raises(RuntimeError, match="not deterministic"):
        bench.bench_one("smoke-paper-mpc", [], repeats=2)


def test_markdown_table_has_a_row_per_case_and_the_flatness():
    stage = {"p50": 1.0, "p99": 2.0, "max": 3.0}
    case = {"frames": 400, "active_frames": 250, "outcome": "landed", "frame_cost_ratio_p99": 11.04,
            "ratio_per_repeat": [11.04, 12.5], "stages_ms": {k: stage for k in ("image_pipeline", "total_compute",
                                                                                "estimate", "control")}}
    result = {"configs": {"100:3": {"by_distance": {"250": case, "500": case}, "ratio_largest_over_smallest": 1.0}}}
    lines = bench.markdown_table(result).splitlines()
    assert len(lines) == 2 + 2 + 1
    assert lines[2].startswith("| `100:3` | 250 m | 400 (250) | landed | **11.0** (11.0, 12.5) | 1.00 |")
    assert lines[-1].startswith("| `100:3` | largest / smallest | | | 1.00 |")


def test_the_osqp_comparison_refuses_a_controller_it_does_not_replay():
    """It replays the paper's MPC; the default headwind5 flies the landing MPC."""
    with pytest.raises(ValueError, match="controller.kind is 'landing_mpc'"):
        bench.mpc_qp_bench("headwind5", [])


def test_the_recording_landing_mpc_flies_the_same_run_and_keeps_its_qps():
    """The landing QP comparison's recording plug-in: the same timeseries as the shipped
    controller, and one recorded QP per solved plan whose replay by qp.solve_qp is the run's."""
    from harness.control import qp

    over = ["stop.max_time_s=4.5", "controller.formulation=condensed", "controller.move_block_frames=10",
            "controller.soft_row_frames=3"]
    plain = fly_scenario(load_scenario("headwind5", over))
    bench.RecordingLandingMPC.problems = []
    rec = fly_scenario(bench.recording_scenario("headwind5", over))
    recorded, bench.RecordingLandingMPC.problems = bench.RecordingLandingMPC.problems, []
    # NaN-aware: every column of every frame, as text
    assert json.dumps(rec.rows, sort_keys=True, default=repr) == json.dumps(plain.rows, sort_keys=True, default=repr)
    solved = rec.summary["controller_stats"]["solved"]
    assert solved >= 20 and len(recorded) == solved + rec.summary["controller_stats"]["solver_failures"]
    P, q, rows, res = recorded[-1]
    again_res = qp.solve_qp(P, q, **rows)
    assert res.ok and np.array_equal(again_res.x, res.x)
    assert q.size < 150                  # the blocked, condensed QP (the sparse one has about 800)


def test_the_landing_qp_comparison_refuses_another_controller():
    with pytest.raises(ValueError, match="controller.kind is 'paper_mpc'"):
        bench.landing_qp_bench("headwind5-paper-mpc", [])


def test_the_recording_scenario_keeps_every_setting_whatever_its_value():
    """Settings are set again as values, not text: 1e-05 (which YAML would read as a string)
    and a setting of the scenario file both reach the recording controller."""
    s = bench.recording_scenario("headwind5-realtime", ["controller.fov_min_tgo_s=0.00001"])
    assert s.controller.kind == "research.bench:RecordingLandingMPC"
    assert s.controller.settings.fov_min_tgo_s == 1e-05
    assert s.controller.settings.move_block_frames == 10 and s.controller.settings.formulation == "condensed"


class _Res:
    def __init__(self, solve_time_s, x=(0.0,)):
        self.solve_time_s, self.ok, self.x = solve_time_s, True, np.array(x)


class _Frame:
    def __init__(self, phase, **timing_s):
        self.phase, self.timing_s = phase, timing_s


def _observed(frames):
    """A SolverFloor fed ``frames``: (phase, timing_s, plan-QP times recorded during the frame)."""
    problems = []
    floor = bench.SolverFloor(problems)
    for phase, timing, qp_s in frames:
        problems.extend((None, None, None, _Res(t)) for t in qp_s)
        floor.on_frame(_Frame(phase, **timing))
    return floor


def test_the_solver_floor_gives_each_frame_the_plan_qps_solved_during_it():
    floor = _observed([("estimating", {"render": 1.0, "y_qp": 0.5, "estimate": 2.0}, []),
                       ("mpc", {"detect": 2.0, "y_qp": 0.25, "control": 4.0}, [1.0, 0.5]),
                       ("mpc", {"measure": 1.0, "control": 3.0, "physics": 7.0}, [2.0])])
    assert floor.rows == [("estimating", 1.0, 0.5, 0.0, 3.0), ("mpc", 2.0, 0.25, 1.5, 6.0),
                          ("mpc", 1.0, 0.0, 2.0, 4.0)]


def _flight(image_ms, est_ms, mpc_ms, other_ms):
    """A SolverFloor of one open-loop frame (left out) and then MPC frames with these times."""
    frames = [("open_loop", {"render": 0.5}, [])]
    for im, e, m, o in zip(image_ms, est_ms, mpc_ms, other_ms):
        frames.append(("mpc", {"render": im / 2e3, "detect": im / 2e3, "y_qp": e / 1e3,
                               "estimate": (e + o) / 1e3, "control": m / 1e3}, [m / 1e3]))
    return _observed(frames)


def test_the_solver_floor_is_a_lower_bound_of_every_flights_own_over_its_active_frames():
    """p99 over frames of each frame's least (over flights) image + Clarabel time, over the
    largest image p50: at most every flight's own floor (computed here frame by frame)."""
    rng = np.random.default_rng(3)
    n = 40
    flights, times = [], []
    for _ in range(3):
        x = [rng.uniform(lo, hi, n) for lo, hi in ((1, 4), (2, 9), (0, 3), (1, 6))]
        flights.append(_flight(*x))
        times.append(x)
    image, est, mpc, other = (np.array([x[i] for x in times]) for i in range(4))   # (flights, n)
    floor, compute = image + est + mpc, image + est + mpc + other
    own = [np.percentile(floor[i], 99) / np.median(image[i]) for i in range(3)]
    own_run = [np.percentile(compute[i], 99) / np.median(image[i]) for i in range(3)]
    p50 = max(np.median(image[i]) for i in range(3))
    f = bench.solver_floor(flights)
    assert f["frames"] == n and f["flights"] == 3 and f["image_pipeline_p50_ms"] == pytest.approx(p50, rel=1e-12)
    assert f["floor_ratio_per_flight"] == pytest.approx(own, rel=1e-12)
    assert f["run_ratio_per_flight"] == pytest.approx(own_run, rel=1e-12)
    assert f["floor_ratio_p99"] == pytest.approx(np.percentile(floor.min(axis=0), 99) / p50, rel=1e-12)
    assert f["run_ratio_p99"] == pytest.approx(np.percentile(compute.min(axis=0), 99) / p50, rel=1e-12)
    assert f["floor_ratio_p99"] < min(own) and f["run_ratio_p99"] < min(own_run)
    assert f["estimator_clarabel_ms"]["p50"] == pytest.approx(np.median(est.min(axis=0)), rel=1e-12)
    assert f["mpc_clarabel_ms"]["max"] == pytest.approx(mpc.min(axis=0).max(), rel=1e-12)
    share = (est.min(axis=0) + mpc.min(axis=0)) / compute.min(axis=0)
    assert f["clarabel_share_of_compute_p50"] == pytest.approx(np.median(share), rel=1e-12)
    assert bench.solver_floor([]) == {"frames": 0}
    with pytest.raises(ValueError, match="flights of \\[41, 3\\] frames"):
        bench.solver_floor([flights[0], _flight([1.0, 1.0], [1.0, 1.0], [1.0, 1.0], [1.0, 1.0])])
    with pytest.raises(ValueError, match="image pipeline p50s"):
        bench.solver_floor([_flight([0.0], [1.0], [1.0], [1.0])])


def test_config_overrides_name_the_window_and_the_iterations():
    assert bench.config_overrides("100:3") == ["estimator.window=100", "estimator.iterations=3"]
    assert bench.config_overrides("all") == ["estimator.window=all"]


def test_recorded_flights_refuse_no_flight_and_flights_that_differ(monkeypatch):
    with pytest.raises(ValueError, match="at least one flight"):
        bench.recorded_flights("headwind5", [], repeats=0)
    for second in ([1.0, 2.0], [1.5]):          # one more QP; the same QPs, another plan
        flights = iter([[1.0], second])

        def fake_fly(s, observers=()):
            for x in next(flights):
                bench.RecordingLandingMPC.problems.append((None, None, None, _Res(1e-3, (x,))))
            observers[0].on_frame(_Frame("mpc", render=1e-3))

        monkeypatch.setattr(bench, "fly_scenario", fake_fly)
        with pytest.raises(RuntimeError, match="recording flights differ"):
            bench.recorded_flights("headwind5", [], repeats=2)
        assert bench.RecordingLandingMPC.problems == []
    flights = iter([[1.0], [1.0]])
    _, recorded, f = bench.recorded_flights("headwind5", [], repeats=2)
    assert len(recorded) == 1 and f["flights"] == 2


def test_the_printed_floor_shows_each_flights_own_and_the_bound(capsys):
    f = bench.solver_floor([_flight([2.0, 3.0], [4.0, 1.0], [1.0, 1.0], [2.0, 2.0]),
                            _flight([2.5, 2.5], [1.0, 4.0], [1.0, 2.0], [1.0, 3.0])])
    bench.print_floor(f)
    out = capsys.readouterr().out
    lo, hi = sorted(f["floor_ratio_per_flight"])
    assert f"each flight's own {lo:.2f}-{hi:.2f} (bound over the flights {f['floor_ratio_p99']:.2f};" in out
    bench.print_floor({"frames": 0})
    assert capsys.readouterr().out == ""


def test_the_solver_floor_of_a_real_flight_is_below_its_own_ratio():
    """Two recording flights of headwind5-realtime's first MPC seconds: Clarabel's time of
    both the estimator and the MPC is counted, and dropping the rest lowers the ratio."""
    _, recorded, f = bench.recorded_flights("headwind5-realtime", ["stop.max_time_s=4.5"], repeats=2)
    assert len(recorded) >= 20 and f["flights"] == 2
    assert f["estimator_clarabel_ms"]["p50"] > 0 and f["mpc_clarabel_ms"]["p50"] > 0
    assert 1.0 < f["floor_ratio_p99"] < f["run_ratio_p99"]
    table = bench.floor_table({"solver_floor": {"100:3": {"250": f, "500": {"frames": 0}}}})
    lo, hi = sorted(f["floor_ratio_per_flight"])
    row = table.split("\n")[2].split(" | ")
    assert table.count("\n") == 4 and row[6] == f"**{lo:.2f}-{hi:.2f}**" and row[7] == f"{f['floor_ratio_p99']:.2f}"
    assert all(r.count("|") == 11 for r in table.strip().split("\n"))
