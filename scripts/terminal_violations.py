"""Entry point: ``python scripts/terminal_violations.py --help`` (the code is :mod:`harness.reports.terminal_violations`)."""

import sys

from harness.reports.terminal_violations import main  # noqa: E402

if __name__ == "__main__":
    sys.exit(main())
