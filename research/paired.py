"""Two arms of a sweep compared point by point: what changed, and whether it could be chance.

An *arm* is a sweep folder flown on the same points and seeds as another (``harness sweep FILE
--set KEY=VALUE [--where KEY=VALUE]`` keeps the file's points, seeds and run ids). The runs are
joined on their run id (a run id whose seeds differ between the folders is refused: those are
not the same point). For each arm: the landing rate with its Wilson 95 % interval over the
joined runs and, where the first folder has a ``reference.csv`` (:mod:`research.reference_flight`),
over the *flyable* ones (the true-state reference lands at the point and the runway was detected
in both arms). Then the points whose outcome differs, each listed, with the exact two-sided
sign test on them (McNemar's exact test: under no difference, a discordant point is equally
likely to favour either arm), and paired medians of the landing's metrics where both landed.

Usage: ``python scripts/paired.py BASE_DIR ARM_DIR [--labels BASE ARM] [--out report.md]``
"""

from __future__ import annotations

import argparse
import csv
import math
import statistics
from pathlib import Path

from harness.interfaces import Outcome
from harness.runfolder.storage import write_text_atomic
from harness.sweep.figures import rate_text

LANDED = str(Outcome.LANDED)
#: the point's values listed beside a changed outcome
SHOWN_KEYS = ("wind.headwind_mps", "start.distance_m", "weight_lb", "camera.width_px", "wind.turbulence.enabled")
#: paired metrics over the points both arms landed: (column, label)
METRICS = (("gs_error_rms_deg", "glide-slope error rms [deg]"), ("touchdown_sink_mps", "sink [m/s]"),
           ("touchdown_x_m", "touchdown past the threshold [m]"),
           ("frame_cost_ratio_p99", "frame_cost_ratio_p99"), ("control_path_ratio_p99", "control_path_ratio_p99"),
           ("wall_s", "wall time per run [s]"))


def read_rows(folder: Path) -> dict[str, dict]:
    """summary.csv of a sweep folder by run id."""
    with open(Path(folder) / "summary.csv", newline="", encoding="utf-8-sig") as fh:
        return {r["run_id"]: r for r in csv.DictReader(fh)}


def sign_test_p(b: int, c: int) -> float:
    """Exact two-sided p of ``b`` against ``c`` discordant pairs (1.0 for none)."""
    n = b + c
    if n == 0:
        return 1.0
    tail = sum(math.comb(n, i) for i in range(min(b, c) + 1)) / 2.0 ** n
    return min(1.0, 2.0 * tail)


def _flyable_points(folder: Path, columns) -> tuple[set[tuple], list[str]] | None:
    """The points where the reference landed, by the ``reference.csv`` columns that are also
    summary.csv's ``columns`` (its point's keys, or ``run_id`` and ``seed`` where it has them)."""
    path = Path(folder) / "reference.csv"
    if not path.exists():
        return None
    with open(path, newline="", encoding="utf-8-sig") as fh:
        rows = list(csv.DictReader(fh))
    keys = [k for k in (rows[0] if rows else ()) if not k.startswith("reference_") and k in columns]
    if "run_id" in keys:
        keys = [k for k in ("run_id", "seed") if k in keys]
    return {tuple(_same(r[k]) for k in keys) for r in rows if r["reference_outcome"] == LANDED}, keys


def _same(text: str) -> str:
    """A value as both files write it (``1`` and ``True``, ``866`` and ``866.0``)."""
    if text in ("True", "true"):
        text = "1"
    elif text in ("False", "false"):
        text = "0"
    try:
        return repr(float(text))
    except ValueError:
        return text


def _number(text) -> float | None:
    try:
        v = float(text)
    except (TypeError, ValueError):
        return None
    return v if math.isfinite(v) else None


