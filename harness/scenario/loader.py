"""Scenario files: YAML parsing, ``extends`` chains, ``--set`` overrides and
validation into the frozen :class:`harness.config.Scenario`.

This is the only module that parses YAML. Every problem is reported as one
line naming the key path and the offending value, and all problems of a file
are collected before :class:`~harness.errors.ScenarioError` is raised, so a
user fixes a file in one go.
"""

from __future__ import annotations

import copy
import dataclasses
import math
import os
import re
import types
import typing
from pathlib import Path
from types import MappingProxyType
from typing import Mapping

import yaml

from harness import config as C
from harness import registry
from harness.errors import PluginError, ScenarioError, SettingsError
from harness.scenario import limits as L
from harness.scenario.messages import (canonical as _canonical, describe_value as _describe,  # noqa: F401
                                          short_text as _short_text, short_value as _short,
                                          sweep_key_problem as _sweep_key_problem)
from harness.scenario.safe_read import check_input_path, read_text_bounded, safe_resolve
from harness.scenario.sections import (SECTION_CLASSES, GivenInstance, PluginOptions, Scenario,
                                         resolved_settings, settings_kwargs)
from harness.scenario.messages import short_path
from harness.settings import spec_of
from harness.resources import data_dir


_MISSING = object()


# --------------------------------------------------------------------------- YAML


#: libyaml's parser when PyYAML was built with it (about 10x faster on a 1 MiB file)
_SAFE_LOADER = getattr(yaml, "CSafeLoader", yaml.SafeLoader)


class _UniqueKeyLoader(_SAFE_LOADER):
    """SafeLoader that rejects duplicate mapping keys (PyYAML keeps the last)."""


def _construct_mapping(loader, node, deep=False):
    loader.flatten_mapping(node)
    seen = {}
    for key_node, _ in node.value:
        key = loader.construct_object(key_node, deep=deep)
        if not isinstance(key, str):
            raise ScenarioError(
                f"line {key_node.start_mark.line + 1}: a mapping key must be a string, got {_describe(key)}"
            )
        if key in seen:
            raise ScenarioError(
                f"{key if _looks_like_key(key) else 'a key'}: duplicate key (line {seen[key] + 1} and line {key_node.start_mark.line + 1})"
            )
        seen[key] = key_node.start_mark.line
    return yaml.SafeLoader.construct_mapping(loader, node, deep=deep)


_UniqueKeyLoader.add_constructor(
    yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, _construct_mapping
)


def _construct_bounded_int(loader, node):
    """YAML integers of at most :data:`limits.MAX_INT_CHARS` characters (Python
    refuses to convert more than 4300 digits, and nothing here needs 20)."""
    text = loader.construct_scalar(node)
    if len(text) > L.MAX_INT_CHARS:
        raise ScenarioError(
            f"line {node.start_mark.line + 1}: an integer of {len(text)} characters "
            f"(at most {L.MAX_INT_CHARS})"
        )
    return yaml.SafeLoader.construct_yaml_int(loader, node)


_UniqueKeyLoader.add_constructor("tag:yaml.org,2002:int", _construct_bounded_int)


def check_yaml_bounds(text: str) -> None:
    """Refuse, from the event stream and before any object is built, YAML that
    nests deeper than :data:`limits.MAX_YAML_DEPTH`, expands (aliases counted
    at every use) to more than :data:`limits.MAX_YAML_NODES` values, or holds
    an alias inside the node it names (a recursive structure).

    The event parser is iterative, so this needs neither recursion nor memory
    beyond the anchors' sizes; syntax errors surface here as ``yaml.YAMLError``.
    """
    ev = yaml.events
    stack: list[list] = []  # [anchor, expanded size] per open collection
    aliases = False
    sizes: dict[str, int] = {}
    open_anchors: set[str] = set()
    total = 0

    def line(event) -> str:
        mark = getattr(event, "start_mark", None)
        return f" (line {mark.line + 1})" if mark is not None else ""

    def add(n: int, event) -> None:
        nonlocal total
        if stack:
            stack[-1][1] += n
            grown = stack[-1][1]
        else:
            total += n
            grown = total
        if grown > L.MAX_YAML_NODES:
            raise ScenarioError(
                f"the document expands to more than {L.MAX_YAML_NODES} values{line(event)}"
                + (" (aliases count at every use)" if aliases else "")
            )

    for event in yaml.parse(text, Loader=_SAFE_LOADER):
        if isinstance(event, (ev.MappingStartEvent, ev.SequenceStartEvent)):
            if len(stack) >= L.MAX_YAML_DEPTH:
                raise ScenarioError(
                    f"nesting deeper than {L.MAX_YAML_DEPTH} levels{line(event)}"
                )
            stack.append([event.anchor, 1])
            if event.anchor:
                open_anchors.add(event.anchor)
        elif isinstance(event, (ev.MappingEndEvent, ev.SequenceEndEvent)):
            anchor, size = stack.pop()
            if anchor:
                sizes[anchor] = size
                open_anchors.discard(anchor)
            add(size, event)
        elif isinstance(event, ev.ScalarEvent):
            if event.anchor:
                sizes[event.anchor] = 1
            add(1, event)
        elif isinstance(event, ev.AliasEvent):
            if event.anchor in open_anchors:
                raise ScenarioError(
                    f"alias *{_short_text(event.anchor)} is inside the node it refers to "
                    f"(a recursive structure){line(event)}"
                )
            aliases = True
            add(sizes.get(event.anchor, 1), event)  # an undefined alias fails in the composer


def parse_yaml_text(text: str, source: str = "<string>"):
    """Parse YAML text, turning syntax errors and duplicate keys into ScenarioError."""
    try:
        check_yaml_bounds(text)
        return yaml.load(text, Loader=_UniqueKeyLoader)
    except ScenarioError as exc:
        raise ScenarioError([f"{source}: {p}" for p in exc.problems]) from None
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" (line {mark.line + 1}, column {mark.column + 1})" if mark else ""
        problem = getattr(exc, "problem", None) or str(exc).splitlines()[0]
        raise ScenarioError(f"{source}: YAML syntax error{where}: {_short_text(problem)}") from None
    except (ValueError, OverflowError, TypeError, RecursionError) as exc:
        # a value PyYAML's constructors cannot build (never echoes the text)
        raise ScenarioError(f"{source}: unreadable YAML value ({type(exc).__name__})") from None


