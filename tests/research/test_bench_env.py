"""The environment's benchmark (scripts/bench_env.py) runs and writes what it reports."""

from __future__ import annotations

import json

import pytest

pytest.importorskip("gymnasium")

from research.bench_env import main  # noqa: E402

FAST = ["controller.engage_s=0.6", "estimator.start_s=0.2", "stop.max_time_s=2"]


def test_bench_env_writes_ratios_and_the_vector_run(tmp_path, capsys):
    out = tmp_path / "bench_env.json"
    args = ["--modes", "intervals", "--repeats", "1", "--vector", "2", "--out", str(out)]
    for item in FAST:
        args += ["--set", item]
    assert main(args) == 0
    result = json.loads(out.read_text())
    mode = result["modes"]["intervals"]
    assert mode["env"]["frames"] == mode["batch"]["frames"]        # the same flight, both ways
    assert mode["env"]["ratio_to_batch"] > 0 and mode["env"]["steps"] > 0
    assert result["vector"]["envs"] == 2 and len(result["vector"]["outcomes"]) == 2
    assert "ratio" in capsys.readouterr().out
