"""Straight-path geometry: the path frame, cross-track and heading errors (batched).

A straight path is the line through ``origin`` with direction angle ``angle``. Its frame has
the x axis along the path and the y axis to its left; a point's path-frame y coordinate is the
cross-track error (spec snake §7: the path is the x axis after a rotation/translation).
A waypoint course is a chain of such segments (see :class:`Segment`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


def wrap_angle(angle: np.ndarray | float) -> np.ndarray | float:
    """Angle wrapped to [-pi, pi)."""
    return (np.asarray(angle) + math.pi) % (2.0 * math.pi) - math.pi


@dataclass(frozen=True)
class Segment:
    """The straight line through ``origin`` with direction ``angle`` [rad]."""

    origin: tuple[float, float] = (0.0, 0.0)
    angle: float = 0.0

    @classmethod
    def between(cls, start: tuple[float, float], end: tuple[float, float]) -> Segment:
        """The segment from ``start`` to ``end`` (its frame's origin is ``start``)."""
        if math.isclose(start[0], end[0]) and math.isclose(start[1], end[1]):
            raise ValueError(f"a segment needs two distinct points (got {start} twice)")
        return cls(tuple(map(float, start)), math.atan2(end[1] - start[1], end[0] - start[0]))

    @classmethod
    def offset_line(cls, angle: float = 0.0, offset: float = 0.0) -> Segment:
        """The x axis rotated by ``angle`` and shifted by ``offset`` along its left normal."""
        return cls((-offset * math.sin(angle), offset * math.cos(angle)), angle)

    @property
    def tangent(self) -> np.ndarray:
        return np.array([math.cos(self.angle), math.sin(self.angle)])

    @property
    def normal(self) -> np.ndarray:
        """Unit vector to the left of the path."""
        return np.array([-math.sin(self.angle), math.cos(self.angle)])

    def to_frame(self, points: np.ndarray) -> np.ndarray:
        """Inertial points (..., 2) in path coordinates (along-track, cross-track)."""
        d = np.asarray(points, dtype=float) - np.asarray(self.origin)
        return np.stack([d @ self.tangent, d @ self.normal], axis=-1)

    def from_frame(self, coords: np.ndarray) -> np.ndarray:
        """Path coordinates (..., 2) back to inertial points."""
        coords = np.asarray(coords, dtype=float)
        return (
            np.asarray(self.origin) + coords[..., :1] * self.tangent + coords[..., 1:] * self.normal
        )

    def vector_to_frame(self, vectors: np.ndarray) -> np.ndarray:
        """Inertial vectors (..., 2) (velocities, currents) in path components."""
        v = np.asarray(vectors, dtype=float)
        return np.stack([v @ self.tangent, v @ self.normal], axis=-1)

    def vector_from_frame(self, vectors: np.ndarray) -> np.ndarray:
        v = np.asarray(vectors, dtype=float)
        return v[..., :1] * self.tangent + v[..., 1:] * self.normal

    def heading_error(self, heading: np.ndarray | float) -> np.ndarray | float:
        """Heading relative to the path direction, wrapped to [-pi, pi)."""
        return wrap_angle(np.asarray(heading) - self.angle)
