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

import yaml

from harness import config as C
from harness.errors import ScenarioError
from harness.experiment import limits as L
from harness.experiment.safe_read import check_input_path, read_text_bounded, safe_resolve
from harness.experiment.storage import short_path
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


def deep_merge(base: dict, override: dict) -> dict:
    """Merge ``override`` into a copy of ``base``; mappings merge key by key."""
    out = copy.deepcopy(base)
    for key, value in override.items():
        if isinstance(value, dict) and isinstance(out.get(key), dict):
            out[key] = deep_merge(out[key], value)
        else:
            out[key] = copy.deepcopy(value)
    return out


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
    parent_path = Path(parent)
    if not parent_path.is_absolute():
        parent_path = path.parent / parent_path
    if not _path_exists(parent_path):
        raise ScenarioError(f"extends: file not found: {_describe(parent)} (from {path.name})")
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


def apply_override(data: dict, path: list[str], value) -> dict:
    out = copy.deepcopy(data)
    node = out
    for part in path[:-1]:
        child = node.get(part)
        if not isinstance(child, dict):
            child = {}
            node[part] = child
        node = child
    if isinstance(value, dict) and isinstance(node.get(path[-1]), dict):
        node[path[-1]] = deep_merge(node[path[-1]], value)
    else:
        node[path[-1]] = value
    return out


# ---------------------------------------------------------------- typed building


def _short_text(text, limit: int = L.MAX_VALUE_CHARS) -> str:
    text = str(text)
    return text if len(text) <= limit else text[: limit - 3] + "..."


def _short(value, limit: int = L.MAX_VALUE_CHARS) -> str:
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


def _describe(value) -> str:
    if isinstance(value, str):
        return _short(value)
    if isinstance(value, (dict, list)):
        return f"a {type(value).__name__}"
    return _short(value)


def _unwrap_optional(tp):
    origin = typing.get_origin(tp)
    if origin in (typing.Union, types.UnionType):
        args = [a for a in typing.get_args(tp) if a is not type(None)]
        if len(args) == 1:
            return args[0], True
    return tp, False


def _convert(tp, value, path: str, problems: list[str]):
    """Convert a YAML value to the annotated type, appending problems."""
    tp, optional = _unwrap_optional(tp)
    if value is None:
        if optional:
            return None
        problems.append(f"{path}: expected {_type_name(tp)}, got null")
        return _MISSING
    if dataclasses.is_dataclass(tp):
        return _build_dataclass(tp, value, path, problems)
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
        items = [_convert(item_tp, v, f"{path}[{i}]", problems) for i, v in enumerate(value)]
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


_KEY_NAME = re.compile(r"[A-Za-z0-9_.-]{1,64}")


def _looks_like_key(key) -> bool:
    """A key worth quoting in a message (others may be another file's contents)."""
    return isinstance(key, str) and _KEY_NAME.fullmatch(key) is not None


def _build_dataclass(cls, value, path: str, problems: list[str]):
    prefix = f"{path}." if path else ""
    if not isinstance(value, dict):
        problems.append(f"{path or 'top level'}: expected a mapping, got {_describe(value)}")
        return _MISSING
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
    for name, f in known.items():
        if name in value:
            converted = _convert(hints[name], value[name], f"{prefix}{name}", problems)
            if converted is not _MISSING:
                kwargs[name] = converted
    try:
        return cls(**kwargs)
    except TypeError:
        return _MISSING


# -------------------------------------------------------------- value validation


def _check_range(problems, path, value, lo=None, hi=None, lo_open=False, hi_open=False, what=""):
    if value is None:
        return
    bad = False
    if lo is not None and (value < lo or (lo_open and value == lo)):
        bad = True
    if hi is not None and (value > hi or (hi_open and value == hi)):
        bad = True
    if bad:
        lo_s = "(" if lo_open else "["
        hi_s = ")" if hi_open else "]"
        rng = f"{lo_s}{'-inf' if lo is None else lo}, {'inf' if hi is None else hi}{hi_s}"
        problems.append(f"{path}: {_short(value)} is outside {rng}{what}")


