"""Entry point: ``python scripts/estimator_table.py --help`` (the code is :mod:`harness.reports.estimator_table`)."""

import sys

from harness.reports.estimator_table import main  # noqa: E402

if __name__ == "__main__":
    sys.exit(main())
