"""Sweeps: a grid, points and samples of scenario overrides, run in isolated
worker processes.

A sweep file (see :func:`harness.scenario.load_sweep_file`)::

    base: ../headwind5.yaml          # the scenario every point starts from
    name: wind-resolution            # optional; default the file's stem
    grid:                            # crossed: one run per combination
      wind.headwind_mps: [-5, 0, 5]
      camera:                        # a section key takes partial mappings
        - {width_px: 320, height_px: 240}
        - {width_px: 640, height_px: 480}
      seed: [0, 1, 2]                # optional; else seeds are derived
    points:                          # optional; crossed with the grid
      - {estimator.kind: quantized}
      - {estimator: {kind: basic, iterations: 3}}
    samples:                         # optional; crossed with grid and points
      n: 100                         # (see harness.scenario.sampling)
      method: sobol                  # sobol | lhs | random
      ranges: {weight_lb: [1900, 2550]}
      choices: {wind.turbulence: [{enabled: false}, {enabled: true, severity: 1}]}

Points are ordered points outermost, then samples, then grid axes. Every
point is validated (``build_scenario`` on the merged mapping) before
anything runs. Each run goes to its own Python process (a fresh interpreter
per run: one JSBSim per process, BLAS pinned to one thread, a hung or dying
run cannot take the sweep with it) and writes a normal run folder
``DIR/runs/<run-id>/``; ``DIR/summary.csv`` gets one row per finished run
(every swept and sampled key's resolved value, defaults included) and is
rewritten atomically as runs complete; ``DIR/logs/<run-id>.log`` holds the
run's stdout and stderr. At the end come the figures and ``DIR/report.md``
(:mod:`harness.sweep.figures`).

Determinism: a point's run id and (unless ``seed`` is swept) its seed are a
hash of the sweep name and the point's canonical override text (and sample
index), the samples are drawn from a generator seeded by the sweep name, and
summary.csv rows are in point order and read back from each run's
``summary.json``, so the file does not depend on the number of workers, the
order of completion, or whether a run was resumed.
"""

from __future__ import annotations

import concurrent.futures as cf
import hashlib
import itertools
import json
import math
import os
import shutil
import signal
import subprocess
import sys
import threading
import time
import traceback
from dataclasses import dataclass, field
from pathlib import Path

from harness.runfolder import folder as runfolder
from harness.runfolder import storage
from harness.scenario.limits import MAX_SUMMARY_BYTES, MAX_SWEEP_POINTS
from harness.scenario.messages import short_path
from harness.flight.progress import LogLines, is_terminal
from harness.sweep.plan import (DEFAULT_PANEL_KEY, DEFAULT_X_KEY, DEFAULT_Y_KEY, FAILED, OK,  # noqa: F401
                                           SweepPlan, SweepPoint, _flatten, _lookup, axis_value)
from harness.errors import HarnessError, ScenarioError
from harness.resources import PACKAGE_PARENT

