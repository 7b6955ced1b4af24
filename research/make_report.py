#!/usr/bin/env python
"""Regenerate ``results/REPORT.md`` and its figures under ``results/report/``
from fresh runs.

Sections
--------
1. The reduced-order (linear) plant, ``scenarios/linear-headwind5.yaml``, flown
   with the quantized and the basic estimator: final relative parameter errors
   per estimator and the estimates overlaid (the paper's Fig. 1).
2. JSBSim's c172p, ``scenarios/headwind5.yaml`` (the landing MPC and the vision-only flare,
   the defaults), with the quantized estimator: landing metrics and the state, path and
   camera figures (the paper's Fig. 2).
3. The landing at headwind5 before and after (:func:`landing_section`): the paper's MPC
   (``headwind5-paper-mpc``), section 2's ``headwind5`` and ``headwind5-paper`` against
   the landing goals (:mod:`research.landing_goals`), with a comparison figure.
4. The estimator's convergence on recorded linear-plant runs (:func:`convergence_section`).
5. The shipped sweeps (:data:`SWEEPS`), see :func:`sweep_section`, among them
   the ablation from paper mode (``scenarios/sweeps/ablation*.yaml``,
   :mod:`research.ablation_table`);
   ``scenarios/sweeps/envelope.yaml``, is the landing envelope (and ``envelope-landing.yaml`` the
   landing controller's, with the true-state reference split): outcome rates
   with Wilson 95 % intervals per estimator, the landing rate against each
   sampled key and the outcome scatter (:func:`envelope_lines`).

Every number in the report is read back from the runs' ``summary.json`` files
by this script; nothing is typed in.

The new report is built in a staging folder next to the old one and swapped in
only when complete; the previous ``results/report/`` (recognised by the marker
file this script writes into it) is then removed.

Usage::

    python scripts/make_report.py [--out results/] [--quick] [--video]
"""

from __future__ import annotations

import argparse
import datetime as _dt
import json
import math
import os
import platform
import shutil
import subprocess
import sys
import time
import traceback
from pathlib import Path

from harness.resources import PACKAGE_PARENT  # noqa: E402

REPO = PACKAGE_PARENT

from harness.runfolder import storage# noqa: E402
from harness.config import PARAM_KEYS  # noqa: E402

MARKER = ".made_by_make_report"
LINEAR_SCENARIO = REPO / "scenarios" / "linear-headwind5.yaml"
JSBSIM_SCENARIO = REPO / "scenarios" / "headwind5.yaml"
ESTIMATORS = ("quantized", "basic")
#: --quick: long enough for estimation to start (2 s) and the MPC to fly (from 3 s)
QUICK_MAX_TIME_S = 4.5

#: JSBSim metrics table: (summary key, label, unit, format)
JSBSIM_METRICS = (
    ("outcome", "outcome", "", "s"),
    ("outcome_reason", "reason", "", "s"),
    ("gs_error_rms_deg", "glide-slope error RMS (engage + 2 s to disengage)", "deg", ".3f"),
    ("gs_error_max_deg", "glide-slope error max", "deg", ".3f"),
    ("height_error_at_disengage_m", "height above the slope at disengagement", "m", ".2f"),
    ("touchdown_x_m", "first contact past the runway's beginning", "m", ".1f"),
    ("touchdown_sink_mps", "sink rate at first contact", "m/s", ".2f"),
    ("interval_violations", "frames with a measurement interval missing the truth", "", "d"),
    ("frame_ms_p99", "per-frame compute, 99th percentile", "ms", ".1f"),
    ("engage_t_s", "MPC engaged at", "s", ".2f"),
    ("disengage_t_s", "MPC disengaged at", "s", ".2f"),
    ("frames", "frames", "", "d"),
)


# ------------------------------------------------------------------ helpers


def fmt(v, spec: str = ".3g", unit: str = "") -> str:
    """A summary value as table text; missing values as an en dash."""
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return "–"
    if spec == "s":
        text = str(v)
    elif spec == "d":
        text = str(int(v))
    elif spec == "%":
        text = f"{100.0 * float(v):.1f} %"
    else:
        text = format(float(v), spec)
    return f"{text} {unit}".strip() if unit and spec not in ("s", "%") else text


