"""Entry point: ``python scripts/bench_vision.py --help`` (the code is :mod:`harness.reports.bench_vision`)."""

import sys

from harness.reports.bench_vision import main  # noqa: E402

if __name__ == "__main__":
    sys.exit(main())
