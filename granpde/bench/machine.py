"""The machine a benchmark ran on, and the timing helpers (medians of repeated runs)."""

from __future__ import annotations

import os
import platform
import subprocess
import sys
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np


def cpu_model() -> str:
    """CPU model name from /proc/cpuinfo (or the platform string)."""
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.lower().startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


def _git(*args: str) -> str | None:
    root = Path(__file__).resolve().parents[2]
    try:
        out = subprocess.run(["git", *args], cwd=root, capture_output=True, text=True,
                             timeout=10, check=False)
    except (OSError, subprocess.SubprocessError):
        return None
    return out.stdout.strip() if out.returncode == 0 else None


def info() -> dict:
    """os.uname, CPU model and count, load average, library versions, git state."""
    import numba
    import pde
    import scipy

    import granpde

    u = os.uname()
    try:
        load = os.getloadavg()
    except OSError:
        load = None
    dirty = _git("status", "--porcelain")
    return {
        "uname": {"sysname": u.sysname, "release": u.release, "version": u.version,
                  "machine": u.machine, "nodename": u.nodename},
        "cpu_model": cpu_model(),
        "cpu_count": os.cpu_count(),
        "affinity": len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else None,
        "load_average": load,
        "python": sys.version.split()[0],
        "numpy": np.__version__,
        "scipy": scipy.__version__,
        "numba": numba.__version__,
        "py-pde": pde.__version__,
        "granpde": granpde.__version__,
        "git_commit": _git("rev-parse", "--short", "HEAD"),
        "git_dirty_files": None if dirty is None else len(dirty.splitlines()),
        "env": {k: os.environ[k] for k in ("OMP_NUM_THREADS", "NUMBA_NUM_THREADS",
                                            "OPENBLAS_NUM_THREADS", "NUMBA_CACHE_DIR")
                if k in os.environ},
    }


def describe(m: dict) -> str:
    """One line for report headers."""
    return (f"{m['cpu_model']}, {m['cpu_count']} CPUs, {m['uname']['sysname']} "
            f"{m['uname']['release']}, Python {m['python']}, numpy {m['numpy']}, "
            f"scipy {m['scipy']}, numba {m['numba']}, py-pde {m['py-pde']}, "
            f"granpde {m['granpde']} ({m['git_commit']}, {m['git_dirty_files']} files "
            f"modified), load average at start {m['load_average']}")


def timed(func: Callable[[], object], repeats: int = 3) -> tuple[float, list[float], object]:
    """Median wall time of ``repeats`` calls of ``func`` (perf_counter), all times, last result."""
    times, result = [], None
    for _ in range(max(1, repeats)):
        start = time.perf_counter()
        result = func()
        times.append(time.perf_counter() - start)
    return float(np.median(times)), times, result
