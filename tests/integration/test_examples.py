"""The examples in examples/ run as their docstrings say (the stable-baselines3 one excepted:
it needs PyTorch, no dependency of the harness)."""

from __future__ import annotations

import subprocess
import sys

import pytest

from testpaths import ROOT

pytest.importorskip("gymnasium")

CASES = [
    (["fly_step_by_step.py"], "landed after"),
    (["random_agent.py", "--episodes", "1"], "episode 0: return"),
    (["baselines.py", "--out", "{tmp}"], "pd       return"),
]


@pytest.mark.parametrize("args, expected", CASES, ids=[c[0][0] for c in CASES])
def test_an_example_runs(args, expected, tmp_path):
    argv = [a.replace("{tmp}", str(tmp_path / "out")) for a in args]
    done = subprocess.run([sys.executable, str(ROOT / "examples" / argv[0]), *argv[1:]], cwd=tmp_path,
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr[-2000:]
    assert expected in done.stdout


def test_every_example_is_run_here_or_named_as_left_out():
    shipped = {p.name for p in (ROOT / "examples").glob("*.py")}
    assert shipped == {c[0][0] for c in CASES} | {"train_ppo.py"}
