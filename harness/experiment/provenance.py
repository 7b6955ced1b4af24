"""Which code made a run: versions of the harness and of the libraries whose
numbers end up in it, and the git commit when run from a checkout."""

from __future__ import annotations

import functools
import platform
import subprocess
from importlib import metadata

from harness.resources import PACKAGE_PARENT

#: distributions whose versions can change a run's bytes
LIBRARIES = ("jsbsim", "clarabel", "numpy", "scipy", "opencv-python-headless")
#: how long a git query may take [s] (a broken or huge repository must not stall a run)
GIT_TIMEOUT_S = 5.0


def _version(dist: str) -> str | None:
    try:
        return metadata.version(dist)
    except metadata.PackageNotFoundError:
        return None


def _git(*args: str) -> str | None:
    try:
        out = subprocess.run(["git", "-C", str(PACKAGE_PARENT), *args], capture_output=True, text=True,
                             timeout=GIT_TIMEOUT_S, check=False)
    except (OSError, subprocess.SubprocessError):
        return None
    return out.stdout.strip() if out.returncode == 0 else None


@functools.lru_cache(maxsize=1)
def provenance() -> dict:
    """``harness`` version, git commit and dirty flag (None outside a checkout),
    Python, the libraries' versions and the platform. Equal across reruns on one
    machine and checkout state (cached per process)."""
    from harness import __version__

    in_checkout = (PACKAGE_PARENT / ".git").exists()
    commit = _git("rev-parse", "HEAD") if in_checkout else None
    status = _git("status", "--porcelain", "--untracked-files=no") if commit else None
    return {
        "harness": __version__,
        "git_commit": commit,
        "git_dirty": (bool(status) if status is not None else None),
        "python": platform.python_version(),
        "libraries": {name: _version(name) for name in LIBRARIES},
        "platform": f"{platform.system()}-{platform.machine()}",
    }
