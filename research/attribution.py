"""The attribution study: which part of the landing lands the aircraft (``make attribution``).

Every arm flies the same points of one sweep file (default ``scenarios/sweeps/attribution.yaml``)
with the same seeds: the file's quantized points, each arm replacing the estimator or switching
one of the landing controller's fallbacks off (``harness sweep --where estimator.kind=quantized
--set ...``, which keeps the points, seeds and run ids), all at one commit. The arms are every
estimator of :data:`ESTIMATORS` (the quantized and basic estimators, the oracle's true outputs,
the aircraft's offline prior with no online estimation) crossed with every controller variant
of :data:`VARIANTS` (the shipped landing controller, and it without its slope guard, without
its prior fallback, without its Kalman filter).

Then, per arm: the landing rate with its Wilson 95 % interval over all points and over the
*flyable* ones (the true-state reference lands at the point with its seed,
:func:`research.reference_flight.plan_reference`, and the arm's camera saw the runway); against
the shipped quantized arm, the points that land in one arm only and the exact sign test on them;
the medians of the sink, the contact point and the glide-slope error where the arm landed (and
of the height error at disengagement); the glide-slope error and the sink paired against the
shipped quantized arm over the points both landed (exact Wilcoxon signed-rank test); and how
often each fallback fired (runs in which it fired, and frames). Writes ``OUT/arms/<arm>/``
(sweep folders), ``OUT/reference.csv``, ``OUT/attribution.csv``, ``OUT/attribution.md`` and
``OUT/attribution.png``.

Usage: ``python scripts/attribution.py [--sweep FILE] [--out results/report/attribution]
[--workers 2] [--arms quantized/shipped prior/shipped ...] [--set KEY=VALUE] [--where KEY=VALUE]``
"""

from __future__ import annotations

import argparse
import csv
import statistics
from pathlib import Path

from harness.interfaces import Outcome
from harness.runfolder.storage import write_text_atomic
from harness.sweep.figures import rate_text
from research.paired import read_rows, sign_test_p

LANDED = str(Outcome.LANDED)
ESTIMATORS = ("quantized", "basic", "oracle", "prior")
#: controller variants: name -> overrides (one fallback off at a time)
VARIANTS = {
    "shipped": (),
    "no-slope-guard": ("controller.slope_guard_gain=0",),
    "no-prior-fallback": ("controller.path_fallback=clip",),
    "no-kalman": ("controller.kalman_theta_noise_deg=0",),
}
REFERENCE_ARM = "quantized/shipped"
#: paired metrics over the points both arms landed (lower is better): column -> label
PAIRED = {"gs_error_rms_deg": "glide-slope rms [deg]", "touchdown_sink_mps": "sink [m/s]"}
#: fallback counters reported per arm (summary.csv columns)
FALLBACKS = ("fallbacks.slope_guard", "fallbacks.view_guard", "fallbacks.mpc_state_propagated",
             "controller_stats.param_clipped", "controller_stats.kalman_restarts")
DEFAULT_SWEEP = Path(__file__).resolve().parent.parent / "scenarios" / "sweeps" / "attribution.yaml"


def arms(names=None) -> dict[str, list[str]]:
    """Arm name (``estimator/variant``) -> its ``--set`` overrides."""
    out = {f"{e}/{v}": [f"estimator.kind={e}", *sets] for e in ESTIMATORS for v, sets in VARIANTS.items()}
    if names:
        unknown = [n for n in names if n not in out]
        if unknown:
            raise SystemExit(f"unknown arm(s) {unknown}; arms: {', '.join(out)}")
        out = {n: out[n] for n in names}
    return out


def fly_arms(sweep_file: Path, out: Path, chosen: dict, workers: int = 1, run_fn=None, progress=False,
             extra_sets=(), extra_wheres=()) -> None:
    """Each arm as its own sweep folder ``out/arms/<estimator>/<variant>`` (resumed if there).
    ``extra_sets``/``extra_wheres``: ``KEY=VALUE`` texts every arm also takes (the same camera
    for all, say), after the arm's own."""
    from harness.sweep.execute import plan_sweep, sweep

    for name, sets in chosen.items():
        plan = plan_sweep(sweep_file, set_texts=[*sets, *extra_sets],
                          where_texts=["estimator.kind=quantized", *extra_wheres])
        kwargs = {} if run_fn is None else {"run_fn": run_fn}
        folder = out / "arms" / name
        sweep(plan, folder, workers=workers, resume=folder.exists(), progress=progress, **kwargs)


