"""Entry point: ``python scripts/attribution.py --help`` (the code is :mod:`research.attribution`)."""

import sys

from pathlib import Path  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))  # research/ sits beside harness/, outside the wheel

from research.attribution import main

if __name__ == "__main__":
    sys.exit(main())
