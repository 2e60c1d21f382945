"""A batch of snake robots in MuJoCo physics, with the interface of ``SnakeSimulator``.

Same state read-outs, gait arrays (``amplitude``, ``phase_lag``, ``joint_offset``, ``omega``,
``phase``), ``current`` and ``time`` as :class:`envs.snake.simulator.SnakeSimulator`, so that
code written against the analytic simulator drives this one. Each robot has its own
``MjModel`` copy (the current is the model's ``option/wind``, one per robot) and ``MjData``.
The joint torque is the analytic model's direct-torque PD law (``joint_mode="torque"``), see
:mod:`envs.snake.mujoco.model`; the energy is integrated from MuJoCo's actuator force and
velocity each physics step (left rectangle rule).
"""

from __future__ import annotations

import copy
import math

import mujoco
import numpy as np
from mujoco import rollout

from envs.snake.mujoco.fitted import fitted_fluid
from envs.snake.mujoco.model import MujocoFluid, build_model, joint_addresses
from envs.snake.params import SnakeParams
from envs.snake.simulator import SnakeSimulator


def _chain_offsets(w: np.ndarray, l_: float) -> np.ndarray:
    """-l (w_n + 2 w_{n-1} + ... + 2 w_{i+1} + w_i) for every link i, (B, n, 2); w: (B, n, 2)."""
    steps = w[:, 1:] + w[:, :-1]
    tail_sums = np.cumsum(steps[:, ::-1], axis=1)[:, ::-1]
    return -l_ * np.concatenate([tail_sums, np.zeros_like(w[:, :1])], axis=1)


def head_relative_centres(theta: np.ndarray, l_: float) -> np.ndarray:
    """Link centres relative to the head link's centre, (B, n, 2), for link angles (B, n).

    Walking from the head: X_i = X_{i+1} - l (u(theta_{i+1}) + u(theta_i)), u = (cos, sin).
    """
    return _chain_offsets(np.stack([np.cos(theta), np.sin(theta)], axis=-1), l_)


STATE_SPEC = mujoco.mjtState.mjSTATE_FULLPHYSICS


