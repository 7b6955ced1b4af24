"""Declaring a component's settings once: type, unit, default, bounds, doc.

A component's settings are a frozen dataclass whose fields are made with
:func:`setting`. The declaration is the only place a bound is written: the
dataclass checks it on construction (so a component built in Python cannot
hold an impossible value), the scenario loader reports it as one
``key.path: message`` line, and ``harness keys --markdown`` prints the
README's key reference from it.

Example
-------
>>> @dataclass(frozen=True)
... class PinholeSettings(Settings):
...     width_px: int = setting(640, unit="px", lo=0, lo_open=True, hi=10000, doc="image width")
>>> PinholeSettings(width_px=0)
Traceback (most recent call last):
...
harness.errors.SettingsError: width_px: 0 is outside (0, 10000]
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Any

from harness.errors import SettingsError

#: how many characters of an offending value a message shows
VALUE_CHARS = 80


def shorten(text: str, limit: int = VALUE_CHARS) -> str:
    """``text`` cut to ``limit`` characters with an ellipsis."""
    return text if len(text) <= limit else text[: limit - 3] + "..."


def describe(value) -> str:
    """A short, bounded description of a value for an error message."""
    if isinstance(value, (dict, list, tuple, set)):
        return f"a {type(value).__name__}"
    try:
        text = repr(value)
    except (ValueError, RecursionError):  # a 5000-digit int refuses str()
        text = f"a {type(value).__name__}"
    return shorten(text)


def _number(x: float) -> str:
    """A bound as people write it: 0, 2147483647, 0.1 (not 2.14748e+09)."""
    return str(int(x)) if float(x).is_integer() else f"{x:g}"


@dataclass(frozen=True)
class Spec:
    """What :func:`setting` records about one field."""

    doc: str
    unit: str = ""
    lo: float | None = None
    hi: float | None = None
    lo_open: bool = False
    hi_open: bool = False
    choices: tuple | None = None

    def bounds_text(self) -> str:
        """The bound as the README and the messages print it, e.g. ``(0, 180)``."""
        if self.choices is not None:
            return ", ".join(repr(c) if isinstance(c, str) else str(c) for c in self.choices)
        if self.lo is None and self.hi is None:
            return ""
        lo_s = "(" if self.lo_open or self.lo is None else "["
        hi_s = ")" if self.hi_open or self.hi is None else "]"
        lo = "-inf" if self.lo is None else _number(self.lo)
        hi = "inf" if self.hi is None else _number(self.hi)
        return f"{lo_s}{lo}, {hi}{hi_s}"

    def problem(self, value) -> str | None:
        """Why ``value`` breaks this bound (None when it does not)."""
        if value is None:
            return None
        if self.choices is not None:
            if isinstance(value, (list, dict)) or value not in self.choices:
                return f"expected one of {self.bounds_text()}, got {describe(value)}"
            return None
        if self.lo is None and self.hi is None:
            return None
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            return None                      # a typed setting; the loader reports the type
        if isinstance(value, float) and math.isnan(value):
            return f"expected a number, got {describe(value)}"
        bad = (self.lo is not None and (value < self.lo or (self.lo_open and value == self.lo))) or (
            self.hi is not None and (value > self.hi or (self.hi_open and value == self.hi)))
        return f"{describe(value)} is outside {self.bounds_text()}" if bad else None


def setting(default=dataclasses.MISSING, *, doc: str, unit: str = "", lo=None, hi=None,
            lo_open: bool = False, hi_open: bool = False, choices=None, factory=None) -> Any:
    """A dataclass field with its unit, bounds and documentation.

    Parameters
    ----------
    default
        the default value (``factory`` instead for a mutable or nested default).
    doc : str
        one line for the key reference.
    unit : str
        the unit as the README prints it (``m``, ``deg``, ``px``, ...).
    lo, hi : float, optional
        bounds, closed unless ``lo_open`` / ``hi_open``.
    choices : iterable, optional
        the allowed values (for strings).
    factory : callable, optional
        default factory.
    """
    spec = Spec(doc=doc, unit=unit, lo=lo, hi=hi, lo_open=lo_open, hi_open=hi_open,
                choices=tuple(choices) if choices is not None else None)
    if factory is not None:
        return dataclasses.field(default_factory=factory, metadata={"setting": spec})
    return dataclasses.field(default=default, metadata={"setting": spec})


def spec_of(field: dataclasses.Field) -> Spec | None:
    return field.metadata.get("setting")


class Settings:
    """Mixin of a frozen settings dataclass: bounds checked on construction.

    Subclasses may add cross-field checks in :meth:`problems` (returning
    ``key: message`` lines with keys relative to the section).
    """

    def __post_init__(self):
        problems = field_problems(self) + list(self.problems())
        if problems:
            raise SettingsError(problems)

    def problems(self) -> list[str]:
        """Cross-field problems of this section (none by default)."""
        return []


def field_problems(obj) -> list[str]:
    """Bound problems of every declared field of ``obj`` (not of nested sections)."""
    out = []
    for f in dataclasses.fields(obj):
        spec = spec_of(f)
        if spec is None:
            continue
        msg = spec.problem(getattr(obj, f.name))
        if msg:
            out.append(f"{f.name}: {msg}")
    return out


def iter_specs(cls, prefix: str = ""):
    """``(key path, field, spec)`` of every declared setting of ``cls``, nested sections
    included, in declaration order."""
    import typing

    hints = typing.get_type_hints(cls)
    for f in dataclasses.fields(cls):
        tp = hints[f.name]
        path = f"{prefix}{f.name}"
        if dataclasses.is_dataclass(tp):
            yield path, f, spec_of(f)
            yield from iter_specs(tp, path + ".")
        else:
            yield path, f, spec_of(f)
