"""Which MPC frames violate the soft terminal constraint, from a run's ``timeseries.csv``.

A frame violates it when its ``mpc_terminal_violation`` (the scaled norm of the
terminal slack) exceeds ``--tol``. Splits the MPC frames into violating and
not, and per group counts the frames whose command sits at the elevator limit
and summarizes the estimate's equilibrium pitch ``|theta_0|`` (``est_theta_0``):
the terminal state ``x~(k+H) = 0`` puts the pitch at theta_0 by t_f, and the
elevator's bound makes it unreachable when theta_0 is far from the pitch.

Usage: python scripts/terminal_violations.py RUN_DIR [--tol 1e-6] [--limit-deg 12]
"""

from __future__ import annotations

import argparse
import csv
import math
from pathlib import Path

import numpy as np


def _f(v) -> float:
    try:
        return float(v)
    except (TypeError, ValueError):
        return float("nan")


def split(rows: list[dict], tol: float = 1e-6, limit_deg: float = 12.0) -> dict[str, dict]:
    """``{"violated": {...}, "met": {...}}`` over the rows with an MPC solve: frames, frames at
    the elevator limit (within 0.01 deg), and the median and max of |theta_0| [deg]."""
    mpc = [r for r in rows if str(r.get("mpc_ok", "")).strip() != ""]
    out = {}
    for name, keep in (("violated", True), ("met", False)):
        grp = [r for r in mpc if (_f(r["mpc_terminal_violation"]) > tol) == keep]
        th0 = np.array([abs(math.degrees(_f(r["est_theta_0"]))) for r in grp])
        th0 = th0[np.isfinite(th0)]
        out[name] = {
            "frames": len(grp),
            "at_limit": sum(abs(_f(r["elevator_deg"])) >= limit_deg - 0.01 for r in grp),
            "theta0_median_deg": float(np.median(th0)) if th0.size else float("nan"),
            "theta0_max_deg": float(th0.max()) if th0.size else float("nan"),
        }
    return out


def table(result: dict[str, dict]) -> str:
    """The markdown table of :func:`split`."""
    lines = ["| MPC frames | frames | command at the elevator limit | median / max abs(theta_0) estimate [deg] |",
             "| --- | --- | --- | --- |"]
    for name, e in result.items():
        lines.append(f"| terminal constraint {name} | {e['frames']} | {e['at_limit']} | "
                     f"{e['theta0_median_deg']:.2f} / {e['theta0_max_deg']:.2f} |")
    return "\n".join(lines) + "\n"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("run_dir")
    ap.add_argument("--tol", type=float, default=1e-6)
    ap.add_argument("--limit-deg", type=float, default=12.0)
    args = ap.parse_args(argv)
    with open(Path(args.run_dir) / "timeseries.csv", newline="") as fh:
        rows = list(csv.DictReader(fh))
    print(table(split(rows, args.tol, args.limit_deg)), end="")
    return 0
