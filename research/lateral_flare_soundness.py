"""Do the flare's side-line heading and offset bounds hold the truth, and how wide are they?

Samples flare and roll-out poses (camera height 0.5-15 m, ``x`` from -150 m to +600 m past
the runway's beginning, lateral offset within one runway width, yaw within ``--max-yaw-deg``, roll
within the bound's hypothesis, pitch -5..+12 deg, resolutions 160x120 to 1920x1440, runway
widths 15-60 m, horizontal fields of view from ``--hfov-deg`` (32 deg, the default camera's)
with the vertical one from the aspect ratio), renders each with the shipped camera, runs
:class:`~harness.vision.lateral_flare.SideLineLateralBound` as the loop does (``far_profile``;
``--no-far-profile`` for the bound's default reading) and counts the frames whose true
yaw or offset lies outside its interval, with the median widths by height and ``|roll|`` bin
and the reasons the bound was None.

``python scripts/lateral_flare_soundness.py --poses 8000 --max-yaw-deg 20 --hfov-deg 32 50 --out results/vision/lateral-flare-soundness.json``
"""

from __future__ import annotations

import argparse
import math
import sys
import time

import numpy as np

from harness.config import Pose, RunwayConfig
from harness.vision.camera import Camera, CameraConfig
from harness.vision.detector import MIN_ROWS
from harness.vision.lateral_flare import SideLineLateralBound
from research.studyio import finish, vfov_deg

RESOLUTIONS = ((160, 120), (320, 240), (640, 480), (1024, 768), (1280, 960), (1920, 1440))
#: camera height bins [m] and |roll| bins [deg]
HEIGHT_BINS = ((0.0, 2.0), (2.0, 5.0), (5.0, 15.0))
ROLL_BINS = ((0.0, 1.0), (1.0, 3.0), (3.0, 5.0))


def sample_flare_poses(n, seed, max_roll_deg=5.0, resolutions=RESOLUTIONS, max_yaw_deg=10.0, hfovs_deg=(32.0,)):
    """``n`` tuples ``((width_px, height_px, runway_width_m, hfov_deg), Pose)`` of the flare and
    roll-out: yaw within ``max_yaw_deg``, the horizontal field of view one of ``hfovs_deg``
    (drawn only where there are several, so that one field of view gives the same poses)."""
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(n):
        w, h = resolutions[rng.integers(len(resolutions))]
        rw = float(np.round(rng.uniform(15, 60), 1))
        pose = Pose(x_m=rng.uniform(-150.0, 600.0), y_m=rng.uniform(-1.0, 1.0) * rw, z_m=rng.uniform(0.5, 15.0),
                    roll_rad=math.radians(rng.uniform(-max_roll_deg, max_roll_deg)),
                    pitch_rad=math.radians(rng.uniform(-5.0, 12.0)),
                    yaw_rad=math.radians(rng.uniform(-max_yaw_deg, max_yaw_deg)))
        hfov = float(hfovs_deg[rng.integers(len(hfovs_deg))]) if len(hfovs_deg) > 1 else float(hfovs_deg[0])
        out.append(((w, h, rw, hfov), pose))
    return out


class Setups:
    """Camera and bound per ``(width_px, height_px, runway_width_m)``, built once."""

    def __init__(self, max_roll_deg=5.0):
        self.max_roll_deg = max_roll_deg
        self._cache = {}

    def __call__(self, key):
        if key not in self._cache:
            w, h, rw, hfov = key
            cc = CameraConfig(width_px=w, height_px=h, hfov_deg=hfov, vfov_deg=vfov_deg(hfov, w, h))
            rc = RunwayConfig(width_m=rw)
            self._cache[key] = (Camera(cc, rc), SideLineLateralBound(cc, rc, max_roll_deg=self.max_roll_deg))
        return self._cache[key]


def _why_no_side_lines(image, background):
    """A coarse reason the side edges were not read: nothing in view, too few rows with both
    side edges inside the image, or the reader's own checks (straightness, vanishing point,
    occluder checks, the far and near rows skipped)."""
    mask = image != background
    if not mask.any():
        return "no side lines: runway not in view"
    rows = mask.any(axis=1)
    inside = rows & ~mask[:, 0] & ~mask[:, -1]
    if inside.sum() < 2 * MIN_ROWS:
        return "no side lines: fewer than 8 rows with both side edges inside the image"
    return "no side lines: the reader's checks (straightness, vanishing point, end rows)"


def evaluate(samples, max_roll_deg=5.0, far_profile=True):
    """Per sample a dict: the key, the pose, the bound (or None) and the reason it is None.

    ``far_profile`` True (default) reads the side lines as the loop does in the flare (the far
    rows skipped from the column tops too); False as ``SideLineLateralBound.bound``'s default."""
    setups = Setups(max_roll_deg)
    rows = []
    for key, pose in samples:
        cam, lb = setups(key)
        img = cam.render(pose)
        b = lb.bound(img, far_profile=far_profile)
        reason = lb.last_reason
        if b is None and reason == "no side lines":
            reason = _why_no_side_lines(img, cam.runway.background_level)
        rows.append({"key": key, "pose": pose, "bound": b, "reason": reason})
    return rows


