"""Every task metric, defined once: env infos, TensorBoard and evaluation reports call these.

Two kinds of metric (table :data:`METRICS`, definitions in ``docs/metrics.md``):

- *running* metrics, computed by the env while it steps (``info["episode_metrics"]`` on an
  episode's last step, :class:`envs.common.episodes.EpisodeStats`): duration, mean and maximum
  abs cross-track, convergence into the task's band (``convergence_band``: 0.1 m for the snake
  as in RAM, 0.25 m for the batoid), the speed made good along the path, energy, divergence and,
  on waypoint courses, completion;
- *series* metrics, which need the whole per-step series (:func:`episode_metrics`, computed by
  the rollout of a policy for training's periodic evaluation and for reports alike): the
  steady-state cross-track error and RAM's forward velocity (28); when the episode carries a
  commanded path speed (``info["commanded_speed"]``, the snake's gait-modulation track), the
  steady-state along-path speed, its error against the command and the steady-state energy per
  metre.

Two speeds, two names: ``along_path_speed_m_s`` is the distance made good along the path per
second over the whole episode (it rewards going the right way); ``forward_velocity_m_s`` is
RAM (28), the CM's net displacement per second over the second half, whatever its direction.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

STEADY_WINDOW_S = 30.0  # [s] steady state: the last 30 s (the last half of shorter episodes)
MIN_DISTANCE_FOR_ENERGY_PER_M = 0.01  # [m]: below it energy per metre is undefined


@dataclass(frozen=True)
class Metric:
    """Unit, which direction is better (``lower``, ``higher`` or ``none``) and a definition."""

    unit: str
    better: str
    description: str


# The order is the order of the report tables.
METRICS: dict[str, Metric] = {
    "convergence_time_s": Metric(
        "s", "lower", "first time after which abs(p_y) stays inside the task's band"
    ),
    "converged": Metric("-", "higher", "converged into the band (rate)"),
    "steady_state_mean_abs_cross_track_m": Metric("m", "lower", "steady-state mean abs(p_y)"),
    "steady_state_rms_cross_track_m": Metric("m", "lower", "steady-state RMS p_y"),
    "mean_abs_cross_track_m": Metric("m", "lower", "mean abs(p_y) over the episode"),
    "max_abs_cross_track_m": Metric("m", "lower", "maximum abs(p_y) over the episode"),
    "forward_velocity_m_s": Metric("m/s", "higher", "forward velocity, RAM (28), second half"),
    "along_path_speed_m_s": Metric("m/s", "higher", "distance made good along the path per s"),
    "energy_j": Metric("J", "lower", "actuator energy"),
    "energy_per_m_j": Metric("J/m", "lower", "energy per metre along the path"),
    "steady_state_along_path_speed_m_s": Metric(
        "m/s", "none", "steady-state distance made good along the path per s"
    ),
    "speed_error_frac": Metric(
        "-", "none", "(steady-state along-path speed - commanded speed) / commanded speed"
    ),
    "steady_state_energy_per_m_j": Metric(
        "J/m", "lower", "steady-state energy per metre along the path"
    ),
    "completed": Metric("-", "higher", "course completed (rate)"),
    "time_to_finish_s": Metric("s", "lower", "time to finish the course"),
    "mean_corner_overshoot_m": Metric("m", "lower", "corner overshoot, mean over the corners"),
    "max_corner_overshoot_m": Metric("m", "lower", "corner overshoot at the worst corner"),
    "diverged": Metric("-", "lower", "diverged (rate)"),
    "episode_return": Metric("-", "higher", "episode return (env reward)"),
    "duration_s": Metric("s", "none", "episode duration"),
}
SERIES_METRICS = (
    "steady_state_mean_abs_cross_track_m",
    "steady_state_rms_cross_track_m",
    "forward_velocity_m_s",
)
# Series metrics of episodes with a commanded path speed (series ``commanded_speed``) only.
COMMANDED_SPEED_METRICS = (
    "steady_state_along_path_speed_m_s",
    "speed_error_frac",
    "steady_state_energy_per_m_j",
)
# Boolean metrics as rates (TensorBoard names); ``success_rate`` is the task's success.
RATE_NAMES = {
    "diverged": "divergence_rate",
    "converged": "convergence_rate",
    "completed": "completion_rate",
}


# ---- running metrics (the env's EpisodeStats calls these) -----------------------------------
def convergence_time(
    last_outside: int, steps: int, control_period: float, diverged: bool
) -> float | None:
    """First time after which abs(p_y) stays inside the band to the end of the episode [s].

    ``last_outside`` is the last control step (of ``steps``) after which abs(p_y) >= band was
    sampled (0: the start state; -1: never outside). None if the episode diverged or ended
    outside the band.
    """
    if diverged or last_outside >= steps:
        return None
    return 0.0 if last_outside < 0 else float((last_outside + 1) * control_period)


def series_convergence_time(
    cross_track: np.ndarray, band: float, control_period: float, diverged: bool = False
) -> float | None:
    """:func:`convergence_time` of a sampled series: ``cross_track[0]`` is the start state,
    ``cross_track[k]`` the error after control step k (for simulations outside an env)."""
    outside = np.flatnonzero(np.abs(np.asarray(cross_track, dtype=float)) >= band)
    last = int(outside[-1]) if len(outside) else -1
    return convergence_time(last, len(cross_track) - 1, control_period, diverged)


def along_path_speed(distance: float, duration: float) -> float:
    """Distance made good along the path [m] over the episode's duration [s]."""
    return float(distance / duration) if duration > 0 else 0.0


