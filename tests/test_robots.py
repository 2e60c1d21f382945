"""A robot is declared in one place: a third robot module is found by training, evaluation
and the command lines, and no module outside ``robots/`` and ``envs/`` names a robot."""

from __future__ import annotations

import ast
import json
import sys
import textwrap
from pathlib import Path

import gymnasium as gym
import pytest

import evaluate
import robots
from agents.config import load_config
from agents.registry import ENV_SPECS
from evaluation.controllers import paper_controller_names
from evaluation.suites import get_suite

ROOT = Path(__file__).resolve().parents[1]

FISH = '''
"""A test robot: the snake's env under another id, with its own baseline and suite."""

from gymnasium.envs.registration import register

from baselines.los import LOSPolicy
from envs.snake.env import SnakePathFollowingVecEnv
from envs.snake.task import SnakeTaskConfig
from robots.base import Baseline, Robot, RobotEnv, numbered

register(id="Fish-v0", entry_point="envs.snake.env:SnakePathFollowingEnv")

ROBOT = Robot(
    name="fish",
    envs=(RobotEnv("Fish-v0", SnakeTaskConfig, SnakePathFollowingVecEnv),),
    baselines=(Baseline("fish-los", LOSPolicy, "LOS on a fish"),),
    training_scenarios=("lateral-toward-1.9",),
    scenario_kwargs=lambda name: {"scenario": name},
    suites={"pond": numbered([("pond-1", {"scenario": "lateral-toward-1.9"})])},
    command_panel=None,
    reference_path=lambda env, positions: None,
)
'''


@pytest.fixture()
def fish(tmp_path, monkeypatch):
    """``robots/fish.py`` in a second folder of the robots package, discovered afresh."""
    (tmp_path / "fish.py").write_text(FISH)
    monkeypatch.setattr(robots, "__path__", [*robots.__path__, str(tmp_path)])
    robots.cache_clear()
    yield robots.robots()["fish"]
    robots.cache_clear()
    sys.modules.pop("robots.fish", None)
    gym.envs.registry.pop("Fish-v0", None)


def test_a_new_robot_module_is_found_everywhere(fish, tmp_path, capsys):
    assert set(robots.robots()) == {"snake", "batoid", "fish"}
    assert "fish-los" in paper_controller_names()
    assert get_suite("Fish-v0", None)[0] == "pond"
    assert ENV_SPECS["Fish-v0"].baseline_name == "fish-los"  # training's view
    config = tmp_path / "fish.yaml"
    config.write_text(
        "experiment: {name: fish}\nenv: {id: Fish-v0}\nalgo: {name: ppo}\n"
        "train: {total_timesteps: 1000, eval_scenarios: [lateral-toward-1.9]}\n"
    )
    assert load_config(config).env.id == "Fish-v0"
    out = tmp_path / "report"
    argv = ["--controller", "fish-los", "--max-seconds", "2", "--out", str(out)]
    assert evaluate.main(argv) == 0, capsys.readouterr().err
    doc = json.loads((out / "metrics.json").read_text())
    assert doc["env_id"] == "Fish-v0" and doc["suite"] == "pond"
    assert [s["name"] for s in doc["scenarios"]] == ["pond-1"]
    capsys.readouterr()
    with pytest.raises(SystemExit):
        evaluate.main(["--help"])
    usage = " ".join(capsys.readouterr().out.split())
    assert "fish-los" in usage and "fish: pond" in usage  # --controller and --suite choices


def _names_of_robots() -> set[str]:
    names = set()
    for robot in robots.robots().values():
        names |= {robot.name, *robot.env_ids, *(b.name for b in robot.baselines)}
        names |= set(robot.suites)
    return names


def _string_constants(path: Path) -> set[str]:
    """Every string literal of a module except docstrings."""
    tree = ast.parse(path.read_text())
    docstrings = {
        id(node.body[0].value)
        for node in ast.walk(tree)
        if isinstance(node, ast.Module | ast.ClassDef | ast.FunctionDef | ast.AsyncFunctionDef)
        and node.body
        and isinstance(node.body[0], ast.Expr)
        and isinstance(node.body[0].value, ast.Constant)
    }
    return {
        node.value
        for node in ast.walk(tree)
        if isinstance(node, ast.Constant)
        and isinstance(node.value, str)
        and id(node) not in docstrings
    }


