"""The bounded-cost estimator against the full batch, from a window-linear or window-jsbsim sweep.

Reads DIR/summary.csv (``harness sweep scenarios/sweeps/window-linear.yaml
--out DIR``) and prints, for closed loop and open loop, each estimator
configuration's (``estimator.window`` x ``estimator.iterations``) median over
the sweep's points of every parameter's final relative error, its ratio to
the reference configuration's (default: the full batch at 2 iterations, as
shipped), the outcomes, and the median of the runs' per-frame compute p99.
A configuration is *within 10 %* of the reference on a parameter when its
median error is at most 1.1 times the reference's.

With ``--jsbsim`` (a window-jsbsim sweep: JSBSim, closed loop, no truth for
the parameters) it prints instead, per point, each configuration's outcome
and closed-loop metrics (glide-slope error max / rms, height error at
disengagement, touchdown x and sink), and the medians over the points.

Writes the Markdown to --md.

Usage: python scripts/window_table.py DIR [--jsbsim] [--reference all:2] [--md results/window.md]
"""

from __future__ import annotations

import argparse
import math
import csv
import statistics
from pathlib import Path



from harness.config import PARAM_KEYS  # noqa: E402
from harness.runfolder.storage import write_text_atomic  # noqa: E402
from research.estimator_table import MODES, _f  # noqa: E402

#: parameters reported (t_f and C_w are fixed by z to ~0.1 % by every configuration)
KEYS = tuple(k for k in PARAM_KEYS if k not in ("t_f", "C_w"))
TOLERANCE = 1.10


def _median(vals):
    vals = [v for v in vals if v == v]
    return statistics.median(vals) if vals else float("nan")


def config_of(row) -> str:
    it = _f(row.get("estimator.iterations"))
    return f"{row['estimator.window']}:{int(it) if it == it else '?'}"


def _config_order(c: str):
    w, _, it = c.partition(":")
    return (w != "all", _f(w) if w != "all" else 0.0, _f(it))


def _over(m: float, ref: float) -> bool:
    """More than TOLERANCE x the reference; a missing value (NaN) counts as over."""
    return not (m == m and ref == ref) or m > TOLERANCE * ref


def table(rows, reference="all:2"):
    """Median final parameter errors per configuration, paired over the points every
    configuration completed (a failed run removes its point from every column)."""
    out = []
    for mode, pick in MODES.items():
        sel = [r for r in rows if pick(r)]
        if not sel:
            continue
        configs = sorted({config_of(r) for r in sel}, key=_config_order)
        if reference not in configs:
            raise SystemExit(f"reference configuration {reference!r} is not in the sweep ({configs})")
        by = {(r["seed"], config_of(r)): r for r in sel}
        seeds = sorted({r["seed"] for r in sel}, key=_f)
        paired = [sd for sd in seeds if all(by.get((sd, c), {}).get("status") == "ok" for c in configs)]
        med = {}
        for c in configs:
            ok = [by[(sd, c)] for sd in paired]
            for key in KEYS:
                med[(c, key)] = _median([abs(_f(r.get(f"param_error.{key}"))) for r in ok])
            med[(c, "p99")] = _median([_f(r.get("frame_ms_p99")) for r in ok])
            med[(c, "est_p99")] = _median([_f(r.get("stage_ms.estimate.p99")) for r in ok])
            outcomes = [r.get("outcome") or r.get("status") for r in sel if config_of(r) == c]
            med[(c, "outcomes")] = ", ".join(f"{o} {outcomes.count(o)}" for o in sorted(set(outcomes)))
        out.append(f"\n**{mode}**: median over the {len(paired)} points (of {len(seeds)}) that every "
                   f"configuration completed, of |estimate - truth| / |truth| at the end of the run; in "
                   f"brackets the ratio to `{reference}` (window:iterations); bold: more than "
                   f"{TOLERANCE:.2f} x the reference\n")
        out.append("| parameter | " + " | ".join(f"`{c}`" for c in configs) + " |")
        out.append("| --- |" + " --- |" * len(configs))
        for key in KEYS:
            cells = []
            for c in configs:
                m, ref = med[(c, key)], med[(reference, key)]
                if c == reference or not (ref > 0):
                    cells.append(f"{100 * m:.1f} %" if m == m else "n/a")
                else:
                    cell = f"{100 * m:.1f} % ({m / ref:.2f})" if m == m else "n/a"
                    cells.append(f"**{cell}**" if _over(m, ref) else cell)
            out.append(f"| `{key}` | " + " | ".join(cells) + " |")
        out.append("| compute p99 per frame [ms], median of runs | "
                   + " | ".join(f"{med[(c, 'p99')]:.1f}" for c in configs) + " |")
        out.append("| estimator p99 per frame [ms], median of runs | "
                   + " | ".join(f"{med[(c, 'est_p99')]:.1f}" for c in configs) + " |")
        out.append("| outcomes (all runs) | " + " | ".join(med[(c, "outcomes")] for c in configs) + " |")
        for c in configs:
            if c == reference:
                continue
            over = [k for k in KEYS if _over(med[(c, k)], med[(reference, k)])]
            verdict = "within 10 % on every parameter" if not over else "over (or missing) on " + ", ".join(over)
            out.append(f"\n`{c}` against `{reference}`: {verdict}")
    return "\n".join(out) + "\n"


