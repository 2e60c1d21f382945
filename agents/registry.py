"""What training and evaluation need to know about each env id, in one table.

For every env: its argument dataclass (validated by the config schema), its native vector
env, the paper's controller (the baseline logged beside the agent), and its named scenarios
(the fixed evaluation set during training) with the env arguments that select each one.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from agents.policy import Policy
from baselines.los import LOSPolicy
from baselines.lqr import LQRPolicy
from envs.batoid.courses import NAMED_COURSES
from envs.batoid.env import BatoidWaypointVecEnv
from envs.batoid.task import BatoidTaskConfig
from envs.snake.env import SnakePathFollowingVecEnv
from envs.snake.scenarios import PAPER_SCENARIOS
from envs.snake.task import SnakeTaskConfig


@dataclass(frozen=True)
class EnvSpec:
    config_cls: type
    native_vec_env: Callable[..., Any]  # (num_envs, **kwargs) -> VecEnv
    baseline_name: str
    baseline: Callable[[Any], Policy]  # env -> policy
    scenarios: tuple[str, ...]  # names of the fixed evaluation scenarios
    scenario_kwargs: Callable[[str], dict[str, Any]]  # scenario name -> env argument overrides


ENV_SPECS: dict[str, EnvSpec] = {
    "SnakePathFollowing-v0": EnvSpec(
        config_cls=SnakeTaskConfig,
        native_vec_env=SnakePathFollowingVecEnv,
        baseline_name="los",
        baseline=LOSPolicy,
        scenarios=tuple(PAPER_SCENARIOS),
        scenario_kwargs=lambda name: {"scenario": name},
    ),
    "BatoidWaypoint-v0": EnvSpec(
        config_cls=BatoidTaskConfig,
        native_vec_env=BatoidWaypointVecEnv,
        baseline_name="lqr",
        baseline=LQRPolicy,
        scenarios=tuple(NAMED_COURSES),
        # A named course from the env's fixed off-path start (1 m off, 45 deg).
        scenario_kwargs=lambda name: {
            "course": name,
            "waypoints": None,
            "random_start": False,
            "max_episode_seconds": None,  # the course-based limit: time to finish the square
        },
    ),
}
