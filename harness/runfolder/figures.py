"""Run artifacts: the camera frame and video with the measurement overlay, the
figures of a run (the paper's Fig. 1 and Fig. 2 analogues) and comparisons of
several runs.

Files written into a run folder
-------------------------------
``camera.png``
    one representative frame (the first detected frame after the controller engaged,
    else the middle detected frame, else the middle frame), enlarged, with the
    overlay, and zooms on the runway's beginning and on the marker row;
``camera.mp4``
    (``video=True``) the whole approach with the overlay, at twice the camera
    resolution (nearest-neighbour, so pixel rows stay visible);
``estimates.png``
    the parameter estimates ``est_<key>`` against time, the true values dotted
    (linear plant), the controller's engagement as a vertical dotted line;
``trajectory.png``
    the path against the glide slope, the height above the slope, and the
    longitudinal state, elevator and airspeed against time, phases shaded;
``timing.png``
    each frame's compute by stage against the frame period: the control path, the
    estimator's updates off it (on its own clock) and the deadlines missed (``--realtime``);
``lateral.png``
    (a run whose lateral component reads the image's lateral bounds) the top view: the
    ground track over the runway, its edges and the first contact; and the offset, heading and
    bank against time: the image's bounds, the controller's estimate, the truth.

Pixel convention
----------------
The overlay turns vertical angles ``phi`` [rad, positive above the optical
axis] into image rows with the camera's intrinsics: ``v = cy - fy * tan(phi)``
(``v`` down, pixel centres at integer coordinates). The intrinsics come from
:class:`harness.camera.Camera` when it imports, else from the same formulas it
uses: ``fy = (H / 2) / tan(vfov / 2)``, ``cy = (H - 1) / 2`` (and likewise
``fx``, ``cx``).

Every file goes through :mod:`harness.storage`'s atomic writer (the video is
written to a temporary name in the same folder and renamed when complete).
"""

from __future__ import annotations

import io
import json
import math
import os
import re
import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.image import imread
from matplotlib.lines import Line2D

from harness.config import PARAM_KEYS
from harness.runfolder import storage
from harness.scenario.sections import Scenario
from harness.interfaces import Phase

try:  # cv2 is a hard dependency (the camera renders with it); keep figures usable without
    import cv2
except ImportError:  # pragma: no cover
    cv2 = None

#: figure sizes [in] and resolution; the PNGs are FIG_* x DPI pixels exactly
DPI = 100
FIG_ESTIMATES = (16.0, 8.0)
FIG_TRAJECTORY = (16.0, 10.0)
FIG_CAMERA = (16.0, 8.0)
FIG_TIMING = (16.0, 6.0)
#: enlargement of the video frames relative to the camera resolution
VIDEO_SCALE = 2
#: codecs tried for the video, in order: (fourcc, file suffix)
VIDEO_CODECS = (("mp4v", ".mp4"), ("MJPG", ".avi"))

PHASE_COLORS = {
    "acquiring": "#f0f0f0",
    "open_loop": "#d9d9d9",
    "estimating": "#fff2b3",
    "mpc": "#c9ecc9",
    "disengaged": "#ffd3a8",
    "flare": "#c6dbef",
    "ground": "#d2b48c",
}
#: saturated versions for the path's line segments
PATH_COLORS = {
    "acquiring": "#999999",
    "open_loop": "#555555",
    "estimating": "#c89600",
    "mpc": "#1a9641",
    "disengaged": "#e66101",
    "flare": "#2171b5",
    "ground": "#8c510a",
}
PHASE_LABELS = {
    "acquiring": "acquiring",
    "open_loop": "open loop",
    "estimating": "estimating",
    "mpc": "controller",
    "disengaged": "disengaged",
    "flare": "flare",
    "ground": "ground",
}

#: how each parameter is shown: (label, unit, scale from the stored unit)
PARAM_DISPLAY = {
    "t_f": (r"$t_f$", "s", 1.0),
    "C_v_to_v": (r"$C_{v\to v}$", "1/s", 1.0),
    "C_v_to_q": (r"$C_{v\to\dot\theta}$", "1/s$^2$", 1.0),
    "C_theta_to_v": (r"$C_{\theta\to v}$", "1/s", 1.0),
    "theta_0": (r"$\theta_0$", "deg", 180.0 / math.pi),
    "C_theta_to_q": (r"$C_{\theta\to\dot\theta}$", "1/s$^2$", 1.0),
    "C_q_to_q": (r"$C_{\dot\theta\to\dot\theta}$", "1/s", 1.0),
    "C_de_to_q": (r"$C_{\delta_e\to\dot\theta}$", "1/s$^2$", 1.0),
    "delta_0": (r"$\delta_0$", "deg", 180.0 / math.pi),
    "C_w": (r"$C_w$", "px s", 1.0),
}

# BGR colours of the video overlay
_C_BEGIN = (60, 60, 255)     # phi_b band and w_b (red)
_C_ABOVE = (60, 220, 60)     # first full row above and w_b' (green)
_C_MARKER = (255, 200, 0)    # phi_e band and w_e (cyan-blue)
_C_TEXT = (0, 255, 255)      # yellow
# the same colours for matplotlib (RGB)
_M_BEGIN, _M_ABOVE, _M_MARKER = "#ff3c3c", "#3cdc3c", "#00c8ff"


# ============================================================== small helpers


def _num(v) -> float:
    """A cell as a float; NaN for None, '' and anything unparsable."""
    if v is None:
        return float("nan")
    try:
        return float(v)
    except (TypeError, ValueError):
        return float("nan")


def _png_bytes(fig) -> bytes:
    buf = io.BytesIO()
    # no bbox_inches="tight": it would change the pixel size run to run
    FigureCanvasAgg(fig)           # no pyplot: no global state, no backend switch at import
    fig.savefig(buf, format="png", dpi=DPI)
    return buf.getvalue()


def _save_fig(fig, path: Path) -> Path:
    storage.write_bytes_atomic(path, _png_bytes(fig))
    return path


def _columns(rows_or_cols) -> dict:
    """Columns as numpy arrays from either the runner's rows (list of dicts) or
    :func:`harness.storage.read_csv`'s columns (dict of lists). Numeric columns
    become float arrays (NaN for missing), the rest object arrays."""
    if isinstance(rows_or_cols, dict):
        raw = rows_or_cols
    else:
        raw = {key: [r.get(key) for r in rows_or_cols] for key in storage.columns_of(rows_or_cols)}
    out = {}
    for key, vals in raw.items():
        if key in ("phase", "detect_reason"):
            out[key] = np.array(["" if v is None else str(v) for v in vals], dtype=object)
            continue
        nums = [_parse_number(v) for v in vals]
        if any(n is None for n in nums):  # a text column
            out[key] = np.array(["" if v is None else str(v) for v in vals], dtype=object)
        else:
            out[key] = np.array(nums, dtype=float)
    return out


def _parse_number(v):
    """float of a cell, NaN for missing, None for text that is not a number."""
    if v is None or v == "":
        return float("nan")
    if isinstance(v, (bool, int, float, np.integer, np.floating)):
        return float(v)
    try:
        return float(v)
    except (TypeError, ValueError):
        return None


