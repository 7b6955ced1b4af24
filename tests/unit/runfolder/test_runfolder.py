"""The run folder type: the one place its files are named, written and read."""

from __future__ import annotations

import json

import pytest

from harness.errors import ScenarioError
from harness.runfolder import folder as runfolder
from harness.runfolder.folder import RunFolder


def test_it_names_only_its_own_files(tmp_path):
    run = RunFolder(tmp_path)
    assert [run.file(n).name for n in runfolder.FILES] == ["scenario.yaml", "timeseries.csv", "timing.csv",
                                                           "summary.json"]
    with pytest.raises(ValueError, match="no file of a run folder"):
        run.file("summary.jsn")


def test_written_files_read_back(tmp_path):
    run = RunFolder(tmp_path / "r")
    claim = run.claim()
    assert run.claimed
    run.write_timeseries([{"t": 0.0, "phase": "open_loop"}, {"t": 0.02, "phase": "open_loop"}])
    run.write_summary(json.dumps({"outcome": "landed"}))
    claim.release()
    assert not run.claimed
    assert run.summary() == {"outcome": "landed"} == run.summary(limit_bytes=1000)
    assert run.columns()["phase"] == ["open_loop", "open_loop"]
    with pytest.raises(ScenarioError, match="more than"):
        run.summary(limit_bytes=5)


@pytest.mark.parametrize("summary, message", [
    (None, "not a finished run folder (summary.json"),
    ("[1, 2]", "not a JSON object"),
    ("{", "not valid JSON"),
    ('{"frames": 3}', "no 'outcome' key"),
])
def test_check_says_in_one_line_why_a_folder_is_no_finished_run(tmp_path, summary, message):
    for name in ("scenario.yaml", "timeseries.csv"):
        (tmp_path / name).write_text("x\n")
    if summary is not None:
        (tmp_path / "summary.json").write_text(summary)
    with pytest.raises(ScenarioError, match=message.replace("(", r"\(")):
        RunFolder(tmp_path).check()
    with pytest.raises(ScenarioError, match="folder not found"):
        RunFolder(tmp_path / "nowhere").check()


def test_a_failed_run_s_mark(tmp_path):
    run = RunFolder(tmp_path)
    assert not run.failed
    run.mark_failed(RuntimeError("boom"))
    assert run.failed and "RuntimeError: boom" in (tmp_path / ".failed").read_text()