def table(header: list[str], rows: list[list[str]]) -> list[str]:
    out = ["| " + " | ".join(header) + " |", "|" + "|".join("---" for _ in header) + "|"]
    out += ["| " + " | ".join(r) + " |" for r in rows]
    return out


def git_state() -> str:
    """Commit and dirty flag of the working tree (read-only git calls)."""
    try:
        head = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=REPO, capture_output=True,
                              text=True, check=True).stdout.strip()
        dirty = subprocess.run(["git", "status", "--porcelain"], cwd=REPO, capture_output=True,
                               text=True, check=True).stdout.strip()
        return f"{head}{' (uncommitted changes)' if dirty else ''}"
    except (OSError, subprocess.CalledProcessError):
        return "unknown (not a git checkout)"


def copy_file(src: Path, dst: Path) -> Path | None:
    if not src.exists():
        return None
    storage.write_bytes_atomic(dst, src.read_bytes())
    return dst


def read_summary(run_dir: Path) -> dict | None:
    p = run_dir / "summary.json"
    return json.loads(p.read_text()) if p.exists() else None


class Runs:
    """Runs the report's scenarios into the staging folder, keeping failures."""

    def __init__(self, staging: Path, quick: bool, video: bool, progress: bool, sets=(),
                 skip_sweeps: bool = False, workers: int = 2):
        self.skip_sweeps = skip_sweeps
        #: --skip-sweeps: the previous report's sweep folders, kept (set by main)
        self.kept_sweeps: Path | None = None
        self.workers = workers
        self.root = staging / "runs"
        self.sets = list(sets)
        self.quick = quick
        self.video = video
        self.progress = progress
        self.errors: dict[str, str] = {}

    def overrides(self, extra=()) -> list[str]:
        ov = list(self.sets) + list(extra)
        if self.quick:
            ov.append(f"stop.max_time_s={QUICK_MAX_TIME_S}")
        return ov

    def run(self, label: str, scenario_path: Path, extra=(), video: bool = False) -> Path | None:
        from harness.flight.runner import execute
        from harness.scenario.loader import load_scenario

        out = self.root / label
        t0 = time.perf_counter()
        print(f"[make_report] {label}: {scenario_path.name} {' '.join(self.overrides(extra))}", flush=True)
        try:
            s = load_scenario(scenario_path, self.overrides(extra))
            summary = execute(s, out, progress=self.progress, video=video, figures=True).summary
        except Exception as exc:  # one failed run must not lose the others' report
            self.errors[label] = f"{type(exc).__name__}: {exc}"
            print(f"[make_report] {label} FAILED: {self.errors[label]}", file=sys.stderr)
            traceback.print_exc()
            return None
        print(f"[make_report] {label}: {summary.get('outcome')} in {time.perf_counter() - t0:.1f} s", flush=True)
        return out


# ------------------------------------------------------------------ sections


