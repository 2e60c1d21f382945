"""Search spaces: a YAML or JSON file naming each parameter and its range.

    parameters:
      algo.ppo.learning_rate: {type: float, low: 1.0e-5, high: 1.0e-3, log: true}
      algo.ppo.n_epochs: {type: int, low: 2, high: 10}
      algo.net_arch: {type: categorical, choices: [[32, 32], [64, 64]]}
      algo.ppo.gamma: [0.98, 0.99, 0.995]          # a list is shorthand for categorical

For a hyperparameter study a name is a ``--set`` path of the config; for a gains study it is a
gain of the controller (:mod:`baselines.gains`). Types and keys: ``float``/``int`` take ``low``,
``high`` (low < high), optional ``log`` (low > 0) and ``step``; ``categorical`` takes
``choices``. Choices that are not plain scalars (lists such as ``net_arch``) are stored in the
study as their YAML text and turned back into values when a trial uses them.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import optuna
import yaml

from sweeps import SweepError

NUMBER_KEYS = {"type", "low", "high", "log", "step"}
CATEGORICAL_KEYS = {"type", "choices"}


def yaml_text(value: Any) -> str:
    """``value`` as one line of YAML (as a ``--set key=value`` override reads it back)."""
    return yaml.safe_dump(value, default_flow_style=True).removesuffix("\n...\n").strip()


def _is_scalar(value: Any) -> bool:
    return value is None or isinstance(value, bool | int | float | str)


@dataclass(frozen=True)
class Parameter:
    """One searched parameter: a float or int range, or a list of choices."""

    name: str
    type: str
    low: float | None = None
    high: float | None = None
    log: bool = False
    step: float | None = None
    choices: tuple[Any, ...] = ()

    def stored_choices(self) -> list[Any]:
        """The choices as the study stores them (scalars as they are, others as YAML text)."""
        return [c if _is_scalar(c) else yaml_text(thaw(c)) for c in self.choices]

    def suggest(self, trial: optuna.Trial) -> Any:
        """The trial's value of this parameter (sampled, or fixed by an enqueued trial)."""
        if self.type == "float":
            return trial.suggest_float(self.name, self.low, self.high, log=self.log, step=self.step)
        if self.type == "int":
            step = int(self.step or 1)
            return trial.suggest_int(
                self.name, int(self.low), int(self.high), step=step, log=self.log
            )
        stored = self.stored_choices()
        return thaw(self.choices[stored.index(trial.suggest_categorical(self.name, stored))])

    def extremes(self) -> list[Any]:
        """The values that bound the range (both ends, or every choice): checked up front."""
        if self.type == "categorical":
            return [thaw(c) for c in self.choices]
        cast = int if self.type == "int" else float
        return [cast(self.low), cast(self.high)]


def _parameter(name: str, spec: Any, source: str) -> Parameter:
    where = f"{source}: parameters.{name}"
    if isinstance(spec, list):
        spec = {"type": "categorical", "choices": spec}
    if not isinstance(spec, dict):
        raise SweepError(f"{where}: expected a mapping with 'type' (or a list of choices)")
    kind = spec.get("type")
    if kind == "categorical":
        unknown = set(spec) - CATEGORICAL_KEYS
        choices = spec.get("choices")
        if not isinstance(choices, list) or not choices:
            raise SweepError(f"{where}: 'choices' must be a non-empty list")
        if unknown:
            raise SweepError(f"{where}: unknown key {sorted(unknown)[0]!r}")
        return Parameter(name, kind, choices=tuple(_freeze(c) for c in choices))
    if kind not in ("float", "int"):
        raise SweepError(f"{where}: 'type' must be float, int or categorical (got {kind!r})")
    unknown = set(spec) - NUMBER_KEYS
    if unknown:
        raise SweepError(f"{where}: unknown key {sorted(unknown)[0]!r}")
    low, high, log, step = (
        spec.get("low"),
        spec.get("high"),
        spec.get("log", False),
        spec.get("step"),
    )
    for key, value in (("low", low), ("high", high)):
        if (
            isinstance(value, bool)
            or not isinstance(value, int | float)
            or not math.isfinite(value)
        ):
            raise SweepError(f"{where}: '{key}' must be a finite number (got {value!r})")
        if kind == "int" and not float(value).is_integer():
            raise SweepError(f"{where}: '{key}' must be an integer for type int (got {value!r})")
    if not low < high:
        raise SweepError(f"{where}: needs low < high (got low={low}, high={high})")
    if not isinstance(log, bool):
        raise SweepError(f"{where}: 'log' must be true or false")
    if log and low <= 0:
        raise SweepError(f"{where}: a log range needs low > 0 (got {low})")
    if step is not None and (
        isinstance(step, bool) or not isinstance(step, int | float) or step <= 0
    ):
        raise SweepError(f"{where}: 'step' must be a number > 0 (got {step!r})")
    if step is not None and log:
        raise SweepError(f"{where}: 'step' and 'log' cannot be combined")
    return Parameter(name, kind, float(low), float(high), log, step)


def _freeze(value: Any) -> Any:
    """Lists as tuples, so that choices compare and hash (thawed again by :func:`thaw`)."""
    return tuple(_freeze(v) for v in value) if isinstance(value, list) else value


def thaw(value: Any) -> Any:
    return [thaw(v) for v in value] if isinstance(value, tuple) else value


def load_space(path: Path) -> list[Parameter]:
    """The parameters of a search-space file; :class:`SweepError` (one line) if it is bad."""
    try:
        text = Path(path).read_text()
    except FileNotFoundError:
        raise SweepError(f"{path}: no such search-space file") from None
    except OSError as exc:
        raise SweepError(f"{path}: cannot read ({exc.strerror})") from None
    try:
        data = json.loads(text) if str(path).endswith(".json") else yaml.safe_load(text)
    except json.JSONDecodeError as exc:
        raise SweepError(f"{path}: JSON syntax error (line {exc.lineno}): {exc.msg}") from None
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" (line {mark.line + 1})" if mark else ""
        raise SweepError(
            f"{path}: YAML syntax error{where}: {getattr(exc, 'problem', exc)}"
        ) from None
    if not isinstance(data, dict) or set(data) != {"parameters"}:
        raise SweepError(f"{path}: expected one top-level key 'parameters' (a mapping)")
    params = data["parameters"]
    if not isinstance(params, dict) or not params:
        raise SweepError(f"{path}: 'parameters' must map at least one name to its range")
    return [_parameter(str(name), spec, str(path)) for name, spec in params.items()]


def space_to_data(space: list[Parameter]) -> dict[str, Any]:
    """The space as plain data (stored in the study definition)."""
    out = {}
    for p in space:
        if p.type == "categorical":
            out[p.name] = {"type": p.type, "choices": [thaw(c) for c in p.choices]}
        else:
            out[p.name] = {"type": p.type, "low": p.low, "high": p.high, "log": p.log}
            if p.step is not None:
                out[p.name]["step"] = p.step
    return out


def space_from_data(data: dict[str, Any]) -> list[Parameter]:
    return [_parameter(name, spec, "study definition") for name, spec in data.items()]
