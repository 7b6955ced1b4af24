"""Entry point: ``python scripts/ablation_table.py --help`` (the code is :mod:`harness.reports.ablation_table`)."""

import sys

from harness.reports.ablation_table import main  # noqa: E402

if __name__ == "__main__":
    sys.exit(main())
