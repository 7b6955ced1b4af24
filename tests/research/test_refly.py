"""research.refly: merging re-flown runs into a sweep's summary table."""

from __future__ import annotations

import csv

from research import refly

HEADER = "run_id,estimator.kind,wind.headwind_mps,outcome,touchdown_x_m,controller_stats.pitch_held,flare\n"


def _sweep(tmp_path):
    d = tmp_path / "sweep"
    (d / "runs" / "p0000-a").mkdir(parents=True)
    (d / "runs" / "p0000-a" / "scenario.yaml").write_text("name: x\n")
    (d / "summary.csv").write_text(HEADER + "p0000-a,quantized,2.5,undershoot,-21.2,,exp_sink\n"
                                   "p0001-b,oracle,2.5,landed,49.0,,exp_sink\n")
    return d


def test_merge_replaces_the_reflown_rows_and_keeps_the_rest(tmp_path):
    d = _sweep(tmp_path)
    new = {"outcome": "landed", "touchdown_x_m": 23.4, "controller_stats": {"pitch_held": 12, "new_counter": 3},
           "flare": None, "final_params": [1, 2]}
    rows = list(csv.DictReader(refly.merge(d, {"p0000-a": new}).splitlines()))
    assert [r["reflown"] for r in rows] == ["1", "0"]
    first, second = rows
    assert (first["outcome"], first["touchdown_x_m"], first["controller_stats.pitch_held"]) == ("landed", "23.4", "12")
    assert first["flare"] == ""                     # None is written empty
    assert (first["controller_stats.new_counter"], second["controller_stats.new_counter"]) == ("3", "")
    assert "final_params" not in first               # lists are not columns
    assert first["wind.headwind_mps"] == "2.5"      # the sampled point's columns are not summary keys
    assert (second["outcome"], second["touchdown_x_m"], second["controller_stats.pitch_held"]) == ("landed", "49.0", "")


def test_main_refuses_unknown_run_ids(tmp_path, capsys):
    d = _sweep(tmp_path)
    assert refly.main([str(d), str(tmp_path / "out"), "p0009-zz"]) == 2
    assert "p0009-zz" in capsys.readouterr().err
    assert refly.main([str(d), str(tmp_path / "out")]) == 2
    assert not (tmp_path / "out").exists()
    # run ids after the options, as in the usage line
    assert refly.main([str(d), str(tmp_path / "out"), "--set", "a.b=1", "--workers", "2", "p0009-zz"]) == 2
    assert "p0009-zz" in capsys.readouterr().err


def test_a_run_is_flown_again_from_its_scenario_with_the_overrides(tmp_path):
    """End to end on the linear plant (a 0.3 s flight): the re-flown run has the override,
    the merged table its outcome, refly.json the ids."""
    import harness

    d = tmp_path / "sweep"
    harness.run(harness.load_scenario("linear-headwind5", ["stop.max_time_s=0.3"]),
                d / "runs" / "p0000-a", figures=False)
    (d / "summary.csv").write_text("run_id,outcome,stop.max_time_s\np0000-a,timeout,0.3\n")
    out = tmp_path / "out"
    assert refly.main([str(d), str(out), "p0000-a", "--set", "stop.max_time_s=0.2"]) == 0
    again = harness.open_run(out / "runs" / "p0000-a")
    assert again.summary["t_end_s"] <= 0.2 + 1e-9 < harness.open_run(d / "runs" / "p0000-a").summary["t_end_s"]
    rows = list(csv.DictReader((out / "summary.csv").read_text().splitlines()))
    assert rows[0]["reflown"] == "1" and rows[0]["outcome"] == "timeout"
    assert '"reflown": [\n  "p0000-a"\n ]' in (out / "refly.json").read_text()
    # into the same folder again: the run folder exists, the run fails, the old summary is not read
    assert refly.main([str(d), str(out), "p0000-a", "--set", "stop.max_time_s=0.1"]) == 1
    assert '"failed": [\n  "p0000-a"\n ]' in (out / "refly.json").read_text()
    rows = list(csv.DictReader((out / "summary.csv").read_text().splitlines()))
    assert rows[0]["reflown"] == "0"


def _ts(path, elevators):
    path.mkdir(parents=True, exist_ok=True)
    lines = ["t,phase,elevator_deg"] + [f"{0.02 * i:.2f},{'mpc' if i else 'open_loop'},{e}" for i, e in enumerate(elevators)]
    (path / "timeseries.csv").write_text("\n".join(lines) + "\n")


