"""What drives the robot in an evaluation: the papers' controllers, by name, and learned ones.

The paper controllers are the robots' declared baselines (``robots/``); a paper controller
with tuned gains comes from a gains file (:func:`tuned_controller`, ``docs/controllers.md``).
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import gymnasium as gym

from agents.policy import Policy
from baselines.gains import GAINS, make_policy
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
    """The paper controller a gains file names, with its gains, named after the file's stem.

    The file (``sweep.py --kind gains`` writes it as ``gains.json``, ``docs/controllers.md``)
    is a JSON object with ``controller`` (a paper controller's name) and ``gains`` (gain name
    -> number, :data:`baselines.gains.GAINS`; gains left out keep their defaults); other keys
    (``study``, ``objective``, ``budget``, ...) say how they were found and are not read here.
    """
    try:
        document = json.loads(path.read_text())
    except FileNotFoundError:
        raise EvaluationError(f"--gains {path}: no such file") from None
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise EvaluationError(f"--gains {path}: not a JSON file ({exc})") from None
    if not isinstance(document, dict) or not {"controller", "gains"} <= set(document):
        raise EvaluationError(f"--gains {path}: expected an object with controller and gains")
    name, gains = document["controller"], document["gains"]
    if not isinstance(name, str) or name not in GAINS:
        raise EvaluationError(
            f"--gains {path}: controller {name!r} has no tunable gains; choose one of "
            f"{sorted(GAINS)}"
        )
    paper = paper_controller(name, env_id)
    if not isinstance(gains, dict) or not all(
        isinstance(v, int | float) and not isinstance(v, bool) and math.isfinite(v)
        for v in gains.values()
    ):
        raise EvaluationError(f"--gains {path}: gains must map gain names to finite numbers")
    env = gym.make(paper.env_id)
    try:
        make_policy(name, env, gains)  # unknown gains, values the controller refuses
    except ValueError as exc:
        raise EvaluationError(f"--gains {path}: {exc}") from None
    finally:
        env.close()

    def policy(env: gym.Env) -> Policy:
        try:  # e.g. a saturation beyond the actuator limit of the scenario's env
            return make_policy(name, env, gains)
        except ValueError as exc:
            raise EvaluationError(f"--gains {path}: {exc}") from None

    listed = ", ".join(f"{k}={v:.4g}" for k, v in gains.items())
    description = f"{name} with tuned gains ({listed}) from {path}"
    return Controller(path.stem, paper.env_id, policy, description, tunes=name)
