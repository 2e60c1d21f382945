"""The experiment configuration: one pydantic schema, validated once, with dotted overrides.

A config is a YAML file (see ``configs/*.yaml`` and the README's config reference) with the
sections ``experiment``, ``env``, ``algo``, ``train``. :func:`load_config` reads it, applies
``--set key.path=value`` overrides (values parsed as YAML), and validates everything, env
arguments included, so that a bad input fails before anything runs with a
:class:`ConfigError` naming the file or the key path.
"""

from __future__ import annotations

import dataclasses
import re
from pathlib import Path
from typing import Any, Literal

import pydantic
import yaml
from pydantic import BaseModel, ConfigDict, Field, field_validator, model_validator

from agents.registry import ENV_SPECS


class ConfigError(Exception):
    """A bad config: the message is one line naming the file or the key path."""


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", validate_assignment=True)


class ExperimentConfig(_Strict):
    name: str = Field(min_length=1, description="run name: runs/<name>/<timestamp>/")
    seed: int = Field(
        0, ge=0, description="one seed; env, agent and evaluation seeds derive from it"
    )


class NormalizeConfig(_Strict):
    """VecNormalize (running mean/std) of observations and/or rewards."""

    observation: bool = False
    reward: bool = False
    clip_observation: float = Field(10.0, gt=0)
    clip_reward: float = Field(10.0, gt=0)


class EnvConfig(_Strict):
    id: str = Field(description="a registered env id, e.g. SnakePathFollowing-v0")
    kwargs: dict[str, Any] = Field(default_factory=dict, description="env constructor arguments")
    n_envs: int = Field(8, ge=1, le=4096, description="parallel robots / sub-environments")
    vectorization: Literal["native", "dummy", "subproc"] = Field(
        "native", description="native: one batched simulator for all robots"
    )
    normalize: NormalizeConfig = Field(default_factory=NormalizeConfig)

    @field_validator("id")
    @classmethod
    def _known_env(cls, value: str) -> str:
        if value not in ENV_SPECS:
            raise ValueError(f"unknown env id {value!r}; choose one of {sorted(ENV_SPECS)}")
        return value

    @model_validator(mode="after")
    def _valid_kwargs(self) -> EnvConfig:
        """Validate the env arguments against the env's own config dataclass."""
        config_cls = ENV_SPECS[self.id].config_cls
        names = {f.name for f in dataclasses.fields(config_cls)}
        for key in self.kwargs:
            if key not in names:
                raise ValueError(f"kwargs.{key}: unknown argument of {self.id}")
        try:
            pydantic.TypeAdapter(config_cls).validate_python(self.kwargs)
        except pydantic.ValidationError as exc:
            err = exc.errors()[0]
            loc = ".".join(str(p) for p in err["loc"])
            raise ValueError(f"kwargs{'.' + loc if loc else ''}: {err['msg']}") from None
        return self


class PPOConfig(_Strict):
    """stable-baselines3 PPO hyperparameters (same names and meaning as SB3's)."""

    learning_rate: float = Field(3e-4, gt=0)
    n_steps: int = Field(256, ge=1, description="steps per env per rollout")
    batch_size: int = Field(256, ge=2)
    n_epochs: int = Field(10, ge=1)
    gamma: float = Field(0.99, gt=0, le=1)
    gae_lambda: float = Field(0.95, ge=0, le=1)
    clip_range: float = Field(0.2, gt=0)
    ent_coef: float = Field(0.0, ge=0)
    vf_coef: float = Field(0.5, ge=0)
    max_grad_norm: float = Field(0.5, gt=0)


class SACConfig(_Strict):
    """stable-baselines3 SAC hyperparameters (same names and meaning as SB3's)."""

    learning_rate: float = Field(3e-4, gt=0)
    buffer_size: int = Field(200_000, ge=1)
    learning_starts: int = Field(1_000, ge=0)
    batch_size: int = Field(256, ge=1)
    tau: float = Field(0.005, gt=0, le=1)
    gamma: float = Field(0.99, gt=0, le=1)
    train_freq: int = Field(1, ge=1, description="env steps (per env) between updates")
    gradient_steps: int = Field(1, ge=-1)
    ent_coef: str | float = "auto"


class AlgoConfig(_Strict):
    name: Literal["ppo", "sac"]
    net_arch: list[int] = Field(default_factory=lambda: [64, 64], description="hidden layer sizes")
    ppo: PPOConfig = Field(default_factory=PPOConfig)
    sac: SACConfig = Field(default_factory=SACConfig)

    @field_validator("net_arch")
    @classmethod
    def _positive_layers(cls, value: list[int]) -> list[int]:
        if not value or any(width < 1 for width in value):
            raise ValueError("net_arch needs at least one layer, each of width >= 1")
        return value

    @property
    def hyperparameters(self) -> dict[str, Any]:
        return (self.ppo if self.name == "ppo" else self.sac).model_dump()


