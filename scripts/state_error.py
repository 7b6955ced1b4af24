"""Entry point: ``python scripts/state_error.py --help`` (the code is :mod:`harness.reports.state_error`)."""

import sys

from harness.reports.state_error import main

if __name__ == "__main__":
    sys.exit(main())
