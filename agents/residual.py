"""Residual policies: the agent learns a correction to a paper controller's action.

With ``env.residual: <controller>`` in a config, the robot receives

    action = clip(base(observation) + residual_scale * agent(observation), -1, 1)

where ``base`` is the named paper controller of the env's robot (for the snake ``los`` or
``ilos``: it reads the raw observation, as it always does), with the paper's gains or those of a
gains file (``env.residual_gains``), and ``agent`` the network's output in [-1, 1]. An
untrained agent outputs about 0 (SB3 initializes the action layer with gain 0.01), so learning
starts from the paper controller and improves on it (residual policy learning: Silver et al.
2018, arXiv:1812.06298; Johannink et al., ICRA 2019). The authority is unchanged: one action in
the env's action space, clipped to its bounds. Training (:class:`ResidualVecEnv`), its periodic
evaluation and ``evaluate.py`` (:meth:`Residual.policy`) apply the same sum.
"""

from __future__ import annotations

from dataclasses import dataclass

import gymnasium as gym
import numpy as np
from stable_baselines3.common.vec_env import VecEnv, VecEnvWrapper

from agents.policy import Policy
from robots.base import PolicyFactory


def residual_action(base: np.ndarray, correction: np.ndarray, scale: float) -> np.ndarray:
    """The action the robot receives: the base action plus the scaled correction, clipped."""
    return np.clip(np.asarray(base) + scale * np.asarray(correction), -1.0, 1.0)


@dataclass(frozen=True)
class Residual:
    """A base controller (its name and factory) and the scale of the agent's correction.

    ``stateful``: the base carries state from step to step (integral LOS's integral); a batch of
    robots then resets it per robot as their episodes end (its policy's ``reset_rows``)."""

    controller: str
    make_base: PolicyFactory
    scale: float
    stateful: bool = False

    def policy(self, agent: Policy, env) -> Policy:
        """The evaluated policy: ``agent``'s corrections on this base controller, on ``env``."""
        return ResidualPolicy(agent, self.make_base(env), self.scale)

    def base_for(self, env_id: str, env_kwargs: dict) -> Policy:
        """The base controller for a batch of robots of ``env_id`` with ``env_kwargs``, built
        from one env of the same arguments (a controller reads an env's arguments and
        observation layout only; it acts on a batch of observations as on one)."""
        probe = gym.make(env_id, **env_kwargs)
        base = self.make_base(probe)
        probe.close()
        return base

    def wrap(self, venv: VecEnv, env_id: str, env_kwargs: dict) -> ResidualVecEnv:
        """Training envs whose actions are corrections (the base reads the raw observations,
        so this sits below VecNormalize)."""
        return ResidualVecEnv(venv, self.base_for(env_id, env_kwargs), self.scale, self.stateful)


class ResidualPolicy:
    """A :class:`agents.policy.Policy`: the agent's correction added to a base policy's action."""

    def __init__(self, agent: Policy, base: Policy, scale: float) -> None:
        self.agent, self.base, self.scale = agent, base, scale

    def reset(self) -> None:
        self.agent.reset()
        self.base.reset()

    def act(self, observation: np.ndarray) -> np.ndarray:
        return residual_action(self.base.act(observation), self.agent.act(observation), self.scale)


class ResidualVecEnv(VecEnvWrapper):
    """A VecEnv whose actions are corrections to ``base``'s actions on the latest observations.

    A ``stateful`` base (integral LOS) forgets the state of each robot whose episode ended
    (``reset_rows``), as the vector env starts that robot's next episode.
    """

    def __init__(self, venv: VecEnv, base: Policy, scale: float, stateful: bool = False) -> None:
        super().__init__(venv)
        self.base, self.scale, self.stateful = base, scale, stateful
        self._observation: np.ndarray | None = None

    def reset(self):
        self._observation = self.venv.reset()
        self.base.reset()
        return self._observation

    def step_async(self, actions: np.ndarray) -> None:
        base = self.base.act(self._observation)
        self.venv.step_async(residual_action(base, actions, self.scale).astype(np.float32))

    def step_wait(self):
        observation, rewards, dones, infos = self.venv.step_wait()
        if self.stateful and dones.any():
            self.base.reset_rows(dones)
        self._observation = observation  # after a done: the next episode's first observation
        return observation, rewards, dones, infos