def test_compare_counts_flyable_runs_and_the_elevator_from_the_run_folders(tmp_path):
    """Two points: the reference lands at wind 2.5 only, so the 5.0 runs are not flyable; the
    rates, the changed runs and the elevator's total variation (|steps| over the MPC frames
    per second) come from the tables and the timeseries."""
    d = tmp_path / "sweep"
    d.mkdir()
    (d / "summary.csv").write_text(
        "run_id,estimator.kind,wind.headwind_mps,outcome,touchdown_x_m,touchdown_sink_mps,detected_frames\n"
        "p0000-a,quantized,2.5,undershoot,-21.2,1.4,900\n"
        "p0001-b,oracle,2.5,landed,49.0,0.6,900\n"
        "p0002-c,quantized,5.0,crash,-3.0,5.1,900\n")
    (d / "reference.csv").write_text("wind.headwind_mps,reference_outcome,reference_x_m,reference_sink_mps\n"
                                     "2.5,landed,60.0,0.5\n5.0,undershoot,-9.0,1.0\n")
    _ts(d / "runs" / "p0000-a", [0, 1, -1, 1, -1])          # MPC frames 1, -1, 1, -1: 6 deg over 4 frames
    _ts(d / "runs" / "p0002-c", [0, 0, 0])
    out = tmp_path / "out"
    _ts(out / "runs" / "p0000-a", [0, 1, 1, 2, 2])          # 1 deg over 4 frames
    _ts(out / "runs" / "p0002-c", [0, 0, 0])
    summaries = {"p0000-a": {"outcome": "landed", "touchdown_x_m": 12.5, "touchdown_sink_mps": 0.7,
                             "detected_frames": 900},
                 "p0002-c": {"outcome": "landed", "detected_frames": 900}}
    refly._write(d, out, ["p0000-a", "p0002-c"], ["controller.kalman_theta_noise_deg=0.05"], summaries)
    md = (out / "report.md").read_text()
    assert "2 of the 2 chosen runs re-flown;" in md
    q = next(line for line in md.splitlines() if line.startswith("| quantized |"))
    # flyable: p0000-a only (p0002-c's point does not reach); TV 6/(4*0.02) = 75, 1/(4*0.02) = 12.5
    assert q == ("| quantized | 0/1 = 0.00 [0.00, 0.79] | 1/1 = 1.00 [0.21, 1.00] | 0/1 = 0.00 [0.00, 0.79] "
                 "| 1/1 = 1.00 [0.21, 1.00] | 75.0 / 12.5 |")
    assert "| p0000-a | quantized | undershoot | landed | 0.70 | 12.50 | 75.0 / 12.5 |" in md
    assert "p0002-c" not in md                                # not flyable
    o = next(line for line in md.splitlines() if line.startswith("| oracle |"))
    assert o.startswith("| oracle | 1/1 = 1.00 [0.21, 1.00] | 1/1 = 1.00 [0.21, 1.00] | – | – | - |")


def test_report_mode_rebuilds_the_tables_from_the_run_folders_in_out(tmp_path, capsys):
    d = tmp_path / "sweep"
    (d / "runs" / "p0000-a").mkdir(parents=True)
    (d / "runs" / "p0000-a" / "scenario.yaml").write_text("name: x\n")
    (d / "summary.csv").write_text("run_id,estimator.kind,outcome,detected_frames\np0000-a,quantized,timeout,9\n"
                                   "p0001-b,quantized,timeout,9\n")
    out = tmp_path / "out"
    (out / "runs" / "p0000-a").mkdir(parents=True)
    (out / "runs" / "p0000-a" / "summary.json").write_text('{"outcome": "landed", "detected_frames": 9}')
    assert refly.main([str(d), str(out), "p0000-a", "p0001-b", "--report", "--set", "a.b=1"]) == 0
    assert "1 of 2 runs" in capsys.readouterr().out
    meta = (out / "refly.json").read_text()
    assert '"failed": [\n  "p0001-b"\n ]' in meta and '"a.b=1"' in meta
    assert "1 of the 2 chosen runs re-flown (1 not: failed or not flown)" in (out / "report.md").read_text()
    rows = list(csv.DictReader((out / "summary.csv").read_text().splitlines()))
    assert [(r["outcome"], r["reflown"]) for r in rows] == [("landed", "1"), ("timeout", "0")]
