"""Entry point: ``python scripts/window_table.py --help`` (the code is :mod:`harness.reports.window_table`)."""

import sys

from harness.reports.window_table import main  # noqa: E402

if __name__ == "__main__":
    sys.exit(main())