#: Per-run timeout when none is given [s].
DEFAULT_TIMEOUT_S = 600.0
#: Set in every run's process before it starts: N workers x M BLAS threads
#: would oversubscribe the cores, and the runs' matrices are small anyway.
BLAS_ENV = {"OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}
#: summary.csv columns that are not summary.json metrics
LEAD_COLUMNS = ("run_id",)
TAIL_COLUMNS = ("wall_s", "status", "error")
_CANCELLED = "cancelled"  # internal: a run stopped by Ctrl-C (never written)



# ------------------------------------------------------------------- the plan


def canonical_text(overrides: dict) -> str:
    """The text a point's id and derived seed are hashed from."""
    return json.dumps(overrides, sort_keys=True, separators=(",", ":"), default=str)


def point_hash(sweep_name: str, overrides: dict, sample: int | None = None) -> str:
    """A point's hash; a sampled point's includes its sample index, so two
    samples that draw the same values are two runs (replicates), not one."""
    text = f"{sweep_name}\n{canonical_text(overrides)}"
    if sample is not None:
        text += f"\nsample {sample}"
    return hashlib.sha256(text.encode()).hexdigest()


def derived_seed(digest: str) -> int:
    """A seed in the scenario's valid range [0, 2**31 - 1] from a point's hash."""
    return int(digest[8:24], 16) % (2**31)


def count_points(doc: dict) -> int:
    """How many points a sweep file's grid, points and samples make, without expanding them."""
    n = max(1, len(doc["points"]))
    for values in doc["grid"].values():
        n *= len(values)
    if doc.get("samples"):
        n *= doc["samples"]["n"]
    return n


def plan_sweep(path, max_points: int = MAX_SWEEP_POINTS, *, set_texts=(), where_texts=()) -> SweepPlan:
    """Read a sweep file and expand and validate all its points.

    ``set_texts`` and ``where_texts`` (``harness sweep --set KEY=VALUE`` and ``--where
    KEY=VALUE``) are the file's ``set`` and ``where`` given on the command line (a file that
    has the key already refuses them): the points, their seeds and run ids stay the file's,
    and the plan's text (the sweep folder's ``sweep.yaml``) gains them as sections, so the
    folder re-runs as it was flown.

    The points are counted first and a sweep of more than ``max_points`` is
    refused before any is built (or sampled); points are then made one at a
    time, and a point whose overridden keys resolve to the same values as an
    earlier point's (``320`` and ``320.0`` for an integer key) is dropped with
    a warning. Sampled points are never dropped: two samples that draw the
    same values are replicates with their own seeds.

    Raises
    ------
    ScenarioError
        Problems of the sweep file itself, or of any point: one line per
        problem, prefixed with the point's run id and overrides; a sampled key
        whose values fail validation gives one line for all its points.
    """
    from harness.scenario.loader import (apply_override, apply_overrides, build_scenario, load_scenario_data,
                                             load_sweep_file, scenario_to_dict)

    doc = load_sweep_file(path)
    if set_texts or where_texts:
        doc = _with_command_line(doc, set_texts, where_texts)
    name, base = doc["name"], doc["base"]
    set_items = [(k.split("."), v) for k, v in doc["set"].items()]
    wanted = {k: [_where_text(v) for v in values] for k, values in doc["where"].items()}
    n_points = count_points(doc)
    if n_points > max_points:
        what = "grid x points x samples" if doc.get("samples") else "grid"
        raise ScenarioError(
            f"{short_path(doc['path'])}: {what}: {n_points:,} points, more than the limit of {max_points:,} "
            "(raise it with --max-points)")
    base_data = load_scenario_data(base)
    grid_axes = [[(key, v) for v in values] for key, values in doc["grid"].items()]
    explicit = doc["points"] or [{}]
    samples = doc.get("samples")
    if samples:
        from harness.scenario.sampling import draw_samples

        drawn: list = draw_samples(samples, name)
    else:
        drawn = [None]
    problems: list[str] = []
    #: sampled key -> [count of points it fails, first problem line]
    sample_problems: dict[str, list] = {}
    points: list[SweepPoint] = []
    warnings: list[str] = []
    sampled_keys: list[str] = []
    seen: dict[str, str] = {}
    index = 0
    for pi, extra in enumerate(explicit):
        for si, sample in enumerate(drawn):
            for combo in itertools.product(*grid_axes):
                overrides: dict = {}
                source: dict = {}
                clashes = []
                items = [(k, v, "the grid") for k, v in combo] + [(k, v, f"points[{pi}]") for k, v in extra.items()]
                if sample is not None:
                    items += [(k, v, "samples") for k, v in sample.items()]
                for key, value, where in items:
                    flat = _flatten({key: value}) if isinstance(value, dict) else {key: value}
                    for k, v in flat.items():
                        if k in overrides:
                            clashes.append((k, source[k], where))
                        overrides[k] = v
                        source[k] = where
                        if where == "samples" and k not in sampled_keys:
                            sampled_keys.append(k)
                sample_index = si if sample is not None else None
                digest = point_hash(name, overrides, sample_index)
                run_id = f"p{index:04d}-{digest[:8]}"
                label = f"{run_id} ({_short_label(overrides)})"
                for k, first, second in clashes:
                    problems.append(f"{label}: {k}: set twice (by {first} and by {second})")
                seed = overrides.get("seed", derived_seed(digest))
                data = apply_override(base_data, ["name"], f"{name}-{run_id}")
                if "seed" not in overrides:
                    data = apply_override(data, ["seed"], seed)
                own = apply_overrides(data, [(k.split("."), v) for k, v in overrides.items()])
                data = apply_overrides(own, set_items) if set_items else own
                try:
                    scenario = build_scenario(data, base.parent)
                except ScenarioError as exc:
                    for prob in exc.problems:
                        key = next((k for k, w in source.items() if w == "samples" and prob.startswith(k + ":")),
                                   None)
                        if key is None:
                            problems.append(f"{label}: {prob}")
                        else:
                            entry = sample_problems.setdefault(key, [0, f"{label}: {prob}"])
                            entry[0] += 1
                    resolved = {}
                else:
                    resolved = scenario_to_dict(scenario)
                    seed = scenario.seed
                    # the point's identity and where are judged on its own values, before set
                    own_resolved = (_own_resolved(own, base) if set_items else {}) or resolved
                    same = _resolved_key(overrides, own_resolved)
                    if sample_index is not None:
                        same += f"\nsample {sample_index}"
                    if same in seen:
                        warnings.append(f"{_short_label(overrides)}: resolves to the same point as "
                                        f"{seen[same]} (dropped)")
                        continue
                    seen[same] = _short_label(overrides)
                index += 1
                if wanted and resolved and not all(_where_text(_lookup(own_resolved, k)) in vs
                                                   for k, vs in wanted.items()):
                    continue         # not flown; the index still counts it, so run ids stay the file's
                points.append(SweepPoint(index - 1, run_id, overrides, seed, data, resolved, sample_index))
                if len(problems) > 200:  # enough to fix the file by; stop building points
                    problems.append("... (stopped after 200 problems)")
                    raise ScenarioError(_sample_lines(sample_problems, samples, n_points) + problems)
    problems = _sample_lines(sample_problems, samples, n_points) + problems
    if problems:
        raise ScenarioError(problems)
    if wanted and not points:
        raise ScenarioError(f"{short_path(doc['path'])}: where: no point of the sweep matches "
                            + _short_label({k: v for k, v in doc['where'].items()}))
    return SweepPlan(name, doc["path"], doc["text"], base, doc["grid"], points, warnings, samples, sampled_keys,
                     dict(doc["set"]), dict(doc["where"]))


def _where_text(value) -> str:
    """A value as ``where`` compares it: numbers by value (``5`` matches ``5.0``)."""
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        value = float(value)
    return canonical_text({"v": value})


def _own_resolved(own_data: dict, base: Path) -> dict:
    """A point's resolved values before the sweep's ``set`` (its identity, and what ``where``
    judges); {} when they do not build without the set (the caller then judges the point
    with it)."""
    from harness.scenario.loader import build_scenario, scenario_to_dict

    try:
        return scenario_to_dict(build_scenario(own_data, base.parent))
    except ScenarioError:
        return {}


def _with_command_line(doc: dict, set_texts, where_texts) -> dict:
    """``doc`` with ``--set`` / ``--where`` as its ``set`` / ``where`` sections, and its text
    with them appended (checked by reading the result again as a sweep file)."""
    from harness.scenario.loader import dump_yaml, load_sweep_file, parse_override

    added = {}
    for flag, key, texts in (("--set", "set", set_texts), ("--where", "where", where_texts)):
        if not texts:
            continue
        if doc[key]:
            raise ScenarioError(f"{flag}: {short_path(doc['path'])} has a {key} section already (put the "
                                "values there, or give them on the command line only)")
        section = {}
        for text in texts:
            path_, value = parse_override(text)
            section[".".join(path_)] = value
        added[key] = section
    text = doc["text"].rstrip("\n") + "\n# added on the command line (harness sweep --set / --where)\n" + dump_yaml(added)
    return load_sweep_file(doc["path"], text=text)


def _sample_lines(sample_problems: dict, samples: dict | None, n_points: int) -> list[str]:
    """One line per sampled key whose drawn values fail validation."""
    lines = []
    for key, (count, first) in sample_problems.items():
        where = next((f"samples.ranges.{k} {list(samples['ranges'][k])}" for k in samples["ranges"]
                      if key == k), None)
        if where is None:
            where = next((f"samples.choices.{k}" for k in samples["choices"] if key == k or key.startswith(k + ".")),
                         f"samples: {key}")
        lines.append(f"{where}: {count} of {n_points} points invalid; first {first}")
    return lines


def _resolved_key(overrides: dict, resolved: dict) -> str:
    """The resolved values of a point's overridden keys (its identity for deduplication)."""
    return canonical_text({k: _lookup(resolved, k) for k in overrides if k != "seed"}
                          | ({"seed": resolved.get("seed")} if "seed" in overrides else {}))


def _short_label(overrides: dict, limit: int = 160) -> str:
    text = _describe_overrides(overrides)
    return text if len(text) <= limit else text[: limit - 3] + "..."


def _describe_overrides(overrides: dict) -> str:
    return ", ".join(f"{k}={json.dumps(v, default=str)}" for k, v in overrides.items()) or "base"


# ------------------------------------------------------------ one isolated run


def execute_run(task: dict) -> None:
    """The default run function: build the scenario and call the runner.

    Runs inside the run's own process. ``task`` holds ``scenario`` (the merged
    mapping), ``scenario_dir``, ``run_dir`` and ``figures``.
    """
    from harness.flight.runner import execute
    from harness.scenario.loader import build_scenario

    where = Path(task["scenario_dir"])
    s = build_scenario(task["scenario"], where)
    execute(s, Path(task["run_dir"]), progress=False, video=False, figures=bool(task["figures"]), where=where)


#: a finished run of the runner holds these, and its summary these keys (see run_is_complete)
execute_run.run_files = runfolder.FILES
execute_run.summary_keys = ("scenario", "seed", "outcome", "frames")


def function_ref(fn) -> str:
    """``module:qualname`` of a top-level function, for the run's process to import."""
    if isinstance(fn, str):
        return fn
    module, qual = getattr(fn, "__module__", None), getattr(fn, "__qualname__", "")
    if not module or module == "__main__" or "<" in qual:
        raise HarnessError(
            f"run function {fn!r} must be a top-level function of an importable module "
            "(each run imports it in a fresh process)"
        )
    return f"{module}:{qual}"


def _resolve_ref(ref: str):
    import importlib

    module, _, qual = ref.partition(":")
    obj = importlib.import_module(module)
    for part in qual.split("."):
        obj = getattr(obj, part)
    return obj


def read_summary(run_dir: Path):
    """A completed run's summary.json as a dict, or None if absent or unreadable."""
    try:
        data = runfolder.RunFolder(run_dir).summary(limit_bytes=MAX_SUMMARY_BYTES)
    except (OSError, ValueError, RecursionError):  # ScenarioError is a ValueError
        return None
    return data if isinstance(data, dict) else None


#: what a run function's run folder holds when it finished (``run_files``,
#: ``summary_keys`` attributes of the run function; these for one without them)
DEFAULT_RUN_FILES = (runfolder.SUMMARY,)
DEFAULT_SUMMARY_KEYS = ("outcome",)


def run_is_complete(run_dir: Path, files=DEFAULT_RUN_FILES, keys=DEFAULT_SUMMARY_KEYS):
    """The run's summary if the run finished: no claim left by a killed run,
    every file it should hold is a regular file, and summary.json parses to
    a mapping with every required key. Otherwise None."""
    run_dir = Path(run_dir)
    if runfolder.RunFolder(run_dir).claimed:
        return None
    if not all((run_dir / name).is_file() for name in files):
        return None
    summary = read_summary(run_dir)
    if summary is None or not all(k in summary for k in keys):
        return None
    return summary


def _completion_rule(run_fn) -> tuple[tuple, tuple]:
    fn = run_fn
    if isinstance(run_fn, str):
        try:
            fn = _resolve_ref(run_fn)
        except Exception:
            fn = None
    files = tuple(getattr(fn, "run_files", DEFAULT_RUN_FILES))
    keys = tuple(getattr(fn, "summary_keys", DEFAULT_SUMMARY_KEYS))
    return (files if runfolder.SUMMARY in files else files + (runfolder.SUMMARY,)), keys


def run_isolated(task: dict, run_fn_ref: str, timeout_s: float, cancel: threading.Event | None = None) -> dict:
    """Run one task in a fresh Python process and wait for it.

    Returns ``{"run_id", "status", "error", "wall_s"}``; never raises for a
    run's own failure: an exception, a timeout (the process is killed) and a
    dying process all come back as ``status == "failed"`` with the reason.
    Also runs on Dask workers, so it uses only ``task``'s paths.
    """
    run_dir, log_path = Path(task["run_dir"]), Path(task["log"])
    result_path = log_path.with_suffix(".result.json")
    log_path.parent.mkdir(parents=True, exist_ok=True)
    for stale in (result_path,):
        stale.unlink(missing_ok=True)
    payload = dict(task, run_fn=run_fn_ref, result=str(result_path))
    env = dict(os.environ)
    env.update(BLAS_ENV)
    env[PARENT_ENV] = str(os.getpid())  # the run's process dies with this one
    env.setdefault("MPLBACKEND", "Agg")
    env["PYTHONPATH"] = os.pathsep.join(
        [str(PACKAGE_PARENT)] + ([env["PYTHONPATH"]] if env.get("PYTHONPATH") else []))
    t0 = time.monotonic()
    with open(log_path, "wb") as log:
        proc = subprocess.Popen(
            [sys.executable, "-c", "import sys; from harness.sweep.execute import _child_main; sys.exit(_child_main())"],
            stdin=subprocess.PIPE, stdout=log, stderr=subprocess.STDOUT, env=env, cwd=str(run_dir.parent),
            process_group=0,  # its own group: a terminal's Ctrl-C reaches the sweep, which stops it
        )
        try:
            proc.stdin.write(json.dumps(payload).encode())
            proc.stdin.close()
        except BrokenPipeError:  # the process died at start-up; its exit code says why
            pass
        deadline = t0 + timeout_s
        reason = None
        while True:
            step = max(0.0, deadline - time.monotonic())
            if cancel is not None:
                step = min(step, 0.2)
            try:
                proc.wait(timeout=step)
                break
            except subprocess.TimeoutExpired:
                if cancel is not None and cancel.is_set():
                    reason = _CANCELLED
                elif time.monotonic() >= deadline:
                    reason = f"timeout: no result after {timeout_s:g} s (worker killed)"
                if reason:
                    proc.kill()
                    proc.wait()
                    break
    wall_s = time.monotonic() - t0
    out = {"run_id": task["run_id"], "status": FAILED, "error": "", "wall_s": wall_s}
    if reason == _CANCELLED:
        out.update(status=_CANCELLED, error="interrupted")
        return out
    if reason:
        out["error"] = reason
        return out
    try:
        child = json.loads(result_path.read_text())
        result_path.unlink(missing_ok=True)
    except (OSError, ValueError):
        child = None
    if child is None:
        rc = proc.returncode
        if rc < 0:
            try:
                what = f"worker killed by signal {signal.Signals(-rc).name}"
            except ValueError:
                what = f"worker killed by signal {-rc}"
        else:
            what = f"worker died (exit code {rc}) without a result"
        tail = _log_tail(log_path)
        out["error"] = what + (f"; last output: {tail}" if tail else "")
        return out
    out.update(status=child["status"], error=child.get("error", ""), wall_s=child.get("wall_s", wall_s))
    if out["status"] == OK and read_summary(run_dir) is None:
        out.update(status=FAILED, error="run finished without writing a readable summary.json")
    return out


def _log_tail(path: Path, limit: int = 300) -> str:
    try:
        lines = [ln.strip() for ln in path.read_text(errors="replace").splitlines() if ln.strip()]
    except OSError:
        return ""
    return lines[-1][:limit] if lines else ""


#: environment variable naming the sweep process a run's process must die with
PARENT_ENV = "HARNESS_SWEEP_PARENT_PID"


def die_with_parent(parent_pid: int | None = None) -> None:
    """Make this process die when the process that started it does.

    On Linux ``prctl(PR_SET_PDEATHSIG, SIGKILL)``; everywhere a daemon thread
    that polls ``os.getppid()`` every 0.5 s (a re-parented process has another
    parent). A parent already gone when this runs ends the process at once.
    """
    if parent_pid is None:
        try:
            parent_pid = int(os.environ.get(PARENT_ENV, "0"))
        except ValueError:
            parent_pid = 0
    if not parent_pid:
        return
    if sys.platform.startswith("linux"):
        try:
            import ctypes

            PR_SET_PDEATHSIG = 1
            ctypes.CDLL(None, use_errno=True).prctl(PR_SET_PDEATHSIG, int(signal.SIGKILL), 0, 0, 0)
        except (OSError, AttributeError):
            pass
    if os.getppid() != parent_pid:
        os._exit(137)

    def watch():
        while True:
            time.sleep(0.5)
            if os.getppid() != parent_pid:
                os._exit(137)

    threading.Thread(target=watch, name="die-with-parent", daemon=True).start()


def _child_main() -> int:
    """Entry point of a run's process: the task arrives as JSON on stdin."""
    die_with_parent()
    # Ctrl-C reaches the whole process group; the sweep decides what stops.
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    task = json.loads(sys.stdin.buffer.read())
    for entry in reversed(task.get("sys_path", [])):
        if entry not in sys.path:
            sys.path.insert(0, entry)
    t0 = time.perf_counter()
    try:
        run_fn = _resolve_ref(task["run_fn"])
        run_fn(task)
        result = {"status": OK, "error": ""}
    except BaseException as exc:  # a run's failure is data, not a crash of the sweep
        traceback.print_exc()
        text = " ".join(str(exc).split())
        result = {"status": FAILED, "error": f"{type(exc).__name__}: {text}" if text else type(exc).__name__}
    result["wall_s"] = time.perf_counter() - t0
    sys.stdout.flush()
    sys.stderr.flush()
    storage.write_text_atomic(Path(task["result"]), json.dumps(result))
    return 0


# ------------------------------------------------------------ summary.csv rows


#: summary.json keys that are records, not metrics (kept out of summary.csv)
NOT_METRICS = ("events", "provenance")


def flatten_metrics(summary: dict, prefix: str = "") -> dict:
    """Scalar metrics of a summary, nested dicts flattened with '.' (lists skipped)."""
    out = {}
    for key, value in summary.items():
        path = f"{prefix}{key}"
        if not prefix and key in NOT_METRICS:
            continue
        if isinstance(value, dict):
            out.update(flatten_metrics(value, path + "."))
        elif not isinstance(value, list):
            out[path] = value
    return out


def is_timing_column(name: str) -> bool:
    """Columns that depend on the machine's speed, not the run (wall_s,
    frame_ms_*, stage_ms.*): leave them out of reproducibility checks."""
    from harness.flight.runner import TIMING_KEYS

    return any(name == k or name.startswith(k + ".") for k in TIMING_KEYS)


def _row(point: SweepPoint, result: dict, summary: dict | None) -> dict:
    row = {"run_id": point.run_id}
    row.update({k: v for k, v in point.overrides.items() if k != "seed"})
    row["seed"] = point.seed
    row["outcome"] = (summary or {}).get("outcome", "")
    metrics = flatten_metrics(summary or {})
    for key in ("outcome", "seed", "wall_s"):
        metrics.pop(key, None)
    row["_metrics"] = metrics
    wall = (summary or {}).get("wall_s")
    # the runner's own measurement when there is one: the same for fresh and resumed runs
    row["wall_s"] = wall if isinstance(wall, (int, float)) and not isinstance(wall, bool) else result.get("wall_s")
    row["status"] = result["status"]
    row["error"] = result.get("error", "")
    return row




def write_summary_csv(path: Path, plan: SweepPlan, rows: dict) -> list[dict]:
    """Write the finished runs' rows in point order; returns them (flat).

    Every key some point sets (grid, points, samples) is a column holding the
    value each run ran with, defaults included (a point that does not set
    ``start.distance_m`` shows the base's 250, not a blank); a sampled sweep
    also gets a ``sample`` column (the drawn sample's index)."""
    axis_cols = plan.axis_keys
    by_id = {p.run_id: p for p in plan.points}
    ordered = [rows[p.run_id] for p in plan.points if p.run_id in rows]
    lead = list(LEAD_COLUMNS) + axis_cols + (["sample"] if plan.samples else [])
    metric_cols = sorted({k for r in ordered for k in r["_metrics"]} - set(lead) - {"seed", "outcome", "status",
                                                                                    "error", "wall_s"})
    columns = lead + ["seed", "outcome"] + metric_cols + list(TAIL_COLUMNS)
    flat = []
    for r in ordered:
        p = by_id[r["run_id"]]
        f = {k: v for k, v in r.items() if k != "_metrics"}
        for k in axis_cols:
            f[k] = axis_value(p, k)
        if plan.samples:
            f["sample"] = p.sample
        for k, v in r["_metrics"].items():
            f.setdefault(k, v)
        flat.append(f)
    storage.write_csv_atomic(path, flat, columns)
    return flat


# ------------------------------------------------------------------- progress


class SweepProgress:
    """A tqdm bar on stderr: runs finished of the plan, failed and running as its postfix."""

    def __init__(self, name: str, total: int, skipped: int, enabled: bool, slots: int = 1, stream=None):
        stream = stream if stream is not None else sys.stderr
        self.total, self.slots = total, slots
        self.done, self.failed, self.running = skipped, 0, 0
        self._bar = self._lines = None
        if enabled and is_terminal(stream):
            from tqdm import tqdm

            self._bar = tqdm(total=total, initial=skipped, desc=f"sweep {name}", unit="run", file=stream,
                             mininterval=1.0, dynamic_ncols=True)
        elif enabled:
            self._lines = LogLines(f"sweep {name}", total, "runs", stream)
            self._lines.n = skipped
        self._postfix()

    def _counts(self) -> str:
        n = self.done + self.failed
        return f"{self.failed} failed, {min(self.running, self.slots, self.total - n)} running"

    def _postfix(self) -> None:
        if self._bar is not None:
            self._bar.set_postfix_str(self._counts(), refresh=False)

    def finished(self, status: str):
        if status == FAILED:
            self.failed += 1
        else:
            self.done += 1
        self._postfix()
        if self._bar is not None:
            self._bar.update(1)
        elif self._lines is not None:
            self._lines.update_to(self.done + self.failed, self._counts())

    def show(self, force: bool = False):
        self._postfix()
        if force and self._bar is not None:
            self._bar.refresh()

    def close(self):
        if self._bar is not None:
            self._bar.close()
        elif self._lines is not None:
            self._lines.close(f"{self.done} done, {self.failed} failed")


# ------------------------------------------------------------------ executors


class _Interrupt:
    """Ctrl-C while runs are in flight, noted by a SIGINT handler and acted on by the loop.

    A KeyboardInterrupt raised at an arbitrary bytecode of the main thread can land inside
    ``concurrent.futures.wait`` after it acquired some futures' locks and before it released
    them; a worker finishing one of those futures then blocks for ever, and so does the
    executor's shutdown (a sweep that never exits on Ctrl-C). The handler only sets a flag (no
    lock: it runs between the main thread's bytecodes), and the loop raises KeyboardInterrupt
    at a point where it holds nothing. Outside the main thread (no handler can be installed
    there) the default behaviour stays.
    """

    def __init__(self):
        self.hit = False
        self._old = None

    def __enter__(self):
        if threading.current_thread() is threading.main_thread():
            self._old = signal.signal(signal.SIGINT, self._handler)
        return self

    def _handler(self, signum, frame):
        self.hit = True

    def __exit__(self, *exc):
        if self._old is not None:
            signal.signal(signal.SIGINT, self._old)
        return False


def _run_local(tasks, ref, timeout_s, workers, on_result, on_start, bar):
    cancel = threading.Event()

    def one(task):
        on_start(task)
        return run_isolated(task, ref, timeout_s, cancel)

    ex = cf.ThreadPoolExecutor(max_workers=workers, thread_name_prefix="sweep-run")
    futures = [ex.submit(one, t) for t in tasks]
    try:
        with _Interrupt() as interrupt:
            pending = set(futures)
            while pending:
                done, pending = cf.wait(pending, timeout=0.2, return_when=cf.FIRST_COMPLETED)
                # report in submission order among those done together, for tidy logs
                for fut in sorted(done, key=futures.index):
                    on_result(fut.result())
                bar.show()
                if interrupt.hit:
                    raise KeyboardInterrupt
    except BaseException:
        cancel.set()  # kills the running processes within 0.2 s
        for fut in futures:
            fut.cancel()
        raise
    finally:
        ex.shutdown(wait=True, cancel_futures=True)


def _run_dask(tasks, ref, timeout_s, address, on_result, bar):
    client = _connect_dask(address) if isinstance(address, str) else address
    from distributed import as_completed
    futures, run_ids = [], {}
    try:
        token = hashlib.sha256(f"{time.time_ns()}-{os.getpid()}".encode()).hexdigest()[:8]
        for t in tasks:
            # runs are isolated in their own process on the worker, so a dying
            # run never kills a Dask worker and Dask has nothing to retry
            fut = client.submit(run_isolated, t, ref, timeout_s, key=f"sweep-{t['run_id']}-{token}",
                                pure=False, retries=0)
            futures.append(fut)
            run_ids[fut.key] = t["run_id"]
        bar.slots = bar.running = max(1, sum(client.nthreads().values()))
        for fut in as_completed(futures):
            try:
                res = fut.result()
            except Exception as exc:  # the Dask worker itself failed
                res = {"run_id": run_ids[fut.key], "status": FAILED,
                       "error": f"dask: {type(exc).__name__}: {exc}", "wall_s": None}
            on_result(res)
            bar.show()
    except BaseException:
        if futures:
            client.cancel(futures)
        raise
    finally:
        if isinstance(address, str):  # a client passed in is closed by whoever made it
            client.close()


# ---------------------------------------------------------------------- sweep


@dataclass
class SweepResult:
    out_dir: Path
    rows: list[dict]
    n_ok: int
    n_failed: int
    n_resumed: int
    elapsed_s: float
    figures: list[Path] = field(default_factory=list)
    warnings: list[str] = field(default_factory=list)

    @property
    def table(self):
        """The sweep's summary.csv as a pandas DataFrame (one row per run)."""
        import pandas as pd

        return pd.read_csv(self.out_dir / "summary.csv")

    @property
    def runs_per_min(self) -> float:
        ran = self.n_ok + self.n_failed - self.n_resumed
        return 60.0 * ran / self.elapsed_s if self.elapsed_s > 0 else float("nan")


def sweep(plan, out_dir, *, workers: int = 1, resume: bool = False, timeout_s: float = DEFAULT_TIMEOUT_S,
          dask_address: str | None = None, progress: bool = True, run_fn=execute_run,
          run_figures: bool = False, heatmap_axes: tuple[str, str, str] | None = None,
          formats=()) -> SweepResult:
    """Run a sweep into ``out_dir``.

    Parameters
    ----------
    plan : SweepPlan or path
        A planned sweep (:func:`plan_sweep`) or a sweep file.
    out_dir : path
        The sweep folder; must be empty or absent unless ``resume``.
    workers : int
        Runs at a time on this machine (ignored with ``dask_address``).
    resume : bool
        Keep runs whose summary.json is readable; delete and redo the rest.
    timeout_s : float
        A run still going after this long is killed and recorded as failed.
    dask_address : str, optional
        Submit the runs to this Dask distributed scheduler instead (the sweep
        folder must be on a filesystem the workers share).
    run_fn : callable or ``"module:function"``
        What a run's process calls with the task mapping; a top-level function
        (each run imports it afresh). It must write ``task["run_dir"]``, with
        ``summary.json`` last.
    run_figures : bool
        Also draw each run's own figures (slow; off for sweeps).
    heatmap_axes : (x_key, y_key, panel_key), optional
        Default: :func:`choose_heatmap_axes`.
    formats : iterable of ``"pdf"``, ``"svg"``
        Also write every figure in these vector formats (PNG always).
    """
    if not isinstance(plan, SweepPlan):
        plan = plan_sweep(plan)
    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
        raise ScenarioError(f"--workers: expected an integer >= 1, got {workers!r}")
    if not (isinstance(timeout_s, (int, float)) and math.isfinite(timeout_s) and timeout_s > 0):
        raise ScenarioError(f"--timeout: expected a number of seconds > 0, got {timeout_s!r}")
    formats = check_formats(formats)
    ref = function_ref(run_fn)
    out_dir = _check_sweep_dir(out_dir, resume)
    # connect first: an unreachable scheduler leaves no half-made sweep folder
    client = _connect_dask(dask_address) if dask_address is not None else None
    try:
        out_dir = storage.make_output_dir(out_dir, "sweep folder")
        folder_lock = storage.SweepLock(out_dir).acquire()
    except BaseException:
        if client is not None:
            client.close()
        raise
    try:
        if not resume and [n for n in os.listdir(out_dir) if n != storage.SWEEP_LOCK_NAME]:
            raise FileExistsError(_not_empty_message(out_dir))
        return _sweep_locked(plan, out_dir, workers, resume, timeout_s, client, progress, run_fn, ref,
                             run_figures, heatmap_axes, tuple(formats))
    finally:
        folder_lock.release()
        if client is not None:
            client.close()


#: figure formats: PNG always, these on request (``--format``)
FIGURE_FORMATS = ("png", "pdf", "svg")


def check_formats(formats) -> tuple[str, ...]:
    """``--format`` values (``pdf``, ``svg``, ``png``; a comma list or a list of them) as a tuple."""
    if isinstance(formats, str):
        formats = [formats]
    out: list[str] = []
    for item in formats or ():
        for f in str(item).split(","):
            f = f.strip().lower()
            if f not in FIGURE_FORMATS:
                raise ScenarioError(f"--format: {f!r} is not a figure format (expected {', '.join(FIGURE_FORMATS)})")
            if f != "png" and f not in out:
                out.append(f)
    return tuple(out)


def _not_empty_message(out_dir: Path) -> str:
    return f"sweep folder {short_path(out_dir)} exists and is not empty; use --resume to continue it or another --out"


def _check_sweep_dir(out_dir, resume: bool) -> Path:
    """The sweep folder, resolved and checked before anything is created."""
    from harness.errors import OutputPathError

    text = str(out_dir)
    if not text.strip():
        raise OutputPathError("--out: empty path (give a folder)")
    try:
        out_dir = Path(out_dir).resolve()
    except (RuntimeError, OSError, ValueError):
        raise OutputPathError(f"--out {short_path(text)}: not a usable folder path (a symbolic link loop?)") from None
    try:
        storage.check_output_dir(out_dir)
    except FileExistsError:
        if not resume:
            raise FileExistsError(_not_empty_message(out_dir)) from None
    return out_dir


def _connect_dask(address):
    """A Dask client for ``address``, or one line saying why there is none
    (:class:`ScenarioError`, exit 2, for a malformed or unreachable address)."""
    try:
        from distributed import Client
    except ImportError as exc:
        raise HarnessError(
            "--dask needs the optional cluster extra: pip install -e '.[cluster]' "
            f"(dask[distributed]); import failed: {exc}"
        ) from None
    import re
    import socket

    shown = short_path(address, 80) if isinstance(address, str) else type(address).__name__
    m = re.fullmatch(r"(?:(tcp|tls)://)?\[?([A-Za-z0-9_.:-]+?)\]?:(\d{1,5})/?", address) if isinstance(address, str) else None
    if m is None or not 0 < int(m.group(3)) < 65536:
        raise ScenarioError(f"--dask {shown}: not a scheduler address (expected tcp://HOST:PORT)")
    host, port = m.group(2), int(m.group(3))
    try:
        socket.create_connection((host, port), timeout=5).close()
    except (OSError, UnicodeError) as exc:
        what = getattr(exc, "strerror", None) or type(exc).__name__
        raise ScenarioError(f"--dask {shown}: cannot connect to the scheduler ({what})") from None
    try:
        return Client(address, timeout=10)
    except Exception as exc:
        text = " ".join(str(exc).split())[:120]
        raise ScenarioError(f"--dask {shown}: cannot connect to the scheduler ({type(exc).__name__}: {text})") from None


def _sweep_locked(plan, out_dir, workers, resume, timeout_s, dask_address, progress, run_fn, ref,
                  run_figures, heatmap_axes, formats=()) -> SweepResult:
    """The sweep, in its folder, holding the folder's lock (``dask_address`` is a client or None)."""
    complete_files, complete_keys = _completion_rule(run_fn)
    runs_dir, logs_dir = out_dir / "runs", out_dir / "logs"
    runs_dir.mkdir(parents=True, exist_ok=True)
    logs_dir.mkdir(parents=True, exist_ok=True)
    if resume:  # a killed write's leftovers
        storage.remove_stale_temporaries(out_dir)
        storage.remove_stale_temporaries(logs_dir)
    storage.write_text_atomic(out_dir / "sweep.yaml", plan.text)

    rows: dict[str, dict] = {}
    by_id = {p.run_id: p for p in plan.points}
    tasks = []
    for p in plan.points:
        run_dir = runs_dir / p.run_id
        summary = run_is_complete(run_dir, complete_files, complete_keys) if resume else None
        if summary is not None:
            storage.remove_stale_temporaries(run_dir)
            rows[p.run_id] = _row(p, {"status": OK, "error": "", "wall_s": None}, summary)
            continue
        if run_dir.is_symlink() or run_dir.is_file():
            run_dir.unlink()
        elif run_dir.exists():  # half-written by an interrupted or failed run
            shutil.rmtree(run_dir)
        tasks.append({
            "run_id": p.run_id, "run_dir": str(run_dir), "log": str(logs_dir / f"{p.run_id}.log"),
            "scenario": p.data, "scenario_dir": str(plan.scenario_dir), "figures": bool(run_figures),
            # so the run's process can import run functions the way this one does
            "sys_path": [os.path.abspath(s) if s else os.getcwd() for s in sys.path],
        })
    n_resumed = len(rows)
    summary_csv = out_dir / "summary.csv"
    write_summary_csv(summary_csv, plan, rows)
    bar = SweepProgress(plan.name, len(plan.points), n_resumed, progress, slots=workers)
    lock = threading.Lock()

    def on_start(task):
        with lock:
            bar.running += 1

    def on_result(res):
        if res["status"] == _CANCELLED:
            return
        p = by_id[res["run_id"]]
        summary = read_summary(runs_dir / p.run_id) if res["status"] == OK else None
        rows[p.run_id] = _row(p, res, summary)
        write_summary_csv(summary_csv, plan, rows)
        if dask_address is None:  # with Dask, "running" is the cluster's thread count (a client here)
            with lock:
                bar.running = max(0, bar.running - 1)
        bar.finished(res["status"])

    t0 = time.monotonic()
    bar.show(force=True)
    try:
        if tasks:
            if dask_address is not None:
                _run_dask(tasks, ref, timeout_s, dask_address, on_result, bar)
            else:
                _run_local(tasks, ref, timeout_s, min(workers, len(tasks)), on_result, on_start, bar)
    finally:
        bar.close()
    elapsed = time.monotonic() - t0
    flat = write_summary_csv(summary_csv, plan, rows)
    n_failed = sum(1 for r in flat if r["status"] == FAILED)
    result = SweepResult(out_dir, flat, len(flat) - n_failed, n_failed, n_resumed, elapsed)
    try:
        from harness.sweep.figures import write_figures, write_report

        result.figures = write_figures(plan, flat, out_dir, heatmap_axes, formats)
    except Exception as exc:  # figures must never lose a sweep's data
        result.warnings.append(f"figures failed: {type(exc).__name__}: {exc}")
    try:
        write_report(plan, flat, out_dir, heatmap_axes, result=result)
    except Exception as exc:
        result.warnings.append(f"report failed: {type(exc).__name__}: {exc}")
    return result


def usable_cpus() -> int:
    """CPUs this process may run on (its affinity mask where there is one)."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except (AttributeError, OSError):
        return max(1, os.cpu_count() or 1)


def cap_workers(workers, cores_per_run: int = 1) -> int:
    """``--workers`` whose runs would need more than the usable CPUs is capped to what they
    offer, with a warning on stderr (each run is a CPU-bound process of a few hundred MB
    keeping ``cores_per_run`` cores busy: one more for each worker, the estimator's on its own clock
    and the landing MPC's plan a frame ahead)."""
    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
        raise ScenarioError(f"--workers: expected an integer >= 1, got {workers!r}")
    cpus = usable_cpus()
    fits = max(1, cpus // max(1, int(cores_per_run)))
    if workers > fits:
        each = (f" at {cores_per_run} cores per run (the estimator's and the plan's workers)"
                if cores_per_run > 1 else "")
        print(f"warning: --workers {workers} is more than the {cpus} CPU(s) this machine offers{each}; "
              f"using {fits}", file=sys.stderr)
        return fits
    return workers


def cores_per_run(plan: SweepPlan) -> int:
    """The most cores any run of ``plan`` keeps busy (see ``Scenario.cores``)."""
    from harness.scenario.sections import run_cores

    return max((run_cores(_lookup(p.resolved, "estimator.latency_frames", 0),
                          _lookup(p.resolved, "controller.plan_latency_frames", 0)) for p in plan.points), default=1)


def default_sweep_dir(plan: SweepPlan) -> Path:
    """``results/sweeps/<name>/``; a plan with a ``set`` or ``where`` (the file's or the
    command line's) goes to ``results/sweeps/<name>--<hash of them>/``, so that an arm never
    resumes into the plain sweep's folder or another arm's."""
    if not (plan.set_overrides or plan.where):
        return Path("results") / "sweeps" / plan.name
    digest = hashlib.sha256(canonical_text({"set": plan.set_overrides, "where": plan.where}).encode()).hexdigest()
    return Path("results") / "sweeps" / f"{plan.name}--{digest[:8]}"


def run_sweep(args) -> int:
    """``harness sweep``: 0 when every run finished, 1 when some failed (their
    reasons are in summary.csv), 2 for bad input."""
    max_points = getattr(args, "max_points", None) or MAX_SWEEP_POINTS
    if isinstance(max_points, bool) or not isinstance(max_points, int) or max_points < 1:
        raise ScenarioError(f"--max-points: expected an integer >= 1, got {max_points!r}")
    if getattr(args, "out", None) is not None and not str(args.out).strip():
        raise ScenarioError("--out: empty path (give a folder)")
    extra_set, extra_where = getattr(args, "set", None) or (), getattr(args, "where", None) or ()
    plan = plan_sweep(args.file, max_points=max_points, set_texts=extra_set, where_texts=extra_where)
    out = Path(args.out) if getattr(args, "out", None) else default_sweep_dir(plan)
    timeout = args.timeout if getattr(args, "timeout", None) is not None else DEFAULT_TIMEOUT_S
    workers = cap_workers(args.workers, cores_per_run(plan))
    formats = check_formats(getattr(args, "format", None) or ())
    for w in plan.warnings:
        print(f"warning: {w}", file=sys.stderr)
    try:
        res = sweep(plan, out, workers=workers, resume=args.resume, timeout_s=timeout,
                    dask_address=getattr(args, "dask", None), progress=not args.quiet, formats=formats)
    except KeyboardInterrupt:
        print(f"sweep interrupted; finished runs are in {out / 'summary.csv'}; "
              "continue with --resume", file=sys.stderr)
        raise
    for w in res.warnings:
        print(f"warning: {w}", file=sys.stderr)
    print(f"sweep {plan.name}: {len(plan.points)} runs, {res.n_ok} ok ({res.n_resumed} resumed), "
          f"{res.n_failed} failed; {res.elapsed_s:.1f} s, {res.runs_per_min:.2f} runs/min")
    print(f"summary: {res.out_dir / 'summary.csv'}")
    print(f"report: {res.out_dir / 'report.md'}")
    if res.n_failed:
        print(f"error: {res.n_failed} run(s) failed (see the error column and logs/)", file=sys.stderr)
        return 1
    return 0


# --------------------------------------------------------------- figures, report
# drawn by harness.sweep.figures (imported here lazily: a run's
# process imports this module and must start without numpy or matplotlib)


def choose_heatmap_axes(plan: SweepPlan):
    """See :func:`harness.sweep.figures.choose_heatmap_axes`."""
    from harness.sweep.figures import choose_heatmap_axes as choose

    return choose(plan)


def write_heatmaps(plan: SweepPlan, rows: list[dict], out_dir: Path, x_key: str = DEFAULT_X_KEY,
                   y_key: str = DEFAULT_Y_KEY, panel_key: str = DEFAULT_PANEL_KEY, formats=()) -> list[Path]:
    """See :func:`harness.sweep.figures.write_heatmaps`."""
    from harness.sweep.figures import write_heatmaps as draw

    return draw(plan, rows, out_dir, x_key, y_key, panel_key, formats=formats)