def _num(v):
    try:
        f = float(v)
    except (TypeError, ValueError):
        return None
    return f if f == f else None


def _median(values) -> str:
    vals = [v for v in values if v is not None]
    return f"{statistics.median(vals):.3g}" if vals else "–"


def signed_rank_p(differences) -> float:
    """Exact two-sided p of the Wilcoxon signed-rank test on paired ``differences`` (zeros
    dropped; 1.0 for none left). Exact for every n this study flies (no normal approximation)."""
    from scipy.stats import wilcoxon

    d = [x for x in differences if x != 0.0]
    if not d:
        return 1.0
    return float(wilcoxon(d, method="exact").pvalue)


def paired_differences(base: dict, runs: dict, column: str) -> list[float]:
    """``column``'s arm value minus base value at every point both arms landed (by run id),
    where both have one."""
    pairs = [(_num(base[i].get(column)), _num(runs[i].get(column))) for i in sorted(runs)
             if i in base and base[i].get("outcome") == LANDED and runs[i].get("outcome") == LANDED]
    return [a - b for b, a in pairs if b is not None and a is not None]


def paired_metric(base: dict, runs: dict, column: str) -> dict:
    """``column`` compared over the points both arms landed: ``n``, ``lower`` (points where the
    arm's value is below the base's), the median of arm minus base, and the signed-rank p."""
    diff = paired_differences(base, runs, column)
    return {"n": len(diff), "lower": sum(x < 0 for x in diff),
            "median_diff": statistics.median(diff) if diff else None, "p": signed_rank_p(diff)}


def table(out: Path, chosen, reference: dict[str, str]) -> tuple[list[dict], str]:
    """The per-arm rows and the markdown (module docstring). ``reference``: run id -> the
    true-state reference's outcome."""
    folders = {name: read_rows(out / "arms" / name) for name in chosen}
    base = folders.get(REFERENCE_ARM)
    rows = []
    for name, runs in folders.items():
        ids = sorted(runs)
        landed = [i for i in ids if runs[i].get("outcome") == LANDED]
        flyable = [i for i in ids if reference.get(i) == LANDED
                   and (_num(runs[i].get("detected_frames")) or 0) > 0]
        row = {"arm": name, "points": len(ids), "landed": len(landed),
               "rate": rate_text(len(landed), len(ids)), "flyable": len(flyable),
               "landed_flyable": sum(i in landed for i in flyable),
               "rate_flyable": rate_text(sum(i in landed for i in flyable), len(flyable)),
               "sink_mps": _median(_num(runs[i].get("touchdown_sink_mps")) for i in landed),
               "contact_x_m": _median(_num(runs[i].get("touchdown_x_m")) for i in landed),
               "gs_rms_deg": _median(_num(runs[i].get("gs_error_rms_deg")) for i in landed),
               "height_error_at_disengage_m": _median(abs(v) if (v := _num(runs[i].get("height_error_at_disengage_m")))
                                                       is not None else None for i in ids)}
        if base is not None and name != REFERENCE_ARM:
            shared = [i for i in ids if i in base]
            only_ref = sum(base[i].get("outcome") == LANDED and runs[i].get("outcome") != LANDED for i in shared)
            only_arm = sum(runs[i].get("outcome") == LANDED and base[i].get("outcome") != LANDED for i in shared)
            row.update(only_reference=only_ref, only_arm=only_arm, sign_p=f"{sign_test_p(only_ref, only_arm):.3g}")
            for col in PAIRED:
                m = paired_metric(base, runs, col)
                row.update({f"{col}.n": m["n"], f"{col}.lower": m["lower"],
                            f"{col}.median_diff": "" if m["median_diff"] is None else f"{m['median_diff']:.3g}",
                            f"{col}.p": f"{m['p']:.3g}"})
        else:
            row.update(only_reference="", only_arm="", sign_p="")
            row.update({f"{col}.{k}": "" for col in PAIRED for k in ("n", "lower", "median_diff", "p")})
        for col in FALLBACKS:
            counts = [_num(runs[i].get(col)) or 0 for i in ids]
            row[col] = f"{sum(c > 0 for c in counts)} runs, {sum(counts):.0f} frames"
        rows.append(row)
    md = ["# Which part lands the aircraft", "",
          f"Every arm flies the same {rows[0]['points'] if rows else 0} points with the same seeds "
          "(`scripts/attribution.py`). *Flyable*: the true-state reference lands at the point with its seed and "
          f"the arm's camera saw the runway. Against `{REFERENCE_ARM}`: the points that land in one arm only, "
          "and the exact sign test on them.", "",
          "| arm | landed | landed, flyable | only the reference arm | only this arm | sign test p "
          "| sink [m/s] | contact past the threshold [m] | glide-slope rms [deg] | height error at disengagement [m] |",
          "|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        md.append(f"| `{r['arm']}` | {r['rate']} | {r['rate_flyable']} | {r['only_reference']} | {r['only_arm']} "
                  f"| {r['sign_p']} | {r['sink_mps']} | {r['contact_x_m']} | {r['gs_rms_deg']} "
                  f"| {r['height_error_at_disengage_m']} |")
    md += ["", f"Medians over each arm's landings. Paired against `{REFERENCE_ARM}` over the points both "
           "landed: n, the points where this arm's value is lower, the median of this arm's value minus the "
           "reference arm's, and the exact two-sided Wilcoxon signed-rank p:", "",
           "| arm | " + " | ".join(f"{label}: n, lower, median difference, p" for label in PAIRED.values()) + " |",
           "|---|" + "---|" * len(PAIRED)]
    for r in rows:
        if base is not None and r["arm"] != REFERENCE_ARM:
            md.append(f"| `{r['arm']}` | " + " | ".join(
                f"{r[c + '.n']}, {r[c + '.lower']}, {r[c + '.median_diff'] or '–'}, {r[c + '.p']}" for c in PAIRED) + " |")
    md += ["", "Fallbacks (runs in which each fired, and its frames):", "",
           "| arm | " + " | ".join(f"`{c.split('.', 1)[1]}`" for c in FALLBACKS) + " |",
           "|---|" + "---|" * len(FALLBACKS)]
    for r in rows:
        md.append(f"| `{r['arm']}` | " + " | ".join(r[c] for c in FALLBACKS) + " |")
    return rows, "\n".join(md) + "\n"


