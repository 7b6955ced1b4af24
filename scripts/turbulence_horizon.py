"""Entry point: ``python scripts/turbulence_horizon.py --help`` (the code is :mod:`research.turbulence_horizon`)."""

import sys

from pathlib import Path  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))  # research/ sits beside harness/, outside the wheel

from research.turbulence_horizon import main  # noqa: E402

if __name__ == "__main__":
    sys.exit(main())
