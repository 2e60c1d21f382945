"""Straight-path geometry: the path frame, cross-track and heading errors (batched).

A straight path is the line through ``origin`` with direction angle ``angle``. Its frame has
the x axis along the path and the y axis to its left; a point's path-frame y coordinate is the
cross-track error (docs/controllers.md#los-guidance: the path is the x axis after a
rotation/translation). A waypoint course is a chain of such segments (see :class:`Segment`).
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

    def heading_error(self, heading: np.ndarray | float) -> np.ndarray | float:
        """Heading relative to the path direction, wrapped to [-pi, pi)."""
        return wrap_angle(np.asarray(heading) - self.angle)


class CourseBatch:
    """B waypoint courses (polylines), one per robot, each with its current segment.

    A robot moves on to the next segment when it passes the normal line through the current
    segment's end waypoint or enters that waypoint's acceptance circle
    (docs/controllers.md#segment-switching); passing the last one completes the course. Each
    course's segment geometry (start, unit tangent, length, heading, course distance at its start,
    turn at its end) is computed once in :meth:`set_course` and stored padded to the longest course,
    so the per-step queries are a few vectorized lookups.

    ``switch_margin`` [m] (default 0) makes the switch wait: the normal line is passed only
    ``switch_margin`` beyond it (unless ``margin_on_line`` is False), and the circle shrinks to
    ``acceptance_radius - switch_margin`` (none if that is negative). A tracker on an estimated
    position uses it so that the true robot has switched too (docs/sensing.md#the-sensing-env);
    :meth:`set_margin` changes it per robot (a margin scaled by the estimate's uncertainty).
    """

    def __init__(
        self,
        batch_size: int,
        acceptance_radius: float,
        switch_margin: float = 0.0,
        margin_on_line: bool = True,
    ) -> None:
        if acceptance_radius <= 0:
            raise ValueError(f"acceptance_radius must be > 0 (got {acceptance_radius})")
        if switch_margin < 0:
            raise ValueError(f"switch_margin must be >= 0 (got {switch_margin})")
        self.batch_size = batch_size
        self.acceptance_radius = acceptance_radius
        self.margin_on_line = margin_on_line
        self.set_margin(switch_margin)
        self._rows = np.arange(batch_size)
        self.n_segments = np.ones(batch_size, dtype=np.int64)
        self.segment = np.zeros(batch_size, dtype=np.int64)
        self.completed = np.zeros(batch_size, dtype=bool)
        self._resize(1)

    def set_margin(self, switch_margin: float | np.ndarray) -> None:
        """The switch margin [m] from now on: one for every robot, or one per robot (B,)."""
        self.switch_margin = switch_margin
        self.line_margin = switch_margin if self.margin_on_line else 0.0

    def _resize(self, n_segments: int) -> None:
        """Room for ``n_segments`` per robot (padding segments: zero length, no turn)."""
        b, old = self.batch_size, getattr(self, "waypoints", None)
        waypoints = np.zeros((b, n_segments + 1, 2))
        tangents = np.tile([1.0, 0.0], (b, n_segments, 1))
        lengths, headings = np.zeros((b, n_segments)), np.zeros((b, n_segments))
        distance_at_start, turns = np.zeros((b, n_segments)), np.zeros((b, n_segments))
        if old is not None:
            s = old.shape[1] - 1
            waypoints[:, : s + 1] = old
            waypoints[:, s + 1 :] = old[:, -1:]
            tangents[:, :s], lengths[:, :s] = self.tangents, self.lengths
            headings[:, :s], turns[:, :s] = self.headings, self.turns
            distance_at_start[:, :s] = self.distance_at_start
            distance_at_start[:, s:] = self.distance_at_start[:, -1:] + self.lengths[:, -1:]
        self.waypoints, self.tangents, self.lengths = waypoints, tangents, lengths
        self.headings, self.distance_at_start, self.turns = headings, distance_at_start, turns

    def set_course(self, index: int, waypoints: np.ndarray) -> None:
        """Give robot ``index`` a new course (N >= 2 distinct consecutive points) from its start."""
        w = np.asarray(waypoints, dtype=float)
        if w.ndim != 2 or w.shape[1] != 2 or len(w) < 2 or not np.all(np.isfinite(w)):
            raise ValueError(f"waypoints must be finite with shape (N >= 2, 2) (got {w.shape})")
        delta = np.diff(w, axis=0)
        length = np.linalg.norm(delta, axis=1)
        if np.any(length <= 0):
            raise ValueError("consecutive waypoints must be distinct")
        n = len(length)
        if n > self.lengths.shape[1]:
            self._resize(n)
        heading = np.arctan2(delta[:, 1], delta[:, 0])
        self.waypoints[index] = w[-1]
        self.waypoints[index, : n + 1] = w
        self.tangents[index] = [1.0, 0.0]
        self.tangents[index, :n] = delta / length[:, None]
        self.lengths[index] = 0.0
        self.lengths[index, :n] = length
        self.headings[index] = heading[-1]
        self.headings[index, :n] = heading
        self.distance_at_start[index] = length.sum()
        self.distance_at_start[index, :n] = np.concatenate([[0.0], np.cumsum(length)[:-1]])
        self.turns[index] = 0.0
        self.turns[index, : n - 1] = wrap_angle(np.diff(heading))
        self.n_segments[index] = n
        self.segment[index] = 0
        self.completed[index] = False

    def course(self, index: int) -> np.ndarray:
        """Robot ``index``'s waypoints, (N, 2)."""
        return self.waypoints[index, : self.n_segments[index] + 1]

    def target(self) -> np.ndarray:
        """Every robot's current end waypoint, (B, 2)."""
        return self.waypoints[self._rows, self.segment + 1]

    def errors(self, position: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Along-track (from the segment start) and cross-track (left positive) [m], segment
        heading [rad] and segment length [m] on every robot's current segment."""
        rows, seg = self._rows, self.segment
        t = self.tangents[rows, seg]
        d = position - self.waypoints[rows, seg]
        along = d[:, 0] * t[:, 0] + d[:, 1] * t[:, 1]
        cross = t[:, 0] * d[:, 1] - t[:, 1] * d[:, 0]
        return along, cross, self.headings[rows, seg], self.lengths[rows, seg]

    def update(self, position: np.ndarray) -> np.ndarray:
        """Apply the switching rule; returns the robots that just completed their course."""
        newly = np.zeros(self.batch_size, dtype=bool)
        radius = self.acceptance_radius - self.switch_margin
        while True:  # at most one switch per waypoint and robot
            along, _, _, length = self.errors(position)
            offset = position - self.target()
            inside = (offset[:, 0] ** 2 + offset[:, 1] ** 2 <= radius**2) & (radius >= 0)
            reached = ((along >= length + self.line_margin) | inside) & ~self.completed
            if not reached.any():
                return newly
            last = self.segment + 1 == self.n_segments
            newly |= reached & last
            self.completed |= reached & last
            self.segment = np.where(reached & ~last, self.segment + 1, self.segment)

    def progress(self, position: np.ndarray, along: np.ndarray | None = None) -> np.ndarray:
        """Distance along the course: full legs done plus along-track on the current one [m]
        (``along``: the along-track of :meth:`errors`, if already computed)."""
        rows, seg = self._rows, self.segment
        if along is None:
            along = self.errors(position)[0]
        return self.distance_at_start[rows, seg] + np.minimum(along, self.lengths[rows, seg])

    def next_turn(self) -> np.ndarray:
        """Turn angle at the current segment's end waypoint [rad] (0 on the last segment)."""
        return self.turns[self._rows, self.segment]