def load_yaml_mapping(path: Path) -> dict:
    """Read a YAML file whose top level must be a mapping."""
    return _load_yaml_mapping_text(path)[0]


def _load_yaml_mapping_text(path: Path) -> tuple[dict, str]:
    """The mapping and the text it was parsed from (read once, bounded: a
    regular file of at most :data:`limits.MAX_INPUT_BYTES`)."""
    path = Path(path)
    text = read_text_bounded(path)
    data = parse_yaml_text(text, short_path(path))
    if data is None:
        raise ScenarioError(f"{path}: file is empty (expected a mapping of scenario keys)")
    if not isinstance(data, dict):
        raise ScenarioError(
            f"{path}: top level must be a mapping of keys, got {type(data).__name__}"
        )
    return data, text


def dump_yaml(data) -> str:
    return yaml.safe_dump(data, sort_keys=False, default_flow_style=False)


# ------------------------------------------------------------------ extends, merge


def deep_merge(base: dict, override: dict, top: bool = True) -> dict:
    """Merge ``override`` into a copy of ``base``; mappings merge key by key.

    A component section whose ``kind`` the override changes keeps only the
    loop's keys of the base (``engage_s``, ...): the old kind's own settings
    mean nothing to the new one.
    """
    out = copy.deepcopy(base)
    for key, value in override.items():
        if isinstance(value, dict) and isinstance(out.get(key), dict):
            if top and key in SECTION_CLASSES and "kind" in value:
                out[key] = _for_kind(key, out[key], value["kind"])
            out[key] = deep_merge(out[key], value, top=False)
        else:
            out[key] = copy.deepcopy(value)
    return out


def _for_kind(role: str, section: dict, kind) -> dict:
    """``section`` (a mapping) as the base of a section of ``kind``."""
    cls = SECTION_CLASSES[role]
    if section.get("kind", cls.kind) == kind:
        return section
    loop_keys = {f.name for f in dataclasses.fields(cls)} - {"settings"}
    return {k: v for k, v in section.items() if k in loop_keys}


def _resolve_extends(path: Path, chain: tuple[Path, ...] = ()) -> dict:
    path = safe_resolve(path)
    if path in chain:
        cycle = " -> ".join(str(p.name) for p in chain + (path,))
        raise ScenarioError(f"extends: circular chain {cycle}")
    data = load_yaml_mapping(path)
    parent = data.pop("extends", None)
    if parent is None:
        return data
    if not isinstance(parent, str) or not parent.strip():
        raise ScenarioError(f"extends: expected a file path, got {_describe(parent)}")
    if "\0" in parent or len(parent) > L.MAX_STRING_CHARS:
        raise ScenarioError(f"extends: not a usable file path: {_describe(parent)} (from {path.name})")
    parent_path = scenario_reference(parent, path.parent)
    if not _path_exists(parent_path):
        raise ScenarioError(f"extends: file not found: {_describe(parent)} (from {path.name}; {_shipped_hint()})")
    try:
        check_input_path(parent_path)
    except ScenarioError as exc:
        # what is wrong with the file, never what it holds
        raise ScenarioError(f"extends: {_describe(parent)} (from {path.name}): "
                            f"{exc.problems[0].rpartition(': ')[2]}") from None
    base = _resolve_extends(parent_path, chain + (path,))
    return deep_merge(base, data)


def parse_override(text: str) -> tuple[list[str], object]:
    """Parse ``key.path=value`` (the value is read as a YAML scalar)."""
    if "=" not in text:
        raise ScenarioError(f"--set {_short(text)}: expected key.path=value")
    key, _, raw = text.partition("=")
    key = key.strip()
    if not key or any(not part for part in key.split(".")):
        raise ScenarioError(f"--set {_short(text)}: empty key path")
    if len(key) > L.MAX_KEY_CHARS * 4:
        raise ScenarioError(f"--set {_short(key)}: key path longer than {L.MAX_KEY_CHARS * 4} characters")
    value = parse_yaml_text(raw, f"--set {key}") if raw.strip() else ""
    return key.split("."), value


def _is_kind(path) -> bool:
    return len(path) == 2 and path[0] in SECTION_CLASSES and path[1] == "kind"


def _leaves(path: list, value):
    """``(path, value)`` pairs of every non-mapping value under ``value`` (``value`` itself if
    it is not a non-empty mapping)."""
    if isinstance(value, dict) and value:
        for key, sub in value.items():
            yield from _leaves(path + [key], sub)
    else:
        yield path, value


def apply_overrides(data: dict, items) -> dict:
    """Apply ``(path_list, value)`` overrides, every section's ``kind`` first.

    A ``kind`` override rebuilds its section for that kind (the old kind's settings go, as
    they may mean nothing to the new one), so a setting of the new kind given before it
    (``--set flare.tau_s=4 --set flare.kind=exp_sink``) would otherwise be lost without a
    word. A mapping value counts as its leaves (``flare={kind: exp_sink}`` is
    ``flare.kind=exp_sink``). Otherwise the order is the given one (the last of two values wins)."""
    leaves = [leaf for k, v in items for leaf in _leaves(list(k), v)]
    for key, value in sorted(leaves, key=lambda kv: not _is_kind(kv[0])):     # stable: kinds first
        data = apply_override(data, key, value)
    return data


