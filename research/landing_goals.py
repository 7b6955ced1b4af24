"""The headwind5 landing goals, read from run folders: a table and a figure.

Every number comes from a run's ``summary.json`` and ``timeseries.csv``; the goals are
those for headwind5 (vision only, power-off, elevator only):

- outcome ``landed``, main gear first, sink at first contact <= 1.0 m/s, pitch at first
  contact 0-12 deg, first contact 0-450 m past the threshold;
- the paper's criteria: |theta_p| <= 0.5 deg from engagement + 2 s to disengagement (or the
  flare's start), |height error| <= 0.5 m there;
- the elevator's total variation under the MPC at most a quarter of the 438 deg measured
  at headwind5 under the paper's MPC, and no stretch of MPC frames held at a limit longer than 0.2 s;
- 0 interval violations.

The runs compared are typically ``headwind5-paper-mpc`` (the paper's MPC, "before"),
``headwind5`` (the landing MPC and the flare, the defaults, "after") and ``headwind5-paper``
(every one of the paper's own choices).

Usage: ``python scripts/landing_goals.py RUN_DIR [RUN_DIR ...] [--md FILE] [--figure FILE]``
"""

from __future__ import annotations

import argparse
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from harness.runfolder.storage import write_text_atomic

#: the elevator's total variation measured at headwind5 under the paper's MPC [deg]
PAPER_MPC_TV_DEG = 438.0
#: a frame counts as at the limit within this much of it [deg] (the QP's tolerance)
AT_LIMIT_TOL_DEG = 0.01


@dataclass(frozen=True)
class Goal:
    """One row of the table: a metric, how it is shown, and its goal (None: shown only)."""

    key: str
    label: str
    goal: str
    met: object = None  # callable(value) -> bool, or None


def _between(lo, hi):
    return lambda v: v is not None and math.isfinite(v) and lo <= v <= hi


GOALS = (
    Goal("outcome", "outcome, first contact", "landed, main",
         lambda v: v == "landed, main"),
    Goal("sink_mps", "sink at first contact [m/s]", "<= 1.0", _between(0.0, 1.0)),
    Goal("pitch_deg", "pitch at first contact [deg]", "0-12", _between(0.0, 12.0)),
    Goal("x_m", "first contact past the threshold [m]", "0-450", _between(0.0, 450.0)),
    Goal("theta_p_max_deg", "max abs theta_p, engagement + 2 s to disengagement [deg]", "<= 0.5",
         _between(0.0, 0.5)),
    Goal("h_err_m", "height error at disengagement [m]", "abs <= 0.5", _between(-0.5, 0.5)),
    Goal("x_disengage_m", "disengagement past the threshold [m]", ""),
    Goal("tv_deg", "elevator total variation under the MPC [deg]", f"<= {PAPER_MPC_TV_DEG / 4:g}",
         _between(0.0, PAPER_MPC_TV_DEG / 4)),
    Goal("limit_hold_s", "longest stretch at the elevator limit under the MPC [s]", "<= 0.2",
         _between(0.0, 0.2 + 1e-9)),
    Goal("violations", "interval violations", "0", lambda v: v == 0),
    Goal("frame_ms", "compute per frame p50 / p99 [ms]", ""),
    Goal("cost_ratio", "frame_cost_ratio_p99", ""),
)


def _f(v) -> float:
    try:
        return float(v)
    except (TypeError, ValueError):
        return float("nan")


def mpc_elevator(run) -> tuple[np.ndarray, float]:
    """The elevator [deg] on the MPC frames, in order, and the frame period [s]."""
    t = np.asarray(run.t, dtype=float)
    phase = run.cols.get("phase", np.array([""] * len(t), dtype=object))
    el = run.col("elevator_deg")
    return el[phase == "mpc"], float(t[1] - t[0]) if len(t) > 1 else float("nan")


def elevator_tv_deg(el: np.ndarray) -> float:
    """Total variation sum |u(k) - u(k-1)| of a command sequence [deg]."""
    return float(np.abs(np.diff(el)).sum()) if len(el) > 1 else 0.0


