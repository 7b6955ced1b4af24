"""A sweep's figures and report.md, drawn so that they never mislead.

- A heatmap never pools over an axis it does not show: every other key the
  sweep varies gets a panel per value (small multiples), found as the fewest
  keys that make every cell hold a single value of every axis; what is still
  pooled (a swept ``seed``, a sampled sweep's sampled keys, panel keys beyond
  :data:`MAX_PANELS` panels) is named in the title. Each cell shows its value
  and its n; axes and colour bars are labelled in words with units
  (:data:`KEY_LABELS`, falling back to the key path and its unit).
- A sampled sweep gets the landing rate against each sampled key (binned,
  Wilson 95 % intervals, a line per estimator) and a scatter of its two most
  influential keys coloured by outcome (a panel per estimator).
- report.md gives every outcome's rate with its Wilson 95 % interval per
  estimator, the per-cell table of the heatmaps, and the sampled keys' bins.

Matplotlib without pyplot (``Figure`` + ``FigureCanvasAgg``); numpy and
matplotlib are imported inside the drawing functions only.
"""

from __future__ import annotations

import functools
import hashlib
import io
import json
import math
from pathlib import Path

from harness.runfolder import storage
from harness.sweep.plan import (DEFAULT_PANEL_KEY, DEFAULT_X_KEY, DEFAULT_Y_KEY, FAILED, SweepPlan,
                                           _flatten, axis_value)

#: key path -> axis label in words, with units
KEY_LABELS = {
    "wind.headwind_mps": "headwind [m/s]",
    "wind.turbulence": "turbulence",
    "wind.turbulence.enabled": "turbulence on",
    "wind.turbulence.severity": "turbulence severity [0-7]",
    "wind.turbulence.wind_at_20ft_mps": "turbulence wind at 20 ft [m/s]",
    "start.distance_m": "start distance [m]",
    "start.airspeed_mps": "start airspeed [m/s]",
    "start.height_offset_m": "start height above the slope [m]",
    "weight_lb": "weight [lb]",
    "camera": "camera resolution",
    "camera.width_px": "image width [px]",
    "camera.height_px": "image height [px]",
    "camera.fps": "frame rate [1/s]",
    "estimator.kind": "estimator",
    "estimator.window": "estimator window [frames]",
    "estimator.iterations": "estimator iterations",
    "controller.kind": "controller",
    "controller.horizon": "MPC horizon [frames]",
    "excitation.amplitude_scale": "excitation amplitude [x nominal]",
    "stop.max_time_s": "time limit [s]",
    "seed": "seed",
}
#: heatmap metrics: (cell key, label in words with units, colour map, fixed limits)
HEATMAP_METRICS = (
    ("success_rate", "landing rate (landed / runs)", "RdYlGn", (0.0, 1.0)),
    ("gs_error_rms_deg", "glide-slope error, rms [deg]", "viridis", None),
)
#: more panels than this and the last panel keys are pooled instead (and named)
MAX_PANELS = 24
#: outcome colours of the scatter (anything else grey, failed runs black)
OUTCOME_COLOURS = {
    "landed": "#2ca02c", "hard_landing": "#ff7f0e", "undershoot": "#9467bd", "nose_first": "#8c564b",
    "crash": "#d62728", "lost_runway": "#7f7f7f", "timeout": "#1f77b4",
    "runway_excursion": "#e377c2", "side_load": "#bcbd22", "banked_contact": "#17becf",
}
#: the outcome a failed run (no summary) is counted under
FAILED_OUTCOME = "failed (run error)"
#: vector formats ``--format`` may add to the PNGs
VECTOR_FORMATS = ("pdf", "svg")
#: z for a two-sided 95 % interval
Z95 = 1.959963984540054


# -------------------------------------------------------------------- helpers


def _is_number(v) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool)


@functools.lru_cache(maxsize=1)
def _units() -> dict:
    try:
        from harness.scenario.loader import key_reference

        return {key: unit for key, _doc, unit, _default, _bounds in key_reference()}
    except Exception:  # a label is never worth a failed report
        return {}


def label(key: str) -> str:
    """An axis label in words with units: :data:`KEY_LABELS`, else the key path
    and the unit the key reference gives it (``controller.engage_s [s]``)."""
    if key in KEY_LABELS:
        return KEY_LABELS[key]
    unit = _units().get(key, "")
    return f"{key} [{unit}]" if unit else key


def fmt_value(v) -> str:
    if isinstance(v, bool):
        return "yes" if v else "no"
    if _is_number(v):
        return f"{v:g}"
    if v is None:
        return "–"
    text = str(v)
    return text if len(text) <= 40 else text[:37] + "..."


def _sorted_values(values):
    vals = list(dict.fromkeys(values))
    if all(_is_number(v) for v in vals):
        return sorted(vals)
    return sorted(vals, key=lambda v: (str(type(v)), str(v)))


def _vkey(v) -> str:
    return json.dumps(v, sort_keys=True, default=str)


