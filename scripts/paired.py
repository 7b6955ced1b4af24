"""Entry point: ``python scripts/paired.py --help`` (the code is :mod:`research.paired`)."""

import sys

from pathlib import Path  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))  # research/ sits beside harness/, outside the wheel

from research.paired import main

if __name__ == "__main__":
    sys.exit(main())
