"""What drives the robot in an evaluation: the papers' controllers, by name, and learned ones.

The paper controllers and the env each one drives are listed in one place,
:data:`PAPER_CONTROLLERS`.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import gymnasium as gym

from agents.policy import Policy
from agents.registry import ENV_SPECS
from baselines.los import LOSPolicy
from baselines.lqr import LQRPolicy
from evaluation import EvaluationError

SNAKE_ENV = "SnakePathFollowing-v0"
BATOID_ENV = "BatoidWaypoint-v0"


@dataclass(frozen=True)
class Controller:
    """A named policy factory for one env id (a paper's controller or a learned policy)."""

    name: str
    env_id: str
    make_policy: Callable[[gym.Env], Policy]
    description: str


# name -> (env id, policy factory, description)
PAPER_CONTROLLERS: dict[str, tuple[str, Callable[[Any], Policy], str]] = {
    "los": (SNAKE_ENV, LOSPolicy, "LOS guidance, RAM (18)-(19) (baselines/los.py)"),
    "ilos": (
        SNAKE_ENV,
        lambda env: LOSPolicy(env, integral=True),
        "integral LOS (baselines/los.py)",
    ),
    "lqr": (BATOID_ENV, LQRPolicy, "LQR waypoint controller, spec §4 (baselines/lqr.py)"),
}


def require_env(env_id: str) -> None:
    """Fail with one line if ``env_id`` is not one of ours (registered and in ENV_SPECS)."""
    import envs  # noqa: F401  (registers the env ids)

    if env_id not in gym.envs.registry or env_id not in ENV_SPECS:
        raise EvaluationError(f"unknown env id {env_id!r}; choose one of {sorted(ENV_SPECS)}")


def paper_controller(name: str, env_id: str | None = None) -> Controller:
    """The paper controller ``name``; with ``env_id``, it must drive that env."""
    if name not in PAPER_CONTROLLERS:
        raise EvaluationError(
            f"unknown controller {name!r}; choose one of {sorted(PAPER_CONTROLLERS)}"
        )
    own_env, factory, description = PAPER_CONTROLLERS[name]
    if env_id is not None and env_id != own_env:
        raise EvaluationError(f"controller {name!r} drives {own_env}, not {env_id}")
    require_env(own_env)
    return Controller(name, own_env, factory, description)


def default_baseline(env_id: str) -> str:
    """The robot's paper controller (``ENV_SPECS[env_id].baseline_name``)."""
    return ENV_SPECS[env_id].baseline_name