def wilson_interval(k: int, n: int, z: float = Z95) -> tuple[float, float]:
    """Wilson score interval of a proportion k/n (95 % for the default z);
    (nan, nan) for n == 0."""
    if n <= 0:
        return (float("nan"), float("nan"))
    p = k / n
    z2 = z * z
    denom = 1.0 + z2 / n
    centre = (p + z2 / (2 * n)) / denom
    half = z * math.sqrt(p * (1 - p) / n + z2 / (4 * n * n)) / denom
    # exact ends where the algebra says so (rounding would leave 1e-17 outside the rate)
    lo = 0.0 if k == 0 else max(0.0, centre - half)
    hi = 1.0 if k == n else min(1.0, centre + half)
    return (min(lo, p), max(hi, p))


def rate_text(k: int, n: int) -> str:
    """``k/n = rate [lo, hi]`` with the Wilson 95 % interval, or "–" for no runs."""
    if n == 0:
        return "–"
    lo, hi = wilson_interval(k, n)
    return f"{k}/{n} = {k / n:.2f} [{lo:.2f}, {hi:.2f}]"


def outcome_of(row: dict) -> str:
    """A run's outcome for counting: its summary's, or :data:`FAILED_OUTCOME`."""
    if row.get("status") == FAILED:
        return FAILED_OUTCOME
    return str(row.get("outcome") or "") or FAILED_OUTCOME


def _landed(row: dict) -> bool:
    from harness.interfaces import SUCCESS_OUTCOMES  # numpy-free sweep children (see execute._child_main)

    return row.get("status") != FAILED and row.get("outcome") in SUCCESS_OUTCOMES


def outcome_order(rows) -> list[str]:
    """Every outcome the harness knows (in its order), then any other seen, then failed."""
    from harness.interfaces import Outcome

    known = [str(o) for o in Outcome]
    seen = {outcome_of(r) for r in rows}
    extra = sorted(seen - set(known) - {FAILED_OUTCOME})
    return known + extra + ([FAILED_OUTCOME] if FAILED_OUTCOME in seen else [])


def _save(fig, out_dir: Path, stem: str, formats=()) -> list[Path]:
    """``stem.png`` and one file per vector format, written atomically."""
    written = []
    for ext in ("png",) + tuple(f for f in formats if f in VECTOR_FORMATS):
        buf = io.BytesIO()
        fig.savefig(buf, format=ext, dpi=110)
        path = Path(out_dir) / f"{stem}.{ext}"
        storage.write_bytes_atomic(path, buf.getvalue())
        written.append(path)
    return written


def _new_figure(width: float, height: float):
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(width, height), layout="constrained")
    FigureCanvasAgg(fig)
    return fig


# ------------------------------------------------------------ the sweep's axes


def varying_keys(plan: SweepPlan) -> list[str]:
    """Axis keys whose resolved value differs between points, in column order
    (``seed`` last when it is swept)."""
    keys = [k for k in plan.axis_keys if len({_vkey(axis_value(p, k)) for p in plan.points}) > 1]
    if any("seed" in p.overrides for p in plan.points) and len({p.seed for p in plan.points}) > 1:
        keys.append("seed")
    return keys


def _value(point, key):
    """A point's value of a key, hashable (a list or mapping as its JSON text)."""
    v = point.seed if key == "seed" else axis_value(point, key)
    return _vkey(v) if isinstance(v, (list, dict)) else v


def group_keys(plan: SweepPlan) -> list[str]:
    """The keys a sampled sweep's results are split by: the varying keys that
    are not sampled (an estimator per line and panel)."""
    sampled = set(plan.sampled_keys)
    return [k for k in varying_keys(plan) if k not in sampled and k != "seed"]


def choose_heatmap_axes(plan: SweepPlan):
    """The heatmap's x and y keys and its first panel key, or None when there is
    nothing to map (a sampled sweep whose grid and points vary fewer than two
    numeric keys: its figures are the rate and scatter plots instead).

    The defaults (headwind x camera width, a panel per estimator) when the
    sweep varies either of them; otherwise the first varying numeric key paths
    (in file order), so any two-axis sweep gets a useful map. Sampled keys are
    never axes.
    """
    sampled = set(plan.sampled_keys)
    varying = [k for k in varying_keys(plan)
               if k not in ("seed", DEFAULT_PANEL_KEY) and k not in sampled
               and all(_is_number(_value(p, k)) for p in plan.points)]
    if plan.samples and len(varying) < 2:
        return None
    x, y = DEFAULT_X_KEY, DEFAULT_Y_KEY
    if x not in varying and y not in varying:
        rest = list(varying)
        x = rest.pop(0) if rest else x
        y = rest.pop(0) if rest else y
    elif x not in varying:
        x = next((k for k in varying if k != y), x)
    elif y not in varying:
        y = next((k for k in varying if k != x), y)
    return x, y, DEFAULT_PANEL_KEY


def _varies_within(plan: SweepPlan, shown: list[str], key: str) -> bool:
    """Do some two points that agree on every ``shown`` key differ in ``key``?"""
    cells: dict = {}
    for p in plan.points:
        cell = tuple(_vkey(_value(p, k)) for k in shown)
        cells.setdefault(cell, set()).add(_vkey(_value(p, key)))
        if len(cells[cell]) > 1:
            return True
    return False


