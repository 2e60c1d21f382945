"""Learned policies from local training runs or model files, as evaluation controllers.

Models are loaded from local paths only. A run folder (``agents/training.py``) gives the env
id and arguments the policy was trained on (``config.yaml``), the algorithm, and the model:
``final/`` if it is complete, else the newest complete checkpoint (``agents/checkpoints.py``).
A ``vecnormalize.pkl`` beside the model is used for its observation statistics only. Loading an
SB3 zip or a ``.pkl`` executes code stored in it: load only files from sources you trust.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import gymnasium as gym
from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize

from agents.checkpoints import MODEL_FILE, run_model_folder
from agents.config import Config, ConfigError, load_config
from agents.policy import AgentPolicy
from agents.residual import Residual
from agents.run_folder import RunFolderError, resolve_run_dir
from agents.training import ALGORITHMS
from evaluation import EvaluationError
from evaluation.controllers import Controller, require_env
from robots import env_specs

POLICY_NAME = "policy"  # the learned policy's name in reports and metrics.json
RUN_CONFIG_DEPTH = 3  # a model may sit in <run>/final/ or <run>/checkpoints/<steps>/


@dataclass(frozen=True)
class LearnedPolicy:
    """A loaded policy with the env arguments it is evaluated on (its run's ``env.kwargs``;
    ``env.train_kwargs`` were for its training robots only) and a label for reports (the
    arguments it alone is evaluated with over those are its controller's ``env_overrides``)."""

    controller: Controller
    env_kwargs: dict[str, Any]
    label: str


def _read_config(path: Path) -> Config:
    try:
        return load_config(path)
    except ConfigError as exc:
        raise EvaluationError(str(exc)) from None


def _load_sb3(path: Path, algo: str | None):
    """The SB3 model at ``path``: of the named algorithm, else PPO, else SAC."""
    names = [algo] if algo else list(ALGORITHMS)
    errors = []
    for name in names:
        try:
            return name, ALGORITHMS[name].load(path, device="cpu")
        except Exception as exc:  # SB3 raises many kinds for a mismatched or broken zip
            errors.append(f"{name}: {exc}")
    raise EvaluationError(f"{path}: cannot load a {'/'.join(names)} model ({'; '.join(errors)})")


def _normalizer(path: Path, env_id: str, env_kwargs: dict[str, Any]) -> VecNormalize | None:
    if not path.is_file():
        return None
    venv = DummyVecEnv([lambda: gym.make(env_id, **env_kwargs)])
    normalizer = VecNormalize.load(str(path), venv)
    normalizer.training = False
    normalizer.norm_reward = False
    return normalizer


def _learned(
    model_path: Path,
    env_id: str,
    env_kwargs: dict[str, Any],
    algo: str | None,
    label: str,
    residual: Residual | None = None,
    eval_kwargs: dict[str, Any] | None = None,
) -> LearnedPolicy:
    """``eval_kwargs``: the env arguments the policy alone runs with over ``env_kwargs``
    (its run's ``env.eval_kwargs``)."""
    require_env(env_id)
    algo, model = _load_sb3(model_path, algo)
    eval_kwargs = dict(eval_kwargs or {})
    env = gym.make(env_id, **{**env_kwargs, **eval_kwargs})
    for space in ("observation_space", "action_space"):
        ours, theirs = getattr(env, space).shape, getattr(model, space).shape
        if ours != theirs and eval_kwargs:
            raise EvaluationError(
                f"{model_path}: env.eval_kwargs {eval_kwargs} change {env_id}'s {space} "
                f"({theirs} in training, {ours} with them)"
            )
        if ours != theirs:
            raise EvaluationError(
                f"{model_path}: the model's {space} {theirs} does not fit {env_id} {ours} "
                "(evaluate it from its run folder, or with the env arguments it was trained on)"
            )
    env.close()
    normalizer = _normalizer(model_path.parent / "vecnormalize.pkl", env_id, env_kwargs)

    def make_policy(env):
        agent = AgentPolicy(model, normalizer)
        return agent if residual is None else residual.policy(agent, env)

    controller = Controller(
        POLICY_NAME,
        env_id,
        make_policy,
        f"{algo.upper()} model {model_path}"
        + (" with observation normalization" if normalizer else "")
        + (f", correcting {residual.controller} (x{residual.scale:g})" if residual else "")
        + (
            ", evaluated with "
            + ", ".join(f"{k}={v}" for k, v in eval_kwargs.items())
            + " (env.eval_kwargs)"
            if eval_kwargs
            else ""
        ),
        env_overrides=eval_kwargs,
    )
    return LearnedPolicy(controller, dict(env_kwargs), label)


def _learned_from_run(model_path: Path, config: Config) -> LearnedPolicy:
    """The model at ``model_path`` on the env, algorithm and residual base of its run's config."""
    return _learned(
        model_path,
        config.env.id,
        config.env.kwargs,
        config.algo.name,
        config.experiment.name,
        config.env.residual_base(),
        config.env.eval_kwargs,
    )


def load_run(run_dir: Path) -> LearnedPolicy:
    """The policy of a training run folder, on the env it was trained for."""
    try:
        run_dir = resolve_run_dir(run_dir)
    except RunFolderError as exc:
        raise EvaluationError(str(exc)) from None
    if not (run_dir / "config.yaml").is_file():
        raise EvaluationError(f"{run_dir}: not a run folder (no config.yaml)")
    config = _read_config(run_dir / "config.yaml")
    folder = run_model_folder(run_dir)
    if folder is None:
        raise EvaluationError(f"{run_dir}: no model (no complete final/ nor checkpoint)")
    model_path = folder / MODEL_FILE
    return _learned_from_run(model_path, config)


def _run_config_of(model_path: Path) -> Path | None:
    """The config.yaml of the run folder holding ``model_path``, if it is inside one."""
    for folder in list(model_path.resolve().parents)[:RUN_CONFIG_DEPTH]:
        if (folder / "config.yaml").is_file():
            return folder / "config.yaml"
    return None


def _env_fitting(model_path: Path) -> str:
    """The one declared env whose default observation and action spaces fit the model."""
    _, model = _load_sb3(model_path, None)
    fitting = []
    for env_id in env_specs():
        env = gym.make(env_id)
        spaces = (env.observation_space.shape, env.action_space.shape)
        env.close()
        if spaces == (model.observation_space.shape, model.action_space.shape):
            fitting.append(env_id)
    if len(fitting) != 1:
        found = f"fits {', '.join(fitting)}" if fitting else "fits no env with default arguments"
        raise EvaluationError(f"{model_path}: the model {found}; name its env with --env")
    return fitting[0]


def load_model(model_path: Path, env_id: str | None = None) -> LearnedPolicy:
    """A model zip; its run's env and algorithm if it is inside a run folder, else ``env_id``
    (default: the one env whose default spaces fit the model) with default arguments and
    PPO-then-SAC detection."""
    if not model_path.is_file():
        raise EvaluationError(f"{model_path}: no such model file")
    config_path = _run_config_of(model_path)
    if config_path is None:
        if env_id is not None:
            require_env(env_id)
        env_id = env_id or _env_fitting(model_path)
        return _learned(model_path, env_id, {}, None, model_path.stem)
    config = _read_config(config_path)
    if env_id is not None and env_id != config.env.id:
        raise EvaluationError(f"{model_path}: its run was trained on {config.env.id}, not {env_id}")
    return _learned_from_run(model_path, config)
