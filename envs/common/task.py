"""The step skeleton both path-following tasks share: one definition of what an env step is.

A task (:class:`envs.snake.task.SnakePathTask`, :class:`envs.batoid.task.BatoidWaypointTask`)
turns actions into simulator commands, measures the robots against their path and decides
rewards and episode ends; the simulator (:mod:`envs.common.simulator`) owns the state.
:meth:`PathTask.step` is the order of one step for B robots:

1. invalid actions (NaN or inf in a row) are replaced by that robot's previous action and
   flagged (``invalid_action``: the episode is truncated, reward 0); the rest is clipped to
   the action box;
2. the task's commands (:meth:`PathTask.apply_action`), then ``sim.advance(control_period)``;
3. the simulator clears the non-finite state of robots that diverged (no NaN reaches the
   agent); the course bookkeeping (:meth:`PathTask.course_update`), the measurement against
   the path (:meth:`PathTask.measure`); divergence = a non-finite state or the task's limits
   (:meth:`PathTask.exceeds_limits`);
4. episode statistics, the reward terms (:meth:`PathTask.reward_terms`) summed, or
   ``-divergence_penalty`` on divergence;
5. ends: diverged, completed (waypoint tasks), left the corridor (``corridor_half_width``),
   time limit; observation (:meth:`PathTask.observe`; a diverged robot repeats its previous
   one) and one ``info`` dict per robot.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from gymnasium import spaces
from numba import njit

from envs.common.episodes import EpisodeStats, step_infos
from envs.common.observation import ObservationLayout

OBSERVATION_BOUND = 10.0  # observations are clipped to +-this

# The cross-track integral observation (snake and batoid): scale and anti-windup bound.
CROSS_INTEGRAL_SCALE = 3.0  # [m s]
CROSS_INTEGRAL_LIMIT = OBSERVATION_BOUND * CROSS_INTEGRAL_SCALE  # [m s]


def integrate_near_path(
    integral: np.ndarray,
    value: np.ndarray,
    cross: np.ndarray,
    band: float,
    period: float,
    limit: float,
) -> None:
    """One step of an integral of ``value`` weighted by the distance to the path, in place:
    I += T value b^2 / (b^2 + e^2), e the cross-track error, within +-limit: ~the integral of
    the value near the path, little of it far away (docs/envs.md#observations)."""
    band2 = band * band
    integral += (period * band2) * value / (band2 + cross * cross)
    np.clip(integral, -limit, limit, integral)


def integrate_cross_track(
    integral: np.ndarray, cross: np.ndarray, band: float, period: float
) -> None:
    """One step of the cross-track integral, in place: I += T e b^2 / (b^2 + e^2), within
    +-CROSS_INTEGRAL_LIMIT (integral LOS's soft anti-windup: ~the integral of e near the path,
    at most b / 2 per second far from it; docs/envs.md#observations)."""
    integrate_near_path(integral, cross, cross, band, period, CROSS_INTEGRAL_LIMIT)


# any() of a boolean array as a bare ufunc reduction (no Python-level wrapper: the single-robot
# step is dominated by such per-call overheads).
_any = np.logical_or.reduce


@njit(cache=True)
def episode_ends(
    cross, corridor_half_width, diverged, completed, invalid, steps, max_steps, out
) -> None:
    """Per robot: ``out[b] = (left_corridor, terminated, truncated)``.

    Left the corridor: abs(cross) > half width and neither diverged nor completed; terminated:
    diverged, left or completed; truncated: not terminated and at the time limit or after an
    invalid action. (Compiled: one call instead of a dozen tiny array operations per step.)
    """
    for b in range(cross.shape[0]):
        left = abs(cross[b]) > corridor_half_width and not (diverged[b] or completed[b])
        terminated = diverged[b] or left or completed[b]
        out[b, 0] = left
        out[b, 1] = terminated
        out[b, 2] = not terminated and (steps[b] >= max_steps[b] or invalid[b])


# What measure() must return (more keys are the task's own).
MEASURED = ("progress", "cross", "heading_error", "position", "forward_velocity")


class PathTask:
    """Base of the batched path tasks (the ``BatchedTask`` of :mod:`envs.common.vec_env`).

    A subclass builds its simulator ``sim`` and calls :meth:`_setup`, then implements the hooks
    (:meth:`start_episode`, :meth:`reset_commands`, :meth:`apply_action`,
    :meth:`exceeds_limits`, :meth:`measure`, :meth:`reward_terms`, :meth:`observe`,
    :meth:`info_columns`; optional :meth:`course_update`, :meth:`episode_extras`).
    """

    config: Any
    sim: Any

    def _setup(
        self,
        config: Any,
        num_envs: int,
        render_mode: str | None,
        action_dim: int,
        layout: ObservationLayout,
    ) -> None:
        self.config = config
        self.num_envs = num_envs
        self.render_mode = render_mode
        self.control_period = config.control_period
        self.action_dim = action_dim
        self.action_space = spaces.Box(-1.0, 1.0, (action_dim,), np.float32)
        self.observation_layout = layout
        self.obs_dim = layout.size
        self.observation_space = spaces.Box(
            -OBSERVATION_BOUND, OBSERVATION_BOUND, (layout.size,), np.float32
        )
        b = num_envs
        self.rngs = [np.random.default_rng() for _ in range(b)]
        self.prev_action = np.zeros((b, action_dim))
        self.action_change = np.zeros((b, action_dim))  # this step's action - the last one
        self._zeros = np.zeros(b)  # the value of a reward term at weight 0
        self.last_obs = np.zeros((b, layout.size))
        self.stats = EpisodeStats(b, config.control_period, config.convergence_band)
        self.max_steps = np.ones(b, dtype=np.int64)
        self.energy = np.zeros(b)  # energy account of the episode (diverged steps: 0) [J]
        self.traces: list[list[np.ndarray]] = [[] for _ in range(b)]
        self._no_robot = np.zeros(b, dtype=bool)

    # ---- hooks ---------------------------------------------------------------------------------
    def start_episode(self, index: int, rng: np.random.Generator) -> None:
        """Reset robot ``index`` of the simulator to a new start (and its course)."""
        raise NotImplementedError

    def reset_commands(self, indices: np.ndarray) -> None:
        """Set ``prev_action[indices]`` and the simulator commands of a fresh episode."""
        raise NotImplementedError

    def apply_action(self, actions: np.ndarray) -> None:
        """Turn clipped actions (B, action_dim) into simulator commands."""
        raise NotImplementedError

    def exceeds_limits(self, m: dict[str, np.ndarray]) -> np.ndarray:
        """Robots beyond the task's divergence limits (speed, rates), (B,) bool."""
        raise NotImplementedError

    def course_update(self) -> np.ndarray:
        """Advance the robots along their course after a step; returns the robots that
        reached its end (default: a straight path has none)."""
        return self._no_robot

    def measure(self) -> dict[str, np.ndarray]:
        """Every robot against its path: at least the keys of ``MEASURED``."""
        raise NotImplementedError

    def reward_terms(
        self, m: dict[str, np.ndarray], progress: np.ndarray, step_energy: np.ndarray, completed
    ) -> dict[str, np.ndarray]:
        """The weighted reward terms of this step, each (B,)."""
        raise NotImplementedError

    def observe(self, m: dict[str, np.ndarray]) -> np.ndarray:
        """Observations (B, obs_dim), clipped, in the order of ``observation_layout``."""
        raise NotImplementedError

    def info_columns(self, m: dict[str, np.ndarray], completed: np.ndarray) -> dict[str, Any]:
        """The task's own per-step info columns (B, ...) beside the shared ones."""
        raise NotImplementedError

    def episode_extras(self, i: int, completed: bool) -> dict[str, Any]:
        """Task-specific entries of robot i's ``episode_metrics``."""
        return {}

    def action_rate_term(self, weight: float) -> np.ndarray:
        """The ``action_rate`` reward term, -weight * sum((a_t - a_{t-1})^2) * control_period
        per robot (a the clipped, normalized action); the shared zeros at weight 0."""
        if not weight:
            return self._zeros
        change = self.action_change
        return (-weight * self.control_period) * np.add.reduce(change * change, axis=1)

    # ---- the skeleton ----------------------------------------------------------------------
    def reset(self, indices: np.ndarray, seeds: Sequence[int | None]) -> np.ndarray:
        indices = np.asarray(indices)
        for i, seed in zip(indices, seeds, strict=True):
            if seed is not None:
                self.rngs[i] = np.random.default_rng(seed)
            self.start_episode(int(i), self.rngs[i])
        self.energy[indices] = 0.0
        self.reset_commands(indices)
        m = self.measure()
        self.stats.reset(indices, m["progress"][indices], m["cross"][indices])
        obs = self.observe(m)
        self.last_obs[indices] = obs[indices]
        if self.render_mode:
            for i in indices:
                self.traces[i] = [m["position"][i].copy()]
        return obs[indices].astype(np.float32)

    def step(self, actions: np.ndarray, checked: bool = False):
        """One control period for all B robots; ``checked``: the caller has verified that
        ``actions`` is a finite float array of shape (B, action_dim)."""
        cfg = self.config
        sim = self.sim
        if checked:
            invalid, any_invalid = self._no_robot, False
        else:
            actions = np.asarray(actions, dtype=np.float64).reshape(self.num_envs, self.action_dim)
            invalid = _any(~np.isfinite(actions), axis=1)
            any_invalid = bool(_any(invalid))
            if any_invalid:
                actions = np.where(invalid[:, None], self.prev_action, actions)
        actions = np.minimum(np.maximum(actions, -1.0), 1.0)  # the action box
        energy_before = sim.energy.copy()
        self.apply_action(actions)
        np.subtract(actions, self.prev_action, out=self.action_change)
        self.prev_action[:] = actions
        sim.advance(self.control_period)

        diverged = ~sim.is_finite()
        if _any(diverged):
            sim.clear_non_finite(diverged)
        reached = self.course_update()
        m = self.measure()
        diverged |= self.exceeds_limits(m)
        any_diverged = bool(_any(diverged))
        step_energy = sim.energy - energy_before
        if any_diverged:
            step_energy[diverged] = 0.0
            completed = reached & ~diverged
        else:
            completed = reached
        self.energy += step_energy
        cross = m["cross"]
        progress = self.stats.record(m["progress"], cross)
        terms = self.reward_terms(m, progress, step_energy, completed)
        values = iter(terms.values())
        reward = next(values).copy()
        for term in values:
            reward += term
        if any_invalid:
            reward[invalid] = 0.0
        if any_diverged:
            reward[diverged] = -cfg.divergence_penalty

        ends = np.empty((self.num_envs, 3), dtype=np.bool_)
        episode_ends(
            cross,
            cfg.corridor_half_width,
            diverged,
            completed,
            invalid,
            self.stats.steps,
            self.max_steps,
            ends,
        )
        left_corridor, terminated, truncated = ends[:, 0], ends[:, 1], ends[:, 2]

        obs = self.observe(m)
        if any_diverged:
            obs[diverged] = self.last_obs[diverged]
        self.last_obs[:] = obs
        position = m["position"]
        if self.render_mode:
            for i in range(self.num_envs):
                self.traces[i].append(position[i].copy())
        power = step_energy / self.control_period
        forward_velocity = m["forward_velocity"]
        if any_diverged:
            forward_velocity = np.where(diverged, 0.0, forward_velocity)
        columns = {
            "time": self.stats.time,
            "position": position,
            "along_track": m["progress"],
            "cross_track_error": cross,
            "heading_error": m["heading_error"],
            "forward_velocity": forward_velocity,
            "mean_power": power,
            "energy": self.energy,
            **self.info_columns(m, completed),
            "diverged": diverged,
            "left_corridor": left_corridor,
            "invalid_action": invalid,
        }
        infos = step_infos(columns, terms, diverged | invalid if any_invalid else diverged)
        for i in np.flatnonzero(terminated | truncated):
            metrics = self.stats.metrics(i, self.energy[i], bool(diverged[i]))
            metrics.update(self.episode_extras(i, bool(completed[i])))
            infos[i]["episode_metrics"] = metrics
        return obs.astype(np.float32), reward, terminated, truncated, infos