#: closed-loop metrics of the JSBSim table: (summary key, header, format)
METRICS = (("gs_error_max_deg", "gs max [deg]", "{:.2f}"), ("gs_error_rms_deg", "gs rms [deg]", "{:.2f}"),
           ("height_error_at_disengage_m", "height err [m]", "{:+.2f}"),
           ("touchdown_x_m", "touchdown x [m]", "{:+.0f}"), ("touchdown_sink_mps", "sink [m/s]", "{:.2f}"))


def sweep_axes(fields) -> list:
    """A sweep summary.csv's axis columns: those between ``run_id`` and ``seed``."""
    fields = list(fields)
    return fields[1:fields.index("seed")] if "seed" in fields else []


def jsbsim_table(rows, axes, reference="all:2"):
    """Per-point closed-loop metrics of every configuration (see the module docstring)."""
    point_axes = [a for a in axes if a not in ("estimator.window", "estimator.iterations")]
    configs = sorted({config_of(r) for r in rows}, key=_config_order)
    if reference not in configs:
        raise SystemExit(f"reference configuration {reference!r} is not in the sweep ({configs})")
    def point_of(r):
        return tuple((a, r[a]) for a in point_axes if r.get(a) not in (None, ""))

    by = {(point_of(r), config_of(r)): r for r in rows}
    points = list(dict.fromkeys(point_of(r) for r in rows))          # in sweep order
    out = [f"\nJSBSim closed loop, one run per point and configuration (window:iterations); "
           f"reference `{reference}`\n"]
    out.append("| point | " + " | ".join(f"`{c}`" for c in configs) + " |")
    out.append("| --- |" + " --- |" * len(configs))
    for p in points:
        cells = []
        for c in configs:
            r = by.get((p, c))
            if r is None:
                cells.append("n/a")
                continue
            o = r.get("outcome") or r.get("status")
            if r.get("hard_landing") in ("True", "true", "1"):
                o += " (hard)"
            cells.append(f"{o}, {_f(r.get('gs_error_max_deg')):.2f} deg")
        label = ", ".join(f"{a.split('.')[-1]} {v}" for a, v in p) or "base"
        out.append(f"| {label} | " + " | ".join(cells) + " |")
    out.append("\nmedians, each over the n points where every configuration has the metric "
               "(landings: count of points that landed)\n")
    out.append("| metric | n | " + " | ".join(f"`{c}`" for c in configs) + " |")
    out.append("| --- | --- |" + " --- |" * len(configs))
    for key, head, fmt in METRICS:
        vals = {c: {p: _f(by[(p, c)].get(key)) for p in points if (p, c) in by} for c in configs}
        common = [p for p in points if all(not math.isnan(vals[c].get(p, math.nan)) for c in configs)]
        cells = []
        for c in configs:
            m = _median([abs(vals[c][p]) if key.startswith("height") else vals[c][p] for p in common])
            cells.append(fmt.format(m) if m == m else "n/a")
        out.append(f"| {head}{' (abs)' if key.startswith('height') else ''} | {len(common)} | "
                   + " | ".join(cells) + " |")
    out.append(f"| landings | {len(points)} | " + " | ".join(
        str(sum(1 for p in points if (p, c) in by and by[(p, c)].get("outcome") == "landed")) for c in configs)
        + " |")
    out.append(f"| compute p99 per frame [ms], median | {len(points)} | " + " | ".join(
        f"{_median([_f(by[(p, c)].get('frame_ms_p99')) for p in points if (p, c) in by]):.1f}" for c in configs)
        + " |")
    return "\n".join(out) + "\n"


def main(argv=None):
    ap = argparse.ArgumentParser()
    ap.add_argument("dir")
    ap.add_argument("--reference", default="all:2", help="window:iterations of the reference (default all:2)")
    ap.add_argument("--jsbsim", action="store_true", help="a window-jsbsim sweep: closed-loop metrics")
    ap.add_argument("--md", default=None)
    args = ap.parse_args(argv)
    with open(Path(args.dir) / "summary.csv", newline="") as fh:
        reader = csv.DictReader(fh)
        rows = list(reader)
        fields = reader.fieldnames or []
    text = jsbsim_table(rows, sweep_axes(fields), args.reference) if args.jsbsim else table(rows, args.reference)
    print(text)
    if args.md:
        write_md(Path(args.md), text)


def write_md(path: Path, text: str) -> None:
    """The table as a Markdown file (atomically)."""
    write_text_atomic(Path(path), "# Windowed estimator against the full batch "
                      "(generated by scripts/window_table.py)\n" + text)
