"""Entry point: ``python scripts/convergence.py --help`` (the code is :mod:`harness.reports.convergence`)."""

import sys

from harness.reports.convergence import main  # noqa: E402

if __name__ == "__main__":
    sys.exit(main())
