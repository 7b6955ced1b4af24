"""Entry point: ``python scripts/horizon_soundness.py --help`` (the code is :mod:`research.horizon_soundness`)."""

import sys

from pathlib import Path  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))  # research/ sits beside harness/, outside the wheel

from research.horizon_soundness import main  # noqa: E402

if __name__ == "__main__":
    sys.exit(main())