def linear_section(runs: Runs, fig_dir: Path) -> list[str]:
    """Section 1: quantized vs basic estimator on the linear plant."""
    from harness.runfolder.figures import compare_runs

    lines = ["## 1. Reduced-order plant: quantized vs basic estimator", "",
             f"Scenario `{LINEAR_SCENARIO.relative_to(REPO)}` (the paper's first §VII run: the "
             "headwind5 geometry flown on the reduced-order model with known parameters), once per "
             "estimator (`estimator.kind` override). Relative error of the final estimate: "
             "|â − a| / |a| (`summary.json` `param_error`).", ""]
    dirs = {}
    for kind in ESTIMATORS:
        d = runs.run(f"linear-{kind}", LINEAR_SCENARIO, [f"estimator.kind={kind}"])
        if d is not None:
            dirs[kind] = d
    for kind in ESTIMATORS:
        if kind not in dirs:
            lines += [f"**The {kind} run failed:** `{runs.errors.get(f'linear-{kind}', 'unknown error')}`", ""]
    if not dirs:
        return lines
    sums = {k: read_summary(d) for k, d in dirs.items()}
    true = next((s.get("true_params") for s in sums.values() if s and s.get("true_params")), None) or {}
    header = ["parameter", "true"]
    for k in dirs:
        header += [f"{k}: final", f"{k}: rel. error"]
    rows = []
    for key in PARAM_KEYS:
        r = [f"`{key}`", fmt(true.get(key), ".4g")]
        for k in dirs:
            s = sums[k] or {}
            r += [fmt((s.get("final_params") or {}).get(key), ".4g"), fmt((s.get("param_error") or {}).get(key), "%")]
        rows.append(r)
    # summary rows computed from the same per-parameter errors
    for name, agg in (("mean rel. error", lambda v: sum(v) / len(v)), ("max rel. error", max)):
        r = [f"**{name}**", ""]
        for k in dirs:
            errs = [e for e in ((sums[k] or {}).get("param_error") or {}).values() if e is not None]
            r += ["", fmt(agg(errs), "%") if errs else "–"]
        rows.append(r)
    lines += table(header, rows) + [""]

    health = []
    for k, d in dirs.items():
        s = sums[k] or {}
        health.append([k, fmt(s.get("outcome"), "s"), fmt(s.get("gs_error_rms_deg"), ".3f", "deg"),
                       fmt(s.get("engage_t_s"), ".2f", "s"), fmt(s.get("frames"), "d"),
                       fmt(s.get("interval_violations"), "d"), fmt(s.get("solver_failures"), "d"),
                       ", ".join(f"{n} × {c}" for n, c in (s.get("fallbacks") or {}).items()) or "none",
                       f"`runs/{d.name}`"])
    lines += ["Run health:", ""]
    lines += table(["estimator", "outcome", "glide-slope RMS", "MPC engaged", "frames", "interval violations",
                    "solver failures", "`fallbacks` counters", "run folder"], health) + [""]

    try:
        cmp_dir = compare_runs([dirs[k] for k in dirs], runs.root.parent / "compare-linear")
        for name in ("estimates", "trajectory"):
            copy_file(cmp_dir / f"{name}.png", fig_dir / f"linear_{name}.png")
        lines += ["![parameter estimates, quantized vs basic](report/linear_estimates.png)", "",
                  "*Fig. 1 analogue: parameter estimates against time for each estimator; true values "
                  "dotted black, MPC engagement as vertical dotted lines.*", "",
                  "![longitudinal state, quantized vs basic](report/linear_trajectory.png)", ""]
    except Exception as exc:  # the tables above still stand
        lines += [f"**Comparison figures failed:** `{type(exc).__name__}: {exc}`", ""]
    return lines


def jsbsim_section(runs: Runs, fig_dir: Path) -> list[str]:
    """Section 2: the c172p on JSBSim with the quantized estimator."""
    lines = ["## 2. JSBSim c172p, 5 m/s headwind (quantized estimator)", "",
             f"Scenario `{JSBSIM_SCENARIO.relative_to(REPO)}`: 250 m out on the 1:9 slope, 36 m/s TAS, "
             "2405 lb, 640×480 camera at 32°×24°, 50 fps.", ""]
    d = runs.run("headwind5", JSBSIM_SCENARIO, video=runs.video)
    if d is None:
        return lines + [f"**The run failed:** `{runs.errors.get('headwind5', 'unknown error')}`", ""]
    s = read_summary(d) or {}
    rows = [[label, fmt(s.get(key), spec, unit)] for key, label, unit, spec in JSBSIM_METRICS]
    lines += table(["metric", "value"], rows) + [""]
    if s.get("warnings"):
        lines += ["Warnings: " + "; ".join(f"`{w}`" for w in s["warnings"]), ""]
    fb = s.get("fallbacks") or {}
    if fb:
        lines += ["`fallbacks` counters: " + ", ".join(f"`{k}` × {v}" for k, v in fb.items()), ""]
    for name, caption in (("trajectory", "*Fig. 2 analogue: path against the glide slope (dotted), height "
                                         "error, and the longitudinal state, elevator and airspeed against "
                                         "time; phases shaded.*"),
                          ("estimates", "*Parameter estimates against time (no true values: the plant is "
                                        "JSBSim, not the reduced-order model).*"),
                          ("camera", "*A camera frame after MPC engagement with the measured rows and "
                                     "widths; zooms show the pixel quantization.*")):
        if copy_file(d / f"{name}.png", fig_dir / f"headwind5_{name}.png"):
            lines += [f"![headwind5 {name}](report/headwind5_{name}.png)", "", caption, ""]
    for vid in ("camera.mp4", "camera.avi"):
        if copy_file(d / vid, fig_dir / f"headwind5_{vid}"):
            lines += [f"Video of the approach with the overlay: [report/headwind5_{vid}](report/headwind5_{vid})", ""]
    return lines


