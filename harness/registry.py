"""Component kinds: built-in names and ``"package.module:ClassName"`` plug-ins.

Every component section of a scenario (``plant``, ``camera``, ``detector``,
``estimator``, ``controller``, ``flare``, ``lateral``) has ``kind``. The built-ins are registered here
by entry point, exactly as a user's class is named in a scenario, and
imported only when used (so JSBSim is imported only by a JSBSim run)::

    register("controller", "hold", "my_package.controllers:HoldTrim")

A plug-in is imported from ``sys.path`` plus the scenario file's folder.
"""

from __future__ import annotations

import contextlib
import contextvars
import importlib
import inspect
import re
import sys
from pathlib import Path

from harness.errors import PluginError
from harness.interfaces import check_component

#: the roles a scenario names by ``kind``
SECTIONS = ("plant", "camera", "detector", "estimator", "controller", "flare", "lateral")

_REGISTRY: dict[str, dict[str, str]] = {
    "plant": {"jsbsim": "harness.plants.jsbsim:JSBSimPlant",
              "linear": "harness.plants.linear:LinearPlant"},
    "camera": {"pinhole": "harness.vision.camera:PinholeCamera"},
    "detector": {"interval": "harness.vision.detector:IntervalDetector"},
    "estimator": {"quantized": "harness.estimation.estimator:QuantizedEstimator",
                  "basic": "harness.estimation.estimator:BasicEstimator",
                  "oracle": "harness.estimation.estimator:OracleEstimator",
                  "prior": "harness.estimation.estimator:PriorEstimator"},
    "controller": {"paper_mpc": "harness.control.mpc:MPCController",
                   "landing_mpc": "harness.control.landing_mpc:LandingMPCController"},
    "flare": {"none": "harness.control.flare:NoFlare",
              "exp_sink": "harness.control.flare:ExpSinkFlare"},
    "lateral": {"true_state_hold": "harness.control.lateral:TrueStateHold",
                "vision": "harness.control.lateral:VisionLateral"},
}

_ENTRY_POINT = re.compile(r"^[A-Za-z_][\w]*(\.[A-Za-z_][\w]*)*:[A-Za-z_][\w]*$")


def register(section: str, name: str, entry_point: str) -> None:
    """Make ``name`` a built-in ``kind`` of ``section`` (``entry_point`` as ``"module:Class"``)."""
    if section not in SECTIONS:
        raise ValueError(f"unknown section {section!r} (known: {', '.join(SECTIONS)})")
    if not _ENTRY_POINT.match(entry_point):
        raise ValueError(f"entry point {entry_point!r} is not 'package.module:ClassName'")
    _REGISTRY[section][name] = entry_point


def builtin_kinds(section: str) -> tuple[str, ...]:
    """The registered names of ``section``, in registration order."""
    return tuple(_REGISTRY[section])


def is_entry_point(kind: str) -> bool:
    return isinstance(kind, str) and bool(_ENTRY_POINT.match(kind))


def resolve(section: str, kind: str, search_dirs=()) -> type:
    """The class ``kind`` names in ``section``.

    Parameters
    ----------
    section : str
    kind : str
        a registered name or ``"package.module:ClassName"``.
    search_dirs : iterable of Path
        folders searched before ``sys.path`` (the scenario file's folder).

    Raises
    ------
    PluginError
        unknown name, a module that does not import, or no such class.
    """
    given = _GIVEN[section].get(kind)
    if given is not None:
        return given
    entry = _REGISTRY[section].get(kind)
    if entry is None:
        if not is_entry_point(kind):
            known = ", ".join(repr(k) for k in _REGISTRY[section])
            raise PluginError(f"expected one of {known} or 'package.module:ClassName', got {kind!r}")
        if not _plugins_allowed.get():
            raise PluginError(f"{kind!r} is a plug-in, and plug-ins are refused here (--no-plugins): "
                              "a scenario that names a plug-in runs that plug-in's code")
        entry = kind
    module_name, _, class_name = entry.partition(":")
    dirs = [*search_dirs, *_extra_dirs.get()]
    added = list(dict.fromkeys(str(Path(d)) for d in dirs if str(Path(d)) not in sys.path))
    sys.path[:0] = added
    try:
        module = importlib.import_module(module_name)
    except ImportError as exc:
        raise PluginError(f"{kind!r}: cannot import module {module_name!r} ({exc})") from None
    except Exception as exc:  # a plug-in that raises at import is the user's bug, reported as such
        raise PluginError(f"{kind!r}: importing {module_name!r} raised {type(exc).__name__}: {exc}") from None
    finally:
        for d in added:
            sys.path.remove(d)
    cls = getattr(module, class_name, None)
    if not inspect.isclass(cls):
        raise PluginError(f"{kind!r}: module {module_name!r} has no class {class_name!r}")
    check_component(section, cls)
    if kind not in _REGISTRY[section]:
        _PLUGINS[getattr(module, "__file__", None) or module_name] = kind
    return cls


class Given:
    """A component class or instance handed over in Python (``{"kind": MyController}`` or
    ``{"kind": MyController(gain=2)}``), carried unchanged through the merges and copies of
    scenario loading until its section is built."""

    __slots__ = ("obj",)

    def __init__(self, obj):
        self.obj = obj

    def __deepcopy__(self, memo):
        return self

    def __repr__(self) -> str:
        return f"Given({self.obj!r})"


#: classes handed over in Python, by the kind that names them, per section (this process only)
_GIVEN: dict[str, dict[str, type]] = {s: {} for s in SECTIONS}


