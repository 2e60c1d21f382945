"""The waypoint-following task for B batoid robots: actions, observations, rewards, ends.

Physics: :class:`envs.batoid.simulator.BatoidSimulator` (the 3-DOF body driven through the
fin thrust map; energy from the flapper model), which this task commands by gaits (gait
actions) or by fin forces that it inverts to gaits (force actions). Course geometry and
segment switching: :class:`envs.common.path.CourseBatch`. The step itself is the shared
skeleton :class:`envs.common.task.PathTask`. The gym classes in :mod:`envs.batoid.env` document
the interface for users.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np
from numba import njit

from envs.batoid.actuator import N_FINS, GaitErrors
from envs.batoid.courses import COURSE_NAMES, course_length, course_waypoints
from envs.batoid.dynamics import DPSI, DRAG_FORMS, PSI, body_velocity
from envs.batoid.params import BodyParams
from envs.batoid.sensing import ESTIMATORS, SensedState
from envs.batoid.sensors import SensorConfig
from envs.batoid.simulator import BatoidPhysics, BatoidSimulator
from envs.batoid.thrust import GaitBounds
from envs.common.metrics import corner_excursion, corner_overshoot, corner_overshoot_stats
from envs.common.observation import ObservationField, ObservationLayout
from envs.common.path import CourseBatch
from envs.common.task import (
    CROSS_INTEGRAL_SCALE,
    OBSERVATION_BOUND,
    PathTask,
    integrate_cross_track,
)
from envs.common.validation import check_number, check_overrides, check_range, require_numbers

# Observation scales: each raw quantity is divided by its scale (order-one inputs).
CROSS_TRACK_SCALE = 1.0  # [m]
VELOCITY_SCALE = 0.2  # [m/s]
YAW_RATE_SCALE = 0.2  # [rad/s]
DISTANCE_SCALE = 10.0  # [m]
FIN_ERROR_SCALE = 0.1  # [-] relative gait error (the errors' sigma: 0.05 and 0.10)
# The fin error estimate's prior weight (a command of this size, squared, read as error-free):
# the estimate starts at 0 and moves to the encoders' least-squares value as commands add up.
FIN_ERROR_PRIOR = (math.radians(2.0) ** 2, 0.1**2)  # amplitude [rad^2], frequency [Hz^2]
_FIN_ERROR_PRIORS = np.tile(FIN_ERROR_PRIOR, N_FINS)  # per column [A_L, f_L, A_R, f_R]

ACTION_MODES = ("gait", "force")
FLAPPER_FORMS = ("thesis", "physical")
# Bounds of the time arguments (see envs.snake.task): they bound the work of one step.
MAX_CONTROL_PERIOD = 2.0  # [s]
MIN_INTEGRATION_STEP = 1e-4  # [s]
MAX_EPISODE_SECONDS = 86400.0  # [s]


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
    drag_form: str = "thesis"  # or "body" (docs/batoid.md, Cloitre 2013 sec. 2.4.1)
    action_mode: str = "gait"
    max_amplitude_deg: float = 30.0  # gait actions: A in [0, max]
    frequency_range_hz: tuple[float, float] = (0.8, 2.0)  # gait actions: f in [min, max]
    max_force: float = 1.0  # force actions: F in [0, max] per fin [N]
    actuator_errors: bool | None = None  # 4 % / 8 % gait errors (Cloitre 2013); None: = sensing
    flapper_form: str = "thesis"  # added-mass term of the power model (docs/batoid.md)
    control_period: float = 0.25  # [s] per env step
    dt: float = 0.025  # [s] RK4 step (the thrust map needs <= ~0.03 s)
    # Sensing (docs/sensing.md): the policy observes the estimate, not the true state.
    sensors: bool | dict = False  # True, or SensorConfig overrides (sensing on); False: off
    estimator: str = "ekf"  # the state estimator under sensing
    # [m] under sensing: the estimate's legs switch only this far past a waypoint's normal
    # line (or this much inside its acceptance circle), 0: the true course's rule
    estimate_switch_margin: float = 0.0
    estimate_margin_on_line: bool = True  # False: the margin shrinks the circle only
    # k > 0: the margin grows by k times the estimate's position sigma (worst axis) per step
    estimate_margin_sigmas: float = 0.0
    # (lo, hi): k drawn per episode, uniform in [lo, hi] (replaces estimate_margin_sigmas), so
    # that training sees the legs switch late as well as early; None: the fixed k above
    estimate_margin_sigmas_range: tuple[float, float] | None = None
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
    corridor_penalty: float = 0.0  # on the step that leaves the corridor (0: off)
    overshoot_weight: float = 0.0  # per metre-second off a corner's legs, till back (0: off)
    time_weight: float = 0.0  # per second of the episode, a price on slow swimming (0: off)
    action_rate_weight: float = 0.0  # per (change of the normalized action)^2 per second
    # Observation extras (appended after previous_action; off: the 11 + k features).
    cross_track_integral: bool = False  # integral of the cross-track error on the current leg
    cross_track_integral_band: float = 0.3  # [m] its soft anti-windup band b
    fin_error_estimate: bool = False  # each fin's relative gait errors, from the encoders

    def __post_init__(self) -> None:
        if self.action_mode not in ACTION_MODES:
            raise ValueError(
                f"action_mode must be one of {ACTION_MODES} (got {self.action_mode!r})"
            )
        if self.course not in COURSE_NAMES:
            raise ValueError(f"course must be one of {list(COURSE_NAMES)} (got {self.course!r})")
        if self.drag_form not in DRAG_FORMS:
            raise ValueError(
                f"drag_form must be one of {sorted(DRAG_FORMS)} (got {self.drag_form!r})"
            )
        if self.flapper_form not in FLAPPER_FORMS:
            raise ValueError(
                f"flapper_form must be one of {FLAPPER_FORMS} (got {self.flapper_form!r})"
            )
        for name in ("cross_track_integral", "fin_error_estimate", "estimate_margin_on_line"):
            if not isinstance(getattr(self, name), bool):
                raise ValueError(f"{name} must be true or false (got {getattr(self, name)!r})")
        for name in ("actuator_errors", "random_start"):
            value = getattr(self, name)
            if not (isinstance(value, bool) or value is None):
                raise ValueError(f"{name} must be true, false or null (got {value!r})")
        if not isinstance(self.sensors, bool | Mapping):
            raise ValueError(
                f"sensors must be true, false or a mapping of SensorConfig fields "
                f"(got {self.sensors!r})"
            )
        if self.estimator not in ESTIMATORS:
            raise ValueError(f"estimator must be one of {ESTIMATORS} (got {self.estimator!r})")
        if self.waypoints is not None:
            try:
                CourseBatch(1, 1.0).set_course(0, np.asarray(self.waypoints, dtype=float))
            except (ValueError, TypeError) as err:
                raise ValueError(f"waypoints: {err}") from None
        check_number("start_cross_track", self.start_cross_track, -1e3, 1e3)
        check_number("start_heading_deg", self.start_heading_deg, -360.0, 360.0)
        check_number("start_heading_max_deg", self.start_heading_max_deg, 0.0, 180.0)
        check_range("start_offset_range", self.start_offset_range, 0.0)
        check_number("max_amplitude_deg", self.max_amplitude_deg, 0.0, 89.0, True)
        check_range("frequency_range_hz", self.frequency_range_hz, 0.0, strict=True)
        check_number("estimate_switch_margin", self.estimate_switch_margin, 0.0, 10.0)
        check_number("estimate_margin_sigmas", self.estimate_margin_sigmas, 0.0, 10.0)
        if self.estimate_margin_sigmas_range is not None:
            check_range(
                "estimate_margin_sigmas_range", self.estimate_margin_sigmas_range, 0.0, high=10.0
            )
        check_number("control_period", self.control_period, 0.0, MAX_CONTROL_PERIOD, True)
        check_number("dt", self.dt, MIN_INTEGRATION_STEP, self.control_period)
        check_number(
            "max_episode_seconds",
            self.max_episode_seconds,
            0.0,
            MAX_EPISODE_SECONDS,
            strict_low=True,
            optional=True,
        )
        positive = (
            "acceptance_radius",
            "max_force",
            "corridor_half_width",
            "max_speed",
            "convergence_band",
            "cross_track_integral_band",
        )
        require_numbers(self, positive, 0.0, strict=True)
        weights = (
            "progress_weight",
            "cross_track_weight",
            "energy_weight",
            "completion_bonus",
            "divergence_penalty",
            "corridor_penalty",
            "overshoot_weight",
            "time_weight",
            "action_rate_weight",
        )
        require_numbers(self, weights, 0.0, strict=False)
        try:
            GaitBounds(math.radians(self.max_amplitude_deg), *self.frequency_range_hz)
        except ValueError as err:
            raise ValueError(f"frequency_range_hz: {err}") from None
        self.body_params()  # params.<field> errors
        sensors = self.sensor_config()  # sensors.<field> errors
        if sensors is not None and sensors.gps_rate_hz * self.control_period > 1 + 1e-9:
            raise ValueError(
                f"sensors.gps_rate_hz must be <= 1 / control_period = "
                f"{1 / self.control_period:g} Hz (got {sensors.gps_rate_hz!r})"
            )

    def body_params(self) -> BodyParams:
        return check_overrides("params", self.params, BodyParams, BodyParams)

    def sensor_config(self) -> SensorConfig | None:
        """The sensor model under sensing (``sensors`` true or a mapping), else None."""
        if self.sensors is False:
            return None
        overrides = {} if self.sensors is True else self.sensors
        return check_overrides("sensors", overrides, SensorConfig, SensorConfig)

    @property
    def gait_errors_on(self) -> bool:
        """Whether the fins miss their gait (``actuator_errors``; default: with sensing)."""
        if self.actuator_errors is not None:
            return self.actuator_errors
        return self.sensors is not False

    @property
    def draws_starts(self) -> bool:
        """Whether starts are drawn by seed (default: on drawn courses only)."""
        if self.random_start is not None:
            return self.random_start
        return self.waypoints is None and self.course == "random"

    @property
    def action_dim(self) -> int:
        """Length of an action: [A_L, f_L, A_R, f_R] (gait) or [F_L, F_R] (force)."""
        return 2 * N_FINS if self.action_mode == "gait" else N_FINS

    @property
    def gait_bounds(self) -> GaitBounds:
        return GaitBounds(math.radians(self.max_amplitude_deg), *self.frequency_range_hz)


def observation_layout(
    action_dim: int, cross_track_integral: bool = False, fin_error_estimate: bool = False
) -> ObservationLayout:
    """The observation of ``BatoidWaypoint-v0`` with ``action_dim`` actions; the two extras,
    when on, follow ``previous_action`` (so the first 11 + k columns never move)."""
    F = ObservationField
    extras = []
    if cross_track_integral:
        extras.append(
            F(
                "cross_track_integral",
                1,
                scale=CROSS_INTEGRAL_SCALE,
                unit="m s",
                description="integral of e b^2 / (b^2 + e^2) on the current leg, b the band",
            )
        )
    if fin_error_estimate:
        extras.append(
            F(
                "fin_gait_error",
                2 * N_FINS,
                scale=FIN_ERROR_SCALE,
                description="relative amplitude and frequency error [e_A, e_f] per fin (L, R)",
            )
        )
    return ObservationLayout(
        [
            F(
                "cross_track_error",
                1,
                scale=CROSS_TRACK_SCALE,
                unit="m",
                description="to the current leg, left positive",
            ),
            F("heading_error", 2, "sincos", unit="rad", description="psi - leg direction"),
            F(
                "body_velocity",
                2,
                scale=VELOCITY_SCALE,
                unit="m/s",
                description="surge u and sway v, body frame",
            ),
            F("yaw_rate", 1, scale=YAW_RATE_SCALE, unit="rad/s"),
            F(
                "waypoint_distance",
                1,
                scale=DISTANCE_SCALE,
                unit="m",
                description="to the next waypoint",
            ),
            F(
                "waypoint_bearing",
                2,
                "sincos",
                unit="rad",
                description="of the next waypoint, relative to the heading",
            ),
            F(
                "next_turn",
                2,
                "sincos",
                unit="rad",
                description="turn at the next waypoint (0 on the last leg)",
            ),
            F("previous_action", action_dim, description="the last action, as sent (clipped)"),
            *extras,
        ]
    )


# Columns of the measurement the compiled kernel returns besides the observation.
HEADING_ERROR, DISTANCE, BEARING = range(3)


@njit(cache=True)
def _observe(
    cross,
    heading,
    leg_heading,
    surge,
    sway,
    yaw_rate,
    position,
    target,
    turn,
    prev_action,
    obs,
    out,
):
    """Heading error and the next waypoint's distance and bearing (``out[b]``, wrapped angles),
    and the observation (``obs[b]``, in the order of :func:`observation_layout`; tests check
    it against ``ObservationLayout.encode``), clipped to +-OBSERVATION_BOUND. One compiled
    pass over the simulator's and the course's read-outs."""
    two_pi = 2.0 * math.pi
    for b in range(cross.shape[0]):
        heading_error = (heading[b] - leg_heading[b] + math.pi) % two_pi - math.pi
        dx = target[b, 0] - position[b, 0]
        dy = target[b, 1] - position[b, 1]
        bearing = (math.atan2(dy, dx) - heading[b] + math.pi) % two_pi - math.pi
        distance = math.sqrt(dx * dx + dy * dy)
        out[b, HEADING_ERROR] = heading_error
        out[b, DISTANCE] = distance
        out[b, BEARING] = bearing
        row = obs[b]
        row[0] = cross[b] / CROSS_TRACK_SCALE
        row[1] = math.sin(heading_error)
        row[2] = math.cos(heading_error)
        row[3] = surge[b] / VELOCITY_SCALE
        row[4] = sway[b] / VELOCITY_SCALE
        row[5] = yaw_rate[b] / YAW_RATE_SCALE
        row[6] = distance / DISTANCE_SCALE
        row[7] = math.sin(bearing)
        row[8] = math.cos(bearing)
        row[9] = math.sin(turn[b])
        row[10] = math.cos(turn[b])
        for i in range(prev_action.shape[1]):
            row[11 + i] = prev_action[b, i]
        for i in range(11 + prev_action.shape[1]):
            row[i] = min(max(row[i], -OBSERVATION_BOUND), OBSERVATION_BOUND)


def gait_from_action(bounds: GaitBounds, action: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Normalized gait actions [A_L, f_L, A_R, f_R] -> amplitudes [rad], frequencies [Hz]."""
    unit = 0.5 * (action + 1.0)
    amplitude = unit[..., 0::2] * bounds.max_amplitude
    span = bounds.max_frequency - bounds.min_frequency
    return amplitude, bounds.min_frequency + unit[..., 1::2] * span


