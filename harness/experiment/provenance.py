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


#: processor features that decide which kernels the libraries run
CPU_FEATURES = ("sse4_2", "avx", "avx2", "fma", "avx512f")


def _cpu() -> str:
    """The processor's model name and which of :data:`CPU_FEATURES` it has (Linux:
    /proc/cpuinfo), else ``platform.processor()``.

    The libraries' vectorized kernels (OpenBLAS picks one per processor at start-up) round
    differently on different processors, and a closed loop amplifies a last-bit difference:
    the same scenario and code gave other envelope runs on an AMD EPYC than on the machine of
    the committed sweeps, with every numpy 2.4, scipy, clarabel and opencv release tried
    (session 12), so a run folder names it."""
    model = flags = None
    try:
        with open("/proc/cpuinfo", encoding="utf-8", errors="replace") as f:
            for line in f:
                key, _, value = line.partition(":")
                if key.strip() == "model name" and model is None:
                    model = value.strip()
                elif key.strip() == "flags" and flags is None:
                    flags = set(value.split())
                if model is not None and flags is not None:
                    break
    except OSError:
        pass
    if model is None:
        return platform.processor() or "unknown"
    have = [name for name in CPU_FEATURES if name in (flags or ())]
    return f"{model} ({' '.join(have) or 'none of ' + ' '.join(CPU_FEATURES)})"


@functools.lru_cache(maxsize=1)
def provenance() -> dict:
    """``harness`` version, git commit and dirty flag (None outside a checkout),
    Python, the libraries' versions, the platform and the processor. Equal across reruns on one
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
        "cpu": _cpu(),
    }
