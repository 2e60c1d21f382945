"""Evolution strategies on a policy's read-out (agents/evolution.py): the batched actor is the
policy, the gradient estimate climbs, and a search writes a run folder evaluate.py loads."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from stable_baselines3 import PPO
from stable_baselines3.common.vec_env import VecNormalize

from agents import evolution
from agents.config import EvolutionConfig
from agents.registry import ENV_SPECS
from evaluation.learned import load_run

GAIT_RUN = Path(__file__).resolve().parents[1] / "pretrained" / "snake_gait_ppo"
RESIDUAL_RUN = GAIT_RUN.parent / "snake_steer_residual_ppo"  # a correction to tuned LOS


def _states(venv, steps: int = 30) -> np.ndarray:
    """Raw observations of robots driven off their starts by random actions."""
    rng = np.random.default_rng(0)
    obs = venv.task.reset(np.arange(venv.num_envs), list(range(venv.num_envs)))
    for _ in range(steps):
        obs, *_ = venv.task.step(rng.uniform(-1, 1, (venv.num_envs, venv.action_space.shape[0])))
    return obs


@pytest.mark.parametrize("layers", ["readout", "actor"])
def test_searched_actor_is_the_mirror_symmetric_policy(layers):
    config, folder, _ = evolution._load_base(GAIT_RUN)
    venv = ENV_SPECS[config.env.id].native_vec_env(16, **config.env.kwargs)
    normalizer = VecNormalize.load(str(folder / "vecnormalize.pkl"), venv)
    normalizer.training = False
    model = PPO.load(folder / "model.zip", env=normalizer, device="cpu")
    actor = evolution.SearchedActor(model.policy, layers)
    obs = normalizer.normalize_obs(_states(venv))
    theta = actor.parameters()
    assert theta.size == (3 * 65 if layers == "readout" else 3 * 65 + 64 * 11 + 64 * 65)
    expected, _ = model.predict(obs, deterministic=True)
    np.testing.assert_allclose(
        actor.act(obs, actor.robot_layers(np.tile(theta, (16, 1)))), expected, atol=1e-6
    )
    # Robot 0 with other weights, the others unchanged: only robot 0's action moves.
    other = np.tile(theta, (16, 1))
    other[0] += 0.5
    moved = actor.act(obs, actor.robot_layers(other))
    assert np.abs(moved[0] - expected[0]).max() > 0.05
    np.testing.assert_allclose(moved[1:], expected[1:], atol=1e-6)


@pytest.mark.parametrize("layers", ["readout", "actor"])
def test_searched_actor_is_a_plain_policy(layers):
    venv = ENV_SPECS["SnakePathFollowing-v0"].native_vec_env(8)
    model = PPO("MlpPolicy", venv, n_steps=8, batch_size=8, seed=1, device="cpu")
    actor = evolution.SearchedActor(model.policy, layers)
    theta = np.random.default_rng(2).normal(0, 0.3, actor.parameters().size)
    actor.set_parameters(theta)
    np.testing.assert_allclose(actor.parameters(), theta, atol=1e-6)
    obs = _states(venv)
    expected, _ = model.predict(obs, deterministic=True)
    np.testing.assert_allclose(
        actor.act(obs, actor.robot_layers(np.tile(theta, (8, 1)))), expected, atol=1e-6
    )


def test_a_residual_search_swims_corrections_to_the_base():
    """On a residual run a zero read-out swims the base controller's episodes exactly, and the
    trained read-out's corrections change them."""
    config, folder, _ = evolution._load_base(RESIDUAL_RUN)
    kwargs = config.env.kwargs_with({"max_episode_seconds": 8.0})
    venv = ENV_SPECS[config.env.id].native_vec_env(4, **kwargs)
    normalizer = VecNormalize.load(str(folder / "vecnormalize.pkl"), venv)
    actor = evolution.SearchedActor(PPO.load(folder / "model.zip", device="cpu").policy)
    spec = config.env.residual_base()
    residual = (spec.base_for(config.env.id, kwargs), spec.scale)
    seeds = [11, 12, 13, 14]

    def returns_of(theta):
        thetas = np.tile(theta, (4, 1))
        return evolution.episode_returns(
            venv.task, normalizer.normalize_obs, actor, thetas, seeds, residual
        )[0]

    base, _ = residual
    base.reset()
    obs = venv.task.reset(np.arange(4), seeds)
    expected, running = np.zeros(4), np.ones(4, dtype=bool)
    while running.any():
        obs, rewards, terminated, truncated, _ = venv.task.step(base.act(obs).astype(np.float32))
        expected += np.where(running, rewards, 0.0)
        running &= ~(terminated | truncated)
    np.testing.assert_allclose(returns_of(np.zeros_like(actor.parameters())), expected)
    assert np.abs(returns_of(actor.parameters()) - expected).max() > 1.0


