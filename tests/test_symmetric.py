"""Mirror symmetry: the snake's declared mirror signs are those of its dynamics, and the
mirror-symmetric policy and normalizer are exactly equivariant (agents/symmetric.py)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import torch

from agents.config import Config, ConfigError, load_config
from agents.symmetric import MirroredRunningMeanStd
from agents.training import build_model, make_vec_env
from envs.snake.env import SnakePathFollowingVecEnv

ROOT = Path(__file__).resolve().parents[1]

MODES = {
    "steering": {"action_mode": "gait"},
    "gait modulation": {
        "action_mode": "gait",
        "modulate_frequency": True,
        "modulate_amplitude": True,
        "commanded_speed_range": [0.05, 0.12],
    },
    "speed integral": {
        "action_mode": "gait",
        "modulate_frequency": True,
        "commanded_speed_range": [0.05, 0.12],
        "observation_fields": [
            "cross_track_error",
            "heading_error",
            "commanded_speed",
            "filtered_path_speed",
            "speed_error_integral",
        ],
    },
    "joint offsets": {"action_mode": "joint"},
    "integral": {
        "observation_fields": [
            "cross_track_error",
            "heading_error",
            "path_velocity",
            "previous_action",
            "cross_track_integral",
        ]
    },
}


@pytest.mark.parametrize("kwargs", MODES.values(), ids=MODES.keys())
def test_the_mirrored_snake_sees_the_mirrored_observation(kwargs):
    """Robot 1 starts as the mirror image of robot 0 (y, heading and current reflected, gait
    phase + pi) and gets the mirrored actions: for 40 steps its observation is the declared
    mirror of robot 0's and its reward the same. Were any declared sign wrong, or the
    physics not mirror symmetric, this would fail."""
    env = SnakePathFollowingVecEnv(2, **kwargs, current=(0.02, 0.03))
    obs_signs, action_signs = env.task.config.mirror_signs()
    env.seed(3)
    env.reset()
    sim = env.task.sim
    x, y = sim.position[0]
    sim.reset(0, heading=0.7, position=np.array([x, 1.2]), current=np.array([0.02, 0.03]))
    sim.reset(1, heading=-0.7, position=np.array([x, -1.2]), current=np.array([0.02, -0.03]))
    sim.phase[1] = math.pi
    env.task.commanded_speed[1] = env.task.commanded_speed[0]  # drawn per robot
    rng = np.random.default_rng(0)
    for _ in range(40):
        action = rng.uniform(-1, 1, size=len(action_signs))
        obs, reward, done, _ = env.step(np.stack([action, action * action_signs]))
        assert not done.any()
        np.testing.assert_allclose(obs[1], obs[0] * obs_signs, atol=1e-6)
        assert reward[1] == pytest.approx(reward[0], rel=1e-6, abs=1e-9)


def _mirror_config(env_kwargs=None, **algo) -> Config:
    raw = load_config(ROOT / "configs" / "snake_current_ppo.yaml").model_dump()
    raw["env"]["n_envs"] = 4
    raw["env"]["kwargs"].update(env_kwargs or {})
    ppo = algo.pop("ppo", {})
    raw["algo"].update(mirror_symmetric=True, net_arch=[16, 16], **algo)
    raw["algo"]["ppo"].update(n_steps=32, batch_size=64, **ppo)
    return Config.model_validate(raw)


def test_the_mirror_symmetric_policy_is_equivariant():
    """pi(M s) = A pi(s) for the mean action, the value is even, and the log-probability of
    the mirrored action in the mirrored state is the same: on random observations, for an
    untrained network (whose plain MLP would be far from symmetric)."""
    config = _mirror_config()
    venv = make_vec_env(config, seed=0)
    model = build_model(config, venv)
    venv.close()
    policy = model.policy
    obs_signs = policy.observation_signs
    action_signs = policy.action_signs
    obs = torch.randn(64, len(obs_signs))
    with torch.no_grad():
        mean = policy.get_distribution(obs).distribution.mean
        mirrored_mean = policy.get_distribution(obs * obs_signs).distribution.mean
        actions = torch.randn(64, len(action_signs))
        value, log_prob, _ = policy.evaluate_actions(obs, actions)
        value_m, log_prob_m, _ = policy.evaluate_actions(obs * obs_signs, actions * action_signs)
    torch.testing.assert_close(mirrored_mean, mean * action_signs)
    torch.testing.assert_close(value_m, value)
    torch.testing.assert_close(log_prob_m, log_prob)
    assert mean.abs().max() > 1e-3  # not trivially zero


def test_the_mirror_symmetric_gsde_noise_is_equivariant():
    """With gSDE, one draw of the exploration matrix gives in the mirrored state the mirrored
    noise (so also the mirrored std), the draws differ between robots and between draws, and
    the log-probability is that of the Gaussian with the std the noise has."""
    config = _mirror_config(MODES["gait modulation"], ppo={"use_sde": True})
    venv = make_vec_env(config, seed=0)
    model = build_model(config, venv)
    venv.close()
    policy = model.policy
    obs_signs, action_signs = policy.observation_signs, policy.action_signs
    assert (action_signs < 0).any() and (action_signs > 0).any()
    obs = torch.randn(4, len(obs_signs))
    with torch.no_grad():
        policy.reset_noise(4)
        direct = policy.get_distribution(obs)
        noise = direct.sample() - direct.distribution.mean
        std = direct.distribution.stddev
        image = policy.get_distribution(obs * obs_signs)
        mirrored_noise = image.sample() - image.distribution.mean
        torch.testing.assert_close(mirrored_noise, noise * action_signs)
        torch.testing.assert_close(image.distribution.stddev, std)
        assert (noise[0] - noise[1]).abs().max() > 1e-4  # one matrix per robot
        policy.reset_noise(4)
        redrawn = policy.get_distribution(obs)
        assert (redrawn.sample() - redrawn.distribution.mean - noise).abs().max() > 1e-4
        # 20,000 draws of the matrix for one state: the noise has the std the log-prob uses
        policy.reset_noise(20_000)
        many = policy.get_distribution(obs[:1].expand(20_000, -1))
        spread = (many.sample() - many.distribution.mean).std(dim=0)
    torch.testing.assert_close(spread, std[0], rtol=0.03, atol=0.0)


def test_mirrored_statistics_make_normalization_commute_with_the_mirror():
    """Fed one-sided observations, the mirrored running statistics still normalize the
    mirror image of an observation to the mirror image of its normalization."""
    signs = np.array([-1.0, 1.0, -1.0])
    rms = MirroredRunningMeanStd(signs)
    rng = np.random.default_rng(1)
    rms.update(rng.normal([2.0, 1.0, 0.5], [1.0, 0.3, 2.0], size=(500, 3)))
    assert rms.mean[[0, 2]] == pytest.approx([0.0, 0.0], abs=1e-12)
    obs = rng.normal(size=(10, 3))

    def normalize(x):
        return (x - rms.mean) / np.sqrt(rms.var + 1e-8)

    np.testing.assert_allclose(normalize(obs * signs), normalize(obs) * signs, atol=1e-12)


@pytest.mark.parametrize(
    "config, overrides, message",
    [
        (
            "snake_current_ppo",
            ["algo.name=sac"],
            "algo.mirror_symmetric: only for PPO",
        ),
        (
            "batoid_sensing_ppo",
            [],
            "algo.mirror_symmetric: BatoidWaypoint-v0 declares no mirror symmetry",
        ),
    ],
)
def test_a_mirror_the_run_cannot_have_is_one_clear_error(config, overrides, message):
    items = ["algo.mirror_symmetric=true", *overrides]
    with pytest.raises(ConfigError) as err:
        load_config(ROOT / "configs" / f"{config}.yaml", items)
    assert str(err.value).endswith(message)
