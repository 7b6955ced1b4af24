"""The README's results table, written from the committed files of ``results/report/``
(``make report`` regenerates them and then this table; a test holds the README to it), and the
attribution table of ``docs/landing.md``, from the committed ``results/attribution/`` studies.

Usage: python scripts/readme_results.py [--check]   (writes the blocks, or checks them)
"""

from __future__ import annotations

import argparse
import csv
import json
import sys

from harness.resources import PACKAGE_PARENT
from harness.runfolder.storage import write_text_atomic
from harness.sweep.figures import wilson_interval

REPO = PACKAGE_PARENT
REPORT = REPO / "results" / "report"
START, END = "<!-- results:start -->\n", "<!-- results:end -->"
ATTRIBUTION = REPO / "results" / "attribution"
#: docs/landing.md's attribution table: (label, study folder), each flown by ``make attribution``
ATTRIBUTION_STUDIES = (
    ("160x120, 60 points, 150-1,000 m", ATTRIBUTION / "160x120-to-1000m"),
    ("160x120, 100 points, 150-500 m", ATTRIBUTION / "160x120-to-500m"),
    ("those 100 points at 640x480", ATTRIBUTION / "160x120-to-500m-flown-at-640x480"),
    ("640x480, 100 fresh points, 150-500 m", ATTRIBUTION / "640x480-to-500m"),
)
DOC_START, DOC_END = "<!-- attribution:start -->\n", "<!-- attribution:end -->"


def _summary(name: str) -> dict:
    return json.loads((REPORT / "runs" / name / "summary.json").read_text())


def _run_text(s: dict) -> str:
    out = s["outcome"]
    x, sink = s.get("touchdown_x_m"), s.get("touchdown_sink_mps")
    if x is not None and sink is not None:
        where = f"{x:.1f} m past the threshold" if x >= 0 else f"{-x:.1f} m short"
        out += f", {where}, sink {sink:.2f} m/s"
    return out


def _mean_error(s: dict) -> float:
    errors = list((s.get("param_error") or {}).values())
    return sum(errors) / len(errors)


def _rate(k: int, n: int) -> str:
    lo, hi = wilson_interval(k, n)
    return f"{k}/{n} ({k / n:.2f} [{lo:.2f}, {hi:.2f}])"


_AXES = ("wind.headwind_mps", "start.distance_m", "weight_lb", "wind.turbulence.enabled",
         "wind.turbulence.severity", "wind.turbulence.wind_at_20ft_mps")


def _envelope_lines(name: str) -> list[str]:
    folder = REPORT / "sweeps" / name
    with open(folder / "summary.csv", newline="") as fh:
        rows = list(csv.DictReader(fh))
    with open(folder / "reference.csv", newline="") as fh:
        reference = {tuple(r[k] for k in _AXES): r["reference_outcome"] for r in csv.DictReader(fh)}
    src = f"`results/report/sweeps/{name}/summary.csv`, `reference.csv`"
    lines = []
    for kind in sorted({r["estimator.kind"] for r in rows}):
        mine = [r for r in rows if r["estimator.kind"] == kind]
        landed = [r["outcome"] == "landed" for r in mine]
        flyable = [r for r in mine if reference.get(tuple(r[k] for k in _AXES)) == "landed"]
        k_f = sum(r["outcome"] == "landed" for r in flyable)
        lines.append(f"| `{name}`, {kind} estimator: landed, over all points; over those the true-state "
                     f"reference lands | {_rate(sum(landed), len(mine))}; {_rate(k_f, len(flyable))} "
                     f"| {src} |")
    bad = [int(r["interval_violations"] or 0) for r in rows]
    lines.append(f"| `{name}`: frames where a measured interval missed the truth | "
                 f"{sum(bad):,} frames in {sum(v > 0 for v in bad)} of {len(rows)} runs | {src} |")
    return lines