def validate(s: C.Scenario) -> list[str]:
    """Check values that are well-typed but impossible. Returns problem lines."""
    p: list[str] = []
    if not s.name.strip():
        p.append("name: must not be empty")
    _check_range(p, "seed", s.seed, 0, 2**31 - 1)
    if s.plant.kind not in ("jsbsim", "linear"):
        p.append(f"plant.kind: expected 'jsbsim' or 'linear', got {s.plant.kind!r}")
    cam = s.camera
    _check_range(p, "camera.width_px", cam.width_px, 0, 10000, lo_open=True)
    _check_range(p, "camera.height_px", cam.height_px, 0, 10000, lo_open=True)
    _check_range(p, "camera.hfov_deg", cam.hfov_deg, 0, 180, True, True)
    _check_range(p, "camera.vfov_deg", cam.vfov_deg, 0, 180, True, True)
    _check_range(p, "camera.fps", cam.fps, 0, 1000, lo_open=True)
    _check_range(p, "sim.dt_s", s.sim.dt_s, 0, 0.1, lo_open=True)
    if cam.fps > 0 and s.sim.dt_s > 0:
        ratio = (1.0 / cam.fps) / s.sim.dt_s
        if ratio < 1 - 1e-9 or abs(ratio - round(ratio)) > 1e-6:
            p.append(
                f"camera.fps: {cam.fps!r} gives a frame period of {1.0 / cam.fps:.6g} s, "
                f"not a whole number of physics steps of sim.dt_s = {s.sim.dt_s!r} s"
            )
    rw = s.runway
    _check_range(p, "runway.width_m", rw.width_m, 0, 500, lo_open=True)
    _check_range(p, "runway.length_m", rw.length_m, 0, 10000, lo_open=True)
    _check_range(p, "runway.marker_depth_m", rw.marker_depth_m, 0, 100, lo_open=True)
    if not (0 < rw.marker_distance_m < rw.length_m - rw.marker_depth_m):
        p.append(
            f"runway.marker_distance_m: {rw.marker_distance_m!r} must lie inside the runway "
            f"(0, {rw.length_m - rw.marker_depth_m:g}) m"
        )
    levels = {}
    for key in ("background_level", "runway_level", "marker_level"):
        v = getattr(rw, key)
        _check_range(p, f"runway.{key}", v, 0, 255)
        levels[key] = v
    if len(set(levels.values())) != 3:
        p.append(f"runway: background, runway and marker grey levels must differ, got {levels}")
    st = s.start
    if st.distance_m <= 0:
        p.append(
            f"start.distance_m: {st.distance_m!r} puts the aircraft at or past the runway "
            "beginning (must be > 0)"
        )
    _check_range(p, "start.distance_m", st.distance_m, None, 20000)
    _check_range(p, "start.airspeed_mps", st.airspeed_mps, 15, 80)
    _check_range(p, "start.pitch_deg", st.pitch_deg, -30, 30)
    _check_range(p, "start.pitch_rate_degps", st.pitch_rate_degps, -30, 30)
    _check_range(p, "glide_slope.ratio", s.glide_slope.ratio, 2, 100)
    if s.glide_slope.ratio > 0 and st.distance_m > 0:
        h0 = st.distance_m / s.glide_slope.ratio + st.height_offset_m
        if h0 <= 2.0:
            p.append(
                f"start.height_offset_m: {st.height_offset_m!r} puts the aircraft {h0:.3g} m "
                "above the ground (must be > 2 m)"
            )
    ws = s.wind
    _check_range(p, "wind.headwind_mps", ws.headwind_mps, -30, 30)
    if st.airspeed_mps - ws.headwind_mps <= 5:
        p.append(
            f"wind.headwind_mps: {ws.headwind_mps!r} leaves a ground speed of "
            f"{st.airspeed_mps - ws.headwind_mps:g} m/s (must be > 5 m/s)"
        )
    _check_range(p, "wind.turbulence.severity", ws.turbulence.severity, 0, 7)
    for i, g in enumerate(ws.gusts):
        _check_range(p, f"wind.gusts[{i}].t_s", g.t_s, 0, None)
        _check_range(p, f"wind.gusts[{i}].magnitude_mps", g.magnitude_mps, 0, 30)
        _check_range(p, f"wind.gusts[{i}].ramp_s", g.ramp_s, 0, 60, lo_open=True)
        _check_range(p, f"wind.gusts[{i}].steady_s", g.steady_s, 0, 60)
        if g.direction not in ("head", "tail", "up", "down"):
            p.append(f"wind.gusts[{i}].direction: expected 'head', 'tail', 'up' or 'down', got {g.direction!r}")
    _check_range(p, "wind.turbulence.wind_at_20ft_mps", ws.turbulence.wind_at_20ft_mps, 0, 40)
    ac = s.aircraft
    if ac.elevator_min_deg >= 0 or ac.elevator_max_deg <= 0:
        p.append(
            f"aircraft: elevator range [{ac.elevator_min_deg}, {ac.elevator_max_deg}] deg must "
            "contain 0"
        )
    if not (ac.min_weight_lb <= s.weight_lb <= ac.max_weight_lb):
        p.append(
            f"weight_lb: {s.weight_lb!r} is outside the {ac.name} limits "
            f"[{ac.min_weight_lb:g}, {ac.max_weight_lb:g}] lb"
        )
    est = s.estimator
    if est.kind not in ("quantized", "basic", "oracle"):
        p.append(f"estimator.kind: expected 'quantized', 'basic' or 'oracle', got {est.kind!r}")
    _check_range(p, "estimator.start_s", est.start_s, 0, None)
    _check_range(p, "estimator.iterations", est.iterations, 1, 100)
    _check_range(p, "estimator.observability_index", est.observability_index, 2, 2,
                 what=" (the model's observability index is 2)")
    if est.weighting not in ("interval", "none"):
        p.append(f"estimator.weighting: expected 'interval' or 'none', got {est.weighting!r}")
    w = est.window
    if not (w == "all" or (isinstance(w, int) and not isinstance(w, bool) and w >= C.MIN_ESTIMATOR_WINDOW)):
        p.append(f"estimator.window: expected 'all' or an integer >= {C.MIN_ESTIMATOR_WINDOW} frames, got {w!r}")
    ctl = s.controller
    _check_range(p, "controller.horizon", ctl.horizon, 2, 2000)
    _check_range(p, "controller.elevator_limit_deg", ctl.elevator_limit_deg, 0, 30, lo_open=True)
    if ctl.elevator_limit_deg > min(-ac.elevator_min_deg, ac.elevator_max_deg):
        p.append(
            f"controller.elevator_limit_deg: {ctl.elevator_limit_deg!r} exceeds the airframe's "
            f"elevator range [{ac.elevator_min_deg:g}, {ac.elevator_max_deg:g}] deg"
        )
    _check_range(p, "controller.engage_s", ctl.engage_s, 0, None)
    _check_range(p, "controller.state_lag_frames", ctl.state_lag_frames, 0, 500)
    if ctl.engage_s < est.start_s:
        p.append(
            f"controller.engage_s: {ctl.engage_s!r} is before estimator.start_s = {est.start_s!r}"
            " (the MPC needs an estimate)"
        )
    if ctl.terminal not in ("soft", "hard"):
        p.append(f"controller.terminal: expected 'soft' or 'hard', got {ctl.terminal!r}")
    _check_range(p, "controller.terminal_penalty", ctl.terminal_penalty, 0, None, lo_open=True)
    ex = s.excitation
    times = [step.t_s for step in ex.steps]
    if any(b < a for a, b in zip(times, times[1:])):
        p.append(f"excitation.steps: times must be non-decreasing, got {times}")
    for i, step in enumerate(ex.steps):
        _check_range(p, f"excitation.steps[{i}].t_s", step.t_s, 0, None)
        _check_range(p, f"excitation.steps[{i}].elevator_deg", step.elevator_deg * ex.amplitude_scale,
                     -ctl.elevator_limit_deg, ctl.elevator_limit_deg, what=" (scaled, deg)")
    _check_range(p, "excitation.amplitude_scale", ex.amplitude_scale, 0, 10)
    so = s.stop
    _check_range(p, "stop.max_time_s", so.max_time_s, 0, 3600, lo_open=True)
    _check_range(p, "stop.ground_time_s", so.ground_time_s, 0, 60)
    _check_range(p, "stop.crash_sink_mps", so.crash_sink_mps, 0, None, lo_open=True)
    _check_range(p, "stop.hard_landing_sink_mps", so.hard_landing_sink_mps, 0, None, lo_open=True)
    _check_range(p, "stop.lost_frames", so.lost_frames, 1, None)
    f = s.faults
    for key in ("dropout_prob", "salt_prob", "duplicate_prob", "occlusion_fraction"):
        _check_range(p, f"faults.{key}", getattr(f, key), 0, 1)
    _check_range(p, "faults.dropout_burst_frames", f.dropout_burst_frames, 1, 10000)
    _check_range(p, "faults.noise_sigma", f.noise_sigma, 0, 255)
    _check_range(p, "faults.blur_px", f.blur_px, 0, 50)
    p.extend(validate_limits(s))
    return p


