"""SnakePathFollowing-v0: API conformance, robustness, seeding, episode ends, vector env."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env as gym_check_env
from stable_baselines3 import PPO
from stable_baselines3.common.env_checker import check_env as sb3_check_env

from baselines.los import LOSPolicy
from envs.snake.env import SnakePathFollowingEnv, SnakePathFollowingVecEnv

MODES = [
    {},
    {"modulate_frequency": True},
    {"action_mode": "joint"},
    {"action_mode": "joint", "modulate_frequency": True, "gait": "eel"},
]


@pytest.mark.parametrize("kwargs", MODES)
def test_gymnasium_and_sb3_checkers_pass(kwargs):
    gym_check_env(gym.make("SnakePathFollowing-v0", **kwargs).unwrapped)
    sb3_check_env(SnakePathFollowingEnv(**kwargs))


def test_registered_and_exposes_control_period():
    env = gym.make("SnakePathFollowing-v0", control_period=0.05)
    assert env.unwrapped.control_period == 0.05
    obs, _ = env.reset(seed=0)
    _, _, _, _, info = env.step(env.action_space.sample())
    assert info["time"] == pytest.approx(0.05)


def test_200_random_episodes_stay_finite():
    """Random actions (including bang-bang) over random starts and currents: no exception,
    only finite observations and rewards inside the declared bounds."""
    rng = np.random.default_rng(0)
    for episode in range(200):
        kwargs = MODES[episode % len(MODES)]
        env = SnakePathFollowingEnv(max_episode_seconds=8.0, random_current_max=0.1, **kwargs)
        obs, _ = env.reset(seed=episode)
        done = False
        while not done:
            action = rng.uniform(-1, 1, env.action_space.shape)
            if episode % 2:
                action = np.sign(action)
            obs, reward, terminated, truncated, info = env.step(action.astype(np.float32))
            assert np.all(np.isfinite(obs)) and np.isfinite(reward)
            assert env.observation_space.contains(obs)
            assert reward == pytest.approx(sum(info["reward_terms"].values()))
            done = terminated or truncated
        assert "episode_metrics" in info


def test_divergence_terminates_with_flag_and_no_nan():
    """Explicit RK4 at 10 ms on the stiff torque-mode joints blows up: the env ends the episode
    with ``diverged`` and still returns finite numbers."""
    env = SnakePathFollowingEnv(
        joint_mode="torque", integrator="rk4", dt=0.01, params={"k_p": 200.0, "k_d": 50.0}
    )
    obs, _ = env.reset(seed=0)
    for _ in range(200):
        obs, reward, terminated, truncated, info = env.step(np.ones(1, dtype=np.float32))
        assert np.all(np.isfinite(obs)) and np.isfinite(reward)
        if terminated:
            break
    assert terminated and info["diverged"] and not truncated
    assert reward == -env.config.divergence_penalty
    assert info["episode_metrics"]["diverged"] is True


def test_leaving_the_corridor_terminates():
    env = SnakePathFollowingEnv(scenario="lateral-parallel-1.8", corridor_half_width=1.0)
    env.reset(seed=0)
    _, _, terminated, truncated, info = env.step(np.zeros(1, dtype=np.float32))
    assert terminated and not truncated and info["left_corridor"] and not info["diverged"]


def test_time_limit_truncates():
    env = SnakePathFollowingEnv(max_episode_seconds=1.0, control_period=0.1)
    env.reset(seed=0)
    ends = [env.step(np.zeros(1, dtype=np.float32))[3] for _ in range(10)]
    assert ends == [False] * 9 + [True]


def test_seeding_reproduces_episodes():
    def rollout(seed):
        env = SnakePathFollowingEnv(random_current_max=0.05)
        obs, _ = env.reset(seed=seed)
        out = [obs]
        for k in range(20):
            out.append(env.step(np.full(1, np.sin(k), dtype=np.float32))[0])
        return np.array(out)

    np.testing.assert_array_equal(rollout(7), rollout(7))
    assert not np.allclose(rollout(7)[0], rollout(8)[0])


def test_scenario_start_state():
    env = SnakePathFollowingEnv(scenario="lateral-toward-1.9")
    obs, _ = env.reset(seed=0)
    assert obs[0] == pytest.approx(1.9)
    assert np.arctan2(obs[1], obs[2]) == pytest.approx(np.radians(-90.0))
    assert env.task.sim.velocity[0] == pytest.approx([0.0, 0.0])


def test_vector_env_matches_single_envs():
    """Robot i of the native vector env seeded with s + i follows the single env seeded s + i."""
    n, steps = 4, 15
    venv = SnakePathFollowingVecEnv(n, random_current_max=0.05)
    venv.seed(11)
    actions = np.random.default_rng(1).uniform(-1, 1, (steps, n, 1))
    vec_obs = [venv.reset()]
    for a in actions:
        vec_obs.append(venv.step(a)[0])
    vec_obs = np.array(vec_obs)
    for i in range(n):
        env = SnakePathFollowingEnv(random_current_max=0.05)
        obs = [env.reset(seed=11 + i)[0]]
        obs += [env.step(a[i].astype(np.float32))[0] for a in actions]
        np.testing.assert_allclose(vec_obs[:, i], np.array(obs), rtol=0, atol=1e-6)


def test_vector_env_auto_resets_and_trains_with_ppo():
    venv = SnakePathFollowingVecEnv(4, max_episode_seconds=1.0)
    venv.seed(0)
    venv.reset()
    for _ in range(9):
        _, _, dones, _ = venv.step(np.zeros((4, 1)))
        assert not dones.any()
    obs, _, dones, infos = venv.step(np.zeros((4, 1)))
    assert dones.all()
    assert all(info["TimeLimit.truncated"] and "terminal_observation" in info for info in infos)
    assert np.all(obs[:, 0] != infos[0]["terminal_observation"][0])  # fresh starts
    model = PPO("MlpPolicy", venv, n_steps=32, batch_size=64, n_epochs=1, seed=0, device="cpu")
    model.learn(256)
    assert model.num_timesteps >= 256


def test_rgb_array_render_shows_a_frame():
    env = SnakePathFollowingEnv(render_mode="rgb_array")
    env.reset(seed=0)
    for _ in range(5):
        env.step(np.zeros(1, dtype=np.float32))
    frame = env.render()
    assert frame.shape == (480, 480, 3) and frame.dtype == np.uint8
    assert frame.std() > 5  # not blank
    venv = SnakePathFollowingVecEnv(2, render_mode="rgb_array")
    venv.reset()
    assert all(img.shape == (480, 480, 3) for img in venv.get_images())


@pytest.mark.parametrize(
    ("kwargs", "error", "match"),
    [
        ({"action_mod": "gait"}, TypeError, "action_mod"),
        ({"action_mode": "torque"}, ValueError, "action_mode"),
        ({"scenario": "nowhere"}, ValueError, "scenario"),
        ({"control_period": -0.1}, ValueError, "control_period"),
        ({"gait": "crawl"}, ValueError, "gait"),
        ({"preset": "mud"}, ValueError, "preset"),
        ({"params": {"legs": 4}}, TypeError, "^params.legs"),
        ({"omega_range_deg_s": (200.0, 100.0)}, ValueError, "omega_range"),
        ({"modulate_amplitude": "yes"}, ValueError, "^modulate_amplitude"),
        ({"alpha_range_deg": (40.0, 20.0)}, ValueError, "^alpha_range_deg"),
        ({"alpha_range_deg": (10.0, 95.0)}, ValueError, "^alpha_range_deg"),
        (
            {"modulate_amplitude": True, "alpha_range_deg": (35.0, 45.0)},
            ValueError,
            "alpha_range_deg does not contain",
        ),
        ({"commanded_speed_range": (0.2, 0.1)}, ValueError, "^commanded_speed_range"),
        ({"commanded_speed_range": (0.1, 5.0)}, ValueError, "^commanded_speed_range"),
        ({"commanded_speed_range": 0.1}, ValueError, "^commanded_speed_range"),
        ({"commanded_speed": 0.0}, ValueError, "^commanded_speed"),
        ({"commanded_speed": float("nan")}, ValueError, "^commanded_speed"),
        ({"speed_weight": -1.0}, ValueError, "^speed_weight"),
        ({"render_mode": "human"}, ValueError, "render_mode"),
    ],
)
def test_bad_arguments_fail_clearly(kwargs, error, match):
    with pytest.raises(error, match=match):
        SnakePathFollowingEnv(**kwargs)


def test_out_of_band_term_prices_the_time_outside_the_convergence_band():
    """``out_of_band_weight`` adds -w * dt while |p_y| > convergence_band; 0 by default."""
    for weight in (0.0, 2.0):
        env = gym.make(
            "SnakePathFollowing-v0",
            scenario="lateral-toward-1.9",
            convergence_band=1.85,
            out_of_band_weight=weight,
        )
        env.reset(seed=0)
        terms, cross = [], []
        for _ in range(40):  # swims toward the path: from 1.9 m into the 1.85 m band
            info = env.step(np.zeros(1))[4]
            terms.append(info["reward_terms"]["out_of_band"])
            cross.append(abs(info["cross_track_error"]))
        env.close()
        outside = np.array(cross) > 1.85
        assert outside.any() and not outside.all()
        np.testing.assert_allclose(terms, np.where(outside, -weight * 0.1, 0.0))


def test_corridor_penalty_is_paid_once_on_the_step_that_leaves_the_corridor():
    """``corridor_penalty`` adds -penalty on the step that ends the episode outside the
    corridor and nothing before; 0 by default. Started 1.8 m off in a 1.85 m corridor, the
    robot is turned away by a full phi_0 until it leaves."""
    for penalty in (0.0, 500.0):
        env = gym.make(
            "SnakePathFollowing-v0",
            scenario="lateral-parallel-1.8",
            corridor_half_width=1.85,
            corridor_penalty=penalty,
        )
        env.reset(seed=0)
        terms, left = [], False
        for _ in range(600):
            _, _, terminated, truncated, info = env.step(np.ones(1))
            terms.append(info["reward_terms"]["corridor"])
            if terminated or truncated:
                left = bool(info["left_corridor"])
                break
        env.close()
        assert left
        assert terms[-1] == -penalty and not any(terms[:-1])


def test_on_path_term_is_a_gaussian_bonus_in_the_cross_track_error():
    """``on_path_weight`` adds w * dt * exp(-(p_y / on_path_width)^2); 0 by default."""
    for weight in (0.0, 3.0):
        env = gym.make(
            "SnakePathFollowing-v0",
            scenario="lateral-toward-1.9",
            on_path_weight=weight,
            on_path_width=1.5,
        )
        env.reset(seed=0)
        for _ in range(5):
            info = env.step(np.zeros(1))[4]
            expected = weight * 0.1 * np.exp(-((info["cross_track_error"] / 1.5) ** 2))
            assert info["reward_terms"]["on_path"] == pytest.approx(expected)
            assert weight == 0.0 or 0.0 < expected < weight * 0.1
        env.close()


def test_action_rate_term_prices_the_change_of_action():
    """``action_rate_weight`` adds -w * dt * sum((a_t - a_{t-1})^2); it is 0 by default."""
    steps = [np.array([0.5, 0.0]), np.array([-0.5, 0.2]), np.array([-0.5, 0.2])]
    terms = {}
    for weight in (0.0, 3.0):
        env = gym.make(
            "SnakePathFollowing-v0",
            scenario="lateral-toward-1.9",
            modulate_frequency=True,
            action_rate_weight=weight,
        )
        obs, _ = env.reset(seed=0)
        nominal = obs[env.unwrapped.observation_layout["previous_action"]]
        terms[weight] = [env.step(a)[4]["reward_terms"]["action_rate"] for a in steps]
        env.close()
    assert terms[0.0] == [0.0, 0.0, 0.0]
    dt = 0.1
    first = np.sum((steps[0] - nominal) ** 2)
    assert terms[3.0][0] == pytest.approx(-3.0 * dt * first)
    assert terms[3.0][1] == pytest.approx(-3.0 * dt * (1.0**2 + 0.2**2))
    assert terms[3.0][2] == 0.0


def test_observation_fields_keep_only_the_named_fields_and_los_reads_them():
    """``observation_fields`` cuts the named fields out of the full observation (in the
    layout's order); LOS, which reads its fields by name, swims exactly as before."""
    names = ("cross_track_error", "heading_error", "previous_action")
    full = gym.make("SnakePathFollowing-v0", scenario="lateral-toward-1.9")
    cut = gym.make("SnakePathFollowing-v0", scenario="lateral-toward-1.9", observation_fields=names)
    layout = full.unwrapped.observation_layout
    assert [f.name for f in cut.unwrapped.observation_layout] == list(names)
    assert cut.observation_space.shape == (4,)
    obs_full, _ = full.reset(seed=0)
    obs_cut, _ = cut.reset(seed=0)
    los_full, los_cut = LOSPolicy(full), LOSPolicy(cut)
    for _ in range(30):
        columns = np.r_[
            layout["cross_track_error"], layout["heading_error"], layout["previous_action"]
        ]
        np.testing.assert_array_equal(obs_cut, obs_full[columns])
        obs_full, *_ = full.step(los_full.act(obs_full))
        obs_cut, *_ = cut.step(los_cut.act(obs_cut))
    full.close()
    cut.close()


@pytest.mark.parametrize(
    ("fields", "match"),
    [(["bogus"], "unknown field"), ([], "non-empty"), (["gait_phase", "gait_phase"], "repeats")],
)
def test_bad_observation_fields_fail_clearly(fields, match):
    with pytest.raises(ValueError, match=f"observation_fields: .*{match}"):
        SnakePathFollowingEnv(observation_fields=fields)


# ---- the cross-track integral (current track) ------------------------------------------------
INTEGRAL_FIELDS = ["cross_track_error", "heading_error", "cross_track_integral"]


def test_cross_track_integral_is_the_integral_of_p_y_softened_by_its_band():
    """The field sums p_y b^2 / (b^2 + p_y^2) dt (p_y at each step's end) from 0 at reset:
    about the integral of p_y for a band wider than p_y, much less for a narrow one."""
    totals = {}
    for band in (10.0, 0.05):
        env = SnakePathFollowingEnv(
            observation_fields=INTEGRAL_FIELDS,
            start_offset_range=(0.4, 0.4),
            start_heading_max_deg=0.0,
            cross_track_integral_band=band,
        )
        layout = env.observation_layout
        obs, _ = env.reset(seed=0)
        assert layout.value(obs, "cross_track_integral") == 0.0
        expected = 0.0
        for _ in range(40):
            obs, *_ = env.step(np.array([0.3]))
            cross = layout.value(obs, "cross_track_error")[0]
            expected += 0.1 * cross * band**2 / (band**2 + cross**2)
            assert layout.value(obs, "cross_track_integral")[0] == pytest.approx(expected, abs=1e-5)
        totals[band] = expected
        env.close()
    assert totals[10.0] > 1.0  # ~0.4 m for 4 s
    assert 0.0 < totals[0.05] < 0.2 * totals[10.0]


def test_cross_track_integral_is_present_only_when_named_and_leaves_the_rest_unchanged():
    plain = SnakePathFollowingEnv(observation_fields=INTEGRAL_FIELDS[:2], random_current_max=0.05)
    integral = SnakePathFollowingEnv(observation_fields=INTEGRAL_FIELDS, random_current_max=0.05)
    assert "cross_track_integral" not in SnakePathFollowingEnv().observation_layout
    for obs_plain, obs_integral in zip(_obs(plain), _obs(integral), strict=True):
        np.testing.assert_array_equal(obs_plain, obs_integral[:-1])


def _obs(env, steps=20):
    obs = [env.reset(seed=3)[0]]
    obs += [env.step(np.array([0.5]))[0] for _ in range(steps)]
    env.close()
    return obs


def test_random_current_minimum_bounds_the_drawn_magnitude():
    env = SnakePathFollowingEnv(random_current_max=0.07, random_current_min=0.05)
    speeds = []
    for seed in range(20):
        env.reset(seed=seed)
        speeds.append(np.hypot(*env.task.sim.current[0]))
    env.close()
    assert min(speeds) >= 0.05 and max(speeds) <= 0.07
    with pytest.raises(ValueError, match="random_current_min"):
        SnakePathFollowingEnv(random_current_max=0.05, random_current_min=0.06)


# ---- commanded path speed (gait-modulation track) -------------------------------------------
COMMAND = {"commanded_speed_range": (0.04, 0.16)}


def _episode(kwargs, seed=0, steps=50, actions=None):
    """Observations and infos of ``steps`` steps (fixed pseudo-random actions)."""
    env = SnakePathFollowingEnv(**kwargs)
    rng = np.random.default_rng(7)
    obs = [env.reset(seed=seed)[0]]
    infos = []
    for _ in range(steps):
        action = rng.uniform(-1, 1, env.action_space.shape) if actions is None else actions
        o, _, _, _, info = env.step(action)
        obs.append(o)
        infos.append(info)
    return env, np.array(obs), infos


def test_commanded_speed_off_by_default_and_on_changes_no_start_nor_physics():
    """Off (default): no observation field, reward term or info key of a command. On, with
    ``speed_weight`` 0: the same start (random offset, heading, current), fluid coefficients
    and trajectory; only the two fields at the end of the observation are new."""
    base = {"random_current_max": 0.05, "fluid_randomization": 0.2, "modulate_frequency": True}
    off_env, off_obs, off_infos = _episode(base)
    assert "commanded_speed" not in off_env.observation_layout
    assert "speed" not in off_infos[0]["reward_terms"]
    assert "commanded_speed" not in off_infos[0] and "alpha" not in off_infos[0]
    on_env, on_obs, on_infos = _episode({**base, **COMMAND, "speed_weight": 0.0})
    layout = on_env.observation_layout
    assert [f.name for f in layout][-2:] == ["commanded_speed", "filtered_path_speed"]
    assert layout.size == off_env.observation_layout.size + 2
    np.testing.assert_array_equal(on_obs[:, :-2], off_obs)
    for on, off in zip(on_infos, off_infos, strict=True):
        assert on["position"] == off["position"] and on["energy"] == off["energy"]
        assert on["fluid_coefficients"] == off["fluid_coefficients"]
        assert on["reward_terms"]["speed"] == 0.0


def test_commanded_speed_is_drawn_per_episode_seeded_and_in_range_or_fixed():
    env = SnakePathFollowingEnv(**COMMAND)
    layout = env.observation_layout
    drawn = []
    for seed in range(40):
        obs, _ = env.reset(seed=seed)
        v = float(layout.value(obs, "commanded_speed")[0])
        info = env.step(env.action_space.sample())[4]
        assert info["commanded_speed"] == pytest.approx(v, rel=1e-6)  # obs is float32
        drawn.append(info["commanded_speed"])
    assert all(0.04 <= v <= 0.16 for v in drawn)
    assert len(set(drawn)) == len(drawn) and np.ptp(drawn) > 0.08  # spread over the range
    env.reset(seed=3)
    again = env.step(env.action_space.sample())[4]["commanded_speed"]
    assert again == drawn[3]
    fixed = SnakePathFollowingEnv(**COMMAND, commanded_speed=0.123)  # fixed wins
    for seed in range(3):
        fixed.reset(seed=seed)
        assert fixed.step(fixed.action_space.sample())[4]["commanded_speed"] == 0.123
    alone = SnakePathFollowingEnv(commanded_speed=0.05)  # a fixed speed turns it on alone
    assert "commanded_speed" in alone.observation_layout


def test_speed_term_is_the_weighted_error_of_the_filtered_along_path_speed():
    """The filter is an exponential moving average of the per-step along-path speed with the
    time constant of one gait period, 2 pi / omega; the term is -w dt |filtered - v*|."""
    kwargs = {**COMMAND, "modulate_frequency": True, "speed_weight": 7.0}
    env, obs, infos = _episode(kwargs, seed=5, steps=80)
    dt = 0.1
    along = [0.0] + [i["along_track"] for i in infos]  # starts at along-track 0
    filtered = 0.0
    for k, info in enumerate(infos):
        speed = (along[k + 1] - along[k]) / dt
        filtered += (1.0 - np.exp(-dt * info["omega"] / (2 * np.pi))) * (speed - filtered)
        assert info["filtered_path_speed"] == pytest.approx(filtered, abs=1e-12)
        error = abs(filtered - info["commanded_speed"])
        assert info["reward_terms"]["speed"] == pytest.approx(-7.0 * dt * error)
    layout = env.observation_layout
    assert layout.value(obs[-1], "filtered_path_speed")[0] == pytest.approx(filtered, rel=1e-6)


def test_relative_speed_error_divides_the_speed_term_by_the_command():
    """With ``relative_speed_error`` the same episode's speed term is the absolute one over v*:
    a per cent of v* costs the same at every commanded speed; nothing else changes."""
    kwargs = {**COMMAND, "modulate_frequency": True, "speed_weight": 7.0}
    _, _, absolute = _episode(kwargs, seed=5, steps=40)
    _, _, relative = _episode({**kwargs, "relative_speed_error": True}, seed=5, steps=40)
    for a, r in zip(absolute, relative, strict=True):
        assert r["filtered_path_speed"] == a["filtered_path_speed"]
        expected = a["reward_terms"]["speed"] / a["commanded_speed"]
        assert r["reward_terms"]["speed"] == pytest.approx(expected, rel=1e-12)
        assert r["reward_terms"]["cross_track"] == a["reward_terms"]["cross_track"]
    assert any(r["reward_terms"]["speed"] < 0 for r in relative)


def test_energy_reference_speed_prices_energy_per_metre_of_commanded_travel():
    """With ``energy_reference_speed`` v_e the same episode's energy term is the per-joule one
    times v_e / v*: at v* = v_e it is unchanged, below v_e dearer; nothing else changes."""
    kwargs = {**COMMAND, "modulate_frequency": True, "energy_weight": 0.6}
    _, _, per_joule = _episode(kwargs, seed=5, steps=40)
    _, _, per_metre = _episode({**kwargs, "energy_reference_speed": 0.1}, seed=5, steps=40)
    for a, m in zip(per_joule, per_metre, strict=True):
        expected = a["reward_terms"]["energy"] * 0.1 / a["commanded_speed"]
        assert m["reward_terms"]["energy"] == pytest.approx(expected, rel=1e-12)
        assert m["reward_terms"]["speed"] == a["reward_terms"]["speed"]
    assert any(m["reward_terms"]["energy"] < 0 for m in per_metre)
    with pytest.raises(ValueError, match="energy_reference_speed needs a commanded speed"):
        SnakePathFollowingEnv(energy_reference_speed=0.1)
    with pytest.raises(ValueError, match="energy_reference_speed"):
        SnakePathFollowingEnv(**COMMAND, energy_reference_speed=0.0)


SPEED_INTEGRAL_FIELDS = ["cross_track_error", "commanded_speed", "filtered_path_speed"]


def test_speed_error_integral_sums_the_relative_error_weighted_near_the_path():
    """The field sums (v_f - v*) / v* b^2 / (b^2 + p_y^2) dt from 0 at reset (v_f and p_y at
    each step's end): the time lost on the path, little of it on the way in from 1 m off; the
    other fields are those of the env without it."""
    kwargs = {**COMMAND, "modulate_frequency": True, "start_offset_range": (1.0, 1.0)}
    fields = [*SPEED_INTEGRAL_FIELDS, "speed_error_integral"]
    env, obs, infos = _episode({**kwargs, "observation_fields": fields}, seed=2, steps=80)
    _, plain, _ = _episode(
        {**kwargs, "observation_fields": SPEED_INTEGRAL_FIELDS}, seed=2, steps=80
    )
    np.testing.assert_array_equal(obs[:, :-1], plain)
    layout = env.observation_layout
    assert layout.value(obs[0], "speed_error_integral") == 0.0
    expected, unweighted = 0.0, 0.0
    for k, info in enumerate(infos):
        error = info["filtered_path_speed"] / info["commanded_speed"] - 1.0
        cross = info["cross_track_error"]
        expected += 0.1 * error * 0.01 / (0.01 + cross * cross)
        unweighted += 0.1 * error
        value = layout.value(obs[k + 1], "speed_error_integral")[0]
        assert value == pytest.approx(expected, rel=1e-5, abs=1e-6)
    assert -2.0 < expected < 0.0  # started at rest: slower than v* so far, within the bound
    assert abs(expected) < 0.1 * abs(unweighted)  # p_y >= ~0.5 m on the way in


def test_speed_error_integral_is_held_within_its_limit():
    """Started on the path at rest the robot is slower than v* at first: the integral falls to
    -speed_integral_limit and stays there, not below."""
    kwargs = {
        **COMMAND,
        "start_offset_range": (0.0, 0.0),
        "observation_fields": [*SPEED_INTEGRAL_FIELDS, "speed_error_integral"],
        "speed_integral_limit": 0.3,
    }
    env, obs, _ = _episode(kwargs, seed=1, steps=30, actions=np.zeros(1))
    values = env.observation_layout.value(obs, "speed_error_integral")[:, 0]
    assert values.min() == pytest.approx(-0.3) and values[-1] == pytest.approx(-0.3)


def test_speed_error_integral_without_a_commanded_speed_fails_clearly():
    with pytest.raises(ValueError, match="speed_error_integral needs a commanded speed"):
        SnakePathFollowingEnv(observation_fields=["cross_track_error", "speed_error_integral"])
    with pytest.raises(ValueError, match="speed_integral_band"):
        SnakePathFollowingEnv(**COMMAND, speed_integral_band=0.0)
    with pytest.raises(ValueError, match="speed_integral_limit"):
        SnakePathFollowingEnv(**COMMAND, speed_integral_limit=20.0)


def test_filtered_speed_is_steady_where_the_raw_speed_oscillates():
    """Why the filter: with the reference gait held on the path, the per-step along-path speed
    swings by more than 5 % (the track's tolerance) around its mean; the filtered one by < 2 %."""
    env = SnakePathFollowingEnv(**COMMAND, start_offset_range=(0.0, 0.0), start_heading_max_deg=0.0)
    policy = LOSPolicy(env)
    obs, _ = env.reset(seed=0)
    along, filtered = [0.0], []
    for _ in range(600):
        obs, _, _, _, info = env.step(policy.act(obs))
        along.append(info["along_track"])
        filtered.append(info["filtered_path_speed"])
    raw = np.diff(along)[300:] / 0.1
    filtered = np.array(filtered[300:])
    assert raw.std() > 0.05 * raw.mean()
    assert filtered.std() < 0.02 * raw.mean()
    assert filtered.mean() == pytest.approx(raw.mean(), rel=0.02)


def test_modulate_amplitude_sets_alpha_of_the_gait_envelope():
    """The last action sets alpha in ``alpha_range_deg`` (mid + a * half); the joints track
    alpha g(i, n) (eel: g decreasing from the tail); the nominal action keeps the base alpha."""
    from envs.snake.gait import amplitude_profile

    env = SnakePathFollowingEnv(
        gait="eel", modulate_frequency=True, modulate_amplitude=True, alpha_range_deg=(20.0, 60.0)
    )
    assert env.action_space.shape == (3,)
    nominal = env.unwrapped.task.nominal_action()
    assert nominal[2] == pytest.approx(0.0)  # eel reference alpha 40 = the middle of 20-60
    env.reset(seed=0)
    profile = amplitude_profile("eel", 9)
    for a, alpha_deg in ((1.0, 60.0), (-0.5, 30.0)):
        info = env.step(np.array([0.0, nominal[1], a]))[4]
        assert info["alpha"] == pytest.approx(np.radians(alpha_deg))
        np.testing.assert_allclose(
            env.unwrapped.task.sim.amplitude[0], np.radians(alpha_deg) * profile
        )
        assert info["omega"] == pytest.approx(np.radians(120.0))


def test_modulate_wave_sets_the_lag_and_the_tapers_of_the_wave():
    """The three wave actions after alpha: delta mid + a * half of ``delta_range_deg``, and
    linear tapers tail (-) to head (+) of the amplitudes (within 0 and alpha_range's top) and
    of the lags; the nominal action keeps the base gait's pattern."""
    env = SnakePathFollowingEnv(
        modulate_frequency=True, modulate_amplitude=True, modulate_wave=True
    )
    assert env.action_space.shape == (6,)
    task = env.unwrapped.task
    nominal = task.nominal_action()
    env.reset(seed=0)
    gait = task.gait
    env.step(nominal)
    np.testing.assert_allclose(task.sim.amplitude[0], gait.amplitudes(9))
    np.testing.assert_allclose(task.sim.phase_lag[0], gait.phase_lags(9), atol=1e-12)
    action = nominal.copy()
    action[2:] = (0.0, 0.5, 1.0, -0.5)  # alpha 30, delta 72.5, amplitude taper 15, lag -15
    info = env.step(action)[4]
    assert info["delta"] == pytest.approx(np.radians(72.5))
    assert info["amplitude_taper"] == pytest.approx(np.radians(15.0))
    assert info["lag_taper"] == pytest.approx(np.radians(-15.0))
    s_joint, s_pair = np.linspace(-1, 1, 8), np.linspace(-1, 1, 7)
    np.testing.assert_allclose(
        np.degrees(task.sim.amplitude[0]), np.clip(30.0 + 15.0 * s_joint, 0.0, 45.0)
    )
    lags = np.diff(np.degrees(task.sim.phase_lag[0]))
    np.testing.assert_allclose(lags, 72.5 - 15.0 * s_pair)
    assert task.sim.phase_lag[0, 0] == 0.0


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"modulate_wave": 1}, "modulate_wave must be true or false"),
        ({"relative_speed_error": "yes"}, "relative_speed_error must be true or false"),
        ({"modulate_wave": True, "delta_range_deg": (50.0, 90.0)}, "delta_range_deg does not"),
        ({"modulate_wave": True, "physics": "mujoco"}, "modulate_wave needs physics='analytic'"),
        ({"lag_taper_max_deg": -1.0}, "lag_taper_max_deg"),
    ],
)
def test_modulate_wave_rejects_bad_arguments(kwargs, message):
    with pytest.raises(ValueError, match=message):
        SnakePathFollowingEnv(**kwargs)


