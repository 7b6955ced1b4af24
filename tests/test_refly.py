"""harness.reports.refly: merging re-flown runs into a sweep's summary table."""

from __future__ import annotations

import csv

from harness.reports import refly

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