def validate_limits(s: C.Scenario) -> list[str]:
    """The bounds of :mod:`harness.experiment.limits` a scenario must keep:
    a safe folder name, physics steps per frame, physics steps and frames per run."""
    p: list[str] = []
    name = s.name
    if name.strip():
        if len(name) > L.MAX_NAME_CHARS:
            p.append(f"name: {_short(name)} is longer than {L.MAX_NAME_CHARS} characters")
        elif not re.fullmatch(L.NAME_PATTERN, name):
            p.append(f"name: {_short(name)} is not a safe folder name (letters, digits, '.', '_' "
                     "and '-' only, not starting with '.')")
    fps, dt, t_max = s.camera.fps, s.sim.dt_s, s.stop.max_time_s
    if fps > 0 and dt > 0:
        per_frame = (1.0 / fps) / dt
        if per_frame > L.MAX_STEPS_PER_FRAME * (1 + 1e-9):
            p.append(f"sim.dt_s: {dt!r} gives {per_frame:.6g} physics steps per camera frame at "
                     f"camera.fps = {fps!r} (at most {L.MAX_STEPS_PER_FRAME})")
        elif t_max > 0 and t_max / dt > L.MAX_PHYSICS_STEPS * (1 + 1e-9):
            p.append(f"sim.dt_s: {dt!r} with stop.max_time_s = {t_max!r} asks for {t_max / dt:.6g} "
                     f"physics steps (at most {L.MAX_PHYSICS_STEPS:,})")
        if t_max > 0 and t_max * fps > L.MAX_FRAMES * (1 + 1e-9):
            p.append(f"stop.max_time_s: {t_max!r} at camera.fps = {fps!r} asks for {t_max * fps:.6g} "
                     f"camera frames (at most {L.MAX_FRAMES:,})")
    return p