#: the landing section's columns: (scenario, column name); headwind5 is section 2's run
LANDING_RUNS = (("headwind5-paper-mpc", "before: the paper's MPC"), ("headwind5", "after: landing MPC and flare"),
                ("headwind5-paper", "paper mode"))


def landing_section(runs: Runs, fig_dir: Path) -> list[str]:
    """Section 3: headwind5 before (the paper's MPC) and after (``landing_mpc`` and the
    ``exp_sink`` flare, section 2's run), with paper mode alongside: the landing goals table
    and figure."""
    from harness.runfolder.figures import figure_landing, load_run
    from research.landing_goals import goal_table

    lines = ["## 3. The landing at headwind5: before and after", "",
             "headwind5 flown by the paper's MPC with the elevator held after disengagement "
             "(`scenarios/headwind5-paper-mpc.yaml`), by the landing MPC with the vision-only flare "
             "(`scenarios/headwind5.yaml`, the defaults, section 2's run) and in paper mode "
             "(`scenarios/headwind5-paper.yaml`: "
             "every one of the paper's own choices). Quantized estimator, vision only. Each row is read from "
             "the runs' `summary.json` and `timeseries.csv` (`research.landing_goals`); a goal a run "
             "misses is marked.", ""]
    dirs = [(runs.root / name if name == "headwind5" else runs.run(name, REPO / "scenarios" / f"{name}.yaml"), column)
            for name, column in LANDING_RUNS]
    have = [(d, c) for d, c in dirs if d is not None and (d / "summary.json").is_file()]
    for d, c in dirs:
        if (d, c) not in have:
            lines += [f"**{c}: the run failed** (see Failures above).", ""]
    if not have:
        return lines
    data = [load_run(d) for d, _ in have]
    for i, (r, (_, c)) in enumerate(zip(data, have)):
        r.label, r.color = c, f"C{i % 10}"
    text, _ = goal_table([c for _, c in have], data)
    lines += text.splitlines() + [""]
    figure_landing(data, fig_dir / "landing_comparison.png", "headwind5: " + " vs ".join(c for _, c in have))
    lines += ["![headwind5 before and after](report/landing_comparison.png)", "",
              "*The path's last part against the slope (v: first contact), pitch, elevator and sink rate "
              "against time; MPC engagement dotted, disengagement dash-dot, the flare's start dashed.*", ""]
    return lines


def convergence_section(runs: Runs, fig_dir: Path) -> list[str]:
    """The estimator's convergence on recorded linear-plant runs (shipped and paper mode),
    :mod:`research.convergence`."""
    from harness.scenario.loader import load_scenario
    from research import convergence

    lines = ["## Convergence of the alternating estimator (§III)", "",
             "`python scripts/convergence.py --scenario NAME`: one closed-loop run recorded, the estimator "
             "replayed on its intervals and elevator with 1-10 iterations per frame, then the final batch "
             "alternated to convergence. Per-frame diagnostics: `report/convergence/<scenario>.csv`.", ""]
    for name in ("linear-headwind5", "linear-headwind5-paper"):
        try:
            scenario = load_scenario(REPO / "scenarios" / f"{name}.yaml", runs.overrides())
            text, replays = convergence.report(scenario)
        except Exception as exc:  # one failed replay must not lose the report
            runs.errors[f"convergence {name}"] = f"{type(exc).__name__}: {exc}"
            lines += [f"Convergence replay of `{name}` failed: `{type(exc).__name__}: {exc}`", ""]
            continue
        out = fig_dir / "convergence"
        out.mkdir(parents=True, exist_ok=True)
        convergence.write_csv(out / f"{name}.csv", replays)
        convergence.write_figure(out / f"{name}.png", replays, scenario.frame_period_s)
        lines += [f"### {name}", "", text, "", f"![{name}](report/convergence/{name}.png)", ""]
    return lines


