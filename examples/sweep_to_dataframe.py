"""A sweep from Python into a pandas DataFrame: the shipped smoke sweep (wind x estimator), then
the outcome and the glide-slope error of each run, side by side.

Run: .venv/bin/python examples/sweep_to_dataframe.py [--out results/sweeps/smoke-example] [--workers 2]
"""

import argparse
import shutil

import harness

ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
ap.add_argument("--out", default="results/sweeps/smoke-example")
ap.add_argument("--workers", type=int, default=1)
args = ap.parse_args()

shutil.rmtree(args.out, ignore_errors=True)          # a sweep folder must be new (or --resume)
result = harness.run_sweep("smoke", args.out, workers=args.workers)
table = result.table
print(table[["run_id", "wind.headwind_mps", "estimator.kind", "outcome", "gs_error_rms_deg"]].to_string(index=False))
print(f"{result.n_ok} runs, {result.n_failed} failed, in {result.elapsed_s:.0f} s")
