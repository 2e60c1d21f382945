"""Task metrics shared by the robots (snake spec §8; batoid task): from sampled time series."""

from __future__ import annotations

import numpy as np


def window_speed(time: np.ndarray, position: np.ndarray, start_fraction: float = 0.5) -> float:
    """Mean speed |p(t_end) - p(t_0)| / (t_end - t_0) over the last part of a run, RAM (28).

    ``position`` has shape (T, 2); the window starts at ``start_fraction`` of the duration.
    """
    time = np.asarray(time, dtype=float)
    position = np.asarray(position, dtype=float)
    if len(time) < 2:
        return float("nan")
    t0 = time[0] + start_fraction * (time[-1] - time[0])
    i0 = int(np.searchsorted(time, t0))
    i0 = min(i0, len(time) - 2)
    return float(np.linalg.norm(position[-1] - position[i0]) / (time[-1] - time[i0]))


def convergence_time(time: np.ndarray, cross_track: np.ndarray, band: float = 0.1) -> float | None:
    """First time after which |cross_track| stays below ``band`` to the end; None if never."""
    outside = np.flatnonzero(np.abs(np.asarray(cross_track)) >= band)
    if len(outside) == 0:
        return float(time[0])
    last = outside[-1]
    if last == len(time) - 1:
        return None
    return float(time[last + 1])


def steady_state_stats(
    time: np.ndarray, cross_track: np.ndarray, window: float
) -> dict[str, float]:
    """Mean and RMS of |cross_track| over the last ``window`` seconds."""
    time = np.asarray(time, dtype=float)
    e = np.abs(np.asarray(cross_track, dtype=float)[time >= time[-1] - window])
    return {
        "mean_abs": float(e.mean()),
        "rms": float(np.sqrt(np.mean(e**2))),
        "max_abs": float(e.max()),
    }
