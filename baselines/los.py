"""LOS and integral LOS path following for the snake robot (docs/controllers.md#los-guidance).

RAM (18)-(19): the heading reference looks ``Delta`` metres ahead along the path,

    theta_ref = -arctan(p_y / Delta)                                   (LOS)
    theta_ref = -arctan((p_y + sigma y_int) / Delta),
    y_int_dot = Delta p_y / ((p_y + sigma y_int)^2 + Delta^2)          (integral LOS)

and the joint offset steers toward it: ``phi_0 = k_theta (theta_bar - theta_ref)``, saturated
to +-phi_0,max (with phi = D theta, a positive phi_0 turns the robot clockwise, so this sign
turns it toward theta_ref; tests/test_los.py checks it). The policy reads p_y and the heading
error from the env observation only, through its declared layout (fields
``cross_track_error`` and ``heading_error`` of ``env.observation_layout``), and returns the
normalized gait action of ``SnakePathFollowing-v0``; the gait's frequency is left at its
nominal value. The action scaling comes from the env's arguments (``env.config``, a
:class:`envs.snake.task.SnakeTaskConfig`): the path itself is not needed, the observation is
already relative to it.

Gains (chosen by us; RAM's are not legible in our copy, docs/controllers.md#los-gains): look-ahead
distance Delta = 0.9 m (half the Mamba's body length, as in RAM's trials), k_theta = 0.5, phi_0,max
= the env's ``phi0_max_deg`` (30 deg by default), and for integral LOS sigma = 0.1. They make
all six trials of docs/snake.md#path-following-trials converge within 60 s (tests/test_los.py).
"""

from __future__ import annotations

import math

import numpy as np

from envs.common.observation import ObservationLayout
from envs.snake.task import SnakeTaskConfig, nominal_action

LOOK_AHEAD_DISTANCE = 0.9  # Delta in RAM (18) [m]
HEADING_GAIN = 0.5  # k_theta in RAM (19) [-]
INTEGRAL_GAIN = 0.1  # sigma of integral LOS [-]


def los_joint_offset(
    cross_track: np.ndarray,
    heading_error: np.ndarray,
    max_joint_offset: float,
    look_ahead_distance: float = LOOK_AHEAD_DISTANCE,
    heading_gain: float = HEADING_GAIN,
) -> np.ndarray:
    """RAM (18)-(19): the joint offset phi_0 [rad] that steers toward the LOS heading
    -arctan(p_y / Delta), saturated at +-``max_joint_offset``; ``cross_track`` is p_y (for
    integral LOS, p_y + sigma y_int), ``heading_error`` theta_bar - path angle [rad]."""
    heading_ref = -np.arctan(cross_track / look_ahead_distance)
    phi0 = heading_gain * (heading_error - heading_ref)
    return np.clip(phi0, -max_joint_offset, max_joint_offset)


class LOSPolicy:
    """(Integral) LOS guidance + joint-offset steering, acting through the env's gait actions."""

    def __init__(
        self,
        env=None,
        integral: bool = False,
        look_ahead_distance: float = LOOK_AHEAD_DISTANCE,
        heading_gain: float = HEADING_GAIN,
        integral_gain: float = INTEGRAL_GAIN,
        max_joint_offset: float | None = None,
        config: SnakeTaskConfig | None = None,
    ) -> None:
        """``env``: a SnakePathFollowing env or vector env, read for its arguments
        (``env.unwrapped.config``) and observation layout only; or give ``config`` instead.

        ``max_joint_offset``: the saturation phi_0,max of RAM (19) [rad]; default: the env's
        ``phi0_max_deg``; at most the actuator limit (``phi0_max_deg``, or
        ``joint_offset_max_deg`` for per-joint actions).
        """
        if config is None:
            if env is None:
                raise ValueError("LOSPolicy needs an env or a SnakeTaskConfig")
            config = env.unwrapped.config
        if look_ahead_distance <= 0 or heading_gain <= 0 or integral_gain <= 0:
            raise ValueError("LOS look-ahead distance and gains must be > 0")
        self.integral = integral
        self.look_ahead_distance = look_ahead_distance
        self.heading_gain = heading_gain
        self.integral_gain = integral_gain if integral else 0.0
        self.control_period = config.control_period
        self.phi0_max = math.radians(config.phi0_max_deg)
        self.joint_offset_max = math.radians(config.joint_offset_max_deg)
        self.action_mode = config.action_mode
        self.nominal_action = nominal_action(config)
        self.n_joints = config.snake_params().n - 1
        self.layout: ObservationLayout = config.observation_layout()
        limit = self.phi0_max if self.action_mode == "gait" else self.joint_offset_max
        self.max_joint_offset = self.phi0_max if max_joint_offset is None else max_joint_offset
        if not 0 < self.max_joint_offset <= limit * (1 + 1e-12):
            raise ValueError(
                f"LOS max_joint_offset must be in (0, {math.degrees(limit):g} deg], "
                "the env's actuator limit"
            )
        self.y_int = np.zeros(1)

    def reset(self) -> None:
        self.y_int = np.zeros(1)

    def reset_rows(self, done: np.ndarray) -> None:
        """Forget the integral of the batch rows whose episodes ended (``done`` True), as a
        vector env starts their next episodes while the other robots swim on."""
        if self.y_int.shape[0] == len(done):
            self.y_int = np.where(done, 0.0, self.y_int)

    def act(self, observation: np.ndarray) -> np.ndarray:
        obs = np.atleast_2d(np.asarray(observation, dtype=float))
        if self.y_int.shape[0] != obs.shape[0]:
            self.y_int = np.zeros(obs.shape[0])
        cross_track = self.layout.value(obs, "cross_track_error")[:, 0]  # p_y
        heading_error = self.layout.value(obs, "heading_error")  # theta_bar - path angle
        delta = self.look_ahead_distance
        shifted = cross_track + self.integral_gain * self.y_int
        phi0 = los_joint_offset(
            shifted, heading_error, self.max_joint_offset, delta, self.heading_gain
        )
        if self.integral:
            self.y_int = self.y_int + self.control_period * delta * cross_track / (
                shifted**2 + delta**2
            )
        action = np.tile(self.nominal_action, (obs.shape[0], 1))  # RAM (19) ^ saturated
        if self.action_mode == "gait":
            action[:, 0] = phi0 / self.phi0_max
        else:  # the same offset on every joint
            action[:, : self.n_joints] = np.clip(phi0 / self.joint_offset_max, -1.0, 1.0)[:, None]
        return action[0] if np.ndim(observation) == 1 else action

    def __repr__(self) -> str:
        kind = "ILOS" if self.integral else "LOS"
        return (
            f"{kind}(Delta={self.look_ahead_distance} m, k_theta={self.heading_gain}, "
            f"phi0_max={math.degrees(self.max_joint_offset):.0f} deg"
            + (f", sigma={self.integral_gain})" if self.integral else ")")
        )
