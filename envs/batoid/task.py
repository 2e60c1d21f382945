"""The waypoint-following task for B batoid robots: actions, observations, rewards, ends.

Physics: the 3-DOF body of :mod:`envs.batoid.dynamics` driven by the fin thrust map of
:mod:`envs.batoid.thrust` (gait actions) or by fin forces directly (force actions); energy from
the flapper model of :mod:`envs.batoid.actuator` (cycle-mean input power of the commanded gait,
tabulated once). Course geometry and segment switching: :class:`envs.common.path.CourseBatch`.
The gym classes in :mod:`envs.batoid.env` document the interface for users.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
from gymnasium import spaces

from envs.batoid.actuator import GaitErrors, InputPowerTable
from envs.batoid.courses import COURSE_NAMES, course_length, course_waypoints
from envs.batoid.dynamics import DPSI, DX, DY, PSI, STATE_SIZE, BatoidBody, body_velocity
from envs.batoid.params import BodyParams
from envs.batoid.thrust import FinThrustMap, GaitBounds, slip_thrust
from envs.common.episodes import EpisodeStats, step_infos
from envs.common.path import CourseBatch, wrap_angle
from envs.common.validation import require_numbers

# Observation scales: each raw quantity is divided by its scale (order-one inputs).
CROSS_TRACK_SCALE = 1.0  # [m]
VELOCITY_SCALE = 0.2  # [m/s]
YAW_RATE_SCALE = 0.2  # [rad/s]
DISTANCE_SCALE = 10.0  # [m]
OBSERVATION_BOUND = 10.0

ACTION_MODES = ("gait", "force")
N_FINS = 2


@dataclass(frozen=True)
class BatoidTaskConfig:
    """Constructor arguments of ``BatoidWaypoint-v0`` (angles in degrees, SI otherwise)."""

    # Course and start.
    course: str = "random"  # line, square, zigzag or random (drawn by seed)
    waypoints: list | None = None  # a custom course [[x, y], ...]; overrides ``course``
    start_cross_track: float = 1.0  # [m] off the first leg (left positive), fixed starts
    start_heading_deg: float = 45.0  # heading relative to the first leg, fixed starts
    random_start: bool | None = None  # None: random for drawn courses, fixed otherwise
    start_offset_range: tuple[float, float] = (0.5, 1.5)  # [m], random starts (random side)
    start_heading_max_deg: float = 60.0  # random starts
    acceptance_radius: float = 0.5  # [m] around each waypoint
    # Robot and actuation.
    params: dict = field(default_factory=dict)  # BodyParams overrides
    drag_form: str = "thesis"  # or "body" (spec §3)
    action_mode: str = "gait"
    max_amplitude_deg: float = 30.0  # gait actions: A in [0, max]
    frequency_range_hz: tuple[float, float] = (0.8, 2.0)  # gait actions: f in [min, max]
    max_force: float = 1.0  # force actions: F in [0, max] per fin [N]
    actuator_errors: bool = False  # spec §2: achieved gait = commanded with 4 % / 8 % errors
    flapper_form: str = "thesis"  # added-mass term of the power model (spec §1)
    control_period: float = 0.25  # [s] per env step
    dt: float = 0.025  # [s] RK4 step (the thrust map needs <= ~0.03 s)
    # Episode end.
    max_episode_seconds: float | None = None  # None: 60 s + 10 s per metre of course
    corridor_half_width: float = 5.0  # [m] of |cross-track|
    max_speed: float = 2.0  # [m/s] speed above which the simulation counts as diverged
    convergence_band: float = 0.25  # [m], for the convergence-time metric
    # Reward weights (see the env docstring).
    progress_weight: float = 10.0
    cross_track_weight: float = 1.0
    energy_weight: float = 0.01
    completion_bonus: float = 10.0
    divergence_penalty: float = 10.0

    def __post_init__(self) -> None:
        if self.action_mode not in ACTION_MODES:
            raise ValueError(
                f"action_mode must be one of {ACTION_MODES} (got {self.action_mode!r})"
            )
        if self.course not in COURSE_NAMES:
            raise ValueError(f"course must be one of {list(COURSE_NAMES)} (got {self.course!r})")
        if self.waypoints is not None:
            CourseBatch(1, 1.0).set_course(0, np.asarray(self.waypoints, dtype=float))
        positive = (
            "acceptance_radius",
            "max_amplitude_deg",
            "max_force",
            "control_period",
            "dt",
            "corridor_half_width",
            "max_speed",
            "convergence_band",
        )
        require_numbers(self, positive, 0.0, strict=True)
        weights = (
            "progress_weight",
            "cross_track_weight",
            "energy_weight",
            "completion_bonus",
            "divergence_penalty",
        )
        require_numbers(self, weights, 0.0, strict=False)
        if self.max_episode_seconds is not None and not self.max_episode_seconds > 0:
            raise ValueError(f"max_episode_seconds must be > 0 (got {self.max_episode_seconds!r})")
        lo, hi = self.start_offset_range
        if not 0 <= lo <= hi:
            raise ValueError(f"start_offset_range must satisfy 0 <= low <= high (got {lo}, {hi})")
        GaitBounds(math.radians(self.max_amplitude_deg), *self.frequency_range_hz)
        BodyParams(**self.params)

    @property
    def draws_starts(self) -> bool:
        """Whether starts are drawn by seed (default: on drawn courses only)."""
        if self.random_start is not None:
            return self.random_start
        return self.waypoints is None and self.course == "random"

    @property
    def gait_bounds(self) -> GaitBounds:
        return GaitBounds(math.radians(self.max_amplitude_deg), *self.frequency_range_hz)


class BatoidWaypointTask:
    """B batoids, each on its own waypoint course (a batched task of envs.common.vec_env)."""

    def __init__(
        self, config: BatoidTaskConfig, num_envs: int = 1, render_mode: str | None = None
    ) -> None:
        self.config = config
        self.num_envs = num_envs
        self.render_mode = render_mode
        self.control_period = config.control_period
        self.n_substeps = max(1, round(config.control_period / config.dt))
        self.body_params = BodyParams(**config.params)
        self.body = BatoidBody(self.body_params, config.drag_form)
        self.thrust_map = FinThrustMap(body=self.body_params)
        self.bounds = config.gait_bounds
        self.power_table = InputPowerTable(
            form=config.flapper_form,
            max_amplitude=self.bounds.max_amplitude,
            frequency_range=(0.0, self.bounds.max_frequency),
        )
        self.gait_errors = GaitErrors() if config.actuator_errors else None
        self.action_dim = 2 * N_FINS if config.action_mode == "gait" else N_FINS
        self.action_space = spaces.Box(-1.0, 1.0, (self.action_dim,), np.float32)
        self.obs_dim = 11 + self.action_dim
        self.observation_space = spaces.Box(
            -OBSERVATION_BOUND, OBSERVATION_BOUND, (self.obs_dim,), np.float32
        )
        b = num_envs
        self.state = np.zeros((b, STATE_SIZE))
        self.courses = CourseBatch(b, config.acceptance_radius)
        self.rngs = [np.random.default_rng() for _ in range(b)]
        self.errors = np.zeros((b, 2, N_FINS))  # relative (amplitude, frequency) errors per fin
        self.energy = np.zeros(b)
        self.max_steps = np.ones(b, dtype=np.int64)
        self.prev_action = np.zeros((b, self.action_dim))
        self.last_obs = np.zeros((b, self.obs_dim))
        self.fin_forces = np.zeros((b, N_FINS))
        self.surge = np.zeros(b)  # body-frame surge speed at the last measurement [m/s]
        self.gaits = np.zeros((b, 2, N_FINS))  # commanded (amplitude [rad], frequency [Hz])
        self.stats = EpisodeStats(b, config.control_period, config.convergence_band)
        self.traces: list[list[np.ndarray]] = [[] for _ in range(b)]

    # ---- actions -----------------------------------------------------------------------------
    def gait_from_action(self, action: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Normalized [A_L, f_L, A_R, f_R] -> amplitudes [rad] and frequencies [Hz], (B, 2)."""
        unit = 0.5 * (action + 1.0)
        b = self.bounds
        amplitude = unit[:, 0::2] * b.max_amplitude
        frequency = b.min_frequency + unit[:, 1::2] * (b.max_frequency - b.min_frequency)
        return amplitude, frequency

    def action_from_gait(self, amplitude: np.ndarray, frequency: np.ndarray) -> np.ndarray:
        """Inverse of :meth:`gait_from_action` (clipped to the action box)."""
        b = self.bounds
        action = np.empty(amplitude.shape[:-1] + (2 * N_FINS,))
        action[..., 0::2] = 2.0 * amplitude / b.max_amplitude - 1.0
        action[..., 1::2] = (
            2.0 * (frequency - b.min_frequency) / (b.max_frequency - b.min_frequency) - 1.0
        )
        return np.clip(action, -1.0, 1.0)

    def _actuate(self, action: np.ndarray, surge: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Fin-law coefficients (stall force, 1/slip speed) held over the step, (B, 2) each.

        Both modes drive the fins through a gait, stored as the commanded gait: in force mode
        the thrust map inverts the requested forces at the current surge speed (the closest
        achievable where a fin cannot give them), so the top speed is the fins' in both modes.
        """
        if self.config.action_mode == "gait":
            amplitude, frequency = self.gait_from_action(action)
        else:
            requested = 0.5 * (action + 1.0) * self.config.max_force
            amplitude, frequency = self.thrust_map.gait_for_force(
                requested, surge[:, None], self.bounds
            )
        self.gaits[:, 0], self.gaits[:, 1] = amplitude, frequency
        if self.gait_errors is not None:
            amplitude, frequency = GaitErrors.apply(
                amplitude, frequency, (self.errors[:, 0], self.errors[:, 1])
            )
        return self.thrust_map.law_coefficients(amplitude, frequency)

    # ---- measurements ------------------------------------------------------------------------
    def _measure(self) -> dict[str, np.ndarray]:
        position = self.state[:, [0, 2]]
        along, cross, segment_heading, _ = self.courses.errors(position)
        heading_error = wrap_angle(self.state[:, PSI] - segment_heading)
        surge, sway = body_velocity(self.state)
        self.surge = surge
        to_target = self.courses.target() - position
        bearing = wrap_angle(np.arctan2(to_target[:, 1], to_target[:, 0]) - self.state[:, PSI])
        return {
            "position": position,
            "cross": cross,
            "heading_error": heading_error,
            "surge": surge,
            "sway": sway,
            "distance": np.hypot(to_target[:, 0], to_target[:, 1]),
            "bearing": bearing,
            "turn": self.courses.next_turn(),
            "progress": self.courses.progress(position, along),
        }

    def _observe(self, m: dict[str, np.ndarray]) -> np.ndarray:
        obs = np.column_stack(
            [
                m["cross"] / CROSS_TRACK_SCALE,
                np.sin(m["heading_error"]),
                np.cos(m["heading_error"]),
                m["surge"] / VELOCITY_SCALE,
                m["sway"] / VELOCITY_SCALE,
                self.state[:, DPSI] / YAW_RATE_SCALE,
                m["distance"] / DISTANCE_SCALE,
                np.sin(m["bearing"]),
                np.cos(m["bearing"]),
                np.sin(m["turn"]),
                np.cos(m["turn"]),
                self.prev_action,
            ]
        )
        return np.clip(obs, -OBSERVATION_BOUND, OBSERVATION_BOUND)

    # ---- episodes ----------------------------------------------------------------------------
    def _new_episode(self, i: int) -> None:
        cfg = self.config
        rng = self.rngs[i]
        waypoints = (
            np.asarray(cfg.waypoints, dtype=float)
            if cfg.waypoints is not None
            else course_waypoints(cfg.course, rng)
        )
        self.courses.set_course(i, waypoints)
        if cfg.draws_starts:
            offset = rng.uniform(*cfg.start_offset_range) * rng.choice((-1.0, 1.0))
            heading = math.radians(
                rng.uniform(-cfg.start_heading_max_deg, cfg.start_heading_max_deg)
            )
        else:
            offset, heading = cfg.start_cross_track, math.radians(cfg.start_heading_deg)
        leg = waypoints[1] - waypoints[0]
        leg_angle = math.atan2(leg[1], leg[0])
        normal = np.array([-math.sin(leg_angle), math.cos(leg_angle)])
        x, y = waypoints[0] + offset * normal
        self.state[i] = [x, 0.0, y, 0.0, leg_angle + heading, 0.0]  # at rest
        seconds = cfg.max_episode_seconds or 60.0 + 10.0 * course_length(waypoints)
        self.max_steps[i] = max(1, round(seconds / cfg.control_period))
        if self.gait_errors is not None:
            self.errors[i] = np.stack(self.gait_errors.sample(rng, (N_FINS,)))
        self.energy[i] = 0.0
        self.traces[i] = [self.state[i, [0, 2]].copy()]

    def reset(self, indices: np.ndarray, seeds: Sequence[int | None]) -> np.ndarray:
        indices = np.asarray(indices)
        for i, seed in zip(indices, seeds, strict=True):
            if seed is not None:
                self.rngs[i] = np.random.default_rng(seed)
            self._new_episode(int(i))
        self.prev_action[indices] = -1.0  # fins at rest (A = 0; F = 0)
        self.fin_forces[indices] = 0.0
        self.gaits[indices] = 0.0
        m = self._measure()
        self.stats.reset(indices, m["progress"][indices], m["cross"][indices])
        obs = self._observe(m)
        self.last_obs[indices] = obs[indices]
        return obs[indices].astype(np.float32)

    def step(self, actions: np.ndarray):
        cfg = self.config
        dt = self.control_period
        actions = np.clip(
            np.asarray(actions, dtype=np.float64).reshape(self.num_envs, self.action_dim), -1, 1
        )
        stall, inv_slip = self._actuate(actions, self.surge)
        self.prev_action[:] = actions
        self.body.step_fin_law(self.state, stall, inv_slip, cfg.dt, self.n_substeps)
        power = self.power_table(self.gaits[:, 0], self.gaits[:, 1]).sum(axis=1)  # both fins [W]

        finite = np.isfinite(self.state).all(axis=1)
        speed = np.hypot(self.state[:, DX], self.state[:, DY])
        diverged = ~(finite & (speed <= cfg.max_speed))
        if diverged.any():
            self.state[diverged] = np.nan_to_num(
                self.state[diverged], nan=0.0, posinf=0.0, neginf=0.0
            )
        step_energy = np.where(diverged, 0.0, power * dt)
        self.energy += step_energy
        position = self.state[:, [0, 2]]
        completed = self.courses.update(position) & ~diverged
        m = self._measure()
        self.fin_forces = slip_thrust(stall, inv_slip, m["surge"][:, None])
        progress = self.stats.record(m["progress"], m["cross"])
        terms = {
            "progress": cfg.progress_weight * progress,
            "cross_track": -cfg.cross_track_weight * np.abs(m["cross"]) * dt,
            "energy": -cfg.energy_weight * step_energy,
            "completion": cfg.completion_bonus * completed,
        }
        reward = np.where(diverged, -cfg.divergence_penalty, sum(terms.values()))
        left_corridor = ~diverged & ~completed & (np.abs(m["cross"]) > cfg.corridor_half_width)
        terminated = diverged | left_corridor | completed
        truncated = ~terminated & (self.stats.steps >= self.max_steps)

        obs = self._observe(m)
        obs[diverged] = self.last_obs[diverged]
        self.last_obs[:] = obs
        time = self.stats.time
        if self.render_mode:
            for i in range(self.num_envs):
                self.traces[i].append(position[i].copy())
        columns = {
            "time": time,
            "position": position,
            "cross_track_error": m["cross"],
            "heading_error": m["heading_error"],
            "along_track": m["progress"],
            "forward_velocity": m["surge"],
            "segment": self.courses.segment,
            "fin_forces": self.fin_forces,
            "fin_amplitudes": self.gaits[:, 0],
            "fin_frequencies": self.gaits[:, 1],
            "mean_power": np.where(diverged, 0.0, power),
            "energy": self.energy,
            "completed": completed,
            "diverged": diverged,
            "left_corridor": left_corridor,
        }
        infos = step_infos(columns, terms, diverged)
        for i in np.flatnonzero(terminated | truncated):
            metrics = self.stats.metrics(i, self.energy[i], bool(diverged[i]))
            metrics["completed"] = bool(completed[i])
            metrics["time_to_finish_s"] = float(time[i]) if completed[i] else None
            infos[i]["episode_metrics"] = metrics
        return obs.astype(np.float32), reward, terminated, truncated, infos

    # ---- rendering ---------------------------------------------------------------------------
    def render(self, index: int) -> np.ndarray:
        from envs.batoid.render import render_frame

        return render_frame(self, index)

    def close(self) -> None:
        from envs.common.render import close_figure

        close_figure(self)
