"""Command line: ``harness validate|run|sweep|compare|list|keys``.

Exit codes: 0 done (whatever a run's outcome), 2 bad input (one line per
problem, no traceback), 1 internal error.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import os
import sys
import traceback
from pathlib import Path

from harness.errors import ConfigError, HarnessError, PluginError, ScenarioError, StorageError
from harness import registry

EXIT_OK, EXIT_INTERNAL, EXIT_INPUT = 0, 1, 2
#: the reader of stdout closed the pipe (128 + SIGPIPE)
EXIT_PIPE = 141


#: longest problem line printed (a last resort: values are shortened where they are named)
MAX_LINE_CHARS = 400
#: at most this many problem lines, then one line counting the rest
MAX_PROBLEM_LINES = 50


#: added to the error line of a run whose folder was left marked failed
FAILED_NOTE = "run folder marked failed; a rerun into it replaces it"


def _failed_note(exc: BaseException) -> str:
    return f" ({FAILED_NOTE})" if FAILED_NOTE in getattr(exc, "__notes__", ()) else ""


def _one_line(text: str, limit: int = MAX_LINE_CHARS) -> str:
    text = " ".join(str(text).split())
    return text if len(text) <= limit else text[: limit - 3] + "..."


def _print_problems(exc: ConfigError) -> None:
    problems = exc.problems or ["bad input"]
    for line in problems[:MAX_PROBLEM_LINES]:
        print(f"error: {_one_line(line)}", file=sys.stderr)
    if len(problems) > MAX_PROBLEM_LINES:
        print(f"error: ... and {len(problems) - MAX_PROBLEM_LINES} more problems", file=sys.stderr)


def _load(args):
    from harness.scenario.loader import load_scenario

    overrides = list(args.set or [])
    if getattr(args, "seed", None) is not None:
        overrides.append(f"seed={args.seed}")
    return load_scenario(args.file, overrides)


def cmd_validate(args) -> int:
    s = _load(args)
    print(f"{args.file}: ok (scenario {s.name!r}, plant {s.plant.kind}, estimator {s.estimator.kind})")
    plugins = registry.plugins_of(s)
    if plugins:
        # what running the file would import and run (its code runs with the user's rights)
        print("plug-ins (their code runs on `harness run`): "
              + ", ".join(f"{role} {kind}" for role, kind in plugins))
    return EXIT_OK


def cmd_run(args) -> int:
    from harness.flight.runner import default_run_dir, execute
    from harness.scenario.loader import scenario_path
    from harness.runfolder.storage import check_output_dir

    s = _load(args)
    out = check_output_dir(args.out if args.out is not None else default_run_dir(s))  # before any simulation
    try:
        result = execute(s, out, progress=not args.quiet, video=args.video, figures=not args.no_figures,
                         where=scenario_path(args.file).resolve().parent, realtime=args.realtime)
    except BaseException as exc:
        from harness.runfolder.storage import is_failed

        if is_failed(out):
            exc.add_note(FAILED_NOTE)
        raise
    _print_summary(result.summary, out)
    return EXIT_OK


def _fmt(v, unit=""):
    if v is None:
        return "n/a"
    if isinstance(v, float):
        return f"{v:.3f}{unit}"
    return f"{v}{unit}"


def _print_summary(summary: dict, out: Path) -> None:
    print(f"run folder: {out}")
    print(f"outcome: {summary['outcome']} ({summary.get('outcome_reason', '')})")
    print(
        f"glide-slope error rms {_fmt(summary.get('gs_error_rms_deg'), ' deg')}, "
        f"max {_fmt(summary.get('gs_error_max_deg'), ' deg')}; "
        f"height error at disengage {_fmt(summary.get('height_error_at_disengage_m'), ' m')}"
    )
    print(
        f"touchdown x {_fmt(summary.get('touchdown_x_m'), ' m')}, sink "
        f"{_fmt(summary.get('touchdown_sink_mps'), ' m/s')}, airspeed "
        f"{_fmt(summary.get('touchdown_airspeed_mps'), ' m/s')}"
    )
    print(
        f"frames {summary['frames']} (detected {summary.get('detected_frames')}), interval violations "
        f"{summary.get('interval_violations')}, solver failures {summary.get('solver_failures')}, "
        f"fallbacks {json.dumps(summary.get('fallbacks', {}))}"
    )
    if summary.get("param_error"):
        errs = ", ".join(f"{k} {100 * v:.1f}%" for k, v in summary["param_error"].items() if v is not None)
        print(f"final parameter error: {errs}")
    print(
        f"compute per frame p50 {_fmt(summary.get('frame_ms_p50'), ' ms')}, p99 "
        f"{_fmt(summary.get('frame_ms_p99'), ' ms')}; wall {_fmt(summary.get('wall_s'), ' s')}; "
        f"control path p99 / image p50 {_fmt(summary.get('control_path_ratio_p99'))}"
    )
    updates = summary.get("estimator_updates") or {}
    if updates.get("count") is not None:
        print(f"estimator updates: every {updates['period_frames']} frames, in effect {updates['latency_frames']} "
              f"later; {updates['count']} updates, {updates['late']} late, update p99 "
              f"{_fmt(updates.get('ms_p99'), ' ms')}")
    rt = summary.get("realtime")
    if rt:
        print(f"real time: {rt['deadline_misses']} of {rt['frames']} frames missed their "
              f"{rt['frame_period_ms']:.0f}-ms deadline (worst {rt['worst_late_ms']:.1f} ms late)")


def cmd_sweep(args) -> int:
    from harness.sweep.execute import run_sweep

    return run_sweep(args)


def cmd_compare(args) -> int:
    from harness.runfolder.figures import compare_runs

    from harness.runfolder.figures import load_run
    from harness.runfolder.folder import RunFolder

    if args.out is not None and not args.out.strip():
        raise ScenarioError("--out: empty path (give a folder)")
    for p in args.runs:
        RunFolder(p).check()  # one line for a folder that is no finished run
        try:
            load_run(Path(p))
        except ScenarioError as exc:
            raise ScenarioError(f"{p}: scenario.yaml: {exc.problems[0]}") from None
        except (ValueError, KeyError, StopIteration, OSError, IndexError) as exc:
            raise ScenarioError(f"{p}: cannot read the run ({type(exc).__name__})") from None
    if args.label is not None and len(args.label) != len(args.runs):
        raise ScenarioError(f"--label: {len(args.label)} labels for {len(args.runs)} runs (give one per run, in order)")
    out = compare_runs([Path(p) for p in args.runs], Path(args.out) if args.out else None, labels=args.label)
    print(f"comparison figures: {out}")
    return EXIT_OK


def cmd_list(args) -> int:
    from harness.resources import data_dir

    folder = data_dir("scenarios")
    print("scenarios:")
    for path in sorted(folder.glob("*.yaml")):
        print(f"  {path.stem}")
    print("sweeps:")
    for path in sorted((folder / "sweeps").glob("*.yaml")):
        print(f"  {path.stem}")
    print(f"(in {folder}; give a name or a path to validate, run and sweep)")
    return EXIT_OK


def cmd_keys(args) -> int:
    from harness.scenario.loader import key_reference, keys_markdown

    if args.markdown:
        sys.stdout.write(keys_markdown())
        return EXIT_OK
    for key, doc, unit, default, bounds in key_reference():
        extra = ", ".join(x for x in (f"[{unit}]" if unit else "", f"default {default}" if default else "",
                                      bounds) if x)
        print(f"{key}: {doc}" + (f" ({extra})" if extra else ""))
    return EXIT_OK


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="harness", description="Vision-only landing experiments.")
    sub = p.add_subparsers(dest="command", required=True)

    def scenario_args(sp):
        sp.add_argument("file", help="scenario YAML file, or a shipped scenario's name (harness list)")
        sp.add_argument("--set", action="append", metavar="KEY.PATH=VALUE",
                        help="override a scenario key (repeatable)")
        sp.add_argument("--seed", type=int, help="override the scenario's seed")
        no_plugins_arg(sp)

    def no_plugins_arg(sp):
        sp.add_argument("--no-plugins", action="store_true",
                        help="refuse every component that is not built in (for files you did not write: "
                             "a scenario that names a plug-in runs its code)")

    v = sub.add_parser("validate", help="check a scenario file")
    scenario_args(v)
    v.set_defaults(func=cmd_validate)

    r = sub.add_parser("run", help="fly one scenario and write a run folder")
    scenario_args(r)
    r.add_argument("--out", help="run folder (default results/<name>/<run-id>/)")
    r.add_argument("--video", action="store_true", help="also write camera.mp4")
    r.add_argument("--no-figures", action="store_true", help="skip the PNG figures")
    r.add_argument("--quiet", action="store_true", help="no progress bar")
    r.add_argument("--realtime", action="store_true",
                   help="pace the loop against the wall clock at the camera's fps and report deadline misses "
                        "and late estimator updates (the results are the same)")
    r.set_defaults(func=cmd_run)

    sw = sub.add_parser("sweep", help="run a batch of scenarios")
    sw.add_argument("file", help="sweep YAML file")
    sw.add_argument("--workers", type=int, default=1,
                    help="runs at a time (default 1; capped, with a warning, at the CPUs this machine offers)")
    sw.add_argument("--max-points", type=int, default=None, metavar="N",
                    help="refuse a sweep of more than N points, counted before any is built (default 10000)")
    sw.add_argument("--set", action="append", metavar="KEY.PATH=VALUE",
                    help="every point also takes this override, outside its identity: the same points, seeds "
                         "and run ids as without it (the file's set section; repeatable)")
    sw.add_argument("--where", action="append", metavar="KEY.PATH=VALUE",
                    help="fly only the points whose resolved value of the key is VALUE (a YAML list: any of "
                         "them; the file's where section; repeatable)")
    sw.add_argument("--out", help="sweep folder (default results/sweeps/<name>/; with a set or where, "
                                  "results/sweeps/<name>--<8 hex digits of them>/)")
    sw.add_argument("--resume", action="store_true", help="skip completed runs, redo incomplete ones")
    sw.add_argument("--dask", metavar="ADDRESS", help="submit runs to a Dask distributed scheduler")
    sw.add_argument("--timeout", type=float, default=None, help="per-run timeout [s]")
    sw.add_argument("--format", action="append", metavar="pdf|svg",
                    help="also write every figure as a vector file (repeatable or comma-separated; PNG always)")
    sw.add_argument("--quiet", action="store_true")
    no_plugins_arg(sw)
    sw.set_defaults(func=cmd_sweep)

    c = sub.add_parser("compare", help="draw several runs in one figure set")
    c.add_argument("runs", nargs="+", help="run folders")
    c.add_argument("--out", help="output folder (default: beside the first run)")
    c.add_argument("--label", action="append", metavar="TEXT",
                   help="the legend's name of each run, in order (repeat once per run)")
    c.set_defaults(func=cmd_compare)

    ls = sub.add_parser("list", help="the shipped scenarios and sweeps")
    ls.set_defaults(func=cmd_list)

    k = sub.add_parser("keys", help="every scenario key with its unit, default and bounds")
    k.add_argument("--markdown", action="store_true", help="as the README's table")
    k.set_defaults(func=cmd_keys)
    return p


def main(argv=None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        with registry.no_plugins() if getattr(args, "no_plugins", False) else contextlib.nullcontext():
            code = args.func(args)
        sys.stdout.flush()          # a closed pipe surfaces here, not at exit
        return code
    except ConfigError as exc:
        _print_problems(exc)
        return EXIT_INPUT
    except PluginError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return EXIT_INPUT
    except FileExistsError as exc:
        print(f"error: {_one_line(str(exc))}", file=sys.stderr)
        return EXIT_INPUT
    except StorageError as exc:
        # an environment failure (disk full, I/O error): one line naming the path
        print(f"error: {_one_line(str(exc))}{_failed_note(exc)}", file=sys.stderr)
        return EXIT_INTERNAL
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:
        # the reader of stdout went away (`harness run ... | head`); what was
        # written to disk stays. 128 + SIGPIPE, as a shell reports it, and no
        # traceback; stdout goes to devnull so that exiting does not raise again
        try:
            devnull = os.open(os.devnull, os.O_WRONLY)
            os.dup2(devnull, sys.stdout.fileno())
        except (OSError, ValueError):
            pass                     # stdout is no file descriptor (captured): nothing to redirect
        print("output pipe closed", file=sys.stderr)
        return EXIT_PIPE
    except HarnessError as exc:
        # raised on purpose (a plant or environment failure): one line, no traceback
        print(f"error: {_one_line(str(exc))}{_failed_note(exc)}", file=sys.stderr)
        return EXIT_INTERNAL
    except Exception as exc:
        culprit = registry.plugin_in_traceback(exc.__traceback__)
        if culprit is not None:
            # the plug-in's code raised: its own traceback, and one line naming it
            kind, function, frames = culprit
            print("Traceback (the plug-in's part):", file=sys.stderr)
            print("".join(traceback.format_list(frames)).rstrip(), file=sys.stderr)
            print(f"error: plug-in {kind!r} raised {type(exc).__name__} in {function}: "
                  f"{_one_line(str(exc))}{_failed_note(exc)}", file=sys.stderr)
            return EXIT_INTERNAL
        traceback.print_exc()
        print(f"internal error (the traceback above is a bug in the harness){_failed_note(exc)}", file=sys.stderr)
        return EXIT_INTERNAL


if __name__ == "__main__":
    sys.exit(main())
