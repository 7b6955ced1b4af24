"""Mutation testing on a deterministic sample of mutants, with kill rates per module.

mutmut 3 (configured in pyproject.toml, ``[tool.mutmut]``) generates every
mutant of the vision, estimation and control code (about 8,300) into
``./mutants``; all of them take hours on two cores. This script runs a fixed
sample: for each module given as ``MODULE:STEP``, every STEP-th mutant in name
order (STEP 1 = all of the module's mutants), then prints killed / total per
module. ``make mutate`` runs it with the sample of tests/MUTANTS.md;
``make mutate MUTATE_ARGS=--all`` runs every mutant.

Usage:
    python scripts/mutate_sample.py [--children N] [--fresh] [--all] [MODULE:STEP ...]
    python scripts/mutate_sample.py --report-only [MODULE:STEP ...]

``--fresh`` deletes ./mutants first (mutmut otherwise keeps earlier results
of mutants whose function and tests did not change).
"""

from __future__ import annotations

import argparse
import collections
import shutil
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
MUTMUT = str(Path(sys.executable).with_name("mutmut"))
#: the sample tests/MUTANTS.md reports
DEFAULT_SAMPLE = (
    "harness.vision.reference_point:1",
    "harness.control.qp:8",
    "harness.vision.measurement:24",
    "harness.estimation.estimator:25",
)


def module_of(name: str) -> str:
    """``harness.x.y.xǁClassǁmethod__mutmut_3`` or ``harness.x.y.x_func__mutmut_3`` -> ``harness.x.y``."""
    head = name.split("__mutmut_")[0]
    return head.rsplit(".", 1)[0]


def all_results() -> dict[str, str]:
    out = subprocess.run([MUTMUT, "results", "--all", "true"], cwd=ROOT, capture_output=True, text=True,
                         check=True).stdout
    res = {}
    for line in out.splitlines():
        line = line.strip()
        if "__mutmut_" in line and ": " in line:
            name, status = line.rsplit(": ", 1)
            res[name] = status
    return res


def sample(names, spec):
    chosen = []
    by_module = collections.defaultdict(list)
    for n in sorted(names):
        by_module[module_of(n)].append(n)
    for item in spec:
        module, _, step = item.partition(":")
        step = int(step or 1)
        chosen += by_module.get(module, [])[::step]
    return chosen


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("spec", nargs="*", default=list(DEFAULT_SAMPLE))
    ap.add_argument("--children", type=int, default=1)
    ap.add_argument("--fresh", action="store_true")
    ap.add_argument("--all", action="store_true", help="every mutant (hours)")
    ap.add_argument("--report-only", action="store_true")
    ap.add_argument("--unfinished", action="store_true",
                    help="run only the sampled mutants without a result yet (continue a stopped run)")
    ap.add_argument("--redo", nargs="+", default=(), metavar="STATUS",
                    help="run only the sampled mutants with these results (e.g. survived timeout) "
                         "again, e.g. after adding tests; give it after the MODULE:STEP specs (it takes "
                         "every word that follows)")
    args = ap.parse_args(argv)
    if args.fresh and (ROOT / "mutants").exists():
        shutil.rmtree(ROOT / "mutants")
    if not args.report_only:
        if args.all:
            subprocess.run([MUTMUT, "run", "--max-children", str(args.children)], cwd=ROOT, check=False)
        else:
            if not (ROOT / "mutants").exists():
                # generate the mutants and the test-to-function map, run nothing
                subprocess.run([MUTMUT, "run", "--max-children", str(args.children), "harness.__none__*"],
                               cwd=ROOT, check=False)
            results = all_results()
            names = sample(results, args.spec)
            if args.unfinished:
                names = [n for n in names if results[n] == "not checked"]
            if args.redo:
                names = [n for n in names if results[n] in args.redo]
            print(f"running {len(names)} sampled mutants", flush=True)
            subprocess.run([MUTMUT, "run", "--max-children", str(args.children), *names], cwd=ROOT, check=False)
    results = all_results()
    names = list(results) if args.all else sample(results, args.spec)
    per = collections.defaultdict(collections.Counter)
    for n in names:
        per[module_of(n)][results[n]] += 1
    print("| module | sampled | killed | survived | other | kill rate |")
    print("| --- | --- | --- | --- | --- | --- |")
    for module, c in sorted(per.items()):
        total = sum(c.values())
        other = total - c["killed"] - c["survived"]
        print(f"| {module} | {total} | {c['killed']} | {c['survived']} | {other} | "
              f"{100 * c['killed'] / total:.1f} % |")
    survivors = sorted(n for n in names if results[n] == "survived")
    (ROOT / "mutants").mkdir(exist_ok=True)
    (ROOT / "mutants" / "survivors.txt").write_text("\n".join(survivors) + "\n")
    print(f"survivors listed in mutants/survivors.txt ({len(survivors)})")


if __name__ == "__main__":
    main()