def _col(cols: dict, key: str, n: int) -> np.ndarray:
    v = cols.get(key)
    if v is None or v.dtype == object:
        return np.full(n, np.nan)
    return v


def _phase_spans(t: np.ndarray, phase: np.ndarray) -> list[tuple[str, float, float]]:
    """Contiguous (phase, t_start, t_end) spans; each ends where the next starts."""
    spans = []
    if len(t) == 0:
        return spans
    start = 0
    for i in range(1, len(t) + 1):
        if i == len(t) or phase[i] != phase[start]:
            t_end = t[i] if i < len(t) else t[-1] + (t[-1] - t[-2] if len(t) > 1 else 0.02)
            spans.append((str(phase[start]), float(t[start]), float(t_end)))
            start = i
    return spans


def _shade_phases(ax, spans, seen: set | None = None):
    for ph, t0, t1 in spans:
        label = None
        if seen is not None and ph not in seen:
            seen.add(ph)
            label = PHASE_LABELS.get(ph, ph)
        ax.axvspan(t0, t1, color=PHASE_COLORS.get(ph, "#eeeeee"), alpha=0.6, lw=0, zorder=0, label=label)


def _robust_limits(values: list[np.ndarray], extra: list[float] = (), pad: float = 0.15):
    """y limits that ignore the wild first estimates: the 2-98 % range of the
    data, widened to include ``extra`` (true values) and padded."""
    data = np.concatenate([v[np.isfinite(v)] for v in values] + [np.zeros(0)])
    ex = np.array([e for e in extra if e is not None and np.isfinite(e)], dtype=float)
    if data.size == 0 and ex.size == 0:
        return None
    if data.size:
        lo, hi = np.percentile(data, [2, 98])
    else:
        lo = hi = ex[0]
    if ex.size:
        lo, hi = min(lo, ex.min()), max(hi, ex.max())
    span = hi - lo
    if not np.isfinite(span) or span <= 0:
        span = max(abs(hi), 1e-6) * 0.2
    return lo - pad * span, hi + pad * span


def _approach_limits(ax, series, unit: str, spread: float = 6.0, pad: float = 0.1) -> None:
    """y limits that show the approach: the values within ``spread`` interquartile ranges of
    the median (a dive or a tumble at the end lies beyond); what lies beyond is marked with its
    extreme, not scaled to."""
    ys = [np.asarray(y, dtype=float) for _, y in series]
    data = np.concatenate([y[np.isfinite(y)] for y in ys] + [np.zeros(0)])
    if data.size == 0:
        return
    q1, med, q3 = np.percentile(data, [25, 50, 75])
    half = spread * max(q3 - q1, 1.0)
    core = data[np.abs(data - med) <= half]
    lo, hi = float(core.min()), float(core.max())
    span = max(hi - lo, 1.0)
    lo, hi = lo - pad * span, hi + pad * span
    if data.min() >= lo and data.max() <= hi:
        return
    ax.set_ylim(lo, hi)
    notes = []
    for (t, y) in series:
        y = np.asarray(y, dtype=float)
        for beyond, pick, edge in ((y < lo, np.nanargmin, lo), (y > hi, np.nanargmax, hi)):
            if np.any(beyond):
                i = int(pick(np.where(beyond, y, np.nan)))
                ax.plot([t[i]], [edge], marker="v" if edge == lo else "^", color="C3", ms=9, clip_on=False)
                notes.append(f"{y[i]:.0f} {unit} at t = {t[i]:.1f} s")
    ax.text(0.01, 0.02, "beyond the axis: " + "; ".join(dict.fromkeys(notes)), transform=ax.transAxes,
            fontsize=8, color="C3", va="bottom")


# ============================================================ camera overlay


@dataclass(frozen=True)
class Intrinsics:
    """Pinhole intrinsics [px]."""

    fx: float
    fy: float
    cx: float
    cy: float
    width_px: int
    height_px: int

    def row_of(self, phi_rad: float) -> float:
        """Image row (v down) of a vertical angle phi (positive above the axis)."""
        return self.cy - self.fy * math.tan(phi_rad)


def intrinsics(s: Scenario) -> Intrinsics:
    """The camera helper's intrinsics if it imports, else the same formulas."""
    cam = s.camera
    try:
        from harness.vision.camera import Camera

        c = Camera(s.camera, s.runway)
        return Intrinsics(float(c.fx), float(c.fy), float(c.cx), float(c.cy), int(c.width_px), int(c.height_px))
    except Exception:  # the camera module is optional for drawing; the formulas are its documented ones
        fx = (cam.width_px / 2.0) / math.tan(math.radians(cam.hfov_deg) / 2.0)
        fy = (cam.height_px / 2.0) / math.tan(math.radians(cam.vfov_deg) / 2.0)
        return Intrinsics(fx, fy, (cam.width_px - 1) / 2.0, (cam.height_px - 1) / 2.0,
                          int(cam.width_px), int(cam.height_px))


@dataclass
class OverlayLine:
    """One measured row: a band of rows [v_top, v_bot] (the angle interval), the
    row the width is drawn on, and the width interval centred on the runway."""

    name: str
    v_top: float
    v_bot: float
    v_width: float
    u_center: float
    w_lo: float
    w_hi: float


def _runway_center(image: np.ndarray, v: float, background: int, default: float) -> float:
    """Centre column of the non-background pixels in row round(v)."""
    r = int(round(v))
    if image is None or not (0 <= r < image.shape[0]):
        return default
    cols = np.flatnonzero(image[r] != background)
    if cols.size == 0:
        return default
    return 0.5 * (cols[0] + cols[-1])


def overlay_geometry(image, row: dict, intr: Intrinsics, background: int = 0, detection=None) -> list[OverlayLine]:
    """Where the overlay draws, from a timeseries row (and the image for the
    runway's centre column).

    * ``begin``: the rows of the ``phi_b`` interval, width ``w_b`` on the middle row;
    * ``above``: the first full row above the ``phi_b`` band, width ``w_b'``
      (the detection's ``wbp_row`` wins when the detection is given);
    * ``marker``: the rows of the ``phi_e`` interval, width ``w_e``.
    """
    out: list[OverlayLine] = []
    if not _num(row.get("detected")) == 1:
        return out
    lo, hi = _num(row.get("phi_b_lo")), _num(row.get("phi_b_hi"))
    if np.isfinite(lo) and np.isfinite(hi):
        v_top, v_bot = intr.row_of(hi), intr.row_of(lo)
        v_mid = 0.5 * (v_top + v_bot)
        out.append(OverlayLine("begin", v_top, v_bot, v_mid,
                               _runway_center(image, v_mid, background, intr.cx),
                               _num(row.get("wb_lo")), _num(row.get("wb_hi"))))
        v_bp = getattr(detection, "wbp_row", None)
        # the first pixel centre strictly above the band: robust to whether the
        # detector puts the band at [r, r+1] or [r-0.5, r+0.5] around its row
        v_bp = float(v_bp) if v_bp is not None else float(math.floor(v_top - 1e-6))
        out.append(OverlayLine("above", v_bp - 0.5, v_bp + 0.5, v_bp,
                               _runway_center(image, v_bp, background, intr.cx),
                               _num(row.get("wbp_lo")), _num(row.get("wbp_hi"))))
    lo, hi = _num(row.get("phi_e_lo")), _num(row.get("phi_e_hi"))
    if np.isfinite(lo) and np.isfinite(hi):
        v_top, v_bot = intr.row_of(hi), intr.row_of(lo)
        v_mid = 0.5 * (v_top + v_bot)
        out.append(OverlayLine("marker", v_top, v_bot, v_mid,
                               _runway_center(image, v_mid, background, intr.cx),
                               _num(row.get("we_lo")), _num(row.get("we_hi"))))
    return out


