"""Where the shipped aircraft and scenario files are.

A checkout keeps them at its top level (``aircraft/``, ``scenarios/``); a wheel
carries copies inside the package (``harness/_data/``, see ``setup.py``). The
checkout wins when both exist, so an editable install reads the files a
developer edits.
"""

from __future__ import annotations

from pathlib import Path

_PACKAGE_DIR = Path(__file__).resolve().parent
#: the folder that holds the ``harness`` package (a checkout's root, or site-packages)
PACKAGE_PARENT = _PACKAGE_DIR.parent
#: the shipped data folders, by name
DATA_FOLDERS = ("aircraft", "scenarios")


def data_dir(name: str) -> Path:
    """The folder of shipped ``name`` files (``aircraft`` or ``scenarios``).

    Parameters
    ----------
    name : {"aircraft", "scenarios"}

    Returns
    -------
    Path
        The checkout's folder if the package runs from a checkout, else the
        copy inside the installed package (which may not exist for a broken
        install; callers report the file they did not find).
    """
    if name not in DATA_FOLDERS:
        raise ValueError(f"unknown data folder {name!r} (known: {', '.join(DATA_FOLDERS)})")
    checkout = PACKAGE_PARENT / name
    if (PACKAGE_PARENT / "pyproject.toml").is_file() and checkout.is_dir():
        return checkout
    return _PACKAGE_DIR / "_data" / name
