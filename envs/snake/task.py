"""The straight-path-following task for B snake robots: actions, observations, rewards, ends.

The physics is :class:`envs.snake.simulator.SnakeSimulator`; this module only turns actions
into gait settings (spec §6: the joint offset phi_0 steers, omega sets the speed), measures the
robots against the path (spec §7-§8) and decides when episodes end. The gym classes in
:mod:`envs.snake.env` document the interface for users.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
from gymnasium import spaces

from envs.common.episodes import EpisodeStats, step_infos
from envs.common.path import Segment, wrap_angle
from envs.common.validation import require_numbers
from envs.snake.gait import REFERENCE_GAITS, Gait
from envs.snake.params import PRESET_FOR_GAIT, SnakeParams
from envs.snake.scenarios import RandomStarts, StartState, get_scenario
from envs.snake.simulator import SnakeSimulator

# Observation scales: each raw quantity is divided by its scale (order-one inputs).
CROSS_TRACK_SCALE = 1.0  # [m]
JOINT_RATE_SCALE = 2.0  # [rad/s]
VELOCITY_SCALE = 0.2  # [m/s]
OBSERVATION_BOUND = 10.0  # observations are clipped to +-this

ACTION_MODES = ("gait", "joint")


@dataclass(frozen=True)
class SnakeTaskConfig:
    """Constructor arguments of ``SnakePathFollowing-v0`` (angles in degrees, SI otherwise)."""

    # Robot and gait (spec §1, §6). None = the scenario's gait (else lateral), its reference
    # alpha/omega/delta and its identified preset.
    gait: str | None = None
    alpha_deg: float | None = None
    omega_deg_s: float | None = None
    delta_deg: float | None = None
    preset: str | None = None
    params: dict = field(default_factory=dict)  # SnakeParams overrides, e.g. {"n": 6}
    joint_mode: str = "pfl"
    integrator: str | None = None
    dt: float | None = None  # integration step [s]
    # Actions.
    action_mode: str = "gait"
    modulate_frequency: bool = False
    omega_range_deg_s: tuple[float, float] = (60.0, 180.0)
    phi0_max_deg: float = 30.0
    joint_offset_max_deg: float = 30.0
    control_period: float = 0.1  # [s] per env step
    # Path and starts.
    path_angle_deg: float = 0.0
    path_offset: float = 0.0  # [m], along the path's left normal
    scenario: str | None = None  # one of envs.snake.scenarios.PAPER_SCENARIOS
    start_offset_range: tuple[float, float] = (0.0, 2.5)  # [m]
    start_heading_max_deg: float = 100.0
    current: tuple[float, float] = (0.0, 0.0)  # constant current, world frame [m/s]
    random_current_max: float = 0.0  # [m/s]; > 0 adds a random current to random starts
    # Episode end.
    max_episode_seconds: float = 90.0
    corridor_half_width: float = 5.0  # [m] of |cross-track|
    max_speed: float = 2.0  # [m/s] CM speed above which the simulation counts as diverged
    max_link_rate: float = 30.0  # [rad/s]
    convergence_band: float = 0.1  # [m], for the convergence-time metric (spec §8)
    # Reward weights (see the env docstring).
    progress_weight: float = 10.0
    cross_track_weight: float = 1.0
    heading_weight: float = 0.1
    energy_weight: float = 0.02
    divergence_penalty: float = 10.0

    def __post_init__(self) -> None:
        if self.action_mode not in ACTION_MODES:
            raise ValueError(
                f"action_mode must be one of {ACTION_MODES} (got {self.action_mode!r})"
            )
        if self.gait is not None and self.gait not in REFERENCE_GAITS:
            raise ValueError(f"gait must be one of {sorted(REFERENCE_GAITS)} (got {self.gait!r})")
        if self.scenario is not None:
            get_scenario(self.scenario)
        positive = (
            "control_period",
            "max_episode_seconds",
            "corridor_half_width",
            "max_speed",
            "max_link_rate",
            "convergence_band",
            "phi0_max_deg",
            "joint_offset_max_deg",
        )
        require_numbers(self, positive, 0.0, strict=True)
        weights = (
            "progress_weight",
            "cross_track_weight",
            "heading_weight",
            "energy_weight",
            "divergence_penalty",
            "random_current_max",
        )
        require_numbers(self, weights, 0.0, strict=False)
        lo, hi = self.omega_range_deg_s
        if not 0 < lo < hi:
            raise ValueError(f"omega_range_deg_s must satisfy 0 < low < high (got {lo}, {hi})")
        if len(self.current) != 2 or not all(math.isfinite(c) for c in self.current):
            raise ValueError(f"current must be two finite numbers [m/s] (got {self.current!r})")

    @property
    def gait_kind(self) -> str:
        if self.gait is not None:
            return self.gait
        return get_scenario(self.scenario).gait if self.scenario else "lateral"

    def base_gait(self) -> Gait:
        ref = REFERENCE_GAITS[self.gait_kind]
        return Gait.from_degrees(
            self.gait_kind,
            ref["alpha_deg"] if self.alpha_deg is None else self.alpha_deg,
            ref["omega_deg_s"] if self.omega_deg_s is None else self.omega_deg_s,
            ref["delta_deg"] if self.delta_deg is None else self.delta_deg,
        )

    def snake_params(self) -> SnakeParams:
        return SnakeParams.from_preset(
            self.preset or PRESET_FOR_GAIT[self.gait_kind], **self.params
        )

    def path(self) -> Segment:
        return Segment.offset_line(math.radians(self.path_angle_deg), self.path_offset)


class SnakePathTask:
    """B snake robots following one straight path (the batched task of envs.common.vec_env)."""

    def __init__(
        self, config: SnakeTaskConfig, num_envs: int = 1, render_mode: str | None = None
    ) -> None:
        self.config = config
        self.num_envs = num_envs
        self.render_mode = render_mode
        self.params = config.snake_params()
        self.gait = config.base_gait()
        self.path = config.path()
        self.control_period = config.control_period
        self.sim = SnakeSimulator(
            self.params, num_envs, config.joint_mode, config.integrator, config.dt
        )
        self.sim.set_gait(self.gait)
        n = self.params.n
        self.phi0_max = math.radians(config.phi0_max_deg)
        self.joint_offset_max = math.radians(config.joint_offset_max_deg)
        lo, hi = (math.radians(w) for w in config.omega_range_deg_s)
        self.omega_mid, self.omega_half = 0.5 * (hi + lo), 0.5 * (hi - lo)
        if config.modulate_frequency and not lo <= self.gait.omega <= hi:
            raise ValueError("the gait's omega lies outside omega_range_deg_s")
        if config.action_mode == "gait":
            action_dim = 2 if config.modulate_frequency else 1
        else:
            action_dim = n - 1 + (1 if config.modulate_frequency else 0)
        self.action_dim = action_dim
        self.action_space = spaces.Box(-1.0, 1.0, (action_dim,), np.float32)
        self.obs_dim = 5 + 2 * (n - 1) + 2 + action_dim
        self.observation_space = spaces.Box(
            -OBSERVATION_BOUND, OBSERVATION_BOUND, (self.obs_dim,), np.float32
        )
        self.random_starts = RandomStarts(
            tuple(config.start_offset_range),
            math.radians(config.start_heading_max_deg),
            config.random_current_max,
        )
        self.max_steps = max(1, round(config.max_episode_seconds / config.control_period))
        b = num_envs
        self.rngs = [np.random.default_rng() for _ in range(b)]
        self.prev_action = np.zeros((b, action_dim))
        self.last_obs = np.zeros((b, self.obs_dim))
        self.stats = EpisodeStats(b, config.control_period, config.convergence_band)
        self.traces: list[list[np.ndarray]] = [[] for _ in range(b)]

    # ---- action -> gait ----------------------------------------------------------------------
    def nominal_action(self) -> np.ndarray:
        """The action that keeps the base gait unchanged (zero offsets, nominal omega)."""
        action = np.zeros(self.action_dim)
        if self.config.modulate_frequency:
            action[-1] = (self.gait.omega - self.omega_mid) / self.omega_half
        return action

    def _apply_action(self, action: np.ndarray) -> None:
        if self.config.action_mode == "gait":
            self.sim.joint_offset[:] = action[:, :1] * self.phi0_max  # phi_0, spec §6
        else:
            n_joints = self.params.n - 1
            self.sim.joint_offset[:] = action[:, :n_joints] * self.joint_offset_max
        if self.config.modulate_frequency:
            self.sim.omega[:] = self.omega_mid + action[:, -1] * self.omega_half

    # ---- measurements ------------------------------------------------------------------------
    def _path_state(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Along-track, cross-track [m] and heading error [rad] of every robot."""
        coords = self.path.to_frame(self.sim.position)
        return coords[:, 0], coords[:, 1], wrap_angle(self.path.heading_error(self.sim.heading))

    def _observe(self, cross: np.ndarray, heading_error: np.ndarray) -> np.ndarray:
        sim = self.sim
        velocity = self.path.vector_to_frame(sim.velocity) / VELOCITY_SCALE
        obs = np.concatenate(
            [
                (cross / CROSS_TRACK_SCALE)[:, None],
                np.sin(heading_error)[:, None],
                np.cos(heading_error)[:, None],
                np.sin(sim.phase)[:, None],
                np.cos(sim.phase)[:, None],
                sim.joint_angles,
                sim.joint_rates / JOINT_RATE_SCALE,
                velocity,
                self.prev_action,
            ],
            axis=1,
        )
        return np.clip(obs, -OBSERVATION_BOUND, OBSERVATION_BOUND)

    # ---- episodes ----------------------------------------------------------------------------
    def _start_state(self, index: int) -> StartState:
        if self.config.scenario is not None:
            start = get_scenario(self.config.scenario).start
        else:
            start = self.random_starts.sample(self.rngs[index])
        current = np.asarray(self.config.current) + np.asarray(start.current)
        return StartState(start.cross_track, start.heading, tuple(current))

    def reset(self, indices: np.ndarray, seeds: Sequence[int | None]) -> np.ndarray:
        indices = np.asarray(indices)
        for i, seed in zip(indices, seeds, strict=True):
            if seed is not None:
                self.rngs[i] = np.random.default_rng(seed)
            start = self._start_state(i)
            self.sim.reset(
                i,
                heading=self.path.angle + start.heading,
                position=self.path.from_frame(np.array([0.0, start.cross_track])),
                current=start.current,
            )
            self.traces[i] = []
        self.sim.set_gait(self.gait, indices)
        self.prev_action[indices] = self.nominal_action()
        self._apply_action(self.prev_action)
        along, cross, heading_error = self._path_state()
        self.stats.reset(indices, along[indices], cross[indices])
        obs = self._observe(cross, heading_error)
        self.last_obs[indices] = obs[indices]
        if self.render_mode:
            for i in indices:
                self.traces[i].append(self.sim.position[i].copy())
        return obs[indices].astype(np.float32)

    def step(self, actions: np.ndarray):
        cfg = self.config
        dt = self.control_period
        actions = np.clip(
            np.asarray(actions, dtype=np.float64).reshape(self.num_envs, self.action_dim), -1, 1
        )
        energy_before = self.sim.energy.copy()
        self._apply_action(actions)
        self.prev_action[:] = actions
        self.sim.advance(dt)

        sim = self.sim
        finite = sim.is_finite()
        speed = np.linalg.norm(np.where(finite[:, None], sim.velocity, 0.0), axis=1)
        link_rate = np.abs(np.where(finite[:, None], sim.dtheta, 0.0)).max(axis=1)
        diverged = ~finite | (speed > cfg.max_speed) | (link_rate > cfg.max_link_rate)
        if diverged.any():
            # Keep NaNs away from the agent: park diverged robots at their reset state's origin.
            sim.y[diverged] = np.nan_to_num(sim.y[diverged], nan=0.0, posinf=0.0, neginf=0.0)
        along, cross, heading_error = self._path_state()
        step_energy = np.where(diverged, 0.0, sim.energy - energy_before)
        progress = self.stats.record(along, cross)
        terms = {
            "progress": cfg.progress_weight * progress,
            "cross_track": -cfg.cross_track_weight * np.abs(cross) * dt,
            "heading": -cfg.heading_weight * (1.0 - np.cos(heading_error)) * dt,
            "energy": -cfg.energy_weight * step_energy,
        }
        reward = sum(terms.values())
        reward = np.where(diverged, -cfg.divergence_penalty, reward)

        time = self.stats.time
        left_corridor = ~diverged & (np.abs(cross) > cfg.corridor_half_width)
        terminated = diverged | left_corridor
        truncated = ~terminated & (self.stats.steps >= self.max_steps)

        obs = self._observe(cross, heading_error)
        obs[diverged] = self.last_obs[diverged]
        self.last_obs[:] = obs
        if self.render_mode:
            for i in range(self.num_envs):
                self.traces[i].append(sim.position[i].copy())
        power = step_energy / dt
        columns = {
            "time": time,
            "cross_track_error": cross,
            "heading_error": heading_error,
            "along_track": along,
            "position": sim.position,
            "joint_offset": sim.joint_offset.mean(axis=1),
            "omega": sim.omega,
            "forward_velocity": np.where(diverged, 0.0, sim.forward_velocity),
            "mean_power": power,
            "energy": sim.energy,
            "diverged": diverged,
            "left_corridor": left_corridor,
        }
        infos = step_infos(columns, terms, diverged)
        for i in np.flatnonzero(terminated | truncated):
            infos[i]["episode_metrics"] = self.stats.metrics(i, sim.energy[i], bool(diverged[i]))
        return obs.astype(np.float32), reward, terminated, truncated, infos

    # ---- rendering ---------------------------------------------------------------------------
    def render(self, index: int) -> np.ndarray:
        from envs.snake.render import render_frame

        return render_frame(self, index)

    def close(self) -> None:
        from envs.common.render import close_figure

        close_figure(self)
