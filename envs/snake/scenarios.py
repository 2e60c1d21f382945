"""Start states of the path-following task: the paper's six trials and random starts.

A start state is given in the path frame: cross-track offset p_y(0) and heading relative to
the path theta_bar(0); the robot is at rest with all joint angles zero and the CM at
along-track 0. Each paper scenario also names the gait it was run with.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class StartState:
    """Path-frame start: cross-track offset [m], heading error [rad], current (world) [m/s]."""

    cross_track: float
    heading: float
    current: tuple[float, float] = (0.0, 0.0)


@dataclass(frozen=True)
class Scenario:
    """One of RAM's trials (docs/snake.md#path-following-trials): its gait and start state."""

    name: str
    gait: str
    start: StartState
    description: str


def _scenario(name: str, gait: str, cross_track: float, heading_deg: float, text: str) -> Scenario:
    return Scenario(name, gait, StartState(cross_track, math.radians(heading_deg)), text)


# docs/snake.md#path-following-trials (approximate reconstruction of RAM's experiments; all start at
# rest, joints zero).
PAPER_SCENARIOS: dict[str, Scenario] = {
    s.name: s
    for s in (
        _scenario(
            "lateral-parallel-0.89", "lateral", 0.89, 0.0, "lateral, along the path, 0.89 m off"
        ),
        _scenario(
            "lateral-parallel-1.8", "lateral", 1.8, 0.0, "lateral, along the path, 1.8 m off"
        ),
        _scenario("eel-parallel-1.7", "eel", 1.7, 0.0, "eel-like, along the path, 1.7 m off"),
        _scenario("eel-parallel-0.98", "eel", 0.98, 0.0, "eel-like, along the path, 0.98 m off"),
        _scenario("lateral-toward-1.9", "lateral", 1.9, -90.0, "lateral, headed toward the path"),
        _scenario("eel-toward-1.97", "eel", 1.97, -88.3, "eel-like, headed toward the path"),
    )
}


def get_scenario(name: str) -> Scenario:
    """The paper scenario ``name``; a clear error listing the valid names otherwise."""
    if name not in PAPER_SCENARIOS:
        raise ValueError(f"unknown scenario {name!r}; choose one of {sorted(PAPER_SCENARIOS)}")
    return PAPER_SCENARIOS[name]


@dataclass(frozen=True)
class RandomStarts:
    """Distribution of random starts: offset magnitude and heading uniform, sides random.

    ``current_max`` > 0 adds a constant current of uniform magnitude in [current_min,
    current_max] m/s and uniform direction.
    """

    offset_range: tuple[float, float] = (0.0, 2.5)  # |p_y(0)| [m]
    heading_max: float = math.radians(100.0)  # |theta_bar(0) - path angle| [rad]
    current_max: float = 0.0  # [m/s]
    current_min: float = 0.0  # [m/s]

    def __post_init__(self) -> None:
        lo, hi = self.offset_range
        if not 0.0 <= lo <= hi:
            raise ValueError(f"start offset range must satisfy 0 <= low <= high (got {lo}, {hi})")
        if not 0.0 <= self.heading_max <= math.pi:
            raise ValueError("start heading range must lie in [0, 180] degrees")
        if self.current_max < 0:
            raise ValueError(f"random current maximum must be >= 0 (got {self.current_max})")
        if not 0.0 <= self.current_min <= self.current_max:
            raise ValueError(
                f"random current minimum must lie in [0, maximum] (got {self.current_min})"
            )

    def sample(self, rng: np.random.Generator) -> StartState:
        offset = rng.uniform(*self.offset_range) * rng.choice((-1.0, 1.0))
        heading = rng.uniform(-self.heading_max, self.heading_max)
        speed = rng.uniform(self.current_min, self.current_max) if self.current_max > 0 else 0.0
        direction = rng.uniform(-math.pi, math.pi)
        return StartState(
            offset, heading, (speed * math.cos(direction), speed * math.sin(direction))
        )