SWEEPS = (
    ("estimators-linear", "The paper's first experiment, five times: linear plant, quantized vs basic"),
    ("beyond-paper", "headwind5-paper-mpc (the paper's MPC) and the cases beyond the paper on JSBSim"),
    ("faults", "Image faults and turbulence under the paper's MPC (headwind5-paper-mpc), one run each"),
    ("faults-landing", "The same faults under the landing controller (headwind5), one run each"),
    ("wind-resolution", "Where vision-only landing works: wind x camera resolution"),
    ("window-linear", "Bounded per-frame cost: the windowed estimator against the full batch, linear plant"),
    ("window-jsbsim", "Bounded per-frame cost: the windowed estimator against the full batch, JSBSim"),
    ("window-landing", "The same under the real-time landing controller (headwind5-realtime), JSBSim"),
    ("ablation-linear", "Ablation from paper mode, linear plant: one deviation at a time, 20 random excitations each"),
    ("ablation", "Ablation from paper mode, JSBSim headwind5: one deviation at a time, 20 random excitations each"),
    ("theta0-guard", "The theta_0 guard: headwind5-paper-mpc's settings with and without it, 20 random excitations each"),
    ("envelope", "The paper's MPC's envelope: sampled conditions, quantized estimator against the oracle"),
    ("envelope-landing", "The landing controller's envelope (landing_mpc and exp_sink): the same sampling, "
                         "and the true-state reference at every point"),
)


def sweep_section(runs: Runs, fig_dir: Path) -> list[str]:
    """Sections 3-10: the shipped sweeps, run fresh, with their tables and figures.

    Each sweep's summary.csv, report.md and heatmaps are kept under
    ``report/sweeps/<name>/`` (its run folders are not committed).
    """
    if runs.skip_sweeps:
        return kept_sweeps_lines(runs.kept_sweeps)
    from research import ablation_table
    from research import criteria_table
    from research import estimator_table
    from research import window_table
    from harness.sweep.execute import sweep

    lines: list[str] = []
    for name, title in SWEEPS:
        out = fig_dir / "sweeps" / name
        print(f"[make_report] sweep {name}", flush=True)
        t0 = time.perf_counter()
        try:
            res = sweep(REPO / "scenarios" / "sweeps" / f"{name}.yaml", out, workers=runs.workers,
                        resume=False, progress=runs.progress)
        except Exception as exc:
            runs.errors[f"sweep {name}"] = f"{type(exc).__name__}: {exc}"
            lines += [f"## {title}", "", f"Sweep failed: `{type(exc).__name__}: {exc}`", ""]
            continue
        with open(out / "summary.csv", newline="") as fh:
            import csv

            rows = list(csv.DictReader(fh))
        lines += [f"## {title}", "",
                  f"`harness sweep scenarios/sweeps/{name}.yaml`: {len(rows)} runs, "
                  f"{sum(r.get('status') == 'ok' for r in rows)} completed, "
                  f"{time.perf_counter() - t0:.0f} s on {runs.workers} workers. "
                  f"Table: [summary.csv](report/sweeps/{name}/summary.csv).", ""]
        if name == "estimators-linear":
            lines += [estimator_table.table(rows), ""]
        elif name.startswith("ablation") or name == "theta0-guard":
            by = ("plant.kind", "controller.theta0_guard_deg") if name == "theta0-guard" else ()
            text = ablation_table.table(rows, by=by)
            storage.write_text_atomic(out / "ablation_table.md", text)
            lines += [text, ""]
        elif name == "envelope":
            lines += envelope_lines(res, name)
        elif name == "envelope-landing":
            lines += envelope_landing_lines(res, out)
        elif name in ("window-linear", "window-jsbsim", "window-landing"):
            if name == "window-linear":
                text = window_table.table(rows)
            else:
                with open(out / "summary.csv", newline="") as fh:
                    fields = csv.DictReader(fh).fieldnames or []
                text = window_table.jsbsim_table(rows, window_table.sweep_axes(fields))
            window_table.write_md(out / "window_table.md", text)
            lines += [text, ""]
        else:
            lines += [criteria_table.table(rows, 0.5, 0.5), ""]
        if name == "wind-resolution":
            for png in sorted(out.glob("heatmap_*.png")):
                lines += [f"![{png.stem}](report/sweeps/{name}/{png.name})", ""]
        _ = res
    return lines


