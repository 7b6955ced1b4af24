"""Which vision intervals hold the truth when the camera is banked, yawed and off the centre line.

Samples poses in the style of ``tests/unit/vision/test_soundness.py`` (resolutions
160x120 to 1920x1440, runway widths 10-60 m, distance 30-1500 m log-uniform, height on
the 1:9 slope +-30 %, pitch +-10 deg) over a wider lateral box (bank, yaw, lateral offset
in runway widths, defaults +-15 deg, +-20 deg, +-1.5 widths), runs the shipped camera,
detector and measurement model (:class:`~harness.vision.pipeline.VisionPipeline`), the
flare's height bound (:class:`~harness.vision.height.HeightBound`, its default
``max_roll_deg`` of 3: ``h``/``htheta`` on every frame it bounds, ``h_roll_le_max``/
``htheta_roll_le_max`` on those within its hypothesis ``|roll| <= 3 deg``) and the lateral bounds (:class:`~harness.vision.lateral.LateralModel`),
and counts, per interval, the detected frames whose truth lies outside it, by ``|bank|``
and ``|yaw|`` bin, with the median widths by ``|bank|`` bin.

With ``--horizon`` the camera paints the sky, as ``camera.horizon`` does in the loop: the
detector reads the image with the sky painted as ground, a detection whose side lines'
vanishing point is off the horizon is refused, and the horizon's bank and pitch and the flare's
height bound with the frame's bank (as the loop takes it) are checked too.

``python scripts/lateral_soundness.py --poses 20000 [--horizon] --out results/vision/lateral-soundness.json``
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time

import numpy as np

from harness.config import GlideSlopeConfig, Pose, RunwayConfig
from harness.runfolder.storage import write_text_atomic
from harness.vision.camera import CameraConfig, cam_from_runway
from harness.vision.detector import NotSeen
from harness.vision.height import HeightBound
from harness.vision.lateral import LateralModel
from harness.vision.pipeline import VisionPipeline

RESOLUTIONS = ((160, 120), (320, 240), (640, 480), (1024, 768), (1280, 960), (1920, 1440))
#: |bank| and |yaw| bins [deg]
BANK_BINS = ((0.0, 5.0), (5.0, 10.0), (10.0, 15.0))
YAW_BINS = ((0.0, 2.0), (2.0, 5.0), (5.0, 10.0), (10.0, 20.0))
#: every interval checked: the measurement model's (Measurement / Truth), the height
#: bound's, and the lateral ones
EXISTING = ("phi_b", "wb", "wbp", "phi_e", "we", "theta", "y1", "z", "h", "htheta", "h_roll_le_max", "htheta_roll_le_max",
            "roll_detector", "vp_u", "vp_v")
#: with ``--horizon``: the horizon's bank and pitch, and the flare's height bound as the loop
#: takes it (the hypothesis's where the frame's bank interval lies within it, else the bound
#: with that bank, checked against the horizon's pitch)
HORIZON = ("hz_roll", "hz_pitch", "h_bank", "htheta_bank")
LATERAL = ("roll", "yaw", "offset", "offset_lines", "offset_corners", "yaw_corners")
QUANTITIES = EXISTING + LATERAL + HORIZON


def _vfov_deg(hfov_deg, w, h):
    return math.degrees(2 * math.atan(math.tan(math.radians(hfov_deg) / 2) * h / w))


def sample_poses(n, seed, roll_deg=15.0, yaw_deg=20.0, offset_widths=1.5, dist_m=(30.0, 1500.0)):
    """``n`` tuples ``((width_px, height_px, runway_width_m), Pose)``, the soundness test's
    generator with the roll, yaw and lateral offset (in runway widths) ranges given."""
    rng = np.random.default_rng(seed)
    gs = GlideSlopeConfig()
    out = []
    for _ in range(n):
        w, h = RESOLUTIONS[rng.integers(len(RESOLUTIONS))]
        rw = float(np.round(rng.uniform(10, 60), 1))
        dist = math.exp(rng.uniform(math.log(dist_m[0]), math.log(dist_m[1])))
        height = dist / gs.ratio * rng.uniform(0.7, 1.3)
        pose = Pose(
            x_m=-dist,
            y_m=rng.uniform(-offset_widths, offset_widths) * rw,
            z_m=height,
            roll_rad=math.radians(rng.uniform(-roll_deg, roll_deg)),
            pitch_rad=math.radians(rng.uniform(-10, 10)),
            yaw_rad=math.radians(rng.uniform(-yaw_deg, yaw_deg)),
        )
        out.append(((w, h, rw), pose))
    return out


class Setups:
    """One pipeline, height bound and lateral model per (resolution, runway width)."""

    def __init__(self, height: bool = True, horizon: bool = False):
        self._cache = {}
        self.height = height
        self.horizon = horizon

    def __call__(self, key):
        s = self._cache.get(key)
        if s is None:
            w, h, rw = key
            cc = CameraConfig(width_px=w, height_px=h, hfov_deg=32.0, vfov_deg=_vfov_deg(32.0, w, h),
                              horizon=self.horizon)
            rc = RunwayConfig(width_m=rw)
            s = self._cache[key] = (VisionPipeline(cc, rc), HeightBound(cc, rc) if self.height else None,
                                    LateralModel(cc, rc))
        return s


def lateral_checks(lat, pose):
    """``{name: (lo, hi, truth)}`` of the lateral bounds (a route that gave no bound is left out)."""
    out = {"roll": (lat.roll_lo_rad, lat.roll_hi_rad, pose.roll_rad),
           "yaw": (lat.yaw_lo_rad, lat.yaw_hi_rad, pose.yaw_rad),
           "offset": (lat.offset_lo_m, lat.offset_hi_m, pose.y_m)}
    for name, iv, t in (("offset_lines", lat.offset_lines_m, pose.y_m),
                        ("offset_corners", lat.offset_corners_m, pose.y_m),
                        ("yaw_corners", lat.yaw_corners_rad, pose.yaw_rad)):
        if iv is not None:
            out[name] = (iv[0], iv[1], t)
    return out


def _vanishing_point(camera, pose):
    """The runway direction's vanishing point ``(u, v)`` [px]: the direction ``(1, 0, 0)`` in
    camera axes through the intrinsics (the detector's ``uv_v`` box must hold it)."""
    d = cam_from_runway(pose) @ np.array([1.0, 0.0, 0.0])
    return camera.fx * d[0] / d[2] + camera.cx, camera.fy * d[1] / d[2] + camera.cy


def evaluate(setups, key, pose):
    """``(why, checks)``: ``why`` the NotSeen reason (or ``measure: unbounded``) and no checks,
    or None and ``{name: (lo, hi, truth)}`` of every interval bounded on this frame."""
    pipe, hb, lm = setups(key)
    seen = pipe.see(pose)
    d, m, tr = seen.detection, seen.measurement, seen.truth
    if isinstance(d, NotSeen):
        return d.reason, {}
    u_v, v_v = _vanishing_point(pipe.camera, pose)
    checks = {"roll_detector": (d.roll_lo, d.roll_hi, pose.roll_rad),
              "vp_u": (d.uv_v_lo[0], d.uv_v_hi[0], u_v), "vp_v": (d.uv_v_lo[1], d.uv_v_hi[1], v_v)}
    if m is not None:
        o = m.outputs
        checks.update(phi_b=(m.phi_b_lo, m.phi_b_hi, tr.phi_b), wb=(m.wb_lo, m.wb_hi, tr.w_b),
                      wbp=(m.wbp_lo, m.wbp_hi, tr.w_bp), phi_e=(m.phi_e_lo, m.phi_e_hi, tr.phi_e),
                      we=(m.we_lo, m.we_hi, tr.w_e), theta=(m.theta_lo, m.theta_hi, tr.theta),
                      y1=(o.y1_lo, o.y1_hi, tr.y1), z=(o.z_lo, o.z_hi, tr.z))
    hz = seen.horizon
    if hz is not None:
        checks.update(hz_roll=(hz.roll_lo_rad, hz.roll_hi_rad, pose.roll_rad),
                      hz_pitch=(hz.pitch_lo_rad, hz.pitch_hi_rad, pose.pitch_rad))
    if hb is not None:
        b = hb.bound(seen.image)
        if b is not None:
            checks.update(h=(b.h_lo, b.h_hi, pose.z_m), htheta=(b.theta_lo, b.theta_hi, pose.pitch_rad))
            if abs(pose.roll_rad) <= hb.max_roll:
                # the frames inside the height bound's own hypothesis |roll| <= max_roll_deg
                checks.update(h_roll_le_max=checks["h"], htheta_roll_le_max=checks["htheta"])
            if hz is not None:
                lo, hi = max(d.roll_lo, hz.roll_lo_rad), min(d.roll_hi, hz.roll_hi_rad)
                bank = (lo, hi) if lo <= hi else (min(d.roll_lo, hz.roll_lo_rad), max(d.roll_hi, hz.roll_hi_rad))
                hm = b if max(abs(bank[0]), abs(bank[1])) <= hb.max_roll else hb.bound(
                    seen.image, roll=bank, far_profile=True, pitch=(hz.pitch_lo_rad, hz.pitch_hi_rad))
                if hm is not None:
                    checks.update(h_bank=(hm.h_lo, hm.h_hi, pose.z_m),
                                  htheta_bank=(hm.theta_lo, hm.theta_hi, pose.pitch_rad))
    lat = lm.bound(d)
    if lat is not None:
        checks.update(lateral_checks(lat, pose))
    return None, checks


def _bin(x, bins):
    for i, (a, b) in enumerate(bins):
        if a <= x < b or (i == len(bins) - 1 and x == b):
            return i
    return None


def _label(b):
    return f"{b[0]:g}-{b[1]:g}"


def run(n, seed, roll_deg=15.0, yaw_deg=20.0, offset_widths=1.5, height=True, examples=3, horizon=False):
    """The study's tables (see :func:`main`)."""
    setups = Setups(height, horizon)
    nb, ny = len(BANK_BINS), len(YAW_BINS)
    poses_in = np.zeros((nb, ny), dtype=int)
    detected = np.zeros((nb, ny), dtype=int)
    bounded = {q: np.zeros((nb, ny), dtype=int) for q in QUANTITIES}
    bad = {q: np.zeros((nb, ny), dtype=int) for q in QUANTITIES}
    widths = {q: [[] for _ in range(nb)] for q in QUANTITIES}
    worst = {q: [] for q in QUANTITIES}
    reasons: dict[str, list[int]] = {}
    t0 = time.perf_counter()
    for i, (key, pose) in enumerate(sample_poses(n, seed, roll_deg, yaw_deg, offset_widths)):
        ib = _bin(abs(math.degrees(pose.roll_rad)), BANK_BINS)
        iy = _bin(abs(math.degrees(pose.yaw_rad)), YAW_BINS)
        poses_in[ib, iy] += 1
        why, checks = evaluate(setups, key, pose)
        if why is not None:
            reasons.setdefault(why, [0] * nb)[ib] += 1
            continue
        if "phi_b" not in checks:
            reasons.setdefault("measure: unbounded", [0] * nb)[ib] += 1
        detected[ib, iy] += 1
        for q, (lo, hi, t) in checks.items():
            if not (math.isfinite(lo) and math.isfinite(hi)):
                continue  # an unbounded interval (the offset when neither route bounds it)
            bounded[q][ib, iy] += 1
            widths[q][ib].append(hi - lo)
            if not (lo <= t <= hi):
                bad[q][ib, iy] += 1
                miss = lo - t if t < lo else t - hi
                worst[q].append((miss, i, key, [round(x, 6) for x in (pose.x_m, pose.y_m, pose.z_m)],
                                 [round(math.degrees(a), 3) for a in (pose.roll_rad, pose.pitch_rad, pose.yaw_rad)],
                                 [lo, hi, t]))
    elapsed = time.perf_counter() - t0
    table = {}
    for q in QUANTITIES:
        table[q] = {
            "bounded": int(bounded[q].sum()),
            "violations": int(bad[q].sum()),
            "violations_by_bank_deg": {_label(b): int(bad[q][k].sum()) for k, b in enumerate(BANK_BINS)},
            "bounded_by_bank_deg": {_label(b): int(bounded[q][k].sum()) for k, b in enumerate(BANK_BINS)},
            "violations_by_abs_yaw_deg": {_label(b): int(bad[q][:, k].sum()) for k, b in enumerate(YAW_BINS)},
            "bounded_by_abs_yaw_deg": {_label(b): int(bounded[q][:, k].sum()) for k, b in enumerate(YAW_BINS)},
            "violations_bank_x_yaw": bad[q].tolist(),
            "median_width_by_bank_deg": {_label(b): (float(np.median(widths[q][k])) if widths[q][k] else None)
                                         for k, b in enumerate(BANK_BINS)},
            "worst": [{"miss": w[0], "pose_index": w[1], "setup_w_h_runway_m": list(w[2]), "xyz_m": w[3],
                       "roll_pitch_yaw_deg": w[4], "lo_hi_truth": w[5]}
                      for w in sorted(worst[q], key=lambda w: -w[0])[:examples]],
        }
    return {
        "poses": n, "seed": seed, "roll_deg": roll_deg, "yaw_deg": yaw_deg, "offset_runway_widths": offset_widths,
        "distance_m": [30.0, 1500.0], "pitch_deg": 10.0, "height": "distance / 9 x U(0.7, 1.3)",
        "resolutions": [list(r) for r in RESOLUTIONS], "runway_width_m": [10.0, 60.0],
        "elapsed_s": round(elapsed, 1),
        "units": "widths: phi_b, phi_e, theta, y1, htheta, roll_detector, roll, yaw, yaw_corners, hz_roll, hz_pitch, "
                 "htheta_bank [rad]; wb, wbp, we, z, vp_u, vp_v [px]; h, h_bank, offset, offset_lines, offset_corners [m]",
        "bank_bins_deg": [_label(b) for b in BANK_BINS], "abs_yaw_bins_deg": [_label(b) for b in YAW_BINS],
        "poses_bank_x_yaw": poses_in.tolist(), "detected_bank_x_yaw": detected.tolist(),
        "not_seen_by_bank_deg": {r: c for r, c in sorted(reasons.items(), key=lambda kv: -sum(kv[1]))},
        "intervals": table,
    }


def summary_lines(res):
    """A plain-text table of the study (violations / bounded, by |bank| bin)."""
    lines = [f"poses {res['poses']}, detected {int(np.sum(res['detected_bank_x_yaw']))}, "
             f"{res['elapsed_s']} s; violations/bounded by |bank| {res['bank_bins_deg']} deg, "
             f"then by |yaw| {res['abs_yaw_bins_deg']} deg; median width by |bank|"]
    for q, t in res["intervals"].items():
        vb = " ".join(f"{t['violations_by_bank_deg'][k]}/{t['bounded_by_bank_deg'][k]}" for k in res["bank_bins_deg"])
        vy = " ".join(f"{t['violations_by_abs_yaw_deg'][k]}/{t['bounded_by_abs_yaw_deg'][k]}"
                      for k in res["abs_yaw_bins_deg"])
        mw = " ".join("-" if v is None else f"{v:.4g}" for v in t["median_width_by_bank_deg"].values())
        lines.append(f"  {q:15s} bank {vb:28s} | yaw {vy:34s} | width {mw}")
    return lines


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--poses", type=int, default=6000)
    ap.add_argument("--seed", type=int, default=20250101)
    ap.add_argument("--roll-deg", type=float, default=15.0)
    ap.add_argument("--yaw-deg", type=float, default=20.0)
    ap.add_argument("--offset-widths", type=float, default=1.5)
    ap.add_argument("--no-height", action="store_true", help="skip the flare's height bound")
    ap.add_argument("--horizon", action="store_true", help=(
        "the camera paints the sky (camera.horizon): the detector reads the image with it painted "
        "as ground and the horizon refuses side lines whose vanishing point is off it, as in the loop"))
    ap.add_argument("--out", default=None, help="write the JSON here (else stdout)")
    a = ap.parse_args(argv)
    res = run(a.poses, a.seed, a.roll_deg, a.yaw_deg, a.offset_widths, height=not a.no_height, horizon=a.horizon)
    res = {"command": "python scripts/lateral_soundness.py " + " ".join(sys.argv[1:] if argv is None else argv),
           **res}
    res["summary"] = summary_lines(res)
    text = json.dumps(res, indent=1)
    if a.out:
        write_text_atomic(a.out, text + "\n")
    else:
        print(text)
    print("\n".join(res["summary"]), file=sys.stderr)
    return 0
