"""Scenario metrics from recorded episodes (spec snake §8, batoid task), and their aggregates.

Series metrics come from the per-step info series through :mod:`envs.common.metrics`:
convergence time into a ``CONVERGENCE_BAND_M`` band of |cross-track|, steady-state mean and
RMS of |cross-track| over the last ``STEADY_WINDOW_S`` seconds (the last half of the episode
if it is shorter than twice that), forward velocity RAM (28) over the second half of the CM
position series. Energy, divergence and, for waypoint courses, completion come from the env's
own ``episode_metrics``. A diverging step's sample (the env parks the robot) is dropped, and
a diverged episode has no convergence time.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from envs.common.metrics import convergence_time, steady_state_stats, window_speed
from evaluation.rollout import Episode

CONVERGENCE_BAND_M = 0.1  # [m], spec §8
STEADY_WINDOW_S = 30.0  # [s]

# name -> (unit, which is better, description); the order is the order of the report tables.
METRICS: dict[str, tuple[str, str, str]] = {
    "convergence_time_s": ("s", "lower", f"time to converge into |p_y| < {CONVERGENCE_BAND_M} m"),
    "converged": ("-", "higher", "converged (rate over scenarios)"),
    "steady_state_mean_abs_cross_track_m": ("m", "lower", "steady-state mean |p_y|"),
    "steady_state_rms_cross_track_m": ("m", "lower", "steady-state RMS p_y"),
    "forward_velocity_m_s": ("m/s", "higher", "forward velocity, RAM (28), second half"),
    "energy_j": ("J", "lower", "actuator energy"),
    "energy_per_m_j": ("J/m", "lower", "energy per metre along the path"),
    "completed": ("-", "higher", "course completed (rate)"),
    "time_to_finish_s": ("s", "lower", "time to finish the course"),
    "diverged": ("-", "lower", "diverged (rate)"),
    "episode_return": ("-", "higher", "episode return (env reward)"),
    "duration_s": ("s", "none", "episode duration"),
}
ENV_METRICS = ("energy_j", "energy_per_m_j")  # always reported (None if the env lacks them)
OPTIONAL_ENV_METRICS = ("completed", "time_to_finish_s")  # reported when the env gives them
# How one scenario's episodes combine a boolean: failure flags if any episode, success if all.
BOOLEAN_COMBINE = {"diverged": any, "converged": all, "completed": all}


def _number(value: Any) -> float | None:
    """A finite float, or None (JSON has no NaN)."""
    if value is None or isinstance(value, bool):
        return None
    value = float(value)
    return value if math.isfinite(value) else None


def steady_window(duration: float) -> float:
    """Seconds at the end of an episode over which steady-state errors are taken."""
    return min(STEADY_WINDOW_S, 0.5 * duration)


def episode_metrics(episode: Episode) -> dict[str, Any]:
    """The metrics of one episode (keys of :data:`METRICS`)."""
    env = episode.metrics
    diverged = bool(env.get("diverged", False))
    keep = len(episode.series["time"]) - (1 if diverged else 0)
    time = episode.series["time"][:keep]
    cross = episode.series["cross_track_error"][:keep]
    position = episode.series["position"][:keep]
    out: dict[str, Any] = {
        "convergence_time_s": None,
        "steady_state_mean_abs_cross_track_m": None,
        "steady_state_rms_cross_track_m": None,
        "forward_velocity_m_s": None,
    }
    if keep >= 2:
        if not diverged:
            out["convergence_time_s"] = convergence_time(time, cross, CONVERGENCE_BAND_M)
        steady = steady_state_stats(time, cross, steady_window(float(time[-1])))
        out["steady_state_mean_abs_cross_track_m"] = steady["mean_abs"]
        out["steady_state_rms_cross_track_m"] = steady["rms"]
        out["forward_velocity_m_s"] = _number(window_speed(time, position, 0.5))
    out["converged"] = out["convergence_time_s"] is not None
    for key in ENV_METRICS:
        out[key] = _number(env.get(key))
    for key in OPTIONAL_ENV_METRICS:
        if key in env:
            out[key] = bool(env[key]) if key == "completed" else _number(env[key])
    out["diverged"] = diverged
    out["episode_return"] = _number(episode.episode_return)
    out["duration_s"] = float(episode.series["time"][-1])
    return {key: out[key] for key in METRICS if key in out}


def combine_episodes(episodes: list[dict[str, Any]]) -> dict[str, Any]:
    """One scenario's metrics from its episodes' metrics: booleans by :data:`BOOLEAN_COMBINE`,
    numbers by their mean (None if any episode has None, e.g. one did not converge)."""
    out: dict[str, Any] = {}
    for key in episodes[0]:
        values = [e[key] for e in episodes]
        if key in BOOLEAN_COMBINE:
            out[key] = bool(BOOLEAN_COMBINE[key](values))
        else:
            out[key] = None if any(v is None for v in values) else float(np.mean(values))
    return out


def aggregate_scenarios(scenarios: list[dict[str, Any]]) -> dict[str, dict[str, Any]]:
    """Mean, std and count over scenarios of each metric; None values are left out, booleans
    count as 0/1 (their mean is a rate)."""
    out: dict[str, dict[str, Any]] = {}
    for key in scenarios[0]:
        values = [float(s[key]) for s in scenarios if s.get(key) is not None]
        out[key] = {
            "mean": float(np.mean(values)) if values else None,
            "std": float(np.std(values)) if values else None,
            "n": len(values),
        }
    return out
