"""Entry point: ``python scripts/refly.py --help`` (the code is :mod:`harness.reports.refly`)."""

import sys

from harness.reports.refly import main

if __name__ == "__main__":
    sys.exit(main())