def energy_per_metre(energy: float, distance: float) -> float | None:
    """Actuator energy [J] per metre made good along the path; None below 1 cm."""
    return float(energy / distance) if distance > MIN_DISTANCE_FOR_ENERGY_PER_M else None


# ---- course metrics (waypoint tasks: the batoid task calls these at an episode's end) --------
# Corner overshoot: for the corner at waypoint k (between legs k - 1 and k), the maximum
# distance of the robot from the corner's two legs (the segments w_{k-1} w_k and w_k w_{k+1})
# from the moment it switches to leg k (passes the normal line through w_k or enters its
# acceptance circle) until it is back within ``band`` (0.25 m) of leg k. The switch happens
# next to the corner, i.e. next to the start of leg k, so "back" counts only at least ``band``
# along leg k from the corner; a robot that never comes back is followed until it switches to
# leg k + 1 (or the run ends). Distances are to the segments, not to their infinite lines, so
# running on past a corner counts as overshoot (docs/metrics.md, docs/sensing.md).
CORNER_BAND = 0.25  # [m], "back within 0.25 m of the next leg"


def segment_distance(points: np.ndarray, start: np.ndarray, end: np.ndarray) -> np.ndarray:
    """Distance of ``points`` (T, 2) from the segment ``start``-``end`` [m], (T,); ``start``
    and ``end`` are one segment (2,) or one per point (T, 2)."""
    points = np.asarray(points, dtype=float)
    d = np.asarray(end, dtype=float) - start
    t = np.clip(np.sum((points - start) * d, axis=-1) / np.sum(d * d, axis=-1), 0.0, 1.0)
    return np.linalg.norm(points - (start + t[:, None] * d), axis=1)


def corner_excursion(
    points: np.ndarray,
    before: np.ndarray,
    corner: np.ndarray,
    after: np.ndarray,
    band: float = CORNER_BAND,
) -> tuple[np.ndarray, np.ndarray]:
    """The two per-sample quantities of :func:`corner_overshoot` at the corner ``corner``
    between the legs ``before``-``corner`` and ``corner``-``after`` (each (2,), or one corner
    per point, (T, 2)): the distance of ``points`` (T, 2) from the corner's two legs [m], and
    whether each point is back on the next leg (within ``band`` of it, at least ``band``
    along it from the corner). The batoid task's corner reward term uses them step by step."""
    points = np.asarray(points, dtype=float)
    to_next = segment_distance(points, corner, after)
    leg = np.asarray(after, dtype=float) - corner
    along_next = np.sum((points - corner) * leg, axis=-1) / np.linalg.norm(leg, axis=-1)
    back = (to_next <= band) & (along_next >= band)
    return np.minimum(segment_distance(points, before, corner), to_next), back


