"""BatoidWaypoint-v0: API, robustness, seeding, episode ends, the fins' limits, vector env."""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env as gym_check_env
from stable_baselines3 import SAC
from stable_baselines3.common.env_checker import check_env as sb3_check_env

from envs.batoid.env import BatoidWaypointEnv, BatoidWaypointVecEnv

MODES = [{}, {"action_mode": "force"}, {"actuator_errors": True}, {"drag_form": "body"}]


@pytest.mark.parametrize("kwargs", MODES)
def test_gymnasium_and_sb3_checkers_pass(kwargs):
    gym_check_env(gym.make("BatoidWaypoint-v0", **kwargs).unwrapped)
    sb3_check_env(BatoidWaypointEnv(**kwargs))


def test_registered_and_exposes_control_period():
    env = gym.make("BatoidWaypoint-v0", control_period=0.5)
    assert env.unwrapped.control_period == 0.5
    env.reset(seed=0)
    _, _, _, _, info = env.step(env.action_space.sample())
    assert info["time"] == pytest.approx(0.5)


def test_200_random_episodes_stay_finite():
    """Random and bang-bang actions on random courses and starts (64 robots per batch, so the
    200 episodes include long ones): no exception, finite values inside the declared bounds,
    reward = sum of its terms except on a diverging step."""
    rng = np.random.default_rng(0)
    episodes = 0
    for k, kwargs in enumerate(MODES):
        venv = BatoidWaypointVecEnv(64, max_episode_seconds=60.0, **kwargs)
        venv.seed(100 * k)
        obs = venv.reset()
        space = venv.observation_space
        while episodes < 50 * (k + 1):
            action = rng.uniform(-1, 1, (venv.num_envs, *venv.action_space.shape))
            action[::2] = np.sign(action[::2])
            obs, reward, dones, infos = venv.step(action)
            assert np.all(np.isfinite(obs)) and np.all(np.isfinite(reward))
            assert all(space.contains(o.astype(np.float32)) for o in obs)
            for r, info in zip(reward, infos, strict=True):
                if not info["diverged"]:
                    assert r == pytest.approx(sum(info["reward_terms"].values()))
            for info in (info for info, done in zip(infos, dones, strict=True) if done):
                metrics = info["episode_metrics"]
                assert np.isfinite(metrics["mean_abs_cross_track_m"])
                episodes += 1
    assert episodes >= 200


def test_full_thrust_reaches_the_fins_top_speed_in_both_modes():
    """Both fins flat out for 120 s: ~0.21 m/s (docs/batoid.md#calibration) whether set as gaits or
    as forces (force requests beyond what the fins give at that speed are clipped by the thrust
    map)."""
    speeds = {}
    for mode, action in (("gait", [1.0, 0.0, 1.0, 0.0]), ("force", [1.0, 1.0])):
        env = BatoidWaypointEnv(
            action_mode=mode,
            waypoints=[[0, 0], [100, 0]],
            start_cross_track=0.0,
            start_heading_deg=0.0,
            max_episode_seconds=200.0,
        )
        env.reset(seed=0)
        for _ in range(480):
            _, _, terminated, _, info = env.step(np.array(action, dtype=np.float32))
            assert not terminated
        speeds[mode] = info["forward_velocity"]
        assert info["fin_frequencies"] == pytest.approx([1.4, 1.4])
    assert speeds["gait"] == pytest.approx(0.21, rel=0.02)
    assert speeds["force"] <= speeds["gait"] * 1.001


def test_progress_reward_adds_up_to_the_course_distance():
    env = BatoidWaypointEnv(course="line", start_cross_track=0.0, start_heading_deg=0.0)
    env.reset(seed=0)
    progress, done = 0.0, False
    action = np.array([1.0, 0.0, 1.0, 0.0], dtype=np.float32)
    while not done:
        _, _, terminated, truncated, info = env.step(action)
        progress += info["reward_terms"]["progress"]
        done = terminated or truncated
    assert info["completed"] and terminated and not truncated
    assert info["reward_terms"]["completion"] == env.config.completion_bonus
    metrics = info["episode_metrics"]
    assert metrics["completed"] and metrics["time_to_finish_s"] == pytest.approx(info["time"])
    # The course ends at the acceptance circle of the last waypoint (10 m - 0.5 m).
    assert progress / env.config.progress_weight == pytest.approx(9.5, abs=0.1)
    assert metrics["energy_j"] > 0 and metrics["energy_per_m_j"] > 0


