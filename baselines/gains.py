"""The tunable gains of the papers' controllers, by name, and the policy a set of gains makes.

A gains study (``sweep.py --kind gains``) searches these names (its search-space file's
``parameters``) and ``evaluate.py --gains FILE`` runs a controller with the gains it found;
gains left out keep the controller's defaults. Every range of a study is checked up front by
building the policy with both ends on the study's env, so a value the controller refuses (e.g.
a saturation beyond the env's actuator limit) is a one-line error before anything runs.

Gains (the table with units is in ``docs/sweeps.md``):

* los, ilos: ``look_ahead_distance`` [m] (Delta of RAM (18)), ``heading_gain`` (k_theta of
  RAM (19)), ``max_joint_offset_deg`` (phi_0,max, the saturation of RAM (19), at most the env's
  actuator limit ``phi0_max_deg``); ilos also ``integral_gain`` (sigma of integral LOS);
* lqr (``baselines/lqr.py``, ``LQRConfig``): ``design_speed`` [m/s] (v0 of the
  linearization); the Bryson weights of Q ``speed_deviation`` [m/s], ``cross_track_deviation``
  [m], ``cross_track_rate_deviation`` [m/s], ``heading_deviation`` [rad],
  ``yaw_rate_deviation`` [rad/s]; of R ``force_deviation`` [N]; ``max_force`` [N] per fin
  (also capped by the env and the thrust map); ``max_heading_command_deg`` (limit of the
  cross-track action, as a heading).
"""

from __future__ import annotations

import dataclasses
import json
import math
from pathlib import Path
from typing import Any

import gymnasium as gym

from baselines.los import LOSPolicy
from baselines.lqr import LQRConfig, LQRPolicy

_STATE_DEVIATIONS = (
    "speed_deviation",
    "cross_track_deviation",
    "cross_track_rate_deviation",
    "heading_deviation",
    "yaw_rate_deviation",
)
_LOS = ("look_ahead_distance", "heading_gain", "max_joint_offset_deg")
_LQR = (
    "design_speed",
    *_STATE_DEVIATIONS,
    "force_deviation",
    "max_force",
    "max_heading_command_deg",
)

# controller -> its tunable gains (the table above)
GAINS: dict[str, tuple[str, ...]] = {"los": _LOS, "ilos": (*_LOS, "integral_gain"), "lqr": _LQR}


def _los(env, gains: dict[str, float], integral: bool) -> LOSPolicy:
    kwargs = dict(gains)
    if "max_joint_offset_deg" in kwargs:
        kwargs["max_joint_offset"] = math.radians(kwargs.pop("max_joint_offset_deg"))
    return LOSPolicy(env, integral=integral, **kwargs)


def _lqr(env, gains: dict[str, float]) -> LQRPolicy:
    default = LQRConfig()
    deviations = tuple(
        gains.get(n, d) for n, d in zip(_STATE_DEVIATIONS, default.state_deviation, strict=True)
    )
    changes: dict[str, Any] = {"state_deviation": deviations}
    for name in ("design_speed", "force_deviation", "max_force"):
        if name in gains:
            changes[name] = gains[name]
    if "max_heading_command_deg" in gains:
        changes["max_heading_command"] = math.radians(gains["max_heading_command_deg"])
    return LQRPolicy(env, dataclasses.replace(default, **changes))


def read_gains(path: Path) -> tuple[str, dict[str, float]]:
    """The controller and gains of a gains file; ValueError starting with ``path`` if the file
    is not one.

    The file (``sweep.py --kind gains`` writes it as ``gains.json``, ``docs/controllers.md``)
    is a JSON object with ``controller`` (a paper controller's name) and ``gains`` (gain name
    -> number, :data:`GAINS`; gains left out keep their defaults); other keys (``study``,
    ``objective``, ``budget``, ...) say how they were found and are not read here.
    """
    try:
        document = json.loads(Path(path).read_text())
    except FileNotFoundError:
        raise ValueError(f"{path}: no such file") from None
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise ValueError(f"{path}: not a JSON file ({exc})") from None
    if not isinstance(document, dict) or not {"controller", "gains"} <= set(document):
        raise ValueError(f"{path}: expected an object with controller and gains")
    name, gains = document["controller"], document["gains"]
    if not isinstance(name, str) or name not in GAINS:
        raise ValueError(
            f"{path}: controller {name!r} has no tunable gains; choose one of {sorted(GAINS)}"
        )
    if not isinstance(gains, dict) or not all(
        isinstance(v, int | float) and not isinstance(v, bool) and math.isfinite(v)
        for v in gains.values()
    ):
        raise ValueError(f"{path}: gains must map gain names to finite numbers")
    return name, gains


def make_policy(controller: str, env, gains: dict[str, float]) -> LOSPolicy | LQRPolicy:
    """The paper controller ``controller`` on ``env`` with ``gains`` (names of :data:`GAINS`);
    gains not given keep the controller's defaults.

    Raises ValueError when a gain is unknown or the controller refuses its value.
    """
    unknown = sorted(set(gains) - set(GAINS[controller]))
    if unknown:
        raise ValueError(
            f"{unknown[0]!r} is not a gain of {controller}; choose from {sorted(GAINS[controller])}"
        )
    if controller == "lqr":
        return _lqr(env, gains)
    return _los(env, gains, integral=controller == "ilos")


def check_gains(controller: str, gains: dict[str, float], env_id: str, env_kwargs=None) -> None:
    """Build ``controller`` with ``gains`` once on a probe env ``env_id(**env_kwargs)``, so
    that an unknown gain or a value the controller refuses there is a ValueError up front."""
    probe = gym.make(env_id, **(env_kwargs or {}))
    try:
        make_policy(controller, probe, gains)
    finally:
        probe.close()


def policy_gains(controller: str, policy: LOSPolicy | LQRPolicy) -> dict[str, float]:
    """The gains a policy made by :func:`make_policy` runs with (names of :data:`GAINS`)."""
    if controller == "lqr":
        c = policy.config
        return {
            "design_speed": c.design_speed,
            **dict(zip(_STATE_DEVIATIONS, c.state_deviation, strict=True)),
            "force_deviation": c.force_deviation,
            "max_force": c.max_force,
            "max_heading_command_deg": math.degrees(c.max_heading_command),
        }
    gains = {
        "look_ahead_distance": policy.look_ahead_distance,
        "heading_gain": policy.heading_gain,
        "max_joint_offset_deg": math.degrees(policy.max_joint_offset),
    }
    if controller == "ilos":
        gains["integral_gain"] = policy.integral_gain
    return gains