def heatmap_layout(plan: SweepPlan, x_key: str, y_key: str, panel_key: str = DEFAULT_PANEL_KEY,
                   max_panels: int = MAX_PANELS) -> dict:
    """What a heatmap shows and what it pools.

    Returns ``{"panels": [keys with a panel per value combination],
    "pooled": [varying keys a cell still mixes, named in the title],
    "sampled": bool (the sampled keys are pooled)}``.
    """
    sampled = set(plan.sampled_keys)
    varying = varying_keys(plan)
    candidates = [k for k in ([panel_key] if panel_key in varying else []) + varying
                  if k not in (x_key, y_key, "seed") and k not in sampled]
    candidates = list(dict.fromkeys(candidates))
    shown = [x_key, y_key]
    panels: list[str] = []
    for k in candidates:
        if _varies_within(plan, shown + panels, k):
            panels.append(k)
    while panels and len({tuple(_vkey(_value(p, k)) for k in panels) for p in plan.points}) > max_panels:
        panels.pop()
    shown += panels
    pooled = [k for k in candidates + (["seed"] if "seed" in varying else [])
              if k not in shown and _varies_within(plan, shown, k)]
    has_sampled = any(_varies_within(plan, shown, k) for k in plan.sampled_keys)
    return {"panels": panels, "pooled": pooled, "sampled": has_sampled}


def pooled_text(plan: SweepPlan, layout: dict) -> str:
    """The title's line naming what a cell pools (empty when nothing is)."""
    parts = []
    if "seed" in layout["pooled"]:
        parts.append("seeds")
    parts += [label(k) for k in layout["pooled"] if k != "seed"]
    if layout["sampled"]:
        from harness.scenario.sampling import sampled_keys

        parts.append("the sampled " + ", ".join(label(k) for k in sampled_keys(plan.samples)))
    return "pooled over " + "; ".join(parts) if parts else ""


# --------------------------------------------------------------------- cells


def aggregate(plan: SweepPlan, rows: list[dict], keys: list[str]) -> dict:
    """Per value combination of ``keys`` (a tuple): runs, failed, landed,
    success_rate (failed runs count as not landed), the mean
    gs_error_rms_deg of the runs reporting one and how many do (gs_n), and
    the count of each outcome."""
    by_id = {p.run_id: p for p in plan.points}
    cells: dict = {}
    for r in rows:
        p = by_id.get(r["run_id"])
        if p is None:
            continue
        key = tuple(_value(p, k) for k in keys)
        c = cells.setdefault(key, {"runs": 0, "failed": 0, "landed": 0, "gs": [], "outcomes": {}})
        c["runs"] += 1
        c["failed"] += r.get("status") == FAILED
        c["landed"] += _landed(r)
        o = outcome_of(r)
        c["outcomes"][o] = c["outcomes"].get(o, 0) + 1
        gs = r.get("gs_error_rms_deg")
        if r.get("status") != FAILED and _is_number(gs) and math.isfinite(gs):
            c["gs"].append(float(gs))
    for c in cells.values():
        c["success_rate"] = c["landed"] / c["runs"]
        c["gs_n"] = len(c["gs"])
        c["gs_error_rms_deg"] = sum(c["gs"]) / len(c["gs"]) if c["gs"] else float("nan")
    return cells


def aggregate_cells(plan: SweepPlan, rows: list[dict], x_key: str, y_key: str, panel_key: str) -> dict:
    """Per (panel, y, x) cell, as :func:`aggregate` (the old interface)."""
    return aggregate(plan, rows, [panel_key, y_key, x_key])


# ------------------------------------------------------------------- heatmaps


def write_heatmaps(plan: SweepPlan, rows: list[dict], out_dir: Path, x_key: str = DEFAULT_X_KEY,
                   y_key: str = DEFAULT_Y_KEY, panel_key: str = DEFAULT_PANEL_KEY, formats=()) -> list[Path]:
    """``out_dir/heatmap_<metric>.png`` (and .pdf/.svg) of :func:`heatmap_figures`."""
    written = []
    for metric, fig in heatmap_figures(plan, rows, x_key, y_key, panel_key):
        written += _save(fig, out_dir, f"heatmap_{metric}", formats)
    return written


def _panel_title(keys, values) -> str:
    """``key: value`` of every panel key: on one line for up to two, else one a line."""
    parts = [f"{label(k)}: {fmt_value(v)}" for k, v in zip(keys, values)]
    return (", " if len(parts) <= 2 else "\n").join(parts)


