"""Sampled sweeps: the ``samples:`` section of a sweep file.

::

    samples:
      n: 200                 # how many points to draw
      method: sobol          # sobol (default) | lhs | random   (scipy.stats.qmc)
      ranges:                # uniform on [lo, hi]; both bounds integers -> integer values
        wind.headwind_mps: [-2.5, 7.5]
        weight_lb: [1900, 2550]
      choices:               # drawn uniformly; a mapping is merged into its section, as in grid:
        camera: [{width_px: 320, height_px: 240}, {width_px: 640, height_px: 480}]

One dimension of the unit cube per range and per choice key, in that order
(ranges first, each in file order); the engine is seeded from a hash of the
sweep's name, so the same file always gives the same points, whatever the
worker count. A float is kept to 6 significant digits (clipped to its range),
so the values in summary.csv and the run ids do not depend on the last bit of
the generator's arithmetic. With ``sobol`` the first ``n`` points do not
depend on ``n``: raising ``n`` and ``--resume`` keeps the runs already done.

This module imports numpy and scipy only inside :func:`draw_samples` (a run's
process imports :mod:`harness.sweep.execute`, and must start without numpy).
"""

from __future__ import annotations

import hashlib
import math

#: ``samples.method`` values
METHODS = ("sobol", "lhs", "random")
DEFAULT_METHOD = "sobol"
#: the keys a ``samples:`` section may hold
SAMPLES_KEYS = ("n", "method", "ranges", "choices")
#: significant digits kept of a sampled float
FLOAT_DIGITS = 6


def _is_int(v) -> bool:
    return isinstance(v, int) and not isinstance(v, bool)


def _is_number(v) -> bool:
    return (isinstance(v, (int, float)) and not isinstance(v, bool)
            and math.isfinite(v))


def check_samples(section, taken: dict[str, str]) -> tuple[dict | None, list[str]]:
    """Check a sweep file's ``samples:`` section.

    Parameters
    ----------
    section
        The parsed YAML value of ``samples``.
    taken : dict
        Key paths set elsewhere in the sweep file (grid and points) -> where
        (``"a grid key"``), so a sampled key cannot be set twice.

    Returns
    -------
    (samples, problems)
        ``samples`` is ``{"n", "method", "ranges": {key: (lo, hi)}, "choices":
        {key: [values]}}`` or None when there are problems; ``problems`` are
        one line each, naming the key (``samples.ranges.weight_lb: ...``).
    """
    from harness.scenario.messages import (canonical as _canonical, describe_value as _describe,  # noqa: F401
                                          short_text as _short_text, short_value as _short,
                                          sweep_key_problem as _sweep_key_problem)

    problems: list[str] = []
    if not isinstance(section, dict):
        return None, [f"samples: expected a mapping with n and ranges or choices, got {_describe(section)}"]
    for key in section:
        if key not in SAMPLES_KEYS:
            problems.append(f"samples.{_short_text(key)}: unknown key in samples "
                            f"(known keys: {', '.join(SAMPLES_KEYS)})")
    n = section.get("n")
    if "n" not in section:
        problems.append("samples.n: missing (how many points to draw)")
    elif not _is_int(n) or n < 1:
        problems.append(f"samples.n: expected a positive integer, got {_describe(n)}")
    method = section.get("method", DEFAULT_METHOD)
    if not isinstance(method, str) or method not in METHODS:
        problems.append(f"samples.method: {_describe(method)} is not a sampling method "
                        f"(expected one of {', '.join(METHODS)})")

    ranges: dict = {}
    raw_ranges = section.get("ranges", {})
    if raw_ranges is None:
        raw_ranges = {}
    if not isinstance(raw_ranges, dict):
        problems.append(f"samples.ranges: expected a mapping of key paths to [lo, hi], got {_describe(raw_ranges)}")
        raw_ranges = {}
    for key, bounds in raw_ranges.items():
        where = f"samples.ranges.{_short_text(key)}"
        bad = _sweep_key_problem(where, key)
        if bad:
            problems.append(bad)
            continue
        if (not isinstance(bounds, list) or len(bounds) != 2
                or not all(_is_number(b) for b in bounds)):
            problems.append(f"{where}: expected [lo, hi], two finite numbers, got {_short(bounds)}")
            continue
        lo, hi = bounds
        if lo > hi:
            problems.append(f"{where}: lo {lo!r} is greater than hi {hi!r}")
        elif not math.isfinite(float(hi) - float(lo)):
            problems.append(f"{where}: [{lo!r}, {hi!r}] is too wide a range")
        else:
            ranges[key] = (lo, hi)

    choices: dict = {}
    raw_choices = section.get("choices", {})
    if raw_choices is None:
        raw_choices = {}
    if not isinstance(raw_choices, dict):
        problems.append(f"samples.choices: expected a mapping of key paths to lists of values, "
                        f"got {_describe(raw_choices)}")
        raw_choices = {}
    for key, values in raw_choices.items():
        where = f"samples.choices.{_short_text(key)}"
        bad = _sweep_key_problem(where, key)
        if bad:
            problems.append(bad)
            continue
        if not isinstance(values, list):
            problems.append(f"{where}: expected a non-empty list of values, got {_describe(values)}")
            continue
        if not values:
            problems.append(f"{where}: empty list (a choice needs at least one value)")
            continue
        seen: dict = {}
        for i, v in enumerate(values):
            c = _canonical(v)
            if c in seen:
                problems.append(f"{where}[{i}]: {_describe(v)} repeats {where}[{seen[c]}]")
            seen.setdefault(c, i)
            if isinstance(v, dict) and not v:
                problems.append(f"{where}[{i}]: empty mapping (nothing to set)")
        choices[key] = list(values)

    if not raw_ranges and not raw_choices and not any(
            p.startswith(("samples.ranges", "samples.choices")) for p in problems):
        problems.append("samples: nothing to sample (give ranges or choices)")
    # a key is set in one place only: not twice in samples, not also by grid or points
    mine = [(k, "ranges") for k in raw_ranges if isinstance(k, str)] + \
           [(k, "choices") for k in raw_choices if isinstance(k, str)]
    for i, (k, part) in enumerate(mine):
        for other, other_part in mine[:i]:
            if k == other or k.startswith(other + ".") or other.startswith(k + "."):
                problems.append(f"samples.{part}.{k}: overlaps samples.{other_part}.{other} (sample it in one place)")
        for other, what in taken.items():
            if k == other or k.startswith(other + ".") or other.startswith(k + "."):
                problems.append(f"samples.{part}.{k}: also {what} ({other}); set it in one place")
    if problems:
        return None, problems
    return {"n": n, "method": method, "ranges": ranges, "choices": choices}, []