def test_segment_switching_follows_the_course():
    env = BatoidWaypointEnv(course="square", start_cross_track=0.0, start_heading_deg=0.0)
    env.reset(seed=0)
    env.task.sim.state[0, [0, 2]] = (8.1, -0.3)  # past the normal line through (8, 0)
    _, _, _, _, info = env.step(np.full(4, -1.0, dtype=np.float32))
    assert info["segment"] == 1
    assert info["cross_track_error"] == pytest.approx(-0.1, abs=0.01)  # right of x = 8 upward
    assert info["heading_error"] == pytest.approx(-math.pi / 2, abs=0.01)


def test_leaving_the_corridor_terminates():
    env = BatoidWaypointEnv(course="line", start_cross_track=2.0, corridor_half_width=1.5)
    env.reset(seed=0)
    _, reward, terminated, truncated, info = env.step(np.zeros(4, dtype=np.float32))
    assert terminated and not truncated and info["left_corridor"] and not info["completed"]
    assert info["reward_terms"]["corridor"] == 0.0  # corridor_penalty is off by default
    penalized = BatoidWaypointEnv(
        course="line", start_cross_track=2.0, corridor_half_width=1.5, corridor_penalty=7.0
    )
    penalized.reset(seed=0)
    _, penalized_reward, *_, penalized_info = penalized.step(np.zeros(4, dtype=np.float32))
    assert penalized_info["left_corridor"] and penalized_info["reward_terms"]["corridor"] == -7.0
    assert penalized_reward == pytest.approx(reward - 7.0)


def test_the_corridor_penalty_applies_only_on_leaving():
    env = BatoidWaypointEnv(course="line", corridor_penalty=7.0)
    env.reset(seed=0)
    for _ in range(20):
        _, _, terminated, _, info = env.step(np.zeros(4, dtype=np.float32))
        assert not terminated and info["reward_terms"]["corridor"] == 0.0


def _lqr_square(**kwargs):
    """The LQR on the true state around the square (no actuator errors, no sensing): the
    reward terms and legs per step, and the episode metrics."""
    from baselines.lqr import LQRPolicy

    env = BatoidWaypointEnv(course="square", **kwargs)
    policy = LQRPolicy(env)
    obs, _ = env.reset(seed=0)
    rewards, terms, segments, positions = [], [], [], []
    while True:
        obs, reward, terminated, truncated, info = env.step(policy.act(obs))
        rewards.append(reward)
        terms.append(info["reward_terms"]["overshoot"])
        segments.append(info["segment"])
        positions.append(info["position"])
        if terminated or truncated:
            return env, np.array(rewards), np.array(terms), np.array(segments), info


def test_the_overshoot_term_prices_each_corner_till_the_robot_is_back_on_its_leg():
    """overshoot_weight w: -w * control_period * (distance from the corner's two legs) from
    the switch to a leg until the robot is back on it, on the true state; its largest value
    at each corner is the corner overshoot metric's. Off (0, the default): zero, and the
    rewards are otherwise the same."""
    weight = 3.0
    _, rewards_off, terms_off, _, _ = _lqr_square()
    env, rewards, terms, segments, info = _lqr_square(overshoot_weight=weight)
    assert np.all(terms_off == 0.0) and np.all(terms <= 0.0)
    np.testing.assert_allclose(rewards, rewards_off + terms, rtol=0, atol=1e-12)
    assert info["episode_metrics"]["completed"]
    distance = -terms / (weight * env.control_period)
    corners = []
    for leg in (1, 2, 3):
        on_leg = np.flatnonzero(segments == leg)
        priced = np.flatnonzero(distance[on_leg] > 0)
        assert priced.size > 0 and np.array_equal(priced, np.arange(priced.size))  # a prefix
        corners.append(distance[on_leg].max())
    assert np.all(distance[segments == 0] == 0.0)  # no corner before the first leg's end
    metrics = info["episode_metrics"]
    assert max(corners) == pytest.approx(metrics["max_corner_overshoot_m"], rel=1e-12)
    assert np.mean(corners) == pytest.approx(metrics["mean_corner_overshoot_m"], rel=1e-12)
    assert metrics["max_corner_overshoot_m"] > 0.5  # the LQR overshoots the square (test_lqr)


def test_divergence_terminates_with_flag_and_no_nan():
    env = BatoidWaypointEnv(course="line")
    obs, _ = env.reset(seed=0)
    env.task.sim.state[0, 1] = np.inf  # a runaway state, as a blown-up integration would give
    obs, reward, terminated, truncated, info = env.step(np.zeros(4, dtype=np.float32))
    assert terminated and info["diverged"] and reward == -env.config.divergence_penalty
    assert np.all(np.isfinite(obs)) and info["episode_metrics"]["diverged"]


