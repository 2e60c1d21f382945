"""One definition per metric: env infos, training's TensorBoard values and the report agree."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from stable_baselines3 import PPO
from stable_baselines3.common.logger import KVWriter, Logger
from stable_baselines3.common.vec_env import DummyVecEnv

from agents.callbacks import EvaluationCallback, TaskMetricsCallback
from agents.rollout import rollout
from agents.stopping import StopRequest
from envs.common.episodes import EpisodeStats
from envs.common.metrics import (
    METRICS,
    RATE_NAMES,
    aggregate,
    scalar_means,
    series_convergence_time,
)
from evaluation.controllers import paper_controller
from evaluation.report import metrics_document
from evaluation.runner import run_suite
from evaluation.statistics import compare_paired
from robots import robot_for_env
from robots.base import Scenario

BATOID = "BatoidWaypoint-v0"
SEED = 123


class Capture(KVWriter):
    """An SB3 logger output that keeps every dumped value."""

    def __init__(self) -> None:
        self.values: dict[str, float] = {}

    def write(self, key_values, key_excluded, step=0) -> None:
        self.values.update(key_values)


def _logger() -> tuple[Logger, Capture]:
    capture = Capture()
    return Logger(folder=None, output_formats=[capture]), capture


def test_env_info_tensorboard_and_report_agree_on_one_episode(tmp_path):
    """The batoid's LQR on the ``line`` course, one seed: the env's episode metrics, the
    values training logs (``task/`` from the env infos, ``baseline/`` from its periodic
    evaluation) and the report's per-episode values are the same numbers. The batoid's band
    is 0.25 m: the report takes the env's band, not a constant of its own."""
    robot = robot_for_env(BATOID)
    kwargs = robot.scenario_kwargs("line")

    env = gym.make(BATOID, **kwargs)
    episode = rollout(env, paper_controller("lqr").make_policy(env), seed=SEED)
    env.close()
    env_metrics = episode.env_metrics
    assert env_metrics["convergence_time_s"] is not None  # a real convergence to compare

    # Training: the env-info callback, fed this episode's last info.
    task = TaskMetricsCallback()
    logger, task_values = _logger()
    task.locals = {"infos": [{"episode_metrics": env_metrics}]}
    task.model = type("Model", (), {"logger": logger})()
    task._on_step()
    logger.dump(0)

    # Training: the periodic evaluation's baseline on the same scenario and seed.
    model = PPO(
        "MlpPolicy", DummyVecEnv([lambda: gym.make(BATOID, **kwargs)]), n_steps=16, batch_size=16
    )
    logger, eval_values = _logger()
    model.set_logger(logger)
    callback = EvaluationCallback(
        lambda name: gym.make(BATOID, **robot.scenario_kwargs(name)),
        ["line"],
        1,
        robot.paper_controller.make_policy,
        SEED,
        StopRequest(),  # never signalled
    )
    callback.init_callback(model)
    assert callback.on_step()

    # The report.
    scenario = Scenario("line", kwargs, seed=SEED)
    results = run_suite(BATOID, {}, [paper_controller("lqr")], (scenario,), 1, 0)
    doc = metrics_document(
        env_id=BATOID,
        suite="test",
        controllers=[paper_controller("lqr")],
        baseline=None,
        env_kwargs={},
        episodes=1,
        seed=0,
        max_seconds=None,
        results=results,
        plots={},
        videos={},
        command=[],
        created="now",
    )
    (report,) = doc["results"]["lqr"]["line"]["episodes"]
    assert doc["scenarios"][0]["convergence_band_m"] == 0.25

    for key, value in env_metrics.items():
        assert report[key] == value, key
        if value is not None:
            name = RATE_NAMES.get(key, key)
            assert task_values.values[f"task/{name}"] == float(value), key
            assert eval_values.values[f"baseline/{name}"] == float(value), key
    for key in ("steady_state_mean_abs_cross_track_m", "forward_velocity_m_s", "episode_return"):
        assert eval_values.values[f"baseline/{key}"] == report[key] == episode.metrics[key], key


