"""Hostile input, hostile filesystems, dying processes: exit 2 and
one line for bad input, nothing mixed or lost, every case ends quickly."""

from __future__ import annotations

import json
import subprocess
import sys
import threading
from pathlib import Path

import pytest
import yaml

from harness.cli import main
from harness.flight import runner
from harness.runfolder import storage
from harness.scenario.loader import load_scenario

from testpaths import ROOT
SMOKE = ROOT / "scenarios" / "smoke-paper-mpc.yaml"
HEADWIND5 = ROOT / "scenarios" / "headwind5.yaml"


def one_error_line(capsys) -> str:
    err = capsys.readouterr().err
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith("error: ") and "Traceback" not in err, err
    return lines[0]


# ------------------------------------------------------------ run-folder claim


def test_two_runs_into_one_folder_one_loses_before_writing(tmp_path, monkeypatch):
    """Both runs pass every check made before writing, then meet: exactly one may go on.

    The first file write waits until the other run has either reached its own
    first write or failed, so a check-then-create race is forced every time."""
    out = tmp_path / "run"
    arrived, lock = [], threading.Condition()
    real_write = storage.write_text_atomic

    class Stop(Exception):
        pass

    def meeting_write(path, text):
        if Path(path).name != "scenario.yaml":
            return real_write(path, text)
        with lock:
            arrived.append(threading.get_ident())
            lock.notify_all()
            lock.wait_for(lambda: len(arrived) + len(failed) >= 2, timeout=20)
        raise Stop  # no need to fly: the point is who got this far

    monkeypatch.setattr(storage, "write_text_atomic", meeting_write)
    failed, results = [], []
    s = load_scenario(SMOKE)

    def one():
        try:
            runner.execute(s, out, figures=False)
        except Stop:
            results.append("wrote")
        except FileExistsError as exc:
            with lock:
                failed.append(exc)
                lock.notify_all()
            results.append("refused")

    threads = [threading.Thread(target=one) for _ in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join(30)
    assert sorted(results) == ["refused", "wrote"], results
    assert "another run has claimed it" in str(failed[0]) or "not empty" in str(failed[0])


def test_two_real_runs_into_one_folder_do_not_mix(tmp_path):
    out = tmp_path / "run"
    cmd = [sys.executable, "-m", "harness.cli", "run", str(SMOKE), "--out", str(out), "--no-figures",
           "--quiet", "--set", "stop.max_time_s=0.5"]
    procs = [subprocess.Popen(cmd + ["--seed", str(seed)], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                              text=True, cwd=ROOT) for seed in (1, 2)]
    done = [p.communicate(timeout=120) for p in procs]
    codes = sorted(p.returncode for p in procs)
    assert codes == [0, 2], [d[1] for d in done]
    loser_err = next(err for p, (_, err) in zip(procs, done) if p.returncode == 2)
    assert len(loser_err.strip().splitlines()) == 1 and "Traceback" not in loser_err
    summary = json.loads((out / "summary.json").read_text())
    written = yaml.safe_load((out / "scenario.yaml").read_text())
    assert summary["seed"] == written["seed"]
    assert not (out / storage.CLAIM_NAME).exists()


def test_a_claimed_folder_is_refused_with_one_line(tmp_path, capsys):
    out = tmp_path / "run"
    storage.claim_run_dir(out)
    with pytest.raises(FileExistsError, match="another run has claimed it"):
        runner.execute(load_scenario(SMOKE), out, figures=False)
    # the CLI refuses a non-empty folder before loading the plant
    assert main(["run", str(SMOKE), "--out", str(out), "--quiet"]) == 2
    assert "not empty" in one_error_line(capsys)
