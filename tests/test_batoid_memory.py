"""``BatoidWaypoint-v0``'s memory for a memoryless policy (docs/sensing.md#the-sensing-env): the
``cross_track_integral`` and ``fin_error_estimate`` observation extras, and the ``time_weight``
and ``action_rate_weight`` reward terms. All off by default; on, they change nothing but their
own columns or term."""

from __future__ import annotations

import math

import numpy as np
import pytest

from baselines.lqr import LQRPolicy
from envs.batoid.dynamics import X, Y
from envs.batoid.env import BatoidWaypointEnv
from envs.common.path import CourseBatch
from envs.common.task import CROSS_INTEGRAL_LIMIT


class _Replay:
    """A policy that sends the rows of ``actions`` in turn."""

    def __init__(self, actions: np.ndarray) -> None:
        self._rows = iter(actions)

    def act(self, observation: np.ndarray) -> np.ndarray:
        return next(self._rows)


def _rollout(env, steps: int, policy=None, seed: int = 4):
    """Seeded random gait actions (or ``policy``): observations, rewards, infos, and per step
    what the robot knows of its cross-track error and leg (the estimate's under sensing)."""
    rng = np.random.default_rng(2)
    obs, _ = env.reset(seed=seed)
    observations, rewards, infos, known = [obs], [], [], []
    for _ in range(steps):
        action = policy.act(obs) if policy is not None else rng.uniform(-1, 1, 4)
        obs, reward, terminated, truncated, info = env.step(action)
        observations.append(obs)
        rewards.append(reward)
        infos.append(info)
        task = env.task
        position, courses = (
            (task.sensed.position, task.sensed.courses)
            if task.sensed is not None
            else (task.sim.position, task.courses)
        )
        known.append((courses.errors(position)[1][0], int(courses.segment[0])))
        if terminated or truncated:
            break
    return np.array(observations), np.array(rewards), infos, known


def test_off_by_default_and_on_they_only_append_columns():
    kwargs = {"course": "zigzag", "sensors": True, "max_episode_seconds": 40.0}
    plain = BatoidWaypointEnv(**kwargs)
    assert plain.observation_space.shape == (15,)
    assert "cross_track_integral" not in plain.observation_layout.slices
    obs0, rew0, info0, _ = _rollout(plain, 160)
    both = BatoidWaypointEnv(cross_track_integral=True, fin_error_estimate=True, **kwargs)
    assert both.observation_space.shape == (20,)
    obs1, rew1, info1, _ = _rollout(both, 160)
    np.testing.assert_array_equal(obs1[:, :15], obs0)
    np.testing.assert_array_equal(rew1, rew0)
    assert info1[-1]["episode_metrics"] == info0[-1]["episode_metrics"]
    assert np.abs(obs1[:, 15:]).max() > 0.1 and np.all(np.abs(obs1) <= 10.0)
    # The LQR reads its fields by name: the extras change none of its actions.
    lqr = LQRPolicy(both)
    np.testing.assert_array_equal(lqr.act(obs1), lqr.act(obs0))


@pytest.mark.parametrize("sensors", [False, True])
def test_the_cross_track_integral_integrates_the_known_error_on_each_leg(sensors):
    """I += T e b^2 / (b^2 + e^2) with e the cross-track error the robot knows (the estimate's
    under sensing, on the estimate's own legs), back to 0 on every new leg."""
    band = 0.4
    env = BatoidWaypointEnv(
        course="square", sensors=sensors, cross_track_integral=True, cross_track_integral_band=band
    )
    obs, _, infos, known = _rollout(env, 1600, LQRPolicy(env))
    observed = env.observation_layout.value(obs, "cross_track_integral")[:, 0]
    assert observed[0] == 0.0
    expected, integral, leg = [], 0.0, 0
    for cross, segment in known:
        if segment != leg:
            integral, leg = 0.0, segment
        integral += env.control_period * band**2 * cross / (band**2 + cross**2)
        integral = min(max(integral, -CROSS_INTEGRAL_LIMIT), CROSS_INTEGRAL_LIMIT)
        expected.append(integral)
    np.testing.assert_allclose(observed[1:], expected, rtol=1e-5, atol=1e-6)
    legs = np.array([segment for _, segment in known])
    assert set(legs) >= {0, 1, 2, 3}  # the LQR reached the last leg: three resets checked
    switches = np.flatnonzero(np.diff(legs)) + 1
    for k in switches:  # just after a switch: one step's worth, at most T b / 2
        assert abs(observed[1 + k]) <= env.control_period * band / 2 + 1e-6
    assert np.abs(observed).max() > 0.1  # something was integrated
    truth = np.array([info["cross_track_error"] for info in infos])
    errors = np.array([cross for cross, _ in known])
    if sensors:  # the estimate's error, not the truth's
        assert 0.01 < np.abs(errors - truth).mean() < 0.5
    else:
        np.testing.assert_array_equal(errors, truth)


