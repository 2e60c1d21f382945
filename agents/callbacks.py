"""Training callbacks: task metrics, periodic evaluation beside the baseline, checkpoints.

Everything that happens during training is a stable-baselines3 callback (design.md).
"""

from __future__ import annotations

import json
from collections.abc import Callable
from pathlib import Path

import numpy as np
from stable_baselines3.common.callbacks import BaseCallback

from agents.policy import AgentPolicy, Policy
from evaluation.rollout import aggregate, rollout


class TaskMetricsCallback(BaseCallback):
    """Logs the env's per-episode metrics (``info["episode_metrics"]``) under ``task/``."""

    def __init__(self) -> None:
        super().__init__()
        self.episodes = 0
        self.latest: dict[str, float] = {}

    def _on_step(self) -> bool:
        finished = [
            info["episode_metrics"] for info in self.locals["infos"] if "episode_metrics" in info
        ]
        if finished:
            self.episodes += len(finished)
            self.latest = aggregate(finished)
            for key, value in self.latest.items():
                self.logger.record_mean(f"task/{key}", value)
            self.logger.record("task/episodes", self.episodes)
        return True


class PeriodicCallback(BaseCallback):
    """Calls :meth:`on_period` each time the step count passes a multiple of ``interval``."""

    def __init__(self, interval: int) -> None:
        super().__init__()
        self.interval = interval
        self.next_call = interval

    def _init_callback(self) -> None:  # also right after a resume
        self.next_call = (self.model.num_timesteps // self.interval + 1) * self.interval

    def _on_step(self) -> bool:
        if self.num_timesteps >= self.next_call:
            self.next_call = (self.num_timesteps // self.interval + 1) * self.interval
            self.on_period()
        return True

    def on_period(self) -> None:
        raise NotImplementedError


class EvaluationCallback(PeriodicCallback):
    """Every ``interval`` env steps: the agent (``eval/``) and the paper's controller
    (``baseline/``) on the same fixed scenarios and seeds, logged side by side.

    The baseline does not learn, so its episodes run once and are logged again at each
    evaluation to draw a flat reference curve.
    """

    def __init__(
        self,
        make_env: Callable[[str], object],
        scenarios: list[str],
        episodes: int,
        baseline: Callable[[object], Policy],
        seed: int,
        interval: int,
    ) -> None:
        super().__init__(interval)
        self.make_env = make_env
        self.scenarios = scenarios
        self.episodes = episodes
        self.baseline = baseline
        self.seed = seed
        self.baseline_metrics: dict[str, float] | None = None
        self.latest: dict[str, dict[str, float]] = {}

    def _run(self, policy_for: Callable[[object], Policy]) -> dict[str, float]:
        metrics, returns = [], []
        for scenario in self.scenarios:
            env = self.make_env(scenario)
            policy = policy_for(env)
            for k in range(self.episodes):
                episode = rollout(env, policy, seed=self.seed + k)
                metrics.append(episode.metrics)
                returns.append(episode.episode_return)
            env.close()
        return {"mean_return": float(np.mean(returns)), **aggregate(metrics)}

    def on_period(self) -> None:
        normalizer = self.model.get_vec_normalize_env()
        agent = self._run(lambda env: AgentPolicy(self.model, normalizer))
        if self.baseline_metrics is None:
            self.baseline_metrics = self._run(self.baseline)
        self.latest = {"eval": agent, "baseline": self.baseline_metrics}
        for prefix, values in self.latest.items():
            for key, value in values.items():
                self.logger.record(f"{prefix}/{key}", value)
        self.logger.dump(self.num_timesteps)


def save_checkpoint(model, folder: Path) -> Path:
    """Model (with optimizer), VecNormalize statistics, SAC replay buffer and step count."""
    target = folder / f"{model.num_timesteps:012d}"
    target.mkdir(parents=True, exist_ok=True)
    model.save(target / "model.zip")
    normalizer = model.get_vec_normalize_env()
    if normalizer is not None:
        normalizer.save(str(target / "vecnormalize.pkl"))
    if hasattr(model, "replay_buffer") and model.replay_buffer is not None:
        model.save_replay_buffer(target / "replay_buffer.pkl")
    (target / "state.json").write_text(json.dumps({"num_timesteps": int(model.num_timesteps)}))
    return target


def latest_checkpoint(folder: Path) -> Path | None:
    """The checkpoint with the most steps under ``folder`` (None if there is none)."""
    done = sorted(p for p in folder.glob("*") if (p / "state.json").exists())
    return done[-1] if done else None


class CheckpointCallback(PeriodicCallback):
    """Saves a checkpoint every ``interval`` env steps."""

    def __init__(self, folder: Path, interval: int) -> None:
        super().__init__(interval)
        self.folder = folder

    def on_period(self) -> None:
        save_checkpoint(self.model, self.folder)
