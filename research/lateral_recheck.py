"""A sweep flown before the lateral touchdown existed, judged across the runway too.

For each run folder of a sweep whose first contact was judged along the runway only, the
lateral facts of the contact are recovered from its ``timeseries.csv`` (the first ``ground``
frame's offset, heading and bank; the sideways velocity from the offset's change over the
frame before it, so the drift is a one-frame difference, not the plant's own velocity) and
the contact judged again by :func:`harness.flight.supervisor.contact_outcome` with the
run's ``stop`` limits.

``python scripts/lateral_recheck.py SWEEP_DIR [--out CSV]``
"""

from __future__ import annotations

import argparse
import csv
import json
import math
from collections import Counter
from pathlib import Path

from harness.config import PlantState, Pose
from harness.flight.supervisor import contact_outcome, lateral_contact
from harness.runfolder.storage import write_csv_atomic
from harness.scenario.loader import load_scenario


def recheck(run_dir: Path) -> dict | None:
    """The run's outcome as flown and as judged across the runway (None: no summary)."""
    try:
        summary = json.loads((run_dir / "summary.json").read_text())
    except (OSError, ValueError):
        return None
    row = {"run_id": run_dir.name, "outcome": summary["outcome"], "lateral_outcome": summary["outcome"],
           "touchdown_y_m": None, "touchdown_heading_deg": None, "drift_mps": None, "edge_margin_m": None}
    contact = (summary.get("events") or {}).get("contact")
    if not contact:
        return row
    with open(run_dir / "timeseries.csv", newline="") as fh:
        rows = list(csv.DictReader(fh))
    i = next((j for j, r in enumerate(rows) if r["phase"] == "ground"), None)
    if i is None or i == 0:
        return row
    s = load_scenario(run_dir / "scenario.yaml")
    g, before = rows[i], rows[i - 1]
    vy = (float(g["py_m"]) - float(before["py_m"])) / s.frame_period_s
    state = PlantState(t_s=float(g["t"]), px_m=float(g["px_m"]), pz_m=float(g["pz_m"]), vx_mps=float(g["vx_mps"]),
                       vz_mps=float(g["vz_mps"]), theta_rad=float(g["theta_rad"]), q_radps=float(g["q_radps"]),
                       airspeed_mps=float(g["airspeed_mps"]), alpha_rad=float(g["alpha_rad"]),
                       camera=Pose(0, 0, 0, 0, 0, 0), py_m=float(g["py_m"]), vy_mps=vy,
                       roll_rad=float(g["roll_rad"]), yaw_rad=float(g["yaw_rad"]))
    lateral = lateral_contact(state, s.runway.width_m, s.aircraft.main_gear_x_m, s.aircraft.main_gear_half_track_m)
    outcome, _ = contact_outcome({**contact, **lateral}, s.stop, s.runway.length_m)
    row.update(lateral_outcome=str(outcome), touchdown_y_m=round(lateral["py_m"], 3),
               touchdown_heading_deg=round(math.degrees(lateral["yaw_rad"]), 3),
               drift_mps=round(lateral["drift_mps"], 3), edge_margin_m=round(lateral["edge_margin_m"], 3))
    return row


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("sweep_dir", type=Path)
    ap.add_argument("--out", type=Path)
    a = ap.parse_args(argv)
    rows = [r for d in sorted((a.sweep_dir / "runs").iterdir()) if d.is_dir() and (r := recheck(d)) is not None]
    flown = Counter(r["outcome"] for r in rows)
    judged = Counter(r["lateral_outcome"] for r in rows)
    print(f"{len(rows)} runs; landed as flown {flown.get('landed', 0)}, judged across the runway too "
          f"{judged.get('landed', 0)}; {dict(sorted(judged.items()))}")
    if a.out is not None:
        write_csv_atomic(a.out, rows)
    return 0