def given_kind(section: str, obj) -> tuple[str, object]:
    """``(kind, instance)`` for a class or an instance handed over in Python.

    The class is checked against its role (:func:`harness.interfaces.check_component`) and
    named ``"module:QualName"``, which :func:`resolve` answers with this very class in this
    process (a class defined in ``__main__`` or a notebook runs; a run folder records the
    name, which re-runs in another process only if the module imports there). ``instance``
    is ``obj`` when it is one, else None.

    Raises
    ------
    PluginError
        the class does not fill the role.
    """
    cls = obj if inspect.isclass(obj) else type(obj)
    check_component(section, cls)
    kind = f"{cls.__module__}:{cls.__qualname__}"
    _GIVEN[section][kind] = cls
    module = sys.modules.get(cls.__module__)
    source = getattr(module, "__file__", None)
    if source and not cls.__module__.startswith("harness."):
        _PLUGINS[source] = kind
    return kind, (None if cls is obj else obj)


#: source file -> the kind of every plug-in resolved in this process (to name a plug-in
#: whose code raised, see :func:`plugin_in_traceback`)
_PLUGINS: dict[str, str] = {}


def plugin_in_traceback(tb):
    """The first frame of ``tb`` inside a plug-in's module: ``(kind, function, frames)``.

    ``frames`` is the traceback from that frame on (the plug-in's own part). None when no
    frame of ``tb`` is in a plug-in resolved in this process.
    """
    import traceback

    frames = traceback.extract_tb(tb)
    for i, fr in enumerate(frames):
        kind = _PLUGINS.get(fr.filename)
        if kind is not None:
            return kind, fr.name, frames[i:]
    return None


_plugins_allowed: contextvars.ContextVar[bool] = contextvars.ContextVar("plugins_allowed", default=True)
_extra_dirs: contextvars.ContextVar[tuple] = contextvars.ContextVar("plugin_dirs", default=())


@contextlib.contextmanager
def searching(dirs):
    """Within the block, :func:`resolve` also searches ``dirs`` (a scenario's ``plugin_dirs``)."""
    token = _extra_dirs.set(tuple(str(d) for d in dirs))
    try:
        yield
    finally:
        _extra_dirs.reset(token)


def plugin_dir(kind: str) -> str | None:
    """The folder to search for plug-in ``kind`` ("module:Class") as it was imported in this
    process (the parent of its top-level package); None if it is not imported or has no file."""
    module_name = kind.partition(":")[0]
    module = sys.modules.get(module_name)
    path = getattr(module, "__file__", None)
    if path is None:
        return None
    up = module_name.count(".") + (1 if Path(path).name == "__init__.py" else 0)
    return str(Path(path).resolve().parents[up])


@contextlib.contextmanager
def no_plugins():
    """Within the block, :func:`resolve` refuses every kind that is not built in (for
    running scenario files one did not write: naming a plug-in runs its code)."""
    token = _plugins_allowed.set(False)
    try:
        yield
    finally:
        _plugins_allowed.reset(token)


def plugins_of(scenario) -> list[tuple[str, str]]:
    """``(role, kind)`` of every section of ``scenario`` whose kind is a plug-in."""
    out = []
    for role in SECTIONS:
        section = getattr(scenario, role, None)
        kind = getattr(section, "kind", None)
        if isinstance(kind, str) and kind not in _REGISTRY[role]:
            out.append((role, kind))
    return out


_PLAIN = (bool, int, float, str, type(None))


def plain_defaults(cls) -> dict:
    """The constructor's defaults that a scenario file can hold (numbers, strings, ...),
    so that a run's scenario.yaml records every value a plug-in ran with."""
    try:
        params = inspect.signature(cls).parameters.values()
    except (TypeError, ValueError):
        return {}
    return {p.name: p.default for p in params
            if p.kind in (p.POSITIONAL_OR_KEYWORD, p.KEYWORD_ONLY) and isinstance(p.default, _PLAIN)}


#: the annotations a plug-in's settings are checked against (others are passed as written)
_CHECKED_TYPES = (bool, int, float, str)


def constructor_types(cls) -> dict[str, type]:
    """The type each keyword argument of ``cls(...)`` is checked against: its annotation when
    that is ``bool``, ``int``, ``float`` or ``str`` (or one of them or None), else the type of
    a plain default (not None)."""
    import types
    import typing

    try:
        params = inspect.signature(cls).parameters.values()
    except (TypeError, ValueError):
        return {}
    try:
        hints = typing.get_type_hints(cls.__init__)
    except Exception:  # an annotation that does not resolve: fall back to the defaults
        hints = {}
    out = {}
    for p in params:
        if p.kind not in (p.POSITIONAL_OR_KEYWORD, p.KEYWORD_ONLY):
            continue
        hint = hints.get(p.name)
        # ``float | None`` is checked as ``float`` or null (the loader's conversion unwraps it)
        inner = ([a for a in typing.get_args(hint) if a is not type(None)]
                 if typing.get_origin(hint) in (typing.Union, types.UnionType) else [hint])
        if hint is not None and len(inner) == 1 and inner[0] in _CHECKED_TYPES:
            out[p.name] = hint
        elif hint is None and isinstance(p.default, _CHECKED_TYPES):
            out[p.name] = type(p.default)
    return out


def accepted_keys(cls) -> tuple[set[str], bool]:
    """The keyword arguments ``cls(...)`` accepts, and whether it takes ``**kwargs``."""
    try:
        params = inspect.signature(cls).parameters.values()
    except (TypeError, ValueError):
        return set(), True
    names = {p.name for p in params if p.kind in (p.POSITIONAL_OR_KEYWORD, p.KEYWORD_ONLY)}
    return names, any(p.kind is p.VAR_KEYWORD for p in params)