def test_time_limit_truncates():
    env = BatoidWaypointEnv(max_episode_seconds=1.0, control_period=0.25)
    env.reset(seed=0)
    ends = [env.step(np.zeros(4, dtype=np.float32))[3] for _ in range(4)]
    assert ends == [False] * 3 + [True]


def test_seeding_draws_courses_and_starts_reproducibly():
    def rollout(seed):
        env = BatoidWaypointEnv(course="random", actuator_errors=True)
        obs, _ = env.reset(seed=seed)
        course = env.task.courses.course(0).copy()
        out = [obs] + [env.step(np.full(4, np.sin(k), dtype=np.float32))[0] for k in range(20)]
        return course, np.array(out)

    course, obs = rollout(5)
    np.testing.assert_array_equal(course, rollout(5)[0])
    np.testing.assert_array_equal(obs, rollout(5)[1])
    assert not np.array_equal(course, rollout(6)[0])


def test_named_course_start_state():
    env = BatoidWaypointEnv(course="zigzag", start_cross_track=1.0, start_heading_deg=45.0)
    obs, _ = env.reset(seed=0)
    leg = math.atan2(3.0, 5.0)
    assert obs[0] == pytest.approx(1.0)
    assert math.atan2(obs[1], obs[2]) == pytest.approx(math.radians(45.0))
    assert env.task.sim.state[0, 4] == pytest.approx(leg + math.radians(45.0))
    assert np.all(obs[11:] == -1.0)  # previous action: fins at rest


def test_vector_env_matches_single_envs():
    n, steps = 3, 15
    venv = BatoidWaypointVecEnv(n, course="random", action_mode="force")
    venv.seed(21)
    actions = np.random.default_rng(1).uniform(-1, 1, (steps, n, 2))
    vec_obs = [venv.reset()] + [venv.step(a)[0] for a in actions]
    vec_obs = np.array(vec_obs)
    for i in range(n):
        env = BatoidWaypointEnv(course="random", action_mode="force")
        obs = [env.reset(seed=21 + i)[0]]
        obs += [env.step(a[i].astype(np.float32))[0] for a in actions]
        np.testing.assert_allclose(vec_obs[:, i], np.array(obs), rtol=0, atol=1e-6)


def test_vector_env_auto_resets_and_trains_with_sac():
    venv = BatoidWaypointVecEnv(2, max_episode_seconds=1.0)
    venv.seed(0)
    venv.reset()
    for _ in range(3):
        assert not venv.step(np.zeros((2, 4)))[2].any()
    _, _, dones, infos = venv.step(np.zeros((2, 4)))
    assert dones.all() and all("terminal_observation" in info for info in infos)
    model = SAC("MlpPolicy", venv, learning_starts=32, batch_size=32, seed=0, device="cpu")
    model.learn(128)
    assert model.num_timesteps >= 128


def test_rgb_array_render_shows_a_frame():
    env = BatoidWaypointEnv(course="square", render_mode="rgb_array")
    env.reset(seed=0)
    for _ in range(5):
        env.step(np.ones(4, dtype=np.float32))
    frame = env.render()
    assert frame.shape == (480, 480, 3) and frame.dtype == np.uint8 and frame.std() > 5
    venv = BatoidWaypointVecEnv(2, render_mode="rgb_array")
    venv.reset()
    assert all(img.shape == (480, 480, 3) for img in venv.get_images())


@pytest.mark.parametrize(
    ("kwargs", "error", "match"),
    [
        ({"action_mod": "gait"}, TypeError, "action_mod"),
        ({"action_mode": "torque"}, ValueError, "action_mode"),
        ({"course": "circle"}, ValueError, "course"),
        ({"waypoints": [[0, 0]]}, ValueError, "waypoints"),
        ({"waypoints": [[0, 0], [0, 0]]}, ValueError, "distinct"),
        ({"control_period": 0.0}, ValueError, "control_period"),
        ({"frequency_range_hz": (2.0, 1.0)}, ValueError, "frequency"),
        ({"params": {"fins": 4}}, TypeError, "fins"),
        ({"start_offset_range": (2.0, 1.0)}, ValueError, "start_offset_range"),
        ({"overshoot_weight": -1.0}, ValueError, "overshoot_weight"),
        ({"render_mode": "human"}, ValueError, "render_mode"),
    ],
)
def test_bad_arguments_fail_clearly(kwargs, error, match):
    with pytest.raises(error, match=match):
        BatoidWaypointEnv(**kwargs)


@pytest.mark.parametrize("num_envs", [0, -2, 1.5, True])
def test_vector_env_needs_a_positive_robot_count(num_envs):
    with pytest.raises(ValueError, match="num_envs"):
        BatoidWaypointVecEnv(num_envs)
