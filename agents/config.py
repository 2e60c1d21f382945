"""The experiment configuration: one pydantic schema, validated once, with dotted overrides.

A config is a YAML file (see ``configs/*.yaml`` and the README's config reference) with the
sections ``experiment``, ``env``, ``algo``, ``train`` and, optionally, ``evolution``.
:func:`load_config` reads it, applies ``--set key.path=value`` overrides (values parsed as
YAML), and validates everything, env arguments included, so that a bad input fails before
anything runs with a :class:`ConfigError` naming the file or the key path.
"""

from __future__ import annotations

import dataclasses
import math
import re
from pathlib import Path
from typing import Any, Literal

import pydantic
import yaml
from pydantic import BaseModel, ConfigDict, Field, field_validator, model_validator

from agents.registry import ENV_SPECS
from agents.residual import Residual
from baselines.gains import check_gains, make_policy, read_gains


class ConfigError(Exception):
    """A bad config: the message is one line naming the file or the key path."""


class _Strict(BaseModel):
    # Every float must be finite: an inf or NaN hyperparameter only fails deep inside training.
    model_config = ConfigDict(extra="forbid", validate_assignment=True, allow_inf_nan=False)


PLAIN_NAME = re.compile(r"[A-Za-z0-9][A-Za-z0-9._-]*")
# The checkout or installed tree this package sits in: shipped files (tuned gains) are read from
# it when a relative path does not exist in the working directory.
REPOSITORY_ROOT = Path(__file__).resolve().parents[1]


class ExperimentConfig(_Strict):
    name: str = Field(description="run name: runs/<name>/<timestamp>/")
    seed: int = Field(
        0, ge=0, description="one seed; env, agent and evaluation seeds derive from it"
    )

    @field_validator("name")
    @classmethod
    def _plain_name(cls, value: str) -> str:
        """A folder name, so that the run stays under runs/ (and its reports under reports/)."""
        if not PLAIN_NAME.fullmatch(value) or ".." in value:
            raise ValueError(
                f"must be a plain name (letters, digits, '.', '_', '-'; no path separators, "
                f"no '..'), got {value!r}"
            )
        return value


class NormalizeConfig(_Strict):
    """VecNormalize (running mean/std) of observations and/or rewards."""

    observation: bool = False
    reward: bool = False
    clip_observation: float = Field(10.0, gt=0)
    clip_reward: float = Field(10.0, gt=0)