def apply_override(data: dict, path: list[str], value) -> dict:
    out = copy.deepcopy(data)
    node = out
    for part in path[:-1]:
        child = node.get(part)
        if not isinstance(child, dict):
            child = {}
            node[part] = child
        node = child
    if len(path) == 2 and path[0] in SECTION_CLASSES and path[1] == "kind":
        out[path[0]] = node = _for_kind(path[0], node, value)
    if isinstance(value, dict) and isinstance(node.get(path[-1]), dict):
        node[path[-1]] = deep_merge(node[path[-1]], value, top=len(path) == 1)
    else:
        node[path[-1]] = value
    return out


# ---------------------------------------------------------------- typed building


def _unwrap_optional(tp):
    origin = typing.get_origin(tp)
    if origin in (typing.Union, types.UnionType):
        args = [a for a in typing.get_args(tp) if a is not type(None)]
        if len(args) == 1:
            return args[0], True
    return tp, False


def _convert(tp, value, path: str, problems: list[str], where: Path | None):
    """Convert a YAML value to the annotated type, appending problems."""
    tp, optional = _unwrap_optional(tp)
    if value is None:
        if optional:
            return None
        problems.append(f"{path}: expected {_type_name(tp)}, got null")
        return _MISSING
    if dataclasses.is_dataclass(tp):
        return _build_dataclass(tp, value, path, problems, where)
    if tp is bool:
        if isinstance(value, bool):
            return value
        problems.append(f"{path}: expected true or false, got {_describe(value)}")
        return _MISSING
    if tp is int:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            problems.append(f"{path}: expected an integer, got {_describe(value)}")
            return _MISSING
        if isinstance(value, float) and not (math.isfinite(value) and value.is_integer()):
            problems.append(f"{path}: expected an integer, got {_short(value)}")
            return _MISSING
        return int(value)
    if tp is float:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            problems.append(f"{path}: expected a number, got {_describe(value)}")
            return _MISSING
        try:
            value = float(value)
        except OverflowError:
            problems.append(f"{path}: expected a finite number, got {_short(value)}")
            return _MISSING
        if not math.isfinite(value):
            problems.append(f"{path}: expected a finite number, got {value!r}")
            return _MISSING
        return value
    if tp is str:
        if not isinstance(value, str):
            problems.append(f"{path}: expected a string, got {_describe(value)}")
            return _MISSING
        return value
    if typing.get_origin(tp) is tuple:
        (item_tp, _ellipsis) = typing.get_args(tp)
        if not isinstance(value, list):
            problems.append(f"{path}: expected a list, got {_describe(value)}")
            return _MISSING
        items = [_convert(item_tp, v, f"{path}[{i}]", problems, where) for i, v in enumerate(value)]
        return tuple(items) if _MISSING not in items else _MISSING
    if tp is object:
        return value
    raise TypeError(f"unsupported annotation {tp!r} at {path}")  # a programming error


def _type_name(tp) -> str:
    if dataclasses.is_dataclass(tp):
        return "a mapping"
    return {bool: "true or false", int: "an integer", float: "a number", str: "a string"}.get(
        tp, "a value"
    )


def _construct(cls, kwargs: dict, prefix: str, problems: list[str], clean: bool):
    """``cls(**kwargs)``; its bound and cross-field problems prefixed. Cross-field
    checks are reported only when every field converted (``clean``)."""
    bounds = []
    for f in dataclasses.fields(cls):
        spec = spec_of(f)
        if spec is not None and f.name in kwargs:
            msg = spec.problem(kwargs[f.name])
            if msg:
                bounds.append(f"{prefix}{f.name}: {msg}")
    problems.extend(bounds)
    if bounds or not clean:
        return _MISSING
    try:
        return cls(**kwargs)
    except SettingsError as exc:
        problems.extend(f"{prefix}{line}" for line in exc.problems)
        return _MISSING



_KEY_NAME = re.compile(r"[A-Za-z0-9_.-]{1,64}")


def _looks_like_key(key) -> bool:
    """A key worth quoting in a message (others may be another file's contents)."""
    return isinstance(key, str) and _KEY_NAME.fullmatch(key) is not None


def _build_dataclass(cls, value, path: str, problems: list[str], where: Path | None = None):
    prefix = f"{path}." if path else ""
    if not isinstance(value, dict):
        problems.append(f"{path or 'top level'}: expected a mapping, got {_describe(value)}")
        return _MISSING
    if getattr(cls, "ROLE", None) is not None:
        return _build_section(cls, value, path, problems, where)
    n0 = len(problems)
    hints = typing.get_type_hints(cls)
    known = {f.name: f for f in dataclasses.fields(cls)}
    odd = 0
    for key in value:
        if key not in known:
            if not _looks_like_key(key):
                odd += 1  # never echoed: it may be a line of some other file
                continue
            hint = ", ".join(sorted(known))
            problems.append(f"{prefix}{key}: unknown key (known keys here: {hint})")
    if odd:
        problems.append(f"{path or 'top level'}: {odd} key(s) that are no key names (letters, digits, "
                        "'_', '.' and '-'); is this a scenario file?")
    kwargs = {}
    for name in known:
        if name in value:
            converted = _convert(hints[name], value[name], f"{prefix}{name}", problems, where)
            if converted is not _MISSING:
                kwargs[name] = converted
    return _construct(cls, kwargs, prefix, problems, clean=len(problems) == n0)


def _key_text(key) -> str:
    return key if isinstance(key, str) else _describe(key)


