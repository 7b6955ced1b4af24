"""Shared by every test: the helpers folder on the import path (``testpaths``, ``golden_runs``,
``sweep_fakes``, ``vision_frames``; sweep children import ``sweep_fakes`` from it too).

The suite mirrors the code: ``unit/<package>/`` holds the fast, in-process tests of one
package (mutation testing runs this folder), ``integration/`` the tests that fly runs, start
processes or cross packages, ``research/`` the tests of the research code.
"""

import sys
from pathlib import Path

HELPERS = Path(__file__).resolve().parent / "helpers"
if str(HELPERS) not in sys.path:
    sys.path.insert(0, str(HELPERS))
