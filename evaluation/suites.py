"""Named scenario suites per env id: what every controller of an evaluation is run on.

A scenario is a name, env keyword overrides (applied on top of the run's or the default env
arguments) and a seed; every controller runs the same scenarios with the same seeds. Seeds
start at ``HELD_OUT_SEED`` (100_000), far from the small seeds training uses for its envs
(``experiment.seed + i``) and for its periodic evaluation (``experiment.seed + 10_000``).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from agents.registry import ENV_SPECS
from envs.snake.scenarios import PAPER_SCENARIOS
from evaluation import EvaluationError

HELD_OUT_SEED = 100_000
EPISODE_SEED_STRIDE = 1_000  # seed of episode j = scenario seed + --seed + j * stride
SNAKE_EPISODE_SECONDS = 120.0  # long enough for the steady state (RAM's trials: 60-150 s)


@dataclass(frozen=True)
class Scenario:
    """One evaluation scenario: env keyword overrides and the seed of its first episode."""

    name: str
    overrides: dict[str, Any] = field(default_factory=dict)
    seed: int = HELD_OUT_SEED

    def episode_seeds(self, base_seed: int, episodes: int) -> list[int]:
        """Seeds of the ``episodes`` episodes of this scenario under ``--seed base_seed``."""
        return [self.seed + base_seed + j * EPISODE_SEED_STRIDE for j in range(episodes)]


def _numbered(items: list[tuple[str, dict[str, Any]]]) -> tuple[Scenario, ...]:
    return tuple(
        Scenario(name, overrides, HELD_OUT_SEED + k) for k, (name, overrides) in enumerate(items)
    )


# Snake: every scenario fixes what the start state depends on, so that a run's own training
# distribution (its scenario, random current, episode length) does not leak into evaluation.
_SNAKE_FIXED = {"max_episode_seconds": SNAKE_EPISODE_SECONDS, "random_current_max": 0.0}
_CURRENT_START = PAPER_SCENARIOS["lateral-parallel-0.89"]
_CURRENTS = {  # world-frame current [m/s]; the path is the x axis, its left is +y
    "cross-0.02-left": (0.0, 0.02),
    "cross-0.05-right": (0.0, -0.05),
    "cross-0.07-left": (0.0, 0.07),
    "cross-0.07-right": (0.0, -0.07),
    "oblique-0.06-following": (0.03, 0.05),
    "oblique-0.06-opposing": (-0.03, -0.05),
}

# The training registry's scenario arguments select the named scenarios (one definition).
SNAKE_SPEC = ENV_SPECS["SnakePathFollowing-v0"]
BATOID_SPEC = ENV_SPECS["BatoidWaypoint-v0"]
_BATOID_FIXED = {
    "waypoints": None,
    "start_cross_track": 1.0,
    "start_heading_deg": 45.0,
    "max_episode_seconds": None,
}

SUITES: dict[str, dict[str, tuple[Scenario, ...]]] = {
    "SnakePathFollowing-v0": {
        # The six trials of spec §9, each with its gait (a policy then runs with that gait).
        "paper": _numbered(
            [
                (
                    s.name,
                    {
                        **_SNAKE_FIXED,
                        **SNAKE_SPEC.scenario_kwargs(s.name),
                        "gait": s.gait,
                        "current": (0.0, 0.0),
                    },
                )
                for s in PAPER_SCENARIOS.values()
            ]
        ),
        # Held-out random starts: 0.5-3 m off the path, heading within +-100 deg.
        "randomized": _numbered(
            [
                (
                    f"random-{k:02d}",
                    {
                        **_SNAKE_FIXED,
                        "scenario": None,
                        "start_offset_range": (0.5, 3.0),
                        "start_heading_max_deg": 100.0,
                        "current": (0.0, 0.0),
                    },
                )
                for k in range(10)
            ]
        ),
        # Our extension (spec §9): cross and oblique currents from a paper start state.
        "current": _numbered(
            [
                (
                    name,
                    {
                        **_SNAKE_FIXED,
                        "scenario": _CURRENT_START.name,
                        "gait": _CURRENT_START.gait,
                        "current": current,
                    },
                )
                for name, current in _CURRENTS.items()
            ]
        ),
    },
    # Batoid: the named courses from the env's fixed off-path start (1 m off, 45 deg), and
    # held-out random courses with random starts; episode length: the env's course-based limit.
    "BatoidWaypoint-v0": {
        "courses": _numbered(
            [
                (c, {**_BATOID_FIXED, **BATOID_SPEC.scenario_kwargs(c)})
                for c in BATOID_SPEC.scenarios
            ]
        ),
        "randomized": _numbered(
            [
                (f"random-{k:02d}", {**_BATOID_FIXED, "course": "random", "random_start": True})
                for k in range(10)
            ]
        ),
    },
}

DEFAULT_SUITES = {"SnakePathFollowing-v0": "paper", "BatoidWaypoint-v0": "courses"}


def get_suite(env_id: str, name: str | None) -> tuple[str, tuple[Scenario, ...]]:
    """The suite ``name`` of ``env_id`` (None: the env's default) as (name, scenarios)."""
    if env_id not in SUITES:
        raise EvaluationError(f"no evaluation suites for {env_id}; known: {sorted(SUITES)}")
    name = name or DEFAULT_SUITES[env_id]
    if name not in SUITES[env_id]:
        raise EvaluationError(
            f"unknown suite {name!r} for {env_id}; choose one of {sorted(SUITES[env_id])}"
        )
    return name, SUITES[env_id][name]
