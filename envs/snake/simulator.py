"""A batch of snake robots swimming under gait control: the stateful shell around the dynamics.

Holds the state rows of :mod:`envs.snake.dynamics`, the gait each robot tracks and its phase,
and the current; :meth:`SnakeSimulator.advance` integrates over a control period in fixed
substeps. Kinematic read-outs (heading, CM velocity, joint angles, link end points) follow
docs/snake.md#kinematics. Used by the env, the gait explorer, the baselines' tests and the
benchmarks alike.

Integrators (docs/snake.md#integrators):

* ``rk4`` at 10 ms (default; PFL joints are not stiff, and 10 ms agrees with 2 ms within a
  millimetre over 20 s, see the tests).
* ``ros2`` (linearly implicit, L-stable Rosenbrock, :mod:`envs.common.integrators`) for the
  stiff direct-torque joints; default step 5 ms there. Explicit RK4 needs 0.25 ms or less in
  that mode (measured: it diverges from 0.35 ms with the default gains).
"""

from __future__ import annotations

import math
from typing import Protocol

import numpy as np

from envs.common.integrators import rosenbrock2_step
from envs.common.simulator import Simulator
from envs.snake.dynamics import SnakeDynamics
from envs.snake.gait import Gait
from envs.snake.params import SnakeParams

DEFAULT_STEP = {"rk4": 0.01, "ros2": 0.005}
DEFAULT_INTEGRATOR = {"pfl": "rk4", "torque": "ros2"}


class SnakePhysics(Simulator, Protocol):
    """What the snake task asks of a snake simulator beyond :class:`Simulator` (any physics:
    this analytic one or a MuJoCo body). Read-outs (B, ...) [SI, rad]; ``n`` links."""

    n: int
    params: SnakeParams

    @property
    def theta(self) -> np.ndarray:
        """Link angles theta_i, (B, n), link 1 = tail."""

    @property
    def dtheta(self) -> np.ndarray:
        """Link angular rates, (B, n) [rad/s]."""

    @property
    def joint_angles(self) -> np.ndarray:
        """phi_i = theta_i - theta_{i+1}, (B, n-1)."""

    @property
    def joint_rates(self) -> np.ndarray:
        """(B, n-1) [rad/s]."""

    @property
    def forward_velocity(self) -> np.ndarray:
        """v_t along the heading, RAM (4), (B,) [m/s]."""

    @property
    def phase(self) -> np.ndarray:
        """Gait phase omega t (mod 2 pi), (B,)."""

    @property
    def omega(self) -> np.ndarray:
        """Gait frequency, (B,) [rad/s]."""

    @property
    def joint_offset(self) -> np.ndarray:
        """Commanded joint offsets, (B, n-1) [rad]."""

    def reset(self, index, heading, position, current) -> None:
        """At rest, straight, along ``heading`` with the CM at ``position``, in ``current``."""

    def set_gait(self, gait: Gait, index=slice(None)) -> None: ...

    def set_joint_offset(self, offset: np.ndarray) -> None: ...

    def set_omega(self, omega: np.ndarray) -> None: ...

    def set_amplitude(self, amplitude: np.ndarray) -> None: ...

    def joint_torques_and_power(self) -> tuple[np.ndarray, np.ndarray]: ...

    def link_endpoints(self) -> np.ndarray: ...


