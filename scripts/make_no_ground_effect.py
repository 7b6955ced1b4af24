"""Entry point: ``python scripts/make_no_ground_effect.py [MODEL]`` (the code is
:mod:`research.no_ground_effect`)."""

import sys

from pathlib import Path  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))  # research/ sits beside harness/, outside the wheel

from research.no_ground_effect import main  # noqa: E402

if __name__ == "__main__":
    sys.exit(main())
