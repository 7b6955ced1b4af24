"""Entry point: ``python scripts/fault_containment.py --help`` (the code is :mod:`harness.reports.fault_containment`)."""

import sys

from harness.reports.fault_containment import main  # noqa: E402

if __name__ == "__main__":
    sys.exit(main())
