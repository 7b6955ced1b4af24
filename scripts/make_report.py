"""Entry point: ``python scripts/make_report.py --help`` (the code is :mod:`harness.reports.make_report`)."""

import sys

from harness.reports.make_report import main  # noqa: E402

if __name__ == "__main__":
    sys.exit(main())