class TrainConfig(_Strict):
    total_timesteps: int = Field(ge=1, description="env steps summed over all robots")
    checkpoint_interval: int = Field(50_000, ge=1, description="env steps between checkpoints")
    eval_interval: int = Field(25_000, ge=1, description="env steps between evaluations")
    eval_scenarios: list[str] | None = Field(
        None, description="scenario names; None = the env's default evaluation set"
    )
    eval_episodes: int = Field(1, ge=1, description="episodes per evaluation scenario")
    device: Literal["cpu", "cuda"] = "cpu"
    log_interval: int = Field(1, ge=1, description="PPO: rollouts between logs; SAC: episodes")


class Config(_Strict):
    experiment: ExperimentConfig
    env: EnvConfig
    algo: AlgoConfig
    train: TrainConfig

    @model_validator(mode="after")
    def _check_scenarios(self) -> Config:
        spec = ENV_SPECS[self.env.id]
        for name in self.train.eval_scenarios or []:
            if name not in spec.scenarios:
                raise ValueError(
                    f"train.eval_scenarios: unknown scenario {name!r}; "
                    f"choose from {sorted(spec.scenarios)}"
                )
        if (
            self.algo.name == "ppo"
            and self.algo.ppo.batch_size > self.algo.ppo.n_steps * self.env.n_envs
        ):
            raise ValueError("algo.ppo.batch_size must not exceed algo.ppo.n_steps * env.n_envs")
        return self


def _set_dotted(data: dict, dotted: str, value: Any, source: str) -> None:
    keys = dotted.split(".")
    node = data
    for depth, key in enumerate(keys[:-1]):
        child = node.setdefault(key, {})
        if not isinstance(child, dict):
            raise ConfigError(f"{source}: {'.'.join(keys[: depth + 1])} is not a section")
        node = child
    node[keys[-1]] = value


def _parse_override(item: str) -> tuple[str, Any]:
    if "=" not in item:
        raise ConfigError(f"--set {item!r}: expected key.path=value")
    key, raw = item.split("=", 1)
    if not key or any(not part for part in key.split(".")):
        raise ConfigError(f"--set {item!r}: empty key")
    try:
        return key, yaml.safe_load(raw) if raw else ""
    except yaml.YAMLError as exc:
        raise ConfigError(f"--set {key}: value is not valid YAML ({exc.problem})") from None


def _format_error(exc: pydantic.ValidationError, source: str) -> str:
    err = exc.errors()[0]
    loc = ".".join(str(p) for p in err["loc"])
    msg = err["msg"].removeprefix("Value error, ")
    nested = re.match(r"^(kwargs(?:\.\w+)*): (.*)$", msg)
    if nested:  # an env-argument error: extend the key path into env.kwargs
        loc, msg = f"{loc}.{nested.group(1)}", nested.group(2)
    if err["type"] == "extra_forbidden":
        msg = "unknown key"
    elif err["type"] == "missing":
        msg = "missing required key"
    return f"{source}: {loc}: {msg}" if loc else f"{source}: {msg}"


def validate(data: Any, source: str) -> Config:
    if not isinstance(data, dict):
        raise ConfigError(f"{source}: the config must be a mapping of sections")
    try:
        return Config.model_validate(data)
    except pydantic.ValidationError as exc:
        raise ConfigError(_format_error(exc, source)) from None


def load_config(path: str | Path, overrides: list[str] | None = None) -> Config:
    """Read, override and validate a YAML config; raises ConfigError with one line."""
    path = Path(path)
    try:
        text = path.read_text()
    except FileNotFoundError:
        raise ConfigError(f"{path}: no such config file") from None
    except OSError as exc:
        raise ConfigError(f"{path}: cannot read ({exc.strerror})") from None
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" (line {mark.line + 1}, column {mark.column + 1})" if mark else ""
        raise ConfigError(
            f"{path}: YAML syntax error{where}: {getattr(exc, 'problem', exc)}"
        ) from None
    if data is None:
        data = {}
    for item in overrides or []:
        key, value = _parse_override(item)
        if not isinstance(data, dict):
            break
        _set_dotted(data, key, value, f"--set {key}")
    return validate(data, str(path))


def dump_config(config: Config, path: Path) -> None:
    """Write the resolved config (every default filled in) as YAML."""
    path.write_text(yaml.safe_dump(config.model_dump(mode="json"), sort_keys=False))
