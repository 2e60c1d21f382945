"""The policy protocol shared by trained agents and the papers' controllers.

A policy sees exactly what the agent sees (the env's observation) and acts through the env's
action space; that is what makes a side-by-side comparison fair (design.md, "Baselines are
policies"). Observations may come one at a time (obs_dim,) or batched (B, obs_dim).
"""

from __future__ import annotations

from typing import Protocol

import numpy as np


class Policy(Protocol):
    def reset(self) -> None:
        """Forget any internal state (call at the start of every episode)."""

    def act(self, observation: np.ndarray) -> np.ndarray:
        """Action(s) for the observation(s), in the env's normalized action space."""
