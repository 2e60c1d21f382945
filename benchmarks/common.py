"""What the benchmark scripts share: progress lines, other processes' CPU load, provenance."""

from __future__ import annotations

import os
import subprocess
import sys
import time
from pathlib import Path

REPO_ROOT = Path(__file__).resolve().parents[1]


def log(message: str) -> None:
    """A progress line on stderr (stdout is kept for the result)."""
    print(f"[bench] {message}", file=sys.stderr, flush=True)


def _busy_cpu_seconds() -> float | None:
    """CPU-seconds spent busy by the whole machine since boot (Linux /proc/stat), else None."""
    try:
        with open("/proc/stat") as f:
            ticks = [int(x) for x in f.readline().split()[1:]]
    except (OSError, ValueError):
        return None
    idle = ticks[3] + (ticks[4] if len(ticks) > 4 else 0)  # idle + iowait
    guest = sum(ticks[8:10])  # already counted in user / nice
    return (sum(ticks) - idle - guest) / os.sysconf("SC_CLK_TCK")


class LoadMeter:
    """Average number of CPUs kept busy by OTHER processes while a timed window ran
    (``other_cpus``; None off Linux)."""

    def __enter__(self) -> LoadMeter:
        self.machine0 = _busy_cpu_seconds()
        self.own0 = sum(os.times()[:4])
        self.wall0 = time.perf_counter()
        return self

    def __exit__(self, *exc) -> None:
        wall = time.perf_counter() - self.wall0
        machine1 = _busy_cpu_seconds()
        own = sum(os.times()[:4]) - self.own0
        if self.machine0 is None or machine1 is None or wall <= 0:
            self.other_cpus = None
        else:  # clock-tick resolution: +-0.01 s per CPU
            self.other_cpus = max(0.0, (machine1 - self.machine0 - own) / wall)


def git_revision() -> str | None:
    """Short commit of the checkout, with ``-dirty`` when tracked files are modified."""
    try:
        rev = subprocess.run(
            ["git", "-C", str(REPO_ROOT), "rev-parse", "--short", "HEAD"],
            capture_output=True,
            text=True,
            timeout=5,
            check=True,
        ).stdout.strip()
        dirty = subprocess.run(
            ["git", "-C", str(REPO_ROOT), "status", "--porcelain", "--untracked-files=no"],
            capture_output=True,
            text=True,
            timeout=5,
            check=True,
        ).stdout.strip()
    except (OSError, subprocess.SubprocessError):
        return None
    return rev + ("-dirty" if dirty else "")


def mujoco_version() -> str | None:
    try:
        import mujoco

        return mujoco.__version__
    except ImportError:
        return None
