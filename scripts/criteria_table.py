"""Entry point: ``python scripts/criteria_table.py --help`` (the code is :mod:`harness.reports.criteria_table`)."""

import sys

from harness.reports.criteria_table import main  # noqa: E402

if __name__ == "__main__":
    sys.exit(main())