class EnvConfig(_Strict):
    id: str = Field(description="a registered env id, e.g. SnakePathFollowing-v0")
    kwargs: dict[str, Any] = Field(default_factory=dict, description="env constructor arguments")
    eval_kwargs: dict[str, Any] = Field(
        default_factory=dict,
        description="env arguments over kwargs with which the trained policy is evaluated "
        "(evaluate.py --run, python -m evaluation.results), not trained (nor evaluated during "
        "training): settings of the robot's own guidance that training need not see, e.g. the "
        "batoid's estimate_margin_sigmas; the baselines it is compared with keep kwargs",
    )
    train_kwargs: dict[str, Any] = Field(
        default_factory=dict,
        description="env arguments over kwargs for the training robots only (the rollouts, "
        "and the residual's base controller on them); every evaluation, during training or "
        "after it, and the baselines run on kwargs: a training distribution the task is not "
        "judged on, e.g. the batoid's estimate_margin_sigmas_range",
    )
    n_envs: int = Field(8, ge=1, le=4096, description="parallel robots / sub-environments")
    vectorization: Literal["native", "dummy", "subproc"] = Field(
        "native", description="native: one batched simulator for all robots"
    )
    normalize: NormalizeConfig = Field(default_factory=NormalizeConfig)
    residual: str | None = Field(
        None,
        description="a paper controller of the env's robot (e.g. los): the agent's action is "
        "a correction added to that controller's (agents/residual.py); None: the agent acts alone",
    )
    residual_scale: float = Field(
        0.5, gt=0, le=2, description="the agent's correction is residual_scale * its output"
    )
    residual_gains: str | None = Field(
        None,
        description="a gains file of the residual's controller (evaluate.py --gains format, "
        "e.g. baselines/tuned/current/ilos-tuned.json); a relative path is read from the working "
        "directory, else from the repository's root (shipped runs evaluate from anywhere); "
        "None: the paper's gains",
    )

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
        try:  # types via pydantic, then the dataclass's own checks (its __post_init__)
            pydantic.TypeAdapter(config_cls).validate_python(self.kwargs)
        except pydantic.ValidationError as exc:
            err = exc.errors()[0]
            loc = ".".join(str(p) for p in err["loc"])
            msg = err["msg"].removeprefix("Value error, ")
            if not loc:
                loc, msg = _leading_field(msg, names)
            raise ValueError(f"kwargs{'.' + loc if loc else ''}: {msg}") from None
        except TypeError as exc:  # raised by __post_init__ (pydantic wraps only ValueError)
            loc, msg = _leading_field(str(exc), names)
            raise ValueError(f"kwargs{'.' + loc if loc else ''}: {msg}") from None
        self.residual_base()  # residual errors
        for name in ("train_kwargs", "eval_kwargs"):
            if getattr(self, name):
                try:
                    self.kwargs_with(getattr(self, name))
                except ValueError as err:
                    raise ValueError(f"{name}.{str(err).removeprefix('kwargs.')}") from None
        return self

    @property
    def training_kwargs(self) -> dict[str, Any]:
        """The training robots' env arguments: :attr:`train_kwargs` over :attr:`kwargs`."""
        return {**self.kwargs, **self.train_kwargs}

    def kwargs_with(self, overrides: dict[str, Any]) -> dict[str, Any]:
        """The env arguments with ``overrides`` over them, validated as :attr:`kwargs` are;
        ValueError ("kwargs.<key>: ...") if they make a bad env."""
        merged = {**self.kwargs, **overrides}
        try:
            EnvConfig(id=self.id, kwargs=merged)
        except pydantic.ValidationError as exc:
            raise ValueError(exc.errors()[0]["msg"].removeprefix("Value error, ")) from None
        return merged

    def mirror_signs(self) -> tuple[list[float], list[float]]:
        """The signs of the env's observation and action in the mirror image of the state
        (``mirror_symmetric`` policies); ValueError if the env declares none."""
        task_config = ENV_SPECS[self.id].config_cls(**self.kwargs)
        if not hasattr(task_config, "mirror_signs"):
            raise ValueError(f"{self.id} declares no mirror symmetry")
        observation, action = task_config.mirror_signs()
        return observation.tolist(), action.tolist()

    def residual_base(self) -> Residual | None:
        """The base controller of a residual policy (None: the agent acts alone)."""
        if self.residual is None:
            return None
        robot = ENV_SPECS[self.id].robot
        baselines = {b.name: b for b in robot.baselines}
        if self.residual not in baselines:
            raise ValueError(
                f"residual: {self.residual!r} is not a controller of {self.id}; "
                f"choose one of {sorted(baselines)}"
            )
        base = baselines[self.residual]
        if self.residual_gains is None:
            return Residual(base.name, base.make_policy, self.residual_scale, base.stateful)
        path = Path(self.residual_gains)
        if not path.is_absolute() and not path.exists() and (REPOSITORY_ROOT / path).exists():
            path = REPOSITORY_ROOT / path
        try:
            controller, gains = read_gains(path)
        except ValueError as exc:
            raise ValueError(f"residual_gains: {exc}") from None
        if controller != self.residual:
            raise ValueError(
                f"residual_gains: {self.residual_gains} holds gains of {controller}, "
                f"not of the residual's {self.residual}"
            )
        try:
            check_gains(controller, gains, self.id, self.kwargs)
        except ValueError as exc:
            raise ValueError(f"residual_gains: {self.residual_gains}: {exc}") from None
        return Residual(
            f"{base.name} with the gains of {self.residual_gains}",
            lambda env: make_policy(controller, env, gains),
            self.residual_scale,
            base.stateful,
        )


