"""Writing run outputs atomically: a temporary name in the same folder, then
``os.replace``, so an interrupted run never leaves a half-written file."""

from __future__ import annotations

import csv
import io
import math
import os
import shutil
import tempfile
from pathlib import Path

from harness.errors import FolderInUseError, OutputPathError, StorageError
from harness.scenario.messages import short_path


def write_bytes_atomic(path: Path, data: bytes) -> None:
    try:
        _write_bytes_atomic(path, data)
    except StorageError:
        raise
    except OSError as exc:
        raise StorageError(f"{short_path(path)}: cannot write ({exc.strerror or exc})", path,
                           exc.errno) from None


def _write_bytes_atomic(path: Path, data: bytes) -> None:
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


# ------------------------------------------------------------ claims and locks

#: the exclusive marker a run creates in its folder before writing anything;
#: removed when the run ends, so one left behind marks a run that was killed
CLAIM_NAME = ".claim"
#: the lock file a sweep holds (``fcntl.flock``) while a sweep or resume runs in its folder
SWEEP_LOCK_NAME = ".sweep.lock"


def _os_problem(exc: OSError) -> str:
    return exc.strerror or type(exc).__name__


def check_output_dir(path, what: str = "--out") -> Path:
    """Refuse an output folder that cannot be one, without creating anything.

    Raises :class:`OutputPathError` (bad input) when ``path`` is empty, holds a
    NUL byte, exists and is no folder, lies under a file, or is not writable;
    :class:`FileExistsError` when it is a folder that is not empty (unless it is a
    failed run's, marked ``.failed``, which the run replaces).
    """
    text = str(path)
    if not text.strip():
        raise OutputPathError(f"{what}: empty path (give a folder)")
    if "\0" in text:
        raise OutputPathError(f"{what}: the path holds a NUL byte")
    path = Path(path)
    shown = short_path(path)
    try:
        st = os.stat(path)
    except FileNotFoundError:
        st = None
    except NotADirectoryError:
        raise OutputPathError(f"{what} {shown}: a parent of this path is a file, not a folder") from None
    except OSError as exc:
        raise OutputPathError(f"{what} {shown}: cannot use it ({_os_problem(exc)})") from None
    if st is not None:
        import stat as _stat

        if not _stat.S_ISDIR(st.st_mode):
            raise OutputPathError(f"{what} {shown}: exists and is not a folder")
        try:
            entries = os.listdir(path)
        except OSError as exc:
            raise OutputPathError(f"{what} {shown}: cannot list it ({_os_problem(exc)})") from None
        if entries and FAILED_NAME not in entries:   # a failed run's folder is replaced
            raise FileExistsError(f"{what} {shown}: folder exists and is not empty (not overwriting)")
        if not os.access(path, os.W_OK | os.X_OK):
            raise OutputPathError(f"{what} {shown}: folder is not writable")
        return path
    # the nearest existing ancestor must be a writable folder
    parent = path.absolute().parent
    while True:
        try:
            pst = os.stat(parent)
            break
        except FileNotFoundError:
            if parent == parent.parent:
                raise OutputPathError(f"{what} {shown}: no existing parent folder") from None
            parent = parent.parent
        except NotADirectoryError:
            raise OutputPathError(f"{what} {shown}: a parent of this path is a file, not a folder") from None
        except OSError as exc:
            raise OutputPathError(f"{what} {shown}: cannot use it ({_os_problem(exc)})") from None
    import stat as _stat

    if not _stat.S_ISDIR(pst.st_mode):
        raise OutputPathError(f"{what} {shown}: a parent of this path is a file, not a folder")
    if not os.access(parent, os.W_OK | os.X_OK):
        raise OutputPathError(f"{what} {shown}: parent folder {short_path(parent)} is not writable")
    return path


def make_output_dir(path, what: str = "--out") -> Path:
    """``mkdir -p`` with every failure as one line (:class:`OutputPathError`)."""
    path = Path(path)
    try:
        path.mkdir(parents=True, exist_ok=True)
    except FileExistsError:
        raise OutputPathError(f"{what} {short_path(path)}: exists and is not a folder") from None
    except NotADirectoryError:
        raise OutputPathError(f"{what} {short_path(path)}: a parent of this path is a file, not a folder") from None
    except OSError as exc:
        raise OutputPathError(f"{what} {short_path(path)}: cannot create it ({_os_problem(exc)})") from None
    return path


