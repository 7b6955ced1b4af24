"""Hand-picked one-line mutations that a review found surviving mutation testing,
applied outside mutmut's runner one at a time to the working tree, each followed
by the tests meant to kill it.

mutmut (make mutate) samples its own mutants; this script checks the specific
ones the review found surviving: every line must say KILLED. The source file
is restored after each mutation (also on Ctrl-C).

Usage: python scripts/targeted_mutations.py [NAME ...]
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent

E = "harness/estimation/estimator.py"
#: name -> (file, original text, mutated text, tests)
MUTATIONS = {
    "a-step guard removed": (E, "        if f_new > f_old:\n            # least_squares", "        if False:\n            # least_squares",
                             ["tests/unit/estimation/test_estimator_guards.py"]),
    "Y-step guard removed": (E, "        if self._full_cost(a, Y_new) > self._full_cost(a, Y_old):", "        if False:",
                             ["tests/unit/estimation/test_estimator_guards.py"]),
    "windowed a-step guard removed": (E, "        if not f_new <= f_old:", "        if False:",
                                      ["tests/unit/estimation/test_estimator_guards.py"]),
    "Y-block guard removed": (E, "        if float(np.sum(res1 * res1)) > f_y:", "        if False:",
                              ["tests/unit/estimation/test_estimator_guards.py"]),
    "Gauss-Newton accepts any step": (E, "            if f_new < f:\n                accepted = True",
                                      "            if True:\n                accepted = True",
                                      ["tests/unit/estimation/test_estimator_guards.py"]),
    "unit weights instead of interval weights": (
        E, "self._weights = np.where(width > 0, width, 1.0)", "self._weights = np.ones(3)",
        ["tests/unit/estimation/test_estimator_guards.py"]),
    "estimator.initial ignored": (E, "        if self.cfg.initial is not None:", "        if False:",
                                  ["tests/unit/estimation/test_estimator_guards.py"]),
    "y1 widened by 50 mrad": ("harness/vision/measurement.py", "            y1_hi=y1_hi + _PAD,",
                              "            y1_hi=y1_hi + _PAD + 0.05,", ["tests/unit/vision/test_interval_widths.py"]),
    "theta (y2) widened by 20 mrad": ("harness/vision/measurement.py", "            y2_hi=th_hi + _PAD,",
                                      "            y2_hi=th_hi + _PAD + 0.02,", ["tests/unit/vision/test_interval_widths.py"]),
    "theta (timeseries) widened by 20 mrad": ("harness/vision/measurement.py", "            theta_hi=th_hi + _PAD,",
                                              "            theta_hi=th_hi + _PAD + 0.02,",
                                              ["tests/unit/vision/test_interval_widths.py"]),
    "theta widened by 20 % of its width": (
        "harness/vision/measurement.py", "            y2_hi=th_hi + _PAD,",
        "            y2_hi=th_hi + _PAD + 0.2 * (th_hi - th_lo),", ["tests/unit/vision/test_interval_widths.py"]),
    "salt filter off": ("harness/vision/detector.py", "        if tol.salt_filter:", "        if False:",
                        ["tests/unit/vision/test_detector_faults.py"]),
    "level classification off": ("harness/vision/detector.py", "        if tol.level_classification:",
                                 "        if False:", ["tests/unit/vision/test_detector_faults.py"]),
    "yaw margin dropped": ("harness/vision/reference_point.py", "        margin = yaw_margin + _FP_MARGIN",
                           "        margin = 0.0 * yaw_margin + _FP_MARGIN", ["tests/unit/vision/test_reference_point_yaw.py"]),
    "Clarabel finite-input check dropped": (
        "harness/control/qp.py", "        problem = _finite(name, arr)\n        if problem:\n            return _failure",
        "        problem = _finite(name, arr)\n        if False:\n            return _failure",
        ["tests/unit/control/test_qp_inputs.py"]),
    "atomic writer replaced by a plain write": (
        "harness/runfolder/storage.py",
        "    path = Path(path)\n    path.parent.mkdir(parents=True, exist_ok=True)\n    fd, tmp",
        "    path = Path(path)\n    path.parent.mkdir(parents=True, exist_ok=True)\n    return path.write_bytes(data)\n    fd, tmp",
        ["tests/unit/experiment/test_atomic_writes.py"]),
    "internal error exits 2": ("harness/cli.py", "        return EXIT_INTERNAL\n", "        return EXIT_INPUT\n",
                               ["tests/integration/test_exit_codes.py"]),
    "sweep with failed runs exits 0": ("harness/sweep/execute.py", "    if res.n_failed:\n        print(",
                                       "    if False:\n        print(", ["tests/integration/test_exit_codes.py"]),
    "run exits 2 on completion": ("harness/cli.py", "    _print_summary(summary, out)\n    return EXIT_OK",
                                  "    _print_summary(summary, out)\n    return EXIT_INPUT",
                                  ["tests/integration/test_exit_codes.py"]),
    "--seed ignored": ("harness/cli.py", '        overrides.append(f"seed={args.seed}")', "        pass",
                       ["tests/integration/test_exit_codes.py"]),
    "state_lag_frames ignored": ("harness/flight/runner.py", "        if lag == 0:\n            return paper",
                                 "        if True:\n            return paper", ["tests/integration/test_closed_loop_options.py"]),
    "weighting none ignored": (E, '        if self.cfg.weighting == "interval":', "        if True:",
                               ["tests/integration/test_closed_loop_options.py"]),
    # mutmut survivors of the sample (tests/MUTANTS.md) killed by tests added after the run
    "failed solve reports an objective (mutmut qp solve_qp_169)": (
        "harness/control/qp.py", '        ok,\n        float(sol.obj_val) if ok else float("nan"),',
        '        ok,\n        float(sol.obj_val) if ok or True else float("nan"),', ["tests/unit/control/test_qp_inputs.py"]),
    "windowed empty block mislabelled (mutmut estimator _y_block_145)": (
        E, '        if not np.any(free):\n            return "y:empty"\n        if not f_y > 0:',
        '        if not np.any(free):\n            return "Y:EMPTY"\n        if not f_y > 0:',
        ["tests/unit/estimation/test_estimator_details.py"]),
    "two-row theta bound shifted (mutmut measurement theta_from_rows_34, now theta_from_vanishing_row)": (
        "harness/vision/measurement.py", "        y_v = _iv((vv[0] - self.cy) / self.fy,",
        "        y_v = _iv((vv[0] + self.cy) / self.fy,", ["tests/unit/vision/test_measurement_details.py"]),
}


def main(argv=None):
    names = (argv if argv is not None else sys.argv[1:]) or list(MUTATIONS)
    results = []
    for name in names:
        path, old, new, tests = MUTATIONS[name]
        f = ROOT / path
        text = f.read_text()
        assert text.count(old) == 1, f"{name}: the original text is not unique in {path}"
        try:
            f.write_text(text.replace(old, new))
            proc = subprocess.run([sys.executable, "-m", "pytest", "-x", "-q", "-p", "no:cacheprovider", *tests],
                                  cwd=ROOT, capture_output=True, text=True)
        finally:
            f.write_text(text)
        verdict = "KILLED" if proc.returncode != 0 else "SURVIVED"
        results.append((name, verdict))
        print(f"{verdict:8s} {name}  ({' '.join(tests)})", flush=True)
    return 0 if all(v == "KILLED" for _, v in results) else 1


if __name__ == "__main__":
    sys.exit(main())