def _leading_field(message: str, names: set[str]) -> tuple[str, str]:
    """Split an env-argument error that starts with the field's name ("alpha_deg must be ...",
    "params.n: ...") into that (dotted) name and the rest; ("", message) otherwise."""
    match = re.match(r"^([A-Za-z_]\w*(?:\.\w+)*):? (.*)$", message)
    if match and match.group(1).split(".")[0] in names:
        return match.group(1), match.group(2)
    return "", message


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
    log_std_init: float = Field(
        0.0,
        ge=-5,
        le=2,
        description="initial log standard deviation of the Gaussian policy (SB3's policy "
        "argument; 0 = std 1 in normalized action units, -1 = 0.37)",
    )
    use_sde: bool = Field(
        False,
        description="generalized state-dependent exploration: the noise is a function of the "
        "state, redrawn every sde_sample_freq steps, so exploratory actions change smoothly",
    )
    sde_sample_freq: int = Field(
        -1, ge=-1, description="steps between gSDE noise draws (-1: once per rollout)"
    )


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
    ent_coef: str | float = Field("auto", description="auto, auto_<initial value>, or > 0")

    @field_validator("ent_coef", mode="before")
    @classmethod
    def _entropy_coefficient(cls, value: Any) -> Any:
        """SB3's forms: ``auto``, ``auto_<initial value>`` (tuned), or a fixed finite value."""
        if value == "auto":
            return value
        tuned = isinstance(value, str) and value.startswith("auto_")
        raw = value.removeprefix("auto_") if tuned else value
        try:
            number = math.nan if isinstance(raw, bool) else float(raw)
        except (TypeError, ValueError):
            number = math.nan
        if not (math.isfinite(number) and number > 0):
            raise ValueError(f"must be auto, auto_<number > 0> or a number > 0 (got {value!r})")
        return value if tuned else number


class AlgoConfig(_Strict):
    name: Literal["ppo", "sac"]
    net_arch: list[int] = Field(default_factory=lambda: [64, 64], description="hidden layer sizes")
    ppo: PPOConfig = Field(default_factory=PPOConfig)
    sac: SACConfig = Field(default_factory=SACConfig)
    mirror_symmetric: bool = Field(
        False,
        description="PPO only: build the env's mirror symmetry (the state reflected about the "
        "path) into the policy, pi(M s) = A pi(s), by averaging the network over the state and "
        "its image (agents/symmetric.py); the env must declare its mirror signs",
    )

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
    torch_threads: int = Field(
        1, ge=1, description="torch intra-op threads (1 suits small MLPs and parallel workers)"
    )
    log_interval: int = Field(1, ge=1, description="PPO: rollouts between logs; SAC: episodes")
    simulator_threads: int | None = Field(
        None,
        ge=1,
        description="threads of the batched snake simulator (numba); None: all cores. Set 1 "
        "when several trainings share the cores: oversubscribed parallel loops run several "
        "times slower than one thread each",
    )

    @field_validator("device")
    @classmethod
    def _device_present(cls, value: str) -> str:
        if value == "cuda":
            import torch  # only here: importing torch takes a while

            if not torch.cuda.is_available():
                raise ValueError("cuda was asked for, but no CUDA device is available")
        return value