def envelope_lines(res, name: str = "envelope") -> list[str]:
    """The envelope sweep's section body: every outcome's rate with its Wilson
    95 % interval per estimator, the rate-by-key and outcome-scatter figures,
    each sampled key's influence and the landing rate per bin (all from the
    sweep's own rows, as in its report.md)."""
    from harness.sweep.execute import plan_sweep
    from harness.sweep.figures import outcome_table_lines, sampled_lines

    plan = plan_sweep(REPO / "scenarios" / "sweeps" / f"{name}.yaml")
    rows = res.rows
    return (outcome_table_lines(plan, rows) + [""]
            + sampled_lines(plan, rows, prefix=f"report/sweeps/{name}/")
            + [f"Full sweep report: [report.md](report/sweeps/{name}/report.md).", ""])


def envelope_landing_lines(res, out: Path, name: str = "envelope-landing") -> list[str]:
    """:func:`envelope_lines` of the landing controller's envelope, then the true-state
    reference flown at each of its points (``reference.md`` in ``out``), which tells the
    misses where the physics or the camera leave no margin from the controller's."""
    from research import reference_flight

    text = reference_flight.envelope(out)
    return envelope_lines(res, name) + text.split("\n", 2)[2].splitlines() + [""]


# ------------------------------------------------------------------ main


def kept_sweeps_lines(kept: Path | None) -> list[str]:
    """The sweep section of a ``--skip-sweeps`` report: the previous report's sweep folders,
    kept as they are and linked, not re-flown."""
    names = sorted(p.name for p in kept.iterdir() if p.is_dir()) if kept is not None and kept.is_dir() else []
    if not names:
        return ["## Sweeps", "", "Not re-flown (`--skip-sweeps`).", ""]
    lines = ["## Sweeps", "", "Not re-flown (`--skip-sweeps`). The previous report's sweep folders are kept "
             "under `report/sweeps/`, each as its own run made it (by the code and on the machine its files "
             "name, not this report's):", ""]
    for name in names:
        md = sorted((kept / name).rglob("report.md"))
        links = ", ".join(f"[{p.relative_to(kept).as_posix()}](report/sweeps/{p.relative_to(kept).as_posix()})"
                          for p in md)
        lines.append(f"- `{name}`" + (f": {links}" if links else ""))
    return lines + [""]


def swap_in(staging: Path, report_dir: Path, keep: tuple[str, ...] = ()) -> None:
    """Replace report_dir by staging; the old folder must be this script's. The old folder's
    entries named in ``keep`` (``sweeps`` under ``--skip-sweeps``) move into the new one."""
    old = None
    if report_dir.exists():
        if not (report_dir / MARKER).exists():
            raise SystemExit(f"{report_dir} exists but was not made by this script (no {MARKER}); "
                             "move it away and rerun")
        for name in keep:
            if (report_dir / name).exists() and not (staging / name).exists():
                os.replace(report_dir / name, staging / name)
        old = report_dir.with_name(f".{report_dir.name}-old-{os.getpid()}")
        os.replace(report_dir, old)
    os.replace(staging, report_dir)
    if old is not None:
        shutil.rmtree(old)


#: the report's sections in order (the landing section reads section 2's headwind5 run)
SECTIONS = (linear_section, jsbsim_section, landing_section, convergence_section, sweep_section)


