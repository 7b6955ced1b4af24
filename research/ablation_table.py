"""The ablation table (paper mode and its deviations), from the summary.csv of ``scenarios/sweeps/ablation*.yaml``.

Each run is put in its configuration by comparing its settings with paper
mode (:data:`PAPER`): ``paper`` (none differs), ``+<deviation>`` (one
differs), ``all`` (every deviation the sweep switches on). Per configuration
and estimator:

* **tracked**: the paper's claim, the slope held: max |theta_p| from
  engagement + 2 s to disengagement at most ``max_gs_deg`` and the height
  error at disengagement at most ``max_height_m`` (the criteria of
  :mod:`research.criteria_table`, without its landing condition),
  with its Wilson 95 % interval; a run that never disengages does not track;
* **landed**: outcome ``landed``, with its Wilson 95 % interval;
* the max glide-slope error's median and 90th percentile over the runs that
  have one;
* on the linear plant, the median final relative errors of ``C_v_to_v`` and
  ``C_theta_to_v`` (the paper's Fig. 1 pair) and of the mean over every
  parameter.

Usage: python scripts/ablation_table.py DIR [DIR ...] [--md FILE] [--max-gs-deg 0.5] [--max-height-m 0.5]
       [--by COLUMN ...]
"""

from __future__ import annotations

import argparse
import csv
import math
from pathlib import Path

import numpy as np

from harness.config import PARAM_KEYS
from harness.runfolder.storage import write_text_atomic
from harness.sweep.figures import rate_text

#: paper mode's value of each deviation's key, and the deviation's name
PAPER = {
    "estimator.weighting": ("none", "weighting"),
    "measurement.theta_rows": ("two", "all-row theta"),
    "controller.terminal": ("hard", "soft terminal"),
    "controller.horizon_shrink": ("False", "shrinking horizon"),
    "aircraft.camera_offset_x_m": ("0.0", "camera ahead of CG"),
    "plant.ground_effect": ("False", "ground effect"),
}
#: the linear plant's headline parameters
KEY_PARAMS = ("C_v_to_v", "C_theta_to_v")


def _f(v) -> float:
    try:
        return float(v)
    except (TypeError, ValueError):
        return float("nan")


def _bool_or_text(v):
    text = str(v).strip().lower()
    return {"true": 1.0, "false": 0.0}.get(text, v)


def _same(a, b) -> bool:
    """Equal as numbers when both are numbers (booleans as 0/1, as summary.csv writes them),
    else as text."""
    fa, fb = _f(_bool_or_text(a)), _f(_bool_or_text(b))
    if math.isfinite(fa) and math.isfinite(fb):
        return fa == fb
    return str(a).strip().lower() == str(b).strip().lower()


def configuration(row: dict, keys: list[str]) -> str:
    """``paper``, ``+<deviation>`` (one or more, joined) or ``all`` for one summary.csv row."""
    off = [PAPER[k][1] for k in keys if not _same(row.get(k), PAPER[k][0])]
    if not off:
        return "paper"
    if len(off) == len(keys) and len(keys) > 1:
        return "all"
    return " ".join(f"+{d}" for d in off)


def tracked(row: dict, max_gs_deg: float, max_height_m: float) -> bool:
    """The slope held (see the module docstring); False for a failed run."""
    if row.get("status") != "ok":
        return False
    gs, h = _f(row.get("gs_error_max_deg")), _f(row.get("height_error_at_disengage_m"))
    return gs <= max_gs_deg and abs(h) <= max_height_m


def _pct(values, q: float) -> float:
    a = np.array([v for v in values if math.isfinite(v)])
    return float(np.percentile(a, q)) if a.size else float("nan")


def _num(v: float, spec: str) -> str:
    return format(v, spec) if math.isfinite(v) else "–"


def _pct_text(v: float) -> str:
    """A relative error as a percentage, ``–`` when there is none (a JSBSim run)."""
    return f"{100 * v:.1f} %" if math.isfinite(v) else "–"


def _mean_param_error(row: dict) -> float:
    errs = [_f(row.get(f"param_error.{k}")) for k in PARAM_KEYS]
    errs = [e for e in errs if math.isfinite(e)]
    return sum(errs) / len(errs) if errs else float("nan")


def by_configuration(row: dict, by: tuple[str, ...]) -> str:
    """``key=value, ...`` of ``by`` for one summary.csv row (a sweep that is not an ablation)."""
    return ", ".join(f"{k}={row.get(k, '')}" for k in by)


