"""Re-fly chosen runs of a finished sweep with overrides, and merge them into its table.

``harness sweep`` has no ``--set``: to measure a setting on some of a sweep's points without
flying the whole sweep again, each chosen run is flown again from its own ``scenario.yaml``
(``harness run RUN/scenario.yaml --set KEY=VALUE ...``, in its own process, so one crash costs
one run) into ``OUT/runs/RUN_ID``. ``OUT/summary.csv`` is the sweep's ``summary.csv`` with
each re-flown row replaced by the new run's values (the sampled point's columns kept) and a
``reflown`` column (1 or 0); ``OUT/refly.json`` records the sweep, the overrides, the run
ids and which of them failed (a run folder that already exists is refused, so a second
call into the same ``OUT`` fails those runs rather than reading the old ones). ``reference.csv`` is copied when the sweep has one, so
``python scripts/reference_flight.py envelope OUT`` (or the rates below) apply to the merge.

A run that is not re-flown keeps its old row: the merge is the sweep at the new setting only
where the setting cannot change the untouched runs (say so when quoting it).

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
import sys
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

from harness.experiment.storage import write_text_atomic
from harness.experiment.sweep import flatten_metrics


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


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("sweep_dir", type=Path)
    ap.add_argument("out", type=Path)
    ap.add_argument("run_ids", nargs="*")
    ap.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE")
    ap.add_argument("--ids-file", type=Path)
    ap.add_argument("--workers", type=int, default=1)
    args = ap.parse_args(argv)
    ids = list(args.run_ids) + (args.ids_file.read_text().split() if args.ids_file else [])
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
    write_text_atomic(args.out / "summary.csv", merge(args.sweep_dir, summaries))
    if (args.sweep_dir / "reference.csv").is_file():
        shutil.copyfile(args.sweep_dir / "reference.csv", args.out / "reference.csv")
    write_text_atomic(args.out / "refly.json", json.dumps(
        {"sweep": str(args.sweep_dir), "overrides": args.overrides, "run_ids": ids,
         "reflown": sorted(summaries), "failed": sorted(set(ids) - set(summaries))}, indent=1) + "\n")
    return 0 if len(summaries) == len(ids) else 1
