"""Entry point: ``python scripts/identify_linear_model.py --help`` (the code is :mod:`harness.reports.identify_linear_model`)."""

import sys

from harness.reports.identify_linear_model import main  # noqa: E402

if __name__ == "__main__":
    sys.exit(main())