def _build_section(cls, value: dict, path: str, problems: list[str], where: Path | None):
    """A component section: ``kind``, the loop's keys, and the kind's own settings."""
    n0 = len(problems)
    role = cls.ROLE
    own = [f.name for f in dataclasses.fields(cls) if f.name not in ("settings",)]
    kind = value.get("kind", cls.kind)
    instance = None
    if isinstance(kind, registry.Given):
        try:
            kind, instance = registry.given_kind(role, kind.obj)
        except PluginError as exc:
            problems.append(f"{path}.kind: {exc}")
            return _MISSING
        value = {**value, "kind": kind}
    loop_part = {k: v for k, v in value.items() if k in own}
    rest = {k: v for k, v in value.items() if k not in own}
    section = _build_dataclass_fields(cls, loop_part, path, problems, where)
    try:
        if not isinstance(kind, str):
            return _MISSING
        component = registry.resolve(role, kind, [where] if where is not None else [])
    except PluginError as exc:
        problems.append(f"{path}.kind: {exc}")
        return _MISSING
    if instance is not None:
        if rest:
            problems.append(f"{path}: {', '.join(sorted(map(_key_text, rest)))}: settings given with an "
                            f"instance (it is constructed already; give its class to set them)")
            return _MISSING
        settings = GivenInstance(instance)
    else:
        settings = component_settings_from(component, rest, path, problems, where)
    if section is _MISSING or settings is _MISSING or len(problems) != n0:
        return _MISSING
    return dataclasses.replace(section, settings=settings)


def _build_dataclass_fields(cls, value: dict, path: str, problems: list[str], where):
    prefix = f"{path}." if path else ""
    n0 = len(problems)
    hints = typing.get_type_hints(cls)
    kwargs = {}
    for name, v in value.items():
        converted = _convert(hints[name], v, f"{prefix}{name}", problems, where)
        if converted is not _MISSING:
            kwargs[name] = converted
    return _construct(cls, kwargs, prefix, problems, clean=len(problems) == n0)


def component_settings_from(component, options: dict, path: str, problems: list[str], where=None):
    """The settings object of ``component`` (a class) from a section's remaining keys."""
    prefix = f"{path}." if path else ""
    settings_cls = getattr(component, "Settings", None)
    if settings_cls is not None and dataclasses.is_dataclass(settings_cls):
        return _build_dataclass(settings_cls, options, path, problems, where)
    names, var_kw = registry.accepted_keys(component)
    bad = [k for k in options if not var_kw and k not in names]
    for key in bad:
        hint = ", ".join(sorted(["kind"] + list(names)))
        problems.append(f"{prefix}{_key_text(key)}: unknown key (known keys here: {hint})")
    # a plug-in without a Settings class: each value checked against the constructor's
    # annotation, else against the type of its plain default (an int passes for a float)
    types = registry.constructor_types(component)
    checked = {}
    n0 = len(problems)
    for key, v in options.items():
        tp = types.get(key) if isinstance(key, str) else None
        checked[key] = v if tp is None else _convert(tp, v, f"{prefix}{key}", problems, where)
    if bad or len(problems) != n0:
        return _MISSING
    return PluginOptions(MappingProxyType({**registry.plain_defaults(component), **checked}))


def bounds_problems(data, path: str = "") -> list[str]:
    """Keys, strings, integers and lists beyond :mod:`harness.scenario.limits`
    in a merged scenario mapping, before anything is built from it (so no
    message ever quotes an unbounded value)."""
    problems: list[str] = []

    def walk(node, where, depth):
        if len(problems) >= 20:
            return
        if depth > L.MAX_YAML_DEPTH:
            problems.append(f"{where or 'top level'}: nested deeper than {L.MAX_YAML_DEPTH} levels")
            return
        if isinstance(node, dict):
            prefix = f"{where}." if where else ""
            for key, value in node.items():
                if not isinstance(key, str):
                    problems.append(f"{prefix}{_short(key)}: a key must be a string")
                elif len(key) > L.MAX_KEY_CHARS:
                    problems.append(f"{prefix}{_short_text(key, 40)}: key longer than {L.MAX_KEY_CHARS} characters")
                elif "\0" in key:
                    problems.append(f"{prefix}{_short(key)}: the key holds a NUL character")
                else:
                    walk(value, f"{prefix}{key}", depth + 1)
        elif isinstance(node, (list, tuple)):
            if len(node) > L.MAX_LIST_ITEMS:
                problems.append(f"{where}: a list of {len(node)} items (at most {L.MAX_LIST_ITEMS})")
                return
            for i, item in enumerate(node):
                walk(item, f"{where}[{i}]", depth + 1)
        elif isinstance(node, str):
            if len(node) > L.MAX_STRING_CHARS:
                problems.append(f"{where}: a string of {len(node)} characters (at most {L.MAX_STRING_CHARS})")
            elif "\0" in node:
                problems.append(f"{where}: {_short(node)} holds a NUL character")
        elif isinstance(node, int) and not isinstance(node, bool):
            if abs(node) > L.MAX_INT_MAGNITUDE:
                problems.append(f"{where}: {_short(node, 30)} is too large (at most {L.MAX_INT_MAGNITUDE:.0e} in magnitude)")

    walk(data, path, 0)
    return problems


# -------------------------------------------------------------------- public API


def _path_exists(path) -> bool:
    """``Path.exists`` that says True for a path it cannot stat for another
    reason (too long, a loop, no permission), so that the reader reports it."""
    try:
        os.stat(path)
    except (FileNotFoundError, NotADirectoryError):
        return False
    except (OSError, ValueError):
        return True
    return True


def _aircraft_mapping(value, scenario_dir: Path | None, problems: list[str]):
    """``aircraft`` may name a file in ``aircraft/`` (or a path) or be a mapping."""
    if isinstance(value, dict):
        return value
    if not isinstance(value, str) or not value.strip():
        problems.append(f"aircraft: expected an aircraft name or mapping, got {_describe(value)}")
        return None
    if "\0" in value or len(value) > L.MAX_STRING_CHARS:
        problems.append(f"aircraft: not a usable aircraft name or path: {_describe(value)}")
        return None
    candidates = []
    if value.endswith((".yaml", ".yml")) or "/" in value:
        path = Path(value)
        if not path.is_absolute() and scenario_dir is not None:
            candidates.append(scenario_dir / path)
        candidates.append(path)
    else:
        candidates.append(data_dir("aircraft") / f"{value}.yaml")
    for cand in candidates:
        if _path_exists(cand):
            return load_yaml_mapping(cand)
    known = sorted(p.stem for p in data_dir("aircraft").glob("*.yaml"))
    problems.append(f"aircraft: unknown aircraft {_describe(value)} (known: {', '.join(known) or 'none'})")
    return None