#: written into a run folder whose run raised: a rerun into the folder replaces it
FAILED_NAME = ".failed"


def mark_failed(folder, exc: BaseException) -> None:
    """Mark ``folder`` as the folder of a failed run (what it holds is incomplete)."""
    try:
        write_text_atomic(Path(folder) / FAILED_NAME, f"{type(exc).__name__}: {exc}"[:2000] + "\n")
    except Exception:   # the marker is a courtesy; the run's own error is what is reported
        pass


def is_failed(folder) -> bool:
    return (Path(folder) / FAILED_NAME).exists()


class RunClaim:
    """An exclusive claim on a run folder (see :func:`claim_run_dir`)."""

    def __init__(self, folder: Path):
        self.folder = Path(folder)
        self.path = self.folder / CLAIM_NAME

    def release(self) -> None:
        try:
            os.unlink(self.path)
        except OSError:
            pass


def claim_run_dir(path, what: str = "run folder") -> RunClaim:
    """Claim ``path`` for one run before anything is written into it.

    The folder is created if needed, then ``.claim`` is created with
    ``O_CREAT | O_EXCL`` (atomic: of two runs started together exactly one
    succeeds) and the folder must hold nothing else. The loser, and a folder
    that already holds files, get :class:`FileExistsError`
    (:class:`FolderInUseError` when another run holds the claim).
    """
    path = make_output_dir(path, what)
    shown = short_path(path)
    try:
        fd = os.open(path / CLAIM_NAME, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o644)
    except FileExistsError:
        raise FolderInUseError(
            f"{what} {shown}: another run has claimed it (a {CLAIM_NAME} file; not overwriting)") from None
    except OSError as exc:
        raise OutputPathError(f"{what} {shown}: cannot write into it ({_os_problem(exc)})") from None
    try:
        os.write(fd, f"{os.getpid()}\n".encode())
    finally:
        os.close(fd)
    claim = RunClaim(path)
    others = [name for name in os.listdir(path) if name != CLAIM_NAME]
    if FAILED_NAME in others:
        # the folder of a run that failed (see mark_failed): this run replaces it
        for name in others:
            target = path / name
            if target.is_dir() and not target.is_symlink():
                shutil.rmtree(target)
            else:
                target.unlink()
        others = []
    if others:
        claim.release()
        raise FileExistsError(f"{what} {shown} exists and is not empty; not overwriting it")
    return claim


class SweepLock:
    """An exclusive ``fcntl.flock`` on ``<sweep folder>/.sweep.lock``, held
    while a sweep or resume runs; the kernel drops it when the process dies."""

    def __init__(self, folder: Path):
        self.folder = Path(folder)
        self.path = self.folder / SWEEP_LOCK_NAME
        self._fd = None

    def acquire(self) -> "SweepLock":
        import fcntl

        try:
            fd = os.open(self.path, os.O_RDWR | os.O_CREAT, 0o644)
        except OSError as exc:
            raise OutputPathError(
                f"sweep folder {short_path(self.folder)}: cannot create its lock file ({_os_problem(exc)})") from None
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            os.close(fd)
            raise FolderInUseError(
                f"sweep folder {short_path(self.folder)}: another sweep is running in it "
                f"(it holds {SWEEP_LOCK_NAME}); wait for it or use another --out") from None
        os.ftruncate(fd, 0)
        os.write(fd, f"{os.getpid()}\n".encode())
        self._fd = fd
        return self

    def release(self) -> None:
        if self._fd is not None:
            os.close(self._fd)  # closing drops the flock
            self._fd = None

    def __enter__(self):
        return self.acquire() if self._fd is None else self

    def __exit__(self, *exc):
        self.release()


def remove_stale_temporaries(folder) -> list[Path]:
    """Delete hidden ``.*.tmp`` files a killed atomic write left in ``folder``
    (not recursive); returns what was removed."""
    removed = []
    try:
        names = os.listdir(folder)
    except OSError:
        return removed
    for name in names:
        if name.startswith(".") and name.endswith(".tmp"):
            p = Path(folder) / name
            try:
                if p.is_file() and not p.is_symlink():
                    p.unlink()
                    removed.append(p)
            except OSError:
                pass
    return removed
