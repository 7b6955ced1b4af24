"""Re-fly chosen runs of a finished sweep with overrides, and merge them into its table.

To measure a setting on chosen runs of a finished sweep without flying the whole sweep
again (``harness sweep FILE --set KEY=VALUE --where KEY=VALUE`` flies a whole arm), each chosen run is flown again from its own ``scenario.yaml``
(``harness run RUN/scenario.yaml --set KEY=VALUE ...``, in its own process, so one crash costs
one run) into ``OUT/runs/RUN_ID``. ``OUT/summary.csv`` is the sweep's ``summary.csv`` with
each re-flown row replaced by the new run's values (the sampled point's columns kept) and a
``reflown`` column (1 or 0); ``OUT/refly.json`` records the sweep, the overrides, the run
ids and which of them failed (a run folder that already exists is refused, so a second
call into the same ``OUT`` fails those runs rather than reading the old ones). ``reference.csv`` is copied when the sweep has one, so
``python scripts/reference_flight.py envelope OUT`` (or the rates below) apply to the merge.

A run that is not re-flown keeps its old row: the merge is the sweep at the new setting only
where the setting cannot change the untouched runs (say so when quoting it).

``OUT/report.md`` (:func:`compare`) sets the re-fly against the sweep, both computed from the
run folders: landed rates per estimator over the *flyable* runs (the true-state reference
lands at the point, ``reference.csv``, and the runway was detected), over the re-flown ones
alone too, every re-flown run whose outcome changed or that missed either way, and the
elevator's total variation under the MPC [deg/s]. ``--report`` rebuilds ``summary.csv``,
``refly.json`` and ``report.md`` from the run folders already in ``OUT`` (after a re-fly cut
short: it says how many of the ids were flown).

Usage: ``python scripts/refly.py SWEEP_DIR OUT --set controller.pitch_guard=true
--workers 2 RUN_ID ...`` (``--ids-file FILE``: whitespace-separated run ids).
"""

from __future__ import annotations

import argparse
import csv
import io
import json
import shutil
import subprocess
import statistics
import sys
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

from harness.runfolder.storage import write_text_atomic
from harness.sweep.execute import flatten_metrics
from harness.interfaces import Outcome
from harness.sweep.figures import rate_text

LANDED = str(Outcome.LANDED)


def fly(sweep_dir: Path, out_dir: Path, run_id: str, overrides: list[str]) -> tuple[str, dict | None, str]:
    """Fly one run again; (run id, its summary or None, stderr's tail)."""
    src = sweep_dir / "runs" / run_id / "scenario.yaml"
    dst = out_dir / "runs" / run_id
    cmd = [sys.executable, "-m", "harness.cli", "run", str(src), "--no-figures", "--quiet", "--out", str(dst)]
    for kv in overrides:
        cmd += ["--set", kv]
    p = subprocess.run(cmd, capture_output=True, text=True)
    if p.returncode != 0:
        # e.g. OUT/runs/RUN_ID already holds a run: its summary.json is not this flight's
        return run_id, None, p.stderr[-400:]
    try:
        summary = json.loads((dst / "summary.json").read_text())
    except (OSError, ValueError):
        return run_id, None, p.stderr[-400:]
    return run_id, summary, ""


def merge(sweep_dir: Path, summaries: dict[str, dict]) -> str:
    """The sweep's summary.csv with the re-flown rows' summary values replaced; a metric only
    the re-flown runs have (a new counter) becomes a column, empty in the other rows."""
    with open(sweep_dir / "summary.csv", newline="") as fh:
        reader = csv.DictReader(fh)
        fields = list(reader.fieldnames or [])
        rows = list(reader)
    flat = {run_id: flatten_metrics(s) for run_id, s in summaries.items()}
    fields += sorted({k for f in flat.values() for k in f} - set(fields) - {"reflown"})
    fields += [] if "reflown" in fields else ["reflown"]
    for r in rows:
        new = flat.get(r["run_id"])
        r["reflown"] = "0" if new is None else "1"
        for k, v in (new or {}).items():
            r[k] = "" if v is None else (int(v) if isinstance(v, bool) else v)
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=fields, extrasaction="ignore", lineterminator="\n")
    w.writeheader()
    w.writerows(rows)
    return buf.getvalue()