class SnakeSimulator:
    """B snake robots with their gaits, in the inertial frame; all arrays have a leading B.

    Implements :class:`SnakePhysics`: the env's task reads it and commands it
    (:meth:`reset`, :meth:`set_gait`, :meth:`set_joint_offset`, :meth:`set_omega`,
    :meth:`set_amplitude`,
    :meth:`advance`, :meth:`clear_non_finite`) and never writes its arrays.
    """

    def __init__(
        self,
        params: SnakeParams,
        batch_size: int | None = None,
        joint_mode: str = "pfl",
        integrator: str | None = None,
        dt: float | None = None,
        robot_params: list[SnakeParams] | None = None,
    ) -> None:
        """The robots share ``params``, or each has its own entry of ``robot_params`` (same n;
        then ``batch_size`` defaults to their number), e.g. one fluid-coefficient set each."""
        if batch_size is None:
            batch_size = 1 if robot_params is None else len(robot_params)
        if batch_size < 1:
            raise ValueError(f"batch_size must be >= 1 (got {batch_size})")
        if robot_params is not None and len(robot_params) != batch_size:
            raise ValueError(
                f"robot_params has {len(robot_params)} entries for batch_size {batch_size}"
            )
        self.params = params
        self.n = params.n
        self.batch_size = batch_size
        self.dynamics = SnakeDynamics(params, joint_mode, robot_params)
        # Half link length per robot (B, 1) for the link end points.
        self._l = np.array([[p.l] for p in (robot_params or [params] * batch_size)])
        self.integrator = integrator or DEFAULT_INTEGRATOR[joint_mode]
        if self.integrator not in DEFAULT_STEP:
            raise ValueError(
                f"integrator must be one of {sorted(DEFAULT_STEP)} (got {integrator!r})"
            )
        self.dt = float(dt if dt is not None else DEFAULT_STEP[self.integrator])
        if not (self.dt > 0 and math.isfinite(self.dt)):
            raise ValueError(f"integration step dt must be > 0 (got {dt!r})")
        self.y = np.zeros((batch_size, self.dynamics.state_size))
        self._allocate_gait_state(self.n, batch_size)

    def _allocate_gait_state(self, n: int, b: int) -> None:
        """The per-robot gait commands, phase, current and clock (shared with the MuJoCo
        simulator, which borrows ``set_gait`` and ``advance``)."""
        self.amplitude = np.zeros((b, n - 1))
        self.phase_lag = np.zeros((b, n - 1))
        self.joint_offset = np.zeros((b, n - 1))
        self.omega = np.zeros(b)
        self.phase = np.zeros(b)
        self.current = np.zeros((b, 2))
        self.time = np.zeros(b)

    # ---- set-up --------------------------------------------------------------------------
    def reset(
        self,
        index: np.ndarray | slice = slice(None),
        heading: np.ndarray | float = 0.0,
        position: np.ndarray | tuple[float, float] = (0.0, 0.0),
        current: np.ndarray | tuple[float, float] = (0.0, 0.0),
    ) -> None:
        """At rest, straight (all joint angles zero), along ``heading``, CM at ``position``."""
        self.y[index] = 0.0
        self.y[index, : self.n] = np.asarray(heading, dtype=float)[..., None]
        self.y[index, self.n : self.n + 2] = position
        self.current[index] = current
        self.phase[index] = 0.0
        self.time[index] = 0.0

    def set_gait(self, gait: Gait, index: np.ndarray | slice = slice(None)) -> None:
        """Track ``gait`` (amplitude envelope, lag, offset phi0, omega) from now on."""
        self.amplitude[index] = gait.amplitudes(self.n)
        self.phase_lag[index] = gait.phase_lags(self.n)
        self.joint_offset[index] = gait.phi0
        self.omega[index] = gait.omega

    def set_robot_params(self, index: int, params: SnakeParams) -> None:
        """Robot ``index`` swims with ``params`` (same n) from now on, e.g. the fluid
        coefficients of a new episode; a batch needs per-robot ``robot_params`` for this."""
        self.dynamics.set_robot_params(index, params)
        self._l[index] = params.l

    def set_joint_offset(self, offset: np.ndarray) -> None:
        """Joint offsets (B, n-1), or (B, 1) for the same phi_0 on every joint [rad]."""
        self.joint_offset[:] = offset

    def set_omega(self, omega: np.ndarray) -> None:
        """Gait frequency of every robot, (B,) [rad/s]."""
        self.omega[:] = omega

    def set_amplitude(self, amplitude: np.ndarray) -> None:
        """Per-joint gait amplitudes alpha g(i, n), (B, n-1) [rad] (the pattern's phase and
        lags stay)."""
        self.amplitude[:] = amplitude

    def set_phase_lag(self, phase_lag: np.ndarray) -> None:
        """Per-joint phase lags of the pattern, (B, n-1) [rad] (RAM (17): (i - 1) delta; any
        profile, e.g. the free travelling waves of baselines/gait_optimize.py)."""
        self.phase_lag[:] = phase_lag

    def clear_non_finite(self, mask: np.ndarray) -> None:
        """Non-finite state entries of the masked robots set to 0 (see :class:`Simulator`)."""
        self.y[mask] = np.nan_to_num(self.y[mask], nan=0.0, posinf=0.0, neginf=0.0)

    # ---- time stepping -------------------------------------------------------------------
    def advance(self, duration: float) -> None:
        """Integrate every robot over exactly ``duration`` seconds: steps of ``dt``, and one
        shorter step for a remainder."""
        n_steps = int(math.floor(duration / self.dt + 1e-9))
        remainder = duration - n_steps * self.dt
        if n_steps:
            self._integrate(self.dt, n_steps)
        if remainder > 1e-9 * self.dt:
            self._integrate(remainder, 1)

    def _integrate(self, dt: float, n_steps: int) -> None:
        args = (self.amplitude, self.phase_lag, self.joint_offset, self.omega)
        if self.integrator == "rk4":
            self.dynamics.rk4(self.y, *args, self.phase, self.current, dt, n_steps)
        else:
            for k in range(n_steps):
                phase = self.phase + self.omega * k * dt

                def f(tau, y, phase=phase):
                    return self.dynamics.derivative(tau, y, *args, phase, self.current)[0]

                self.y[:] = rosenbrock2_step(f, 0.0, self.y, dt)
        elapsed = n_steps * dt
        self.phase = np.mod(self.phase + self.omega * elapsed, 2.0 * math.pi)
        self.time += elapsed

    # ---- read-outs ------------------------------------------------------------------
    @property
    def theta(self) -> np.ndarray:
        return self.y[:, : self.n]

    @property
    def dtheta(self) -> np.ndarray:
        return self.y[:, self.n + 2 : 2 * self.n + 2]

    @property
    def position(self) -> np.ndarray:
        """CM position p, (B, 2) [m]."""
        return self.y[:, self.n : self.n + 2]

    @property
    def velocity(self) -> np.ndarray:
        """CM velocity p_dot, (B, 2) [m/s]."""
        return self.y[:, 2 * self.n + 2 : 2 * self.n + 4]

    @property
    def energy(self) -> np.ndarray:
        """Actuator energy since reset, integral of sum |u_i phi_dot_i| [J]."""
        return self.y[:, -1]

    @property
    def heading(self) -> np.ndarray:
        """theta_bar = mean link angle, RAM (2) [rad]."""
        return np.add.reduce(self.theta, axis=1) / self.n

    @property
    def joint_angles(self) -> np.ndarray:
        """phi = D theta, (B, n-1) [rad]."""
        return self.theta[:, :-1] - self.theta[:, 1:]

    @property
    def joint_rates(self) -> np.ndarray:
        return self.dtheta[:, :-1] - self.dtheta[:, 1:]

    @property
    def forward_velocity(self) -> np.ndarray:
        """v_t = p_x_dot cos(theta_bar) + p_y_dot sin(theta_bar), RAM (4) [m/s]."""
        h = self.heading
        return self.velocity[:, 0] * np.cos(h) + self.velocity[:, 1] * np.sin(h)

    def joint_torques_and_power(self) -> tuple[np.ndarray, np.ndarray]:
        """Joint torques u (B, n-1) [N m] and power sum |u_i phi_dot_i| (B,) [W] now."""
        dy, u = self.dynamics.derivative(
            0.0,
            self.y,
            self.amplitude,
            self.phase_lag,
            self.joint_offset,
            self.omega,
            self.phase,
            self.current,
        )
        return u, dy[:, -1]

    def link_endpoints(self) -> np.ndarray:
        """Joint and end points of every link, (B, n+1, 2) [m], tail first."""
        K = self.params.kinematics.K
        l_ = self._l
        th = self.theta
        centres = np.stack(
            [
                -l_ * np.cos(th) @ K + self.position[:, :1],
                -l_ * np.sin(th) @ K + self.position[:, 1:],
            ],
            axis=-1,
        )  # (B, n, 2): X = -l K^T cos(theta) + e p_x
        half = l_[..., None] * np.stack([np.cos(th), np.sin(th)], axis=-1)
        return np.concatenate([centres[:, :1] - half[:, :1], centres + half], axis=1)

    def is_finite(self) -> np.ndarray:
        """Robots whose whole state is finite, (B,)."""
        return np.logical_and.reduce(np.isfinite(self.y), axis=1)
