"""Bounded reading of input files: regular files only, with a size cap.

A device (``/dev/zero``) would be read until memory runs out and a FIFO would
block forever, so the file is ``stat``-ed first and opened with
``O_NONBLOCK``; only regular files are read, at most ``limit`` bytes, and the
bytes must be UTF-8 text. Every problem is a :class:`ScenarioError` naming the
path and saying what is wrong, never quoting the file's contents. YAML is
parsed elsewhere (:mod:`harness.scenario.loader`).
"""

from __future__ import annotations

import errno
import os
import stat
from pathlib import Path

from harness.errors import ScenarioError
from harness.scenario.limits import MAX_INPUT_BYTES
from harness.scenario.messages import short_path

_KINDS = (
    (stat.S_ISDIR, "a folder"),
    (stat.S_ISCHR, "a character device"),
    (stat.S_ISBLK, "a block device"),
    (stat.S_ISFIFO, "a FIFO (named pipe)"),
    (stat.S_ISSOCK, "a socket"),
)


def _kind(mode: int) -> str:
    for test, name in _KINDS:
        if test(mode):
            return name
    return "a file" if stat.S_ISREG(mode) else "not a regular file"


def _human(n: int) -> str:
    if n >= 1 << 20 and n % (1 << 20) == 0:
        return f"{n >> 20} MiB"
    if n >= 1 << 10 and n % (1 << 10) == 0:
        return f"{n >> 10} KiB"
    return f"{n} bytes"


def os_problem(exc: OSError) -> str:
    """What an OSError means for an input path, in a few words."""
    if exc.errno == errno.ENOENT:
        return "file not found"
    if exc.errno == errno.ELOOP:
        return "symbolic link loop"
    if exc.errno == errno.ENAMETOOLONG:
        return "file name too long"
    if exc.errno == errno.ENOTDIR:
        return "a parent of the path is a file, not a folder"
    return f"cannot read ({exc.strerror or type(exc).__name__})"


def check_input_path(path, label: str | None = None) -> os.stat_result:
    """``os.stat`` of an input file, or a ScenarioError saying why it is none."""
    shown = label or short_path(path)
    if "\0" in str(path):
        raise ScenarioError(f"{shown}: the path holds a NUL byte")
    try:
        st = os.stat(path)
    except OSError as exc:
        raise ScenarioError(f"{shown}: {os_problem(exc)}") from None
    except ValueError:
        raise ScenarioError(f"{shown}: not a usable path") from None
    if not stat.S_ISREG(st.st_mode):
        raise ScenarioError(f"{shown}: {_kind(st.st_mode)}, not a regular file")
    return st


def read_bytes_bounded(path, limit: int = MAX_INPUT_BYTES, label: str | None = None) -> bytes:
    """At most ``limit`` bytes of a regular file (more is an error)."""
    shown = label or short_path(path)
    st = check_input_path(path, label)
    if st.st_size > limit:
        raise ScenarioError(f"{shown}: file is {st.st_size} bytes, more than the {_human(limit)} limit")
    try:
        fd = os.open(path, os.O_RDONLY | os.O_NONBLOCK | getattr(os, "O_CLOEXEC", 0))
    except OSError as exc:
        raise ScenarioError(f"{shown}: {os_problem(exc)}") from None
    try:
        if not stat.S_ISREG(os.fstat(fd).st_mode):  # swapped between stat and open
            raise ScenarioError(f"{shown}: not a regular file")
        chunks, total = [], 0
        while True:
            chunk = os.read(fd, min(1 << 16, limit + 1 - total))
            if not chunk:
                break
            chunks.append(chunk)
            total += len(chunk)
            if total > limit:
                raise ScenarioError(f"{shown}: file is larger than the {_human(limit)} limit")
    except OSError as exc:
        raise ScenarioError(f"{shown}: {os_problem(exc)}") from None
    finally:
        os.close(fd)
    return b"".join(chunks)


def decode_text(data: bytes, label: str) -> str:
    """UTF-8 text (a UTF-8 byte-order mark is dropped), or a ScenarioError."""
    if data.startswith((b"\xff\xfe", b"\xfe\xff")):
        raise ScenarioError(f"{label}: UTF-16 text; save the file as UTF-8")
    if b"\0" in data:
        raise ScenarioError(f"{label}: binary data (holds NUL bytes), not YAML text")
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise ScenarioError(
            f"{label}: not UTF-8 text (byte 0x{data[exc.start]:02x} at offset {exc.start})") from None


def read_text_bounded(path, limit: int = MAX_INPUT_BYTES, label: str | None = None) -> str:
    """A regular UTF-8 text file of at most ``limit`` bytes."""
    return decode_text(read_bytes_bounded(path, limit, label), label or short_path(path))


def safe_resolve(path, label: str | None = None) -> Path:
    """``Path.resolve()`` with a symlink loop as a ScenarioError, not RuntimeError."""
    try:
        return Path(path).resolve()
    except (RuntimeError, OSError) as exc:
        what = os_problem(exc) if isinstance(exc, OSError) else "symbolic link loop"
        raise ScenarioError(f"{label or short_path(path)}: {what}") from None
    except ValueError:
        raise ScenarioError(f"{label or short_path(path)}: not a usable path") from None