def violations(rows):
    """The rows whose true yaw or offset lies outside the bound's interval."""
    bad = []
    for r in rows:
        b, p = r["bound"], r["pose"]
        if b is None:
            continue
        if not (b.yaw_lo_rad <= p.yaw_rad <= b.yaw_hi_rad) or not (b.offset_lo_m <= p.y_m <= b.offset_hi_m):
            bad.append(r)
    return bad


def _median(x):
    return float(np.median(x)) if len(x) else None


def _widths(rows):
    bounded = [r for r in rows if r["bound"] is not None]
    yaw = [math.degrees(r["bound"].yaw_hi_rad - r["bound"].yaw_lo_rad) for r in bounded]
    finite = [r for r in bounded if math.isfinite(r["bound"].offset_hi_m - r["bound"].offset_lo_m)]
    off = [r["bound"].offset_hi_m - r["bound"].offset_lo_m for r in finite]
    off_w = [(r["bound"].offset_hi_m - r["bound"].offset_lo_m) / r["key"][2] for r in finite]
    return {"frames": len(rows), "bounded": len(bounded), "offset_finite": len(finite),
            "median_yaw_width_deg": _median(yaw), "median_offset_width_m": _median(off),
            "median_offset_width_runway_widths": _median(off_w)}


def summarize(rows, max_roll_deg, far_profile=True):
    bad = violations(rows)
    reasons: dict[str, int] = {}
    for r in rows:
        if r["bound"] is None:
            reasons[r["reason"]] = reasons.get(r["reason"], 0) + 1
    none_by_h = {}
    for lo, hi in HEIGHT_BINS:
        c: dict[str, int] = {}
        for r in rows:
            if r["bound"] is None and lo <= r["pose"].z_m < hi:
                c[r["reason"]] = c.get(r["reason"], 0) + 1
        none_by_h[f"{lo:g}-{hi:g} m"] = c
    by_h = {f"{lo:g}-{hi:g} m": _widths([r for r in rows if lo <= r["pose"].z_m < hi]) for lo, hi in HEIGHT_BINS}
    by_roll = {f"{lo:g}-{hi:g} deg": _widths([r for r in rows if lo <= abs(math.degrees(r["pose"].roll_rad)) <= hi])
               for lo, hi in ROLL_BINS}
    by_res = {f"{w}x{h}": _widths([r for r in rows if r["key"][:2] == (w, h)]) for w, h in RESOLUTIONS}
    by_h_640 = {f"{lo:g}-{hi:g} m": _widths([r for r in rows if lo <= r["pose"].z_m < hi and r["key"][:2] == (640, 480)])
                for lo, hi in HEIGHT_BINS}
    return {"max_roll_deg": max_roll_deg, "far_profile": bool(far_profile), "poses": len(rows), "violations": len(bad),
            "violation_examples": [{"key": list(r["key"]), "pose": vars(r["pose"]), "bound": vars(r["bound"])}
                                   for r in bad[:10]],
            "all": _widths(rows), "none_reasons": reasons, "none_reasons_by_height": none_by_h, "by_height": by_h, "by_abs_roll": by_roll,
            "by_resolution": by_res, "by_height_640x480": by_h_640}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--poses", type=int, default=6000)
    ap.add_argument("--seed", type=int, default=20250601)
    ap.add_argument("--max-roll-deg", type=float, default=5.0)
    ap.add_argument("--max-yaw-deg", type=float, default=10.0)
    ap.add_argument("--hfov-deg", type=float, nargs="+", default=[32.0],
                    help="horizontal fields of view drawn from (the vertical from the aspect ratio)")
    ap.add_argument("--no-far-profile", action="store_true",
                    help="skip the far rows by the widths alone (the bound's default), not as the loop reads")
    ap.add_argument("--out", default=None, help="write the summary as JSON here")
    args = ap.parse_args(argv)
    t0 = time.time()
    far_profile = not args.no_far_profile
    rows = evaluate(sample_flare_poses(args.poses, args.seed, args.max_roll_deg, max_yaw_deg=args.max_yaw_deg,
                                       hfovs_deg=tuple(args.hfov_deg)), args.max_roll_deg, far_profile)
    out = summarize(rows, args.max_roll_deg, far_profile)
    out["max_yaw_deg"], out["hfov_deg"] = args.max_yaw_deg, list(args.hfov_deg)
    out["by_hfov"] = {f"{f:g} deg": _widths([r for r in rows if r["key"][3] == f]) for f in args.hfov_deg}
    out["command"] = ("python scripts/lateral_flare_soundness.py --poses {} --seed {} --max-roll-deg {:g} "
                      "--max-yaw-deg {:g} --hfov-deg {}{}{}"
                      .format(args.poses, args.seed, args.max_roll_deg, args.max_yaw_deg,
                              " ".join(f"{f:g}" for f in args.hfov_deg), "" if far_profile else " --no-far-profile",
                              f" --out {args.out}" if args.out else ""))
    finish(out, args.out, t0)
    return 1 if out["violations"] else 0


if __name__ == "__main__":
    sys.exit(main())
