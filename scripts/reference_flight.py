"""Entry point: ``python scripts/reference_flight.py --help`` (the code is :mod:`harness.reports.reference_flight`)."""

import sys

from harness.reports.reference_flight import main

if __name__ == "__main__":
    sys.exit(main())