def read_table(folder: Path) -> dict[str, dict]:
    """A study's written ``attribution.csv``, by arm."""
    with open(Path(folder) / "attribution.csv", newline="", encoding="utf-8-sig") as fh:
        return {r["arm"]: r for r in csv.DictReader(fh)}


def figure(out: Path, rows: list[dict]) -> Path:
    """``out/attribution.png`` from :func:`table`'s ``rows``: each arm's landing rate over all
    points and over the flyable ones with Wilson 95 % intervals, and per paired metric the arm's
    value minus the reference arm's at every point both landed (a tick each, the median a bar)."""
    from harness.sweep.figures import _new_figure, _save, wilson_interval

    rows = {r["arm"]: r for r in rows}
    names = list(rows)
    folders = {n: read_rows(out / "arms" / n) for n in names}
    base = folders.get(REFERENCE_ARM)
    fig = _new_figure(4.0 * (1 + len(PAIRED)), 0.45 * len(names) + 1.6)
    axes = fig.subplots(1, 1 + len(PAIRED), sharey=True)
    ys = range(len(names))
    for offset, (k_col, n_col), label in ((-0.15, ("landed", "points"), "all points"),
                                          (0.15, ("landed_flyable", "flyable"), "flyable")):
        for y, n in zip(ys, names):
            k, total = int(rows[n][k_col]), int(rows[n][n_col])
            if total == 0:
                continue
            lo, hi = wilson_interval(k, total)
            axes[0].errorbar(k / total, y + offset, xerr=[[k / total - lo], [hi - k / total]], fmt="o",
                             color="C0" if offset < 0 else "C1", label=label if y == 0 else None, capsize=3)
    axes[0].set_xlim(0, 1)
    axes[0].set_xlabel("landed (Wilson 95 %)")
    axes[0].legend(loc="lower left", fontsize="small")
    for ax, (col, label) in zip(axes[1:], PAIRED.items()):
        for y, n in zip(ys, names):
            if base is None or n == REFERENCE_ARM:
                continue
            diff = paired_differences(base, folders[n], col)
            if diff:
                ax.plot(diff, [y] * len(diff), "|", color="C2", alpha=0.6)
                ax.plot([statistics.median(diff)] * 2, [y - 0.3, y + 0.3], color="k")
        ax.axvline(0.0, color="0.6", lw=0.8)
        ax.set_xlabel(f"{label}\nthe arm's minus {REFERENCE_ARM}'s")
    axes[0].set_yticks(list(ys), [f"{n}" for n in names])
    axes[0].invert_yaxis()
    fig.suptitle(f"{out.name}: every arm on the same points and seeds", fontsize="medium")
    return _save(fig, out, "attribution")[0]


