"""Named scenario suites: what every controller of an evaluation is run on.

The suites are declared with each robot (``robots/<name>.py``). A scenario is a name, env
keyword overrides (applied on top of the run's or the default env arguments) and a seed;
every controller runs the same scenarios with the same seeds (``robots/base.py``: seeds start
at 100000, far from training's). A learned policy is evaluated only on the scenarios it was
trained for (:func:`trained_scenarios`, the robot's ``untrained_reason``), unless asked otherwise.
"""

from __future__ import annotations

from typing import Any

from evaluation import EvaluationError
from robots import UnknownRobotError, robot_for_env
from robots.base import Scenario

INCLUDE_FLAG = "--all-gaits"  # the evaluate command's flag that keeps every scenario


def get_suite(env_id: str, name: str | None) -> tuple[str, tuple[Scenario, ...]]:
    """The suite ``name`` of ``env_id``'s robot (None: its default) as (name, scenarios)."""
    try:
        robot = robot_for_env(env_id)
    except UnknownRobotError as exc:
        raise EvaluationError(str(exc)) from None
    name = name or robot.default_suite
    if name not in robot.suites:
        raise EvaluationError(
            f"unknown suite {name!r} for {env_id}; choose one of {sorted(robot.suites)}"
        )
    return name, robot.suites[name]


def trained_scenarios(
    env_id: str, scenarios: tuple[Scenario, ...], training_kwargs: dict[str, Any]
) -> tuple[tuple[Scenario, ...], list[str]]:
    """The scenarios a policy trained with ``training_kwargs`` was trained for, and one line
    per reason for the ones left out ("skipped 3 eel-like scenarios: ...")."""
    reason_of = robot_for_env(env_id).untrained_reason
    kept, skipped = [], {}
    for scenario in scenarios:
        reason = reason_of(scenario.overrides, training_kwargs)
        if reason is None:
            kept.append(scenario)
        else:
            skipped.setdefault(reason, []).append(scenario.name)
    lines = [
        f"skipped {len(names)} {reason}; {INCLUDE_FLAG} to include them ({', '.join(names)})"
        for reason, names in skipped.items()
    ]
    return tuple(kept), lines