def action_from_gait(
    bounds: GaitBounds, amplitude: np.ndarray, frequency: np.ndarray
) -> np.ndarray:
    """Inverse of :func:`gait_from_action` (clipped to the action box)."""
    action = np.empty(np.shape(amplitude)[:-1] + (2 * N_FINS,))
    action[..., 0::2] = 2.0 * amplitude / bounds.max_amplitude - 1.0
    span = bounds.max_frequency - bounds.min_frequency
    action[..., 1::2] = 2.0 * (frequency - bounds.min_frequency) / span - 1.0
    return np.clip(action, -1.0, 1.0)


class BatoidWaypointTask(PathTask):
    """B batoids, each on its own waypoint course (a batched task of envs.common.vec_env)."""

    def __init__(
        self, config: BatoidTaskConfig, num_envs: int = 1, render_mode: str | None = None
    ) -> None:
        self.body_params = config.body_params()
        self.bounds = config.gait_bounds
        self.sim: BatoidPhysics = BatoidSimulator(
            self.body_params,
            num_envs,
            config.drag_form,
            config.dt,
            self.bounds,
            config.flapper_form,
        )
        self.thrust_map = self.sim.thrust_map
        self.gait_errors = GaitErrors() if config.gait_errors_on else None
        action_dim = config.action_dim
        layout = observation_layout(
            action_dim, config.cross_track_integral, config.fin_error_estimate
        )
        self._setup(config, num_envs, render_mode, action_dim, layout)
        self._base_obs_dim = 11 + action_dim  # what the compiled kernel writes
        # The observation extras' state (course_update): the integral of the (estimated)
        # cross-track error on the current leg and the leg it integrates on; per fin the
        # least-squares sums of the encoders' relative gait error, [A_L, f_L, A_R, f_R].
        self.cross_integral = np.zeros(num_envs)
        self._integral_leg = np.zeros(num_envs, dtype=np.int64)
        self._error_num = np.zeros((num_envs, 2 * N_FINS))
        self._error_den = np.zeros((num_envs, 2 * N_FINS))
        self.courses = CourseBatch(num_envs, config.acceptance_radius)
        sensors = config.sensor_config()
        self.sensed: SensedState | None = None  # what the robot knows (sensing on)
        if sensors is not None:
            self.sensed = SensedState(
                self.sim,
                sensors,
                config.control_period,
                config.dt,
                config.acceptance_radius,
                config.estimate_switch_margin,
                config.estimate_margin_on_line,
                config.estimate_margin_sigmas,
                config.estimate_margin_sigmas_range,
            )
        self._sensor_seeds: list = []
        # The true robot's trail (position and leg per step) for the corner metrics.
        self._trail_position = np.zeros((num_envs, 1, 2))
        self._trail_segment = np.zeros((num_envs, 1), dtype=np.int64)
        self._rows = np.arange(num_envs)
        # The corner reward term's account: the leg each robot was on at the last step and
        # whether it is still out of the corner at that leg's start (not yet back on the leg).
        self._corner_leg = np.zeros(num_envs, dtype=np.int64)
        self._corner_open = np.ones(num_envs, dtype=bool)

    # ---- actions -----------------------------------------------------------------------------
    def gait_from_action(self, action: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Normalized [A_L, f_L, A_R, f_R] -> amplitudes [rad] and frequencies [Hz], (B, 2)."""
        return gait_from_action(self.bounds, action)

    def action_from_gait(self, amplitude: np.ndarray, frequency: np.ndarray) -> np.ndarray:
        """Inverse of :meth:`gait_from_action` (clipped to the action box)."""
        return action_from_gait(self.bounds, amplitude, frequency)

    def apply_action(self, actions: np.ndarray) -> None:
        """Both modes drive the fins through a gait: in force mode the simulator inverts the
        requested forces at the current surge speed (the closest achievable where a fin
        cannot give them), so the top speed is the fins' in both modes."""
        if self.config.action_mode == "gait":
            self.sim.set_gait(*self.gait_from_action(actions))
        else:
            self.sim.set_fin_forces(0.5 * (actions + 1.0) * self.config.max_force)

    # ---- episodes ----------------------------------------------------------------------------
    def reset(self, indices: np.ndarray, seeds: Sequence[int | None]) -> np.ndarray:
        indices = np.asarray(indices)
        self._sensor_seeds = list(seeds)  # for reset_commands, once the robots are placed
        obs = super().reset(indices, seeds)
        self._record_trail(indices)
        return obs

    def start_episode(self, index: int, rng: np.random.Generator) -> None:
        cfg = self.config
        waypoints = (
            np.asarray(cfg.waypoints, dtype=float)
            if cfg.waypoints is not None
            else course_waypoints(cfg.course, rng)
        )
        self.courses.set_course(index, waypoints)
        self._corner_leg[index], self._corner_open[index] = 0, True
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
        self.sim.reset(index, waypoints[0] + offset * normal, leg_angle + heading)  # at rest
        seconds = cfg.max_episode_seconds or 60.0 + 10.0 * course_length(waypoints)
        self.max_steps[index] = max(1, round(seconds / cfg.control_period))
        if self.max_steps[index] >= self._trail_segment.shape[1]:
            size = int(self.max_steps[index]) + 1
            grow = size - self._trail_segment.shape[1]
            self._trail_position = np.pad(self._trail_position, ((0, 0), (0, grow), (0, 0)))
            self._trail_segment = np.pad(self._trail_segment, ((0, 0), (0, grow)))
        if self.gait_errors is not None:
            self.sim.set_gait_errors(index, np.stack(self.gait_errors.sample(rng, (N_FINS,))))

    def reset_commands(self, indices: np.ndarray) -> None:
        self.prev_action[indices] = -1.0  # fins at rest (A = 0; F = 0)
        if self.sensed is not None:  # the first sample of the robots just placed at rest
            self.sensed.reset(indices, self._sensor_seeds, self.courses)
        self.cross_integral[indices] = 0.0
        self._integral_leg[indices] = 0
        self._error_num[indices] = 0.0
        self._error_den[indices] = 0.0

    def _record_trail(self, indices: np.ndarray | None = None) -> None:
        """The true position and leg of robots ``indices`` (default: all) at their current
        step (a robot stepped past its episode's end overwrites its last entry)."""
        rows, steps = self._rows, self.stats.steps
        position, segment = self.sim.position, self.courses.segment
        if indices is not None:
            rows, steps = indices, steps[indices]
            position, segment = position[indices], segment[indices]
        last = self._trail_segment.shape[1] - 1
        if steps.max() > last:
            steps = np.minimum(steps, last)
        self._trail_position[rows, steps] = position
        self._trail_segment[rows, steps] = segment

    # ---- the step's hooks --------------------------------------------------------------------
    def exceeds_limits(self, m: dict[str, np.ndarray]) -> np.ndarray:
        return self.sim.speed > self.config.max_speed

    def course_update(self) -> np.ndarray:
        if self.sensed is not None:  # the sensors sample the step's end; the filter updates
            self.sensed.update()
        reached = self.courses.update(self.sim.position)
        if self.config.cross_track_integral:
            self._integrate_cross_track()
        if self.config.fin_error_estimate:
            self._estimate_fin_errors()
        return reached

    def _known(self) -> tuple[np.ndarray, CourseBatch]:
        """The robots' positions and course trackers as the robots know them: the estimate's
        under sensing, else the truth."""
        if self.sensed is not None:
            return self.sensed.position, self.sensed.courses
        return self.sim.position, self.courses

    def _integrate_cross_track(self) -> None:
        """The cross_track_integral field's state after a step: I += T e b^2 / (b^2 + e^2),
        e the (estimated) cross-track error at the step's end on the (estimated) current leg,
        b the band (the snake's soft anti-windup: ~e near the leg, at most b / 2 per second
        far from it), within +-CROSS_INTEGRAL_LIMIT; 0 again on every new leg."""
        position, courses = self._known()
        cross = courses.errors(position)[1]
        new_leg = courses.segment != self._integral_leg
        self._integral_leg[:] = courses.segment
        self.cross_integral[new_leg] = 0.0
        integrate_cross_track(
            self.cross_integral, cross, self.config.cross_track_integral_band, self.control_period
        )

    def _estimate_fin_errors(self) -> None:
        """Add this step to each fin's least-squares estimate of its relative gait errors:
        the encoders read achieved = commanded (1 + e) + noise, so e = sum c (m - c) /
        (prior + sum c^2) over the steps, c the command and m the reading (amplitude and
        frequency apart; a fin at rest says nothing of its amplitude error). Encoders under
        sensing, else the achieved gait itself."""
        amplitude, frequency = self.sim.commanded_gait
        if self.sensed is not None:
            meas = self.sensed.measurements
            read_amplitude, read_frequency = meas.amplitude, meas.frequency
        else:
            read_amplitude, read_frequency = self.sim.achieved_gait
        for j, (c, m) in enumerate(((amplitude, read_amplitude), (frequency, read_frequency))):
            self._error_num[:, j::2] += c * (m - c)
            self._error_den[:, j::2] += c * c

    def _observe_extras(self, obs: np.ndarray) -> None:
        """The observation extras (after previous_action), clipped like the rest."""
        column = self._base_obs_dim
        if self.config.cross_track_integral:
            obs[:, column] = self.cross_integral / CROSS_INTEGRAL_SCALE
            column += 1
        if self.config.fin_error_estimate:
            errors = self._error_num / (self._error_den + _FIN_ERROR_PRIORS)
            obs[:, column : column + 2 * N_FINS] = errors / FIN_ERROR_SCALE
            column += 2 * N_FINS
        np.clip(
            obs[:, self._base_obs_dim :],
            -OBSERVATION_BOUND,
            OBSERVATION_BOUND,
            obs[:, self._base_obs_dim :],
        )

    def _observation(self, position, heading, body_velocity, yaw_rate, courses):
        """Course errors, the observation and the kernel's extra columns of robots at
        ``position``, ``heading``, ... on ``courses`` (true or estimated, see :meth:`measure`)."""
        along, cross, segment_heading, _ = courses.errors(position)
        surge, sway = body_velocity
        obs = np.empty((self.num_envs, self.obs_dim))
        out = np.empty((self.num_envs, 3))
        _observe(
            cross,
            heading,
            segment_heading,
            surge,
            sway,
            yaw_rate,
            position,
            courses.target(),
            courses.next_turn(),
            self.prev_action,
            obs,
            out,
        )
        if obs.shape[1] > self._base_obs_dim:
            self._observe_extras(obs)
        return along, cross, obs, out

    def measure(self) -> dict[str, np.ndarray]:
        """The true robots against their courses (rewards, ends, metrics) and the observation:
        of the true state, or under sensing of the estimate on its own course tracker."""
        sim = self.sim
        position = sim.position
        surge, sway = sim.body_velocity
        along, cross, obs, out = self._observation(
            position, sim.heading, (surge, sway), sim.yaw_rate, self.courses
        )
        if self.sensed is not None:
            est = self.sensed.state
            obs = self._observation(
                self.sensed.position,
                est[:, PSI],
                body_velocity(est),
                est[:, DPSI],
                self.sensed.courses,
            )[2]
        courses = self.courses
        return {
            "position": position,
            "cross": cross,
            "heading_error": out[:, HEADING_ERROR],
            "surge": surge,
            "sway": sway,
            "forward_velocity": surge,
            "distance": out[:, DISTANCE],
            "bearing": out[:, BEARING],
            "progress": courses.progress(position, along),
            "observation": obs,
        }

    def corner_excursion(self, position: np.ndarray) -> np.ndarray:
        """Each robot's distance [m] from the two legs of the corner at its current leg's start
        while it is not yet back on that leg (:func:`envs.common.metrics.corner_excursion`,
        the per-step quantity whose maximum is the corner overshoot metric), else 0; first
        leg: 0. Updates the account, so call it once per step, after the legs switched."""
        segment = self.courses.segment
        self._corner_open |= segment != self._corner_leg  # a new leg: its corner is open
        self._corner_leg[:] = segment
        out = np.zeros(self.num_envs)
        rows = np.flatnonzero(self._corner_open & (segment >= 1))
        if rows.size:
            leg, waypoints = segment[rows], self.courses.waypoints
            distance, back = corner_excursion(
                position[rows],
                waypoints[rows, leg - 1],
                waypoints[rows, leg],
                waypoints[rows, leg + 1],
            )
            out[rows] = distance
            self._corner_open[rows] = ~back
        return out

    def reward_terms(self, m, progress, step_energy, completed) -> dict[str, np.ndarray]:
        cfg = self.config
        dt = self.control_period
        return {
            "progress": cfg.progress_weight * progress,
            "cross_track": (-cfg.cross_track_weight * dt) * np.abs(m["cross"]),
            "overshoot": (-cfg.overshoot_weight * dt) * self.corner_excursion(m["position"])
            if cfg.overshoot_weight
            else self._zeros,
            "energy": -cfg.energy_weight * step_energy,
            "action_rate": self.action_rate_term(cfg.action_rate_weight),
            "time": np.full(self.num_envs, -cfg.time_weight * dt)
            if cfg.time_weight
            else self._zeros,
            "completion": cfg.completion_bonus * completed,
            # The step that ends the episode by leaving the corridor (episode_ends' rule).
            "corridor": -cfg.corridor_penalty
            * ((np.abs(m["cross"]) > cfg.corridor_half_width) & ~completed),
        }

    def observe(self, m: dict[str, np.ndarray]) -> np.ndarray:
        return m["observation"]

    def info_columns(self, m, completed) -> dict:
        self._record_trail()
        amplitude, frequency = self.sim.commanded_gait
        columns = {
            "segment": self.courses.segment,
            "fin_forces": self.sim.fin_forces,
            "fin_amplitudes": amplitude,
            "fin_frequencies": frequency,
            "completed": completed,
        }
        if self.sensed is not None:
            columns["estimate"] = self.sensed.state
            columns["estimate_covariance_trace"] = self.sensed.covariance_trace
            columns["gps_valid"] = self.sensed.gps_valid
        return columns

    def episode_extras(self, i: int, completed: bool) -> dict:
        time = float(self.stats.time[i])
        n = min(int(self.stats.steps[i]) + 1, self._trail_segment.shape[1])
        overshoot = corner_overshoot(
            self._trail_position[i, :n], self._trail_segment[i, :n], self.courses.course(i)
        )
        return {
            "completed": completed,
            "time_to_finish_s": time if completed else None,
            **corner_overshoot_stats(overshoot),
        }

    # ---- rendering ---------------------------------------------------------------------------
    def render(self, index: int) -> np.ndarray:
        from envs.batoid.render import render_frame

        return render_frame(self, index)

    def close(self) -> None:
        from envs.common.render import close_figure

        close_figure(self)