def test_episode_ranks_weigh_every_episode_the_same():
    """Candidate 0 wins one episode by far and loses two by little: it has the best mean
    return, and the worse mean rank."""
    returns = np.array([[100.0, -1.0, -1.0], [0.0, 0.0, 0.0], [-50.0, -2.0, -2.0]])
    assert np.argmax(returns.mean(axis=1)) == 0
    ranks = evolution.episode_ranks(returns)
    assert np.argmax(ranks) == 1
    np.testing.assert_allclose(ranks, [1 / 6, 1 / 3, -1 / 2])


def test_antithetic_gradient_climbs_a_quadratic():
    """Adam along the estimate reaches the maximum of -|theta - peak|^2 in 20 dimensions."""
    rng = np.random.default_rng(0)
    peak = rng.normal(0, 1, 20)
    theta = np.zeros(20)
    adam = evolution.Adam(20, learning_rate=0.05)
    for _ in range(300):
        noise = rng.standard_normal((16, 20))
        candidates = np.concatenate([theta + 0.1 * noise, theta - 0.1 * noise])
        returns = -((candidates - peak) ** 2).sum(axis=1)
        theta = theta + adam.step(evolution.antithetic_gradient(noise, returns, 0.1))
    assert np.linalg.norm(theta - peak) < 0.1 * np.linalg.norm(peak)


def test_evolve_writes_a_run_folder_that_evaluates(tmp_path):
    settings = EvolutionConfig(generations=2, population=4, episodes=2, sigma=0.05)
    out = tmp_path / "evolved"
    rows = []
    result = evolution.evolve(GAIT_RUN, out, settings, report=lambda row, n: rows.append(row))
    assert [row["generation"] for row in rows] == [0, 1]
    saved = json.loads((out / evolution.EVOLUTION_FILE).read_text())
    assert saved["settings"]["population"] == 4 and len(saved["history"]) == 2
    assert all(np.isfinite(row["return_of_theta"]) for row in result["history"])
    base = PPO.load(GAIT_RUN / "final" / "model.zip", device="cpu").policy.action_net
    new = PPO.load(out / "final" / "model.zip", device="cpu").policy.action_net
    assert not np.allclose(base.weight.detach().numpy(), new.weight.detach().numpy())
    assert load_run(out).env_kwargs == load_run(GAIT_RUN).env_kwargs


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["--population", "5"], "--population: must be even"),
        (["--sigma", "0"], "--sigma: Input should be greater than 0"),
        (["--generations", "0"], "--generations: Input should be greater than or equal to 1"),
        (["--fitness", "best"], "--fitness: Input should be 'mean_return' or 'episode_ranks'"),
        (["--env", "max_episode_seconds=1e9"], "max_episode_seconds"),
        (["--env", "no_such_argument=1"], "no_such_argument"),
        (["--run", str(GAIT_RUN.parent / "nothing_here")], "not a run folder"),
    ],
)
def test_bad_input_is_one_line(argv, message, tmp_path, capsys):
    args = ["--run", str(GAIT_RUN), "--out", str(tmp_path / "x"), *argv]
    assert evolution.main(args) == 2
    err = capsys.readouterr().err
    assert message in err and err.count("\n") == 1


def test_refuses_a_non_empty_output_folder(tmp_path):
    (tmp_path / "keep.txt").write_text("x")
    with pytest.raises(evolution.EvolutionError, match="exists and is not empty"):
        evolution.evolve(GAIT_RUN, tmp_path, EvolutionConfig(generations=1))
