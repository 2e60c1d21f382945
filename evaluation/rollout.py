"""Run one policy for one episode and keep what the metrics and plots need."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from agents.policy import Policy

# Info keys recorded per step when the env provides them.
SERIES_KEYS = (
    "time",
    "position",
    "cross_track_error",
    "heading_error",
    "forward_velocity",
    "mean_power",
    "joint_offset",
    "omega",
    "fin_amplitudes",
    "fin_frequencies",
    "fin_forces",
)


@dataclass
class Episode:
    """Per-step series (arrays, one entry per step), actions, return and the env's metrics."""

    series: dict[str, np.ndarray]
    actions: np.ndarray
    episode_return: float
    metrics: dict[str, Any]
    frames: list[np.ndarray] = field(default_factory=list)


def rollout(
    env, policy: Policy, seed: int, record_frames: bool = False, frame_every: int = 1
) -> Episode:
    """One episode of ``policy`` in the single (gymnasium) ``env`` from ``reset(seed=seed)``.

    With ``record_frames`` (an env made with ``render_mode="rgb_array"``), the frames after
    reset and after every ``frame_every``-th step are kept.
    """
    obs, _ = env.reset(seed=seed)
    policy.reset()
    series: dict[str, list[float]] = {k: [] for k in SERIES_KEYS}
    actions, total = [], 0.0
    frames = [env.render()] if record_frames else []
    while True:
        action = policy.act(obs)
        obs, reward, terminated, truncated, info = env.step(action)
        actions.append(np.asarray(action, dtype=float))
        total += float(reward)
        for key in SERIES_KEYS:
            if key in info:
                series[key].append(info[key])
        if record_frames and len(actions) % frame_every == 0:
            frames.append(env.render())
        if terminated or truncated:
            break
    return Episode(
        {k: np.asarray(v) for k, v in series.items() if v},
        np.asarray(actions),
        total,
        dict(info["episode_metrics"]),
        frames,
    )


# Boolean episode metrics become rates under these names.
RATE_NAMES = {
    "diverged": "divergence_rate",
    "converged": "convergence_rate",
    "completed": "completion_rate",
}


def aggregate(metrics: list[dict[str, Any]]) -> dict[str, float]:
    """Mean of each numeric metric over episodes (None values skipped), booleans as rates.

    ``success_rate`` is the task's success: the completion rate on waypoint courses (batoid),
    else the convergence rate (snake path following).
    """
    out: dict[str, float] = {}
    for key in metrics[0] if metrics else []:
        values = [m.get(key) for m in metrics]
        if all(isinstance(v, bool) for v in values):
            out[RATE_NAMES.get(key, f"{key}_rate")] = float(np.mean(values))
            continue
        numbers = [float(v) for v in values if isinstance(v, int | float) and math.isfinite(v)]
        if numbers:
            out[key] = float(np.mean(numbers))
    success = out.get("completion_rate", out.get("convergence_rate"))
    if success is not None:
        out["success_rate"] = success
    return out
