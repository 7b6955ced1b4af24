"""How far out each camera resolution sees the runway at all (evidence for the envelope's edge).

The detector needs the runway's side edges resolved well enough to bound the vanishing point
and the roll; far out at a low resolution they are a few pixels apart and it reports the
runway as not seen. This renders the runway from poses on the 1:9 slope (wings level, on the
centreline, pitch -4 to 2 deg) at each distance and counts the poses the image pipeline
measures. A start beyond a resolution's range is a run that never sees the runway: the
envelope reports it apart from the controller's failures (``reference_flight.py envelope``).

Usage: ``python scripts/detection_range.py [--distances 300 500 ...]``
"""

from __future__ import annotations

import argparse
import math

from harness.config import GlideSlopeConfig, Pose, RunwayConfig
from harness.vision.camera import CameraConfig
from harness.vision.detector import NotSeen
from harness.vision.pipeline import VisionPipeline

#: the envelope sweeps' resolutions (4:3, the same 32 x 24 deg field of view)
RESOLUTIONS = ((320, 240), (640, 480), (1920, 1440))
DISTANCES_M = (300, 500, 600, 700, 800, 1000, 1200, 1400, 1500, 1600)
PITCHES_DEG = (-4.0, -2.0, 0.0, 2.0)


def measured_share(width_px: int, height_px: int, distance_m: float, ratio: float = 9.0) -> float:
    """Share of the slope poses at ``distance_m`` whose image the pipeline measures."""
    pipe = VisionPipeline(CameraConfig(width_px=width_px, height_px=height_px), RunwayConfig(), GlideSlopeConfig())
    seen = 0
    for pitch in PITCHES_DEG:
        pose = Pose(x_m=-distance_m, y_m=0.0, z_m=distance_m / ratio, roll_rad=0.0,
                    pitch_rad=math.radians(pitch), yaw_rad=0.0)
        s = pipe.see(pose)
        seen += not isinstance(s.detection, NotSeen) and s.measurement is not None
    return seen / len(PITCHES_DEG)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--distances", type=float, nargs="+", default=list(DISTANCES_M), metavar="M")
    args = ap.parse_args(argv)
    print("| resolution | " + " | ".join(f"{d:g} m" for d in args.distances) + " |")
    print("|---|" + "---|" * len(args.distances))
    for w, h in RESOLUTIONS:
        print(f"| {w}x{h} | " + " | ".join(f"{measured_share(w, h, d):.2f}" for d in args.distances) + " |")
    return 0
