"""How far the controller's state outputs are from the truth: the estimator's against the intervals' centres.

For each run folder, over its MPC frames with a detection, the rms error [deg] of
``theta_p`` and ``theta`` as the estimator reports them (``y1_est + y2_est``, ``y2_est``:
what the MPC's state is built from) and as the centres of the frame's CG-referenced
intervals (``y1cg``, ``theta``) give them, both against the logged truth (``theta_p_rad``,
``theta_rad``), and their ratio (estimate over centre). Then the median and range of the
ratios over the runs.

Usage: ``python scripts/state_error.py RUN_DIR ...`` (e.g. a sweep's ``runs/*``).
"""

from __future__ import annotations

import argparse
import csv
import math
import statistics
from pathlib import Path

DEG = math.pi / 180.0


def run_errors(run_dir: Path) -> dict | None:
    """rms errors [deg] of one run's MPC frames, or None with fewer than 2 usable frames."""
    sq = {"tp_est": 0.0, "tp_centre": 0.0, "th_est": 0.0, "th_centre": 0.0}
    n = 0
    with open(run_dir / "timeseries.csv", newline="") as fh:
        for r in csv.DictReader(fh):
            if r.get("phase") != "mpc":
                continue
            try:
                v = {k: float(r[k]) for k in ("y1_est", "y2_est", "y1cg_lo", "y1cg_hi", "theta_lo",
                                              "theta_hi", "theta_p_rad", "theta_rad")}
            except (KeyError, ValueError):
                continue
            if not all(math.isfinite(x) for x in v.values()):
                continue
            th_c = 0.5 * (v["theta_lo"] + v["theta_hi"])
            tp_c = 0.5 * (v["y1cg_lo"] + v["y1cg_hi"]) + th_c
            sq["tp_est"] += (v["y1_est"] + v["y2_est"] - v["theta_p_rad"]) ** 2
            sq["tp_centre"] += (tp_c - v["theta_p_rad"]) ** 2
            sq["th_est"] += (v["y2_est"] - v["theta_rad"]) ** 2
            sq["th_centre"] += (th_c - v["theta_rad"]) ** 2
            n += 1
    if n < 2:
        return None
    out = {k: math.sqrt(s / n) / DEG for k, s in sq.items()}
    out["frames"] = n
    return out


def table(run_dirs) -> str:
    """Markdown: one row per run, then the ratios' median and range."""
    md = ["| run | MPC frames | theta_p rms [deg]: estimate / centre | ratio | theta rms [deg]: estimate / centre | ratio |",
          "|---|---|---|---|---|---|"]
    ratios_p, ratios_t = [], []
    for d in run_dirs:
        e = run_errors(Path(d))
        if e is None or e["tp_centre"] == 0 or e["th_centre"] == 0:
            continue
        rp, rt = e["tp_est"] / e["tp_centre"], e["th_est"] / e["th_centre"]
        ratios_p.append(rp)
        ratios_t.append(rt)
        md.append(f"| {Path(d).name} | {e['frames']} | {e['tp_est']:.3f} / {e['tp_centre']:.3f} | {rp:.2f} | "
                  f"{e['th_est']:.3f} / {e['th_centre']:.3f} | {rt:.2f} |")
    if ratios_p:
        md += ["", f"{len(ratios_p)} runs; estimate over centre, theta_p: median {statistics.median(ratios_p):.2f} "
               f"(range {min(ratios_p):.2f}-{max(ratios_p):.2f}, above 1 in {sum(r > 1 for r in ratios_p)}); "
               f"theta: median {statistics.median(ratios_t):.2f} (range {min(ratios_t):.2f}-{max(ratios_t):.2f}, "
               f"above 1 in {sum(r > 1 for r in ratios_t)})"]
    return "\n".join(md) + "\n"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("run_dirs", nargs="+", type=Path)
    args = ap.parse_args(argv)
    print(table(args.run_dirs), end="")
    return 0