def elevator_tv_dps(run_dir: Path) -> float | None:
    """Total variation of the elevator over the MPC frames per second of them [deg/s]."""
    try:
        with open(run_dir / "timeseries.csv", newline="") as fh:
            rows = [(float(r["t"]), r.get("phase"), float(r["elevator_deg"])) for r in csv.DictReader(fh)]
    except (OSError, KeyError, ValueError):
        return None
    el = [e for _, phase, e in rows if phase == "mpc"]
    if len(el) < 2:
        return None
    frame_period_s = rows[1][0] - rows[0][0]
    return sum(abs(b - a) for a, b in zip(el, el[1:])) / (len(el) * frame_period_s)


def _detected(r) -> bool:
    # a run that never detected the runway started beyond its camera's range
    return r.get("detected_frames", "1") not in ("0", "0.0")


def _flyable(sweep_dir: Path):
    """A predicate on summary rows: the reference lands at the row's point (``reference.csv``;
    every point when the sweep has none) and the runway was detected."""
    path = sweep_dir / "reference.csv"
    if not path.is_file():
        return _detected
    with open(path, newline="") as fh:
        ref = list(csv.DictReader(fh))
    keys = [k for k in (ref[0] if ref else {}) if not k.startswith("reference_")]

    def point(r):
        return tuple(float(r[k]) if r[k] not in ("", "True", "False") else r[k] for k in keys)

    lands = {point(r) for r in ref if r["reference_outcome"] == LANDED}
    return lambda r: point(r) in lands and _detected(r)


def compare(sweep_dir: Path, out_dir: Path) -> str:
    """``report.md`` of a re-fly in ``out_dir`` against its sweep (module docstring)."""
    meta = json.loads((out_dir / "refly.json").read_text())
    with open(sweep_dir / "summary.csv", newline="") as fh:
        old = {r["run_id"]: r for r in csv.DictReader(fh)}
    with open(out_dir / "summary.csv", newline="") as fh:
        new = list(csv.DictReader(fh))
    flyable = _flyable(sweep_dir)
    sets = ", ".join(f"`{o}`" for o in meta["overrides"]) or "no overrides"
    md = [f"# Re-fly of `{Path(meta['sweep']).name}` with {sets}", "",
          f"{len(meta['reflown'])} of the {len(meta['run_ids'])} chosen runs re-flown"
          f"{' (' + str(len(meta['failed'])) + ' not: failed or not flown)' if meta['failed'] else ''}; "
          "each from its own `scenario.yaml` (`scripts/refly.py`). Rows not re-flown are the sweep's. "
          "*Flyable*: the true-state reference lands at the point and the runway was detected.", "",
          "| estimator | landed, flyable: sweep | landed, flyable: merged | re-flown flyable: sweep | "
          "re-flown flyable: new | MPC elevator TV, re-flown flyable, median [deg/s]: sweep / new |",
          "|---|---|---|---|---|---|"]
    tv: dict[str, tuple] = {}
    for r in new:
        if r["reflown"] == "1" and flyable(r):
            tv[r["run_id"]] = (elevator_tv_dps(sweep_dir / "runs" / r["run_id"]),
                               elevator_tv_dps(out_dir / "runs" / r["run_id"]))
    for est in sorted({r.get("estimator.kind", "?") for r in new}):
        rs = [r for r in new if r.get("estimator.kind", "?") == est and flyable(r)]
        re = [r for r in rs if r["reflown"] == "1"]
        pairs = [tv[r["run_id"]] for r in re if None not in tv[r["run_id"]]]
        med = (f"{statistics.median(a for a, _ in pairs):.1f} / {statistics.median(b for _, b in pairs):.1f}"
               if pairs else "-")
        count = lambda rows, src: sum((old[r["run_id"]] if src else r)["outcome"] == LANDED for r in rows)  # noqa: E731
        md.append(f"| {est} | {rate_text(count(rs, True), len(rs))} | {rate_text(count(rs, False), len(rs))} | "
                  f"{rate_text(count(re, True), len(re))} | {rate_text(count(re, False), len(re))} | {med} |")
    md += ["", "Re-flown flyable runs whose outcome changed or that missed either way:", "",
           "| run | estimator | sweep | re-flown | sink [m/s] | x [m] | elevator TV [deg/s]: sweep / new |",
           "|---|---|---|---|---|---|---|"]
    for r in new:
        if r["run_id"] not in tv:
            continue
        o = old[r["run_id"]]["outcome"]
        if o == r["outcome"] == LANDED:
            continue
        a, b = tv[r["run_id"]]
        fmt = lambda v: "-" if v in (None, "") else f"{float(v):.2f}"   # noqa: E731
        md.append(f"| {r['run_id']} | {r.get('estimator.kind', '?')} | {o} | {r['outcome']} | "
                  f"{fmt(r.get('touchdown_sink_mps'))} | {fmt(r.get('touchdown_x_m'))} | "
                  f"{'-' if a is None else f'{a:.1f}'} / {'-' if b is None else f'{b:.1f}'} |")
    return "\n".join(md) + "\n"


