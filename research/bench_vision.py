"""Time render, detect and measure per frame over a realistic approach.

Usage: .venv/bin/python scripts/bench_vision.py [--width 640 --height 480 --frames 600]

The approach: 250 m out on the 1:9 slope to 30 m, at 50 fps and 31 m/s ground
speed, with small roll/yaw/pitch oscillations like the wing leveler leaves.
Prints p50 / p99 milliseconds per stage and the total. Not a timed test.

``--tightness N`` instead prints the mean interval widths (and any violation)
over N random realistic-approach poses: distance 30-300 m, height on the 1:9
slope (+-5 %), pitch -10..+6 deg, roll and yaw within +-1 deg, lateral offset
within +-2 m.
"""

from __future__ import annotations

import argparse
import math
import time

import numpy as np


from harness.vision.camera import CameraConfig
from harness.config import GlideSlopeConfig, Pose, RunwayConfig
from harness.vision.detector import NotSeen
from harness.vision.pipeline import VisionPipeline


def approach(n: int):
    d = np.linspace(250.0, 30.0, n)
    t = np.arange(n) / 50.0
    for i in range(n):
        yield Pose(
            x_m=-d[i],
            y_m=1.5 * math.sin(0.3 * t[i]),
            z_m=d[i] / 9.0 * (1 + 0.05 * math.sin(0.5 * t[i])),
            roll_rad=math.radians(0.8 * math.sin(1.1 * t[i])),
            pitch_rad=math.radians(-1.0 + 2.0 * math.sin(0.7 * t[i])),
            yaw_rad=math.radians(0.7 * math.sin(0.4 * t[i])),
        )


QUANT = ("phi_b", "wb", "wbp", "phi_e", "we", "theta", "y1", "z")


def realistic_poses(n, seed):
    rng = np.random.default_rng(seed)
    for _ in range(n):
        d = rng.uniform(30.0, 300.0)
        yield Pose(
            x_m=-d,
            y_m=rng.uniform(-2, 2),
            z_m=d / 9.0 * rng.uniform(0.95, 1.05),
            roll_rad=math.radians(rng.uniform(-1, 1)),
            pitch_rad=math.radians(rng.uniform(-10, 6)),
            yaw_rad=math.radians(rng.uniform(-1, 1)),
        )


def tightness(n, seed, width=640, height=480):
    cc = CameraConfig(width_px=width, height_px=height)
    rc, gs = RunwayConfig(), GlideSlopeConfig()
    pipe = VisionPipeline(cc, rc, gs)
    widths = {q: [] for q in QUANT}
    n_det, bad, reasons = 0, [], {}
    for pose in realistic_poses(n, seed):
        seen = pipe.see(pose)
        d, m = seen.detection, seen.measurement
        if isinstance(d, NotSeen):
            reasons[d.reason] = reasons.get(d.reason, 0) + 1
            continue
        if m is None:
            reasons["measure: unbounded"] = reasons.get("measure: unbounded", 0) + 1
            continue
        n_det += 1
        v = seen.violations
        if v:
            bad.append((pose, v))
        o = m.outputs
        for q, lo, hi in (
            ("phi_b", m.phi_b_lo, m.phi_b_hi), ("wb", m.wb_lo, m.wb_hi), ("wbp", m.wbp_lo, m.wbp_hi),
            ("phi_e", m.phi_e_lo, m.phi_e_hi), ("we", m.we_lo, m.we_hi), ("theta", m.theta_lo, m.theta_hi),
            ("y1", o.y1_lo, o.y1_hi), ("z", o.z_lo, o.z_hi),
        ):  # fmt: skip
            widths[q].append(hi - lo)
    return n_det, bad, reasons, widths


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--width", type=int, default=640)
    ap.add_argument("--height", type=int, default=480)
    ap.add_argument("--frames", type=int, default=600)
    ap.add_argument("--tightness", type=int, default=0, metavar="N", help="interval widths over N realistic poses")
    ap.add_argument("--seed", type=int, default=1)
    args = ap.parse_args(argv)
    if args.tightness:
        n_det, bad, reasons, widths = tightness(args.tightness, args.seed, args.width, args.height)
        print(f"poses {args.tightness}, measured {n_det}, violations {len(bad)}")
        for r, c in sorted(reasons.items(), key=lambda kv: -kv[1]):
            print(f"  NotSeen {c:6d}  {r}")
        for q in QUANT:
            a = np.array(widths[q])
            print(f"  {q:6s} mean {a.mean():10.5g}  median {np.median(a):10.5g}  p90 {np.percentile(a, 90):10.5g}")
        for b in bad[:10]:
            print("  FAIL", b)
        return
    cc = CameraConfig(width_px=args.width, height_px=args.height)
    rc, gs = RunwayConfig(), GlideSlopeConfig()
    pipe = VisionPipeline(cc, rc, gs)
    cam, det, mm = pipe.camera, pipe.detector, pipe.measurement      # timed stage by stage
    times = {"render": [], "detect": [], "measure": [], "total": []}
    seen = 0
    for _ in range(2):  # warm-up pass, then the timed pass
        for k in times:
            times[k].clear()
        seen = 0
        for pose in approach(args.frames):
            t0 = time.perf_counter()
            img = cam.render(pose)
            t1 = time.perf_counter()
            d = det.detect(img)
            t2 = time.perf_counter()
            m = None if isinstance(d, NotSeen) else mm.measure(d)
            t3 = time.perf_counter()
            seen += m is not None
            times["render"].append(t1 - t0)
            times["detect"].append(t2 - t1)
            times["measure"].append(t3 - t2)
            times["total"].append(t3 - t0)
    print(f"{args.width}x{args.height}, {args.frames} frames, {seen} measured")
    for k, v in times.items():
        a = np.array(v) * 1e3
        print(f"  {k:8s} p50 {np.percentile(a, 50):7.3f} ms   p99 {np.percentile(a, 99):7.3f} ms")
