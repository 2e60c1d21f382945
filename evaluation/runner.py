"""Run every controller on every scenario of a suite, with the same seeds, and measure them."""

from __future__ import annotations

import sys
import time
from dataclasses import dataclass, field
from typing import Any, TextIO

import gymnasium as gym
import numpy as np

from agents.rollout import Episode, rollout
from agents.stopping import StopRequest
from envs.common.metrics import aggregate
from envs.common.validation import config_from_kwargs
from evaluation import EvaluationError
from evaluation.controllers import Controller
from robots import robot_for_env
from robots.base import Scenario


@dataclass
class ControllerRun:
    """One controller on one scenario: per-episode metrics, their aggregate, episode 0."""

    seeds: list[int]
    episodes: list[dict[str, Any]]
    metrics: dict[str, dict[str, Any]]  # metric -> mean, std, n over the episodes
    first: Episode


@dataclass
class ScenarioResult:
    scenario: Scenario
    env_kwargs: dict[str, Any]
    convergence_band: float  # [m], the env's band of the convergence metric
    runs: dict[str, ControllerRun] = field(default_factory=dict)
    reference_path: np.ndarray | None = None  # (K, 2) polyline of the path, world frame


def scenario_env_kwargs(
    base: dict[str, Any], scenario: Scenario, max_seconds: float | None
) -> dict[str, Any]:
    """Env arguments of a scenario: the base (run) arguments, the scenario's overrides, the cap."""
    kwargs = {**base, **scenario.overrides}
    if max_seconds is not None:
        kwargs["max_episode_seconds"] = max_seconds
    return kwargs


def _summary(name: str, metrics: dict[str, dict[str, Any]]) -> str:
    """One progress line: convergence, steady-state error, divergence (means over episodes)."""
    conv = metrics["convergence_time_s"]["mean"]
    steady = metrics["steady_state_mean_abs_cross_track_m"]["mean"]
    text = f"{name}: " + ("not converged" if conv is None else f"converged {conv:.1f} s")
    if steady is not None:
        text += f", steady |p_y| {steady:.3f} m"
    return text + (", DIVERGED" if metrics["diverged"]["mean"] else "")


def run_suite(
    env_id: str,
    base_kwargs: dict[str, Any],
    controllers: list[Controller],
    scenarios: tuple[Scenario, ...],
    episodes: int,
    seed: int,
    max_seconds: float | None = None,
    frame_every: int | None = None,
    log: TextIO | None = None,
    stop: StopRequest | None = None,
) -> list[ScenarioResult]:
    """All controllers on all scenarios (``episodes`` each); with ``frame_every``, episode 0 of
    the first scenario records every ``frame_every``-th frame. Progress goes to ``log``
    (default: the current ``sys.stderr``); a requested ``stop`` ends it between episodes."""
    log = log or sys.stderr
    robot = robot_for_env(env_id)
    config_cls = robot.envs[robot.env_ids.index(env_id)].config_cls
    results = []
    for index, scenario in enumerate(scenarios):
        start = time.perf_counter()
        kwargs = scenario_env_kwargs(base_kwargs, scenario, max_seconds)
        try:
            band = config_from_kwargs(config_cls, env_id, kwargs).convergence_band
        except (TypeError, ValueError) as exc:  # env arguments the env does not accept
            raise EvaluationError(f"scenario {scenario.name}: {exc}") from None
        result = ScenarioResult(scenario, kwargs, band)
        seeds = scenario.episode_seeds(seed, episodes)
        record = frame_every is not None and index == 0
        for controller in controllers:
            try:
                env = gym.make(
                    env_id,
                    render_mode="rgb_array" if record else None,
                    **{**kwargs, **controller.env_overrides},
                )
            except (TypeError, ValueError) as exc:  # env arguments the env does not accept
                raise EvaluationError(f"scenario {scenario.name}: {exc}") from None
            try:
                policy = controller.make_policy(env)
            except ValueError as exc:  # a controller that cannot drive this env
                raise EvaluationError(
                    f"scenario {scenario.name}: {controller.name}: {exc}"
                ) from None
            runs = []
            for j, s in enumerate(seeds):
                if stop is not None:
                    stop.raise_if_requested()
                runs.append(
                    rollout(
                        env,
                        policy,
                        s,
                        record_frames=record and j == 0,
                        frame_every=frame_every or 1,
                    )
                )
            env.close()
            per_episode = [run.metrics for run in runs]
            result.runs[controller.name] = ControllerRun(
                seeds, per_episode, aggregate(per_episode), runs[0]
            )
        # Every controller followed the same path: draw it over the range all of them covered.
        positions = np.concatenate([r.first.series["position"] for r in result.runs.values()])
        result.reference_path = robot.reference_path(env, positions)
        results.append(result)
        lines = "; ".join(_summary(n, r.metrics) for n, r in result.runs.items())
        elapsed = time.perf_counter() - start
        print(
            f"[{index + 1}/{len(scenarios)}] {scenario.name}: {lines} ({elapsed:.1f} s)", file=log
        )
    return results
