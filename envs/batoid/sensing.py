"""What the batoid robot knows of itself when ``BatoidWaypoint-v0(sensors=...)`` is on.

The sensors of :mod:`envs.batoid.sensors` sample the simulator's true state after every
control step (and at reset); the EKF of :mod:`envs.batoid.ekf` fuses them into an estimate of
the body state; a second :class:`envs.common.path.CourseBatch` switches legs on the *estimated*
position, as the robot itself would. The task computes the policy's observation from this
estimate, and its rewards, ends and metrics from the truth (``docs/sensing.md``).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from envs.batoid.dynamics import X, Y
from envs.batoid.ekf import BatoidEKF, EKFConfig
from envs.batoid.sensors import Measurements, SensorConfig, SensorModel
from envs.batoid.simulator import BatoidPhysics
from envs.common.path import CourseBatch

ESTIMATORS = ("ekf",)
SENSOR_STREAM = 1  # spawn key of the sensors' random stream (the task's is the seed itself)
MARGIN_STREAM = 2  # spawn key of the per-episode margin's draw (estimate_margin_sigmas_range)


def sensor_seed(seed: int | None) -> np.random.SeedSequence | None:
    """The sensors' seed for an episode seed: an independent stream spawned from it, so the
    task's draws (course, start, actuator errors) are those of the env without sensors."""
    return None if seed is None else np.random.SeedSequence(seed, spawn_key=(SENSOR_STREAM,))


class SensedState:
    """Sensors, EKF and the estimate's course tracker for B robots of one simulator."""

    def __init__(
        self,
        sim: BatoidPhysics,
        config: SensorConfig,
        control_period: float,
        dt: float,
        acceptance_radius: float,
        switch_margin: float = 0.0,
        margin_on_line: bool = True,
        margin_sigmas: float = 0.0,
        margin_sigmas_range: tuple[float, float] | None = None,
    ) -> None:
        b = sim.batch_size
        self.sim = sim
        self.sensors = SensorModel(config, b, control_period)
        self.ekf = BatoidEKF(b, control_period, config, None, sim.body, sim.thrust_map, dt)
        self._dt = dt
        self.courses = CourseBatch(b, acceptance_radius, switch_margin, margin_on_line)
        # The margin's part that scales with the estimate's uncertainty: k per robot (0: a
        # fixed margin), drawn at every reset when a range is given.
        self._base_margin = switch_margin
        self.margin_sigmas = np.full(b, float(margin_sigmas))
        self._margin_sigmas_range = margin_sigmas_range
        drawn = margin_sigmas_range is not None
        self._margin_rngs = [np.random.default_rng() for _ in range(b)] if drawn else []
        self.measurements: Measurements | None = None

    def use_filter(
        self, sensors: SensorConfig | None = None, config: EKFConfig | None = None
    ) -> None:
        """Replace the filter by one that assumes ``sensors`` (default: the simulated ones; a
        different config is a mismatched filter) and is tuned by ``config``; before a reset."""
        sim = self.sim
        self.ekf = BatoidEKF(
            self.ekf.num_robots,
            self.ekf.period,
            sensors or self.sensors.config,
            config,
            sim.body,
            sim.thrust_map,
            self._dt,
        )

    def reset(
        self, indices: np.ndarray, seeds: Sequence[int | None], true_courses: CourseBatch
    ) -> None:
        """New episodes for ``indices`` (the simulator already reset): fresh sensor biases,
        the first sample (with a GPS fix), the filter started from it, the course copied."""
        sim = self.sim
        meas = self.sensors.reset(
            indices,
            [sensor_seed(s) for s in seeds],
            sim.state,
            sim.acceleration,
            *sim.achieved_gait,
        )
        self.ekf.reset(meas, indices)
        for i, seed in zip(indices, seeds, strict=True):
            self.courses.set_course(int(i), true_courses.course(int(i)))
            if self._margin_sigmas_range is not None:
                if seed is not None:  # else the robot's stream goes on, as the sensors' do
                    stream = np.random.SeedSequence(seed, spawn_key=(MARGIN_STREAM,))
                    self._margin_rngs[i] = np.random.default_rng(stream)
                self.margin_sigmas[i] = self._margin_rngs[i].uniform(*self._margin_sigmas_range)
        self._merge(meas, indices)

    def update(self) -> None:
        """After a control step: sample the sensors, update the filter and its course."""
        sim = self.sim
        self.measurements = self.sensors.measure(sim.state, sim.acceleration, *sim.achieved_gait)
        self.ekf.update(self.measurements)
        if self.margin_sigmas.any():
            margin = self._base_margin + self.margin_sigmas * self.position_sigma
            self.courses.set_margin(margin)
        self.courses.update(self.position)

    def _merge(self, meas: Measurements, indices: np.ndarray) -> None:
        if self.measurements is None:
            self.measurements = meas
            return
        for name, value in vars(meas).items():
            getattr(self.measurements, name)[indices] = value[indices]

    @property
    def state(self) -> np.ndarray:
        """Estimated body state (B, 6), the layout of :mod:`envs.batoid.dynamics` (a view)."""
        return self.ekf.mean[:, :6]

    @property
    def position(self) -> np.ndarray:
        return self.ekf.mean[:, [X, Y]]

    @property
    def position_sigma(self) -> np.ndarray:
        """The estimate's position standard deviation along its worst axis [m], (B,): the
        square root of the largest eigenvalue of the filter's 2x2 position covariance."""
        p = self.ekf.covariance
        a, c, b = p[:, X, X], p[:, Y, Y], p[:, X, Y]
        return np.sqrt(0.5 * (a + c) + np.sqrt(0.25 * (a - c) ** 2 + b * b))

    @property
    def covariance_trace(self) -> np.ndarray:
        """Trace of the body state's covariance, (B,) (mixed units: m^2, (m/s)^2, rad^2...)."""
        return np.trace(self.ekf.covariance[:, :6, :6], axis1=1, axis2=2)

    @property
    def gps_valid(self) -> np.ndarray:
        """Whether the last sample had a GPS fix, (B,)."""
        return self.measurements.gps_valid