def compare(base_dir: Path, arm_dir: Path, labels=("base", "arm")) -> str:
    """The comparison as markdown (module docstring)."""
    base, arm = read_rows(base_dir), read_rows(arm_dir)
    ids = [i for i in arm if i in base]
    if not ids:
        raise SystemExit(f"{arm_dir} and {base_dir} share no run id: not arms of one sweep")
    bad = [i for i in ids if base[i].get("seed") != arm[i].get("seed")]
    if bad:
        raise SystemExit(f"{len(bad)} run ids have different seeds in the two folders (first {bad[0]}): "
                         "not the same points")
    a, b = labels
    lines = [f"# `{b}` against `{a}`, point by point", "",
             f"- `{a}`: `{base_dir}` ({len(base)} runs); `{b}`: `{arm_dir}` ({len(arm)} runs); "
             f"{len(ids)} points flown by both (same run ids and seeds)", ""]
    flyable = _flyable_points(base_dir, set(next(iter(base.values()))))

    def landed(rows, i):
        return rows[i].get("outcome") == LANDED and rows[i].get("status", "ok") == "ok"

    def detected(rows, i):
        return _number(rows[i].get("detected_frames")) not in (None, 0.0)

    groups = [("all points", ids)]
    if flyable is not None:
        points, keys = flyable
        fly = [i for i in ids if tuple(_same(base[i].get(k, "")) for k in keys) in points
               and detected(base, i) and detected(arm, i)]
        groups.append(("flyable points (the true-state reference lands; runway detected in both)", fly))
    lines += ["| points | n | " + f"`{a}` landed | `{b}` landed | only `{a}` | only `{b}` | exact sign test p |",
              "|---|---|---|---|---|---|---|"]
    for name, group in groups:
        only_a = [i for i in group if landed(base, i) and not landed(arm, i)]
        only_b = [i for i in group if landed(arm, i) and not landed(base, i)]
        lines.append(f"| {name} | {len(group)} | {rate_text(sum(landed(base, i) for i in group), len(group))} | "
                     f"{rate_text(sum(landed(arm, i) for i in group), len(group))} | {len(only_a)} | "
                     f"{len(only_b)} | {sign_test_p(len(only_a), len(only_b)):.3g} |")
    changed = [i for i in ids if base[i].get("outcome") != arm[i].get("outcome")]
    lines += ["", f"## Points whose outcome differs ({len(changed)})", ""]
    shown = [k for k in SHOWN_KEYS if k in next(iter(base.values()))]
    if changed:
        lines += ["| run id | " + " | ".join(f"`{k}`" for k in shown) + f" | `{a}` | `{b}` |",
                  "|---|" + "---|" * (len(shown) + 2)]
        for i in changed:
            lines.append(f"| {i} | " + " | ".join(base[i].get(k, "") for k in shown)
                         + f" | {base[i].get('outcome') or base[i].get('status')} "
                           f"| {arm[i].get('outcome') or arm[i].get('status')} |")
    else:
        lines.append("- none")
    both = [i for i in ids if landed(base, i) and landed(arm, i)]
    lines += ["", f"## Where both landed (n = {len(both)}): paired medians", "",
              f"| metric | `{a}` median | `{b}` median | median of `{b}` - `{a}` | `{b}` lower in |",
              "|---|---|---|---|---|"]
    for col, label in METRICS:
        pairs = [(x, y) for x, y in ((_number(base[i].get(col)), _number(arm[i].get(col))) for i in both)
                 if x is not None and y is not None]
        if not pairs:
            continue
        lines.append(f"| {label} | {statistics.median(p[0] for p in pairs):.3g} | "
                     f"{statistics.median(p[1] for p in pairs):.3g} | "
                     f"{statistics.median(p[1] - p[0] for p in pairs):+.3g} | "
                     f"{sum(p[1] < p[0] for p in pairs)} of {len(pairs)} |")
    viol = [(sum(_number(r.get('interval_violations')) or 0 for r in rows.values()), len(rows))
            for rows in (base, arm)]
    lines += ["", f"Interval-violation frames: `{a}` {viol[0][0]:.0f} in {viol[0][1]} runs, "
                  f"`{b}` {viol[1][0]:.0f} in {viol[1][1]} runs."]
    return "\n".join(lines) + "\n"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("base_dir", type=Path)
    ap.add_argument("arm_dir", type=Path)
    ap.add_argument("--labels", nargs=2, default=("base", "arm"), metavar=("BASE", "ARM"))
    ap.add_argument("--out", type=Path, help="also write the markdown here")
    args = ap.parse_args(argv)
    text = compare(args.base_dir, args.arm_dir, tuple(args.labels))
    if args.out:
        write_text_atomic(args.out, text)
    print(text, end="")
    return 0
