"""Helpers shared by the snake tests: run a batch of gaits and record the trajectory.

Imported by the test modules as ``snake_helpers`` (pytest puts ``tests/`` on ``sys.path``).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from envs.snake.gait import Gait
from envs.snake.params import SnakeParams
from envs.snake.simulator import SnakeSimulator


@dataclass(frozen=True)
class Trajectory:
    """Samples of a simulated batch; index order (sample, robot, ...)."""

    time: np.ndarray  # (T,) [s]
    position: np.ndarray  # (T, B, 2) CM [m]
    heading: np.ndarray  # (T, B) mean link angle [rad]
    joint_angles: np.ndarray  # (T, B, n-1) [rad]
    sim: SnakeSimulator  # the simulator, in its final state


def simulate(
    params: SnakeParams,
    gaits: Gait | Sequence[Gait],
    duration: float,
    sample_period: float = 0.1,
    joint_mode: str = "pfl",
    integrator: str | None = None,
    dt: float | None = None,
) -> Trajectory:
    """Swim each gait (one robot per gait) from rest at the origin, heading +x."""
    gaits = [gaits] if isinstance(gaits, Gait) else list(gaits)
    sim = SnakeSimulator(params, len(gaits), joint_mode=joint_mode, integrator=integrator, dt=dt)
    sim.reset()
    for b, gait in enumerate(gaits):
        sim.set_gait(gait, index=b)
    n_samples = round(duration / sample_period)
    time = [0.0]
    position = [sim.position.copy()]
    heading = [sim.heading.copy()]
    joints = [sim.joint_angles.copy()]
    for _ in range(n_samples):
        sim.advance(sample_period)
        time.append(float(sim.time[0]))
        position.append(sim.position.copy())
        heading.append(sim.heading.copy())
        joints.append(sim.joint_angles.copy())
    return Trajectory(np.array(time), np.array(position), np.array(heading), np.array(joints), sim)


def max_distance(a: np.ndarray, b: np.ndarray) -> float:
    """Largest Euclidean distance between two position series of shape (..., 2) [m]."""
    return float(np.linalg.norm(a - b, axis=-1).max())