def longest_at_limit_frames(el: np.ndarray, limit_deg: float, tol_deg: float = AT_LIMIT_TOL_DEG) -> int:
    """The longest run of consecutive frames whose command is held at one limit (a jump from
    one limit to the other starts a new run)."""
    best = run = 0
    side = 0
    for u in el:
        now = 1 if u >= limit_deg - tol_deg else -1 if u <= -(limit_deg - tol_deg) else 0
        run = run + 1 if now != 0 and now == side else (1 if now != 0 else 0)
        side = now
        best = max(best, run)
    return best


def metrics(run) -> dict:
    """Each :data:`GOALS` key's value for one run (a :class:`~harness.runfolder.figures.RunData`).

    Values a run does not have (no contact, no disengagement) are None."""
    s = run.summary
    el, period_s = mpc_elevator(run)
    limit = float(run.scenario.controller.elevator_limit_deg)
    contact = s.get("first_contact")
    p50, p99 = _f(s.get("frame_ms_p50")), _f(s.get("frame_ms_p99"))

    def num(key):
        v = _f(s.get(key))
        return v if math.isfinite(v) else None

    return {
        "outcome": f"{s.get('outcome', '?')}, {contact or 'no contact'}",
        "sink_mps": num("touchdown_sink_mps"),
        "pitch_deg": num("touchdown_pitch_deg"),
        "x_m": num("touchdown_x_m"),
        "theta_p_max_deg": num("gs_error_max_deg"),
        "h_err_m": num("height_error_at_disengage_m"),
        "x_disengage_m": num("x_at_disengage_m"),
        "tv_deg": elevator_tv_deg(el) if len(el) else None,
        "limit_hold_s": longest_at_limit_frames(el, limit) * period_s if len(el) else None,
        "violations": s.get("interval_violations"),
        "frame_ms": (p50, p99),
        "cost_ratio": num("frame_cost_ratio_p99"),
    }


def _cell(key: str, v) -> str:
    if v is None:
        return "n/a"
    if key == "frame_ms":
        return f"{v[0]:.1f} / {v[1]:.0f}"
    if key in ("outcome", "violations"):
        return str(v)
    if key == "tv_deg":
        return f"{v:.0f}"
    if key in ("sink_mps", "h_err_m", "theta_p_max_deg", "limit_hold_s"):
        return f"{v:.2f}"
    return f"{v:.1f}"


def goal_table(labels: list[str], runs: list) -> tuple[str, list[int]]:
    """A markdown table, one column per run and the goal last; a missed goal is marked
    ``(missed)``. Returns the table and, per run, how many goals it misses."""
    ms = [metrics(r) for r in runs]
    missed = [0] * len(runs)
    lines = ["| metric | " + " | ".join(labels) + " | goal |",
             "| --- |" + " --- |" * (len(labels) + 1)]
    for g in GOALS:
        cells = []
        for i, m in enumerate(ms):
            text = _cell(g.key, m[g.key])
            if g.met is not None and not g.met(m[g.key]):
                missed[i] += 1
                text += " (missed)"
            cells.append(text)
        lines.append(f"| {g.label} | " + " | ".join(cells) + f" | {g.goal or '-'} |")
    n_goals = sum(g.met is not None for g in GOALS)
    lines.append("| goals met | " + " | ".join(f"{n_goals - k} of {n_goals}" for k in missed) + " | |")
    return "\n".join(lines) + "\n", missed


def main(argv=None) -> int:
    from harness.runfolder.figures import figure_landing, load_run

    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("runs", nargs="+", help="run folders")
    ap.add_argument("--labels", help="comma-separated column names (default: the scenarios' names)")
    ap.add_argument("--md", help="also write the table here")
    ap.add_argument("--figure", help="write the comparison figure (PNG) here")
    args = ap.parse_args(argv)
    runs = [load_run(Path(p)) for p in args.runs]
    labels = args.labels.split(",") if args.labels else [r.scenario.name for r in runs]
    if len(labels) != len(runs):
        raise SystemExit(f"--labels: {len(labels)} names for {len(runs)} runs")
    text, _ = goal_table(labels, runs)
    print(text, end="")
    if args.md:
        write_text_atomic(Path(args.md), text)
    if args.figure:
        for i, (r, name) in enumerate(zip(runs, labels)):
            r.label, r.color = name, f"C{i % 10}"
        figure_landing(runs, Path(args.figure), "the landing: " + " vs ".join(labels))
    return 0
