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
the medians of the sink, the contact point and the glide-slope error where the arm landed; and
how often each fallback fired (runs in which it fired, and frames). Writes ``OUT/arms/<arm>/``
(sweep folders), ``OUT/reference.csv``, ``OUT/attribution.csv`` and ``OUT/attribution.md``.

Usage: ``python scripts/attribution.py [--sweep FILE] [--out results/report/attribution]
[--workers 2] [--arms quantized/shipped prior/shipped ...]``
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


def fly_arms(sweep_file: Path, out: Path, chosen: dict, workers: int = 1, run_fn=None, progress=False) -> None:
    """Each arm as its own sweep folder ``out/arms/<estimator>/<variant>`` (resumed if there)."""
    from harness.sweep.execute import plan_sweep, sweep

    for name, sets in chosen.items():
        plan = plan_sweep(sweep_file, set_texts=sets, where_texts=["estimator.kind=quantized"])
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
               "gs_rms_deg": _median(_num(runs[i].get("gs_error_rms_deg")) for i in landed)}
        if base is not None and name != REFERENCE_ARM:
            shared = [i for i in ids if i in base]
            only_ref = sum(base[i].get("outcome") == LANDED and runs[i].get("outcome") != LANDED for i in shared)
            only_arm = sum(runs[i].get("outcome") == LANDED and base[i].get("outcome") != LANDED for i in shared)
            row.update(only_reference=only_ref, only_arm=only_arm, sign_p=f"{sign_test_p(only_ref, only_arm):.3g}")
        else:
            row.update(only_reference="", only_arm="", sign_p="")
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
          "| sink [m/s] | contact past the threshold [m] | glide-slope rms [deg] |",
          "|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        md.append(f"| `{r['arm']}` | {r['rate']} | {r['rate_flyable']} | {r['only_reference']} | {r['only_arm']} "
                  f"| {r['sign_p']} | {r['sink_mps']} | {r['contact_x_m']} | {r['gs_rms_deg']} |")
    md += ["", "Medians over each arm's landings. Fallbacks (runs in which each fired, and its frames):", "",
           "| arm | " + " | ".join(f"`{c.split('.', 1)[1]}`" for c in FALLBACKS) + " |",
           "|---|" + "---|" * len(FALLBACKS)]
    for r in rows:
        md.append(f"| `{r['arm']}` | " + " | ".join(r[c] for c in FALLBACKS) + " |")
    return rows, "\n".join(md) + "\n"


def reference_outcomes(sweep_file: Path, out: Path) -> dict[str, str]:
    """The true-state reference at every quantized point (``out/reference.csv``, reused)."""
    path = out / "reference.csv"
    if not path.exists():
        from research.reference_flight import plan_reference

        rows, _ = plan_reference(sweep_file)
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
    ap.add_argument("--report", action="store_true", help="only rebuild the tables from the folders in --out")
    args = ap.parse_args(argv)
    chosen = arms(args.arms)
    args.out.mkdir(parents=True, exist_ok=True)
    if not args.report:
        fly_arms(args.sweep, args.out, chosen, workers=args.workers, progress=True)
    reference = reference_outcomes(args.sweep, args.out)
    chosen = {n: s for n, s in chosen.items() if (args.out / "arms" / n / "summary.csv").exists()}
    if not chosen:
        raise SystemExit(f"no arm folder in {args.out / 'arms'}: fly the arms first (without --report)")
    rows, md = table(args.out, chosen, reference)
    _write_csv(args.out / "attribution.csv", rows)
    write_text_atomic(args.out / "attribution.md", md)
    print(md, end="")
    return 0
