"""A write that fails part-way leaves the old file as it was and no temporary
behind (harness/runfolder/storage.py); every run and sweep file goes through it."""

from __future__ import annotations

import os

import pytest

from harness.runfolder import storage


def _listing(folder):
    return sorted(p.name for p in folder.iterdir())


@pytest.fixture
def old(tmp_path):
    p = tmp_path / "summary.json"
    storage.write_text_atomic(p, '{"outcome": "old"}\n')
    return p


@pytest.mark.parametrize("stage", ["write", "fsync", "chmod", "replace"])
@pytest.mark.parametrize("exc", [OSError("disk full"), KeyboardInterrupt()])
def test_failure_part_way_keeps_the_old_file(old, monkeypatch, stage, exc):
    real_fdopen = os.fdopen

    def boom(*a, **k):
        raise exc

    if stage == "write":
        class HalfWriter:
            """Writes the first half, then fails (a full disk, a signal)."""

            def __init__(self, fh):
                self.fh = fh

            def __enter__(self):
                return self

            def __exit__(self, *a):
                self.fh.close()
                return False

            def write(self, data):
                self.fh.write(data[:len(data) // 2])
                self.fh.flush()
                raise exc

            def __getattr__(self, name):
                return getattr(self.fh, name)

        monkeypatch.setattr(os, "fdopen", lambda fd, mode: HalfWriter(real_fdopen(fd, mode)))
    else:
        monkeypatch.setattr(os, stage, boom)
    with pytest.raises(type(exc)):
        storage.write_text_atomic(old, '{"outcome": "new", "frames": 1234}\n')
    monkeypatch.undo()
    assert old.read_text() == '{"outcome": "old"}\n'
    assert _listing(old.parent) == ["summary.json"]          # no temporary left behind


def test_csv_whose_rows_fail_to_format_keeps_the_old_file(tmp_path):
    p = tmp_path / "timeseries.csv"
    storage.write_csv_atomic(p, [{"t": 0.0}])

    class Bad:
        def __str__(self):
            raise ValueError("cannot format")

    with pytest.raises(ValueError):
        storage.write_csv_atomic(p, [{"t": 0.0}, {"t": Bad()}])
    assert p.read_text() == "t\n0.0\n"
    assert _listing(tmp_path) == ["timeseries.csv"]


def test_new_file_appears_whole_or_not_at_all(tmp_path, monkeypatch):
    p = tmp_path / "sub" / "new.csv"

    def boom(*a, **k):
        raise OSError("disk full")

    monkeypatch.setattr(os, "fsync", boom)
    with pytest.raises(OSError):
        storage.write_csv_atomic(p, [{"a": 1}])
    monkeypatch.undo()
    assert not p.exists() and _listing(p.parent) == []
    storage.write_csv_atomic(p, [{"a": 1}])
    assert p.read_text() == "a\n1\n" and _listing(p.parent) == ["new.csv"]