def test_the_gait_filter_moves_the_gait_by_its_gain_per_step_and_restarts_at_the_gait():
    """With gait_time_constant tau the gait actions (omega, the wave's) pass a first-order
    filter: each step moves them by 1 - exp(-control_period / tau) toward the action, while
    phi_0 is as sent; a reset starts the filter at the base gait."""
    env = SnakePathFollowingEnv(modulate_frequency=True, modulate_wave=True, gait_time_constant=1.0)
    nominal = env.unwrapped.task.nominal_action()  # phi_0, omega, delta, tapers
    env.reset(seed=0)
    gain = 1.0 - np.exp(-0.1 / 1.0)
    action = np.array([0.5, 1.0, 1.0, 1.0, 0.0])
    delta = nominal[2]
    for k in range(1, 4):
        info = env.step(action)[4]
        delta += gain * (1.0 - delta)
        assert info["delta"] == pytest.approx(np.radians(55.0 + 35.0 * delta))
        assert info["omega"] == pytest.approx(np.radians(180.0 - 60.0 * (1 - gain) ** k))
        assert info["joint_offset"] == pytest.approx(np.radians(15.0))
    assert info["amplitude_taper"] == pytest.approx(np.radians(15.0) * (1 - (1 - gain) ** 3))
    env.reset(seed=1)
    assert env.step(nominal)[4]["delta"] == pytest.approx(np.radians(40.0))