def bounds_problems(data, path: str = "") -> list[str]:
    """Keys, strings, integers and lists beyond :mod:`harness.experiment.limits`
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


def build_scenario(data: dict, scenario_dir: Path | None = None) -> C.Scenario:
    """Validate a merged scenario mapping and build the frozen Scenario."""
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
    scenario = _build_dataclass(C.Scenario, data, "", problems)
    if scenario is not _MISSING and not problems:
        problems.extend(validate(scenario))
    if problems:
        raise ScenarioError(problems)
    return scenario


def load_scenario_data(path, overrides=()) -> dict:
    """The merged mapping of a scenario file, its ``extends`` chain and overrides."""
    path = Path(path)
    check_input_path(path)
    data = _resolve_extends(path)
    if isinstance(data.get("aircraft"), str):
        # so that ``--set aircraft.camera_offset_x_m=...`` merges onto the named file
        problems: list[str] = []
        mapping = _aircraft_mapping(data["aircraft"], safe_resolve(path).parent, problems)
        if problems:
            raise ScenarioError(problems)
        data["aircraft"] = mapping
    for item in overrides:
        key, value = parse_override(item) if isinstance(item, str) else item
        data = apply_override(data, key, value)
    return data


def load_scenario(path, overrides=()) -> C.Scenario:
    """Load, merge, override and validate a scenario file.

    Parameters
    ----------
    path : str or Path
    overrides : iterable of ``"key.path=value"`` strings or ``(path_list, value)``
    """
    path = Path(path)
    data = load_scenario_data(path, overrides)
    return build_scenario(data, safe_resolve(path).parent)


def scenario_to_dict(s) -> dict:
    """A plain mapping of a Scenario (or any config dataclass), fully resolved."""
    if dataclasses.is_dataclass(s):
        return {f.name: scenario_to_dict(getattr(s, f.name)) for f in dataclasses.fields(s)}
    if isinstance(s, tuple):
        return [scenario_to_dict(v) for v in s]
    return s


def scenario_to_yaml(s: C.Scenario) -> str:
    """YAML of the fully resolved scenario; loading it gives the same Scenario."""
    return dump_yaml(scenario_to_dict(s))


def with_overrides(s: C.Scenario, overrides) -> C.Scenario:
    """Re-validate a Scenario with extra ``(path_list, value)`` overrides."""
    data = scenario_to_dict(s)
    for key, value in overrides:
        data = apply_override(data, list(key), value)
    return build_scenario(data)


# ------------------------------------------------------------------- sweep files

#: The keys a sweep document may hold (everything else is a typo).
SWEEP_KEYS = ("base", "name", "grid", "points")


def _sweep_key_problem(where: str, key) -> str | None:
    """A grid or point key must be a dotted scenario key path."""
    if not isinstance(key, str) or not key.strip():
        return f"{where}: expected a scenario key path such as wind.headwind_mps, got {_describe(key)}"
    if any(not part.strip() for part in key.split(".")):
        return f"{where}: {key!r} has an empty part (expected a key path such as wind.headwind_mps)"
    if key.split(".")[0] == "extends":
        return f"{where}: {key!r} cannot be swept (name the file as base instead)"
    return None


def _canonical(value) -> str:
    import json

    return json.dumps(value, sort_keys=True, separators=(",", ":"), default=str)


def load_sweep_file(path) -> dict:
    """Read and check a sweep file's own keys (the scenarios it makes are
    validated by :mod:`harness.sweep`, point by point).

    A sweep file holds ``base`` (a scenario file, relative to the sweep file or
    absolute), an optional ``name`` (default: the file's stem), ``grid`` (a
    mapping of scenario key paths to non-empty lists of values, crossed) and an
    optional ``points`` (a list of override mappings, crossed with the grid);
    at least one of ``grid`` and ``points`` must be present.

    Returns
    -------
    dict
        ``path`` (the resolved sweep file), ``text`` (its contents), ``name``,
        ``base`` (the resolved base scenario path), ``grid`` (key path ->
        list, in file order) and ``points`` (list of mappings; ``[]`` if absent).

    Raises
    ------
    ScenarioError
        One line per problem, naming the key and the offending value.
    """
    path = Path(path)
    data, text = _load_yaml_mapping_text(path)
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
        base_path = Path(base)
        if not base_path.is_absolute():
            base_path = sweep_dir / base_path
        if "\0" in base or len(base) > L.MAX_STRING_CHARS:
            problems.append(f"base: not a usable file path: {_describe(base)} (from {path.name})")
            base_path = None
        elif not _path_exists(base_path):
            problems.append(f"base: file not found: {_describe(base)} (from {path.name})")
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

    if not grid and not points and "grid" not in data and "points" not in data:
        problems.append("grid: missing (a sweep needs grid or points)")
    elif not grid and not points and not problems:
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
    }
