"""The TRUE-STATE reference of both axes in a crosswind: the vision lateral law flown on the
true bank, heading and offset, the glide-path tracker and the flare on the true height and
pitch (:func:`research.reference_flight.track`), at headwind5's point (its headwind, 250 m)
for each crosswind; the first contact judged along and across the runway. If it fails at a
crosswind, the vision landing has no margin there.

``python scripts/lateral_reference.py --out results/lateral/reference-crosswind.json``
"""

from __future__ import annotations

import argparse
import json
import sys

from harness.runfolder.storage import write_text_atomic
from research.reference_flight import track

#: crosswinds [m/s] from the right positive, to the c172p's maximum demonstrated 7.7 m/s
CROSSWINDS_MPS = (-7.7, -6.0, -4.0, -2.0, 0.0, 2.0, 4.0, 6.0, 7.7)


def fly(crosswinds=CROSSWINDS_MPS, extra=()) -> dict:
    """The reference at each crosswind; a mapping with the rows and the landed count."""
    rows = []
    for cw in crosswinds:
        r = track(["lateral.kind=vision", f"wind.crosswind_mps={cw}", *extra])
        rows.append({"crosswind_mps": cw, "outcome": r["outcome"], "outcome_reason": r["outcome_reason"],
                     "x_m": round(float(r.get("x_m", float("nan"))), 2),
                     "y_m": round(float(r.get("y_m", float("nan"))), 2)})
    landed = sum(r["outcome"] == "landed" for r in rows)
    return {"what": "true-state reference, both axes (vision lateral law on the truth), headwind5's point",
            "overrides": list(extra), "n": len(rows), "landed": landed, "rows": rows}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="results/lateral/reference-crosswind.json")
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help="a scenario override")
    a = ap.parse_args(argv)
    out = fly(extra=a.set)
    out["command"] = "python scripts/lateral_reference.py " + " ".join(sys.argv[1:] if argv is None else argv)
    write_text_atomic(a.out, json.dumps(out, indent=1) + "\n")
    print(f"{out['landed']} of {out['n']} crosswinds landed; {a.out}")
    return 0