def test_convergence_time_is_the_first_step_after_the_last_one_outside_the_band():
    """Start 1 m off, then 0.5, 0.05, 0.2, 0.05, 0.05 m with a 0.1 m band and 0.5 s steps:
    last outside after step 3, so converged at 2.0 s; a robot never outside converges at 0; one
    that ends outside, or diverges, does not converge."""
    series = np.array(  # rows: the start state, then after each of 5 steps
        [[1.0, 0.0, 0.0], [0.5, 0.0, 0.0], [0.05, 0.0, 0.0], [0.2, 0.0, 0.0], [0.05, 0.0, 0.3]]
        + [[0.05, 0.0, 0.3]]
    )
    stats = EpisodeStats(3, control_period=0.5, convergence_band=0.1)
    stats.reset(np.arange(3), np.zeros(3), series[0])
    for cross in series[1:]:
        stats.record(np.ones(3), cross)
    for j in range(3):  # the running and the sampled forms are one definition
        running = stats.metrics(j, energy=1.0, diverged=False)["convergence_time_s"]
        assert series_convergence_time(series[:, j], 0.1, 0.5) == running
    converged = stats.metrics(0, energy=1.0, diverged=False)
    assert converged["convergence_time_s"] == 2.0 and converged["converged"]
    assert converged["max_abs_cross_track_m"] == 1.0
    assert converged["mean_abs_cross_track_m"] == pytest.approx((0.5 + 0.05 + 0.2 + 0.1) / 5)
    assert converged["along_path_speed_m_s"] == pytest.approx(1.0 / 2.5)
    assert stats.metrics(1, energy=1.0, diverged=False)["convergence_time_s"] == 0.0
    assert stats.metrics(1, energy=1.0, diverged=True)["convergence_time_s"] is None
    outside = stats.metrics(2, energy=1.0, diverged=False)
    assert outside["convergence_time_s"] is None and not outside["converged"]
    assert set(converged) <= set(METRICS)


def test_one_aggregator_rates_means_and_missing_values():
    episodes = [
        {"converged": True, "convergence_time_s": 10.0, "energy_per_m_j": None},
        {"converged": False, "convergence_time_s": None, "energy_per_m_j": None},
        {"converged": True, "convergence_time_s": 20.0, "energy_per_m_j": None},
    ]
    summary = aggregate(episodes)
    assert summary["converged"] == {
        "mean": pytest.approx(2 / 3),
        "std": pytest.approx(0.4714, abs=1e-4),
        "n": 3,
    }
    assert summary["convergence_time_s"] == {"mean": 15.0, "std": 5.0, "n": 2}
    assert summary["energy_per_m_j"] == {"mean": None, "std": None, "n": 0}
    scalars = scalar_means(episodes)
    assert scalars == {
        "convergence_rate": pytest.approx(2 / 3),
        "convergence_time_s": 15.0,
        "success_rate": pytest.approx(2 / 3),
    }


def test_paired_verdict_respects_the_confidence_interval():
    rng = np.random.default_rng(0)
    baseline = list(rng.uniform(1.0, 2.0, 12))
    better = [b - 0.5 + 0.05 * rng.standard_normal() for b in baseline]  # lower is better
    noisy = [b + 0.3 * (-1) ** k for k, b in enumerate(baseline)]  # mean difference 0
    clear = compare_paired(better, baseline, "lower")
    assert clear["verdict"] == "better" and clear["probability_of_improvement"] == 1.0
    assert clear["difference_ci95"][1] < 0 and clear["n"] == 12
    assert compare_paired(better, baseline, "higher")["verdict"] == "worse"
    unclear = compare_paired(noisy, baseline, "lower")
    low, high = unclear["difference_ci95"]
    assert low < 0 < high and unclear["verdict"] == "no significant difference"
    same = compare_paired([0.0] * 6, [0.0] * 6, "lower")
    assert same["verdict"] == "no significant difference"
    assert same["probability_of_improvement"] == 0.5
    missing = compare_paired([1.0, None, 3.0], [2.0, 2.0, None], "lower")
    assert missing["n"] == 1 and missing["verdict"] is None  # one pair: no interval
    assert compare_paired([1.0], [2.0], "none") is None


def test_commanded_speed_metrics_only_with_a_command_and_from_the_steady_window():
    """speed_error_frac = (steady along-path speed - v*) / v*, with the steady window of the
    cross-track metrics (last half of a 40 s episode); steady J/m over the same samples."""
    from baselines.los import LOSPolicy

    kwargs = {"start_offset_range": (0.3, 0.3), "max_episode_seconds": 40.0}
    plain = gym.make("SnakePathFollowing-v0", **kwargs)
    episode = rollout(plain, LOSPolicy(plain), seed=1)
    assert "speed_error_frac" not in episode.metrics
    assert "steady_state_energy_per_m_j" not in episode.metrics

    env = gym.make("SnakePathFollowing-v0", commanded_speed=0.1, **kwargs)
    episode = rollout(env, LOSPolicy(env), seed=1)
    m = episode.metrics
    t, s, e = (episode.series[k] for k in ("time", "along_track", "energy"))
    i0 = np.flatnonzero(t >= t[-1] - 20.0)[0]
    speed = (s[-1] - s[i0]) / (t[-1] - t[i0])
    assert m["steady_state_along_path_speed_m_s"] == pytest.approx(speed)
    assert m["speed_error_frac"] == pytest.approx((speed - 0.1) / 0.1)
    assert m["steady_state_energy_per_m_j"] == pytest.approx((e[-1] - e[i0]) / (s[-1] - s[i0]))
    # LOS with the reference gait swims at ~0.13 m/s: 30 % too fast for 0.1 m/s.
    assert 0.2 < m["speed_error_frac"] < 0.45
    assert set(m) <= set(METRICS)
