"""Does the horizon keep the flare's intervals sound in strong turbulence?

``headwind5`` (its lateral axis the true-state wing leveler, whose banks the turbulence
stretches past the flare height bound's 3-deg roll hypothesis) flown at JSBSim's milspec
turbulence severities 4 and 5 (10 and 15 m/s at 20 ft), with and without the horizon
(``camera.horizon``), over several scenario seeds. Per run: the outcome, the frames whose
intervals miss the truth (``interval_violations``, and per quantity), the flare's frames and
how many have a height bound, and the largest true bank in the flare.

``python scripts/turbulence_horizon.py --out results/lateral/turbulence-horizon.json``
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from concurrent.futures import ProcessPoolExecutor

import numpy as np

import harness
from harness.flight.metrics import ALWAYS_CHECKED, INTERVAL_QUANTITIES
from harness.runfolder.storage import write_text_atomic

#: (severity, wind at 20 ft [m/s])
TURBULENCE = ((4, 10.0), (5, 15.0))
#: scenario seeds; JSBSim draws the same turbulence from seeds 0 and 1 (its generator maps a zero seed to one)
SEEDS = (1, 2, 3)


def _violations_by_quantity(ts) -> dict:
    detected = ts["detected"].to_numpy() == 1
    out = {}
    for q in INTERVAL_QUANTITIES:
        if f"{q}_lo" not in ts:
            continue
        rows = np.ones_like(detected) if q in ALWAYS_CHECKED else detected
        lo, hi, tr = (ts[f"{q}_{s}"].to_numpy(dtype=float)[rows] for s in ("lo", "hi", "true"))
        n = int((np.isfinite(lo) & np.isfinite(tr) & ~((lo <= tr) & (tr <= hi))).sum())
        if n:
            out[q] = n
    return out


def fly_one(args) -> dict:
    """One run: ``(severity, wind_mps, horizon, seed)`` -> its row."""
    severity, wind_mps, horizon, seed = args
    s = harness.load_scenario("headwind5", overrides=[
        "wind.turbulence.enabled=true", f"wind.turbulence.severity={severity}",
        f"wind.turbulence.wind_at_20ft_mps={wind_mps}", f"camera.horizon={str(horizon).lower()}", f"seed={seed}"])
    r = harness.run(s)
    ts = r.timeseries
    flare = (ts["phase"] == "flare").to_numpy()
    bank = np.abs(ts["roll_rad"].to_numpy(dtype=float))
    return {"severity": severity, "wind_at_20ft_mps": wind_mps, "horizon": horizon, "seed": seed,
            "outcome": r.summary["outcome"], "touchdown_x_m": r.summary.get("touchdown_x_m"),
            "interval_violations": r.summary["interval_violations"],
            "violations_by_quantity": _violations_by_quantity(ts),
            "flare_frames": int(flare.sum()),
            "flare_frames_height_bounded": int((flare & np.isfinite(ts["h_lo"].to_numpy(dtype=float))).sum()),
            "flare_bank_max_deg": round(math.degrees(float(bank[flare].max())), 2) if flare.any() else None}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--seeds", type=int, nargs="+", default=list(SEEDS))
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--out", default=None, help="write the rows as JSON here")
    a = ap.parse_args(argv)
    t0 = time.time()
    jobs = [(sev, w, hz, seed) for sev, w in TURBULENCE for hz in (False, True) for seed in a.seeds]
    with ProcessPoolExecutor(max_workers=a.workers) as pool:
        rows = list(pool.map(fly_one, jobs))
    totals = {}
    for hz in (False, True):
        sel = [r for r in rows if r["horizon"] == hz]
        totals["horizon" if hz else "no_horizon"] = {
            "runs": len(sel), "runs_with_violations": sum(r["interval_violations"] > 0 for r in sel),
            "violation_frames": sum(r["interval_violations"] for r in sel),
            "landed": sum(r["outcome"] == "landed" for r in sel),
            "flare_frames": sum(r["flare_frames"] for r in sel),
            "flare_frames_height_bounded": sum(r["flare_frames_height_bounded"] for r in sel)}
    out = {"what": ("headwind5 (true-state wing leveler) in milspec turbulence, with and without the horizon; "
                    "violation frames count every interval of the frame (interval_violations)"),
           "command": "python scripts/turbulence_horizon.py " + " ".join(sys.argv[1:] if argv is None else argv),
           "totals": totals, "rows": rows, "seconds": round(time.time() - t0, 1)}
    text = json.dumps(out, indent=1)
    if a.out:
        write_text_atomic(a.out, text + "\n")
    print(json.dumps(totals, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
