"""What a sweep is made of: its points and plan, the status of a run, the default figure axes.

Shared by :mod:`harness.sweep.execute` (which plans and flies a sweep) and
:mod:`harness.sweep.figures` (which draws it), so that neither imports the other's
internals.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

_MISSING = object()

#: Default heatmap axes and panel key.
DEFAULT_X_KEY = "wind.headwind_mps"
DEFAULT_Y_KEY = "camera.width_px"
DEFAULT_PANEL_KEY = "estimator.kind"
#: ``status`` values
OK, FAILED = "ok", "failed"


@dataclass(frozen=True)
class SweepPoint:
    """One run of a sweep.

    Attributes
    ----------
    index : int
        Position in the sweep (points outermost, then samples, then grid axes
        in file order).
    run_id : str
        ``p<index>-<hash8>``; the run folder's name.
    overrides : dict
        Dotted key path -> value, flattened (``camera: {width_px: 320}`` gives
        ``camera.width_px``), in application order; ``seed`` only if swept.
    seed : int
        The run's seed (swept, or derived from the hash).
    data : dict
        The merged scenario mapping the run is built from.
    resolved : dict
        The fully resolved scenario (defaults filled in), for figure axes.
    sample : int or None
        Which drawn sample of a sampled sweep the point holds (None without
        ``samples:``).
    """

    index: int
    run_id: str
    overrides: dict
    seed: int
    data: dict
    resolved: dict
    sample: int | None = None


@dataclass
class SweepPlan:
    name: str
    path: Path
    text: str
    base: Path
    grid: dict
    points: list[SweepPoint]
    #: points dropped because an earlier point resolves to the same values, and the like
    warnings: list[str] = field(default_factory=list)
    #: the checked ``samples:`` section (None for a grid/points sweep)
    samples: dict | None = None
    #: flattened key paths the samples set (``camera.width_px`` for a ``camera`` choice), in order
    sampled_keys: list[str] = field(default_factory=list)
    #: the file's ``set``: key path -> value every point takes, outside the points' identity
    set_overrides: dict = field(default_factory=dict)
    #: the file's ``where``: key path -> the values a flown point's resolved value is among
    where: dict = field(default_factory=dict)

    @property
    def scenario_dir(self) -> Path:
        return self.base.parent

    @property
    def axis_keys(self) -> list[str]:
        """Every key path some point overrides (``seed`` apart), in first-seen
        order: the columns of summary.csv before ``seed``."""
        keys: list[str] = []
        seen: set = set()
        for p in self.points:
            for k in p.overrides:
                if k != "seed" and k not in seen:
                    seen.add(k)
                    keys.append(k)
        return keys


def _flatten(mapping: dict, prefix: str = "") -> dict:
    """``{a: {b: 1}, c.d: 2}`` -> ``{"a.b": 1, "c.d": 2}`` (mappings only; lists stay)."""
    out = {}
    for key, value in mapping.items():
        path = f"{prefix}{key}"
        if isinstance(value, dict):
            out.update(_flatten(value, path + "."))
        else:
            out[path] = value
    return out


def _lookup(mapping: dict, dotted: str, default=None):
    node = mapping
    for part in dotted.split("."):
        if not isinstance(node, dict) or part not in node:
            return default
        node = node[part]
    return node


def axis_value(point: SweepPoint, key: str):
    """The value a point runs with for an axis key: the resolved scenario's
    (defaults included), or the override itself for a key the resolved
    scenario does not hold (a plug-in's option); None when neither has it."""
    value = _lookup(point.resolved, key, _MISSING)
    if value is _MISSING:
        return point.overrides.get(key)
    return value