def sample_seed(sweep_name: str) -> int:
    """The sampling engine's seed: a 64-bit hash of the sweep name."""
    return int(hashlib.sha256(f"samples\n{sweep_name}".encode()).hexdigest()[:16], 16)


def unit_points(method: str, n: int, d: int, seed: int):
    """``n`` points in the unit cube [0, 1)^d (an n x d numpy array)."""
    import inspect
    import warnings

    import numpy as np
    from scipy.stats import qmc

    if d == 0:
        return np.zeros((n, 0))
    if method == "random":
        return np.random.default_rng(seed).random((n, d))
    engine_cls = {"sobol": qmc.Sobol, "lhs": qmc.LatinHypercube}[method]
    # scipy >= 1.15 calls the seed ``rng``; older ones ``seed``
    kw = "rng" if "rng" in inspect.signature(engine_cls).parameters else "seed"
    engine = engine_cls(d, scramble=True, **{kw: np.random.default_rng(seed)})
    with warnings.catch_warnings():
        # Sobol' balance needs n a power of two; any n is still a low-discrepancy prefix
        warnings.filterwarnings("ignore", message=".*balance properties.*")
        return np.asarray(engine.random(n))


def scale_range(u: float, lo, hi):
    """A unit-interval value on [lo, hi]: an integer when both bounds are, else a float
    of :data:`FLOAT_DIGITS` significant digits; always within the bounds."""
    if _is_int(lo) and _is_int(hi):
        return lo + min(int(u * (hi - lo + 1)), hi - lo)
    v = float(lo) + float(u) * (float(hi) - float(lo))
    v = float(f"{v:.{FLOAT_DIGITS}g}")
    return min(max(v, float(lo)), float(hi))


def draw_samples(samples: dict, sweep_name: str) -> list[dict]:
    """The sampled overrides, one mapping per point: range keys, then choice
    keys (a choice's value as written, a mapping included), in file order."""
    ranges, choices = samples["ranges"], samples["choices"]
    d = len(ranges) + len(choices)
    u = unit_points(samples["method"], samples["n"], d, sample_seed(sweep_name))
    out = []
    for row in u:
        point = {}
        for j, (key, (lo, hi)) in enumerate(ranges.items()):
            point[key] = scale_range(float(row[j]), lo, hi)
        for j, (key, values) in enumerate(choices.items(), start=len(ranges)):
            point[key] = values[min(int(float(row[j]) * len(values)), len(values) - 1)]
        out.append(point)
    return out


def sampled_keys(samples: dict | None) -> list[str]:
    """The section's key paths as written (``camera``, not ``camera.width_px``)."""
    if not samples:
        return []
    return list(samples["ranges"]) + list(samples["choices"])
