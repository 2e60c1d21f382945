"""One training run, top to bottom: envs, model, callbacks, checkpoints, summary.

``train.py`` is its command line. A run folder holds ``config.yaml`` (resolved), ``git.txt``
(the project's commit), ``tb/`` (TensorBoard), ``checkpoints/<steps>/`` (model + optimizer,
VecNormalize statistics, SAC replay buffer, step count), ``final/`` and ``summary.json``.
"""

from __future__ import annotations

import json
import subprocess
import time
from dataclasses import dataclass
from pathlib import Path

import gymnasium as gym
import torch
from stable_baselines3 import PPO, SAC
from stable_baselines3.common.callbacks import CallbackList, ProgressBarCallback
from stable_baselines3.common.utils import set_random_seed
from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv, VecEnv, VecNormalize

import envs  # noqa: F401  (registers the env ids)
from agents.callbacks import (
    CheckpointCallback,
    EvaluationCallback,
    TaskMetricsCallback,
    latest_checkpoint,
    save_checkpoint,
)
from agents.config import Config, ConfigError, dump_config
from agents.registry import ENV_SPECS

ALGORITHMS = {"ppo": PPO, "sac": SAC}
TB_RUN_NAME = "run"


def make_vec_env(config: Config, seed: int) -> VecEnv:
    """The training envs (native batched, or gymnasium envs in a Dummy/SubprocVecEnv)."""
    env_cfg = config.env
    spec = ENV_SPECS[env_cfg.id]
    if env_cfg.vectorization == "native":
        venv = spec.native_vec_env(env_cfg.n_envs, **env_cfg.kwargs)
    else:
        factory = [lambda: gym.make(env_cfg.id, **env_cfg.kwargs)] * env_cfg.n_envs
        venv = (DummyVecEnv if env_cfg.vectorization == "dummy" else SubprocVecEnv)(factory)
    venv.seed(seed)
    norm = env_cfg.normalize
    if norm.observation or norm.reward:
        venv = VecNormalize(
            venv,
            norm_obs=norm.observation,
            norm_reward=norm.reward,
            clip_obs=norm.clip_observation,
            clip_reward=norm.clip_reward,
            gamma=config.algo.hyperparameters["gamma"],
        )
    return venv


def resolve_device(config: Config) -> str:
    if config.train.device == "cuda" and not torch.cuda.is_available():
        raise ConfigError("train.device: cuda was asked for, but no CUDA device is available")
    return config.train.device


def build_model(config: Config, venv: VecEnv, run_dir: Path):
    algo = ALGORITHMS[config.algo.name]
    hyper = config.algo.hyperparameters
    if config.algo.name == "sac":
        hyper["train_freq"] = (hyper["train_freq"], "step")
    return algo(
        "MlpPolicy",
        venv,
        policy_kwargs={"net_arch": list(config.algo.net_arch)},
        tensorboard_log=str(run_dir / "tb"),
        seed=config.experiment.seed,
        device=resolve_device(config),
        verbose=0,
        **hyper,
    )


def load_checkpoint(config: Config, checkpoint: Path, venv: VecEnv, run_dir: Path):
    """Model, VecNormalize statistics and replay buffer from a local checkpoint folder."""
    if (checkpoint / "vecnormalize.pkl").exists():
        inner = venv.venv if isinstance(venv, VecNormalize) else venv
        venv = VecNormalize.load(str(checkpoint / "vecnormalize.pkl"), inner)
    model = ALGORITHMS[config.algo.name].load(
        checkpoint / "model.zip",
        env=venv,
        device=resolve_device(config),
        tensorboard_log=str(run_dir / "tb"),
    )
    if (checkpoint / "replay_buffer.pkl").exists():
        model.load_replay_buffer(checkpoint / "replay_buffer.pkl")
    return model


