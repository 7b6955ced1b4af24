"""Time render, detect and measure per frame over a realistic approach.

Usage: .venv/bin/python scripts/bench_vision.py [--width 640 --height 480 --frames 600]

The approach: 250 m out on the 1:9 slope to 30 m, at 50 fps and 31 m/s ground
speed, with small roll/yaw/pitch oscillations like the wing leveler leaves.
Prints p50 / p99 milliseconds per stage and the total. Not a timed test.
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from harness.camera import Camera  # noqa: E402
from harness.config import CameraConfig, GlideSlopeConfig, Pose, RunwayConfig  # noqa: E402
from harness.detector import Detector, NotSeen  # noqa: E402
from harness.measurement import MeasurementModel  # noqa: E402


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


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--width", type=int, default=640)
    ap.add_argument("--height", type=int, default=480)
    ap.add_argument("--frames", type=int, default=600)
    args = ap.parse_args(argv)
    cc = CameraConfig(width_px=args.width, height_px=args.height)
    rc, gs = RunwayConfig(), GlideSlopeConfig()
    cam, det, mm = Camera(cc, rc), Detector(cc, rc), MeasurementModel(cc, rc, gs)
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


if __name__ == "__main__":
    main()
