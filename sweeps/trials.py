"""What one trial does: train the config over seeds (seeds and hyperparameter studies), or roll
out a paper controller with a set of gains on the training distribution (gains studies).

Run folders: ``<runs>/<study>/trial-<number>/seed-<seed>/``, each a normal ``train.py`` run
folder (``config.yaml``, ``tb/``, checkpoints, ``summary.json``). A trial's config is the
study's resolved config (``<runs>/<study>/config.yaml``) with the trial's parameters and seed
applied as ``--set`` overrides, so it goes through the same validation as ``train.py``.

Objective: the study's metric from the run's last periodic evaluation (``summary.json``
``eval``, TensorBoard ``eval/<metric>``), averaged over the trial's seeds. Every periodic
evaluation is reported to the pruner at step ``seed_index * train.total_timesteps + steps``, so
a trial's k-th seed is compared with the other trials' k-th seeds at the same training step.

Gains trials run one episode per seed of the config's env (``env.id``, ``env.kwargs``: the
training distribution) from ``reset(seed=experiment.seed + 20_000 + k)`` (the same episodes for
every trial, all below the evaluation's held-out seeds ``robots.base.HELD_OUT_SEED``), and
report the running objective after each episode. Their metrics are those of the training's
periodic evaluation: ``mean_return`` and the env's episode metrics. The objective
(:func:`gains_objective`) is the mean or median of the metric over the episodes, an episode
without a value counting as ``missing``, plus a penalty for every limit a metric's mean exceeds.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import optuna
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.logger import KVWriter

from agents.config import ConfigError, dump_config, load_config, validate
from agents.rollout import rollout
from baselines.gains import GAINS, make_policy, policy_gains
from envs.common.metrics import scalar_means
from robots.base import HELD_OUT_SEED
from sweeps import SweepError
from sweeps.space import space_from_data, yaml_text
from sweeps.study import StudyDefinition

GAINS_SEED_OFFSET = 20_000  # episode seeds of gains trials: experiment.seed + offset + k


def trial_dir(runs_dir: Path, study: str, number: int) -> Path:
    return runs_dir / study / f"trial-{number:04d}"


class _EvaluationCapture(KVWriter):
    """Keeps the ``eval/*`` values of every logger dump (what the evaluation just logged)."""

    def __init__(self) -> None:
        self.latest: dict[str, float] | None = None

    def write(self, key_values: dict[str, Any], key_excluded: dict, step: int = 0) -> None:
        values = {k[5:]: v for k, v in key_values.items() if k.startswith("eval/")}
        if values:
            self.latest = values

    def close(self) -> None:
        pass


class EvaluationReporter(BaseCallback):
    """Reports the study's metric of every periodic evaluation to the Optuna trial, and ends
    training (returns False) when the pruner says the trial is worse than the others.

    It reads what the run's evaluation logs (``eval/<metric>``) through a writer added to the
    SB3 logger, so it needs nothing from the evaluation callback itself.
    """

    def __init__(self, trial: optuna.Trial, metric: str, step_offset: int, prune: bool) -> None:
        super().__init__()
        self.trial, self.metric, self.step_offset, self.prune = trial, metric, step_offset, prune
        self.capture = _EvaluationCapture()
        self.pruned = False

    def _init_callback(self) -> None:
        self.logger.output_formats.append(self.capture)

    def _on_step(self) -> bool:
        values, self.capture.latest = self.capture.latest, None
        if values is None:
            return True
        if self.metric not in values:
            raise SweepError(
                f"--metric {self.metric}: not a metric of the periodic evaluation; "
                f"choose from {sorted(values)}"
            )
        self.trial.report(float(values[self.metric]), self.step_offset + self.num_timesteps)
        if self.prune and self.trial.should_prune():
            self.pruned = True
            return False
        return True


class TrainingObjective:
    """Seeds and hyperparameter trials: train the config over the trial's seeds."""

    def __init__(self, definition: StudyDefinition, study: str, runs_dir: Path) -> None:
        self.definition, self.study, self.runs_dir = definition, study, runs_dir
        self.space = space_from_data(definition.space)
        self.base_config = runs_dir / study / "config.yaml"
        self.base_config.parent.mkdir(parents=True, exist_ok=True)
        # Atomically: the other workers of this machine may be reading it.
        partial = self.base_config.with_name(f".config.{os.getpid()}.yaml")
        dump_config(validate(definition.config, "study definition"), partial)
        os.replace(partial, self.base_config)

    def __call__(self, trial: optuna.Trial) -> float:
        from agents.training import train

        d = self.definition
        seeds = [trial.suggest_categorical("seed", d.seeds)] if d.kind == "seeds" else d.seeds
        overrides = [f"{p.name}={yaml_text(p.suggest(trial))}" for p in self.space]
        folder = trial_dir(self.runs_dir, self.study, trial.number)
        trial.set_user_attr("run_dirs", [str((folder / f"seed-{s}").resolve()) for s in seeds])
        per_seed: dict[str, dict[str, float]] = {}
        for index, seed in enumerate(seeds):
            run_dir = folder / f"seed-{seed}"
            if run_dir.exists() and any(run_dir.iterdir()):
                raise ValueError(f"{run_dir}: run folder exists (left by an older study?)")
            try:
                config = load_config(self.base_config, [*overrides, f"experiment.seed={seed}"])
            except ConfigError as exc:  # e.g. a sampled combination the schema forbids
                raise ValueError(str(exc)) from None
            reporter = EvaluationReporter(
                trial, d.metric, index * config.train.total_timesteps, d.pruning
            )
            result = train(config, run_dir, progress=False, extra_callbacks=[reporter])
            if result.interrupted:
                raise KeyboardInterrupt
            per_seed[str(seed)] = result.summary["eval"]
            trial.set_user_attr("seed_metrics", per_seed)
            if reporter.pruned:
                raise optuna.TrialPruned()
        return _mean_metric(per_seed, d.metric)


def _metric(metrics: dict[str, float], metric: str) -> float:
    if metric not in metrics:
        raise SweepError(
            f"--metric {metric}: not a metric of this study; choose from {sorted(metrics)}"
        )
    return float(metrics[metric])


def _mean_metric(per_seed: dict[str, dict[str, float]], metric: str) -> float:
    return float(np.mean([_metric(m, metric) for m in per_seed.values()]))


def episode_seeds(definition: StudyDefinition) -> list[int]:
    """``experiment.seed + 20_000 + k`` (the study's seeds are ``experiment.seed + k``)."""
    return [GAINS_SEED_OFFSET + s for s in definition.seeds]


def gains_objective(definition: StudyDefinition, episodes: list) -> float:
    """The objective of a gains trial's ``episodes``:

        statistic_k(m_k) +- penalty * sum_c max(0, mean_k(c_k) / limit_c - 1)

    ``m_k``: the metric of episode k (``missing`` where it has none, e.g. the convergence time
    of an episode that never converged; left out when ``missing`` is None); ``statistic``: mean
    or median; ``c``: the metrics with a limit (upper bounds of their means). The penalty is
    added when minimizing, subtracted when maximizing.
    """
    d = definition
    per_episode = [episodes_metrics([e]) for e in episodes]
    values = [m.get(d.metric, d.missing) for m in per_episode]
    values = [v for v in values if v is not None]
    if not values:  # no episode has the metric: name the metrics there are
        _metric(episodes_metrics(episodes), d.metric)
    value = float(np.median(values) if d.statistic == "median" else np.mean(values))
    means = episodes_metrics(episodes)
    excess = sum(max(0.0, _metric(means, c) / limit - 1.0) for c, limit in d.limits.items())
    sign = 1.0 if d.direction == "minimize" else -1.0
    return value + sign * d.penalty * excess


def episodes_metrics(episodes: list) -> dict[str, float]:
    """``mean_return`` and the mean episode metrics, as the training's periodic evaluation."""
    return {
        "mean_return": float(np.mean([e.episode_return for e in episodes])),
        **scalar_means([e.metrics for e in episodes]),
    }


class GainsObjective:
    """Gains trials: the paper controller with the trial's gains, one episode per seed."""

    def __init__(self, definition: StudyDefinition) -> None:
        self.definition = definition
        self.space = space_from_data(definition.space)

    def __call__(self, trial: optuna.Trial) -> float:
        d = self.definition
        gains = {p.name: p.suggest(trial) for p in self.space}
        env = gym.make(d.config["env"]["id"], **d.config["env"]["kwargs"])
        policy = make_policy(d.controller, env, gains)
        episodes, per_seed = [], {}
        try:
            for index, seed in enumerate(episode_seeds(d)):
                episodes.append(rollout(env, policy, seed=seed))
                per_seed[str(seed)] = episodes_metrics(episodes[-1:])
                trial.report(gains_objective(d, episodes), index)
                if d.pruning and trial.should_prune():
                    raise optuna.TrialPruned()
        finally:
            env.close()
            trial.set_user_attr("seed_metrics", per_seed)
        return gains_objective(d, episodes)


def check_gains_space(definition: StudyDefinition, source: str) -> dict[str, float]:
    """Check that every gain is known and both ends of its range are accepted by the
    controller, and that the episodes stay below the evaluation's held-out seeds; return the
    controller's own gains for the searched names that lie inside their ranges (the study's
    first trial, so that the tuned gains are compared with them)."""
    last = max(episode_seeds(definition))
    if last >= HELD_OUT_SEED:
        raise SweepError(
            f"gains episode seed {last} reaches the held-out evaluation seeds "
            f"(>= {HELD_OUT_SEED}): lower experiment.seed or --seeds"
        )
    env = gym.make(definition.config["env"]["id"], **definition.config["env"]["kwargs"])
    try:
        space = space_from_data(definition.space)
        for param in space:
            if param.name not in GAINS[definition.controller]:
                raise SweepError(
                    f"{source}: parameters.{param.name}: not a gain of {definition.controller}; "
                    f"choose from {sorted(GAINS[definition.controller])}"
                )
            for value in param.extremes():
                try:
                    make_policy(definition.controller, env, {param.name: value})
                except ValueError as exc:
                    raise SweepError(f"{source}: parameters.{param.name}={value}: {exc}") from None
        defaults = policy_gains(definition.controller, make_policy(definition.controller, env, {}))
    finally:
        env.close()
    return {
        p.name: defaults[p.name]
        for p in space
        if p.type != "categorical" and p.low <= defaults[p.name] <= p.high
    }
