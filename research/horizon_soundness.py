"""Does the horizon's bank and pitch hold the truth, and the flare's height bound with that bank?

Samples poses in three families, a third each: on the approach (30-1,500 m out, on the 1:9
slope +-30 %), low over the runway (the flare and the roll-out: camera 0.8-6 m up, from 50 m
before the runway's beginning to 800 m past it) and anywhere in the box (1,500 m out to 900 m
past, 0.8-200 m up); bank +-15 deg, yaw +-20 deg, pitch -10..+15 deg, a lateral offset within one
runway width, resolutions 160x120 to 1920x1440, runway widths 15-60 m, horizontal fields of view
32 and 50 deg (the vertical from the 4:3 aspect). Each pose is rendered with the sky painted
(``camera.horizon``) and read by :class:`~harness.vision.horizon.HorizonBound`; for the low
family the flare's height bound is computed with the horizon's bank in place of its roll
hypothesis (:class:`~harness.vision.height.HeightBound` on the image with the sky painted as
ground, as the loop reads it, checked against the horizon's pitch) beside the bound under the
3-deg hypothesis, and the side lines' heading and offset
(:class:`~harness.vision.lateral_flare.SideLineLateralBound`) with the horizon's bank and pitch. Counts, per
resolution and per family, how often each bound exists, its violations and median widths.

``python scripts/horizon_soundness.py --poses 20000 --out results/vision/horizon-soundness.json``
"""

from __future__ import annotations

import math
import sys

import numpy as np

from harness.config import Pose
from harness.vision.camera import Camera
from harness.vision.height import HeightBound
from harness.vision.horizon import HorizonBound
from harness.vision.lateral_flare import SideLineLateralBound
from research.studyio import Setups, pose_study

RESOLUTIONS = ((160, 120), (320, 240), (640, 480), (1024, 768), (1920, 1440))
HFOVS_DEG = (32.0, 50.0)
FAMILIES = ("approach", "low", "box")



def sample_poses(n, seed):
    """``n`` tuples ``(family, (width_px, height_px, runway_width_m, hfov_deg), Pose)``."""
    rng = np.random.default_rng(seed)
    out = []
    for i in range(n):
        w, h = RESOLUTIONS[rng.integers(len(RESOLUTIONS))]
        hfov = HFOVS_DEG[rng.integers(len(HFOVS_DEG))]
        rw = float(np.round(rng.uniform(15, 60), 1))
        family = FAMILIES[i % 3]
        if family == "approach":
            x = -rng.uniform(30.0, 1500.0)
            z = -x / 9.0 * rng.uniform(0.7, 1.3)
        elif family == "low":
            x, z = rng.uniform(-50.0, 800.0), rng.uniform(0.8, 6.0)
        else:
            x, z = rng.uniform(-1500.0, 900.0), rng.uniform(0.8, 200.0)
        pose = Pose(x_m=x, y_m=rng.uniform(-1.0, 1.0) * rw, z_m=z,
                    roll_rad=math.radians(rng.uniform(-15.0, 15.0)), pitch_rad=math.radians(rng.uniform(-10.0, 15.0)),
                    yaw_rad=math.radians(rng.uniform(-20.0, 20.0)))
        out.append((family, (w, h, rw, hfov), pose))
    return out



def evaluate(samples):
    """Per sample a dict of its bounds' ``(lo, hi, truth)`` (only those that exist)."""
    setups = Setups(lambda cc, rc: (Camera(cc, rc), HorizonBound(cc, rc), HeightBound(cc, rc),
                                    SideLineLateralBound(cc, rc)), horizon=True)
    rows = []
    for family, key, pose in samples:
        cam, hz, hb, lat = setups(key)
        img = cam.render(pose)
        b = hz.bound(img)
        checks = {}
        if b is not None:
            checks["roll"] = (b.roll_lo_rad, b.roll_hi_rad, pose.roll_rad)
            checks["pitch"] = (b.pitch_lo_rad, b.pitch_hi_rad, pose.pitch_rad)
        if family == "low":
            ground = hz.ground(img)
            h3 = hb.bound(ground)
            if h3 is not None:
                checks["h_3deg"] = (h3.h_lo, h3.h_hi, pose.z_m)
                checks["htheta_3deg"] = (h3.theta_lo, h3.theta_hi, pose.pitch_rad)
            if b is not None:
                hm = hb.bound(ground, roll=(b.roll_lo_rad, b.roll_hi_rad), far_profile=True,
                              pitch=(b.pitch_lo_rad, b.pitch_hi_rad))
                if hm is not None:
                    checks["h"] = (hm.h_lo, hm.h_hi, pose.z_m)
                    checks["htheta"] = (hm.theta_lo, hm.theta_hi, pose.pitch_rad)
                lb = lat.bound(ground, roll=(b.roll_lo_rad, b.roll_hi_rad), far_profile=True,
                               pitch=(b.pitch_lo_rad, b.pitch_hi_rad))
                if lb is not None:
                    checks["side_yaw"] = (lb.yaw_lo_rad, lb.yaw_hi_rad, pose.yaw_rad)
                    if math.isfinite(lb.offset_lo_m) and math.isfinite(lb.offset_hi_m):
                        checks["side_offset"] = (lb.offset_lo_m, lb.offset_hi_m, pose.y_m)
        rows.append({"family": family, "key": key, "pose": pose, "checks": checks})
    return rows


NAMES = ("roll", "pitch", "h", "htheta", "side_yaw", "side_offset", "h_3deg", "htheta_3deg")
#: width units: angles [deg]; heights [fraction of the true height]; offsets [m]
_REL = ("h", "h_3deg")
_METRES = ("side_offset",)


def _stats(rows):
    out = {"poses": len(rows)}
    for name in NAMES:
        widths, n, bad = [], 0, 0
        for r in rows:
            c = r["checks"].get(name)
            if c is None:
                continue
            lo, hi, t = c
            n += 1
            bad += not (lo <= t <= hi)
            widths.append((hi - lo) / t if name in _REL else (hi - lo) if name in _METRES else math.degrees(hi - lo))
        if n or name in ("roll", "pitch"):
            out[name] = {"bounded": n, "violations": bad,
                         "median_width": float(np.median(widths)) if widths else None,
                         "p95_width": float(np.percentile(widths, 95)) if widths else None}
    return out


def summarize(rows):
    """Totals, and per family and per resolution."""
    bad = sum(not (lo <= t <= hi) for r in rows for name, (lo, hi, t) in r["checks"].items()
              if not name.endswith("_3deg"))
    return {
        "what": ("bank and pitch from the horizon (harness.vision.horizon); for the low poses the flare's "
                 "height bound with the horizon's bank (h, htheta) beside the bound under its 3-deg roll "
                 "hypothesis (h_3deg, htheta_3deg), and the side lines' heading and offset with the horizon's bank and pitch "
                 "(side_yaw, side_offset); widths in deg, heights as a fraction of the true height, offsets in m"),
        "violations_measured": bad,
        "all": _stats(rows),
        "by_family": {f: _stats([r for r in rows if r["family"] == f]) for f in FAMILIES},
        "by_resolution": {f"{w}x{h}": _stats([r for r in rows if r["key"][:2] == (w, h)]) for w, h in RESOLUTIONS},
    }


def main(argv=None) -> int:
    return pose_study(argv, __doc__, "horizon_soundness", 20000, 20251225,
                      lambda n, seed: summarize(evaluate(sample_poses(n, seed))), "violations_measured")


if __name__ == "__main__":
    sys.exit(main())