def _reference_lines(name: str) -> list[str]:
    """The true-state reference over a sweep file's points, power on and off."""
    folder = REPORT / name
    parts = []
    for power in ("trim", "idle"):
        with open(folder / f"reference-{power}.csv", newline="") as fh:
            rows = list(csv.DictReader(fh))
        parts.append(f"`plant.power: {power}` {_rate(sum(r['reference_outcome'] == 'landed' for r in rows), len(rows))}")
    return [f"| `{name}` (to 3,000 m, tailwind 5 to headwind 10 m/s, 40 m/s), the TRUE-STATE reference flight: "
            f"landed | {'; '.join(parts)} | `results/report/{name}/reference-trim.csv`, `reference-idle.csv` |"]


def table() -> str:
    """The README's results block (Markdown), from the committed files."""
    h5, paper, lq, lb = (_summary(n) for n in ("headwind5", "headwind5-paper-mpc", "linear-quantized",
                                                 "linear-basic"))
    lines = [
        "| what | result | from |",
        "| --- | --- | --- |",
        f"| `headwind5` on the camera alone (quantized estimator, landing MPC, flare), one run | "
        f"{_run_text(h5)}; glide-slope error rms {h5['gs_error_rms_deg']:.3f} deg; "
        f"{h5['interval_violations']} interval violations | `results/report/runs/headwind5/summary.json` |",
        f"| the paper's MPC at the same point (`headwind5-paper-mpc`), one run | {_run_text(paper)} "
        f"| `results/report/runs/headwind5-paper-mpc/summary.json` |",
        f"| reduced-order plant with known parameters, mean relative parameter error, one run each "
        f"| quantized {100 * _mean_error(lq):.1f} %, basic {100 * _mean_error(lb):.1f} % "
        f"| `results/report/runs/linear-*/summary.json` |",
        *_envelope_lines("envelope-landing"),
        *_reference_lines("envelope-approach-power"),
        _attribution_line(ATTRIBUTION / "160x120-to-500m", "160x120 camera"),
        _attribution_line(ATTRIBUTION / "640x480-to-500m", "640x480 camera"),
    ]
    return "\n".join(lines) + "\n"


def _attribution_line(folder, what: str) -> str:
    """One study's quantized and basic arms: landings, and the paired sink and slope error."""
    from research.attribution import read_table

    rows = read_table(folder)
    q, b = rows["quantized/shipped"], rows["basic/shipped"]
    paired = "; ".join(f"{label} lower with basic at {b[c + '.lower']} of {b[c + '.n']} points both landed "
                       f"(signed-rank p = {b[c + '.p']})"
                       for c, label in (("touchdown_sink_mps", "sink"), ("gs_error_rms_deg", "glide-slope rms")))
    src = f"`{folder.relative_to(REPO).as_posix()}/attribution.csv`"
    return (f"| quantized against basic estimator, shipped controller, {what}, {q['points']} points, the same "
            f"seeds: landed | quantized {q['rate']}, basic {b['rate']} (sign test p = {b['sign_p']}); "
            f"{paired} | {src} |")


def attribution_table() -> str:
    """docs/landing.md's attribution block (Markdown), from the committed studies."""
    from research.attribution import comparison_lines

    return "\n".join(comparison_lines(ATTRIBUTION_STUDIES)) + "\n"


def block_of(readme: str, start: str = START, end: str = END) -> str:
    a, b = readme.index(start), readme.index(end)
    return readme[a + len(start):b]


def _blocks():
    """(file, start marker, end marker, the block it should hold)."""
    return ((REPO / "README.md", START, END, table()),
            (REPO / "docs" / "landing.md", DOC_START, DOC_END, attribution_table()))


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--check", action="store_true", help="exit 1 when a block differs from its files")
    args = ap.parse_args(argv)
    stale = 0
    for path, start, end, want in _blocks():
        text = path.read_text()
        if args.check:
            same = block_of(text, start, end) == want
            stale += not same
            print(f"{path.name} {start.strip()} block: " + ("up to date" if same else "differs from results/"))
            continue
        a, b = text.index(start), text.index(end)
        write_text_atomic(path, text[:a + len(start)] + want + text[b:])
        print(f"wrote {path}'s {start.strip()} block")
    return 1 if stale else 0


if __name__ == "__main__":
    sys.exit(main())