def corner_overshoot(
    positions: np.ndarray, segment: np.ndarray, waypoints: np.ndarray, band: float = CORNER_BAND
) -> np.ndarray:
    """Overshoot [m] of every corner (waypoints 1 .. N-2) of one run; NaN where never reached.

    ``positions`` (T, 2): the robot's position at every step; ``segment`` (T,): the index of
    the leg it follows at that step (the switching rule of ``envs.common.path.CourseBatch``).
    """
    positions = np.asarray(positions, dtype=float)
    segment = np.asarray(segment)
    w = np.asarray(waypoints, dtype=float)
    out = np.full(max(len(w) - 2, 0), np.nan)
    for k in range(1, len(w) - 1):
        reached = np.flatnonzero(segment >= k)
        if reached.size == 0:
            continue
        start = reached[0]
        beyond = np.flatnonzero(segment[start:] > k)  # on the leg after the next one
        end = start + max(beyond[0], 1) if beyond.size else len(positions)
        off_legs, back = corner_excursion(positions[start:end], w[k - 1], w[k], w[k + 1], band)
        back = np.flatnonzero(back)
        stop = back[0] + 1 if back.size else len(off_legs)
        out[k - 1] = float(off_legs[:stop].max())
    return out


def corner_overshoot_stats(overshoot: np.ndarray) -> dict[str, float | None]:
    """``mean_corner_overshoot_m`` and ``max_corner_overshoot_m`` over the corners reached
    (the finite entries of :func:`corner_overshoot`); None if no corner was reached."""
    reached = np.asarray(overshoot, dtype=float)
    reached = reached[np.isfinite(reached)]
    return {
        "mean_corner_overshoot_m": float(reached.mean()) if reached.size else None,
        "max_corner_overshoot_m": float(reached.max()) if reached.size else None,
    }


# ---- series metrics -------------------------------------------------------------------------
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


def steady_window(duration: float) -> float:
    """Seconds at the end of an episode over which steady-state errors are taken."""
    return min(STEADY_WINDOW_S, 0.5 * duration)


def steady_state_cross_track(time: np.ndarray, cross_track: np.ndarray) -> tuple[float, float]:
    """Mean abs and RMS of the cross-track error over the :func:`steady_window`."""
    time = np.asarray(time, dtype=float)
    window = steady_window(float(time[-1]))
    e = np.abs(np.asarray(cross_track, dtype=float)[time >= time[-1] - window])
    return float(e.mean()), float(np.sqrt(np.mean(e**2)))


def _steady_start(time: np.ndarray) -> int:
    """Index of the first sample of the :func:`steady_window` (at most the second-to-last)."""
    window = steady_window(float(time[-1]))
    return min(int(np.searchsorted(time, time[-1] - window)), len(time) - 2)


def steady_state_along_path_speed(time: np.ndarray, along_track: np.ndarray) -> float:
    """Distance made good along the path per second over the :func:`steady_window` [m/s]:
    (s(T) - s(T - W)) / W with the samples that bound the window (``time`` and
    ``along_track`` per step, at least two samples)."""
    time = np.asarray(time, dtype=float)
    along = np.asarray(along_track, dtype=float)
    i0 = _steady_start(time)
    return float((along[-1] - along[i0]) / (time[-1] - time[i0]))


def steady_state_energy_per_metre(
    time: np.ndarray, along_track: np.ndarray, energy: np.ndarray
) -> float | None:
    """Energy [J] per metre made good along the path over the :func:`steady_window` (the same
    samples as :func:`steady_state_along_path_speed`; ``energy`` is the running account since
    reset); None below 1 cm."""
    time = np.asarray(time, dtype=float)
    i0 = _steady_start(time)
    return energy_per_metre(
        float(energy[-1] - energy[i0]), float(along_track[-1] - along_track[i0])
    )