class MujocoSnakeSimulator:
    """B snake robots in MuJoCo with their gaits; all read-outs have a leading B."""

    joint_mode = "torque"

    # The same commands and kinematic read-outs as the analytic simulator (they use only
    # the attributes both share: theta, velocity, the gait arrays, dt and _integrate).
    _allocate_gait_state = SnakeSimulator._allocate_gait_state
    set_gait = SnakeSimulator.set_gait
    set_amplitude = SnakeSimulator.set_amplitude
    advance = SnakeSimulator.advance
    heading = SnakeSimulator.heading
    forward_velocity = SnakeSimulator.forward_velocity

    def __init__(
        self, params: SnakeParams, batch_size: int = 1, fluid: MujocoFluid | None = None
    ) -> None:
        """``fluid``: MuJoCo's fluid coefficients; default the fitted set of ``params.preset``
        (:func:`envs.snake.mujoco.fitted.fitted_fluid`)."""
        if batch_size < 1:
            raise ValueError(f"batch_size must be >= 1 (got {batch_size})")
        self.params = params
        self.n = params.n
        self.batch_size = batch_size
        self.fluid = fluid if fluid is not None else fitted_fluid(params)
        self.dt = self.fluid.timestep
        base = build_model(params, self.fluid)
        self.models = [base] + [copy.copy(base) for _ in range(batch_size - 1)]
        self.datas = [mujoco.MjData(m) for m in self.models]
        self._rollout_data = mujoco.MjData(base)  # rollout's scratch (one thread)
        self._state_size = mujoco.mj_stateSize(base, STATE_SPEC)
        self._qadr, self._dadr = joint_addresses(base, self.n)
        n, b = self.n, batch_size
        self._allocate_gait_state(n, b)
        self._energy = np.zeros(b)
        self._qpos = np.zeros((b, n + 2))  # head x, y, theta_n, phi_1 ... phi_{n-1}
        self._qvel = np.zeros((b, n + 2))
        self._gather()

    # ---- set-up --------------------------------------------------------------------------
    def reset(
        self,
        index: np.ndarray | slice = slice(None),
        heading: np.ndarray | float = 0.0,
        position: np.ndarray | tuple[float, float] = (0.0, 0.0),
        current: np.ndarray | tuple[float, float] = (0.0, 0.0),
    ) -> None:
        """At rest, straight (all joint angles zero), along ``heading``, CM at ``position``."""
        robots = np.atleast_1d(np.arange(self.batch_size)[index])
        heading = np.broadcast_to(np.asarray(heading, dtype=float), robots.shape)
        position = np.broadcast_to(np.asarray(position, dtype=float), (*robots.shape, 2))
        self.current[robots] = current
        # Straight body: the head centre is (n - 1) l ahead of the CM.
        ahead = (self.n - 1) * self.params.l
        for k, i in enumerate(robots):
            model, data = self.models[i], self.datas[i]
            mujoco.mj_resetData(model, data)
            data.qpos[0] = position[k, 0] + ahead * math.cos(heading[k])
            data.qpos[1] = position[k, 1] + ahead * math.sin(heading[k])
            data.qpos[2] = heading[k]
            model.opt.wind[:2] = self.current[i]
        self.phase[robots] = 0.0
        self.time[robots] = 0.0
        self._energy[robots] = 0.0
        self._gather()

    def set_joint_offset(self, offset: np.ndarray) -> None:
        """Joint offsets (B, n-1), or (B, 1) for the same phi_0 on every joint [rad]."""
        self.joint_offset[:] = offset

    def set_omega(self, omega: np.ndarray) -> None:
        """Gait frequency of every robot, (B,) [rad/s]."""
        self.omega[:] = omega

    def clear_non_finite(self, mask: np.ndarray) -> None:
        """Non-finite physics state and energy of the masked robots set to 0, so that a
        diverged robot has finite read-outs until it is reset."""
        for i in np.flatnonzero(mask):
            model, data = self.models[i], self.datas[i]
            state = np.empty(self._state_size)
            mujoco.mj_getState(model, data, state, STATE_SPEC)
            mujoco.mj_setState(
                model, data, np.nan_to_num(state, nan=0.0, posinf=0.0, neginf=0.0), STATE_SPEC
            )
        self._energy[mask] = np.nan_to_num(self._energy[mask], nan=0.0, posinf=0.0, neginf=0.0)
        self._gather()

    def set_fluid(self, fluid: MujocoFluid, index: np.ndarray | slice = slice(None)) -> None:
        """Give the robots ``index`` the fluid coefficients and viscosity of ``fluid`` (its
        time step must be this simulator's)."""
        if fluid.timestep != self.dt:
            raise ValueError(
                f"fluid.timestep {fluid.timestep} differs from the simulator's {self.dt}"
            )
        for i in np.arange(self.batch_size)[index]:
            fluid_geoms = self.models[i].geom_fluid[:, 0] > 0
            self.models[i].geom_fluid[fluid_geoms, 1:6] = fluid.fluidcoef
            self.models[i].opt.viscosity = fluid.viscosity

    def _integrate(self, dt: float, n_steps: int) -> None:
        """``n_steps`` physics steps of ``dt`` for every robot in one ``mujoco.rollout`` call.

        The gait reference is open loop (the PD feedback is in the actuators' bias), so the
        controls of the whole call are computed up front: ctrl = k_p phi* + k_d phi_dot*.
        """
        kp, kd = self.params.k_p, self.params.k_d
        t = dt * np.arange(n_steps)[None, :, None]
        arg = self.phase[:, None, None] + self.omega[:, None, None] * t + self.phase_lag[:, None]
        amp = self.amplitude[:, None]
        control = kp * (amp * np.sin(arg) + self.joint_offset[:, None]) + kd * amp * self.omega[
            :, None, None
        ] * np.cos(arg)
        for model in self.models:
            model.opt.timestep = dt
        initial = np.empty((self.batch_size, self._state_size))
        for i, (model, data) in enumerate(zip(self.models, self.datas, strict=True)):
            mujoco.mj_getState(model, data, initial[i], STATE_SPEC)
        state, sensors = rollout.rollout(
            self.models, self._rollout_data, initial, control, persistent_pool=False
        )
        for i, (model, data) in enumerate(zip(self.models, self.datas, strict=True)):
            mujoco.mj_setState(model, data, state[i, -1], STATE_SPEC)
            model.opt.timestep = self.dt
        # Sensors hold each step's start-state actuator force and velocity: P = sum |u phi_dot|.
        nu = self.n - 1
        power = np.abs(sensors[..., :nu] * sensors[..., nu:]).sum(axis=-1)
        self._energy += dt * power.sum(axis=1)
        elapsed = n_steps * dt
        self.phase = np.mod(self.phase + self.omega * elapsed, 2.0 * math.pi)
        self.time += elapsed
        self._gather()

    def _gather(self) -> None:
        """Copy every robot's planar coordinates into the (B, n+2) arrays the read-outs use."""
        cols = np.concatenate([[0, 1, 2], self._qadr])
        dcols = np.concatenate([[0, 1, 2], self._dadr])
        for i, data in enumerate(self.datas):
            self._qpos[i] = data.qpos[cols]
            self._qvel[i] = data.qvel[dcols]

    # ---- read-outs (the analytic model's kinematics, docs/snake.md) ----------------------
    @property
    def joint_angles(self) -> np.ndarray:
        """phi_i = theta_i - theta_{i+1}, (B, n-1) [rad] (MuJoCo's hinge angles)."""
        return self._qpos[:, 3:]

    @property
    def joint_rates(self) -> np.ndarray:
        return self._qvel[:, 3:]

    @property
    def theta(self) -> np.ndarray:
        """Link angles, tail first: theta_i = theta_n + sum_{j >= i} phi_j, (B, n) [rad]."""
        tail_sums = np.cumsum(self.joint_angles[:, ::-1], axis=1)[:, ::-1]
        return (
            np.concatenate([tail_sums, np.zeros((self.batch_size, 1))], axis=1) + self._qpos[:, 2:3]
        )

    @property
    def dtheta(self) -> np.ndarray:
        tail_sums = np.cumsum(self.joint_rates[:, ::-1], axis=1)[:, ::-1]
        return (
            np.concatenate([tail_sums, np.zeros((self.batch_size, 1))], axis=1) + self._qvel[:, 2:3]
        )

    def _link_centres(self) -> tuple[np.ndarray, np.ndarray]:
        """Link CM positions and velocities, (B, n, 2) each, tail first."""
        th, dth = self.theta, self.dtheta
        du = np.stack([-np.sin(th), np.cos(th)], axis=-1) * dth[..., None]
        return (
            head_relative_centres(th, self.params.l) + self._qpos[:, None, :2],
            _chain_offsets(du, self.params.l) + self._qvel[:, None, :2],
        )

    @property
    def position(self) -> np.ndarray:
        """CM position p, (B, 2) [m]."""
        return self._link_centres()[0].mean(axis=1)

    @property
    def velocity(self) -> np.ndarray:
        """CM velocity p_dot, (B, 2) [m/s]."""
        return self._link_centres()[1].mean(axis=1)

    @property
    def energy(self) -> np.ndarray:
        """Actuator energy since reset, integral of sum |u_i phi_dot_i| [J]."""
        return self._energy.copy()

    def joint_torques_and_power(self) -> tuple[np.ndarray, np.ndarray]:
        """Joint torques u (B, n-1) [N m] of the PD law now and power sum |u_i phi_dot_i| [W]."""
        arg = self.phase[:, None] + self.phase_lag
        ref = self.amplitude * np.sin(arg) + self.joint_offset
        dref = self.amplitude * self.omega[:, None] * np.cos(arg)
        u = self.params.k_p * (ref - self.joint_angles) + self.params.k_d * (
            dref - self.joint_rates
        )
        return u, np.abs(u * self.joint_rates).sum(axis=1)

    def link_endpoints(self) -> np.ndarray:
        """Joint and end points of every link, (B, n+1, 2) [m], tail first."""
        centres = self._link_centres()[0]
        th = self.theta
        half = self.params.l * np.stack([np.cos(th), np.sin(th)], axis=-1)
        return np.concatenate([centres[:, :1] - half[:, :1], centres + half], axis=1)

    def is_finite(self) -> np.ndarray:
        """Robots whose whole state is finite, (B,)."""
        return np.isfinite(self._qpos).all(axis=1) & np.isfinite(self._qvel).all(axis=1)
