"""Entry point: ``python scripts/detection_range.py --help`` (the code is :mod:`harness.reports.detection_range`)."""

import sys

from harness.reports.detection_range import main  # noqa: E402

if __name__ == "__main__":
    sys.exit(main())