def test_the_integral_grows_at_most_b_over_two_per_second_far_from_the_leg():
    env = BatoidWaypointEnv(
        course="line", start_cross_track=4.0, start_heading_deg=90.0, cross_track_integral=True
    )
    obs, _, _, known = _rollout(env, 40, policy=_Rest())
    observed = env.observation_layout.value(obs, "cross_track_integral")[:, 0]
    assert all(cross > 3.5 for cross, _ in known)
    rate = np.diff(observed) / env.control_period
    assert np.all(rate > 0) and np.all(rate <= 0.3 / 2 + 1e-6)  # the default band 0.3 m


class _Rest:
    def act(self, obs):
        return -np.ones(4)  # both fins at rest


@pytest.mark.parametrize("sensors", [False, True])
def test_the_fin_error_estimate_finds_each_fins_miscalibration(sensors):
    """From 0 at reset to the simulator's drawn errors (amplitude and frequency per fin),
    from the encoders (noisy, under sensing) or the achieved gait (without)."""
    env = BatoidWaypointEnv(
        course="square", sensors=sensors, actuator_errors=True, fin_error_estimate=True
    )
    obs, _, _, _ = _rollout(env, 120)
    estimate = env.observation_layout.value(obs, "fin_gait_error")
    np.testing.assert_array_equal(estimate[0], np.zeros(4))
    truth = env.task.sim.gait_errors[0]  # (2, fins): amplitude, frequency errors
    expected = np.array([truth[0, 0], truth[1, 0], truth[0, 1], truth[1, 1]])
    assert np.abs(expected).max() > 0.02  # errors were drawn
    tolerance = 0.005 if sensors else 1e-3  # 0.3 deg / 0.01 Hz encoder noise, 120 steps
    np.testing.assert_allclose(estimate[-1], expected, atol=tolerance)
    # A new episode starts again from 0 (and draws new errors).
    obs, _ = env.reset(seed=9)
    np.testing.assert_array_equal(env.observation_layout.value(obs, "fin_gait_error"), 0.0)


def test_the_fin_error_estimate_is_zero_without_actuator_errors():
    env = BatoidWaypointEnv(course="line", actuator_errors=False, fin_error_estimate=True)
    obs, _, _, _ = _rollout(env, 40)
    np.testing.assert_allclose(env.observation_layout.value(obs, "fin_gait_error"), 0.0, atol=1e-12)


def test_the_time_term_prices_every_second():
    kwargs = {"course": "zigzag", "max_episode_seconds": 20.0}
    _, rewards_off, infos_off, _ = _rollout(BatoidWaypointEnv(**kwargs), 100)
    assert all(info["reward_terms"]["time"] == 0.0 for info in infos_off)
    env = BatoidWaypointEnv(time_weight=0.7, **kwargs)
    _, rewards, infos, _ = _rollout(env, 100)
    terms = np.array([info["reward_terms"]["time"] for info in infos])
    np.testing.assert_allclose(terms, -0.7 * env.control_period)
    np.testing.assert_allclose(rewards, rewards_off + terms, rtol=0, atol=1e-12)
    assert math.isclose(terms.sum(), -0.7 * 20.0)


def test_the_action_rate_term_prices_each_change_of_the_fin_command():
    """-w * dt * sum((a_t - a_{t-1})^2) of the clipped action; the first step's change is
    from the fins at rest (every action component -1)."""
    actions = np.random.default_rng(2).uniform(-1, 1, (60, 4))
    kwargs = {"course": "square", "max_episode_seconds": 20.0}
    _, rewards_off, infos_off, _ = _rollout(BatoidWaypointEnv(**kwargs), 60, _Replay(actions))
    assert all(info["reward_terms"]["action_rate"] == 0.0 for info in infos_off)
    env = BatoidWaypointEnv(action_rate_weight=3.0, **kwargs)
    _, rewards, infos, _ = _rollout(env, 60, _Replay(actions))
    changes = np.diff(np.vstack([-np.ones(4), actions]), axis=0)
    terms = np.array([info["reward_terms"]["action_rate"] for info in infos])
    np.testing.assert_allclose(terms, -3.0 * env.control_period * np.sum(changes**2, axis=1))
    np.testing.assert_allclose(rewards, rewards_off + terms, rtol=0, atol=1e-12)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"time_weight": -1.0}, "time_weight"),
        ({"action_rate_weight": float("nan")}, "action_rate_weight"),
        ({"cross_track_integral_band": 0.0}, "cross_track_integral_band"),
        ({"cross_track_integral": "yes"}, "cross_track_integral"),
        ({"fin_error_estimate": 1}, "fin_error_estimate"),
    ],
)
def test_bad_arguments_name_themselves(kwargs, match):
    with pytest.raises(ValueError, match=match):
        BatoidWaypointEnv(**kwargs)


