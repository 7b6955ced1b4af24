"""research.landing_goals: headwind5's landing goals read from runs, and the
report's before-and-after section built on it."""

import numpy as np
import pytest

from harness.runfolder.figures import RunData, figure_landing
from harness.scenario.loader import load_scenario
from research import landing_goals as lg
from research import make_report

PERIOD_S = 0.02


def _run(elevator, phases, label="run", **summary):
    s = load_scenario("headwind5")
    n = len(elevator)
    t = np.arange(n) * PERIOD_S
    cols = {"t": t, "phase": np.array(phases, dtype=object), "elevator_deg": np.asarray(elevator, float),
            "px_m": np.linspace(-100.0, 40.0, n), "pz_m": np.linspace(11.0, 1.2, n),
            "theta_rad": np.full(n, 0.1), "vz_mps": np.full(n, -2.0)}
    base = {"outcome": "landed", "first_contact": "main", "touchdown_sink_mps": 0.4, "touchdown_pitch_deg": 8.0,
            "touchdown_x_m": 40.0, "gs_error_max_deg": 0.3, "height_error_at_disengage_m": -0.1,
            "x_at_disengage_m": -60.0, "interval_violations": 0, "frame_ms_p50": 2.0, "frame_ms_p99": 9.0,
            "frame_cost_ratio_p99": 5.0, "engage_t_s": 0.02, "disengage_t_s": 0.1}
    base.update(summary)
    return RunData(label, cols, base, s, "C0")


def test_total_variation_and_limit_stretch_against_a_hand_count():
    el = np.array([0.0, 12.0, 12.0, -3.0, 12.0, 12.0, 12.0, 11.995, 5.0])
    assert lg.elevator_tv_deg(el) == pytest.approx(12 + 0 + 15 + 15 + 0 + 0 + 0.005 + 6.995)
    # 11.995 is within the 0.01-deg tolerance of the limit: 4 frames in a row at +12
    assert lg.longest_at_limit_frames(el, 12.0) == 4
    assert lg.longest_at_limit_frames(-el, 12.0) == 4
    assert lg.longest_at_limit_frames(el, 12.0, tol_deg=0.001) == 3
    assert lg.longest_at_limit_frames(np.array([11.0, -11.9]), 12.0) == 0
    assert lg.elevator_tv_deg(np.array([3.0])) == 0.0
    # a jump from one limit to the other is not a hold
    assert lg.longest_at_limit_frames(np.array([12.0, 12.0, -12.0, -12.0, -12.0, 12.0]), 12.0) == 3


def test_metrics_count_only_the_mpc_frames():
    # the open-loop and flare frames' swings do not count
    el = [12.0, -12.0, 1.0, 2.0, 0.0, -12.0, 12.0]
    phases = ["open_loop", "open_loop", "mpc", "mpc", "mpc", "flare", "flare"]
    m = lg.metrics(_run(el, phases))
    assert m["tv_deg"] == pytest.approx(3.0)
    assert m["limit_hold_s"] == 0.0
    assert m["outcome"] == "landed, main"
    assert m["frame_ms"] == (2.0, 9.0)


def test_limit_hold_is_frames_times_the_period():
    el = [0.0] + [-12.0] * 11 + [0.0]
    m = lg.metrics(_run(el, ["mpc"] * len(el)))
    assert m["limit_hold_s"] == pytest.approx(11 * PERIOD_S)


def test_goal_table_marks_each_missed_goal():
    good = _run([0.0, 1.0, 0.5], ["mpc"] * 3)
    bad = _run([0.0] + [12.0] * 15 + [-12.0] * 5, ["mpc"] * 21, outcome="hard_landing",
               touchdown_sink_mps=3.6, touchdown_pitch_deg=-1.0, touchdown_x_m=-5.0, gs_error_max_deg=0.99,
               height_error_at_disengage_m=0.6, interval_violations=2)
    none = _run([0.0, 0.0], ["mpc"] * 2, outcome="crash", first_contact=None, touchdown_sink_mps=None,
                touchdown_pitch_deg=None, touchdown_x_m=None, height_error_at_disengage_m=None)
    text, missed = lg.goal_table(["good", "bad", "none"], [good, bad, none])
    n_goals = sum(g.met is not None for g in lg.GOALS)
    assert n_goals == 9
    # bad: outcome, sink, pitch, x, theta_p, height, TV (12 + 24 = 36: met), limit (0.3 s), violations
    assert missed == [0, 8, 5]
    rows = {line.split(" | ")[0].lstrip("| "): line for line in text.splitlines()}
    assert "hard_landing, main (missed)" in rows["outcome, first contact"]
    assert rows["sink at first contact [m/s]"].startswith("| sink at first contact [m/s] | 0.40 | 3.60 (missed) |")
    assert "0.30 (missed)" in rows["longest stretch at the elevator limit under the MPC [s]"]
    assert "crash, no contact (missed)" in rows["outcome, first contact"]
    assert rows["goals met"] == f"| goals met | {n_goals} of {n_goals} | 1 of {n_goals} | 4 of {n_goals} | |"


