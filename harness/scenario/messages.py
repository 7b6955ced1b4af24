"""Bounded descriptions of values and paths for error messages, and the checks of sweep keys that the
scenario loader and the sampler share (a leaf: it imports nothing of the harness but its limits)."""

from __future__ import annotations

from harness.scenario import limits as L


def short_path(path, limit: int = 120) -> str:
    """A path for a one-line message: long ones keep their start and end."""
    text = str(path)
    if len(text) <= limit:
        return text
    return text[: limit // 2 - 2] + "..." + text[-(limit // 2 - 1):]


def short_text(text, limit: int = L.MAX_VALUE_CHARS) -> str:
    """``text`` cut to ``limit`` characters with ``...``."""
    text = str(text)
    return text if len(text) <= limit else text[: limit - 3] + "..."


def short_value(value, limit: int = L.MAX_VALUE_CHARS) -> str:
    """``repr`` of a value for a message, at most about ``limit`` characters."""
    if isinstance(value, int) and not isinstance(value, bool) and abs(value) > 10**limit:
        digits = int(abs(value).bit_length() * 0.30103) + 1
        return f"an integer of about {digits} digits"
    if isinstance(value, str) and len(value) > limit:
        return repr(value[:limit]) + "..."
    try:
        text = repr(value)
    except (ValueError, RecursionError):
        return f"a {type(value).__name__}"
    return text if len(text) <= limit else text[: limit - 3] + "..."


def describe_value(value) -> str:
    """A value for a message: a short ``repr``, or its type for a mapping or list."""
    if isinstance(value, str):
        return short_value(value)
    if isinstance(value, (dict, list)):
        return f"a {type(value).__name__}"
    return short_value(value)


def sweep_key_problem(where: str, key) -> str | None:
    """A grid or point key must be a dotted scenario key path."""
    if not isinstance(key, str) or not key.strip():
        return f"{where}: expected a scenario key path such as wind.headwind_mps, got {describe_value(key)}"
    if any(not part.strip() for part in key.split(".")):
        return f"{where}: {key!r} has an empty part (expected a key path such as wind.headwind_mps)"
    if key.split(".")[0] == "extends":
        return f"{where}: {key!r} cannot be swept (name the file as base instead)"
    return None


def canonical(value) -> str:
    """A value as sorted, compact JSON (for comparing and hashing sweep values)."""
    import json

    return json.dumps(value, sort_keys=True, separators=(",", ":"), default=str)
