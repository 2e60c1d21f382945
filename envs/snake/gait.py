"""Sinusoidal gait patterns of the snake robot (docs/snake.md#gaits, RAM (17)).

    phi*_i(t) = alpha g(i, n) sin(omega t + (i - 1) delta) + phi_0,   i = 1 ... n-1

``g = 1`` is lateral undulation, ``g = (n - i) / (n + 1)`` eel-like motion. As in RAM, link 1
is the tail and link n the head: the wave travels from the head to the tail and pushes the
robot toward its head, and the eel-like amplitude grows from head to tail.
A :class:`Gait` turns into the per-joint arrays (amplitude, phase lag,
offset) that :mod:`envs.snake.dynamics` tracks; ``omega`` and the gait phase are kept apart
because an agent may change the frequency while the pattern stays continuous.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

ENVELOPES: dict[str, Callable[[np.ndarray, int], np.ndarray]] = {
    "lateral": lambda i, n: np.ones_like(i, dtype=float),
    "eel": lambda i, n: (n - i) / (n + 1.0),
}

# Reference gaits (docs/snake.md#gaits; degrees, degrees per second).
REFERENCE_GAITS: dict[str, dict[str, float]] = {
    "lateral": {"alpha_deg": 30.0, "omega_deg_s": 120.0, "delta_deg": 40.0},
    "eel": {"alpha_deg": 40.0, "omega_deg_s": 120.0, "delta_deg": 40.0},
}


def amplitude_profile(kind: str | Callable[[np.ndarray, int], np.ndarray], n: int) -> np.ndarray:
    """g(i, n) for joints i = 1 ... n-1; ``kind`` is a name or a callable g(i, n).

    Joint i sits between links i and i+1. With RAM's eel-like envelope (n - i)/(n + 1) the
    amplitude is largest at joint 1: link 1 is the tail, so the amplitude grows head to tail.
    """
    envelope = ENVELOPES.get(kind) if isinstance(kind, str) else kind
    if envelope is None:
        raise ValueError(f"unknown gait {kind!r}; choose one of {sorted(ENVELOPES)} or a callable")
    g = np.asarray(envelope(np.arange(1, n, dtype=float), n), dtype=float)
    if g.shape != (n - 1,) or not np.all(np.isfinite(g)):
        raise ValueError(f"gait envelope must give n-1 = {n - 1} finite values (got {g!r})")
    return g


@dataclass(frozen=True)
class Gait:
    """A sinusoidal gait: RAM (17) with envelope ``kind``; angles in rad, omega in rad/s."""

    kind: str = "lateral"
    alpha: float = math.radians(30.0)  # amplitude [rad]
    omega: float = math.radians(120.0)  # angular frequency [rad/s]
    delta: float = math.radians(40.0)  # phase lag between consecutive joints [rad]
    phi0: float = 0.0  # joint offset [rad] (steering)

    def __post_init__(self) -> None:
        for name in ("alpha", "omega", "delta", "phi0"):
            if not math.isfinite(getattr(self, name)):
                raise ValueError(f"Gait.{name} must be finite (got {getattr(self, name)!r})")
        if self.alpha < 0 or self.omega < 0:
            raise ValueError("Gait.alpha and Gait.omega must be >= 0")
        if self.kind not in ENVELOPES:
            raise ValueError(f"unknown gait {self.kind!r}; choose one of {sorted(ENVELOPES)}")

    @classmethod
    def reference(cls, kind: str, phi0: float = 0.0) -> Gait:
        """The reference gait for ``kind`` ('lateral' or 'eel')."""
        if kind not in REFERENCE_GAITS:
            raise ValueError(f"unknown gait {kind!r}; choose one of {sorted(REFERENCE_GAITS)}")
        ref = REFERENCE_GAITS[kind]
        return cls.from_degrees(
            kind, ref["alpha_deg"], ref["omega_deg_s"], ref["delta_deg"], math.degrees(phi0)
        )

    @classmethod
    def from_degrees(
        cls,
        kind: str,
        alpha_deg: float,
        omega_deg_s: float,
        delta_deg: float,
        phi0_deg: float = 0.0,
    ) -> Gait:
        return cls(
            kind,
            math.radians(alpha_deg),
            math.radians(omega_deg_s),
            math.radians(delta_deg),
            math.radians(phi0_deg),
        )

    def amplitudes(self, n: int) -> np.ndarray:
        """alpha g(i, n), joints 1 ... n-1 [rad]."""
        return self.alpha * amplitude_profile(self.kind, n)

    def phase_lags(self, n: int) -> np.ndarray:
        """(i - 1) delta, joints 1 ... n-1 [rad]."""
        return np.arange(n - 1) * self.delta

    def reference_angles(self, t: np.ndarray | float, n: int) -> np.ndarray:
        """phi*(t), shape (..., n-1): RAM (17) evaluated at times ``t``."""
        t = np.asarray(t, dtype=float)[..., None]
        return self.amplitudes(n) * np.sin(self.omega * t + self.phase_lags(n)) + self.phi0


def tapered_wave(
    amplitudes: np.ndarray,
    delta: np.ndarray,
    amplitude_taper: np.ndarray,
    lag_taper: np.ndarray,
    amplitude_top: float,
) -> tuple[np.ndarray, np.ndarray]:
    """A travelling wave with linear tapers, tail to head (docs/tasks.md#learned-wave-shapes).

    ``amplitudes`` (B, n-1) is the envelope alpha g(i, n) [rad]; ``delta``, ``amplitude_taper``
    and ``lag_taper`` (B,) [rad] are the mean lag and the tapers' values at the head joint
    (pair). Returns the joints' amplitudes alpha g(i, n) + amplitude_taper s_i within
    [0, ``amplitude_top``] and the pairs' lags delta + lag_taper s'_i >= 0, s and s' running
    from -1 at the tail to +1 at the head: RAM (17) is the wave without tapers.
    """
    joints = np.linspace(-1.0, 1.0, amplitudes.shape[1])
    pairs = np.linspace(-1.0, 1.0, amplitudes.shape[1] - 1)
    shaped = np.clip(amplitudes + amplitude_taper[:, None] * joints, 0.0, amplitude_top)
    lags = np.maximum(delta[:, None] + lag_taper[:, None] * pairs, 0.0)
    return shaped, lags


def joint_phases(lags: np.ndarray) -> np.ndarray:
    """The joints' phases psi (B, n-1) of the pairs' lags (B, n-2): psi_1 = 0,
    psi_(i+1) = psi_i + delta_i (RAM (17)'s (i - 1) delta for equal lags)."""
    phases = np.zeros((lags.shape[0], lags.shape[1] + 1))
    np.cumsum(lags, axis=1, out=phases[:, 1:])
    return phases
