"""Entry point: ``python scripts/reference_flight.py --help`` (the code is :mod:`research.reference_flight`)."""

import sys

from pathlib import Path  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))  # research/ sits beside harness/, outside the wheel

from research.reference_flight import main

if __name__ == "__main__":
    sys.exit(main())