@pytest.mark.parametrize("package", ["agents", "evaluation", "swimbots_cli"])
def test_no_robot_is_named_outside_its_declaration(package):
    """Training, evaluation and the command lines read the robots; none names one in code."""
    names = _names_of_robots()
    for path in sorted((ROOT / package).rglob("*.py")):
        named = _string_constants(path) & names
        assert not named, f"{path.relative_to(ROOT)} names {sorted(named)}"


def test_robot_declarations_are_consistent():
    for robot in robots.robots().values():
        for env in robot.envs:
            assert env.id in gym.envs.registry, env.id
            assert hasattr(env.config_cls(), "convergence_band"), env.id
        for scenario in robot.training_scenarios:
            env = gym.make(robot.env_ids[0], **robot.scenario_kwargs(scenario))
            env.close()
        seeds = [s.seed for suite in robot.suites.values() for s in suite]
        assert all(seed >= 100_000 for seed in seeds)


def test_duplicate_controller_names_are_refused(tmp_path, monkeypatch):
    twin = textwrap.dedent(FISH).replace('"fish"', '"twin"').replace("Fish-v0", "Twin-v0")
    (tmp_path / "twin.py").write_text(twin.replace('"fish-los"', '"los"'))
    monkeypatch.setattr(robots, "__path__", [*robots.__path__, str(tmp_path)])
    robots.cache_clear()
    try:
        with pytest.raises(ValueError, match=r"controller\(s\) \['los'\]"):
            robots.robots()
    finally:
        robots.cache_clear()
        sys.modules.pop("robots.twin", None)
        gym.envs.registry.pop("Twin-v0", None)


def test_a_policy_is_evaluated_on_the_gait_it_was_trained_for(fish):
    """The snake's paper suite has three trials per gait: a policy trained on one gait keeps
    that gait's trials and one line names the skipped ones; a robot that declares no
    ``untrained_reason`` keeps every scenario."""
    from evaluation.suites import trained_scenarios

    snake = "SnakePathFollowing-v0"
    _, paper = get_suite(snake, "paper")
    by_gait = {
        gait: sorted(s.name for s in paper if s.overrides["gait"] == gait)
        for gait in ("lateral", "eel")
    }
    for gait, other in (("lateral", "eel"), ("eel", "lateral")):
        kept, lines = trained_scenarios(snake, paper, {"gait": gait, "max_episode_seconds": 60})
        assert sorted(s.name for s in kept) == by_gait[gait]
        (line,) = lines
        assert line.startswith(f"skipped 3 {'eel-like' if other == 'eel' else 'lateral'}")
        assert "--all-gaits to include them" in line
        assert all(name in line for name in by_gait[other])
    # No gait given: the env's rule (the scenario's gait, else lateral) is what it trained on.
    kept, _ = trained_scenarios(snake, paper, {})
    assert sorted(s.name for s in kept) == by_gait["lateral"]
    kept, _ = trained_scenarios(snake, paper, {"scenario": "eel-parallel-1.7"})
    assert sorted(s.name for s in kept) == by_gait["eel"]
    # Random starts run the policy's own gait: nothing is skipped.
    _, randomized = get_suite(snake, "randomized")
    assert trained_scenarios(snake, randomized, {"gait": "eel"}) == (randomized, [])
    _, pond = get_suite("Fish-v0", None)
    assert trained_scenarios("Fish-v0", pond, {"gait": "eel"}) == (pond, [])


def test_snake_suites_do_not_inherit_a_runs_random_currents():
    """A run trained in random currents (magnitude 0.03-0.08 m/s) is evaluated on each suite's
    own currents: every suite scenario applied over its arguments gives a valid env with no
    random current."""
    from envs.snake.task import SnakeTaskConfig
    from robots.snake import SUITES

    trained = {"random_current_max": 0.08, "random_current_min": 0.03, "max_episode_seconds": 60}
    for suite in SUITES.values():
        for scenario in suite:
            config = SnakeTaskConfig(**{**trained, **scenario.overrides})
            assert config.random_current_max == 0.0 and config.random_current_min == 0.0
