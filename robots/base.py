"""What a robot declaration holds: its envs, baselines, scenarios, suites and plot series.

A robot module (``robots/<name>.py``) defines one :class:`Robot` named ``ROBOT``; training,
evaluation and the command lines find it through :mod:`robots` (``docs/robots.md``).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field, fields
from typing import Any

import numpy as np

# Evaluation seeds start far from the small seeds training uses for its envs
# (``experiment.seed + i``) and for its periodic evaluation (``experiment.seed + 10_000``).
HELD_OUT_SEED = 100_000
EPISODE_SEED_STRIDE = 1_000  # seed of episode j = scenario seed + --seed + j * stride

PolicyFactory = Callable[[Any], Any]  # gymnasium env -> a Policy (agents/policy.py)
# (scenario overrides, a policy's training env arguments) -> why the policy was not trained
# for the scenario (one phrase), or None if it was
UntrainedReason = Callable[[dict[str, Any], dict[str, Any]], str | None]


def trained_for_every_scenario(overrides: dict[str, Any], training: dict[str, Any]) -> None:
    """The default :data:`UntrainedReason`: a policy is evaluated on every scenario."""
    return None


@dataclass(frozen=True)
class RobotEnv:
    """One registered env id of the robot (one physics/task), the arguments it takes and its
    native vector env ``(num_envs, **kwargs) -> VecEnv``."""

    id: str
    config_cls: type
    native_vec_env: Callable[..., Any]


@dataclass(frozen=True)
class Baseline:
    """A paper's controller: its name (``--controller``), policy factory and a description."""

    name: str
    make_policy: PolicyFactory
    description: str
    # True if the controller carries state from step to step (an integrator); its policy then
    # has reset_rows(done), which a batch of residual policies (agents/residual.py) calls as
    # episodes end.
    stateful: bool = False


@dataclass(frozen=True)
class Scenario:
    """One evaluation scenario: env keyword overrides and the seed of its first episode."""

    name: str
    overrides: dict[str, Any] = field(default_factory=dict)
    seed: int = HELD_OUT_SEED

    def episode_seeds(self, base_seed: int, episodes: int) -> list[int]:
        """Seeds of the ``episodes`` episodes of this scenario under ``--seed base_seed``."""
        return [self.seed + base_seed + j * EPISODE_SEED_STRIDE for j in range(episodes)]


def numbered(items: list[tuple[str, dict[str, Any]]]) -> tuple[Scenario, ...]:
    """Scenarios from (name, overrides) with the held-out seeds 100000, 100001, ..."""
    return tuple(
        Scenario(name, overrides, HELD_OUT_SEED + k) for k, (name, overrides) in enumerate(items)
    )


def defaults_of(config_cls: type, names: tuple[str, ...]) -> dict[str, Any]:
    """The env's own defaults of the arguments ``names`` (a suite that fixes them to the
    defaults, whatever a run's arguments were, reads them here instead of restating them)."""
    defaults = {f.name: f.default for f in fields(config_cls)}
    return {name: defaults[name] for name in names}


@dataclass(frozen=True)
class Line:
    """One plotted series: info key, column (None: the series is a scalar per step; "mean":
    the mean over columns), scale, line style and a label suffix."""

    key: str
    column: int | str | None = None
    scale: float = 1.0
    style: str = "-"
    label: str = ""

    def values(self, series: dict[str, np.ndarray]) -> np.ndarray:
        data = np.asarray(series[self.key], dtype=float)
        if self.column == "mean":
            data = data.mean(axis=1)
        elif self.column is not None:
            data = data[:, self.column]
        return self.scale * data


@dataclass(frozen=True)
class Panel:
    """A plot panel of the robot's commands: lines on the left axis, optionally a twin axis."""

    title: str
    ylabel: str
    lines: tuple[Line, ...]
    twin_ylabel: str | None = None
    twin_lines: tuple[Line, ...] = ()
    twin_ylim: tuple[float, float] | None = None


@dataclass(frozen=True)
class Robot:
    """Everything the rest of the project needs to know about one robot.

    ``baselines[0]`` is the robot's paper controller: logged beside the agent during training
    and the default baseline of evaluations. ``training_scenarios`` name the fixed scenarios
    of training's periodic evaluation, ``scenario_kwargs`` gives the env arguments that select
    one. ``suites`` are the evaluation suites (the first is the default). ``command_panel``
    plots the robot's commands in reports; ``reference_path(env, positions)`` gives the path
    drawn under the robots' CM paths (world frame, (K, 2)). Every env's argument dataclass has
    a ``convergence_band`` [m] (the convergence metric's band, drawn in the plots).
    ``untrained_reason(overrides, training_kwargs)`` says why a policy trained with
    ``training_kwargs`` was not trained for a scenario, as a plural phrase read after "skipped
    N" (e.g. "eel-like scenarios: the policy was trained on lateral undulation"), or None: such
    scenarios are left out of its evaluations unless asked for (``--all-gaits``).
    """

    name: str
    envs: tuple[RobotEnv, ...]
    baselines: tuple[Baseline, ...]
    training_scenarios: tuple[str, ...]
    scenario_kwargs: Callable[[str], dict[str, Any]]
    suites: dict[str, tuple[Scenario, ...]]
    command_panel: Panel | None
    reference_path: Callable[[Any, np.ndarray], np.ndarray | None]
    untrained_reason: UntrainedReason = trained_for_every_scenario

    @property
    def env_ids(self) -> tuple[str, ...]:
        return tuple(e.id for e in self.envs)

    @property
    def default_suite(self) -> str:
        return next(iter(self.suites))

    @property
    def paper_controller(self) -> Baseline:
        return self.baselines[0]


@dataclass(frozen=True)
class EnvSpec:
    """What training needs about one env id (``agents/registry.py``), from its robot."""

    robot: Robot
    env: RobotEnv

    @property
    def config_cls(self) -> type:
        return self.env.config_cls

    @property
    def native_vec_env(self) -> Callable[..., Any]:
        return self.env.native_vec_env

    @property
    def baseline_name(self) -> str:
        return self.robot.paper_controller.name

    @property
    def baseline(self) -> PolicyFactory:
        return self.robot.paper_controller.make_policy

    @property
    def scenarios(self) -> tuple[str, ...]:
        return self.robot.training_scenarios

    def scenario_kwargs(self, name: str) -> dict[str, Any]:
        return self.robot.scenario_kwargs(name)
