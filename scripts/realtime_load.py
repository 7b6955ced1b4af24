"""Entry point: ``python scripts/realtime_load.py --help`` (the code is :mod:`research.realtime_load`)."""

import sys

from pathlib import Path  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))  # research/ sits beside harness/, outside the wheel

from research.realtime_load import main

if __name__ == "__main__":
    sys.exit(main())