def speed_error_fraction(speed: float, commanded: float) -> float:
    """(speed - commanded) / commanded [-]: the relative error of holding a commanded speed."""
    return float((speed - commanded) / commanded)


def _number(value: Any) -> float | None:
    """A finite float, or None (JSON has no NaN)."""
    if value is None or isinstance(value, bool):
        return None
    value = float(value)
    return value if math.isfinite(value) else None


def episode_metrics(
    env_metrics: dict[str, Any], series: dict[str, np.ndarray], episode_return: float
) -> dict[str, Any]:
    """All metrics of one episode (keys of :data:`METRICS` the env provides), in table order.

    ``env_metrics`` is the env's ``info["episode_metrics"]``, taken as they are; ``series``
    holds per-step ``time``, ``cross_track_error`` and ``position``, and for the metrics of a
    commanded speed (:data:`COMMANDED_SPEED_METRICS`, only if present) ``commanded_speed``,
    ``along_track`` and ``energy``. A diverging step's sample (the env parks the robot) is
    left out of the series metrics.
    """
    diverged = bool(env_metrics.get("diverged", False))
    keep = len(series["time"]) - (1 if diverged else 0)
    commanded = "commanded_speed" in series
    out: dict[str, Any] = {key: None for key in SERIES_METRICS}
    if commanded:
        out.update({key: None for key in COMMANDED_SPEED_METRICS})
    if keep >= 2:
        time = series["time"][:keep]
        steady = steady_state_cross_track(time, series["cross_track_error"][:keep])
        out["steady_state_mean_abs_cross_track_m"], out["steady_state_rms_cross_track_m"] = steady
        out["forward_velocity_m_s"] = _number(window_speed(time, series["position"][:keep]))
        if commanded:
            along = series["along_track"][:keep]
            speed = steady_state_along_path_speed(time, along)
            out["steady_state_along_path_speed_m_s"] = _number(speed)
            out["speed_error_frac"] = _number(
                speed_error_fraction(speed, float(series["commanded_speed"][0]))
            )
            out["steady_state_energy_per_m_j"] = _number(
                steady_state_energy_per_metre(time, along, series["energy"][:keep])
            )
    out.update(env_metrics)
    out["episode_return"] = _number(episode_return)
    return {key: out[key] for key in METRICS if key in out}


# ---- aggregation (over episodes; the one aggregator) ----------------------------------------
def aggregate(samples: list[dict[str, Any]]) -> dict[str, dict[str, Any]]:
    """Per metric over ``samples`` (one dict per episode): mean, population std and count ``n``
    of the values that are not None; booleans count as 0/1, so their mean is a rate."""
    keys = list(dict.fromkeys(k for s in samples for k in s))
    out: dict[str, dict[str, Any]] = {}
    for key in keys:
        values = [float(s[key]) for s in samples if s.get(key) is not None]
        values = [v for v in values if math.isfinite(v)]
        out[key] = {
            "mean": float(np.mean(values)) if values else None,
            "std": float(np.std(values)) if values else None,
            "n": len(values),
        }
    return out


def scalar_means(samples: list[dict[str, Any]]) -> dict[str, float]:
    """:func:`aggregate`'s means as flat scalars (TensorBoard, summaries): booleans under their
    rate names (:data:`RATE_NAMES`), metrics without a value left out, and ``success_rate``:
    the completion rate on waypoint courses, else the convergence rate."""
    out: dict[str, float] = {}
    for key, summary in aggregate(samples).items():
        if summary["mean"] is None:
            continue
        is_rate = all(isinstance(s.get(key), bool) for s in samples)
        out[RATE_NAMES.get(key, f"{key}_rate") if is_rate else key] = summary["mean"]
    success = out.get("completion_rate", out.get("convergence_rate"))
    if success is not None:
        out["success_rate"] = success
    return out
