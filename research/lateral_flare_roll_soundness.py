"""Does the roll from the marker bar's edges hold the truth, and do the flare's height/pitch and
heading/offset bounds computed with it (no roll hypothesis)?

Samples flare and roll-out poses (camera height 0.5-15 m, ``x`` from -150 m to +150 m past the
runway's beginning, lateral offset within one runway width, yaw and roll within 15 deg, pitch
-5..+12 deg, resolutions 160x120 to 1920x1440, runway widths 15-60 m, horizontal fields of
view 32 and 50 deg with the vertical one from the 4:3 aspect), renders each with the shipped
camera and runs :class:`~harness.vision.flare_roll.FlareBounds` (the roll measured, then
:class:`~harness.vision.height.HeightBound` and
:class:`~harness.vision.lateral_flare.SideLineLateralBound` with it) beside the height bound
under its 3-deg roll hypothesis. Counts, by camera height bin, how often each bound exists,
its violations (the truth outside) and median widths, and why the roll was not bounded.

``python scripts/lateral_flare_roll_soundness.py --poses 6000 --out results/vision/flare-roll-soundness.json``
"""

from __future__ import annotations

import math
import sys

import numpy as np

from harness.config import Pose
from harness.vision.camera import Camera
from harness.vision.flare_roll import FlareBounds
from harness.vision.height import HeightBound
from research.studyio import Setups, pose_study

RESOLUTIONS = ((160, 120), (320, 240), (640, 480), (1024, 768), (1280, 960), (1920, 1440))
HFOVS_DEG = (32.0, 50.0)
#: camera height bins [m]
HEIGHT_BINS = ((0.0, 2.0), (2.0, 5.0), (5.0, 15.0))



def sample_poses(n, seed, resolutions=RESOLUTIONS):
    """``n`` tuples ``((width_px, height_px, runway_width_m, hfov_deg), Pose)``."""
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(n):
        w, h = resolutions[rng.integers(len(resolutions))]
        hfov = HFOVS_DEG[rng.integers(len(HFOVS_DEG))]
        rw = float(np.round(rng.uniform(15, 60), 1))
        pose = Pose(x_m=rng.uniform(-150.0, 150.0), y_m=rng.uniform(-1.0, 1.0) * rw, z_m=rng.uniform(0.5, 15.0),
                    roll_rad=math.radians(rng.uniform(-15.0, 15.0)), pitch_rad=math.radians(rng.uniform(-5.0, 12.0)),
                    yaw_rad=math.radians(rng.uniform(-15.0, 15.0)))
        out.append(((w, h, rw, hfov), pose))
    return out



def evaluate(samples, hypothesis=True):
    """Per sample a dict: key, pose, the measured-roll bounds, the roll's reason for None and
    (``hypothesis``) the 3-deg height bound."""
    setups = Setups(lambda cc, rc: (Camera(cc, rc), FlareBounds(cc, rc), HeightBound(cc, rc)))
    rows = []
    for key, pose in samples:
        cam, fb, hb = setups(key)
        img = cam.render(pose)
        r = fb.bound(img)
        rows.append({"key": key, "pose": pose, "roll": r.roll, "height": r.height, "lateral": r.lateral,
                     "reason": fb.roll.last_reason, "height_3deg": hb.bound(img) if hypothesis else None})
    return rows


def checks(row):
    """``{name: (lo, hi, truth)}`` of every bound the row has."""
    p, out = row["pose"], {}
    if row["roll"] is not None:
        out["roll"] = (row["roll"].roll_lo_rad, row["roll"].roll_hi_rad, p.roll_rad)
    if row["height"] is not None:
        out["h"] = (row["height"].h_lo, row["height"].h_hi, p.z_m)
        out["htheta"] = (row["height"].theta_lo, row["height"].theta_hi, p.pitch_rad)
    if row["lateral"] is not None:
        out["yaw"] = (row["lateral"].yaw_lo_rad, row["lateral"].yaw_hi_rad, p.yaw_rad)
        out["offset"] = (row["lateral"].offset_lo_m, row["lateral"].offset_hi_m, p.y_m)
    if row.get("height_3deg") is not None:
        out["h_3deg"] = (row["height_3deg"].h_lo, row["height_3deg"].h_hi, p.z_m)
        out["htheta_3deg"] = (row["height_3deg"].theta_lo, row["height_3deg"].theta_hi, p.pitch_rad)
    return out