def test_the_confirming_tracker_switches_only_with_its_margin():
    """Past the normal line by the margin, or within acceptance_radius - margin of the
    waypoint; margin 0 is CourseBatch's rule."""
    course = np.array([[0.0, 0.0], [5.0, 0.0], [5.0, 5.0]])
    cases = [  # position, switches without a margin, with 0.3 m
        ((5.1, 0.35), True, False),  # past the normal line by 0.1 m, 0.36 m off the waypoint
        ((5.31, 0.0), True, True),  # past it by 0.31 m
        ((4.75, 0.3), True, False),  # inside the 0.5 m circle, outside 0.2 m
        ((4.9, 0.1), True, True),  # inside 0.2 m
        ((4.0, 0.0), False, False),
    ]
    for position, plain, confirmed in cases:
        trackers = (CourseBatch(1, 0.5), CourseBatch(1, 0.5, 0.3))
        for tracker, expected in zip(trackers, (plain, confirmed), strict=True):
            tracker.set_course(0, course)
            tracker.update(np.array([position]))
            assert tracker.segment[0] == int(expected), (position, tracker)
    big = CourseBatch(1, 0.5, 0.6)  # no circle left: only the line
    big.set_course(0, course)
    big.update(np.array([[4.99, 0.0]]))
    assert big.segment[0] == 0
    big.update(np.array([[5.61, 0.0]]))
    assert big.segment[0] == 1


def test_the_estimate_switch_margin_delays_the_estimates_legs_only():
    """Same seed and actions: rewards and the true legs unchanged (the truth keeps its
    rule), the estimate's legs switch later (never earlier) than without the margin."""
    kwargs = {"course": "square", "sensors": True}
    segments, rewards, actions, lqr_actions = [], [], [], []
    for margin in (0.0, 0.4):
        env = BatoidWaypointEnv(estimate_switch_margin=margin, **kwargs)
        lqr = LQRPolicy(env)
        obs, _ = env.reset(seed=1)
        estimated, true, rew = [], [], []
        for _ in range(600):
            action = lqr.act(obs) if margin == 0.0 else lqr_actions[len(rew)]
            obs, reward, terminated, truncated, info = env.step(action)
            estimated.append(int(env.task.sensed.courses.segment[0]))
            true.append(info["segment"])
            rew.append(reward)
            if margin == 0.0:
                actions.append(action)
            if terminated or truncated:
                break
        if margin == 0.0:
            lqr_actions = actions
        segments.append((np.array(estimated), np.array(true)))
        rewards.append(np.array(rew))
    np.testing.assert_array_equal(rewards[1], rewards[0])
    np.testing.assert_array_equal(segments[1][1], segments[0][1])
    plain, confirmed = segments[0][0], segments[1][0]
    assert np.all(confirmed <= plain) and np.any(confirmed < plain)
    assert confirmed.max() >= 2  # the estimate did switch, later
    with pytest.raises(ValueError, match="estimate_switch_margin"):
        BatoidWaypointEnv(estimate_switch_margin=-0.1)


def test_a_margin_off_the_normal_line_shrinks_the_circle_only():
    """``margin_on_line=False``: the normal line switches where the truth's does, while the
    circle is still ``acceptance_radius - switch_margin``."""
    course = np.array([[0.0, 0.0], [5.0, 0.0], [5.0, 5.0]])
    tracker = CourseBatch(1, 0.5, 0.2, margin_on_line=False)
    tracker.set_course(0, course)
    tracker.update(np.array([[4.65, 0.3]]))  # 0.46 m from the waypoint: in the truth's circle
    assert tracker.segment[0] == 0
    tracker.update(np.array([[4.75, 0.1]]))  # 0.27 m: inside the shrunk circle
    assert tracker.segment[0] == 1
    tracker = CourseBatch(1, 0.5, 0.2, margin_on_line=False)
    tracker.set_course(0, course)
    tracker.update(np.array([[5.01, -2.0]]))  # past the line, far from the circle
    assert tracker.segment[0] == 1
    with pytest.raises(ValueError, match="estimate_margin_on_line"):
        BatoidWaypointEnv(estimate_margin_on_line="no")


