"""What the pose studies share: square-pixel cameras per key, and their JSON summary's end."""

from __future__ import annotations

import argparse
import json
import math
import time

from harness.config import RunwayConfig
from harness.runfolder.storage import write_text_atomic
from harness.vision.camera import CameraConfig


def finish(out: dict, path, t0: float, indent: int = 2) -> None:
    """Stamp ``out`` with the seconds since ``t0``, write it as JSON to ``path`` (atomically;
    None: nowhere) and print it."""
    out["seconds"] = round(time.time() - t0, 1)
    text = json.dumps(out, indent=indent, default=float)
    if path:
        write_text_atomic(path, text + "\n")
    print(text)


def pose_study(argv, doc: str, script: str, poses: int, seed: int, run, failed_key: str) -> int:
    """The main of a pose study with only ``--poses``, ``--seed`` and ``--out``: ``run(poses,
    seed)`` gives the summary; exit 1 when its ``failed_key`` count is not zero."""
    ap = argparse.ArgumentParser(description=doc.split("\n\n")[0])
    ap.add_argument("--poses", type=int, default=poses)
    ap.add_argument("--seed", type=int, default=seed)
    ap.add_argument("--out", default=None, help="write the summary as JSON here")
    args = ap.parse_args(argv)
    t0 = time.time()
    out = run(args.poses, args.seed)
    out["command"] = f"python scripts/{script}.py --poses {args.poses} --seed {args.seed}" + (
        f" --out {args.out}" if args.out else "")
    finish(out, args.out, t0)
    return 1 if out[failed_key] else 0


def vfov_deg(hfov_deg, w, h):
    """Vertical field of view [deg] of square pixels for a horizontal one over ``w`` x ``h``."""
    return math.degrees(2 * math.atan(math.tan(math.radians(hfov_deg) / 2) * h / w))


class Setups:
    """``build(camera, runway)``'s readers per key ``(width_px, height_px, runway_width_m,
    hfov_deg)``, built once; ``camera_kw`` go to every :class:`CameraConfig`."""

    def __init__(self, build, **camera_kw):
        self._build, self._kw, self._cache = build, camera_kw, {}

    def __call__(self, key):
        if key not in self._cache:
            w, h, rw, hfov = key
            cc = CameraConfig(width_px=w, height_px=h, hfov_deg=hfov, vfov_deg=vfov_deg(hfov, w, h), **self._kw)
            self._cache[key] = self._build(cc, RunwayConfig(width_m=rw))
        return self._cache[key]