def heatmap_figures(plan: SweepPlan, rows: list[dict], x_key: str = DEFAULT_X_KEY, y_key: str = DEFAULT_Y_KEY,
                    panel_key: str = DEFAULT_PANEL_KEY, max_panels: int = MAX_PANELS) -> list[tuple]:
    """``[(metric, Figure)]`` per :data:`HEATMAP_METRICS`: x_key across, y_key
    up, a panel per value combination of every other axis a cell would mix
    (:func:`heatmap_layout`), each cell annotated with its value and n, the
    title naming whatever is still pooled."""
    import numpy as np
    from matplotlib import colormaps
    from matplotlib.colors import Normalize

    if not rows:
        return []
    layout = heatmap_layout(plan, x_key, y_key, panel_key, max_panels)
    pkeys = layout["panels"]
    cells = aggregate(plan, rows, pkeys + [y_key, x_key])
    ys = _sorted_values(k[-2] for k in cells)
    xs = _sorted_values(k[-1] for k in cells)
    ysk, xsk = [_vkey(v) for v in ys], [_vkey(v) for v in xs]
    combos = sorted({k[:-2] for k in cells}, key=lambda c: tuple(
        _sorted_values(kk[i] for kk in cells).index(c[i]) for i in range(len(c))))
    n_first = len({c[0] for c in combos}) if pkeys else 1
    ncols = max(1, min(n_first, 4, len(combos)))
    nrows = math.ceil(len(combos) / ncols)
    pooled = pooled_text(plan, layout)
    figures = []
    for metric, title, cmap_name, limits in HEATMAP_METRICS:
        n_key = "runs" if metric == "success_rate" else "gs_n"
        grids = []
        for combo in combos:
            g = np.full((len(ys), len(xs)), np.nan)
            n = np.zeros((len(ys), len(xs)), dtype=int)
            for key, c in cells.items():
                if key[:-2] == combo:
                    i, j = ysk.index(_vkey(key[-2])), xsk.index(_vkey(key[-1]))
                    g[i, j], n[i, j] = c[metric], c[n_key]
            grids.append((g, n))
        finite = np.concatenate([g[np.isfinite(g)] for g, _ in grids])
        vmin, vmax = limits if limits else ((float(finite.min()), float(finite.max())) if finite.size else (0, 1))
        if vmax <= vmin:
            vmax = vmin + 1e-9
        norm, cmap = Normalize(vmin, vmax), colormaps[cmap_name]
        panel_w = max(1.3 + 0.75 * len(xs), 3.2 if len(pkeys) > 2 else 0.0)
        panel_h = 1.2 + 0.5 * len(ys) + (0.15 * len(pkeys) if len(pkeys) > 2 else 0.0)
        fig = _new_figure(ncols * panel_w + 1.4, nrows * panel_h + 1.0)
        axs = fig.subplots(nrows, ncols, squeeze=False)
        im = None
        for idx in range(nrows * ncols):
            ax = axs[idx // ncols][idx % ncols]
            if idx >= len(combos):
                ax.set_axis_off()
                continue
            combo, (g, n) = combos[idx], grids[idx]
            ax.set_facecolor("#e8e8e8")  # cells without runs
            im = ax.imshow(np.ma.masked_invalid(g), origin="lower", aspect="auto", cmap=cmap, norm=norm)
            ax.set_xticks(range(len(xs)), [fmt_value(v) for v in xs])
            ax.set_yticks(range(len(ys)), [fmt_value(v) for v in ys])
            ax.set_xlabel(label(x_key))
            ax.set_ylabel(label(y_key))
            if pkeys:
                ax.set_title(_panel_title(pkeys, combo), fontsize=8 if len(pkeys) > 2 else 9)
            for i in range(len(ys)):
                for j in range(len(xs)):
                    v, k = g[i, j], int(n[i, j])
                    if not np.isfinite(v):
                        text, colour = ("n/a\nn=%d" % k if k else ""), "black"
                    else:
                        r, gg, b, _a = cmap(norm(v))
                        colour = "black" if 0.299 * r + 0.587 * gg + 0.114 * b > 0.5 else "white"
                        text = f"{v:.2f}\nn={k}"
                    if text:
                        ax.text(j, i, text, ha="center", va="center", fontsize=7, color=colour)
        fig.colorbar(im, ax=axs.ravel().tolist(), shrink=0.9, label=title)
        how = ("each cell: landed / runs" if metric == "success_rate"
               else "each cell: mean of the runs that report it")
        fig.suptitle(f"{plan.name}: {title}\n{how}" + (f"; {pooled}" if pooled else ""), fontsize=10)
        figures.append((metric, fig))
    return figures


# --------------------------------------------------------- sampled sweeps


def _choice_index(point, key: str, values: list):
    """Which of a choice key's values a point drew (None if none matches)."""
    for i, v in enumerate(values):
        flat = _flatten({key: v}) if isinstance(v, dict) else {key: v}
        if all(k in point.overrides and _vkey(point.overrides[k]) == _vkey(val) for k, val in flat.items()):
            return i
    return None


def _choice_label(value) -> str:
    if isinstance(value, dict):
        return "\n".join(f"{k}={fmt_value(v)}" for k, v in _flatten(value).items())
    return fmt_value(value)


def n_bins(n_runs: int) -> int:
    """Bins of a sampled range: about sqrt(n / 2), between 2 and 6."""
    return max(2, min(6, round(math.sqrt(max(n_runs, 1) / 2))))


def sample_bins(plan: SweepPlan, rows: list[dict]) -> dict:
    """Per sampled key (as written): ``{"kind": "range"|"choice", "labels":
    [bin labels], "centres": [x positions], "edges": [..] (ranges),
    "of": {run_id: bin index}}``."""
    by_id = {p.run_id: p for p in plan.points}
    groups = group_keys(plan)
    per_group = max(1, len(rows) // max(1, len({tuple(_vkey(_value(p, k)) for k in groups)
                                               for p in plan.points})))
    out = {}
    for key, (lo, hi) in plan.samples["ranges"].items():
        integer = isinstance(lo, int) and isinstance(hi, int)
        k = n_bins(per_group)
        if integer and hi - lo + 1 <= k:
            edges = [lo - 0.5 + i for i in range(hi - lo + 2)]
        else:
            edges = [lo + (hi - lo) * i / k for i in range(k + 1)] if hi > lo else [lo, hi]
        nb = max(1, len(edges) - 1)
        of = {}
        for r in rows:
            p = by_id.get(r["run_id"])
            v = p.overrides.get(key) if p else None
            if not _is_number(v):
                continue
            b = nb - 1 if hi <= lo else min(nb - 1, max(0, int((v - edges[0]) / (edges[-1] - edges[0]) * nb)))
            of[r["run_id"]] = b
        centres = [(edges[i] + edges[i + 1]) / 2 for i in range(nb)]
        labels = [f"[{edges[i]:.4g}, {edges[i + 1]:.4g}{']' if i == nb - 1 else ')'}" for i in range(nb)]
        if integer and hi - lo + 1 <= k:
            labels = [f"{lo + i}" for i in range(nb)]
        out[key] = {"kind": "range", "labels": labels, "centres": centres, "edges": edges, "of": of}
    for key, values in plan.samples["choices"].items():
        of = {}
        for r in rows:
            p = by_id.get(r["run_id"])
            i = _choice_index(p, key, values) if p else None
            if i is not None:
                of[r["run_id"]] = i
        out[key] = {"kind": "choice", "labels": [_choice_label(v) for v in values],
                    "centres": list(range(len(values))), "of": of}
    return out


