"""Every shipped config validates against the training schema (and its env's arguments)."""

import json
from pathlib import Path

import pytest

from agents.config import load_config
from evaluation.seeds import controller_statistic, episodes_of, read_evaluation

CONFIGS = sorted((Path(__file__).resolve().parents[1] / "configs").glob("*.yaml"))


@pytest.mark.parametrize("path", CONFIGS, ids=lambda p: p.name)
def test_shipped_config_loads(path: Path) -> None:
    config = load_config(path)
    assert config.train.total_timesteps > 0


def test_steering_config_has_only_los_authority() -> None:
    """The steering track's agent sets phi_0 alone, on the paper's gait, with LOS's saturation."""
    kwargs = load_config(Path(CONFIGS[0].parent, "snake_steer_ppo.yaml")).env.kwargs
    assert kwargs["action_mode"] == "gait"
    assert kwargs["modulate_frequency"] is False
    assert kwargs["gait"] == "lateral"
    assert kwargs["phi0_max_deg"] == 30.0
    assert "alpha_deg" not in kwargs and "omega_deg_s" not in kwargs


@pytest.mark.slow
def test_pretrained_steering_policy_holds_the_path(tmp_path) -> None:
    """The shipped steering run loads through ``evaluate.py --run`` and, on held-out random
    starts, converges into the 0.1 m band and then holds |p_y| below the 0.02 m target."""
    import evaluate

    root = CONFIGS[0].parent.parent
    out = tmp_path / "report"
    argv = ["--run", str(root / "pretrained/snake_steer_ppo"), "--suite", "randomized"]
    assert evaluate.main([*argv, "--max-seconds", "80", "--out", str(out)]) == 0
    results = json.loads((out / "metrics.json").read_text())["results"]["policy"]
    episodes = [e for r in results.values() for e in r["episodes"]]
    assert len(episodes) == 10
    for e in episodes:
        assert e["converged"] is True, e["seed"]
        assert e["steady_state_mean_abs_cross_track_m"] < 0.02, e["seed"]


@pytest.mark.slow
def test_pretrained_residual_on_tuned_los_converges_sooner_than_tuned_los(tmp_path) -> None:
    """The shipped residual on tuned LOS, on the first held-out episode of each of the
    ``randomized`` suite's ten start distributions, converges in every one, in a lower median
    time than tuned LOS on the same starts (its own base: on 200 such episodes it is 0.90x
    tuned LOS), and then holds |p_y| below the 0.02 m target. (Its energy per metre, LOS's
    over the suite's 120 s episodes, is not checked here: over these 60 s it is higher, as its
    approach costs more and its steady state less.)"""
    import evaluate

    root = CONFIGS[0].parent.parent
    out = tmp_path / "report"
    argv = ["--run", str(root / "pretrained/snake_steer_residual_ppo"), "--suite", "randomized"]
    gains = str(root / "baselines/tuned/steering/los-tuned.json")
    assert evaluate.main([*argv, "--gains", gains, "--max-seconds", "60", "--out", str(out)]) == 0
    document = read_evaluation(out)
    policy, tuned = (episodes_of(document, name) for name in ("policy", "los-tuned"))
    assert len(policy) == len(tuned) == 10
    assert all(e["converged"] for e in policy)
    median = [
        controller_statistic(document, name, "convergence_time_s", "median")
        for name in ("policy", "los-tuned")
    ]
    assert median[0] < median[1]
    assert max(e["steady_state_mean_abs_cross_track_m"] for e in policy) < 0.02


@pytest.mark.slow
def test_pretrained_residual_on_tuned_ilos_converges_in_currents_faster_than_paper_ilos(
    tmp_path,
) -> None:
    """The shipped residual on tuned ILOS, on the first held-out episode of each of the
    ``randomized-current`` suite's ten start distributions (0.05-0.07 m/s cross currents, 120 s:
    the steady window is the last 30 s, and an approach can take 40 s), converges in every one,
    in under half paper ILOS's median time on the same starts (the current track's target; on
    200 such episodes it is 0.34x), holds |p_y| below 0.02 m, and spends less energy per metre
    than tuned ILOS, its base (0.91x on the 200)."""
    import evaluate

    root = CONFIGS[0].parent.parent
    out = tmp_path / "report"
    run = str(root / "pretrained/snake_current_residual_ppo")
    gains = str(root / "baselines/tuned/current/ilos-tuned.json")
    suite = ["--suite", "randomized-current"]
    assert evaluate.main(["--run", run, *suite, "--gains", gains, "--out", str(out)]) == 0
    assert evaluate.main(["--controller", "ilos", *suite, "--out", str(out / "paper")]) == 0
    document = read_evaluation(out)
    policy = episodes_of(document, "policy")
    assert len(policy) == 10 and all(e["converged"] for e in policy)
    median = controller_statistic(document, "policy", "convergence_time_s", "median")
    paper = controller_statistic(
        read_evaluation(out / "paper"), "ilos", "convergence_time_s", "median"
    )
    assert median < 0.5 * paper
    assert max(e["steady_state_mean_abs_cross_track_m"] for e in policy) < 0.02
    energy = {
        name: controller_statistic(document, name, "energy_per_m_j", "mean")
        for name in ("policy", "ilos-tuned")
    }
    assert energy["policy"] < energy["ilos-tuned"]


