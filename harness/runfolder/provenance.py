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


#: processor features that decide which kernels the libraries run (x86 ``flags``; ARM
#: ``Features``: asimd, sve)
CPU_FEATURES = ("sse4_2", "avx", "avx2", "fma", "avx512f", "asimd", "sve")
#: /proc/cpuinfo fields that name the processor (x86, then ARM)
CPU_ID_KEYS = ("model name", "vendor_id", "cpu family", "model", "stepping",
               "CPU implementer", "CPU part", "CPU variant")


def cpu_description(cpuinfo: str | None) -> str:
    """The processor named from the text of /proc/cpuinfo (its first processor's block):
    the fields of :data:`CPU_ID_KEYS` it has, then which of :data:`CPU_FEATURES` it has
    ("features unknown" without a ``flags`` or ``Features`` line); "unknown" for None or a
    text naming nothing.

    The libraries' vectorized kernels (OpenBLAS picks one per processor at start-up) round
    differently on different processors, and a closed loop amplifies a last-bit difference:
    the same scenario and code gave other envelope runs on an AMD EPYC without AVX-512 than on
    the machine of the committed sweeps, with every numpy 2.4, scipy, clarabel and opencv release
    tried, so a run folder names its processor."""
    fields: dict[str, str] = {}
    for line in (cpuinfo or "").splitlines():
        key, sep, value = line.partition(":")
        key = key.strip()
        if not sep:
            if fields and not key:
                break                   # the first processor's block ends at a blank line
            continue
        fields.setdefault(key, value.strip())
    ident = [f"{k}: {fields[k]}" if k != "model name" else fields[k] for k in CPU_ID_KEYS if fields.get(k)]
    if not ident:
        return "unknown"
    flags = fields.get("flags", fields.get("Features"))
    if flags is None:
        return f"{', '.join(ident)} (features unknown)"
    have = [name for name in CPU_FEATURES if name in flags.split()]
    return f"{', '.join(ident)} ({' '.join(have) or 'none of ' + ' '.join(CPU_FEATURES)})"


def _cpu() -> str:
    try:
        with open("/proc/cpuinfo", encoding="utf-8", errors="replace") as f:
            text = f.read(1_000_000)
    except OSError:
        text = None
    described = cpu_description(text)
    if described == "unknown" and platform.processor():
        return platform.processor()
    return described


@functools.lru_cache(maxsize=1)
def provenance() -> dict:
    """``harness`` version, git commit and dirty flag (None outside a checkout),
    Python, the libraries' versions, the platform and the processor. Equal across reruns on one
    machine and checkout state (cached per process)."""
    from harness._version import __version__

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