def provenance_text(argv, wall_s: float, skipped_sweeps: bool) -> str:
    """``results/PROVENANCE``: the commit, the libraries, the machine and the wall time behind
    what ``make report`` wrote (and whether its sweeps were kept from an earlier report)."""
    from harness.runfolder.provenance import provenance

    p = provenance()
    lines = [f"command: python scripts/make_report.py {' '.join(argv)}".rstrip(),
             f"commit: {p.get('git_commit')}" + (" (with uncommitted changes)" if p.get("git_dirty") else ""),
             f"harness: {p.get('harness')}",
             f"python: {p.get('python')} on {p.get('platform')}",
             f"machine: {p.get('cpu')}, {os.cpu_count()} cores",
             *(f"{name}: {version}" for name, version in sorted((p.get("libraries") or {}).items())),
             f"wall time: {wall_s:.0f} s",
             "sweeps: " + ("kept from the previous report (not re-flown)" if skipped_sweeps
                           else "flown by this report")]
    return "\n".join(lines) + "\n"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", default=str(REPO / "results"), help="results folder (default results/)")
    ap.add_argument("--quick", action="store_true",
                    help=f"short runs (stop.max_time_s={QUICK_MAX_TIME_S}) to test the pipeline")
    ap.add_argument("--video", action="store_true", help="also record the JSBSim run's camera video")
    ap.add_argument("--progress", action="store_true", help="progress bars of the runs")
    ap.add_argument("--set", action="append", default=[], metavar="KEY.PATH=VALUE",
                    help="scenario override applied to every run (repeatable; listed in the report)")
    ap.add_argument("--skip-sweeps", action="store_true",
                    help="do not fly the sweeps; keep the previous report's sweep folders and link them")
    ap.add_argument("--workers", type=int, default=2, help="sweep worker processes")
    args = ap.parse_args(argv)

    out = Path(args.out).resolve()
    report_dir = out / "report"
    stamp = time.strftime("%Y%m%d-%H%M%S")
    staging = out / f".report-staging-{stamp}-{os.getpid()}"
    staging.mkdir(parents=True)
    storage.write_text_atomic(staging / MARKER, "results/report/ is regenerated by scripts/make_report.py\n")
    fig_dir = staging  # figures sit at the report folder's top level
    runs = Runs(staging, args.quick, args.video, args.progress, args.set, args.skip_sweeps, args.workers)
    if args.skip_sweeps:
        runs.kept_sweeps = report_dir / "sweeps"
    t0 = time.perf_counter()

    body: list[str] = []
    for section in SECTIONS:
        try:
            body += section(runs, fig_dir)
        except Exception as exc:  # a broken section is reported, the rest still written
            runs.errors[section.__name__] = f"{type(exc).__name__}: {exc}"
            traceback.print_exc()
            body += [f"## {section.__name__}: failed", "", f"`{type(exc).__name__}: {exc}`", ""]

    head = ["# Vision-only landing with quantized measurements: reproduction report", "",
            "Reproduces Sharon, Liberzon & Ma, *Adaptive Control using Quantized Measurements with "
            "Application to Vision-only Landing Control*: Fig. 1 (estimates, quantized vs basic "
            "estimator, linearized dynamics) and Fig. 2 (the c172p's state under the quantized estimator).",
            "",
            f"- generated {_dt.datetime.now().astimezone().isoformat(timespec='seconds')} by "
            f"`python scripts/make_report.py {' '.join(argv if argv is not None else sys.argv[1:])}`".rstrip() + "",
            f"- code: commit {git_state()}; Python {platform.python_version()} on {platform.platform()}",
            f"- mode: {'QUICK (runs cut at ' + str(QUICK_MAX_TIME_S) + ' s; not the paper setting)' if args.quick else 'full runs'}",
            f"- overrides on every run: {', '.join(f'`{x}`' for x in args.set) or 'none'}",
            "- run folders: `report/runs/` (each with scenario.yaml, timeseries.csv, summary.json)",
            f"- total wall time: {time.perf_counter() - t0:.0f} s",
            ""]
    if runs.errors:
        head += ["**Failures:**", ""] + [f"- `{k}`: `{v}`" for k, v in runs.errors.items()] + [""]
    text = "\n".join(head + body).rstrip() + "\n"
    # REPORT.md's links are relative to results/, so a copy inside report/ would break them
    swap_in(staging, report_dir, keep=("sweeps",) if args.skip_sweeps else ())
    storage.write_text_atomic(out / "REPORT.md", text)
    storage.write_text_atomic(out / "PROVENANCE", provenance_text(
        argv if argv is not None else sys.argv[1:], time.perf_counter() - t0, args.skip_sweeps))
    print(f"[make_report] wrote {out / 'REPORT.md'} and {report_dir}/")
    return 1 if runs.errors else 0
