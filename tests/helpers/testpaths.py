"""Where the tests find the checkout, their own data and these helpers."""

from pathlib import Path

#: the tests' folder (golden runs, bad inputs)
TESTS = Path(__file__).resolve().parent.parent
#: the checkout
ROOT = TESTS.parent
#: this folder (sweep_fakes, golden_runs, vision_frames: imported by tests and sweep children)
HELPERS = Path(__file__).resolve().parent
