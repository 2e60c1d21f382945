"""The declared structure of an observation vector: named fields, their slices and encodings.

Every env exposes its layout as ``env.observation_layout`` (single env, SB3 vector env and
Gymnasium vector env alike). Baselines, plots and users read observations through it instead
of by index::

    layout = env.unwrapped.observation_layout
    obs[..., layout["joint_angles"]]                 # the raw slice
    layout.value(obs, "cross_track_error")           # decoded to SI: [m]
    layout.value(obs, "heading_error")               # a (sin, cos) field decoded to [rad]

Encodings: ``"scaled"`` fields hold ``value / scale`` (order-one inputs); ``"sincos"`` fields
hold ``(sin, cos)`` of an angle (no jump at +-pi). Observations are clipped to the
observation space's bound, so a decoded scaled value is exact only inside ``bound * scale``.
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from dataclasses import dataclass

import numpy as np

ENCODINGS = ("scaled", "sincos")


@dataclass(frozen=True)
class ObservationField:
    """One named part of the observation vector."""

    name: str
    size: int  # number of entries (2 for a "sincos" angle)
    encoding: str = "scaled"
    scale: float = 1.0  # "scaled": entry = value / scale
    unit: str = "-"  # unit of the decoded value
    description: str = ""
    # The sign of each entry in the mirror image of the state (the robot and everything
    # around it reflected about the path), for mirror-symmetric policies
    # (agents/symmetric.py); None: the field declares none.
    mirror: tuple[int, ...] | None = None

    def __post_init__(self) -> None:
        if self.encoding not in ENCODINGS:
            raise ValueError(f"encoding must be one of {ENCODINGS} (got {self.encoding!r})")
        if self.size < 1 or (self.encoding == "sincos" and self.size != 2):
            raise ValueError(f"field {self.name!r}: bad size {self.size} for {self.encoding}")
        if self.mirror is not None and (
            len(self.mirror) != self.size or any(m not in (-1, 1) for m in self.mirror)
        ):
            raise ValueError(f"field {self.name!r}: mirror must be {self.size} signs (+-1)")


class ObservationLayout:
    """Ordered, named fields of an observation vector; ``layout[name]`` is the field's slice."""

    def __init__(self, fields: Sequence[ObservationField]) -> None:
        self.fields = tuple(fields)
        self.slices: dict[str, slice] = {}
        start = 0
        for f in self.fields:
            if f.name in self.slices:
                raise ValueError(f"duplicate observation field {f.name!r}")
            self.slices[f.name] = slice(start, start + f.size)
            start += f.size
        self.size = start
        self._by_name = {f.name: f for f in self.fields}

    def __getitem__(self, name: str) -> slice:
        try:
            return self.slices[name]
        except KeyError:
            raise KeyError(f"no observation field {name!r}; fields: {list(self.slices)}") from None

    def __contains__(self, name: object) -> bool:
        return name in self.slices

    def __iter__(self) -> Iterator[ObservationField]:
        return iter(self.fields)

    def __len__(self) -> int:
        return self.size

    def field(self, name: str) -> ObservationField:
        self[name]  # the clear KeyError
        return self._by_name[name]

    def select(self, names: Sequence[str]) -> tuple[ObservationLayout, np.ndarray]:
        """The layout of only the fields ``names`` (kept in this layout's order) and the
        column indices that cut such an observation out of a full one."""
        unknown = [n for n in names if n not in self.slices]
        if unknown or not names or len(set(names)) != len(names):
            what = f"unknown field(s) {unknown}" if unknown else "a non-empty list without repeats"
            raise ValueError(f"{what}; fields: {list(self.slices)}")
        kept = [f for f in self.fields if f.name in names]
        columns = np.concatenate([np.arange(self[f.name].start, self[f.name].stop) for f in kept])
        return ObservationLayout(kept), columns

    def mirror_signs(self) -> np.ndarray:
        """The sign of every entry in the mirrored state (``ObservationField.mirror``);
        ValueError naming the fields that declare none."""
        undeclared = [f.name for f in self.fields if f.mirror is None]
        if undeclared:
            raise ValueError(f"observation field(s) {undeclared} declare no mirror image")
        return np.concatenate([np.asarray(f.mirror, dtype=float) for f in self.fields])

    def value(self, observation: np.ndarray, name: str) -> np.ndarray:
        """Field ``name`` of observations (..., size) decoded to its unit: ``scaled`` fields
        (..., k) times their scale, ``sincos`` fields as the angle (...,) [rad]."""
        f = self.field(name)
        raw = np.asarray(observation, dtype=float)[..., self[name]]
        if f.encoding == "sincos":
            return np.arctan2(raw[..., 0], raw[..., 1])
        return raw * f.scale

    def encode(self, values: dict[str, np.ndarray], out: np.ndarray, bound: float) -> np.ndarray:
        """Fill ``out`` (B, size) from decoded ``values`` (name -> (B,) or (B, k) in the
        field's unit), the inverse of :meth:`value`, clipped to +-``bound``; returns ``out``."""
        for f in self.fields:
            s = self.slices[f.name]
            v = values[f.name]
            if f.encoding == "sincos":
                out[:, s.start] = np.sin(v)
                out[:, s.start + 1] = np.cos(v)
            else:
                v = np.reshape(v, (len(out), f.size))
                out[:, s] = v if f.scale == 1 else v / f.scale
        return np.clip(out, -bound, bound, out=out)

    def table(self) -> str:
        """The layout as a Markdown table (index, name, encoding, unit, description)."""
        rows = ["| index | name | encoding | unit | description |", "|---|---|---|---|---|"]
        for f in self.fields:
            s = self[f.name]
            index = str(s.start) if f.size == 1 else f"{s.start}..{s.stop - 1}"
            enc = f"/ {f.scale:g}" if f.encoding == "scaled" and f.scale != 1 else f.encoding
            rows.append(f"| {index} | {f.name} | {enc} | {f.unit} | {f.description} |")
        return "\n".join(rows)

    def __repr__(self) -> str:
        items = ", ".join(f"{n}={s.start}:{s.stop}" for n, s in self.slices.items())
        return f"ObservationLayout({items})"
