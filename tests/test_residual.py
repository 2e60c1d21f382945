"""Residual policies (agents/residual.py): the agent's output corrects a paper controller's."""

from __future__ import annotations

from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

import train
from agents.config import Config, load_config
from agents.residual import ResidualPolicy, residual_action
from agents.training import make_vec_env
from baselines.los import LOSPolicy
from baselines.lqr import LQRPolicy
from evaluation.learned import load_run

ROOT = Path(__file__).resolve().parents[1]
SMOKE = ROOT / "configs" / "smoke.yaml"


class Constant:
    """A policy that always sends ``value`` (the agent's side of a residual policy)."""

    def __init__(self, value: float) -> None:
        self.value = value

    def reset(self) -> None:
        pass

    def act(self, observation):
        obs = np.atleast_2d(observation)
        action = np.full((len(obs), 1), self.value)
        return action[0] if np.ndim(observation) == 1 else action


def _config(**env) -> Config:
    raw = load_config(SMOKE).model_dump()
    raw["env"].update(env)
    return Config.model_validate(raw)


def test_the_robot_receives_the_base_action_plus_the_scaled_correction_clipped():
    np.testing.assert_allclose(
        residual_action(np.array([[0.2], [0.9]]), np.array([[0.5], [0.5]]), 0.4), [[0.4], [1.0]]
    )
    env = gym.make("SnakePathFollowing-v0", scenario="lateral-toward-1.9")
    obs, _ = env.reset(seed=0)
    los = LOSPolicy(env)
    for correction in (0.0, -0.3):
        policy = ResidualPolicy(Constant(correction), LOSPolicy(env), 0.5)
        np.testing.assert_allclose(policy.act(obs), np.clip(los.act(obs) + 0.5 * correction, -1, 1))
    env.close()


def test_training_envs_step_the_base_controller_plus_the_agents_correction():
    """A zero correction swims exactly as LOS does; a constant one shifts phi_0 by scale * it."""
    config = _config(residual="los", residual_scale=0.5, normalize={"observation": False})
    venv = make_vec_env(config, seed=3)
    reference = make_vec_env(_config(normalize={"observation": False}), seed=3)
    los = LOSPolicy(gym.make("SnakePathFollowing-v0", **config.env.kwargs))
    obs, ref_obs = venv.reset(), reference.reset()
    for correction in (0.0, 0.0, 0.4, 0.4):
        ref_action = np.clip(los.act(ref_obs) + 0.5 * correction, -1, 1)
        obs, *_ = venv.step(np.full((venv.num_envs, 1), correction, dtype=np.float32))
        ref_obs, *_ = reference.step(ref_action.astype(np.float32))
        np.testing.assert_allclose(obs, ref_obs, rtol=1e-6, atol=1e-6)
    venv.close()
    reference.close()


def test_a_residual_base_must_be_a_controller_of_the_robot():
    with pytest.raises(ValueError, match="not a controller of SnakePathFollowing-v0"):
        _config(residual="lqr")


@pytest.mark.parametrize(
    ("gains", "match"),
    [
        ("missing.json", "residual_gains: missing.json: no such file"),
        ("baselines/tuned/steering/los-tuned.json", "holds gains of los, not of the residual"),
    ],
)
def test_residual_gains_must_be_a_gains_file_of_the_residuals_controller(gains, match):
    with pytest.raises(ValueError, match=match):
        _config(residual="ilos", residual_gains=gains)


def test_shipped_residual_gains_are_found_from_another_working_directory(tmp_path, monkeypatch):
    """A shipped run's relative gains path (baselines/tuned/...) is read from the repository
    when the working directory has no such file: pretrained residuals evaluate from anywhere."""
    monkeypatch.chdir(tmp_path)
    base = _config(
        residual="ilos", residual_gains="baselines/tuned/current/ilos-tuned.json"
    ).env.residual_base()
    assert "ilos-tuned.json" in base.controller
    with pytest.raises(ValueError, match="residual_gains: missing.json: no such file"):
        _config(residual="ilos", residual_gains="missing.json")


def test_integral_los_forgets_the_integral_of_the_rows_whose_episodes_ended():
    env = gym.make("SnakePathFollowing-v0", scenario="lateral-toward-1.9")
    obs, _ = env.reset(seed=0)
    batch = np.stack([obs, obs])
    ilos = LOSPolicy(env, integral=True)
    for _ in range(5):
        ilos.act(batch)
    winding = LOSPolicy(env, integral=True)
    for _ in range(5):
        winding.act(obs)
    ilos.reset_rows(np.array([True, False]))
    np.testing.assert_allclose(
        ilos.act(batch), [LOSPolicy(env, integral=True).act(obs), winding.act(obs)]
    )
    env.close()


def test_a_batch_on_integral_los_resets_each_robots_integral_as_its_episode_ends():
    """Episodes of 1 s (10 steps): the base's integrals wind up, then restart at 0 at the end."""
    config = _config(
        residual="ilos",
        residual_gains="baselines/tuned/current/ilos-tuned.json",
        kwargs={**load_config(SMOKE).env.kwargs, "max_episode_seconds": 1.0},
    )
    venv = make_vec_env(config, seed=3)
    base = venv.venv.base
    venv.reset()
    zero = np.zeros((venv.num_envs, 1), dtype=np.float32)
    for _ in range(9):
        _, _, dones, _ = venv.step(zero)
    assert not dones.any() and np.all(base.y_int != 0)
    _, _, dones, _ = venv.step(zero)
    assert dones.all() and np.all(base.y_int == 0)
    assert base.look_ahead_distance == pytest.approx(0.162, abs=1e-3)  # the file's gains
    venv.close()


@pytest.mark.parametrize(
    ("config", "sets", "base", "base_policy"),
    [
        (  # PPO on LOS, 2,048 steps
            SMOKE,
            [
                "env.residual=los",
                "train.total_timesteps=2048",
                "train.eval_interval=100000",
                "train.eval_scenarios=[lateral-parallel-0.89]",
            ],
            "los",
            LOSPolicy,
        ),
        (  # the shipped SAC config on LQR under sensing, a tiny budget
            ROOT / "configs" / "batoid_sensing_residual_sac.yaml",
            [
                "train.total_timesteps=256",
                "algo.sac.learning_starts=64",
                "algo.sac.batch_size=32",
                "algo.sac.buffer_size=1000",
                "train.checkpoint_interval=1000",
                "train.torch_threads=1",  # xdist runs two workers on the two cores
                "env.kwargs.max_episode_seconds=20.0",
                "train.eval_scenarios=[line]",
            ],
            "lqr",
            LQRPolicy,
        ),
    ],
    ids=["ppo-los", "sac-lqr-sensing"],
)
def test_a_residual_run_is_evaluated_with_its_base_controller(
    tmp_path, config, sets, base, base_policy
):
    """The trained run loads as its base controller plus the agent's correction."""
    run_dir = tmp_path / "run"
    args = ["--config", str(config), "--run-dir", str(run_dir), "--no-progress"]
    assert train.main([*args, *(a for s in sets for a in ("--set", s))]) == 0
    learned = load_run(run_dir)
    assert f"correcting {base}" in learned.controller.description
    env = gym.make(load_config(config).env.id, **learned.env_kwargs)
    obs, _ = env.reset(seed=1)
    policy = learned.controller.make_policy(env)
    assert isinstance(policy, ResidualPolicy)
    np.testing.assert_allclose(
        policy.act(obs), np.clip(base_policy(env).act(obs) + 0.5 * policy.agent.act(obs), -1, 1)
    )
    env.close()
