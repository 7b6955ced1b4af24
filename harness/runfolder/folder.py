"""A run folder: the one type that names, reads and writes its files.

A finished run folder holds ``scenario.yaml`` (the resolved scenario: it re-runs the run),
``timeseries.csv`` (one row per frame), ``timing.csv`` (per-frame stage times) and
``summary.json`` (metrics, events, timing, provenance), each written atomically, and the
figures. While a run holds it the folder has a claim file; a run that failed leaves it
marked failed (:mod:`harness.runfolder.storage`).

The module imports nothing heavy at import time (sweep children import it before numpy).
"""

from __future__ import annotations

import json
from pathlib import Path

from harness.runfolder import storage
from harness.scenario.messages import short_path

#: the files of a run folder
SCENARIO = "scenario.yaml"
TIMESERIES = "timeseries.csv"
TIMING = "timing.csv"
SUMMARY = "summary.json"
#: what a finished run of the harness's runner holds
FILES = (SCENARIO, TIMESERIES, TIMING, SUMMARY)
#: what reading a run back (``compare``, ``open_run``) needs
READ_FILES = (SUMMARY, TIMESERIES, SCENARIO)


class RunFolder:
    """The run folder at ``path``.

    Parameters
    ----------
    path : str or Path
    """

    def __init__(self, path):
        self.path = Path(path)

    def __repr__(self) -> str:
        return f"RunFolder({str(self.path)!r})"

    def file(self, name: str) -> Path:
        """The path of one of :data:`FILES`."""
        if name not in FILES:
            raise ValueError(f"{name!r} is no file of a run folder (known: {', '.join(FILES)})")
        return self.path / name

    # -- writing (each file atomically)
    def claim(self) -> storage.RunClaim:
        """Claim the folder for one run (see :func:`harness.runfolder.storage.claim_run_dir`)."""
        return storage.claim_run_dir(self.path)

    def write_scenario(self, text: str) -> None:
        storage.write_text_atomic(self.file(SCENARIO), text)

    def write_timeseries(self, rows) -> None:
        storage.write_csv_atomic(self.file(TIMESERIES), rows)

    def write_timing(self, rows) -> None:
        storage.write_csv_atomic(self.file(TIMING), rows)

    def write_summary(self, text: str) -> None:
        storage.write_text_atomic(self.file(SUMMARY), text)

    def mark_failed(self, exc: BaseException) -> None:
        storage.mark_failed(self.path, exc)

    @property
    def failed(self) -> bool:
        return storage.is_failed(self.path)

    @property
    def claimed(self) -> bool:
        """A run holds the folder, or one that was killed left its claim behind."""
        import os

        return os.path.lexists(self.path / storage.CLAIM_NAME)

    # -- reading
    def summary(self, limit_bytes: int | None = None) -> dict:
        """``summary.json`` as a mapping (``limit_bytes``: refuse a larger file)."""
        if limit_bytes is None:
            return json.loads(self.file(SUMMARY).read_text())
        from harness.scenario.safe_read import read_text_bounded

        return json.loads(read_text_bounded(self.file(SUMMARY), limit_bytes))

    def scenario(self):
        """The run's :class:`~harness.scenario.sections.Scenario` (from ``scenario.yaml``)."""
        from harness.scenario.loader import load_scenario

        return load_scenario(self.file(SCENARIO))

    def columns(self) -> dict:
        """``timeseries.csv`` as columns of text cells."""
        return storage.read_csv(self.file(TIMESERIES))

    def frame(self):
        """``timeseries.csv`` as a pandas DataFrame (empty cells and ``nan`` as NaN)."""
        import pandas as pd

        return pd.read_csv(self.file(TIMESERIES), keep_default_na=False, na_values=["nan", ""])

    def check(self) -> "RunFolder":
        """This folder if it is a finished run's, else a one-line ScenarioError saying why:
        missing, not a folder, a file missing, summary.json not a JSON object with an outcome."""
        import errno
        import os
        import stat

        from harness.errors import ScenarioError
        from harness.scenario.limits import MAX_SUMMARY_BYTES
        from harness.scenario.safe_read import _kind, check_input_path, os_problem, read_text_bounded

        text = str(self.path)
        if not text.strip():
            raise ScenarioError("run folder: empty path")
        shown = short_path(self.path)
        if "\0" in text:
            raise ScenarioError(f"{shown}: the path holds a NUL byte")
        try:
            st = os.stat(self.path)
        except OSError as exc:
            what = "folder not found" if exc.errno == errno.ENOENT else os_problem(exc)
            raise ScenarioError(f"{shown}: {what}") from None
        if not stat.S_ISDIR(st.st_mode):
            raise ScenarioError(f"{shown}: not a run folder ({_kind(st.st_mode)})")
        for name in READ_FILES:
            try:
                check_input_path(self.path / name)
            except ScenarioError as exc:
                raise ScenarioError(f"{shown}: not a finished run folder ({name}: "
                                    f"{exc.problems[0].rpartition(': ')[2]})") from None
        label = short_path(self.file(SUMMARY))
        body = read_text_bounded(self.file(SUMMARY), MAX_SUMMARY_BYTES)
        try:
            data = json.loads(body)
        except ValueError as exc:
            line = getattr(exc, "lineno", None)
            raise ScenarioError(f"{label}: not valid JSON" + (f" (line {line})" if line else "")) from None
        except RecursionError:
            raise ScenarioError(f"{label}: nested too deeply") from None
        if not isinstance(data, dict):
            raise ScenarioError(f"{label}: not a JSON object")
        if "outcome" not in data:
            raise ScenarioError(f"{label}: no 'outcome' key (not a finished run's summary)")
        return self