#: the true-state lateral hold's gains, once ``aircraft.wing_leveler.*``
_WING_LEVELER_GAINS = ("roll_p", "roll_d", "heading_p", "yaw_rate_d")


def _legacy_wing_leveler(data: dict, problems: list[str]) -> None:
    """``aircraft.wing_leveler`` (the spelling of run folders written before the lateral axis was
    a component) moved to ``lateral.*`` of ``true_state_hold``, so that such a folder re-runs."""
    ac = data.get("aircraft")
    if not isinstance(ac, dict) or "wing_leveler" not in ac:
        return
    gains = ac.pop("wing_leveler")
    lateral = data.setdefault("lateral", {})
    if not isinstance(gains, dict) or not isinstance(lateral, dict):
        problems.append(f"aircraft.wing_leveler: expected a mapping of {', '.join(_WING_LEVELER_GAINS)}, "
                        f"got {_describe(gains)}")
        return
    if lateral.get("kind", "true_state_hold") != "true_state_hold":
        problems.append(f"aircraft.wing_leveler: the gains of lateral.kind true_state_hold, given with "
                        f"lateral.kind {_describe(lateral.get('kind'))} (set lateral.* instead)")
        return
    for key, value in gains.items():
        if key not in _WING_LEVELER_GAINS:
            problems.append(f"aircraft.wing_leveler.{key}: unknown key (known keys here: "
                            f"{', '.join(sorted(_WING_LEVELER_GAINS))}; now lateral.{key})")
        elif key in lateral and lateral[key] != value:
            problems.append(f"aircraft.wing_leveler.{key}: {_describe(value)} and lateral.{key}: "
                            f"{_describe(lateral[key])} set the same gain (lateral.{key} is its name now)")
        else:
            lateral[key] = value


def build_scenario(data: dict, scenario_dir: Path | None = None) -> Scenario:
    """Validate a merged scenario mapping and build the frozen Scenario.

    ``scenario_dir`` is searched for ``"module:Class"`` plug-ins (before ``sys.path``)
    and relative aircraft files.
    """
    problems: list[str] = bounds_problems(data)
    if problems:
        raise ScenarioError(problems)
    data = copy.deepcopy(data)
    data.pop("extends", None)
    if "aircraft" in data:
        mapping = _aircraft_mapping(data["aircraft"], scenario_dir, problems)
        if mapping is None:
            data.pop("aircraft")
        else:
            data["aircraft"] = mapping
    _legacy_wing_leveler(data, problems)
    dirs = data.get("plugin_dirs", ())
    dirs = [d for d in dirs if isinstance(d, str)] if isinstance(dirs, (list, tuple)) else []
    with registry.searching(dirs):      # plug-ins are resolved while the sections are built
        scenario = _build_dataclass(Scenario, data, "", problems, scenario_dir)
    if problems:
        raise ScenarioError(problems)
    return scenario


def load_scenario_data(path, overrides=()) -> dict:
    """The merged mapping of a scenario file, its ``extends`` chain and overrides."""
    path = Path(path)
    check_input_path(path)
    return _with_overrides(_resolve_extends(path), safe_resolve(path).parent, overrides)


def _with_overrides(data: dict, folder: Path | None, overrides) -> dict:
    if isinstance(data.get("aircraft"), str):
        # so that ``--set aircraft.camera_offset_x_m=...`` merges onto the named file
        problems: list[str] = []
        mapping = _aircraft_mapping(data["aircraft"], folder, problems)
        if problems:
            raise ScenarioError(problems)
        data["aircraft"] = mapping
    items = [parse_override(item) if isinstance(item, str) else _given_override(*item) for item in overrides]
    return apply_overrides(data, items)


#: what a YAML file can hold; any other ``kind`` value is a class or an instance given in Python
_YAML_VALUES = (str, int, float, bool, type(None), list, tuple, dict, registry.Given)


def _given_kinds(section):
    """``section`` with a class or instance ``kind`` wrapped for loading (:class:`registry.Given`)."""
    if isinstance(section, Mapping) and not isinstance(section.get("kind"), _YAML_VALUES):
        return {**section, "kind": registry.Given(section["kind"])}
    return section


def _given_override(path, value):
    path = list(path)
    if _is_kind(path) and not isinstance(value, _YAML_VALUES):
        return path, registry.Given(value)
    if len(path) == 1 and path[0] in SECTION_CLASSES:
        return path, _given_kinds(value)
    return path, value


def scenario_data_from_mapping(mapping: Mapping, overrides=()) -> dict:
    """The merged mapping of a scenario given as a mapping (the Python API's dict), its
    ``extends`` (a shipped name, or a file relative to the working folder) and overrides."""
    data = {k: (_given_kinds(v) if k in SECTION_CLASSES else v) for k, v in mapping.items()}
    parent = data.pop("extends", None)
    if parent is not None:
        if not isinstance(parent, str) or not parent.strip() or "\0" in parent or len(parent) > L.MAX_STRING_CHARS:
            raise ScenarioError(f"extends: expected a shipped scenario's name or a file path, got {_describe(parent)}")
        parent_path = scenario_reference(parent, Path.cwd())
        if not _path_exists(parent_path):
            raise ScenarioError(f"extends: file not found: {_describe(parent)} ({_shipped_hint()})")
        check_input_path(parent_path)
        data = deep_merge(_resolve_extends(parent_path), data)
    return _with_overrides(data, None, overrides)


def scenario_path(name_or_path) -> Path:
    """A scenario file: a path as given, else a shipped scenario's name (``headwind5``)."""
    path = Path(name_or_path)
    if path.suffix in (".yaml", ".yml") or path.exists() or len(path.parts) > 1:
        return path
    return data_dir("scenarios") / f"{name_or_path}.yaml"


