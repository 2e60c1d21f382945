"""The straight-path-following task for B snake robots: actions, observations, rewards, ends.

The physics is a :class:`envs.snake.simulator.SnakePhysics` (by default the analytic
:class:`envs.snake.simulator.SnakeSimulator`); this module only turns actions into gait
commands (RAM (17): the joint offset phi_0 steers, omega sets the speed), measures the robots
against the path (docs/snake.md) and supplies the reward terms; the step itself is the shared
skeleton :class:`envs.common.task.PathTask`. The gym classes in :mod:`envs.snake.env` document
the interface for users.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np
from numba import njit

from envs.common.observation import ObservationField, ObservationLayout
from envs.common.path import Segment
from envs.common.task import (
    CROSS_INTEGRAL_SCALE,
    OBSERVATION_BOUND,
    PathTask,
    integrate_cross_track,
    integrate_near_path,
)
from envs.common.validation import check_number, check_overrides, check_range, require_numbers
from envs.snake.gait import (
    REFERENCE_GAITS,
    Gait,
    amplitude_profile,
    joint_phases,
    tapered_wave,
)
from envs.snake.params import PRESET_FOR_GAIT, PRESETS, SnakeParams
from envs.snake.randomization import (
    MAX_SPREAD,
    RANDOMIZED,
    FluidRandomization,
    fluid_randomization,
)
from envs.snake.scenarios import RandomStarts, StartState, get_scenario
from envs.snake.simulator import DEFAULT_INTEGRATOR, DEFAULT_STEP, SnakePhysics, SnakeSimulator

# Observation scales: each raw quantity is divided by its scale (order-one inputs).
CROSS_TRACK_SCALE = 1.0  # [m]
JOINT_RATE_SCALE = 2.0  # [rad/s]
VELOCITY_SCALE = 0.2  # [m/s]
CROSS_INTEGRAL = "cross_track_integral"  # the observation field, present only when named
SPEED_INTEGRAL = "speed_error_integral"  # likewise (with a commanded speed)
SPEED_INTEGRAL_SCALE = 1.0  # [s]

ACTION_MODES = ("gait", "joint")
WAVE_ACTIONS = 3  # with modulate_wave: delta, amplitude taper, lag taper
JOINT_MODES = tuple(DEFAULT_INTEGRATOR)
PHYSICS = ("analytic", "mujoco")
# Bounds of the time arguments: a control period beyond a second is no longer closed-loop
# control, and it bounds the work of one step (100 RK4 steps at the default 10 ms).
MAX_CONTROL_PERIOD = 1.0  # [s]
MIN_INTEGRATION_STEP = 1e-4  # [s]
MAX_EPISODE_SECONDS = 86400.0  # [s]
MAX_SPEED = 1.0  # [m/s]: bound of a commanded path speed (the Mamba swims at ~0.1-0.2 m/s)


@dataclass(frozen=True)
class SnakeTaskConfig:
    """Constructor arguments of ``SnakePathFollowing-v0`` (angles in degrees, SI otherwise)."""

    # Robot and gait (docs/snake.md; RAM (17)). None = the scenario's gait (else lateral),
    # its reference alpha/omega/delta and its identified preset.
    gait: str | None = None
    alpha_deg: float | None = None
    omega_deg_s: float | None = None
    delta_deg: float | None = None
    preset: str | None = None
    params: dict = field(default_factory=dict)  # SnakeParams overrides, e.g. {"n": 6}
    joint_mode: str = "pfl"
    integrator: str | None = None
    dt: float | None = None  # integration step [s]
    # "analytic" (envs.snake.simulator) or "mujoco" (envs.snake.mujoco, docs/mujoco.md: its
    # own direct-torque joints and time step, so joint_mode, integrator and dt do not apply).
    physics: str = "analytic"
    # Domain randomization of the fluid coefficients, drawn per episode and robot
    # (envs.snake.randomization): a relative spread of C_f, C_D, C_A (0 = off), or an
    # identification result (the --json output of envs.snake.identify) to draw from.
    fluid_randomization: float = 0.0
    fluid_fit: str | None = None
    # Actions.
    action_mode: str = "gait"
    modulate_frequency: bool = False
    omega_range_deg_s: tuple[float, float] = (60.0, 180.0)
    modulate_amplitude: bool = False
    alpha_range_deg: tuple[float, float] = (15.0, 45.0)
    # The wave's shape (docs/tasks.md#learned-wave-shapes): three more actions, the phase lag
    # delta (within delta_range_deg) and linear tapers, tail to head, of the amplitudes
    # (+-amplitude_taper_max_deg at the end joints, each amplitude within 0 and
    # alpha_range_deg's top) and of the lags (+-lag_taper_max_deg at the end pairs).
    modulate_wave: bool = False
    delta_range_deg: tuple[float, float] = (20.0, 90.0)
    amplitude_taper_max_deg: float = 15.0
    lag_taper_max_deg: float = 30.0
    # The gait actions (omega, alpha, the wave's) pass a first-order low-pass filter of this
    # time constant [s] (0: off), the steering offsets do not: the gait changes smoothly (a
    # jump of the lags jumps every joint's reference, one of omega the joint rates').
    gait_time_constant: float = 0.0
    phi0_max_deg: float = 30.0
    joint_offset_max_deg: float = 30.0
    control_period: float = 0.1  # [s] per env step
    # Observation: the names of the observation_layout fields to keep (None: all of them),
    # e.g. LOS's information only (cross_track_error, heading_error). The integral of p_y
    # ("cross_track_integral", integral LOS's information) exists only when named here; it
    # integrates p_y b^2 / (b^2 + p_y^2), b = cross_track_integral_band: p_y near the path,
    # at most b / 2 per second far from it (integral LOS's anti-windup).
    # With a commanded speed, "speed_error_integral" (also only when named) integrates the
    # relative speed error (v_f - v*) / v* weighted by b^2 / (b^2 + p_y^2),
    # b = speed_integral_band: the time lost or gained on the path, not on the way to it;
    # held within +-speed_integral_limit (anti-windup: a value training episodes reach).
    observation_fields: tuple[str, ...] | None = None
    cross_track_integral_band: float = 0.3  # [m]
    speed_integral_band: float = 0.1  # [m]
    speed_integral_limit: float = 2.0  # [s]
    # Path and starts.
    path_angle_deg: float = 0.0
    path_offset: float = 0.0  # [m], along the path's left normal
    scenario: str | None = None  # one of envs.snake.scenarios.PAPER_SCENARIOS
    start_offset_range: tuple[float, float] = (0.0, 2.5)  # [m]
    start_heading_max_deg: float = 100.0
    current: tuple[float, float] = (0.0, 0.0)  # constant current, world frame [m/s]
    random_current_max: float = 0.0  # [m/s]; > 0 adds a random current to random starts
    random_current_min: float = 0.0  # [m/s]: the random current's magnitude is >= this
    # Commanded path speed v* (gait-modulation track): drawn uniformly from
    # commanded_speed_range per episode, or fixed by commanded_speed [m/s]; None and None = off.
    commanded_speed_range: tuple[float, float] | None = None
    commanded_speed: float | None = None
    # Episode end.
    max_episode_seconds: float = 90.0
    corridor_half_width: float = 5.0  # [m] of |cross-track|
    max_speed: float = 2.0  # [m/s] CM speed above which the simulation counts as diverged
    max_link_rate: float = 30.0  # [rad/s]
    convergence_band: float = 0.1  # [m], for the convergence-time metric (docs/snake.md)
    # Reward weights (see the env docstring).
    progress_weight: float = 10.0
    cross_track_weight: float = 1.0
    heading_weight: float = 0.1
    energy_weight: float = 0.02
    action_rate_weight: float = 0.0  # per (change of the normalized action)^2 per second
    out_of_band_weight: float = 0.0  # per second outside the convergence band
    on_path_weight: float = 0.0  # per second, times exp(-(p_y / on_path_width)^2)
    on_path_width: float = 0.05  # [m]
    speed_weight: float = 20.0  # per (m/s) of abs(v_along - v*) per second; with a command only
    relative_speed_error: bool = False  # the speed term prices abs(v_along - v*) / v* instead
    # [m/s], with a command: the energy term's weight is energy_weight * this / v*, so energy
    # is priced per metre of commanded travel, as at this speed (None: per joule at every v*).
    energy_reference_speed: float | None = None
    divergence_penalty: float = 10.0
    corridor_penalty: float = 0.0  # on the step that leaves the corridor (0: off)

    def __post_init__(self) -> None:
        if self.action_mode not in ACTION_MODES:
            raise ValueError(
                f"action_mode must be one of {ACTION_MODES} (got {self.action_mode!r})"
            )
        if self.gait is not None and self.gait not in REFERENCE_GAITS:
            raise ValueError(f"gait must be one of {sorted(REFERENCE_GAITS)} (got {self.gait!r})")
        if self.preset is not None and self.preset not in PRESETS:
            raise ValueError(f"preset must be one of {sorted(PRESETS)} (got {self.preset!r})")
        if self.joint_mode not in JOINT_MODES:
            raise ValueError(f"joint_mode must be one of {JOINT_MODES} (got {self.joint_mode!r})")
        if self.integrator is not None and self.integrator not in DEFAULT_STEP:
            raise ValueError(
                f"integrator must be one of {sorted(DEFAULT_STEP)} (got {self.integrator!r})"
            )
        if self.physics not in PHYSICS:
            raise ValueError(f"physics must be one of {PHYSICS} (got {self.physics!r})")
        if self.physics == "mujoco":
            for name in ("integrator", "dt"):
                if getattr(self, name) is not None:
                    raise ValueError(f"{name} does not apply to physics='mujoco' (leave it unset)")
            if self.joint_mode != "pfl":
                raise ValueError("joint_mode does not apply to physics='mujoco' (leave it unset)")
        if self.scenario is not None:
            try:
                get_scenario(self.scenario)
            except ValueError as err:
                raise ValueError(f"scenario: {err}") from None
        for name in (
            "modulate_frequency",
            "modulate_amplitude",
            "modulate_wave",
            "relative_speed_error",
        ):
            if not isinstance(getattr(self, name), bool):
                raise ValueError(f"{name} must be true or false (got {getattr(self, name)!r})")
        check_number("alpha_deg", self.alpha_deg, 0.0, 90.0, optional=True)
        check_number("omega_deg_s", self.omega_deg_s, 0.0, 3600.0, strict_low=True, optional=True)
        check_number("delta_deg", self.delta_deg, -360.0, 360.0, optional=True)
        check_number("control_period", self.control_period, 0.0, MAX_CONTROL_PERIOD, True)
        check_number("dt", self.dt, MIN_INTEGRATION_STEP, self.control_period, optional=True)
        check_number(
            "max_episode_seconds", self.max_episode_seconds, 0.0, MAX_EPISODE_SECONDS, True
        )
        check_number("phi0_max_deg", self.phi0_max_deg, 0.0, 90.0, True)
        check_number("joint_offset_max_deg", self.joint_offset_max_deg, 0.0, 90.0, True)
        check_number("path_angle_deg", self.path_angle_deg, -360.0, 360.0)
        check_number("path_offset", self.path_offset, -1e6, 1e6)
        check_number("start_heading_max_deg", self.start_heading_max_deg, 0.0, 180.0)
        check_range("start_offset_range", self.start_offset_range, 0.0)
        check_range("omega_range_deg_s", self.omega_range_deg_s, 0.0, strict=True)
        check_range("alpha_range_deg", self.alpha_range_deg, 0.0, strict=True)
        check_number("alpha_range_deg", self.alpha_range_deg[1], 0.0, 90.0)
        check_range("delta_range_deg", self.delta_range_deg, 0.0, strict=True)
        check_number("delta_range_deg", self.delta_range_deg[1], 0.0, 180.0)
        check_number("amplitude_taper_max_deg", self.amplitude_taper_max_deg, 0.0, 45.0)
        check_number("lag_taper_max_deg", self.lag_taper_max_deg, 0.0, 90.0)
        check_number("gait_time_constant", self.gait_time_constant, 0.0, 60.0)
        limit = OBSERVATION_BOUND * SPEED_INTEGRAL_SCALE
        check_number("speed_integral_limit", self.speed_integral_limit, 0.0, limit, True)
        if self.modulate_wave and self.physics == "mujoco":
            raise ValueError("modulate_wave needs physics='analytic'")
        if self.commanded_speed_range is not None:
            check_range("commanded_speed_range", self.commanded_speed_range, 0.0, strict=True)
            check_number("commanded_speed_range", self.commanded_speed_range[1], 0.0, MAX_SPEED)
        check_number(
            "commanded_speed", self.commanded_speed, 0.0, MAX_SPEED, strict_low=True, optional=True
        )
        check_number(
            "energy_reference_speed",
            self.energy_reference_speed,
            0.0,
            MAX_SPEED,
            strict_low=True,
            optional=True,
        )
        if self.energy_reference_speed is not None and not self.speed_commanded:
            raise ValueError(
                "energy_reference_speed needs a commanded speed "
                "(commanded_speed_range or commanded_speed)"
            )
        positive = (
            "corridor_half_width",
            "max_speed",
            "max_link_rate",
            "convergence_band",
            "on_path_width",
            "cross_track_integral_band",
            "speed_integral_band",
        )
        require_numbers(self, positive, 0.0, strict=True)
        weights = (
            "progress_weight",
            "cross_track_weight",
            "heading_weight",
            "energy_weight",
            "action_rate_weight",
            "out_of_band_weight",
            "on_path_weight",
            "speed_weight",
            "divergence_penalty",
            "corridor_penalty",
            "random_current_max",
        )
        require_numbers(self, weights, 0.0, strict=False)
        check_number("random_current_min", self.random_current_min, 0.0, self.random_current_max)
        if not (
            isinstance(self.current, tuple | list)
            and len(self.current) == 2
            and all(isinstance(c, int | float) and math.isfinite(c) for c in self.current)
        ):
            raise ValueError(f"current must be two finite numbers [m/s] (got {self.current!r})")
        self.snake_params()  # params.<field> errors
        check_number("fluid_randomization", self.fluid_randomization, 0.0, MAX_SPREAD)
        if self.fluid_fit is not None:
            if not isinstance(self.fluid_fit, str):
                raise ValueError(f"fluid_fit must be a file path (got {self.fluid_fit!r})")
            if self.fluid_randomization:
                raise ValueError(
                    "fluid_randomization must be 0 with fluid_fit (the fit's covariance sets "
                    "the spread)"
                )
        if self.physics == "mujoco" and (self.fluid_randomization or self.fluid_fit is not None):
            name = "fluid_fit" if self.fluid_fit is not None else "fluid_randomization"
            raise ValueError(
                f"{name} does not apply to physics='mujoco' (its fluid model has other "
                "coefficients, docs/mujoco.md)"
            )
        self.fluid_randomizer()  # fluid_fit errors
        self.observation_layout()  # observation_fields errors

    def observation_layout(self) -> ObservationLayout:
        """The observation of the env these arguments make (``observation_fields`` kept)."""
        return self._observation_selection()[1]

    def mirror_signs(self) -> tuple[np.ndarray, np.ndarray]:
        """The signs of the observation and of the action in the mirror image of the state
        about the path (y -> -y): the snake's dynamics, the path and the start and current
        distributions are symmetric under it, which mirror-symmetric policies build in
        (agents/symmetric.py, docs/envs.md#mirror-symmetry)."""
        return self.observation_layout().mirror_signs(), np.asarray(action_mirror(self), float)

    def _observation_selection(
        self,
    ) -> tuple[ObservationLayout, ObservationLayout, np.ndarray | None]:
        """The full observation layout (what the task computes), the observed one, and the
        columns it keeps of the full one (None: all)."""
        if isinstance(self.observation_fields, str):
            raise ValueError("observation_fields must be a list of field names")
        if self.integrates_speed_error and not self.speed_commanded:
            raise ValueError(
                f"observation_fields: {SPEED_INTEGRAL} needs a commanded speed "
                "(commanded_speed_range or commanded_speed)"
            )
        full = observation_layout(
            self.snake_params().n,
            action_mirror(self),
            self.speed_commanded,
            cross_track_integral=self.integrates_cross_track,
            speed_error_integral=self.integrates_speed_error,
        )
        if self.observation_fields is None:
            return full, full, None
        try:
            return full, *full.select(list(self.observation_fields))
        except ValueError as err:
            raise ValueError(f"observation_fields: {err}") from None

    def fluid_randomizer(self) -> FluidRandomization | None:
        """The per-episode fluid-coefficient draws these arguments ask for (None: off)."""
        return fluid_randomization(self.snake_params(), self.fluid_randomization, self.fluid_fit)

    @property
    def integrates_cross_track(self) -> bool:
        """Whether the observation carries the integral of p_y (named in observation_fields)."""
        return self.observation_fields is not None and CROSS_INTEGRAL in self.observation_fields

    @property
    def integrates_speed_error(self) -> bool:
        """Whether the observation carries the speed error's integral (named in
        observation_fields)."""
        return self.observation_fields is not None and SPEED_INTEGRAL in self.observation_fields

    @property
    def speed_commanded(self) -> bool:
        """Whether episodes carry a commanded path speed v* (observation, reward, info)."""
        return self.commanded_speed_range is not None or self.commanded_speed is not None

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
        preset = self.preset or PRESET_FOR_GAIT[self.gait_kind]
        return check_overrides(
            "params", self.params, SnakeParams, lambda **kw: SnakeParams.from_preset(preset, **kw)
        )

    def path(self) -> Segment:
        return Segment.offset_line(math.radians(self.path_angle_deg), self.path_offset)


# Arguments of the analytic physics only, and the values that leave them unset.
ANALYTIC_ONLY = {
    "joint_mode": "pfl",
    "integrator": None,
    "dt": None,
    "fluid_randomization": 0.0,
    "fluid_fit": None,
}


def physics_overrides(physics: str) -> dict:
    """Env arguments that put any snake env (e.g. a run's) on ``physics``: for ``"mujoco"``
    the analytic-only arguments are reset too (MuJoCo rejects them, docs/mujoco.md)."""
    if physics not in PHYSICS:
        raise ValueError(f"physics must be one of {PHYSICS} (got {physics!r})")
    return {"physics": physics, **(ANALYTIC_ONLY if physics == "mujoco" else {})}


def observation_layout(
    n: int,
    action_mirror: tuple[int, ...],
    commanded_speed: bool = False,
    cross_track_integral: bool = False,
    speed_error_integral: bool = False,
) -> ObservationLayout:
    """The observation of ``SnakePathFollowing-v0`` for n links and actions whose mirror
    signs are ``action_mirror`` (:func:`action_mirror`); ``commanded_speed``: with the two
    fields of a commanded path speed at the end; ``cross_track_integral``: with the integral
    of p_y after them; ``speed_error_integral``: with the speed error's integral last.

    Each field declares its mirror image (``ObservationField.mirror``): reflected about the
    path, p_y, theta_bar, the joint angles and rates, the cross velocity and the integral
    change sign, and so does the gait phase's (sin, cos), since -alpha sin(x) = alpha
    sin(x + pi) (docs/envs.md#mirror-symmetry)."""
    F = ObservationField
    odd = (-1,)
    command = [
        F(
            "commanded_speed",
            1,
            scale=VELOCITY_SCALE,
            unit="m/s",
            description="commanded path speed v* of the episode",
            mirror=(1,),
        ),
        F(
            "filtered_path_speed",
            1,
            scale=VELOCITY_SCALE,
            unit="m/s",
            description="CM speed along the path, filtered over one gait period",
            mirror=(1,),
        ),
    ]
    return ObservationLayout(
        [
            F(
                "cross_track_error",
                1,
                scale=CROSS_TRACK_SCALE,
                unit="m",
                description="p_y, path frame, left positive",
                mirror=odd,
            ),
            F(
                "heading_error",
                2,
                "sincos",
                unit="rad",
                description="theta_bar - path angle",
                mirror=(-1, 1),
            ),
            F(
                "gait_phase",
                2,
                "sincos",
                unit="rad",
                description="phase of the gait",
                mirror=(-1, -1),
            ),
            F(
                "joint_angles",
                n - 1,
                unit="rad",
                description="phi_i, joint 1 at the tail",
                mirror=odd * (n - 1),
            ),
            F("joint_rates", n - 1, scale=JOINT_RATE_SCALE, unit="rad/s", mirror=odd * (n - 1)),
            F(
                "path_velocity",
                2,
                scale=VELOCITY_SCALE,
                unit="m/s",
                description="CM velocity along and across the path",
                mirror=(1, -1),
            ),
            F(
                "previous_action",
                len(action_mirror),
                description="the last action, as sent (clipped)",
                mirror=tuple(action_mirror),
            ),
            *(command if commanded_speed else []),
            *(
                [
                    F(
                        CROSS_INTEGRAL,
                        1,
                        scale=CROSS_INTEGRAL_SCALE,
                        unit="m s",
                        description="integral of p_y b^2 / (b^2 + p_y^2), b the band",
                        mirror=odd,
                    )
                ]
                if cross_track_integral
                else []
            ),
            *(
                [
                    F(
                        SPEED_INTEGRAL,
                        1,
                        scale=SPEED_INTEGRAL_SCALE,
                        unit="s",
                        description="integral of (v_f - v*) / v* b^2 / (b^2 + p_y^2), b the band",
                        mirror=(1,),
                    )
                ]
                if speed_error_integral
                else []
            ),
        ]
    )


# Columns of the measurement the compiled kernel returns besides the observation.
ALONG, CROSS, HEADING_ERROR, SPEED, LINK_RATE, FORWARD_VELOCITY = range(6)


@njit(cache=True)
def _measure_and_observe(
    position,
    heading,
    velocity,
    phase,
    joint_angles,
    joint_rates,
    dtheta,
    prev_action,
    path,
    obs,
    out,
):
    """Every robot against the path ``path = (origin x, origin y, angle)`` in one compiled pass.

    ``out[b]`` = along-track, cross-track [m] (path frame), heading error (wrapped) [rad], CM
    speed [m/s], largest link rate [rad/s], forward velocity v_t (RAM (4), as
    ``SnakePhysics.forward_velocity``) [m/s]; ``obs[b]`` = the observation in the order of
    :func:`observation_layout` (tests check it against ``ObservationLayout.encode``), clipped
    to +-OBSERVATION_BOUND. Inputs are the simulator's read-outs.
    """
    c = math.cos(path[2])
    s = math.sin(path[2])
    k = joint_angles.shape[1]
    for b in range(position.shape[0]):
        dx = position[b, 0] - path[0]
        dy = position[b, 1] - path[1]
        cross = dx * -s + dy * c
        heading_error = (heading[b] - path[2] + math.pi) % (2.0 * math.pi) - math.pi
        vx = velocity[b, 0]
        vy = velocity[b, 1]
        out[b, ALONG] = dx * c + dy * s
        out[b, CROSS] = cross
        out[b, HEADING_ERROR] = heading_error
        out[b, SPEED] = math.sqrt(vx * vx + vy * vy)
        rate = 0.0
        for i in range(dtheta.shape[1]):
            rate = max(rate, abs(dtheta[b, i]))
        out[b, LINK_RATE] = rate
        out[b, FORWARD_VELOCITY] = vx * math.cos(heading[b]) + vy * math.sin(heading[b])
        row = obs[b]
        row[0] = cross / CROSS_TRACK_SCALE
        row[1] = math.sin(heading_error)
        row[2] = math.cos(heading_error)
        row[3] = math.sin(phase[b])
        row[4] = math.cos(phase[b])
        for i in range(k):
            row[5 + i] = joint_angles[b, i]
            row[5 + k + i] = joint_rates[b, i] / JOINT_RATE_SCALE
        row[5 + 2 * k] = (vx * c + vy * s) / VELOCITY_SCALE
        row[6 + 2 * k] = (vx * -s + vy * c) / VELOCITY_SCALE
        for i in range(prev_action.shape[1]):
            row[7 + 2 * k + i] = prev_action[b, i]
        for i in range(row.shape[0]):
            row[i] = min(max(row[i], -OBSERVATION_BOUND), OBSERVATION_BOUND)


def offset_actions(config: SnakeTaskConfig) -> int:
    """How many actions steer, first in the action: phi_0 (gait mode) or the n-1 joint
    offsets (joint mode); the gait actions follow them."""
    return 1 if config.action_mode == "gait" else config.snake_params().n - 1


def action_mirror(config: SnakeTaskConfig) -> tuple[int, ...]:
    """The sign of each action in the mirror image about the path: the offsets (phi_0 or
    the joint offsets) change sign, omega, alpha and the wave's shape do not."""
    offsets = offset_actions(config)
    gait = int(config.modulate_frequency) + int(config.modulate_amplitude)
    return (-1,) * offsets + (1,) * (gait + WAVE_ACTIONS * config.modulate_wave)


def gait_action_indices(config: SnakeTaskConfig) -> tuple[int | None, int | None]:
    """Indices of the omega and alpha actions (None: not modulated), after the offsets."""
    offsets = offset_actions(config)
    omega = offsets if config.modulate_frequency else None
    alpha = offsets + int(config.modulate_frequency) if config.modulate_amplitude else None
    return omega, alpha


def wave_action_index(config: SnakeTaskConfig) -> int | None:
    """Index of the first of the WAVE_ACTIONS (delta, amplitude taper, lag taper), after
    omega and alpha; None without ``modulate_wave``."""
    if not config.modulate_wave:
        return None
    offsets = offset_actions(config)
    return offsets + int(config.modulate_frequency) + int(config.modulate_amplitude)


def _normalized(value: float, bounds_deg: tuple[float, float]) -> float:
    """``value`` [rad or rad/s] as the action in [-1, 1] that maps to it: mid + a * half of
    ``bounds_deg`` (in degrees)."""
    lo, hi = (math.radians(b) for b in bounds_deg)
    return (value - 0.5 * (hi + lo)) / (0.5 * (hi - lo))


def nominal_action(config: SnakeTaskConfig) -> np.ndarray:
    """The action that keeps ``config``'s base gait unchanged (zero offsets, nominal omega and
    alpha)."""
    action = np.zeros(len(action_mirror(config)))
    omega, alpha = gait_action_indices(config)
    wave = wave_action_index(config)
    gait = config.base_gait()
    if omega is not None:
        action[omega] = _normalized(gait.omega, config.omega_range_deg_s)
    if alpha is not None:
        action[alpha] = _normalized(gait.alpha, config.alpha_range_deg)
    if wave is not None:  # the gait's lag, no tapers
        action[wave] = _normalized(gait.delta, config.delta_range_deg)
    return action


class SnakePathTask(PathTask):
    """B snake robots following one straight path (the batched task of envs.common.vec_env).

    ``make_simulator`` builds the physics named by ``config.physics`` (the analytic
    :class:`SnakeSimulator` or the MuJoCo body); any :class:`SnakePhysics` plugs in.
    """

    def __init__(
        self, config: SnakeTaskConfig, num_envs: int = 1, render_mode: str | None = None
    ) -> None:
        self.params = config.snake_params()
        self.gait = config.base_gait()
        self.path = config.path()
        self.fluid = config.fluid_randomizer()
        # Per robot: the coefficients of its episode (the nominal ones when not randomized).
        self.fluid_coefficients = [
            {name: getattr(self.params, name) for name in RANDOMIZED} for _ in range(num_envs)
        ]
        self.sim: SnakePhysics = self.make_simulator(config, num_envs)
        self.sim.set_gait(self.gait)
        n = self.params.n
        self.phi0_max = math.radians(config.phi0_max_deg)
        self.joint_offset_max = math.radians(config.joint_offset_max_deg)
        lo, hi = (math.radians(w) for w in config.omega_range_deg_s)
        self.omega_mid, self.omega_half = 0.5 * (hi + lo), 0.5 * (hi - lo)
        if config.modulate_frequency and not lo <= self.gait.omega <= hi:
            raise ValueError("omega_range_deg_s does not contain the gait's omega")
        lo, hi = (math.radians(a) for a in config.alpha_range_deg)
        self.alpha_mid, self.alpha_half = 0.5 * (hi + lo), 0.5 * (hi - lo)
        if config.modulate_amplitude and not lo <= self.gait.alpha <= hi:
            raise ValueError("alpha_range_deg does not contain the gait's alpha")
        self._omega_index, self._alpha_index = gait_action_indices(config)
        self._wave_index = wave_action_index(config)
        if self._wave_index is not None:
            lo, hi = (math.radians(d) for d in config.delta_range_deg)
            if not lo <= self.gait.delta <= hi:
                raise ValueError("delta_range_deg does not contain the gait's delta")
            self.delta_mid, self.delta_half = 0.5 * (hi + lo), 0.5 * (hi - lo)
            self.amplitude_top = math.radians(config.alpha_range_deg[1])
            self.taper_max = np.radians([config.amplitude_taper_max_deg, config.lag_taper_max_deg])
            self.wave = np.zeros((num_envs, WAVE_ACTIONS))  # delta, tapers [rad]
        self._profile = amplitude_profile(self.gait.kind, n)  # g(i, n) of RAM (17)
        self.alpha = np.full(num_envs, self.gait.alpha)  # commanded amplitude [rad]
        self._nominal = nominal_action(config)
        # The gait actions after the offsets; with a gait time constant, their filtered values
        # (normalized) and the filter's gain (None without one: the actions pass as sent).
        self._gait_start = offset_actions(config)
        tau = config.gait_time_constant
        self._gait_actions = (
            np.tile(self._nominal[self._gait_start :], (num_envs, 1)) if tau else None
        )
        self._gait_gain = -math.expm1(-config.control_period / tau) if tau else None
        action_dim = len(self._nominal)
        self.speed_commanded = config.speed_commanded  # read every step
        full, layout, self._observed_columns = config._observation_selection()
        self._full_obs_dim = full.size  # what measure() computes
        self._setup(config, num_envs, render_mode, action_dim, layout)
        # Commanded path speed v* per robot and the filtered along-path speed (the state of
        # the filter, updated after every step; see course_update).
        self.commanded_speed = np.zeros(num_envs)
        self.filtered_speed = np.zeros(num_envs)
        self._along = np.zeros(num_envs)
        # The integral of p_y per robot (with the cross_track_integral field; course_update).
        self.integrates_cross_track = config.integrates_cross_track
        self.cross_integral = np.zeros(num_envs)
        self._integral_column = full[CROSS_INTEGRAL].start if self.integrates_cross_track else 0
        # The speed error's integral per robot (with the speed_error_integral field).
        self.integrates_speed_error = config.integrates_speed_error
        self.speed_integral = np.zeros(num_envs)
        self._speed_integral_column = (
            full[SPEED_INTEGRAL].start if self.integrates_speed_error else 0
        )
        self._speed_column = full["commanded_speed"].start if self.speed_commanded else 0
        self.random_starts = RandomStarts(
            tuple(config.start_offset_range),
            math.radians(config.start_heading_max_deg),
            config.random_current_max,
            config.random_current_min,
        )
        self.max_steps[:] = max(1, round(config.max_episode_seconds / config.control_period))
        self._path = np.array([*self.path.origin, self.path.angle])
        self._tangent = self.path.tangent
        self._normal = self.path.normal  # left of the path

    def make_simulator(self, config: SnakeTaskConfig, num_envs: int) -> SnakePhysics:
        """The physics of ``config.physics`` for ``num_envs`` robots."""
        if config.physics == "mujoco":
            from envs.snake.mujoco.simulator import MujocoSnakeSimulator  # imports mujoco

            return MujocoSnakeSimulator(self.params, num_envs)
        return SnakeSimulator(
            self.params,
            num_envs,
            config.joint_mode,
            config.integrator,
            config.dt,
            # Per-robot parameter sets: each robot's episode draws its own coefficients.
            robot_params=None if self.fluid is None else [self.params] * num_envs,
        )

    def nominal_action(self) -> np.ndarray:
        """The action that keeps the base gait unchanged (zero offsets, nominal omega)."""
        return self._nominal.copy()

    # ---- episodes ----------------------------------------------------------------------------
    def _start_state(self, rng: np.random.Generator) -> StartState:
        if self.config.scenario is not None:
            start = get_scenario(self.config.scenario).start
        else:
            start = self.random_starts.sample(rng)
        current = np.asarray(self.config.current) + np.asarray(start.current)
        return StartState(start.cross_track, start.heading, tuple(current))

    def start_episode(self, index: int, rng: np.random.Generator) -> None:
        start = self._start_state(rng)
        self.sim.reset(
            index,
            heading=self.path.angle + start.heading,
            position=self.path.from_frame(np.array([0.0, start.cross_track])),
            current=start.current,
        )
        if self.fluid is not None:  # drawn after the start, so starts do not depend on it
            drawn = self.fluid.draw(rng)
            self.sim.set_robot_params(index, replace(self.params, **drawn))
            self.fluid_coefficients[index] = {**self.fluid_coefficients[index], **drawn}
        cfg = self.config
        self.cross_integral[index] = 0.0
        if cfg.speed_commanded:  # the last draw: starts and coefficients do not depend on it
            if cfg.commanded_speed is not None:
                self.commanded_speed[index] = cfg.commanded_speed
            else:
                self.commanded_speed[index] = rng.uniform(*cfg.commanded_speed_range)
            self.filtered_speed[index] = 0.0  # at rest
            self.speed_integral[index] = 0.0
            self._along[index] = self.path.to_frame(self.sim.position[index])[0]

    def reset_commands(self, indices: np.ndarray) -> None:
        self.sim.set_gait(self.gait, indices)
        self.prev_action[indices] = self._nominal
        if self._gait_actions is not None:
            self._gait_actions[indices] = self._nominal[self._gait_start :]  # the filter's start
        self._command(self.prev_action, filter_step=False)  # the others' filters stay

    # ---- the step's hooks --------------------------------------------------------------------
    def apply_action(self, actions: np.ndarray) -> None:
        self._command(actions, filter_step=True)

    def _command(self, actions: np.ndarray, filter_step: bool) -> None:
        """The commands of ``actions``; ``filter_step``: the gait filter takes a step
        (a += (1 - exp(-control_period / gait_time_constant)) (a_t - a))."""
        if self.config.action_mode == "gait":
            self.sim.set_joint_offset(actions[:, :1] * self.phi0_max)  # phi_0, RAM (17)
        else:
            self.sim.set_joint_offset(actions[:, : self.params.n - 1] * self.joint_offset_max)
        start = self._gait_start
        if self._gait_actions is None:  # no filter: the actions as sent
            gait = actions[:, start:]
        else:
            if filter_step:
                self._gait_actions += self._gait_gain * (actions[:, start:] - self._gait_actions)
            gait = self._gait_actions
        if self._omega_index is not None:
            omega = gait[:, self._omega_index - start]
            self.sim.set_omega(self.omega_mid + omega * self.omega_half)
        if self._alpha_index is not None:  # alpha g(i, n) of RAM (17)
            self.alpha[:] = self.alpha_mid + gait[:, self._alpha_index - start] * self.alpha_half
        if self._wave_index is not None:  # the shaped wave's amplitudes and lags
            self._apply_wave(gait[:, self._wave_index - start :])
        elif self._alpha_index is not None:
            self.sim.set_amplitude(self.alpha[:, None] * self._profile)

    def _apply_wave(self, actions: np.ndarray) -> None:
        """The wave's shape (:func:`envs.snake.gait.tapered_wave`): the lag delta and the
        tapers of the amplitudes alpha g(i, n) and of the lags, accumulated into the joints'
        phases psi_1 = 0, psi_(i+1) = psi_i + delta_i (``actions``: the filtered ones)."""
        self.wave[:, 0] = self.delta_mid + actions[:, 0] * self.delta_half
        self.wave[:, 1:] = actions[:, 1:] * self.taper_max
        amplitudes, lags = tapered_wave(
            self.alpha[:, None] * self._profile, *self.wave.T, self.amplitude_top
        )
        self.sim.set_amplitude(amplitudes)
        self.sim.set_phase_lag(joint_phases(lags))

    def course_update(self) -> np.ndarray:
        """With a commanded speed: the filtered along-path speed, an exponential moving
        average of this step's mean along-path speed with the time constant of one gait period
        2 pi / omega (docs/tasks.md#gait-modulation). With the cross_track_integral field: the
        integral of p_y b^2 / (b^2 + p_y^2), b the band, with p_y at the step's end, held within
        +-CROSS_INTEGRAL_LIMIT (docs/envs.md#observations). With the speed_error_integral
        field: the integral of (v_f - v*) / v* b^2 / (b^2 + p_y^2), b = speed_integral_band,
        held within +-speed_integral_limit. A straight path has no course to end."""
        if self.integrates_cross_track or self.integrates_speed_error:
            cross = (self.sim.position - self._path[:2]) @ self._normal
        if self.integrates_cross_track:
            integrate_cross_track(
                self.cross_integral,
                cross,
                self.config.cross_track_integral_band,
                self.control_period,
            )
        if self.speed_commanded:
            along = (self.sim.position - self._path[:2]) @ self._tangent
            speed = (along - self._along) / self.control_period
            self._along = along
            gain = -np.expm1(-self.control_period * self.sim.omega / (2.0 * math.pi))
            self.filtered_speed += gain * (speed - self.filtered_speed)
        if self.integrates_speed_error:
            integrate_near_path(
                self.speed_integral,
                self.filtered_speed / self.commanded_speed - 1.0,
                cross,
                self.config.speed_integral_band,
                self.control_period,
                self.config.speed_integral_limit,
            )
        return self._no_robot

    def exceeds_limits(self, m: dict[str, np.ndarray]) -> np.ndarray:
        cfg = self.config
        return (m["speed"] > cfg.max_speed) | (m["link_rate"] > cfg.max_link_rate)

    def measure(self) -> dict[str, np.ndarray]:
        sim = self.sim
        position = sim.position
        obs = np.empty((self.num_envs, self._full_obs_dim))
        # The fields after previous_action, which the kernel clips but does not compute.
        if self.speed_commanded:
            obs[:, self._speed_column] = self.commanded_speed / VELOCITY_SCALE
            obs[:, self._speed_column + 1] = self.filtered_speed / VELOCITY_SCALE
        if self.integrates_cross_track:
            obs[:, self._integral_column] = self.cross_integral / CROSS_INTEGRAL_SCALE
        if self.integrates_speed_error:
            obs[:, self._speed_integral_column] = self.speed_integral / SPEED_INTEGRAL_SCALE
        out = np.empty((self.num_envs, 6))
        _measure_and_observe(
            position,
            sim.heading,
            sim.velocity,
            sim.phase,
            sim.joint_angles,
            sim.joint_rates,
            sim.dtheta,
            self.prev_action,
            self._path,
            obs,
            out,
        )
        return {
            "position": position,
            "progress": out[:, ALONG],
            "cross": out[:, CROSS],
            "heading_error": out[:, HEADING_ERROR],
            "speed": out[:, SPEED],
            "link_rate": out[:, LINK_RATE],
            "forward_velocity": out[:, FORWARD_VELOCITY],
            "observation": obs,
        }

    def reward_terms(self, m, progress, step_energy, completed) -> dict[str, np.ndarray]:
        cfg = self.config
        dt = self.control_period
        # Scalar factors first: one array operation per factor (the single-robot step is
        # dominated by per-call overheads); an optional term at weight 0 is the shared zeros.
        abs_cross = np.abs(m["cross"])
        zeros = self._zeros
        terms = {
            "progress": cfg.progress_weight * progress,
            "cross_track": (-cfg.cross_track_weight * dt) * abs_cross,
            "heading": (cfg.heading_weight * dt) * (np.cos(m["heading_error"]) - 1.0),
            "energy": -cfg.energy_weight * step_energy,
            "action_rate": self.action_rate_term(cfg.action_rate_weight),
            "out_of_band": (-cfg.out_of_band_weight * dt) * (abs_cross > cfg.convergence_band)
            if cfg.out_of_band_weight
            else zeros,
            "on_path": (cfg.on_path_weight * dt)
            * np.exp(-np.square(m["cross"] * (1.0 / cfg.on_path_width)))
            if cfg.on_path_weight
            else zeros,
            # The step that ends the episode by leaving the corridor (episode_ends' rule).
            "corridor": -cfg.corridor_penalty * (abs_cross > cfg.corridor_half_width)
            if cfg.corridor_penalty
            else zeros,
        }
        if cfg.energy_reference_speed is not None:
            terms["energy"] = terms["energy"] * (cfg.energy_reference_speed / self.commanded_speed)
        if self.speed_commanded:
            error = np.abs(self.filtered_speed - self.commanded_speed)
            if cfg.relative_speed_error:
                error = error / self.commanded_speed
            terms["speed"] = (-cfg.speed_weight * dt) * error
        return terms

    def observe(self, m: dict[str, np.ndarray]) -> np.ndarray:
        if self._observed_columns is None:
            return m["observation"]
        return m["observation"][:, self._observed_columns]

    def info_columns(self, m, completed) -> dict:
        offset = np.add.reduce(self.sim.joint_offset, axis=1) / (self.params.n - 1)
        columns = {"joint_offset": offset, "omega": self.sim.omega}
        if self.config.modulate_amplitude:
            columns["alpha"] = self.alpha
        if self._wave_index is not None:
            for k, name in enumerate(("delta", "amplitude_taper", "lag_taper")):
                columns[name] = self.wave[:, k]
        if self.speed_commanded:
            columns["commanded_speed"] = self.commanded_speed
            columns["filtered_path_speed"] = self.filtered_speed
        if self.fluid is not None:
            columns["fluid_coefficients"] = self._fluid_column
        return columns

    @property
    def _fluid_column(self) -> np.ndarray:
        column = np.empty(self.num_envs, dtype=object)
        column[:] = [dict(c) for c in self.fluid_coefficients]  # a new dict per info
        return column

    # ---- rendering ---------------------------------------------------------------------------
    def render(self, index: int) -> np.ndarray:
        """The top view of :mod:`envs.snake.render`; on MuJoCo physics MuJoCo's own 3-D
        picture (:class:`envs.snake.mujoco.render.SnakeRenderer`) with the path and CM trace."""
        if self.config.physics == "mujoco":
            return self._mujoco_frame(index)
        from envs.snake.render import render_frame

        return render_frame(self, index)

    def _mujoco_frame(self, index: int) -> np.ndarray:
        from envs.snake.mujoco.render import SnakeRenderer

        renderers = self.__dict__.setdefault("_renderers", {})
        if index not in renderers:
            renderers[index] = SnakeRenderer(self.sim, index)
        renderer = renderers[index]
        renderer.trace = [p for p in self.traces[index][:-1]]  # the episode's, every step
        along = self.path.to_frame(np.array(self.traces[index] or [self.sim.position[index]]))
        ends = np.array([[along[:, 0].min() - 5.0, 0.0], [along[:, 0].max() + 5.0, 0.0]])
        return renderer.frame(self.path.from_frame(ends))

    def close(self) -> None:
        from envs.common.render import close_figure

        close_figure(self)
        for renderer in self.__dict__.pop("_renderers", {}).values():
            renderer.close()