def _rows_by(plan: SweepPlan, rows: list[dict], keys) -> dict:
    """{the values of ``keys`` at a row's point: [rows]}, in the rows' order (rows of no planned point left out)."""
    by_id = {p.run_id: p for p in plan.points}
    out: dict = {}
    for r in rows:
        p = by_id.get(r["run_id"])
        if p is not None:
            out.setdefault(tuple(_value(p, k) for k in keys), []).append(r)
    return out


def _groups(plan: SweepPlan, rows: list[dict]) -> tuple[list[str], dict]:
    """(group keys, {group value tuple: [rows]}) in sorted group order."""
    keys = group_keys(plan)
    out = _rows_by(plan, rows, keys)
    order = sorted(out, key=lambda g: tuple(_sorted_values(gg[i] for gg in out).index(g[i]) for i in range(len(g))))
    return keys, {g: out[g] for g in order}


def _group_name(keys, values) -> str:
    return ", ".join(f"{label(k)}: {fmt_value(v)}" for k, v in zip(keys, values)) or "all runs"


def influence(plan: SweepPlan, rows: list[dict], bins: dict | None = None) -> dict:
    """Per sampled key: how much the outcome depends on it. Within each group
    (estimator), the total-variation distance between each bin's outcome
    distribution and the group's, averaged weighted by bin size; then the
    groups' scores averaged weighted by group size (0: no bin differs; near 1:
    every bin has its own outcome). Small samples score above 0 by chance."""
    bins = bins or sample_bins(plan, rows)
    _gkeys, groups = _groups(plan, rows)
    n_all = sum(len(g) for g in groups.values())
    out = {key: 0.0 for key in bins}
    for grows in groups.values():
        total: dict = {}
        for r in grows:
            total[outcome_of(r)] = total.get(outcome_of(r), 0) + 1
        n = len(grows)
        for key, b in bins.items():
            per: dict = {}
            for r in grows:
                if r["run_id"] in b["of"]:
                    d = per.setdefault(b["of"][r["run_id"]], {})
                    d[outcome_of(r)] = d.get(outcome_of(r), 0) + 1
            score = 0.0
            for d in per.values():
                nb = sum(d.values())
                score += nb / n * 0.5 * sum(abs(d.get(o, 0) / nb - total[o] / n) for o in total)
            out[key] += score * n / n_all
    return out