def scenario_reference(ref: str, folder: Path) -> Path:
    """The file a scenario names by ``extends`` or a sweep by ``base``: ``ref`` relative to
    ``folder`` (or absolute), else, for a bare name that is no file there, the shipped
    scenario of that name (``headwind5``)."""
    path = Path(ref)
    if not path.is_absolute():
        path = Path(folder) / path
    if not _path_exists(path) and "/" not in ref and not ref.endswith((".yaml", ".yml")):
        return scenario_path(ref)
    return path


def shipped_scenarios() -> list[str]:
    """The names of the shipped scenarios (``harness list``)."""
    return sorted(p.stem for p in data_dir("scenarios").glob("*.yaml"))


def _shipped_hint() -> str:
    return "shipped scenarios: " + ", ".join(shipped_scenarios())


def sweep_path(name_or_path) -> Path:
    """A sweep file: a path as given, else a shipped sweep's name (``smoke``)."""
    path = Path(name_or_path)
    if path.suffix in (".yaml", ".yml") or path.exists() or len(path.parts) > 1:
        return path
    return data_dir("scenarios") / "sweeps" / f"{name_or_path}.yaml"


def load_scenario(path, overrides=()) -> Scenario:
    """Load, merge, override and validate a scenario file.

    Parameters
    ----------
    path : str, Path or mapping
        a scenario file, the name of a shipped scenario (``"headwind5"``), or a mapping that
        holds what a file would (``extends`` names a shipped scenario or a file relative to
        the working folder; a section's ``kind`` may also be a class or an instance).
    overrides : iterable of ``"key.path=value"`` strings or ``(path_list, value)``
    """
    if isinstance(path, Mapping):
        return build_scenario(scenario_data_from_mapping(path, overrides))
    given, path = path, scenario_path(path)
    if not _path_exists(path) and "\0" not in str(path):
        shown = repr(str(given)) if path != Path(str(given)) else short_path(path)   # a name, or a path
        raise ScenarioError(f"{shown}: no such file or shipped scenario ({_shipped_hint()})")
    data = load_scenario_data(path, overrides)
    return build_scenario(data, safe_resolve(path).parent)


def scenario_to_dict(s) -> dict:
    """A plain mapping of a Scenario (or any config dataclass), fully resolved;
    a component section's settings are flattened into the section."""
    if dataclasses.is_dataclass(s) and getattr(s, "ROLE", None) is not None:
        out = {f.name: scenario_to_dict(getattr(s, f.name)) for f in dataclasses.fields(s)
               if f.name != "settings"}
        out.update({k: scenario_to_dict(v) for k, v in settings_kwargs(resolved_settings(s)).items()})
        return out
    if dataclasses.is_dataclass(s):
        return {f.name: scenario_to_dict(getattr(s, f.name)) for f in dataclasses.fields(s)}
    if isinstance(s, tuple):
        return [scenario_to_dict(v) for v in s]
    if isinstance(s, Mapping):
        return {k: scenario_to_dict(v) for k, v in s.items()}
    return s


def scenario_to_yaml(s: Scenario) -> str:
    """YAML of the fully resolved scenario; loading it gives the same Scenario."""
    return dump_yaml(scenario_to_dict(s))


def with_overrides(s: Scenario, overrides) -> Scenario:
    """Re-validate a Scenario with extra ``(path_list, value)`` overrides."""
    data = scenario_to_dict(s)
    for role in SECTION_CLASSES:      # an instance given in Python stays that instance
        settings = getattr(s, role).settings
        if isinstance(settings, GivenInstance):
            data[role]["kind"] = registry.Given(settings.instance)
    return build_scenario(apply_overrides(data, [_given_override(*item) for item in overrides]))


# ----------------------------------------------------------------- key reference


def _default_text(f: dataclasses.Field) -> str:
    if f.default is not dataclasses.MISSING:
        v = f.default
    elif f.default_factory is not dataclasses.MISSING:
        v = f.default_factory()
        if isinstance(v, tuple) and v and dataclasses.is_dataclass(v[0]):
            return f"{len(v)} entries"
        if isinstance(v, C.ModelParams):
            return "the airframe's"
    else:
        return "required"
    if v is None:
        return "none"
    if isinstance(v, tuple):
        return "[" + ", ".join(map(str, v)) + "]" if v else "none"
    if isinstance(v, bool):
        return str(v).lower()
    if isinstance(v, float) and v.is_integer() and abs(v) < 1e6:
        return f"{v:g}"
    return str(v)


def _reference_rows(cls, prefix: str, rows: list, kind: str | None = None) -> None:
    hints = typing.get_type_hints(cls)
    for f in dataclasses.fields(cls):
        spec = spec_of(f)
        if spec is None:
            continue
        tp, _ = _unwrap_optional(hints[f.name])
        key = f"{prefix}{f.name}"
        if dataclasses.is_dataclass(tp) and tp is not C.ModelParams:
            _reference_rows(tp, key + ".", rows, kind)
            if getattr(tp, "ROLE", None) is not None:
                kinds: dict = {}
                for name in registry.builtin_kinds(tp.ROLE):
                    settings_cls = getattr(registry.resolve(tp.ROLE, name), "Settings", None)
                    if settings_cls is not None:
                        kinds.setdefault(settings_cls, []).append(name)
                for settings_cls, names in kinds.items():
                    _reference_rows(settings_cls, key + ".", rows, ", ".join(names))
            continue
        doc = f"({kind}) {spec.doc}" if kind else spec.doc
        rows.append((key, doc, spec.unit, _default_text(f), spec.bounds_text()))


def key_reference() -> list[tuple[str, str, str, str, str]]:
    """``(key, meaning, unit, default, allowed)`` of every scenario key, from the declarations.

    A component section lists its ``kind``, the loop's keys, then each
    built-in kind's own settings (``(mpc)`` in the meaning names the kinds
    that take the key).
    """
    rows: list = []
    _reference_rows(Scenario, "", rows)
    return rows