def summarize(rows: list[dict], max_gs_deg: float = 0.5, max_height_m: float = 0.5,
              by: tuple[str, ...] = ()) -> list[dict]:
    """One dict per (configuration, estimator), in the sweep's order of first appearance.

    The configuration is :func:`configuration` (what differs from paper mode), or, when
    ``by`` names summary.csv columns, :func:`by_configuration` of them.
    """
    keys = [k for k in PAPER if any(k in r for r in rows)]
    groups: dict[tuple[str, str], list[dict]] = {}
    for r in rows:
        config = by_configuration(r, by) if by else configuration(r, keys)
        groups.setdefault((config, r.get("estimator.kind") or r.get("estimator", "")), []).append(r)
    out = []
    for (config, est), rs in groups.items():
        gs = [_f(r.get("gs_error_max_deg")) for r in rs]
        entry = {
            "configuration": config, "estimator": est, "n": len(rs),
            "failed": sum(r.get("status") != "ok" for r in rs),
            "tracked": sum(tracked(r, max_gs_deg, max_height_m) for r in rs),
            "landed": sum(r.get("outcome") == "landed" for r in rs),
            "lost_runway": sum(r.get("outcome") == "lost_runway" for r in rs),
            "gs_n": sum(math.isfinite(v) for v in gs),
            "gs_median_deg": _pct(gs, 50), "gs_p90_deg": _pct(gs, 90),
            "linear": any(r.get("plant") == "linear" for r in rs),
        }
        for k in KEY_PARAMS:
            entry[f"err_{k}"] = _pct([_f(r.get(f"param_error.{k}")) for r in rs], 50)
        entry["err_mean"] = _pct([_mean_param_error(r) for r in rs], 50)
        out.append(entry)
    return out


def table(rows: list[dict], max_gs_deg: float = 0.5, max_height_m: float = 0.5, by: tuple[str, ...] = ()) -> str:
    """The markdown table of :func:`summarize`, with its criteria under it."""
    entries = summarize(rows, max_gs_deg, max_height_m, by)
    linear = any(e["linear"] for e in entries)
    head = ["configuration", "estimator", "runs", "tracked [Wilson 95 %]", "landed [Wilson 95 %]", "lost runway",
            "max glide-slope error median / p90 [deg] (runs)"]
    if linear:
        head += [f"median error {k}" for k in KEY_PARAMS] + ["median mean error (10 params)"]
    lines = ["| " + " | ".join(head) + " |", "|" + " --- |" * len(head)]
    for e in entries:
        n = e["n"]
        cells = [e["configuration"], e["estimator"], f"{n}" + (f" ({e['failed']} failed)" if e["failed"] else ""),
                 rate_text(e["tracked"], n), rate_text(e["landed"], n), str(e["lost_runway"]),
                 f"{_num(e['gs_median_deg'], '.2f')} / {_num(e['gs_p90_deg'], '.2f')} ({e['gs_n']})"]
        if linear:
            cells += [_pct_text(e[f"err_{k}"]) for k in KEY_PARAMS] + [_pct_text(e["err_mean"])]
        lines.append("| " + " | ".join(cells) + " |")
    lines += ["", f"tracked: max |theta_p| <= {max_gs_deg:g} deg from engagement + 2 s to disengagement and "
              f"|height error| <= {max_height_m:g} m at disengagement (a run that never disengages does not "
              "track); landed: outcome `landed`. Intervals: Wilson score, 95 %."]
    return "\n".join(lines) + "\n"


def read_rows(folder: Path) -> list[dict]:
    """The rows of ``folder/summary.csv``."""
    with open(Path(folder) / "summary.csv", newline="") as fh:
        return list(csv.DictReader(fh))


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("dirs", nargs="+", help="sweep folders (each with summary.csv)")
    ap.add_argument("--md", help="also write the tables to this file")
    ap.add_argument("--max-gs-deg", type=float, default=0.5)
    ap.add_argument("--max-height-m", type=float, default=0.5)
    ap.add_argument("--by", action="append", default=[], metavar="COLUMN",
                    help="group by these summary.csv columns instead of the ablation's configurations "
                         "(repeatable), e.g. --by plant.kind --by controller.theta0_guard_deg")
    args = ap.parse_args(argv)
    text = "\n".join(f"{d}:\n\n" + table(read_rows(Path(d)), args.max_gs_deg, args.max_height_m, tuple(args.by))
                     for d in args.dirs)
    print(text)
    if args.md:
        write_text_atomic(Path(args.md), text)
    return 0