def _write(sweep_dir: Path, out: Path, ids: list[str], overrides: list[str], summaries: dict) -> None:
    write_text_atomic(out / "summary.csv", merge(sweep_dir, summaries))
    if (sweep_dir / "reference.csv").is_file():
        shutil.copyfile(sweep_dir / "reference.csv", out / "reference.csv")
    write_text_atomic(out / "refly.json", json.dumps(
        {"sweep": str(sweep_dir), "overrides": overrides, "run_ids": ids,
         "reflown": sorted(summaries), "failed": sorted(set(ids) - set(summaries))}, indent=1) + "\n")
    write_text_atomic(out / "report.md", compare(sweep_dir, out))


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("sweep_dir", type=Path)
    ap.add_argument("out", type=Path)
    ap.add_argument("run_ids", nargs="*")
    ap.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE")
    ap.add_argument("--ids-file", type=Path)
    ap.add_argument("--workers", type=int, default=1)
    ap.add_argument("--report", action="store_true",
                    help="fly nothing: rebuild the tables from the run folders already in OUT")
    # intermixed: run ids may follow --set KEY=VALUE (the usage above)
    args = ap.parse_intermixed_args(argv)
    ids = list(args.run_ids) + (args.ids_file.read_text().split() if args.ids_file else [])
    if args.report:
        meta = json.loads((args.out / "refly.json").read_text()) if (args.out / "refly.json").is_file() else {}
        ids = ids or meta.get("run_ids", [])
        overrides = args.overrides or meta.get("overrides", [])
        summaries = {}
        for i in ids:
            try:
                summaries[i] = json.loads((args.out / "runs" / i / "summary.json").read_text())
            except (OSError, ValueError):
                continue
        _write(args.sweep_dir, args.out, ids, overrides, summaries)
        print(f"{len(summaries)} of {len(ids)} runs in {args.out}; report.md written")
        return 0
    missing = [i for i in ids if not (args.sweep_dir / "runs" / i / "scenario.yaml").is_file()]
    if not ids or missing:
        print(f"error: run ids: {'none given' if not ids else 'no scenario.yaml for ' + repr(missing[:3])[:120]}",
              file=sys.stderr)
        return 2
    args.out.mkdir(parents=True, exist_ok=True)
    summaries: dict[str, dict] = {}
    with ThreadPoolExecutor(max(1, args.workers)) as ex:
        for run_id, summary, err in ex.map(lambda i: fly(args.sweep_dir, args.out, i, args.overrides), ids):
            print(f"{run_id}: {summary['outcome'] if summary else 'FAILED ' + err.strip()[-200:]}", flush=True)
            if summary is not None:
                summaries[run_id] = summary
    _write(args.sweep_dir, args.out, ids, args.overrides, summaries)
    return 0 if len(summaries) == len(ids) else 1