def test_a_per_robot_margin_switches_each_robot_by_its_own():
    """``set_margin`` with one margin per robot: at the same point 0.3 m from the waypoint,
    the robot with no margin switches and the one with 0.3 m (circle 0.2 m) does not."""
    course = np.array([[0.0, 0.0], [5.0, 0.0], [5.0, 5.0]])
    tracker = CourseBatch(2, 0.5)
    for i in range(2):
        tracker.set_course(i, course)
    tracker.set_margin(np.array([0.0, 0.3]))
    tracker.update(np.array([[4.75, 0.17], [4.75, 0.17]]))
    np.testing.assert_array_equal(tracker.segment, [1, 0])


def test_the_margin_in_sigmas_is_the_base_plus_k_times_the_estimates_worst_axis_sigma():
    """With ``estimate_margin_sigmas`` k, after every step the estimate's tracker has the
    margin base + k sigma, sigma the square root of the position covariance's largest
    eigenvalue; the truth's rule and the rewards are those of the fixed base margin."""
    kwargs = {"course": "square", "sensors": True, "estimate_switch_margin": 0.05}
    env = BatoidWaypointEnv(estimate_margin_sigmas=2.0, **kwargs)
    fixed = BatoidWaypointEnv(**kwargs)
    obs, _ = env.reset(seed=2)
    fixed.reset(seed=2)
    lqr = LQRPolicy(env)
    margins = []
    for _ in range(120):
        action = lqr.act(obs)
        obs, reward, *_ = env.step(action)
        assert fixed.step(action)[1] == reward
        sensed = env.task.sensed
        position_covariance = sensed.ekf.covariance[0][np.ix_([X, Y], [X, Y])]
        sigma = math.sqrt(np.linalg.eigvalsh(position_covariance)[-1])
        assert sensed.courses.switch_margin[0] == pytest.approx(0.05 + 2.0 * sigma, rel=1e-9)
        margins.append(sensed.courses.switch_margin[0])
    # From the first fix's sigma (the GPS noise, 0.5 m) down to the filter's ~0.06-0.15 m.
    assert margins[0] == pytest.approx(0.05 + 2.0 * 0.5, abs=0.01)
    assert 0.15 < margins[-1] < 0.4
    assert fixed.task.sensed.courses.switch_margin == 0.05
    with pytest.raises(ValueError, match="estimate_margin_sigmas"):
        BatoidWaypointEnv(estimate_margin_sigmas=-1.0)


def test_a_margin_range_draws_k_per_episode_from_the_reset_seed():
    """With ``estimate_margin_sigmas_range`` (lo, hi) each episode's k is drawn in [lo, hi]
    from its reset seed (the same seed, the same k; seeds differ, k differs) without touching
    the course, start or sensors; the margin after a step is base + that k times sigma."""
    kwargs = {"course": "random", "sensors": True, "estimate_switch_margin": 0.05}
    env = BatoidWaypointEnv(estimate_margin_sigmas_range=(1.0, 3.0), **kwargs)
    fixed = BatoidWaypointEnv(**kwargs)
    ks = []
    for seed in range(6):
        obs, _ = env.reset(seed=seed)
        np.testing.assert_array_equal(obs, fixed.reset(seed=seed)[0])
        ks.append(env.task.sensed.margin_sigmas[0])
    assert all(1.0 <= k <= 3.0 for k in ks) and len(set(ks)) == len(ks)
    env.reset(seed=3)
    assert env.task.sensed.margin_sigmas[0] == ks[3]
    env.step(np.zeros(4, dtype=np.float32))
    sigma = env.task.sensed.position_sigma[0]
    assert env.task.sensed.courses.switch_margin[0] == pytest.approx(0.05 + ks[3] * sigma)
    for bad in ((2.0, 1.0), (-1.0, 1.0), (0.0, 11.0), 2.0):
        with pytest.raises(ValueError, match="estimate_margin_sigmas_range"):
            BatoidWaypointEnv(estimate_margin_sigmas_range=bad)