def git_commit() -> str:
    try:
        out = subprocess.run(
            ["git", "rev-parse", "HEAD"],
            capture_output=True,
            text=True,
            cwd=Path(__file__).resolve().parent,
            check=True,
        )
        dirty = subprocess.run(
            ["git", "status", "--porcelain"],
            capture_output=True,
            text=True,
            cwd=Path(__file__).resolve().parent,
        ).stdout.strip()
        return out.stdout.strip() + (" (with uncommitted changes)" if dirty else "")
    except (OSError, subprocess.CalledProcessError):
        return "unknown (not a git checkout)"


@dataclass
class RunResult:
    run_dir: Path
    summary: dict
    interrupted: bool


def train(config: Config, run_dir: Path, resume: bool = False, progress: bool = True) -> RunResult:
    """Train (or continue training) and write the run folder; Ctrl-C saves and returns."""
    seed = config.experiment.seed
    spec = ENV_SPECS[config.env.id]
    set_random_seed(seed)
    run_dir.mkdir(parents=True, exist_ok=True)
    checkpoints = run_dir / "checkpoints"
    venv = make_vec_env(config, seed)
    checkpoint = latest_checkpoint(checkpoints) if resume else None
    if resume and checkpoint is None:
        raise ConfigError(f"{run_dir}: no checkpoint to resume from")
    if checkpoint is not None:
        model = load_checkpoint(config, checkpoint, venv, run_dir)
    else:
        dump_config(config, run_dir / "config.yaml")
        (run_dir / "git.txt").write_text(git_commit() + "\n")
        model = build_model(config, venv, run_dir)

    scenarios = list(config.train.eval_scenarios or spec.scenarios)
    kwargs = config.env.kwargs

    def make_eval_env(scenario: str):
        return gym.make(config.env.id, **{**kwargs, **spec.scenario_kwargs(scenario)})

    task_metrics = TaskMetricsCallback()
    evaluation = EvaluationCallback(
        make_eval_env,
        scenarios,
        config.train.eval_episodes,
        spec.baseline,
        seed + 10_000,
        config.train.eval_interval,
    )
    callbacks = [
        task_metrics,
        evaluation,
        CheckpointCallback(checkpoints, config.train.checkpoint_interval),
    ]
    if progress:
        callbacks.append(ProgressBarCallback())
    remaining = config.train.total_timesteps - model.num_timesteps
    start_steps, start = model.num_timesteps, time.perf_counter()
    interrupted = False
    if remaining > 0:
        try:
            model.learn(
                remaining,
                callback=CallbackList(callbacks),
                tb_log_name=TB_RUN_NAME,
                reset_num_timesteps=checkpoint is None,
                log_interval=config.train.log_interval,
            )
        except KeyboardInterrupt:
            interrupted = True
    wall = time.perf_counter() - start
    save_checkpoint(model, checkpoints)
    if not interrupted:
        if not evaluation.latest and remaining > 0:  # the summary gets an evaluation
            evaluation.init_callback(model)
            evaluation.on_period()
        final = run_dir / "final"
        final.mkdir(exist_ok=True)
        model.save(final / "model.zip")
        if model.get_vec_normalize_env() is not None:
            model.get_vec_normalize_env().save(str(final / "vecnormalize.pkl"))
    summary = {
        "name": config.experiment.name,
        "env_id": config.env.id,
        "algo": config.algo.name,
        "seed": seed,
        "num_timesteps": int(model.num_timesteps),
        "steps_this_session": int(model.num_timesteps - start_steps),
        "wall_time_s": wall,
        "steps_per_s": (model.num_timesteps - start_steps) / wall if wall > 0 else None,
        "interrupted": interrupted,
        "task": task_metrics.latest,
        "eval": evaluation.latest.get("eval", {}),
        "baseline": evaluation.latest.get("baseline", {}),
        "baseline_name": spec.baseline_name,
    }
    (run_dir / "summary.json").write_text(json.dumps(summary, indent=2) + "\n")
    venv.close()
    return RunResult(run_dir, summary, interrupted)