def _interval_text(row: dict, key: str, scale: float, fmt: str) -> str:
    lo, hi = _num(row.get(f"{key}_lo")), _num(row.get(f"{key}_hi"))
    if not (np.isfinite(lo) and np.isfinite(hi)):
        return "--"
    return f"[{lo * scale:{fmt}}, {hi * scale:{fmt}}]"


def overlay_text(row: dict, detection=None) -> tuple[str, str]:
    """Two text lines: time, frame, phase and detection; the y intervals."""
    t = _num(row.get("t"))
    k = row.get("k")
    k = int(_num(k)) if np.isfinite(_num(k)) else -1
    phase = str(row.get("phase", ""))
    if _num(row.get("detected")) == 1:
        seen = "detected"
    else:
        reason = row.get("detect_reason") or getattr(detection, "reason", "") or "not seen"
        seen = f"not seen: {reason}"
    line1 = f"t={t:6.2f} s  k={k}  {phase}  {seen}"
    d = 180.0 / math.pi
    line2 = (f"y1={_interval_text(row, 'y1', d, '.3f')} deg  "
             f"theta={_interval_text(row, 'theta', d, '.3f')} deg  "
             f"z={_interval_text(row, 'z', 1.0, '.2f')} px")
    return line1, line2


def draw_overlay(image: np.ndarray, row: dict, intr: Intrinsics, scale: int = VIDEO_SCALE,
                 background: int = 0, detection=None) -> np.ndarray:
    """The frame enlarged ``scale`` times (nearest neighbour) as BGR with the
    overlay drawn by OpenCV: the angle bands as brackets in the margins left
    and right of the runway (so the measured pixels stay visible), the widths
    as horizontal segments with ticks at the lower and upper bound, and the
    text lines at the top."""
    img = np.asarray(image)
    if img.ndim == 2:
        bgr = cv2.cvtColor(img, cv2.COLOR_GRAY2BGR)
    else:
        bgr = img.copy()
    if scale != 1:
        bgr = cv2.resize(bgr, (bgr.shape[1] * scale, bgr.shape[0] * scale), interpolation=cv2.INTER_NEAREST)
    H, W = bgr.shape[:2]
    colors = {"begin": _C_BEGIN, "above": _C_ABOVE, "marker": _C_MARKER}

    def ys(v):  # image row -> scaled pixel coordinate of that row's centre
        return int(round((v + 0.5) * scale - 0.5))

    for ln in overlay_geometry(img if img.ndim == 2 else None, row, intr, background, detection):
        c = colors[ln.name]
        half = (ln.w_hi if np.isfinite(ln.w_hi) else 0.0) / 2.0
        x_l = int(round((ln.u_center - half - 6 + 0.5) * scale))
        x_r = int(round((ln.u_center + half + 6 + 0.5) * scale))
        top = int(round((ln.v_top + 0.5) * scale))
        bot = int(round((ln.v_bot + 0.5) * scale))
        if ln.name != "above":
            # bracket "[" left of the runway and "]" right of it spanning the band
            for x, d in ((max(x_l, 0), 4 * scale), (min(x_r, W - 1), -4 * scale)):
                cv2.line(bgr, (x, top), (x, bot), c, 2)
                cv2.line(bgr, (x, top), (x + d, top), c, 2)
                cv2.line(bgr, (x, bot), (x + d, bot), c, 2)
        y = ys(ln.v_width)
        if np.isfinite(ln.w_hi) and np.isfinite(ln.w_lo):
            x0 = int(round((ln.u_center - ln.w_hi / 2 + 0.5) * scale))
            x1 = int(round((ln.u_center + ln.w_hi / 2 + 0.5) * scale))
            cv2.line(bgr, (x0, y), (x1, y), c, 2)
            for w in (ln.w_lo, ln.w_hi):
                for sgn in (-1, 1):
                    x = int(round((ln.u_center + sgn * w / 2 + 0.5) * scale))
                    cv2.line(bgr, (x, y - 3 * scale), (x, y + 3 * scale), c, 1)
    line1, line2 = overlay_text(row, detection)
    fs = 0.45 * scale
    for i, text in enumerate((line1, line2)):
        org = (8, int((18 + 18 * i) * scale))
        cv2.putText(bgr, text, org, cv2.FONT_HERSHEY_SIMPLEX, fs, (0, 0, 0), 3 * scale, cv2.LINE_AA)
        cv2.putText(bgr, text, org, cv2.FONT_HERSHEY_SIMPLEX, fs, _C_TEXT, max(1, scale // 2), cv2.LINE_AA)
    legend = (("phi_b band / w_b", _C_BEGIN), ("first full row above / w_b'", _C_ABOVE),
              ("phi_e band / w_e", _C_MARKER))
    for i, (text, c) in enumerate(legend):
        org = (8, H - int((10 + 16 * (len(legend) - 1 - i)) * scale))
        cv2.putText(bgr, text, org, cv2.FONT_HERSHEY_SIMPLEX, 0.4 * scale, c, max(1, scale // 2), cv2.LINE_AA)
    return bgr


def draw_camera_figure(image: np.ndarray, row: dict, intr: Intrinsics, s: Scenario, path: Path,
                       detection=None) -> Path:
    """camera.png: the frame (pixels visible) with the overlay, and zooms on the
    runway's beginning and on the marker row, where the quantization shows."""
    img = np.asarray(image)
    bg = int(s.runway.background_level)
    geo = overlay_geometry(img, row, intr, bg, detection)
    fig = Figure(figsize=FIG_CAMERA, dpi=DPI, layout="constrained")
    gs = fig.add_gridspec(2, 2, width_ratios=[1.45, 1.0])
    ax_full = fig.add_subplot(gs[:, 0])
    zooms = [fig.add_subplot(gs[0, 1]), fig.add_subplot(gs[1, 1])]
    line1, line2 = overlay_text(row, detection)
    fig.suptitle(f"{s.name}: camera frame, {' '.join(line1.split())}\n{line2}", fontsize=12)
    colors = {"begin": _M_BEGIN, "above": _M_ABOVE, "marker": _M_MARKER}
    labels = {"begin": r"$\phi_b$ interval and $w_b$", "above": r"first full row above, $w_{b'}$",
              "marker": r"$\phi_e$ interval and $w_e$"}

    def draw(ax, lw, fill_alpha):
        ax.imshow(img, cmap="gray", vmin=0, vmax=255, interpolation="nearest")
        for ln in geo:
            c = colors[ln.name]
            if ln.name != "above":
                # light fill plus edge lines, so the pixels under the band stay readable
                ax.axhspan(ln.v_top, ln.v_bot, color=c, alpha=fill_alpha, lw=0)
                for v in (ln.v_top, ln.v_bot):
                    ax.axhline(v, color=c, lw=0.6 * lw, ls="--")
            else:
                ax.axhline(ln.v_width, color=c, lw=0.8 * lw, ls=":")
            if np.isfinite(ln.w_hi) and np.isfinite(ln.w_lo):
                ax.plot([ln.u_center - ln.w_hi / 2, ln.u_center + ln.w_hi / 2], [ln.v_width] * 2,
                        color=c, lw=lw, label=labels[ln.name])
                for w in (ln.w_lo, ln.w_hi):
                    ax.plot([ln.u_center - w / 2] * 2, [ln.v_width - 1.5, ln.v_width + 1.5], color=c, lw=lw)
                    ax.plot([ln.u_center + w / 2] * 2, [ln.v_width - 1.5, ln.v_width + 1.5], color=c, lw=lw)

    draw(ax_full, 1.5, 0.35)
    ax_full.set_xlim(-0.5, img.shape[1] - 0.5)
    ax_full.set_ylim(img.shape[0] - 0.5, -0.5)
    ax_full.set_xlabel("column u [px]")
    ax_full.set_ylabel("row v [px]")
    ax_full.set_title(f"full frame {img.shape[1]}x{img.shape[0]} px")
    if geo:
        ax_full.legend(loc="lower left", fontsize=10, framealpha=0.85)
    by_name = {ln.name: ln for ln in geo}
    for ax, name, title in ((zooms[0], "begin", "runway beginning"), (zooms[1], "marker", "marker row")):
        ln = by_name.get(name)
        if ln is None:
            ax.text(0.5, 0.5, "not measured in this frame", ha="center", va="center", transform=ax.transAxes)
            ax.set_axis_off()
            continue
        draw(ax, 2.5, 0.15)
        # the left end of the measured row: the partly covered pixels, the band
        # and the width bounds are all visible at pixel scale there
        w_mid = 0.5 * (ln.w_lo + ln.w_hi) if np.isfinite(ln.w_lo) else 0.0
        u0 = ln.u_center - w_mid / 2.0
        # rows shown: the band, and for the beginning also the first full row above
        v_lo, v_hi = ln.v_top, ln.v_bot
        if name == "begin" and "above" in by_name:
            v_lo = min(v_lo, by_name["above"].v_width)
        half_h = max(8.0, 0.5 * (v_hi - v_lo) + 4.0)
        v_c = 0.5 * (v_lo + v_hi)
        half_w = max(24.0, 2.4 * half_h)  # about the zoom axes' aspect, square pixels
        ax.set_xlim(u0 - half_w, u0 + half_w)
        ax.set_ylim(v_c + half_h, v_c - half_h)
        ax.set_xlabel("column u [px]")
        ax.set_ylabel("row v [px]")
        w_txt = (f"w in [{ln.w_lo:.1f}, {ln.w_hi:.1f}] px" if np.isfinite(ln.w_lo) else "w: --")
        ax.set_title(f"zoom, {title} (left end): band v {ln.v_top:.2f}..{ln.v_bot:.2f}, {w_txt}", fontsize=10)
    return _save_fig(fig, path)


# ============================================================ frame recorder


class FrameRecorder:
    """Receives every camera frame of a run (see ``runner.execute``).

    Parameters
    ----------
    out_dir : Path
        The run folder.
    scenario : Scenario
    video : bool
        Also write ``camera.mp4`` (codec ``mp4v``; if the OpenCV build cannot
        write it, ``camera.avi`` with MJPG and a warning).

    Notes
    -----
    Keeps the candidates for ``camera.png`` as compressed PNG bytes, so even a
    long run costs a few MB: detected frames until the first detected frame
    after the controller engaged (that frame wins), otherwise the middle detected
    frame, otherwise (nothing ever detected) the last frame.
    ``camera.png`` is written by :meth:`close`.
    """

    def __init__(self, out_dir: Path, scenario: Scenario, video: bool):
        self.out_dir = Path(out_dir)
        self.scenario = scenario
        self.video = bool(video)
        self.intr = intrinsics(scenario)
        self.background = int(scenario.runway.background_level)
        self.fps = float(scenario.camera.fps)
        self.frames = 0
        self.warnings: list[str] = []
        self.video_path: Path | None = None
        self._writer = None
        self._tmp: Path | None = None
        self._final: Path | None = None
        self._chosen = None          # (k, png bytes, row, detection) of the first detected frame under the controller
        self._detected: list = []    # (k, png bytes, row, detection) of detected frames before that
        self._last_any = None        # the fallback when nothing was ever detected
        self._closed = False

    # ------------------------------------------------------------ per frame

    def on_frame(self, frame):
        """Observe one loop frame (:class:`harness.flight.loop.Frame`, its row set)."""
        self.record(frame.k, frame.image, frame.detection, frame.row)

    def record(self, k, image, detection, row):
        """Keep frame ``k``'s image as a candidate for camera.png (and write it to the video)."""
        self.frames += 1
        img = np.asarray(image)
        if self.video:
            self._write_video(img, row, detection)
        if self._chosen is not None:
            return
        if _num(row.get("detected")) == 1:
            packed = self._pack(k, img, row, detection)
            if row.get("phase") == "mpc":
                self._chosen = packed
                self._detected.clear()
            else:
                self._detected.append(packed)
        elif not self._detected:
            # nothing detected yet: the latest frame stands in (it shows why)
            self._last_any = (k, img.copy(), dict(row), detection)

    @staticmethod
    def _pack(k, img, row, detection):
        ok, buf = cv2.imencode(".png", img, [cv2.IMWRITE_PNG_COMPRESSION, 1])
        data = buf.tobytes() if ok else img.copy()
        return (k, data, dict(row), detection)

    @staticmethod
    def _unpack(packed):
        k, data, row, det = packed
        if isinstance(data, bytes):
            img = cv2.imdecode(np.frombuffer(data, np.uint8), cv2.IMREAD_UNCHANGED)
        else:
            img = data
        return k, img, row, det

    def _open_writer(self, w: int, h: int):
        for fourcc, suffix in VIDEO_CODECS:
            final = self.out_dir / f"camera{suffix}"
            # OpenCV picks the container from the suffix, so the temp name keeps it
            tmp = self.out_dir / f".camera.tmp{os.getpid()}{suffix}"
            writer = cv2.VideoWriter(str(tmp), cv2.VideoWriter_fourcc(*fourcc), self.fps, (w, h), True)
            if writer.isOpened():
                if fourcc != VIDEO_CODECS[0][0]:
                    msg = (f"video: OpenCV could not write {VIDEO_CODECS[0][0]!r} .mp4; "
                           f"writing {final.name} with {fourcc!r} instead")
                    self.warnings.append(msg)
                    warnings.warn(msg, RuntimeWarning, stacklevel=3)
                self._writer, self._tmp, self._final = writer, tmp, final
                return
            writer.release()
            try:
                tmp.unlink()
            except FileNotFoundError:
                pass
        msg = "video: no codec of this OpenCV build could be opened; no video written"
        self.warnings.append(msg)
        warnings.warn(msg, RuntimeWarning, stacklevel=3)
        self.video = False

    def _write_video(self, img, row, detection):
        frame = draw_overlay(img, row, self.intr, VIDEO_SCALE, self.background, detection)
        if self._writer is None:
            self._open_writer(frame.shape[1], frame.shape[0])
            if self._writer is None:
                return
        self._writer.write(frame)

    # ------------------------------------------------------------ the end

    def representative(self):
        """(k, image, row, detection) of the frame camera.png shows, or None."""
        if self._chosen is not None:
            return self._unpack(self._chosen)
        if self._detected:
            return self._unpack(self._detected[len(self._detected) // 2])
        if self._last_any is not None:
            return self._last_any
        return None

    def close(self):
        """Finish the video (rename into place) and write camera.png."""
        if self._closed:
            return
        self._closed = True
        if self._writer is not None:
            self._writer.release()
            self._writer = None
            try:
                with open(self._tmp, "rb") as fh:
                    os.fsync(fh.fileno())
                os.replace(self._tmp, self._final)
                self.video_path = self._final
            except OSError as exc:
                msg = f"video: could not finish {self._final}: {exc}"
                self.warnings.append(msg)
                warnings.warn(msg, RuntimeWarning, stacklevel=2)
        rep = self.representative()
        if rep is not None:
            k, img, row, det = rep
            draw_camera_figure(img, row, self.intr, self.scenario, self.out_dir / "camera.png", det)
            # free the candidates but remember the one shown
            self._chosen = self._pack(k, img, row, det)
        self._detected.clear()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


# ============================================================ run figures


@dataclass
class RunData:
    """One run's columns and metadata, for drawing."""

    label: str
    cols: dict
    summary: dict
    scenario: Scenario
    color: str | None = None

    @property
    def t(self) -> np.ndarray:
        return self.cols.get("t", np.zeros(0))

    def col(self, key) -> np.ndarray:
        return _col(self.cols, key, len(self.t))


def _param_value(d, key):
    if not d:
        return None
    v = d.get(key)
    return None if v is None else float(v)


def estimates_settled_t_s(r: RunData) -> float:
    """Run time from which the estimates figure's y-limits are taken.

    Parameters
    ----------
    r : RunData
        the run (its summary's ``acquired_t_s`` and its scenario's ``estimator.start_s``).

    Returns
    -------
    float
        half a second after estimation starts [s], on the components' clock (which starts
        when the runway is first seen under ``start.wait_for_runway``).
    """
    return (r.summary.get("acquired_t_s") or 0.0) + r.scenario.estimator.start_s + 0.5


def figure_estimates(runs: list[RunData], path: Path, title: str) -> Path:
    """The Fig. 1 analogue: one panel per parameter."""
    n = len(PARAM_KEYS)
    ncol = 5
    nrow = int(math.ceil(n / ncol))
    fig = Figure(figsize=FIG_ESTIMATES, dpi=DPI, layout="constrained")
    axes = fig.subplots(nrow, ncol, squeeze=False)
    fig.suptitle(title, fontsize=14)
    single = len(runs) == 1
    t_end = max((float(np.nanmax(r.t)) for r in runs if len(r.t)), default=1.0)
    for i, key in enumerate(PARAM_KEYS):
        ax = axes[i // ncol][i % ncol]
        label, unit, scale = PARAM_DISPLAY.get(key, (key, "", 1.0))
        values, truths = [], []
        drawn_truth = set()
        for r in runs:
            y = r.col(f"est_{key}") * scale
            values.append(y[r.t >= estimates_settled_t_s(r)] if len(y) else y)
            ax.plot(r.t, y, color=r.color or "C0", lw=1.6, label=("estimate" if single else r.label))
            tv = _param_value(r.summary.get("true_params"), key)
            if tv is not None:
                tv *= scale
                truths.append(tv)
                if round(tv, 12) not in drawn_truth:
                    drawn_truth.add(round(tv, 12))
                    ax.axhline(tv, color="k", ls=":", lw=1.6, label="true" if len(drawn_truth) == 1 else None)
            te = r.summary.get("engage_t_s")
            if te is not None:
                ax.axvline(te, color=("k" if single else r.color), ls=":", lw=1.2,
                           label=(f"{runs[0].scenario.controller.kind} engaged" if single else None))
        lim = _robust_limits(values, truths)
        if lim is not None:
            ax.set_ylim(*lim)
        ax.set_title(label, fontsize=13)
        ax.set_xlim(0.0, t_end)
        ax.set_ylabel(f"{label} [{unit}]", fontsize=11)
        ax.set_xlabel("time t [s]", fontsize=11)
        ax.grid(True, alpha=0.3)
        if i == 0 and single:  # several runs: the figure legend below names them
            ax.legend(fontsize=9, loc="best")
    for j in range(n, nrow * ncol):
        axes[j // ncol][j % ncol].set_axis_off()
    if not single:
        handles = [Line2D([], [], color=r.color, lw=2) for r in runs]
        fig.legend(handles, [r.label for r in runs], loc="outside lower center", ncol=min(4, len(runs)),
                   fontsize=11, title="dotted vertical: controller engaged; dotted black: true value")
    return _save_fig(fig, path)


def figure_trajectory(runs: list[RunData], path: Path, title: str) -> Path:
    """The Fig. 2 analogue: path vs glide slope, and the state against time."""
    fig = Figure(figsize=FIG_TRAJECTORY, dpi=DPI, layout="constrained")
    fig.suptitle(title, fontsize=14)
    gs = fig.add_gridspec(3, 3, height_ratios=[1.15, 1, 1])
    ax_path = fig.add_subplot(gs[0, 0:2])
    ax_herr = fig.add_subplot(gs[0, 2])
    panels = [
        ("theta_p_rad", r"$\theta_p$: position angle rel. slope (< 0: above it)", "deg", 180 / math.pi),
        ("theta_v_rad", r"$\theta_v$ (flight path rel. slope)", "deg", 180 / math.pi),
        ("theta_rad", r"pitch $\theta$", "deg", 180 / math.pi),
        ("q_radps", r"pitch rate $\dot\theta$", "deg/s", 180 / math.pi),
        ("elevator_deg", r"elevator $\delta_e$ (dashed: $\pm$limit)", "deg", 1.0),
        ("airspeed_mps", "true airspeed $V_T$", "m/s", 1.0),
    ]
    axes = [fig.add_subplot(gs[1 + i // 3, i % 3]) for i in range(len(panels))]
    single = len(runs) == 1
    seen_phases: set = set()

    # --- path against the glide slope
    ratio = runs[0].scenario.glide_slope.ratio
    x_min = min((np.nanmin(r.col("px_m")) for r in runs if np.isfinite(r.col("px_m")).any()), default=-250.0)
    x_max = max((np.nanmax(r.col("px_m")) for r in runs if np.isfinite(r.col("px_m")).any()), default=0.0)
    xs = np.linspace(min(x_min, -1.0), max(0.0, x_max), 200)
    ax_path.plot(xs, np.clip(-xs / ratio, 0, None), "k:", lw=1.6, label=f"glide slope 1:{ratio:g}")
    ax_herr.axhline(0.0, color="k", ls=":", lw=1.6, label="on the slope")
    for r in runs:
        px, pz = r.col("px_m"), r.col("pz_m")
        phase = r.cols.get("phase", np.array([""] * len(px), dtype=object))
        if single:
            for ph in PHASES_ORDER:
                m = phase == ph
                if m.any():
                    ax_path.plot(np.where(m, px, np.nan), np.where(m, pz, np.nan), lw=2.4,
                                 color=PATH_COLORS.get(ph, "#999999"), label=PHASE_LABELS.get(ph, ph))
        else:
            ax_path.plot(px, pz, lw=1.8, color=r.color, label=r.label)
        # the slope is for the CG aimed at the runway's beginning (runner.theta_p_of)
        herr = pz - (-px / ratio)
        m = px < 0
        ax_herr.plot(px[m], herr[m], lw=1.6, color=(r.color or "C0"), label=(None if single else r.label))
        td = r.summary.get("touchdown_x_m")
        if td is not None:
            ax_path.plot([td], [0.0], marker="v", ms=10, color=(r.color or "C3"), ls="none",
                         label=("touchdown" if single else None))
    ax_path.set_xlabel("distance along the runway $p_x$ [m] (runway begins at 0)")
    ax_path.set_ylabel("height $p_z$ [m]")
    ax_path.set_title("path against the glide slope")
    ax_path.axvline(0.0, color="0.4", lw=0.8)
    ax_path.grid(True, alpha=0.3)
    ax_path.legend(fontsize=9, loc="upper right")
    ax_herr.set_xlabel("$p_x$ [m]")
    ax_herr.set_ylabel("height above the slope [m]")
    ax_herr.set_title("height error (until the runway begins)")
    ax_herr.grid(True, alpha=0.3)
    if not single:
        ax_herr.legend(fontsize=8, loc="best")

    # --- time series
    t_end = max((float(np.nanmax(r.t)) for r in runs if len(r.t)), default=1.0)
    for ax, (key, name, unit, scale) in zip(axes, panels):
        for r in runs:
            t = r.t
            if single:
                _shade_phases(ax, _phase_spans(t, r.cols.get("phase", np.array([], dtype=object))),
                              seen_phases if ax is axes[0] else None)
            y = r.col(key) * scale
            # the elevator is held over each frame period (piecewise constant input)
            ax.plot(t, y, lw=1.6, color=(r.color or "C0"), label=(None if single else r.label),
                    drawstyle=("steps-post" if key == "elevator_deg" else "default"))
            if single and key == "theta_rad":
                lo, hi = r.col("theta_lo") * scale, r.col("theta_hi") * scale
                if np.isfinite(lo).any():
                    ax.fill_between(t, lo, hi, color="C1", alpha=0.45, lw=0, label="camera bound on $\\theta$")
                    ax.legend(fontsize=8, loc="best")
            for tk, ls in (("engage_t_s", ":"), ("disengage_t_s", "-.")):
                tv = r.summary.get(tk)
                if tv is not None:
                    ax.axvline(tv, color=("k" if single else r.color), ls=ls, lw=1.1)
        if key == "elevator_deg":
            lim = runs[0].scenario.controller.elevator_limit_deg
            ax.axhline(lim, color="0.5", ls="--", lw=0.8)
            ax.axhline(-lim, color="0.5", ls="--", lw=0.8)
        if key in ("theta_p_rad", "theta_v_rad"):
            ax.axhline(0.0, color="k", ls=":", lw=1.0)
        if key in ("theta_p_rad", "theta_v_rad", "theta_rad", "q_radps"):
            _approach_limits(ax, [(r.t, r.col(key) * scale) for r in runs], unit)
        if key == "airspeed_mps" and any("throttle" in r.cols for r in runs):
            # a powered approach (plant.power: trim): its throttle beside the airspeed
            twin = ax.twinx()
            for r in runs:
                if "throttle" in r.cols:
                    twin.plot(r.t, r.col("throttle"), lw=1.2, ls="--", color=(r.color or "C2"),
                              drawstyle="steps-post")
            twin.set_ylim(-0.05, 1.05)
            twin.set_ylabel("throttle (dashed) [0-1]")
            name = name + " and throttle"
        ax.set_title(name, fontsize=12)
        ax.set_xlim(0.0, t_end)
        ax.set_ylabel(f"[{unit}]")
        ax.set_xlabel("time t [s]")
        ax.grid(True, alpha=0.3)
    if single:
        handles, labels = axes[0].get_legend_handles_labels()
        handles += [Line2D([], [], color="k", ls=":"), Line2D([], [], color="k", ls="-.")]
        labels += [f"{runs[0].scenario.controller.kind} engaged", "disengaged"]
        fig.legend(handles, labels, loc="outside lower center", ncol=len(labels), fontsize=10,
                   title="phases")
    else:
        handles = [Line2D([], [], color=r.color, lw=2) for r in runs]
        fig.legend(handles, [r.label for r in runs], loc="outside lower center", ncol=min(4, len(runs)),
                   fontsize=11, title="dotted vertical: controller engaged; dash-dot: disengaged")
    return _save_fig(fig, path)


def figure_landing(runs: list[RunData], path: Path, title: str) -> Path:
    """The landing compared: the path's last part against the slope, pitch, elevator and sink.

    One colour per run; contact marked on the path, the controller's engagement (dotted),
    disengagement (dash-dot) and the flare's start (dashed) on the time panels."""
    fig = Figure(figsize=(16.0, 9.0), dpi=DPI, layout="constrained")
    fig.suptitle(title, fontsize=14)
    ax_path, ax_pitch, ax_el, ax_sink = fig.subplots(2, 2).ravel()
    ratio = runs[0].scenario.glide_slope.ratio
    ends = [r.summary.get("touchdown_x_m") for r in runs]
    x_hi = max([0.0] + [float(x) for x in ends if x is not None]) + 50.0
    x_lo = min([-150.0] + [float(r.summary["x_at_disengage_m"]) - 50.0 for r in runs
                           if r.summary.get("x_at_disengage_m") is not None])
    xs = np.linspace(x_lo, 0.0, 50)
    ax_path.plot(xs, -xs / ratio, "k:", lw=1.6, label=f"glide slope 1:{ratio:g}")
    ax_path.axhline(0.0, color="0.3", lw=1.0)
    ax_path.axvline(0.0, color="0.4", lw=0.8)
    t_end = max((float(np.nanmax(r.t)) for r in runs if len(r.t)), default=1.0)
    for r in runs:
        px, pz = r.col("px_m"), r.col("pz_m")
        m = (px >= x_lo) & (px <= x_hi)
        ax_path.plot(px[m], pz[m], lw=1.8, color=r.color, label=r.label)
        td = r.summary.get("touchdown_x_m")
        if td is not None:
            ax_path.plot([td], [0.0], marker="v", ms=10, color=r.color, ls="none")
        phase = r.cols.get("phase", np.array([""] * len(r.t), dtype=object))
        flare_t = r.t[phase == "flare"]
        marks = [(r.summary.get("engage_t_s"), ":"), (r.summary.get("disengage_t_s"), "-."),
                 (float(flare_t[0]) if len(flare_t) else None, "--")]
        for ax, y in ((ax_pitch, r.col("theta_rad") * 180.0 / math.pi), (ax_el, r.col("elevator_deg")),
                      (ax_sink, -r.col("vz_mps"))):
            ax.plot(r.t, y, lw=1.6, color=r.color, drawstyle=("steps-post" if ax is ax_el else "default"))
            for tv, ls in marks:
                if tv is not None:
                    ax.axvline(tv, color=r.color, ls=ls, lw=1.0)
    lim = runs[0].scenario.controller.elevator_limit_deg
    for v in (lim, -lim):
        ax_el.axhline(v, color="0.5", ls="--", lw=0.8)
    ax_sink.axhline(runs[0].scenario.stop.hard_landing_sink_mps, color="0.5", ls="--", lw=0.8)
    ax_path.set_xlim(x_lo, x_hi)
    ax_path.set(xlabel="distance along the runway $p_x$ [m] (runway begins at 0)", ylabel="CG height $p_z$ [m]",
                title="the path's last part (v: first contact)")
    ax_path.legend(fontsize=10, loc="upper right")
    ax_pitch.set(xlabel="time t [s]", ylabel="[deg]", title=r"pitch $\theta$")
    _approach_limits(ax_pitch, [(r.t, r.col("theta_rad") * 180.0 / math.pi) for r in runs], "deg")
    ax_el.set(xlabel="time t [s]", ylabel="[deg]", title=r"elevator $\delta_e$ (dashed: $\pm$limit; + nose down)")
    ax_sink.set(xlabel="time t [s]", ylabel="[m/s]", title="sink rate (dashed: the hard-landing limit)")
    for ax in (ax_path, ax_pitch, ax_el, ax_sink):
        ax.grid(True, alpha=0.3)
    for ax in (ax_pitch, ax_el, ax_sink):
        ax.set_xlim(0.0, t_end)
    fig.legend([Line2D([], [], color="k", ls=ls) for ls in (":", "-.", "--")],
               ["controller engaged", "disengaged", "flare"], loc="outside lower center", ncol=3, fontsize=10)
    return _save_fig(fig, path)


PHASES_ORDER = tuple(p.value for p in Phase)


def _title(s: Scenario, summary: dict) -> str:
    out = summary.get("outcome", "?")
    parts = [f"{s.name}", f"plant {s.plant.kind}", f"estimator {s.estimator.kind}",
             f"controller {s.controller.kind}" + (f" + flare {s.flare.kind}" if s.flare.kind != "none" else ""),
             f"seed {s.seed}", f"outcome: {out}"]
    return " | ".join(parts)


def figure_timing(timings: list[dict], summary: dict, scenario: Scenario, path: Path, title: str) -> Path:
    """timing.png: each frame's compute [ms] by stage against the frame period, what runs inside
    the frame (the control path) apart from the estimator's updates and the plans off it, and
    the frames whose command missed its deadline (``--realtime``)."""
    fig = Figure(figsize=FIG_TIMING, dpi=DPI, layout="constrained")
    fig.suptitle(title, fontsize=14)
    ax = fig.add_subplot(1, 1, 1)
    tau = scenario.frame_period_s
    t = np.arange(len(timings)) * tau
    stage = {k: np.array([1e3 * tm.get(k, 0.0) for tm in timings]) for k in
             ("render", "detect", "measure", "estimate", "control", "estimate_worker", "control_worker")}
    image = stage["render"] + stage["detect"] + stage["measure"]
    layers = [image, stage["estimate"], stage["control"]]
    ax.stackplot(t, layers, labels=["image pipeline", "estimator (in the frame)", "controller"],
                 colors=["#8fb3d9", "#f2b872", "#9fd39f"], alpha=0.9)
    if stage["estimate_worker"].any():
        worker = stage["estimate_worker"] > 0
        ax.plot(t[worker], stage["estimate_worker"][worker], "v", color="#c0504d", ms=5,
                label="estimator update (off the control path, at the frame it takes effect)")
    if stage["control_worker"].any():
        worker = stage["control_worker"] > 0
        ax.plot(t[worker], stage["control_worker"][worker], ".", color="#4f6228", ms=3,
                label="plan solved a frame ahead (off the control path, at the frame it flies)")
    ax.axhline(1e3 * tau, color="k", ls="--", lw=1.4, label=f"frame period {1e3 * tau:.0f} ms")
    rt = summary.get("realtime") or {}
    for i, k in enumerate(rt.get("missed_frames", ())):
        ax.axvline(k * tau, color="#c0504d", lw=0.6, alpha=0.5, label="deadline missed" if i == 0 else None)
    ax.set_xlabel("time t [s]", fontsize=11)
    ax.set_ylabel("compute per frame [ms]", fontsize=11)
    ratio, updates = summary.get("control_path_ratio_p99"), summary.get("estimator_updates") or {}
    plans = summary.get("controller_plans") or {}
    facts = [f"control path p99 / image p50 {ratio:.2f}" if ratio is not None else None,
             f"{updates['late']} of {updates['count']} updates late" if updates.get("count") else None,
             f"{plans['late']} of {plans['count']} plans late" if plans.get("count") else None,
             f"{rt['deadline_misses']} of {rt['frames']} deadlines missed" if rt else None]
    ax.set_title("; ".join(f for f in facts if f), fontsize=11)
    ax.legend(loc="upper left", fontsize=9)
    ax.grid(alpha=0.3)
    return _save_fig(fig, path)


def figure_lateral(run: RunData, path: Path, title: str) -> Path:
    """lateral.png: the top view (ground track, runway, first contact) and the lateral state
    against time (the image's bounds shaded, the estimate, the truth), phases shaded."""
    fig = Figure(figsize=(14, 11), dpi=DPI, layout="constrained")
    fig.suptitle(title, fontsize=14)
    gs = fig.add_gridspec(4, 1, height_ratios=[1.3, 1, 1, 1])
    t, s = run.t, run.scenario
    spans = _phase_spans(t, run.cols.get("phase", np.array([], dtype=object)))
    top = fig.add_subplot(gs[0])
    x, y = run.col("px_m"), run.col("py_m")
    half = 0.5 * s.runway.width_m
    length = s.runway.length_m
    top.fill_between([0.0, length], -half, half, color="#d9d9d9", label="runway")
    top.axhline(0.0, color="k", lw=0.6, ls="--")
    top.plot(x, y, color="C0", lw=1.6, label="CG ground track (truth)")
    cs = (run.summary.get("events") or {}).get("contact")
    if cs:
        top.plot([cs["px_m"]], [cs.get("py_m", 0.0)], "rv", ms=9,
                 label=f"first contact ({run.summary.get('outcome', '?')})")
    top.set_xlim(float(np.nanmin(x)) - 20.0, max(float(np.nanmax(x)) + 40.0, 100.0))
    reach = max(half * 1.6, float(np.nanmax(np.abs(y))) * 1.2 if np.isfinite(y).any() else 0.0)
    top.set_ylim(-reach, reach)
    top.set_xlabel("x along the runway [m]")
    top.set_ylabel("y, left positive [m]")
    top.legend(loc="upper left", fontsize=9)
    top.grid(alpha=0.3)
    panels = (("lat_y", "lat_y_est_m", "offset, left [m]", 1.0),
              ("lat_yaw", "lat_yaw_est_rad", "heading, nose left [deg]", 180.0 / math.pi),
              ("lat_roll", "lat_roll_est_rad", "bank, right wing down [deg]", 180.0 / math.pi))
    seen: set = set()
    for i, (q, est, label, scale) in enumerate(panels):
        ax = fig.add_subplot(gs[i + 1], sharex=None if i == 0 else fig.axes[1])
        _shade_phases(ax, spans, seen)
        lo, hi = run.col(f"{q}_lo") * scale, run.col(f"{q}_hi") * scale
        ax.fill_between(t, lo, hi, color="C1", alpha=0.35, step="mid", label="image bound")
        ax.plot(t, run.col(est) * scale, color="C0", lw=1.2, label="estimate (offset: of the CG)")
        ax.plot(t, run.col(f"{q}_true") * scale, "k:", lw=1.2, label="truth (of the camera)")
        ax.set_ylabel(label, fontsize=10)
        ax.grid(alpha=0.3)
        if i == 0:
            ax.legend(loc="upper right", fontsize=9, ncol=3)
    fig.axes[-1].set_xlabel("time t [s]", fontsize=11)
    return _save_fig(fig, path)


def run_figures(out_dir: Path, rows: list[dict], summary: dict, scenario: Scenario, timings=None) -> list[Path]:
    """Write estimates.png, trajectory.png and (with ``timings``) timing.png of one run
    (camera.png comes from :class:`FrameRecorder`). Returns the files written."""
    out_dir = Path(out_dir)
    if not rows:
        return []
    run = RunData(scenario.name, _columns(rows), summary, scenario, "C0")
    title = _title(scenario, summary)
    files = [
        figure_estimates([run], out_dir / "estimates.png", f"parameter estimates - {title}"),
        figure_trajectory([run], out_dir / "trajectory.png", f"longitudinal state - {title}"),
    ]
    if timings:
        files.append(figure_timing(timings, summary, scenario, out_dir / "timing.png", f"per-frame compute - {title}"))
    if "lat_y_lo" in run.cols:
        files.append(figure_lateral(run, out_dir / "lateral.png", f"lateral axis ({scenario.lateral.kind}) - {title}"))
    if (out_dir / "camera.png").exists():
        files.append(out_dir / "camera.png")
    return files


# ============================================================ comparison


def load_run(run_dir: Path) -> RunData:
    """Read a run folder (timeseries.csv, summary.json, scenario.yaml)."""
    from harness.runfolder.folder import RunFolder

    run = RunFolder(run_dir)
    cols = _columns(run.columns())
    summary = run.summary()
    s = run.scenario()
    return RunData(f"{s.name} / {s.estimator.kind}", cols, summary, s)


def _safe(text: str) -> str:
    return re.sub(r"[^A-Za-z0-9._+-]+", "-", text).strip("-") or "run"


def compare_runs(run_dirs: list[Path], out: Path | None = None, labels: list[str] | None = None) -> Path:
    """Draw several runs in one figure set.

    Parameters
    ----------
    run_dirs : list of Path
        Run folders written by ``runner.execute``.
    out : Path, optional
        Output folder; default ``<first run>/../compare-<names>/``.
    labels : list of str, optional
        The legend's name of each run, in order (default: scenario / estimator, then the
        seed or the folder where two would read the same).

    Returns
    -------
    Path
        The folder with estimates.png, trajectory.png, camera.png (the runs'
        frames side by side, when they have one) and compare.json.
    """
    run_dirs = [Path(p) for p in run_dirs]
    if not run_dirs:
        raise ValueError("compare_runs needs at least one run folder")
    runs = [load_run(p) for p in run_dirs]
    if labels is not None:
        if len(labels) != len(runs):
            raise ValueError(f"{len(labels)} labels for {len(runs)} runs")
        for r, text in zip(runs, labels):
            r.label = str(text)
    # legend names: scenario / estimator, disambiguated by seed then by folder
    labels = [r.label for r in runs]
    for i, r in enumerate(runs):
        if labels.count(r.label) > 1:
            r.label = f"{r.label} (seed {r.scenario.seed})"
    labels = [r.label for r in runs]
    for i, r in enumerate(runs):
        if labels.count(r.label) > 1:
            r.label = f"{r.label} [{run_dirs[i].name}]"
    for i, r in enumerate(runs):
        r.color = f"C{i % 10}"
    if out is None:
        names = "+".join(_safe(f"{r.scenario.name}-{r.scenario.estimator.kind}") for r in runs)
        if len(names) > 80:
            import hashlib

            names = names[:60] + "-" + hashlib.sha1(names.encode()).hexdigest()[:8]
        out = run_dirs[0].resolve().parent / f"compare-{names}"
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    title = " vs ".join(r.label for r in runs)
    figure_estimates(runs, out / "estimates.png", f"parameter estimates: {title}")
    figure_trajectory(runs, out / "trajectory.png", f"longitudinal state: {title}")
    _camera_montage(runs, run_dirs, out / "camera.png")
    meta = {
        "runs": [{"dir": str(p.resolve()), "label": r.label, "outcome": r.summary.get("outcome"),
                  "gs_error_rms_deg": r.summary.get("gs_error_rms_deg"),
                  "param_error": r.summary.get("param_error")} for p, r in zip(run_dirs, runs)],
    }
    storage.write_text_atomic(out / "compare.json", json.dumps(meta, indent=2, sort_keys=True) + "\n")
    return out


def _camera_montage(runs: list[RunData], run_dirs: list[Path], path: Path) -> Path | None:
    """The runs' camera.png side by side (skipped when none has one)."""
    imgs = []
    for r, d in zip(runs, run_dirs):
        p = d / "camera.png"
        if p.exists():
            imgs.append((r.label, imread(str(p))))
    if not imgs:
        return None
    fig = Figure(figsize=(8.0 * len(imgs), 4.6), dpi=DPI, layout="constrained")
    axes = fig.subplots(1, len(imgs), squeeze=False)
    for ax, (label, im) in zip(axes[0], imgs):
        ax.imshow(im)
        ax.set_title(label, fontsize=12)
        ax.set_axis_off()
    return _save_fig(fig, path)