def test_gait_config_has_the_gait_sweeps_authority_and_covers_its_speeds() -> None:
    """The gait-modulation track's agent sets phi_0, omega and alpha over the gait sweep's grid
    ranges (docs/gait_sweep.json), and trains on commanded speeds that cover the gait suite's
    three, which are the sweep's (20, 50, 80 % of its front's speed range)."""
    from robots.snake import GAIT_TRACK_SPEEDS, SUITES

    root = CONFIGS[0].parent.parent
    kwargs = load_config(root / "configs/snake_gait_ppo.yaml").env.kwargs
    sweep = json.loads((root / "docs/gait_sweep.json").read_text())
    assert kwargs["modulate_frequency"] is True and kwargs["modulate_amplitude"] is True
    assert list(kwargs["alpha_range_deg"]) == sweep["settings"]["alpha_deg"][:2]
    assert list(kwargs["omega_range_deg_s"]) == sweep["settings"]["omega_deg_s"][:2]
    assert list(GAIT_TRACK_SPEEDS) == sweep["commanded_speeds_m_s"]
    lo, hi = kwargs["commanded_speed_range"]
    assert all(lo <= v <= hi for v in GAIT_TRACK_SPEEDS)
    assert [s.overrides["commanded_speed"] for s in SUITES["gait-modulation"]] == list(
        GAIT_TRACK_SPEEDS
    )


@pytest.mark.slow
@pytest.mark.parametrize(
    ("run", "held_speeds"),
    [
        ("snake_wave_es", ["speed-0.100"]),
        ("snake_wave_es_integral", ["speed-0.045", "speed-0.100", "speed-0.155"]),
    ],
)
def test_pretrained_wave_es_policy_holds_speed_path_and_energy(tmp_path, run, held_speeds):
    """A shipped gait policy searched by evolution strategies, on the first held-out start of
    each commanded speed of the ``gait-modulation`` suite: converges at every speed and holds
    the path within the track's 0.03 m; holds v* within 5 % at the speeds where its five seeds
    meet that target (``snake_wave_es``: 0.100 m/s; with the speed error's integral observed:
    all three), and at 0.100 m/s spends at most the target's 0.9x the gait sweep's front
    (configs/targets/snake_gait.yaml)."""
    import evaluate
    from evaluation.seeds import load_targets

    root = CONFIGS[0].parent.parent
    out = tmp_path / "report"
    argv = ["--run", str(root / "pretrained" / run), "--suite", "gait-modulation"]
    assert evaluate.main([*argv, "--no-baseline", "--out", str(out)]) == 0
    results = read_evaluation(out)["results"]["policy"]
    for scenario, result in results.items():
        (episode,) = result["episodes"]
        assert episode["converged"] is True, scenario
        assert episode["steady_state_mean_abs_cross_track_m"] < 0.03, scenario
        if scenario in held_speeds:
            assert abs(episode["speed_error_frac"]) < 0.05, scenario
    assert set(held_speeds) <= set(results)
    (middle,) = results["speed-0.100"]["episodes"]
    _, targets = load_targets(root / "configs/targets/snake_gait.yaml")
    (energy,) = [
        t for t in targets if t.scenario == "speed-0.100" and t.metric.endswith("energy_per_m_j")
    ]
    assert middle["steady_state_energy_per_m_j"] <= energy.threshold


def test_pretrained_sensing_policy_finishes_the_line_from_both_headings() -> None:
    """The shipped batoid run under sensing (it observes the EKF's estimate; actuator errors
    on) loads like ``evaluate.py --run`` does and finishes ``line`` from 1 m off at +45 and
    -45 deg within 100 s (the time limit is 160 s; held-out seeds 100000 and 100001, the first
    episode of the ``line-headings-sensing`` suite; measured 76.8 and 78.3 s, and 56-94 s
    over that suite's first 10 episodes each, against LQR-on-the-estimate's 83 and 103 s)."""
    import gymnasium as gym

    from agents.rollout import rollout
    from evaluation.learned import load_run
    from robots import robot_for_env

    root = CONFIGS[0].parent.parent
    learned = load_run(root / "pretrained/batoid_sensing_ppo")
    assert learned.env_kwargs["sensors"] is True
    for scenario in robot_for_env("BatoidWaypoint-v0").suites["line-headings-sensing"]:
        env = gym.make("BatoidWaypoint-v0", **{**learned.env_kwargs, **scenario.overrides})
        policy = learned.controller.make_policy(env)
        metrics = rollout(env, policy, seed=scenario.seed).env_metrics
        assert metrics["completed"], scenario.name
        assert metrics["time_to_finish_s"] < 100.0, (scenario.name, metrics["time_to_finish_s"])


