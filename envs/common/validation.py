"""Checks shared by the env argument dataclasses: clear errors that start with the argument's name.

The training config layer prefixes ``env.kwargs.`` to these messages, so each one starts with
the field name (dotted for nested ones, e.g. ``params.n must be ...``).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import fields
from numbers import Real
from typing import Any


def _is_number(value: object) -> bool:
    return isinstance(value, Real) and not isinstance(value, bool)


def check_number(
    name: str,
    value: object,
    low: float | None = None,
    high: float | None = None,
    strict_low: bool = False,
    optional: bool = False,
) -> None:
    """``value`` is a finite real in [low, high] ((low, high] with ``strict_low``); None passes
    when ``optional``. The error starts with ``name``."""
    if optional and value is None:
        return
    lo = "" if low is None else f"{'>' if strict_low else '>='} {low:g}"
    hi = "" if high is None else f"<= {high:g}"
    rng = " and ".join(x for x in (lo, hi) if x)
    ok = _is_number(value) and math.isfinite(value)
    if ok and low is not None:
        ok = value > low if strict_low else value >= low
    if ok and high is not None:
        ok = value <= high
    if not ok:
        what = "a finite number" + (f" {rng}" if rng else "")
        raise ValueError(f"{name} must be {what} (got {value!r})")


def check_range(
    name: str,
    value: object,
    low: float | None = None,
    strict: bool = False,
    high: float | None = None,
) -> None:
    """``value`` is two finite numbers ``(lo, hi)`` with lo <= hi (lo < hi with ``strict``),
    both >= ``low`` (> with ``strict``, if ``low`` is given) and <= ``high`` (if given)."""
    ok = (
        isinstance(value, tuple | list)
        and len(value) == 2
        and all(_is_number(v) and math.isfinite(v) for v in value)
    )
    if ok:
        lo, hi = value
        ok = (
            (lo < hi if strict else lo <= hi)
            and (low is None or (lo > low if strict else lo >= low))
            and (high is None or hi <= high)
        )
    if not ok:
        bound = "" if low is None else f"{low:g} {'<' if strict else '<='} "
        relation = "<" if strict else "<="
        top = "" if high is None else f" <= {high:g}"
        raise ValueError(
            f"{name} must be two finite numbers with {bound}low {relation} high{top} "
            f"(got {value!r})"
        )


def require_numbers(
    obj: object, names: tuple[str, ...], minimum: float, strict: bool, prefix: str = ""
) -> None:
    """Each named field of ``obj`` is a finite real > minimum (``strict``) or >= minimum;
    the error names ``prefix + name``."""
    for name in names:
        check_number(prefix + name, getattr(obj, name), minimum, strict_low=strict)


def check_overrides(name: str, overrides: object, target: type, build) -> Any:
    """``build(**overrides)`` for the dataclass ``target``; errors start with ``name.field``.

    Unknown keys raise TypeError; invalid values the ValueError of ``target`` (whose message
    starts with ``Target.field``) re-worded to start with ``name.field``.
    """
    if not isinstance(overrides, Mapping):
        raise TypeError(f"{name} must be a mapping of {target.__name__} fields (got {overrides!r})")
    valid = sorted(f.name for f in fields(target))
    unknown = sorted(set(overrides) - set(valid))
    if unknown:
        raise TypeError(f"{name}.{unknown[0]} is not a {target.__name__} field; valid: {valid}")
    try:
        return build(**overrides)
    except ValueError as err:
        message = str(err)
        prefix = f"{target.__name__}."
        if message.startswith(prefix):
            message = f"{name}." + message[len(prefix) :]
        elif message.split(" ", 1)[0] in valid:  # a message that starts with the field name
            message = f"{name}.{message}"
        else:
            message = f"{name}: {message}"
        raise ValueError(message) from None


def config_from_kwargs(config_cls: type, env_name: str, kwargs: dict):
    """``config_cls(**kwargs)``; unknown names fail with the list of valid ones."""
    valid = {f.name for f in fields(config_cls)}
    unknown = sorted(set(kwargs) - valid)
    if unknown:
        raise TypeError(f"unknown {env_name} argument(s) {unknown}; valid: {sorted(valid)}")
    return config_cls(**kwargs)
