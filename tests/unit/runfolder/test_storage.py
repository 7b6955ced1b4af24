"""Atomic, deterministic result files."""

import os
import stat

import numpy as np

from harness.runfolder.storage import format_value, read_csv, write_csv_atomic, write_text_atomic


def test_numbers_round_trip_and_numpy_scalars_print_plainly(tmp_path):
    rows = [{"a": 0.1, "b": np.float64(1 / 3), "c": np.int64(7), "d": float("nan"), "e": "x"}]
    p = tmp_path / "t.csv"
    write_csv_atomic(p, rows)
    text = p.read_text()
    assert "np." not in text
    cols = read_csv(p)
    assert cols["a"] == [0.1] and cols["b"] == [1 / 3] and cols["c"] == [7.0] and cols["e"] == ["x"]
    assert format_value(np.float32(0.5)) == "0.5"


def test_atomic_write_leaves_no_temporary_and_is_readable(tmp_path):
    p = tmp_path / "s.json"
    write_text_atomic(p, "{}\n")
    assert p.read_text() == "{}\n"
    assert [f.name for f in tmp_path.iterdir()] == ["s.json"]
    assert stat.S_IMODE(os.stat(p).st_mode) == 0o644
