"""Acceptance criteria for closed-loop runs, from a sweep's summary.csv.

A run passes when it ends in ``landed``, the glide-slope error
|theta_p| stays within --max-gs-deg from MPC engagement + 2 s until
disengagement, and the height error at disengagement is within --max-height-m.

Usage: python scripts/criteria_table.py DIR [--md FILE] [--max-gs-deg 0.5] [--max-height-m 0.5]
"""

from __future__ import annotations

import argparse
import csv
from pathlib import Path



from harness.runfolder.storage import write_text_atomic  # noqa: E402

COLUMNS = ("outcome", "gs_error_rms_deg", "gs_error_max_deg", "height_error_at_disengage_m",
           "touchdown_x_m", "touchdown_sink_mps", "interval_violations")
CASE_KEYS = ("wind.headwind_mps", "start.distance_m", "weight_lb", "camera.width_px", "estimator.kind",
             "plant.kind", "seed")


def _f(v):
    try:
        return float(v)
    except (TypeError, ValueError):
        return float("nan")


def verdict(r, max_gs, max_h):
    if r.get("status") != "ok":
        return "FAIL (run failed: " + (r.get("error") or "?")[:60] + ")"
    reasons = []
    if r.get("outcome") != "landed":
        reasons.append(r.get("outcome"))
    gs, h = _f(r.get("gs_error_max_deg")), _f(r.get("height_error_at_disengage_m"))
    if not gs <= max_gs:
        reasons.append(f"|theta_p| max {gs:.2f} deg")
    if not abs(h) <= max_h:
        reasons.append("no disengagement" if h != h else f"height error {h:+.2f} m")
    return "pass" if not reasons else "FAIL: " + ", ".join(reasons)


def table(rows, max_gs, max_h, base=None):
    keys = [k for k in CASE_KEYS if any(k in r for r in rows)]
    head = keys + list(COLUMNS) + ["verdict"]
    out = ["| " + " | ".join(head) + " |", "|" + " --- |" * len(head)]
    for r in rows:
        cells = []
        for k in keys:
            v = r.get(k, "")
            cells.append(v if v not in ("", None) else "(base)")
        for c in COLUMNS:
            v = r.get(c, "")
            f = _f(v)
            cells.append(f"{f:.3f}" if f == f and c != "interval_violations" else (v or "n/a"))
        cells.append(verdict(r, max_gs, max_h))
        out.append("| " + " | ".join(str(c) for c in cells) + " |")
    n_pass = sum(verdict(r, max_gs, max_h) == "pass" for r in rows)
    out.append(f"\n{n_pass} of {len(rows)} runs pass (landed, |theta_p| <= {max_gs} deg from "
               f"engagement + 2 s to disengagement, |height error| <= {max_h} m at disengagement).")
    return "\n".join(out) + "\n"


def main(argv=None):
    ap = argparse.ArgumentParser()
    ap.add_argument("dir")
    ap.add_argument("--md")
    ap.add_argument("--max-gs-deg", type=float, default=0.5)
    ap.add_argument("--max-height-m", type=float, default=0.5)
    args = ap.parse_args(argv)
    with open(Path(args.dir) / "summary.csv", newline="") as fh:
        rows = list(csv.DictReader(fh))
    text = table(rows, args.max_gs_deg, args.max_height_m)
    print(text)
    if args.md:
        write_text_atomic(Path(args.md), text)
