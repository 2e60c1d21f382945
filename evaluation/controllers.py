"""What drives the robot in an evaluation: the papers' controllers, by name, and learned ones.

The paper controllers are the robots' declared baselines (``robots/``); a paper controller
with tuned gains comes from a gains file (:func:`tuned_controller`, ``docs/controllers.md``).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

from agents.policy import Policy
from baselines.gains import check_gains, make_policy, read_gains
from evaluation import EvaluationError
from robots import UnknownRobotError, controllers, robot_for_env


@dataclass(frozen=True)
class Controller:
    """A named policy factory for one env id (a paper's controller or a learned policy)."""

    name: str
    env_id: str
    make_policy: Callable[[gym.Env], Policy]
    description: str
    tunes: str | None = None  # tuned gains: the paper controller they are gains of
    # Env arguments this controller alone runs with, over the suite's (a learned policy's
    # env.eval_kwargs: its own guidance settings; README.md, "Config reference").
    env_overrides: dict[str, Any] = field(default_factory=dict, hash=False)


def require_env(env_id: str) -> None:
    """Fail with one line if ``env_id`` is not one of ours (declared by a robot, registered)."""
    try:
        robot_for_env(env_id)
    except UnknownRobotError as exc:
        raise EvaluationError(str(exc)) from None
    if env_id not in gym.envs.registry:
        raise EvaluationError(f"env id {env_id!r} is declared but not registered with gymnasium")


def paper_controller_names() -> list[str]:
    """Every robot's paper controllers (``--controller`` and ``--baseline`` choices)."""
    return sorted(controllers())


def paper_controller(name: str, env_id: str | None = None) -> Controller:
    """The paper controller ``name`` on its robot's first env, or on ``env_id`` (which must
    be one of that robot's envs)."""
    known = controllers()
    if name not in known:
        raise EvaluationError(f"unknown controller {name!r}; choose one of {sorted(known)}")
    robot, baseline = known[name]
    if env_id is not None and env_id not in robot.env_ids:
        drives = ", ".join(robot.env_ids)
        raise EvaluationError(f"controller {name!r} drives {drives}, not {env_id}")
    env_id = env_id or robot.env_ids[0]
    require_env(env_id)
    return Controller(name, env_id, baseline.make_policy, baseline.description)


def default_baseline(env_id: str) -> str:
    """The robot's paper controller (the first baseline of its declaration)."""
    return robot_for_env(env_id).paper_controller.name


def tuned_controller(path: Path, env_id: str | None = None) -> Controller:
    """The paper controller a gains file names (:func:`baselines.gains.read_gains`), with its
    gains, named after the file's stem."""
    try:
        name, gains = read_gains(path)
    except ValueError as exc:
        raise EvaluationError(f"--gains {exc}") from None
    paper = paper_controller(name, env_id)
    try:
        check_gains(name, gains, paper.env_id)
    except ValueError as exc:
        raise EvaluationError(f"--gains {path}: {exc}") from None

    def policy(env: gym.Env) -> Policy:
        try:  # e.g. a saturation beyond the actuator limit of the scenario's env
            return make_policy(name, env, gains)
        except ValueError as exc:
            raise EvaluationError(f"--gains {path}: {exc}") from None

    listed = ", ".join(f"{k}={v:.4g}" for k, v in gains.items())
    description = f"{name} with tuned gains ({listed}) from {path}"
    return Controller(path.stem, paper.env_id, policy, description, tunes=name)


class NoisyPolicy:
    """``policy``'s actions plus white Gaussian noise of ``std`` on every entry, clipped to
    ``[low, high]`` (the action space). The k-th episode since the policy was made draws its
    noise from seed k, so an evaluation repeats exactly (evaluate.py makes one policy per
    scenario: episode k of every scenario draws from seed k)."""

    def __init__(self, policy: Policy, std: float, low: np.ndarray, high: np.ndarray) -> None:
        self.policy = policy
        self.std = std
        self.low = low
        self.high = high
        self._episodes = 0
        self._rng = np.random.default_rng(0)

    def reset(self) -> None:
        self.policy.reset()
        self._rng = np.random.default_rng(self._episodes)
        self._episodes += 1

    def act(self, observation: np.ndarray) -> np.ndarray:
        action = self.policy.act(observation)
        noise = self.std * self._rng.standard_normal(np.shape(action))
        return np.clip(action + noise, self.low, self.high)


def with_action_noise(controller: Controller, std: float) -> Controller:
    """``controller`` with its actions dithered by :class:`NoisyPolicy` (``evaluate.py
    --action-noise``): what an untrained residual agent's exploration adds to its base
    controller, or a robustness check against command noise. Named ``<name>+noise<std>``."""

    def policy(env: gym.Env) -> Policy:
        space = env.action_space
        return NoisyPolicy(controller.make_policy(env), std, space.low, space.high)

    return dataclasses.replace(
        controller,
        name=f"{controller.name}+noise{std:g}",
        make_policy=policy,
        description=f"{controller.description}, plus N(0, {std:g}^2) on every action entry",
    )