class EvolutionConfig(_Strict):
    """Evolution strategies on the trained PPO actor's last layer, run once training has
    reached ``train.total_timesteps`` (agents/evolution.py;
    docs/tasks.md#evolution-strategies-on-the-wave-policy)."""

    generations: int = Field(40, ge=1, description="generations of the search")
    population: int = Field(
        32, ge=2, description="candidates per generation, in antithetic pairs (even)"
    )
    episodes: int = Field(12, ge=1, description="start seeds per generation, shared by all")
    sigma: float = Field(0.02, gt=0, description="std of the weight perturbation")
    learning_rate: float = Field(0.005, gt=0, description="Adam's step on the weights")
    layers: Literal["readout", "actor"] = Field(
        "readout",
        description="the weights searched: the actor's last layer on PPO's features "
        "(readout), or every layer of the actor (actor)",
    )
    fitness: Literal["mean_return", "episode_ranks"] = Field(
        "mean_return",
        description="what ranks the candidates: their mean return over the episodes, or "
        "their mean rank within each episode (every start seed weighs the same, whatever "
        "its return's scale)",
    )
    env: dict[str, Any] = Field(
        default_factory=dict,
        description="env arguments of the search's episodes, over env.kwargs "
        "(e.g. start_offset_range: [0.0, 0.1])",
    )

    @field_validator("population")
    @classmethod
    def _even(cls, value: int) -> int:
        if value % 2:
            raise ValueError(f"must be even (antithetic pairs), got {value}")
        return value


class Config(_Strict):
    experiment: ExperimentConfig
    env: EnvConfig
    algo: AlgoConfig
    train: TrainConfig
    evolution: EvolutionConfig | None = Field(
        None, description="None: the PPO (or SAC) policy is the result"
    )

    @model_validator(mode="after")
    def _check_scenarios(self) -> Config:
        spec = ENV_SPECS[self.env.id]
        for name in self.train.eval_scenarios or []:
            if name not in spec.scenarios:
                raise ValueError(
                    f"train.eval_scenarios: unknown scenario {name!r}; "
                    f"choose from {sorted(spec.scenarios)}"
                )
        ppo = self.algo.ppo
        if self.evolution is not None:
            if self.algo.name != "ppo":
                raise ValueError("evolution: only for PPO")
            try:
                self.env.kwargs_with(self.evolution.env)
            except ValueError as err:
                raise ValueError(f"evolution.env.{str(err).removeprefix('kwargs.')}") from None
        if self.algo.mirror_symmetric:
            if self.algo.name != "ppo":
                raise ValueError("algo.mirror_symmetric: only for PPO")
            try:
                self.env.mirror_signs()
            except ValueError as err:
                raise ValueError(f"algo.mirror_symmetric: {err}") from None
        if self.algo.name == "ppo" and ppo.batch_size > ppo.n_steps * self.env.n_envs:
            raise ValueError(
                f"algo.ppo.batch_size: must not exceed algo.ppo.n_steps * env.n_envs "
                f"({ppo.n_steps} * {self.env.n_envs})"
            )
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


def parse_override(item: str, option: str = "--set") -> tuple[str, Any]:
    """``key.path=value`` as (key, value parsed as YAML); ConfigError naming ``option``."""
    if "=" not in item:
        raise ConfigError(f"{option} {item!r}: expected key.path=value")
    key, raw = item.split("=", 1)
    if not key or any(not part for part in key.split(".")):
        raise ConfigError(f"{option} {item!r}: empty key")
    try:
        return key, yaml.safe_load(raw) if raw else ""
    except yaml.YAMLError as exc:
        raise ConfigError(f"{option} {key}: value is not valid YAML ({exc.problem})") from None


ENV_ARGUMENTS = ("kwargs", "train_kwargs", "eval_kwargs")  # the env sections of env arguments


def _format_error(exc: pydantic.ValidationError, source: str, overridden: list[str]) -> str:
    """One line: the key path and what is wrong, blamed on the ``--set`` that wrote the key
    (if one did), else on the config file."""
    err = exc.errors()[0]
    loc = ".".join(str(p) for p in err["loc"])
    msg = err["msg"].removeprefix("Value error, ")
    named = re.match(r"^([A-Za-z_][\w.]*): (.*)$", msg)
    if named and named.group(1).split(".")[0] in ENV_ARGUMENTS:  # into env.<...>
        loc, msg = f"{loc}.{named.group(1)}", named.group(2)
    elif named and not loc:  # a cross-section check of Config names its key first
        loc, msg = named.groups()
    if err["type"] == "extra_forbidden":
        msg = "unknown key"
    elif err["type"] == "missing":
        msg = "missing required key"
    elif err["type"] != "value_error" and isinstance(err.get("input"), (int, float, str)):
        msg = f"{msg} (got {err['input']!r})"
    for key in reversed(overridden):  # the last --set of a key wins, so it is to blame
        if loc == key:
            return f"--set {key}: {msg}"
        if loc.startswith(key + ".") or key.startswith(loc + "."):
            return f"--set {key}: {loc}: {msg}"
    return f"{source}: {loc}: {msg}" if loc else f"{source}: {msg}"