def keys_markdown() -> str:
    """The README's scenario key table."""
    lines = ["| key | meaning | unit | default | allowed |", "| --- | --- | --- | --- | --- |"]
    for key, doc, unit, default, bounds in key_reference():
        cells = [f"`{key}`", doc, unit, f"`{default}`" if default else "", bounds]
        lines.append("| " + " | ".join(c.replace("|", "\\|") for c in cells) + " |")
    return "\n".join(lines) + "\n"


# ------------------------------------------------------------------- sweep files

#: The keys a sweep document may hold (everything else is a typo).
SWEEP_KEYS = ("base", "name", "grid", "points", "samples", "set", "where")


def load_sweep_file(path, text: str | None = None) -> dict:
    """Read and check a sweep file's own keys (the scenarios it makes are
    validated by :mod:`harness.sweep`, point by point).

    A sweep file holds ``base`` (a scenario file, relative to the sweep file or
    absolute), an optional ``name`` (default: the file's stem), ``grid`` (a
    mapping of scenario key paths to non-empty lists of values, crossed), an
    optional ``points`` (a list of override mappings, crossed with the grid)
    and an optional ``samples`` (points drawn from ranges and choices, crossed
    with both; see :mod:`harness.scenario.sampling`); at least one of
    ``grid``, ``points`` and ``samples`` must be present. Two optional keys
    change what is flown without changing the points: ``set`` (a mapping of
    key paths to values every point takes on top of its own overrides) and
    ``where`` (a mapping of key paths to a value or a list of values: only the
    points whose resolved value is among them are flown; a grid or points key
    that ``where`` pins may be ``set``: the arm replaces that value on the
    points, ``estimator.kind: prior`` on the quantized points, say). Neither enters a
    point's identity, so a sweep with them flies the same points, seeds and run
    ids as the file without them: the arms of a paired comparison.

    ``text``: read this instead of the file (the file's text amended; ``path`` still places
    the sweep: relative paths and the default name).

    Returns
    -------
    dict
        ``path`` (the resolved sweep file), ``text`` (its contents), ``name``,
        ``base`` (the resolved base scenario path), ``grid`` (key path ->
        list, in file order), ``points`` (list of mappings; ``[]`` if absent),
        ``samples`` (the checked section, or None if absent), ``set`` (key path
        -> value, flattened; ``{}`` if absent) and ``where`` (key path -> list
        of values; ``{}`` if absent).

    Raises
    ------
    ScenarioError
        One line per problem, naming the key and the offending value.
    """
    path = sweep_path(path)
    if text is None:
        data, text = _load_yaml_mapping_text(path)
    else:                      # the file's text as amended (harness sweep --set): read as if it were the file's
        data = parse_yaml_text(text, short_path(path))
        if not isinstance(data, dict):
            raise ScenarioError(f"{path}: top level must be a mapping of keys, got {type(data).__name__}")
    sweep_dir = safe_resolve(path).parent
    problems: list[str] = []
    for key in data:
        if key not in SWEEP_KEYS:
            problems.append(
                f"{_short_text(key)}: unknown key in a sweep file (known keys: {', '.join(sorted(SWEEP_KEYS))})"
            )

    base = data.get("base", _MISSING)
    base_path = None
    if base is _MISSING:
        problems.append("base: missing (the scenario file the sweep varies)")
    elif not isinstance(base, str) or not base.strip():
        problems.append(f"base: expected a scenario file path, got {_describe(base)}")
    else:
        if "\0" in base or len(base) > L.MAX_STRING_CHARS:
            problems.append(f"base: not a usable file path: {_describe(base)} (from {path.name})")
            base_path = None
        elif not _path_exists(base_path := scenario_reference(base, sweep_dir)):
            problems.append(f"base: file not found: {_describe(base)} (from {path.name}; {_shipped_hint()})")
        else:
            try:
                check_input_path(base_path)
                base_path = safe_resolve(base_path)
            except ScenarioError as exc:
                problems.append(f"base: {_describe(base)} (from {path.name}): "
                                f"{exc.problems[0].rpartition(': ')[2]}")
                base_path = None

    name = data.get("name", path.stem)
    if not isinstance(name, str) or not name.strip():
        problems.append(f"name: expected a non-empty string, got {_describe(name)}")
    elif "/" in name or "\\" in name or name in (".", ".."):
        # the name becomes a folder (results/sweeps/<name>/)
        problems.append(f"name: {_describe(name)} must not contain path separators")
    elif len(name) > L.MAX_SWEEP_NAME_CHARS:
        problems.append(f"name: {_describe(name)} is longer than {L.MAX_SWEEP_NAME_CHARS} characters")
    elif not re.fullmatch(L.NAME_PATTERN, name):
        problems.append(f"name: {_describe(name)} is not a safe folder name (letters, digits, '.', '_' "
                        "and '-' only, not starting with '.')")

    grid = data.get("grid", {})
    if grid is None:
        grid = {}
    if not isinstance(grid, dict):
        problems.append(f"grid: expected a mapping of key paths to lists of values, got {_describe(grid)}")
        grid = {}
    problems.extend(bounds_problems(grid, "grid"))
    if problems:
        raise ScenarioError([f"{path}: {p}" for p in problems])
    for key, values in grid.items():
        bad = _sweep_key_problem(f"grid.{key}", key)
        if bad:
            problems.append(bad)
            continue
        if not isinstance(values, list):
            problems.append(f"grid.{key}: expected a non-empty list of values, got {_describe(values)}")
        elif not values:
            problems.append(f"grid.{key}: empty list (an axis needs at least one value)")
        else:
            seen = {}
            for i, v in enumerate(values):
                c = _canonical(v)
                if c in seen:
                    problems.append(f"grid.{key}[{i}]: {_describe(v)} repeats grid.{key}[{seen[c]}]")
                seen.setdefault(c, i)
    keys = [k for k in grid if isinstance(k, str)]
    for k in keys:
        for other in keys:
            if other != k and k.startswith(other + "."):
                problems.append(f"grid.{k}: overlaps grid key {other!r} (set it inside {other} instead)")

    points = data.get("points", [])
    if points is None:
        points = []
    if not isinstance(points, list):
        problems.append(f"points: expected a list of override mappings, got {_describe(points)}")
        points = []
    problems.extend(bounds_problems(points, "points"))
    if problems:
        raise ScenarioError([f"{path}: {p}" for p in problems])
    seen_points = {}
    for i, point in enumerate(points):
        if not isinstance(point, dict) or not point:
            problems.append(f"points[{i}]: expected a non-empty mapping of key paths to values, got {_describe(point)}")
            continue
        for key in point:
            bad = _sweep_key_problem(f"points[{i}].{key}", key)
            if bad:
                problems.append(bad)
            elif key in grid:
                problems.append(f"points[{i}].{key}: also a grid key (set it in one place)")
        c = _canonical(point)
        if c in seen_points:
            problems.append(f"points[{i}]: repeats points[{seen_points[c]}]")
        seen_points.setdefault(c, i)

    samples = None
    if data.get("samples") is not None:
        from harness.scenario.sampling import check_samples

        problems.extend(bounds_problems(data["samples"], "samples"))
        if not problems:
            taken = {k: "a grid key" for k in grid if isinstance(k, str)}
            for i, point in enumerate(points):
                if isinstance(point, dict):
                    taken.update({k: f"set by points[{i}]" for k in point if isinstance(k, str) and k not in taken})
            samples, sample_problems = check_samples(data["samples"], taken)
            problems.extend(sample_problems)
    elif "samples" in data:
        problems.append("samples: empty (give n and ranges or choices, or remove it)")

    set_overrides, where = _set_and_where(data, grid, points, samples)
    problems.extend(set_overrides.pop(_PROBLEMS, []) + where.pop(_PROBLEMS, []))

    if not grid and not points and not samples and not any(k in data for k in ("grid", "points", "samples")):
        problems.append("grid: missing (a sweep needs grid, points or samples)")
    elif not grid and not points and not samples and not problems:
        problems.append("grid: no values to sweep (grid and points are both empty)")
    if problems:
        raise ScenarioError([f"{path}: {p}" for p in problems])
    return {
        "path": safe_resolve(path),
        "text": text,
        "name": name,
        "base": base_path,
        "grid": dict(grid),
        "points": list(points),
        "samples": samples,
        "set": set_overrides,
        "where": where,
    }


