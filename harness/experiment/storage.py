"""Writing run outputs atomically: a temporary name in the same folder, then
``os.replace``, so an interrupted run never leaves a half-written file."""

from __future__ import annotations

import csv
import io
import math
import os
import tempfile
from pathlib import Path


def write_bytes_atomic(path: Path, data: bytes) -> None:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(fd, "wb") as fh:
            fh.write(data)
            fh.flush()
            os.fsync(fh.fileno())
        # mkstemp creates 0600; results are for everyone to read
        os.chmod(tmp, 0o644)
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except FileNotFoundError:
            pass
        raise


def write_text_atomic(path: Path, text: str) -> None:
    write_bytes_atomic(path, text.encode("utf-8"))


def format_value(v) -> str:
    """Deterministic text for a CSV cell: shortest round-trip repr for floats."""
    if isinstance(v, bool):
        return str(int(v))
    if isinstance(v, float):
        if math.isnan(v):
            return "nan"
        # float() first: numpy 2 reprs np.float64 (a float subclass) as "np.float64(...)"
        return repr(float(v))
    if v is None:
        return ""
    try:
        import numpy as np

        if isinstance(v, np.floating):
            return format_value(float(v))
        if isinstance(v, np.integer):
            return str(int(v))
    except ImportError:  # numpy is a hard dependency; keep the writer usable without it
        pass
    return str(v)


def columns_of(rows) -> list[str]:
    """The union of the rows' keys, in first-seen order."""
    columns: list[str] = []
    seen = set()
    for row in rows:
        for key in row:
            if key not in seen:
                seen.add(key)
                columns.append(key)
    return columns


def write_csv_atomic(path: Path, rows: list[dict], columns: list[str] | None = None) -> None:
    """Write dict rows; the columns are the union of keys in first-seen order."""
    if columns is None:
        columns = columns_of(rows)
    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    writer.writerow(columns)
    for row in rows:
        writer.writerow([format_value(row.get(c)) for c in columns])
    write_text_atomic(path, buf.getvalue())


def read_csv(path: Path) -> dict:
    """Columns of a CSV as lists (numbers parsed where possible)."""
    with open(path, newline="") as fh:
        reader = csv.reader(fh)
        header = next(reader)
        cols = {h: [] for h in header}
        for row in reader:
            for h, cell in zip(header, row):
                cols[h].append(_parse(cell))
    return cols


def _parse(cell: str):
    if cell == "":
        return None
    try:
        return float(cell)
    except ValueError:
        return cell
