"""What the benchmark scripts share: progress lines, other processes' CPU load, provenance."""

from __future__ import annotations

import os
import platform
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


def machine_meta(samples: list[dict], load_before: tuple | None) -> dict:
    """Provenance shared by the benchmark results: machine, load, versions, commit.

    ``samples``: every timed window's record (with ``other_cpus``); ``load_before``: the load
    average when the run started.
    """
    import gymnasium
    import numba
    import numpy

    loads = [s["other_cpus"] for s in samples if s["other_cpus"] is not None]
    return {
        "numba_threads": numba.get_num_threads(),
        "cpu_count": os.cpu_count(),
        "load_average_before": list(load_before) if load_before else None,
        "max_other_cpu_load": max(loads, default=None),
        "python": platform.python_version(),
        "numpy": numpy.__version__,
        "numba": numba.__version__,
        "gymnasium": gymnasium.__version__,
        "mujoco": mujoco_version(),
        "platform": platform.platform(),
        "git": git_revision(),
    }


NOISY_OTHER_CPUS = 0.25  # other processes' mean CPU load above which a table warns


def print_footer(meta: dict, consequence: str) -> None:
    """The table's last lines: a warning when other processes were busy, the run time."""
    busy = meta["max_other_cpu_load"]
    if busy is not None and busy > NOISY_OTHER_CPUS:
        print(
            f"note: other processes kept up to {busy:.2f} of {meta['cpu_count']} CPUs busy "
            f"during some timed windows; {consequence}"
        )
    print(f"total run {meta['total_run_s']} s")
