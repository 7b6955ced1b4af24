"""Entry point: ``python scripts/bench_estimator.py --help`` (the code is :mod:`research.bench_estimator`)."""

import os
import sys

for var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(var, "1")  # one BLAS thread: timings and sweeps per core

from pathlib import Path  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))  # research/ sits beside harness/, outside the wheel

from research.bench_estimator import main  # noqa: E402

if __name__ == "__main__":
    sys.exit(main())
