"""Training callbacks: task metrics, evaluation beside the baseline, run information for
TensorBoard, stop requests and checkpoints.

Everything that happens during training is a stable-baselines3 callback; ``agents/training.py``
composes them with SB3's own ``EveryNTimesteps``, ``CallbackList`` and ``ProgressBarCallback``.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.logger import HParam, TensorBoardOutputFormat
from stable_baselines3.common.on_policy_algorithm import OnPolicyAlgorithm

from agents.checkpoints import checkpoint_folder, write_model_folder
from agents.policy import AgentPolicy, Policy
from agents.residual import Residual
from agents.rollout import rollout
from agents.stopping import StopRequest
from envs.common.metrics import scalar_means

TENSORBOARD_ONLY = ("stdout", "log", "json", "csv")  # logger formats that cannot take hparams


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
            self.latest = scalar_means(finished)
            for key, value in self.latest.items():
                self.logger.record_mean(f"task/{key}", value)
            self.logger.record("task/episodes", self.episodes)
        return True


class EvaluationCallback(BaseCallback):
    """The agent (``eval/``) and the paper's controller (``baseline/``) on the same fixed
    scenarios and seeds, logged side by side; run by ``EveryNTimesteps``.

    The baseline does not learn, so its episodes run once and are logged again at each
    evaluation to draw a flat reference curve. The first evaluation also writes a TensorBoard
    custom-scalars layout that draws ``eval/<metric>`` and ``baseline/<metric>`` on one chart.
    A stop request ends an evaluation between episodes (nothing of it is logged).
    """

    def __init__(
        self,
        make_env: Callable[[str], object],
        scenarios: list[str],
        episodes: int,
        baseline: Callable[[object], Policy],
        seed: int,
        stop: StopRequest,
        residual: Residual | None = None,
    ) -> None:
        super().__init__()
        self.make_env = make_env
        self.scenarios = scenarios
        self.episodes = episodes
        self.baseline = baseline
        self.seed = seed
        self.stop = stop
        self.residual = residual  # the agent's corrections apply to this base controller
        self.baseline_metrics: dict[str, float] | None = None
        self.latest: dict[str, dict[str, float]] = {}
        self.latest_steps: int | None = None

    def _run(self, policy_for: Callable[[object], Policy]) -> dict[str, float] | None:
        metrics, returns = [], []
        for scenario in self.scenarios:
            env = self.make_env(scenario)
            policy = policy_for(env)
            for k in range(self.episodes):
                if self.stop.requested:
                    env.close()
                    return None
                episode = rollout(env, policy, seed=self.seed + k)
                metrics.append(episode.metrics)
                returns.append(episode.episode_return)
            env.close()
        return {"mean_return": float(np.mean(returns)), **scalar_means(metrics)}

    def _agent_policy(self, normalizer, env) -> Policy:
        agent = AgentPolicy(self.model, normalizer)
        return agent if self.residual is None else self.residual.policy(agent, env)

    def _on_step(self) -> bool:
        """One evaluation; False (stop training) if a stop request cut it short."""
        normalizer = self.model.get_vec_normalize_env()
        agent = self._run(lambda env: self._agent_policy(normalizer, env))
        if agent is None:
            return False
        if self.baseline_metrics is None:
            baseline = self._run(self.baseline)
            if baseline is None:
                return False
            self.baseline_metrics = baseline
            self._write_layout(agent)
        self.latest = {"eval": agent, "baseline": self.baseline_metrics}
        self.latest_steps = self.num_timesteps
        for prefix, values in self.latest.items():
            for key, value in values.items():
                self.logger.record(f"{prefix}/{key}", value)
        self.logger.dump(self.num_timesteps)
        return True

    def _write_layout(self, metrics: dict[str, float]) -> None:
        charts = {
            key: ["Multiline", [f"eval/{key}", f"baseline/{key}"]]
            for key in metrics
            if key in self.baseline_metrics
        }
        for output in self.logger.output_formats:
            if isinstance(output, TensorBoardOutputFormat):
                output.writer.add_custom_scalars({"agent vs baseline": charts})


def _flat(data: dict[str, Any], prefix: str = "") -> dict[str, Any]:
    """Nested config sections as ``{"algo.ppo.gamma": 0.99, ...}`` of TensorBoard hparam
    types (numbers, strings, booleans; lists and None as text)."""
    out: dict[str, Any] = {}
    for key, value in data.items():
        if isinstance(value, dict) and value:
            out.update(_flat(value, f"{prefix}{key}."))
        else:
            ok = isinstance(value, (bool, int, float, str))
            out[f"{prefix}{key}"] = value if ok else str(value)
    return out


class RunInfoCallback(BaseCallback):
    """At the start of each training session: the config's hyperparameters as TensorBoard
    hparams (against the episode return and the evaluation return) and the resolved config
    as text."""

    def __init__(self, config: dict[str, Any], config_yaml: str) -> None:
        super().__init__()
        self.config = config
        self.config_yaml = config_yaml

    def _on_training_start(self) -> None:
        metrics = {"rollout/ep_rew_mean": 0.0, "eval/mean_return": 0.0}
        hparams = HParam(_flat(self.config), metrics)
        self.logger.record("hparams", hparams, exclude=TENSORBOARD_ONLY)
        text = "\n".join("    " + line for line in self.config_yaml.splitlines())  # code block
        self.logger.record("config", text, exclude=TENSORBOARD_ONLY)
        self.logger.dump(self.num_timesteps)

    def _on_step(self) -> bool:
        return True


class StopOnRequest(BaseCallback):
    """Stops training at the next env step once a stop signal arrived (:class:`StopRequest`)."""

    def __init__(self, stop: StopRequest) -> None:
        super().__init__()
        self.stop = stop

    def _on_step(self) -> bool:
        return not self.stop.requested


class CheckpointCallback(BaseCallback):
    """A checkpoint (``checkpoints/<steps>/``) every ``interval`` env steps, at a rollout
    boundary.

    Hand-written, not SB3's ``CheckpointCallback``, for two reasons: the folder is written
    atomically (``agents/checkpoints.py``), and it is written at the start of a rollout, right
    after the previous update, so that its step count is exactly the number of steps its
    weights learned from (SB3's saves mid-rollout: a PPO checkpoint would be one update behind
    the step count it records).
    """

    def __init__(self, folder: Path, interval: int) -> None:
        super().__init__()
        self.folder = folder
        self.interval = interval
        self.boundary = 0
        self.next_due = interval

    def _init_callback(self) -> None:  # also right after a resume
        self.boundary = self.model.num_timesteps
        self.next_due = (self.boundary // self.interval + 1) * self.interval

    def _on_rollout_start(self) -> None:
        self.boundary = self.model.num_timesteps
        if self.boundary >= self.next_due:
            write_model_folder(self.model, checkpoint_folder(self.folder, self.boundary))
            self.next_due = (self.boundary // self.interval + 1) * self.interval

    def _on_step(self) -> bool:
        return True

    def learned_steps(self) -> int:
        """Steps the weights learned from, after a session was cut short (a stop request, or
        a callback that returned False): for PPO the last
        rollout boundary (a partial rollout is never trained on), for SAC every step taken
        (its samples are in the replay buffer)."""
        if isinstance(self.model, OnPolicyAlgorithm):
            return self.boundary
        return self.model.num_timesteps
