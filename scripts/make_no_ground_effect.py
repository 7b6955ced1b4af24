"""Entry point: ``python scripts/make_no_ground_effect.py [MODEL]`` (the code is
:mod:`harness.reports.no_ground_effect`)."""

import sys

from harness.reports.no_ground_effect import main  # noqa: E402

if __name__ == "__main__":
    sys.exit(main())
