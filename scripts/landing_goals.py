"""Entry point: ``python scripts/landing_goals.py --help`` (the code is :mod:`harness.reports.landing_goals`)."""

import sys

from harness.reports.landing_goals import main  # noqa: E402

if __name__ == "__main__":
    sys.exit(main())