def test_tv_goal_is_a_quarter_of_the_issues_438_deg():
    steps = [0.0, 10.0] * 6      # 11 changes of 10 deg: 110 > 109.5
    assert lg.metrics(_run(steps, ["mpc"] * len(steps)))["tv_deg"] == pytest.approx(110.0)
    _, missed = lg.goal_table(["a"], [_run(steps, ["mpc"] * len(steps))])
    assert missed == [1]
    _, missed = lg.goal_table(["a"], [_run(steps[:-1], ["mpc"] * (len(steps) - 1))])
    assert missed == [0]


def test_figure_is_written_at_its_size(tmp_path):
    from matplotlib.image import imread

    runs = [_run([0.0, 1.0, 2.0, 1.0], ["mpc", "mpc", "flare", "flare"], label=f"r{i}") for i in range(2)]
    runs[1].color = "C1"
    runs[1].summary["touchdown_x_m"] = None
    path = figure_landing(runs, tmp_path / "landing.png", "two runs")
    assert imread(path).shape[:2] == (900, 1600)


def test_landing_section_tables_every_run_and_names_a_failed_one(tmp_path, monkeypatch):
    from types import SimpleNamespace

    from harness.runfolder import figures as artifacts

    made = {}

    def fake_run(label, scenario_path, extra=(), video=False):
        if label == "headwind5-paper":
            return None                       # the run failed
        made[label] = scenario_path.name
        return tmp_path / "runs" / label

    for label in ("headwind5-paper-mpc", "headwind5"):
        (tmp_path / "runs" / label).mkdir(parents=True)
        (tmp_path / "runs" / label / "summary.json").write_text("{}")
    loaded = {"headwind5-paper-mpc": _run([0.0, 12.0], ["mpc"] * 2, outcome="hard_landing", touchdown_sink_mps=3.6),
              "headwind5": _run([0.0, 1.0], ["mpc"] * 2)}
    monkeypatch.setattr(artifacts, "load_run", lambda d: loaded[d.name])
    runs = SimpleNamespace(root=tmp_path / "runs", run=fake_run)
    lines = make_report.landing_section(runs, tmp_path)
    # section 2's headwind5 run is read, not flown again
    assert made == {"headwind5-paper-mpc": "headwind5-paper-mpc.yaml"}
    header = next(line for line in lines if line.startswith("| metric |"))
    assert header == ("| metric | before: the paper's MPC | after: landing MPC and flare | goal |")
    assert "**paper mode: the run failed** (see Failures above)." in lines
    assert any(line.startswith("| sink at first contact [m/s] | 3.60 (missed) | 0.40 |") for line in lines)
    assert (tmp_path / "landing_comparison.png").is_file()
    assert "![headwind5 before and after](report/landing_comparison.png)" in lines


def test_skip_sweeps_keeps_and_links_the_previous_reports_sweeps(tmp_path):
    report = tmp_path / "report"
    (report / "sweeps" / "envelope" / "sub").mkdir(parents=True)
    (report / "sweeps" / "envelope" / "report.md").write_text("x")
    (report / "sweeps" / "envelope" / "sub" / "report.md").write_text("y")
    (report / "sweeps" / "bare").mkdir()
    (report / "old.png").write_text("old")
    (report / make_report.MARKER).write_text("")
    lines = make_report.kept_sweeps_lines(report / "sweeps")
    assert lines[2].startswith("Not re-flown (`--skip-sweeps`). The previous report's sweep folders are kept")
    assert "- `bare`" in lines
    assert ("- `envelope`: [envelope/report.md](report/sweeps/envelope/report.md), "
            "[envelope/sub/report.md](report/sweeps/envelope/sub/report.md)") in lines
    staging = tmp_path / "staging"
    staging.mkdir()
    (staging / "new.png").write_text("new")
    make_report.swap_in(staging, report, keep=("sweeps",))
    assert (report / "sweeps" / "envelope" / "sub" / "report.md").read_text() == "y"
    assert (report / "new.png").is_file() and not (report / "old.png").exists()
    assert not staging.exists()
    assert make_report.kept_sweeps_lines(None) == ["## Sweeps", "", "Not re-flown (`--skip-sweeps`).", ""]


def test_without_keep_the_old_sweeps_go(tmp_path):
    report = tmp_path / "report"
    (report / "sweeps" / "a").mkdir(parents=True)
    (report / make_report.MARKER).write_text("")
    staging = tmp_path / "staging"
    staging.mkdir()
    make_report.swap_in(staging, report)
    assert not (report / "sweeps").exists()


def test_the_landing_section_follows_the_headwind5_run_it_reads():
    names = [f.__name__ for f in make_report.SECTIONS]
    assert names.index("landing_section") == names.index("jsbsim_section") + 1


def test_the_report_s_provenance_names_commit_libraries_machine_and_time():
    text = make_report.provenance_text(["--skip-sweeps"], 123.4, True)
    keys = [line.split(":", 1)[0] for line in text.splitlines()]
    assert keys[:6] == ["command", "commit", "harness", "python", "machine", "clarabel"]
    assert "wall time: 123 s" in text and "kept from the previous report" in text
    assert "flown by this report" in make_report.provenance_text([], 1.0, False)
