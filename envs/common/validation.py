"""Checks shared by the env argument dataclasses: clear errors that name the argument."""

from __future__ import annotations

import math
from dataclasses import fields
from numbers import Real


def require_numbers(
    obj: object, names: tuple[str, ...], minimum: float, strict: bool, prefix: str = ""
) -> None:
    """Each named field of ``obj`` is a finite real > minimum (``strict``) or >= minimum;
    the error names ``prefix + name``."""
    for name in names:
        value = getattr(obj, name)
        ok = isinstance(value, Real) and not isinstance(value, bool) and math.isfinite(value)
        if not ok or (value <= minimum if strict else value < minimum):
            relation = ">" if strict else ">="
            raise ValueError(
                f"{prefix}{name} must be a number {relation} {minimum:g} (got {value!r})"
            )


def config_from_kwargs(config_cls: type, env_name: str, kwargs: dict):
    """``config_cls(**kwargs)``; unknown names fail with the list of valid ones."""
    valid = {f.name for f in fields(config_cls)}
    unknown = sorted(set(kwargs) - valid)
    if unknown:
        raise TypeError(f"unknown {env_name} argument(s) {unknown}; valid: {sorted(valid)}")
    return config_cls(**kwargs)