NAMES = ("roll", "h", "htheta", "yaw", "offset", "h_3deg", "htheta_3deg")
#: width units: roll, htheta, yaw [deg]; h [fraction of the true height]; offset [m]
_SCALE = {"roll": "deg", "htheta": "deg", "yaw": "deg", "htheta_3deg": "deg", "h": "rel", "h_3deg": "rel", "offset": "m"}


def violations(rows):
    """``[(row, name)]`` whose truth lies outside the interval."""
    return [(r, k) for r in rows for k, (lo, hi, x) in checks(r).items() if not lo <= x <= hi]


def _width(name, lo, hi, truth):
    if _SCALE[name] == "deg":
        return math.degrees(hi - lo)
    if _SCALE[name] == "rel":
        return (hi - lo) / truth
    return hi - lo


def _stats(rows, roll_le_3=False):
    out = {"frames": len(rows)}
    for name in NAMES:
        vals, n, bad = [], 0, 0
        for r in rows:
            c = checks(r).get(name)
            if c is None:
                continue
            if roll_le_3 and name.endswith("_3deg") and abs(r["pose"].roll_rad) > math.radians(3.0):
                continue
            n += 1
            bad += not (c[0] <= c[2] <= c[1])
            w = _width(name, *c)
            if math.isfinite(w):
                vals.append(w)
        out[name] = {"bounded": n, "violations": bad, "median_width": float(np.median(vals)) if vals else None}
    return out


def summarize(rows):
    reasons: dict[str, int] = {}
    for r in rows:
        if r["roll"] is None:
            reasons[r["reason"]] = reasons.get(r["reason"], 0) + 1
    by_h = {f"{lo:g}-{hi:g} m": _stats([r for r in rows if lo <= r["pose"].z_m < hi]) for lo, hi in HEIGHT_BINS}
    small = [r for r in rows if abs(r["pose"].roll_rad) <= math.radians(3.0)]
    both = [r for r in rows if r["height"] is not None and r["height_3deg"] is not None]
    paired = {}
    for lo, hi in HEIGHT_BINS:
        sel = [r for r in both if lo <= r["pose"].z_m < hi and abs(r["pose"].roll_rad) <= math.radians(3.0)]
        paired[f"{lo:g}-{hi:g} m"] = {
            "frames": len(sel),
            "median_h_width_rel_measured_roll": float(np.median([(r["height"].h_hi - r["height"].h_lo) / r["pose"].z_m for r in sel])) if sel else None,
            "median_h_width_rel_3deg": float(np.median([(r["height_3deg"].h_hi - r["height_3deg"].h_lo) / r["pose"].z_m for r in sel])) if sel else None}
    bad = violations(rows)
    measured = [v for v in bad if not v[1].endswith("_3deg")]
    return {"poses": len(rows), "violations_measured_roll": len(measured),
            "violations_3deg_hypothesis_all_rolls": sum(1 for v in bad if v[1].endswith("_3deg")),
            "violation_examples": [{"key": list(r["key"]), "pose": vars(r["pose"]), "bound": k} for r, k in measured[:10]],
            "widths_units": "roll, htheta, yaw: deg; h: fraction of the true height; offset: m",
            "all": _stats(rows), "by_height": by_h, "abs_roll_le_3deg": _stats(small, True),
            "h_width_paired_abs_roll_le_3deg_by_height": paired, "roll_none_reasons": reasons}


def main(argv=None) -> int:
    return pose_study(argv, __doc__, "lateral_flare_roll_soundness", 6000, 20250620,
                      lambda n, seed: summarize(evaluate(sample_poses(n, seed))), "violations_measured_roll")


if __name__ == "__main__":
    sys.exit(main())