def validate(data: Any, source: str, overridden: list[str] | None = None) -> Config:
    if not isinstance(data, dict):
        raise ConfigError(f"{source}: the config must be a mapping of sections")
    try:
        return Config.model_validate(data)
    except pydantic.ValidationError as exc:
        raise ConfigError(_format_error(exc, source, overridden or [])) from None


def load_config(path: str | Path, overrides: list[str] | None = None) -> Config:
    """Read, override and validate a YAML config; raises ConfigError with one line."""
    path = Path(path)
    try:
        text = path.read_text()
    except FileNotFoundError:
        raise ConfigError(f"{path}: no such config file") from None
    except IsADirectoryError:
        raise ConfigError(f"{path}: is a folder, not a config file") from None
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
    overridden = []
    for item in overrides or []:
        key, value = parse_override(item)
        if not isinstance(data, dict):
            break
        _set_dotted(data, key, value, f"--set {key}")
        overridden.append(key)
    return validate(data, str(path), overridden)


def dump_config(config: Config, path: Path) -> None:
    """Write the resolved config (every default filled in) as YAML, atomically."""
    tmp = path.with_name(f".{path.name}.tmp")
    tmp.write_text(yaml.safe_dump(config.model_dump(mode="json"), sort_keys=False))
    tmp.replace(path)


# What ``train.py --resume --set ...`` may change: the schedule of the rest of the run, the
# device, and the learning rate (set on the loaded model). Everything else shapes the
# checkpoint (networks, normalization, replay buffer, env, seed) and is refused.
RESUME_APPLIES = ("train.", "algo.ppo.learning_rate", "algo.sac.learning_rate")


def _leaves(data: Any, prefix: str = "") -> dict[str, Any]:
    if isinstance(data, dict) and data:
        out = {}
        for key, value in data.items():
            out.update(_leaves(value, f"{prefix}{key}."))
        return out
    return {prefix.removesuffix("."): data}


def _resume_applies(key: str) -> bool:
    return any((key + ".").startswith(p) or key.startswith(p) for p in RESUME_APPLIES)


def load_resumed_config(
    saved: Path, overrides: list[str] | None = None
) -> tuple[Config, dict[str, list[Any]]]:
    """The saved config of a run with the ``--set`` overrides of a resume, and the keys they
    change (``{key: [old, new]}``); ConfigError naming the first key a resume cannot apply."""
    for item in overrides or []:
        key, _ = parse_override(item)
        if not _resume_applies(key):
            raise ConfigError(_refusal(key, None))
    old_config, new_config = load_config(saved), load_config(saved, overrides)
    old = _leaves(old_config.model_dump(mode="json"))
    new = _leaves(new_config.model_dump(mode="json"))
    changes = {}
    for key in sorted(old.keys() | new.keys()):
        if old.get(key) != new.get(key):
            if not _resume_applies(key):
                raise ConfigError(_refusal(key, old.get(key)))
            changes[key] = [old.get(key), new.get(key)]
    return new_config, changes


def _refusal(key: str, old: Any) -> str:
    was = f"the run was trained with {old!r}" if old is not None else "the checkpoint fixes it"
    return (
        f"--set {key}: cannot be changed when resuming ({was}; a resume may change "
        f"train.* and the learning rate); start a new run instead"
    )
