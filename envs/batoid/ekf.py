"""Extended Kalman filter of the batoid's state from GPS, IMU and encoders, batched over robots.

Filter state (9 per robot)::

    s = [x, dx, y, dy, psi, dpsi, b_r, b_au, b_av]

the body state of :mod:`envs.batoid.dynamics` (ground frame) and the sensor biases of
:mod:`envs.batoid.sensors` (gyro, accelerometer surge and sway).

Prediction (one sample period T): the 3-DOF model itself, :meth:`BatoidBody.step_fin_law`
(RK4 with the fin thrust map of :mod:`envs.batoid.thrust` re-evaluated at every stage), driven
by the gait the fins achieved over the step as the flapper encoders read it. (The commanded
gait is not what the fins do: the actuators miss it by 4 % in amplitude and 8 % in frequency,
Cloitre 2013 ch. 2.3, a fixed miscalibration that white process noise cannot represent; see
``docs/sensing.md`` for what driving the model with the command measured.) Biases are random
walks. The Jacobian of the step is that of the same compiled RK4 step, carried through its
stages with the model's analytic slopes (:meth:`BatoidBody.step_fin_law_linearized`): exact
for the discrete step, at a quarter of the cost of the central differences (12 perturbed
copies of each robot) it replaced. The step is smooth except at the C0 kinks of the thesis
drag (|cos psi|, |sin psi|) and of the thrust law (u = 0), where the mean of the two one-sided
slopes is taken, as central differences give (``tests/test_batoid_dynamics.py`` checks the
Jacobian against central differences, ``tests/test_estimation.py`` against the analytic
linearization about straight-line motion).

Process noise: the encoder noise of the step's gait mapped through the thrust map to a force
error per fin held over the step (surge, sway and yaw accelerations), plus a small white
acceleration floor (``EKFConfig``, our tuning for linearization error), plus the bias walks
of the sensor config.

Measurements: GPS [x, y] (on fix steps only), heading psi (innovation wrapped), yaw rate
dpsi + b_r, body-frame acceleration R(psi)^T [ddx, ddy] + b_a with [ddx, ddy] the model's
(:meth:`BatoidBody.fin_law_linearization`, forces from the thrust law at the state's surge
speed, with its analytic Jacobian). Noise: the sensor config's (the filter assumes the
sensors' specifications). The force error of the step enters both the prediction and the
accelerometer's model, so process and measurement noise are correlated; the update carries
that cross-covariance exactly (:meth:`BatoidEKF._correct`). A missing measurement (no GPS
fix) has its rows of H and of the innovation set to zero, which gives it exactly zero gain.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from envs.batoid.dynamics import DPSI, DX, DY, PSI, STATE_SIZE, BatoidBody, X, Y, surge_speed
from envs.batoid.sensors import Measurements, SensorConfig
from envs.batoid.thrust import FinThrustMap
from envs.common.path import wrap_angle

N_STATES = STATE_SIZE + 3
B_R, B_AU, B_AV = STATE_SIZE, STATE_SIZE + 1, STATE_SIZE + 2
N_MEASUREMENTS = 6  # gps x, gps y, heading, yaw rate, accel surge, accel sway


@dataclass(frozen=True)
class EKFConfig:
    """Tuning of the batoid EKF (SI); the sensor noise comes from the sensor config."""

    acceleration_noise: float = 0.001  # white surge/sway acceleration floor [m/s^2]
    yaw_acceleration_noise: float = 0.001  # white yaw acceleration floor [rad/s^2]
    initial_speed_std: float = 0.01  # the robot starts at rest [m/s]
    initial_yaw_rate_std: float = 0.01  # [rad/s]

    def __post_init__(self) -> None:
        for name in (
            "acceleration_noise",
            "yaw_acceleration_noise",
            "initial_speed_std",
            "initial_yaw_rate_std",
        ):
            value = getattr(self, name)
            ok = isinstance(value, int | float) and not isinstance(value, bool)
            if not (ok and math.isfinite(value) and value > 0):
                raise ValueError(f"{name} must be a finite number > 0 (got {value!r})")


class BatoidEKF:
    """The filter of the module docstring for ``num_robots`` batoids sampled every ``period``.

    Use: ``reset(measurements)`` with the first sample (t = 0, the robot at rest), then after
    every control step ``update(measurements)`` with the sample taken at its end (its encoder
    reading is the gait the fins achieved over the step); both return the body-state estimate
    (B, 6) and its covariance (B, 6, 6). ``mean`` and ``covariance`` hold the full 9-state
    filter.
    """

    def __init__(
        self,
        num_robots: int,
        period: float,
        sensors: SensorConfig | None = None,
        config: EKFConfig | None = None,
        body: BatoidBody | None = None,
        thrust_map: FinThrustMap | None = None,
        dt: float = 0.025,
    ) -> None:
        """``body``, ``thrust_map``, ``dt`` (RK4 step) should be the simulator's model."""
        self.num_robots = num_robots
        self.period = period
        self.sensors = sensors or SensorConfig()
        self.config = config or EKFConfig()
        self.body = body or BatoidBody()
        self.thrust_map = thrust_map or FinThrustMap(body=self.body.params)
        self.n_substeps = max(1, round(period / dt))
        self.dt = period / self.n_substeps
        s = self.sensors
        self.gait_std = (
            math.radians(s.encoder_amplitude_noise_std_deg),
            s.encoder_frequency_noise_std_hz,
        )
        self.R = np.diag(
            [
                s.gps_noise_std**2,
                s.gps_noise_std**2,
                math.radians(s.heading_noise_std_deg) ** 2,
                math.radians(s.yaw_rate_noise_std_deg_s) ** 2,
                s.accel_noise_std**2,
                s.accel_noise_std**2,
            ]
        )
        self.bias_walk_var = period * np.array(
            [
                math.radians(s.yaw_rate_bias_walk_deg_s) ** 2,
                s.accel_bias_walk**2,
                s.accel_bias_walk**2,
            ]
        )
        self.floor_noise = self._floor_noise()
        self.mean = np.zeros((num_robots, N_STATES))
        self.covariance = np.tile(np.eye(N_STATES), (num_robots, 1, 1))

    # ---- public interface ----------------------------------------------------------------
    def reset(
        self, measurements: Measurements, indices: np.ndarray | None = None
    ) -> tuple[np.ndarray, np.ndarray]:
        """Start robots ``indices`` (default all) from their first sample, at rest.

        Position from the GPS fix (required), heading from the IMU, speeds zero; biases zero
        with the sensor config's initial spreads.
        """
        rows = np.arange(self.num_robots) if indices is None else np.asarray(indices)
        m = measurements
        if not np.all(m.gps_valid[rows]):
            raise ValueError("reset needs a GPS fix for every robot it starts")
        s, c = self.sensors, self.config
        self.mean[rows] = 0.0
        self.mean[rows, X] = m.gps[rows, 0]
        self.mean[rows, Y] = m.gps[rows, 1]
        self.mean[rows, PSI] = m.heading[rows]
        std = np.array(
            [
                s.gps_noise_std,
                c.initial_speed_std,
                s.gps_noise_std,
                c.initial_speed_std,
                math.radians(s.heading_noise_std_deg),
                c.initial_yaw_rate_std,
                math.radians(s.yaw_rate_bias_std_deg_s),
                s.accel_bias_std,
                s.accel_bias_std,
            ]
        )
        self.covariance[rows] = np.diag(std**2)
        return self.estimate

    def update(self, measurements: Measurements) -> tuple[np.ndarray, np.ndarray]:
        """Predict over the step that just ended with the gait its encoders read, then
        correct with the rest of ``measurements`` (taken at its end)."""
        amplitude, frequency = measurements.amplitude, measurements.frequency
        stall, inv_slip = self.thrust_map.law_coefficients(amplitude, frequency)
        force_var = self._force_variance(amplitude, frequency)
        self._predict(stall, inv_slip, force_var)
        self._correct(measurements, stall, inv_slip, force_var)
        return self.estimate

    @property
    def estimate(self) -> tuple[np.ndarray, np.ndarray]:
        """Body state (B, 6) and its covariance (B, 6, 6) (copies)."""
        return (
            self.mean[:, :STATE_SIZE].copy(),
            self.covariance[:, :STATE_SIZE, :STATE_SIZE].copy(),
        )

    # ---- model pieces --------------------------------------------------------------------
    def _body_acceleration(
        self, states: np.ndarray, stall: np.ndarray, inv_slip: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        """The model's body-frame [surge, sway] acceleration (B, 2) at ``states`` (B, 6) and
        its Jacobian (B, 2, 6): R(psi)^T [ddx, ddy] differentiated, rotation included."""
        d, jac = self.body.fin_law_linearization(states, stall, inv_slip)
        psi = states[:, PSI]
        c, s = np.cos(psi), np.sin(psi)
        acc = np.column_stack([c * d[:, DX] + s * d[:, DY], -s * d[:, DX] + c * d[:, DY]])
        c, s = c[:, None], s[:, None]
        acc_jac = np.stack(
            [c * jac[:, DX] + s * jac[:, DY], -s * jac[:, DX] + c * jac[:, DY]], axis=1
        )
        acc_jac[:, 0, PSI] += acc[:, 1]
        acc_jac[:, 1, PSI] -= acc[:, 0]
        return acc, acc_jac

    def _force_variance(self, amplitude: np.ndarray, frequency: np.ndarray) -> np.ndarray:
        """Variance (B, 2) of each fin's force from the encoder noise, at the current surge.

        First order: var F = (dF/dA sigma_A)^2 + (dF/df sigma_f)^2, derivatives by central
        differences of the thrust map.
        """
        surge = surge_speed(self.mean[:, :STATE_SIZE])[:, None]
        sa, sf = self.gait_std
        fm = self.thrust_map
        h = 1e-5
        d_a = fm.force(amplitude + h, frequency, surge) - fm.force(amplitude - h, frequency, surge)
        d_f = fm.force(amplitude, frequency + h, surge) - fm.force(amplitude, frequency - h, surge)
        return (d_a / (2 * h) * sa) ** 2 + (d_f / (2 * h) * sf) ** 2

    def _fin_force_effects(self, psi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """How a fin-force error held over the step moves the state and the accelerometer.

        Returns G_w (B, 9, 2): state change per newton of left / right force error (an
        acceleration a held over T moves position by a T^2 / 2 and speed by a T; each fin
        pushes along (cos phi, -+sin phi) in the body frame and turns by -+R / I_zz), and D_w
        (6, 2): the change of the measurement vector (the body-frame acceleration rows).
        """
        p = self.body.params
        T = self.period
        m = p.total_mass
        body = np.array(
            [
                [math.cos(p.phi) / m, math.cos(p.phi) / m],  # surge acceleration
                [-math.sin(p.phi) / m, math.sin(p.phi) / m],  # sway acceleration
            ]
        )
        cos, sin = np.cos(psi)[:, None], np.sin(psi)[:, None]
        ground_x = cos * body[0] - sin * body[1]  # (B, 2)
        ground_y = sin * body[0] + cos * body[1]
        g = np.zeros((len(psi), N_STATES, 2))
        g[:, X], g[:, DX] = 0.5 * T**2 * ground_x, T * ground_x
        g[:, Y], g[:, DY] = 0.5 * T**2 * ground_y, T * ground_y
        yaw = np.array([-p.R / p.I_zz, p.R / p.I_zz])
        g[:, PSI], g[:, DPSI] = 0.5 * T**2 * yaw, T * yaw
        d = np.zeros((N_MEASUREMENTS, 2))
        d[4:6] = body
        return g, d

    def _predict(self, stall, inv_slip, force_var) -> None:
        prior = self.mean[:, :STATE_SIZE]
        nxt = prior.copy()
        jac = self.body.step_fin_law_linearized(nxt, stall, inv_slip, self.dt, self.n_substeps)
        b = self.num_robots
        F = np.tile(np.eye(N_STATES), (b, 1, 1))
        F[:, :STATE_SIZE, :STATE_SIZE] = jac
        self.mean[:, :STATE_SIZE] = nxt
        g_w, _ = self._fin_force_effects(prior[:, PSI])
        self._force_state = g_w * force_var[:, None, :]  # cov(state change, force error)
        Q = self._force_state @ np.swapaxes(g_w, 1, 2) + self.floor_noise
        self.covariance = F @ self.covariance @ np.swapaxes(F, 1, 2) + Q

    def _floor_noise(self) -> np.ndarray:
        """Acceleration floors (isotropic in the plane, yaw) held over the step, bias walks."""
        T, c = self.period, self.config
        q = np.zeros((N_STATES, N_STATES))
        for (pos, vel), std in (
            ((X, DX), c.acceleration_noise),
            ((Y, DY), c.acceleration_noise),
            ((PSI, DPSI), c.yaw_acceleration_noise),
        ):
            q[pos, pos] = std**2 * T**4 / 4
            q[pos, vel] = q[vel, pos] = std**2 * T**3 / 2
            q[vel, vel] = std**2 * T**2
        q[B_R, B_R], q[B_AU, B_AU], q[B_AV, B_AV] = self.bias_walk_var
        return q

    def _correct(self, m: Measurements, stall, inv_slip, force_var) -> None:
        """EKF update with the fin-force error shared by the prediction and the accelerometer:
        C = cov(process noise, measurement noise) = G_w Sigma_w D_w^T, S = H P H^T + H C +
        C^T H^T + R, K = (P H^T + C) S^-1, P <- P - K S K^T."""
        b = self.num_robots
        x = self.mean
        acc, acc_jac = self._body_acceleration(x[:, :STATE_SIZE], stall, inv_slip)
        H = np.zeros((b, N_MEASUREMENTS, N_STATES))
        H[:, 0, X] = H[:, 1, Y] = H[:, 2, PSI] = H[:, 3, DPSI] = H[:, 3, B_R] = 1.0
        H[:, 4:6, :STATE_SIZE] = acc_jac
        H[:, 4, B_AU] = H[:, 5, B_AV] = 1.0
        valid = np.ones((b, N_MEASUREMENTS), dtype=bool)
        valid[:, 0:2] = m.gps_valid[:, None]
        innovation = np.column_stack(
            [
                np.where(m.gps_valid, m.gps[:, 0] - x[:, X], 0.0),
                np.where(m.gps_valid, m.gps[:, 1] - x[:, Y], 0.0),
                wrap_angle(m.heading - x[:, PSI]),
                m.yaw_rate - x[:, DPSI] - x[:, B_R],
                m.acceleration[:, 0] - acc[:, 0] - x[:, B_AU],
                m.acceleration[:, 1] - acc[:, 1] - x[:, B_AV],
            ]
        )
        H *= valid[:, :, None]
        _, d_w = self._fin_force_effects(x[:, PSI])
        R = self.R + (d_w * force_var[:, None, :]) @ d_w.T  # (B, 6, 6)
        C = self._force_state @ d_w.T  # (B, 9, 6), zero in the GPS columns
        P = self.covariance
        Ht = np.swapaxes(H, 1, 2)
        PHt_C = P @ Ht + C
        S = H @ PHt_C + np.swapaxes(C, 1, 2) @ Ht + R
        gain = np.swapaxes(np.linalg.solve(S, np.swapaxes(PHt_C, 1, 2)), 1, 2)
        self.mean = x + np.einsum("bij,bj->bi", gain, innovation)
        P = P - gain @ S @ np.swapaxes(gain, 1, 2)
        self.covariance = 0.5 * (P + np.swapaxes(P, 1, 2))