def comparison_lines(studies) -> list[str]:
    """A Markdown table of several studies' committed ``attribution.csv`` files, every arm
    against the study's shipped quantized arm. ``studies``: (label, folder) pairs."""
    lines = ["| points | arm | landed | landed, flyable | landed by one arm only (quantized, this), sign p "
             + "".join(f"| {label} where both landed: n, this arm lower, median difference, p " for label in PAIRED.values())
             + "|", "|---|---|---|---|---|" + "---|" * len(PAIRED)]
    for label, folder in studies:
        for r in read_table(folder).values():
            compared = r["only_reference"] != ""      # the study had the reference arm, and this is not it
            one_only = (f"{r['only_reference']}, {r['only_arm']}, p = {r['sign_p']}" if compared
                        else "(reference arm)" if r["arm"] == REFERENCE_ARM else "–")
            paired = "".join("| – " if not compared else
                             f"| {r[c + '.n']}, {r[c + '.lower']}, {r[c + '.median_diff'] or '–'}, p = {r[c + '.p']} "
                             for c in PAIRED)
            lines.append(f"| {label} | `{r['arm']}` | {r['rate']} | {r['rate_flyable']} | {one_only} {paired}|")
    return lines


def reference_outcomes(sweep_file: Path, out: Path, extra=()) -> dict[str, str]:
    """The true-state reference at every quantized point (``out/reference.csv``, reused), with
    the ``KEY=VALUE`` overrides every arm took (``extra``)."""
    path = out / "reference.csv"
    if not path.exists():
        from research.reference_flight import plan_reference

        rows, _ = plan_reference(sweep_file, list(extra))
        _write_csv(path, rows)
    with open(path, newline="", encoding="utf-8-sig") as fh:
        return {r["run_id"]: r["reference_outcome"] for r in csv.DictReader(fh)}


def _write_csv(path: Path, rows: list[dict]) -> None:
    """Rows whose keys differ (a calm point has no turbulence columns) under their union."""
    fields = list(dict.fromkeys(k for r in rows for k in r))
    with open(path, "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=fields)
        w.writeheader()
        w.writerows(rows)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sweep", type=Path, default=DEFAULT_SWEEP)
    ap.add_argument("--out", type=Path, default=Path("results/report/attribution"))
    ap.add_argument("--workers", type=int, default=1)
    ap.add_argument("--arms", nargs="+", help="arms to fly (estimator/variant); default every arm")
    ap.add_argument("--set", dest="sets", action="append", default=[], metavar="KEY=VALUE",
                    help="every arm also takes this override (harness sweep --set; repeatable)")
    ap.add_argument("--where", dest="wheres", action="append", default=[], metavar="KEY=VALUE",
                    help="every arm flies only these points (harness sweep --where; repeatable); "
                         "a grid key given to --set needs its --where")
    ap.add_argument("--report", action="store_true", help="only rebuild the tables from the folders in --out")
    args = ap.parse_args(argv)
    chosen = arms(args.arms)
    args.out.mkdir(parents=True, exist_ok=True)
    if not args.report:
        fly_arms(args.sweep, args.out, chosen, workers=args.workers, progress=True,
                 extra_sets=args.sets, extra_wheres=args.wheres)
    reference = reference_outcomes(args.sweep, args.out, args.sets)
    chosen = {n: s for n, s in chosen.items() if (args.out / "arms" / n / "summary.csv").exists()}
    if not chosen:
        raise SystemExit(f"no arm folder in {args.out / 'arms'}: fly the arms first (without --report)")
    rows, md = table(args.out, chosen, reference)
    _write_csv(args.out / "attribution.csv", rows)
    write_text_atomic(args.out / "attribution.md", md)
    figure(args.out, rows)
    print(md, end="")
    return 0