_PROBLEMS = object()


def _set_and_where(data: dict, grid: dict, points: list, samples: dict | None) -> tuple[dict, dict]:
    """A sweep file's ``set`` (flattened key path -> value) and ``where`` (key path -> list of
    values), each with its problems under the key :data:`_PROBLEMS`."""
    def leaf_keys(key, values):
        """The key paths a swept key sets: a section's partial mappings set their leaves."""
        out = [f"{key}.{'.'.join(map(str, path))}" for v in values if isinstance(v, dict)
               for path, _ in _leaves([], v)]
        return out or [key]

    taken = {}
    for k, values in grid.items():
        if isinstance(k, str):
            taken.update({leaf: "a grid key" for leaf in leaf_keys(k, values if isinstance(values, list) else [])})
    for i, point in enumerate(points):
        if isinstance(point, dict):
            for k, v in point.items():
                if isinstance(k, str):
                    taken.update({leaf: f"set by points[{i}]" for leaf in leaf_keys(k, [v]) if leaf not in taken})
    if samples:
        for k in samples.get("ranges", {}):
            taken.setdefault(k, "sampled")
        for k, values in samples.get("choices", {}).items():
            for leaf in leaf_keys(k, values):
                taken.setdefault(leaf, "sampled")
    out_set, out_where = {_PROBLEMS: []}, {_PROBLEMS: []}
    #: grid or points keys the where section pins: set may replace their value (an arm)
    pinned = set(data["where"]) if isinstance(data.get("where"), dict) else set()
    raw = data.get("set")
    if "set" in data and (not isinstance(raw, dict) or not raw):
        out_set[_PROBLEMS].append(f"set: expected a non-empty mapping of key paths to values, got {_describe(raw)}")
    elif raw:
        out_set[_PROBLEMS].extend(bounds_problems(raw, "set"))
        flat = {".".join(map(str, path)): value for path, value in _leaves([], raw)} if not out_set[_PROBLEMS] else {}
        for key, value in flat.items():
            bad = _sweep_key_problem(f"set.{key}", key)
            if not bad and key.split(".")[0] in ("seed", "name", "extends"):
                bad = (f"set.{key}: not settable for every point (the points keep the file's seeds and names; "
                       "sweep seed in the grid instead)")
            clash = next((f"{where_} ({t})" for t, where_ in taken.items()
                          if t == key or key.startswith(t + ".") or t.startswith(key + ".")), None)
            if bad:
                out_set[_PROBLEMS].append(bad)
            elif clash and (clash.startswith("sampled") or key not in pinned):
                hint = "" if clash.startswith("sampled") else \
                    f"; with where: {{{key}: VALUE}} the arm replaces that value on its points"
                out_set[_PROBLEMS].append(f"set.{key}: also {clash}: the sweep varies it (set it in one place{hint})")
            else:
                out_set[key] = value
    raw = data.get("where")
    if "where" in data and (not isinstance(raw, dict) or not raw):
        out_where[_PROBLEMS].append(f"where: expected a non-empty mapping of key paths to values, got {_describe(raw)}")
    elif raw:
        out_where[_PROBLEMS].extend(bounds_problems(raw, "where"))
        for key, value in (raw.items() if not out_where[_PROBLEMS] else ()):
            bad = _sweep_key_problem(f"where.{key}", key) if isinstance(key, str) else \
                f"where: {_describe(key)}: expected a key path"
            values = value if isinstance(value, list) else [value]
            if bad:
                out_where[_PROBLEMS].append(bad)
            elif not values:
                out_where[_PROBLEMS].append(f"where.{key}: empty list (no point would be flown)")
            else:
                out_where[key] = values
    return out_set, out_where