def write_rate_by_key(plan: SweepPlan, rows: list[dict], out_dir: Path, formats=(), bins=None) -> list[Path]:
    """``rate_by_key.png``: the landing rate in each bin of each sampled key, a
    line per group (estimator) with Wilson 95 % intervals and each bin's n."""
    if not rows:
        return []
    bins = bins or sample_bins(plan, rows)
    gkeys, groups = _groups(plan, rows)
    keys = list(bins)
    ncols = min(3, len(keys))
    nrows = math.ceil(len(keys) / ncols)
    fig = _new_figure(4.2 * ncols, 3.3 * nrows + 0.8)
    axs = fig.subplots(nrows, ncols, squeeze=False)
    colours = ["#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b", "#17becf", "#7f7f7f"]
    for idx in range(nrows * ncols):
        ax = axs[idx // ncols][idx % ncols]
        if idx >= len(keys):
            ax.set_axis_off()
            continue
        key, b = keys[idx], bins[keys[idx]]
        centres = b["centres"]
        width = (centres[1] - centres[0]) if len(centres) > 1 else 1.0
        for gi, (gval, grows) in enumerate(groups.items()):
            offset = (gi - (len(groups) - 1) / 2) * 0.12 * width
            xs, ys, lo_err, hi_err, ns = [], [], [], [], []
            for bi, c in enumerate(centres):
                inb = [r for r in grows if b["of"].get(r["run_id"]) == bi]
                if not inb:
                    continue
                k = sum(_landed(r) for r in inb)
                lo, hi = wilson_interval(k, len(inb))
                xs.append(c + offset)
                ys.append(k / len(inb))
                lo_err.append(max(0.0, k / len(inb) - lo))
                hi_err.append(max(0.0, hi - k / len(inb)))
                ns.append(len(inb))
            colour = colours[gi % len(colours)]
            ax.errorbar(xs, ys, yerr=[lo_err, hi_err], fmt="o-", color=colour, capsize=3, ms=4, lw=1,
                        label=_group_name(gkeys, gval))
            for x, y, nn in zip(xs, ys, ns):
                ax.annotate(f"{nn}", (x, y), textcoords="offset points", xytext=(4, 3), fontsize=6, color=colour)
        if b["kind"] == "range":
            for e in b["edges"]:
                ax.axvline(e, color="#dddddd", lw=0.6, zorder=0)
            ax.set_xlim(b["edges"][0], b["edges"][-1]) if b["edges"][-1] > b["edges"][0] else None
        else:
            ax.set_xticks(centres, b["labels"], fontsize=7)
            ax.set_xlim(-0.5, len(centres) - 0.5)
        ax.set_ylim(-0.03, 1.03)
        ax.set_xlabel(label(key) + (" (bins)" if b["kind"] == "range" else ""))
        ax.set_ylabel("landing rate (landed / runs)")
        ax.grid(axis="y", color="#eeeeee")
    handles, labels_ = axs[0][0].get_legend_handles_labels()
    if handles:
        fig.legend(handles, labels_, loc="outside lower center", ncols=min(4, len(handles)), fontsize=8)
    fig.suptitle(f"{plan.name}: landing rate against each sampled key, Wilson 95 % intervals; "
                 "small numbers: runs in the bin\n(each panel pools over the other sampled keys)", fontsize=10)
    return _save(fig, out_dir, "rate_by_key", formats)


def _jitter(run_id: str, key: str) -> float:
    """A deterministic offset in [-0.2, 0.2] for a categorical scatter axis."""
    h = int(hashlib.sha256(f"{run_id}\n{key}".encode()).hexdigest()[:8], 16)
    return (h / 0xFFFFFFFF - 0.5) * 0.4


def write_outcome_scatter(plan: SweepPlan, rows: list[dict], out_dir: Path, formats=(), bins=None,
                          scores=None) -> list[Path]:
    """``scatter_outcomes.png``: every run over the two most influential
    sampled keys (:func:`influence`), coloured by outcome, a panel per group."""
    if not rows:
        return []
    bins = bins or sample_bins(plan, rows)
    scores = scores or influence(plan, rows, bins)
    keys = sorted(bins, key=lambda k: (-scores[k], list(bins).index(k)))[:2]
    by_id = {p.run_id: p for p in plan.points}
    gkeys, groups = _groups(plan, rows)
    order = outcome_order(rows)
    fig = _new_figure(4.3 * len(groups) + 1.8, 4.0)
    axs = fig.subplots(1, len(groups), squeeze=False)[0]

    def coord(r, key):
        b = bins[key]
        if b["kind"] == "choice":
            i = b["of"].get(r["run_id"])
            return None if i is None else i + _jitter(r["run_id"], key)
        return by_id[r["run_id"]].overrides.get(key)

    for ax, (gval, grows) in zip(axs, groups.items()):
        for o in order:
            pts = [(coord(r, keys[0]), coord(r, keys[-1]) if len(keys) > 1 else 0.0)
                   for r in grows if outcome_of(r) == o]
            pts = [(x, y) for x, y in pts if x is not None and y is not None]
            if not pts:
                continue
            failed = o == FAILED_OUTCOME
            ax.scatter([x for x, _ in pts], [y for _, y in pts], s=22, marker="x" if failed else "o",
                       color="black" if failed else OUTCOME_COLOURS.get(o, "#bbbbbb"),
                       edgecolors="none" if not failed else None, alpha=0.85, label=f"{o}")
        for axis, key in (("x", keys[0]), ("y", keys[-1] if len(keys) > 1 else None)):
            if key is None:
                continue
            b = bins[key]
            setter = ax.set_xlabel if axis == "x" else ax.set_ylabel
            setter(label(key))
            if b["kind"] == "choice":
                (ax.set_xticks if axis == "x" else ax.set_yticks)(b["centres"], b["labels"], fontsize=7)
                (ax.set_xlim if axis == "x" else ax.set_ylim)(-0.5, len(b["centres"]) - 0.5)
            elif b["edges"][-1] > b["edges"][0]:  # the whole sampled range, so the envelope shows
                lo, hi = b["edges"][0], b["edges"][-1]
                pad = 0.03 * (hi - lo)
                (ax.set_xlim if axis == "x" else ax.set_ylim)(lo - pad, hi + pad)
        ax.set_title(_group_name(gkeys, gval), fontsize=9)
        ax.grid(color="#eeeeee")
    handles: dict = {}
    for ax in axs:
        for h, lab in zip(*ax.get_legend_handles_labels()):
            handles.setdefault(lab, h)
    if handles:
        fig.legend(list(handles.values()), list(handles), loc="outside right center", fontsize=8, title="outcome")
    names = " and ".join(label(k) for k in keys)
    fig.suptitle(f"{plan.name}: outcome of every run over {names}\n(the two sampled keys the outcome depends on "
                 "most; the other sampled keys vary within each panel)", fontsize=10)
    return _save(fig, out_dir, "scatter_outcomes", formats)


# -------------------------------------------------------------------- report


def outcome_table_lines(plan: SweepPlan, rows: list[dict]) -> list[str]:
    """Markdown: per estimator (per group of the sweep's unsampled varying
    keys), every outcome's count, rate and Wilson 95 % interval."""
    keys = [DEFAULT_PANEL_KEY] if DEFAULT_PANEL_KEY in varying_keys(plan) else []
    groups = _rows_by(plan, rows, keys)
    order = outcome_order(rows)
    pooled = [label(k) for k in varying_keys(plan) if k not in keys and k not in plan.sampled_keys]
    if plan.samples:
        from harness.scenario.sampling import sampled_keys

        pooled += [label(k) for k in sampled_keys(plan.samples)]
    lines = [f"Rate of each outcome {'per ' + label(keys[0]) if keys else 'over all runs'}: "
             "count / runs = rate [Wilson 95 % interval]"
             + (f", pooled over {', '.join(dict.fromkeys(pooled))}." if pooled else "."), "",
             "| " + " | ".join(([label(k) for k in keys] or ["runs"]) + (["runs"] if keys else []) + order) + " |",
             "|" + "---|" * (len(keys or [1]) + (1 if keys else 0) + len(order))]
    for g in sorted(groups, key=lambda g: [str(v) for v in g]):
        grows = groups[g]
        n = len(grows)
        cells = [fmt_value(v) for v in g] + [str(n)] if keys else [str(n)]
        cells += [rate_text(sum(outcome_of(r) == o for r in grows), n) for o in order]
        lines.append("| " + " | ".join(cells) + " |")
    return lines


def sampled_lines(plan: SweepPlan, rows: list[dict], prefix: str = "", bins=None, scores=None,
                  figures: bool = True) -> list[str]:
    """Markdown for a sampled sweep: the design, the figures (links under
    ``prefix``), each key's influence, and the landing rate per bin."""
    from harness.scenario.sampling import sampled_keys

    s = plan.samples
    bins = bins or sample_bins(plan, rows)
    scores = scores or influence(plan, rows, bins)
    gkeys, groups = _groups(plan, rows)
    lines = [f"{s['n']} samples ({s['method']}, seeded from the sweep name) of "
             + ", ".join(f"{label(k)} in [{lo:g}, {hi:g}]" for k, (lo, hi) in s["ranges"].items())
             + ("; " if s["ranges"] and s["choices"] else "")
             + ", ".join(f"{label(k)} from {len(v)} choices" for k, v in s["choices"].items())
             + (f"; every sample flown with every value of {' x '.join(label(k) for k in gkeys)}" if gkeys else "")
             + ".", ""]
    if figures:
        lines += [f"![landing rate against each sampled key]({prefix}rate_by_key.png)", "",
                  f"![outcomes over the two most influential keys]({prefix}scatter_outcomes.png)", ""]
    lines += ["Influence of each sampled key on the outcome: per estimator, the bin-size weighted mean "
              "total-variation distance between the outcome distribution of the key's bins and the "
              "estimator's own, averaged over the estimators (0 = no effect visible; small samples give "
              "small positive values by chance). The scatter shows the two highest.", "",
              "| sampled key | influence |", "|---|---|"]
    for k in sorted(sampled_keys(s), key=lambda k: -scores.get(k, 0.0)):
        lines.append(f"| {label(k)} | {scores.get(k, 0.0):.3f} |")
    lines += ["", "Landing rate per bin: landed / runs = rate [Wilson 95 %]; each bin pools over the "
              "other sampled keys.", "",
              "| sampled key | bin | " + " | ".join(_group_name(gkeys, g) for g in groups) + " |",
              "|---|---|" + "---|" * len(groups)]
    for k, b in bins.items():
        for bi, lab in enumerate(b["labels"]):
            cells = []
            for grows in groups.values():
                inb = [r for r in grows if b["of"].get(r["run_id"]) == bi]
                cells.append(rate_text(sum(_landed(r) for r in inb), len(inb)))
            lines.append(f"| {label(k)} | {lab.replace(chr(10), ', ')} | " + " | ".join(cells) + " |")
    return lines + [""]


def write_figures(plan: SweepPlan, rows: list[dict], out_dir: Path, heatmap_axes=None, formats=()) -> list[Path]:
    """Every figure of a sweep: heatmaps when there are axes to map, and the
    rate and scatter plots of a sampled sweep."""
    written: list[Path] = []
    axes = heatmap_axes or choose_heatmap_axes(plan)
    if axes is not None:
        written += write_heatmaps(plan, rows, out_dir, *axes, formats=formats)
    if plan.samples and rows:
        bins = sample_bins(plan, rows)
        written += write_rate_by_key(plan, rows, out_dir, formats, bins)
        written += write_outcome_scatter(plan, rows, out_dir, formats, bins)
    return written


def write_report(plan: SweepPlan, rows: list[dict], out_dir: Path, heatmap_axes=None, result=None) -> Path:
    """``out_dir/report.md``: the outcome rates per estimator, the heatmaps and
    their per-cell table, a sampled sweep's figures and bins, the failed runs."""
    n_failed = sum(r.get("status") == FAILED for r in rows)
    violations = [int(v) for v in (r.get("interval_violations") for r in rows) if _is_number(v) and v > 0]
    lines = [f"# Sweep `{plan.name}`", "",
             f"- sweep file: `{plan.path}`", f"- base scenario: `{plan.base}`"]
    if plan.set_overrides:
        lines.append("- every point also takes (`set`, outside the points' identity): "
                     + ", ".join(f"`{k}={json.dumps(v, default=str)}`" for k, v in plan.set_overrides.items()))
    if plan.where:
        lines.append("- flown only where (`where`): "
                     + ", ".join(f"`{k}` in {json.dumps(v, default=str)}" for k, v in plan.where.items()))
    lines += [
             f"- runs: {len(plan.points)} planned, {len(rows)} finished, {n_failed} failed",
             f"- interval violations (frames where a truth fell outside its interval; must be 0): "
             f"{sum(violations)} frames in {len(violations)} runs"]
    if result is not None:
        lines.append(f"- this invocation: {result.n_ok + result.n_failed - result.n_resumed} runs in "
                     f"{result.elapsed_s:.1f} s ({result.runs_per_min:.2f} runs/min), "
                     f"{result.n_resumed} resumed")
    lines += ["- per-run data: `summary.csv` (every swept and sampled key's value, defaults included), "
              "run folders in `runs/`, logs in `logs/`", "",
              "## Outcomes", ""] + outcome_table_lines(plan, rows) + [""]
    axes = heatmap_axes or choose_heatmap_axes(plan)
    if axes is not None and rows:
        x_key, y_key, panel_key = axes
        layout = heatmap_layout(plan, x_key, y_key, panel_key)
        keys = layout["panels"] + [y_key, x_key]
        cells = aggregate(plan, rows, keys)
        pooled = pooled_text(plan, layout)
        lines += ["## Heatmaps", ""]
        for metric, title, _cmap, _lim in HEATMAP_METRICS:
            if (Path(out_dir) / f"heatmap_{metric}.png").exists():
                lines += [f"![{title}](heatmap_{metric}.png)", ""]
        lines += ["## Results per cell", "",
                  "Landing rate: outcome == landed over all runs of the cell (failed runs count as not "
                  "landed), with its Wilson 95 % interval; glide-slope error: mean `gs_error_rms_deg` of the "
                  "runs that report one. "
                  + (f"Each cell is {pooled}." if pooled else "Nothing is pooled: every key the sweep varies is a column."),
                  "",
                  "| " + " | ".join(label(k) for k in keys) + " | runs | failed | landed | landing rate | "
                  "95 % interval | gs error rms [deg] |",
                  "|" + "---|" * (len(keys) + 6)]
        for key in sorted(cells, key=lambda kk: tuple(
                _sorted_values(c[i] for c in cells).index(kk[i]) for i in range(len(kk)))):
            c = cells[key]
            gs = c["gs_error_rms_deg"]
            lo, hi = wilson_interval(c["landed"], c["runs"])
            lines.append("| " + " | ".join(fmt_value(v) for v in key)
                         + f" | {c['runs']} | {c['failed']} | {c['landed']} | {c['success_rate']:.2f} | "
                           f"[{lo:.2f}, {hi:.2f}] | {f'{gs:.3f}' if math.isfinite(gs) else 'n/a'} |")
        lines.append("")
    if plan.samples and rows:
        lines += ["## Sampled keys", ""] + sampled_lines(plan, rows)
    failed = [r for r in rows if r.get("status") == FAILED]
    if failed:
        lines += ["## Failed runs", "", "| run | error |", "|---|---|"]
        for r in failed:
            err = str(r.get("error", "")).replace("|", "\\|")
            lines.append(f"| `{r['run_id']}` | {err} |")
    path = Path(out_dir) / "report.md"
    storage.write_text_atomic(path, "\n".join(lines).rstrip() + "\n")
    return path


__all__ = ["KEY_LABELS", "HEATMAP_METRICS", "label", "wilson_interval", "choose_heatmap_axes", "heatmap_layout",
           "aggregate", "aggregate_cells", "write_heatmaps", "write_rate_by_key", "write_outcome_scatter",
           "outcome_table_lines", "sampled_lines", "write_figures", "write_report", "influence", "sample_bins"]