def test_pretrained_residual_on_lqr_finishes_the_square_where_lqr_times_out() -> None:
    """The shipped correction of the LQR under sensing (``batoid_sensing_residual_ppo``) loads
    like ``evaluate.py --run`` does, with its evaluation-only leg-switch margin (2 sigma of the
    EKF, ``env.eval_kwargs``), without its training-only margin range (``env.train_kwargs``) and
    with the LQR on neither, and finishes the square on the held-out seed 100001 (the first
    episode of ``courses-sensing``'s square), on which the LQR on the estimate alone times out
    (380 s); measured 213.75 s and 3.36 J/m against the LQR's 5.98 J/m without finishing
    (without the margin: 208.75 s, 3.88 J/m)."""
    import gymnasium as gym

    from agents.rollout import rollout
    from baselines.lqr import LQRPolicy
    from evaluation.learned import load_run
    from robots import robot_for_env

    root = CONFIGS[0].parent.parent
    learned = load_run(root / "pretrained/batoid_sensing_residual_ppo")
    assert "correcting lqr" in learned.controller.description
    assert learned.controller.env_overrides == {"estimate_margin_sigmas": 2.0}
    assert "estimate_margin_sigmas" not in learned.env_kwargs
    assert "estimate_margin_sigmas_range" not in learned.env_kwargs
    square = {s.name: s for s in robot_for_env("BatoidWaypoint-v0").suites["courses-sensing"]}
    scenario = square["square-sensing"]
    kwargs = {**learned.env_kwargs, **scenario.overrides}
    env = gym.make("BatoidWaypoint-v0", **{**kwargs, **learned.controller.env_overrides})
    corrected = rollout(env, learned.controller.make_policy(env), seed=scenario.seed).env_metrics
    env = gym.make("BatoidWaypoint-v0", **kwargs)
    lqr = rollout(env, LQRPolicy(env), seed=scenario.seed).env_metrics
    assert not lqr["completed"]
    assert corrected["completed"] and corrected["time_to_finish_s"] < lqr["duration_s"]
    assert corrected["energy_per_m_j"] < 0.7 * lqr["energy_per_m_j"]


def test_pretrained_residual_on_tuned_lqr_beats_the_tuned_lqr_on_the_zigzag() -> None:
    """The shipped correction of the tuned LQR (``batoid_sensing_residual_tuned_ppo``) loads
    with its base, the LQR with ``baselines/tuned/sensing/lqr-tuned.json``, and on the held-out
    zigzag of ``courses-sensing`` (seed 100002) finishes sooner, on less energy and with less
    than half the tuned LQR's mean corner overshoot: measured 109.25 s, 2.99 J/m, 0.60 m
    against 133.0 s, 4.37 J/m, 1.59 m."""
    import gymnasium as gym

    from agents.rollout import rollout
    from evaluation.controllers import tuned_controller
    from evaluation.learned import load_run
    from robots import robot_for_env

    root = CONFIGS[0].parent.parent
    gains_file = "baselines/tuned/sensing/lqr-tuned.json"
    learned = load_run(root / "pretrained/batoid_sensing_residual_tuned_ppo")
    assert f"correcting lqr with the gains of {gains_file}" in learned.controller.description
    courses = {s.name: s for s in robot_for_env("BatoidWaypoint-v0").suites["courses-sensing"]}
    zigzag = courses["zigzag-sensing"]
    env = gym.make("BatoidWaypoint-v0", **{**learned.env_kwargs, **zigzag.overrides})
    corrected = rollout(env, learned.controller.make_policy(env), seed=zigzag.seed).env_metrics
    tuned_lqr = tuned_controller(root / gains_file, "BatoidWaypoint-v0")
    tuned = rollout(env, tuned_lqr.make_policy(env), seed=zigzag.seed).env_metrics
    assert corrected["completed"] and tuned["completed"]
    assert corrected["time_to_finish_s"] < tuned["time_to_finish_s"]
    assert corrected["energy_per_m_j"] < 0.8 * tuned["energy_per_m_j"]
    assert corrected["mean_corner_overshoot_m"] < 0.5 * tuned["mean_corner_overshoot_m"]
