"""Gymnasium and stable-baselines3 shells around a *batched task*.

A batched task simulates B robots at once and has this small interface:

* ``num_envs``, ``observation_space`` and ``action_space`` (of one robot), ``render_mode``;
* ``reset(indices, seeds) -> observations`` (len(indices), obs_dim): new episodes for those
  robots, each seeded with its own seed (None: continue that robot's generator);
* ``step(actions) -> (observations, rewards, terminated, truncated, infos)`` for all B;
* ``render(index) -> RGB array``; ``close()``.

:class:`BatchedTaskEnv` is the single-robot ``gymnasium.Env`` (B = 1) and
:class:`BatchedTaskVecEnv` the native ``VecEnv`` that steps all B robots in one call of the
batched dynamics, with SB3's auto-reset semantics. Both envs of this project derive from them,
so the single env and the vector env cannot disagree.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any, Protocol

import gymnasium as gym
import numpy as np
from stable_baselines3.common.vec_env import VecEnv
from stable_baselines3.common.vec_env.base_vec_env import VecEnvIndices, VecEnvStepReturn

from envs.common.validation import config_from_kwargs


class BatchedTask(Protocol):
    num_envs: int
    observation_space: gym.spaces.Box
    action_space: gym.spaces.Box
    render_mode: str | None

    def reset(self, indices: np.ndarray, seeds: Sequence[int | None]) -> np.ndarray: ...

    def step(
        self, actions: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, list[dict]]: ...

    def render(self, index: int) -> np.ndarray: ...

    def close(self) -> None: ...


def check_render_mode(render_mode: str | None) -> None:
    if render_mode not in (None, "rgb_array"):
        raise ValueError(f"render_mode must be None or 'rgb_array' (got {render_mode!r})")


class BatchedTaskEnv(gym.Env):
    """A ``gymnasium.Env`` that runs a batched task with one robot.

    Subclasses name their argument dataclass (``config_cls``) and their
    task class (``task_cls(config, num_envs, render_mode)``).
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 10}
    config_cls: type
    task_cls: type

    def __init__(self, render_mode: str | None = None, **kwargs) -> None:
        check_render_mode(render_mode)
        self.config = config_from_kwargs(self.config_cls, type(self).__name__, kwargs)
        task = self.task_cls(self.config, 1, render_mode)
        self.task = task
        self.observation_space = task.observation_space
        self.action_space = task.action_space
        self.render_mode = task.render_mode
        self.metadata = {**self.metadata, "render_fps": round(1.0 / task.control_period)}

    @property
    def control_period(self) -> float:
        """Seconds of simulated time per ``step``."""
        return self.task.control_period

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        super().reset(seed=seed)
        obs = self.task.reset(np.array([0]), [seed])
        return obs[0], {}

    def step(self, action):
        action = np.asarray(action, dtype=np.float64).reshape(1, -1)
        obs, reward, terminated, truncated, infos = self.task.step(action)
        return obs[0], float(reward[0]), bool(terminated[0]), bool(truncated[0]), infos[0]

    def render(self):
        if self.render_mode != "rgb_array":
            gym.logger.warn("render() needs render_mode='rgb_array' at construction")
            return None
        return self.task.render(0)

    def close(self) -> None:
        self.task.close()


class BatchedTaskVecEnv(VecEnv):
    """An SB3 ``VecEnv`` whose B sub-environments are the B robots of one batched task.

    Same arguments as the single env (``config_cls``, ``task_cls``), plus ``num_envs``;
    episodes reset automatically (SB3 convention: ``info["terminal_observation"]``).
    """

    config_cls: type
    task_cls: type

    def __init__(self, num_envs: int, render_mode: str | None = None, **kwargs) -> None:
        if isinstance(num_envs, bool) or not isinstance(num_envs, int | np.integer) or num_envs < 1:
            raise ValueError(f"num_envs must be an integer >= 1 (got {num_envs!r})")
        check_render_mode(render_mode)
        self.config = config_from_kwargs(self.config_cls, type(self).__name__, kwargs)
        task = self.task_cls(self.config, num_envs, render_mode)
        self.task = task
        self.render_mode = task.render_mode
        self._actions: np.ndarray | None = None
        super().__init__(task.num_envs, task.observation_space, task.action_space)

    def reset(self):
        obs = self.task.reset(np.arange(self.num_envs), self._seeds)
        self._reset_seeds()
        self._reset_options()
        self.reset_infos = [{} for _ in range(self.num_envs)]
        return obs.astype(np.float32)

    def step_async(self, actions: np.ndarray) -> None:
        self._actions = np.asarray(actions, dtype=np.float64).reshape(self.num_envs, -1)

    def step_wait(self) -> VecEnvStepReturn:
        obs, rewards, terminated, truncated, infos = self.task.step(self._actions)
        dones = terminated | truncated
        done_idx = np.flatnonzero(dones)
        for i in done_idx:
            infos[i]["terminal_observation"] = obs[i].astype(np.float32)
            infos[i]["TimeLimit.truncated"] = bool(truncated[i] and not terminated[i])
        if len(done_idx):
            obs = obs.copy()
            obs[done_idx] = self.task.reset(done_idx, [None] * len(done_idx))
        return obs.astype(np.float32), rewards.astype(np.float32), dones, infos

    def close(self) -> None:
        self.task.close()

    @property
    def control_period(self) -> float:
        return self.task.control_period

    def get_images(self) -> Sequence[np.ndarray | None]:
        return [self.task.render(i) for i in range(self.num_envs)]

    # The sub-environments share one task object: attributes are the task's.
    def _indices(self, indices: VecEnvIndices) -> list[int]:
        if indices is None:
            return list(range(self.num_envs))
        return [indices] if isinstance(indices, int) else list(indices)

    def get_attr(self, attr_name: str, indices: VecEnvIndices = None) -> list[Any]:
        target = self if attr_name == "render_mode" else self.task
        return [getattr(target, attr_name) for _ in self._indices(indices)]

    def set_attr(self, attr_name: str, value: Any, indices: VecEnvIndices = None) -> None:
        setattr(self.task, attr_name, value)

    def env_method(
        self, method_name: str, *method_args, indices: VecEnvIndices = None, **method_kwargs
    ):
        method = getattr(self.task, method_name)
        return [method(*method_args, **method_kwargs) for _ in self._indices(indices)]

    def env_is_wrapped(
        self, wrapper_class: type[gym.Wrapper], indices: VecEnvIndices = None
    ) -> list[bool]:
        return [False for _ in self._indices(indices)]
