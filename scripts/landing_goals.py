"""Entry point: ``python scripts/landing_goals.py --help`` (the code is :mod:`research.landing_goals`)."""

import sys

from pathlib import Path  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))  # research/ sits beside harness/, outside the wheel

from research.landing_goals import main  # noqa: E402

if __name__ == "__main__":
    sys.exit(main())
