"""The travelling-wave search: its batch episodes, its cost, the shipped waves' claim, the CLI."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from baselines.gait_optimize import (
    INFEASIBLE,
    SHIPPED_SINUSOIDAL_GAITS,
    SHIPPED_TAPERED_WAVES,
    SHIPPED_WAVES,
    SPEED_TOLERANCE,
    cost,
    main,
    measure_waves,
    optimize,
    sinusoidal_start,
    wave_family,
)
from baselines.gait_sweep import SHIPPED_SWEEP, best_energy_per_metre, load_front, measure_gait


def _waves(rows):
    """(alpha, omega, delta) in degrees per row -> uniform waves of 8 joints, in radians."""
    amplitudes = np.radians([[a] * 8 for a, _, _ in rows])
    lags = np.radians([[d] * 7 for _, _, d in rows])
    return amplitudes, lags, np.radians([w for _, w, _ in rows])


def test_a_uniform_wave_measures_like_the_sweeps_env_episode():
    """One batch of robots gives, per robot, what the sweep's env episode gives for the same
    sinusoidal gait (the same LOS, the same steady window)."""
    rows = [(30.0, 120.0, 40.0), (40.0, 75.0, 70.0)]
    measured = measure_waves(*_waves(rows), seconds=20.0)
    for i, (alpha, omega, delta) in enumerate(rows):
        p = measure_gait("lateral", alpha, omega, seconds=20.0, delta_deg=delta)
        assert measured["speed"][i] == pytest.approx(p.speed_m_s, rel=1e-6)
        assert measured["energy_per_m"][i] == pytest.approx(p.energy_per_m_j, rel=1e-6)
        assert measured["cross_track"][i] == pytest.approx(p.cross_track_m, rel=1e-5, abs=1e-7)
        assert not measured["diverged"][i]


def test_cost_prices_a_speed_miss_and_rules_out_waves_off_the_path():
    measured = {
        "speed": np.array([0.100, 0.105, 0.100, 0.100]),
        "energy_per_m": np.array([40.0, 40.0, 40.0, 40.0]),
        "cross_track": np.array([0.01, 0.01, 0.05, 0.01]),
        "diverged": np.array([False, False, False, True]),
    }
    c = cost(measured, 0.1, tolerance=0.01)
    assert c[0] == pytest.approx(40.0)  # at v*: its J/m
    assert c[1] == pytest.approx(40.0 * (1 + 20 * 0.04))  # 5 % fast: 4 % beyond the tolerance
    assert c[2] == c[3] == INFEASIBLE


def test_the_search_starts_from_the_best_sinusoidal_gait_and_never_ends_above_it():
    """Differential evolution keeps its best member, and its first population holds the
    every-delta front's lateral gait nearest v*: the result costs at most that gait."""
    r = optimize(0.1, generations=1, population=2, seconds=10.0, progress=lambda _: None)
    assert len(r.amplitudes_deg) == 8 and len(r.lags_deg) == 7 and r.evaluations > 0
    found = {
        "speed": np.array([r.speed_m_s]),
        "energy_per_m": np.array([r.energy_per_m_j]),
        "cross_track": np.array([r.cross_track_m]),
        "diverged": np.array([False]),
    }
    family = wave_family("free")
    start = measure_waves(*family.waves(sinusoidal_start(0.1, family)[:, None]), seconds=10.0)
    assert cost(found, 0.1, SPEED_TOLERANCE)[0] <= cost(start, 0.1, SPEED_TOLERANCE)[0] + 1e-9


def test_the_shipped_wave_at_the_middle_speed_beats_every_sinusoidal_gait_by_a_tenth():
    """docs/tasks.md#free-travelling-waves: the wave found for 0.100 m/s swims at v* (within
    1 %) on the path for at most 0.9x the J/m of the best sinusoidal gait there, the shipped
    (delta 40 deg) front's and the every-delta front's alike."""
    doc = json.loads(SHIPPED_WAVES.read_text())
    (r,) = [r for r in doc["results"] if r["commanded_speed_m_s"] == 0.1]
    wave = (np.radians([r[k]]) for k in ("amplitudes_deg", "lags_deg", "omega_deg_s"))
    measured = measure_waves(*wave)
    shipped_front = best_energy_per_metre(0.1, load_front(SHIPPED_SWEEP))
    assert measured["speed"][0] == pytest.approx(0.1, rel=0.01)
    assert measured["cross_track"][0] <= 0.03 and not measured["diverged"][0]
    assert measured["energy_per_m"][0] == pytest.approx(r["energy_per_m_j"], rel=1e-6)
    assert measured["energy_per_m"][0] <= 0.9 * shipped_front
    assert measured["energy_per_m"][0] <= 0.9 * r["front_energy_per_m_j"]["every delta"]
    assert math.isclose(r["front_energy_per_m_j"]["delta 40 deg"], shipped_front)


@pytest.mark.parametrize(
    "argv",
    [
        ["--speeds", "fast"],
        ["--speeds", "0"],
        ["--generations", "0"],
        ["--seconds", "1"],
        ["--family", "spline"],
    ],
)
def test_cli_rejects_bad_input_with_exit_2(argv, tmp_path):
    with pytest.raises(SystemExit) as exit_:
        main([*argv, "--out", str(tmp_path)])
    assert exit_.value.code == 2


@pytest.mark.parametrize(
    ("family", "stem"),
    [
        ("free", "gait_optimize"),
        ("tapered", "gait_optimize_tapered"),
        ("sinusoidal", "gait_optimize_sinusoidal"),
    ],
)
def test_cli_writes_the_waves_and_the_plane(family, stem, tmp_path, capsys):
    argv = ["--speeds", "0.1", "--generations", "1", "--population", "2", "--seconds", "10"]
    assert main([*argv, "--family", family, "--out", str(tmp_path)]) == 0
    doc = json.loads((tmp_path / f"{stem}.json").read_text())
    (r,) = doc["results"]
    assert r["commanded_speed_m_s"] == 0.1 and doc["settings"]["generations"] == 1
    assert doc["settings"]["family"] == family and len(r["amplitudes_deg"]) == 8
    assert set(r["front_energy_per_m_j"]) == {"delta 40 deg", "every delta"}
    assert (tmp_path / f"{stem}.png").stat().st_size > 10_000
    assert "x the front (every delta)" in capsys.readouterr().out


def test_a_tapered_wave_measures_like_the_wave_tracks_env_episode():
    """The tapered family is the env's wave actions: a tapered wave held by the env (LOS
    steering phi_0, the other actions fixed) swims as the search's batch measures it."""
    from baselines.los import LOSPolicy
    from envs.common.metrics import (
        steady_state_along_path_speed,
        steady_state_energy_per_metre,
    )
    from envs.snake.env import SnakePathFollowingEnv

    x = np.array([35.0, 10.0, 60.0, -20.0, 90.0])  # alpha, taper, delta, lag taper, omega
    measured = measure_waves(*wave_family("tapered").waves(x[:, None]), seconds=20.0)
    env = SnakePathFollowingEnv(
        modulate_frequency=True,
        modulate_amplitude=True,
        modulate_wave=True,
        start_offset_range=(0.0, 0.0),
        start_heading_max_deg=0.0,
        max_episode_seconds=20.0,
    )
    wave = np.array(
        [(90.0 - 120.0) / 60.0, (35.0 - 30.0) / 15.0, (60 - 55) / 35, 10 / 15, -20 / 30]
    )
    los = LOSPolicy(env)
    obs, _ = env.reset(seed=0)
    times, along, energy = [], [], []
    done = False
    while not done:
        action = np.concatenate([los.act(obs)[:1], wave])
        obs, _, terminated, truncated, info = env.step(action)
        done = terminated or truncated
        times.append(info["time"])
        along.append(info["along_track"])
        energy.append(info["energy"])
    speed = steady_state_along_path_speed(np.array(times), np.array(along))
    jpm = steady_state_energy_per_metre(np.array(times), np.array(along), np.array(energy))
    assert measured["speed"][0] == pytest.approx(speed, rel=1e-6)
    assert measured["energy_per_m"][0] == pytest.approx(jpm, rel=1e-6)


def test_the_tapered_and_sinusoidal_families_are_ram_17_without_tapers_and_no_other():
    family = wave_family("tapered")
    amplitudes, lags, omegas = family.waves(np.array([[30.0], [0.0], [40.0], [0.0], [120.0]]))
    np.testing.assert_allclose(np.degrees(amplitudes), 30.0)
    np.testing.assert_allclose(np.degrees(lags), 40.0)
    assert np.degrees(omegas) == pytest.approx([120.0])
    assert family.sinusoidal(30.0, 40.0, 120.0) == [30.0, 0.0, 40.0, 0.0, 120.0]
    sinusoidal = wave_family("sinusoidal")
    assert sinusoidal.bounds == [family.bounds[i] for i in (0, 2, 4)]
    same = sinusoidal.waves(np.array([[30.0], [40.0], [120.0]]))
    for a, b in zip(same, (amplitudes, lags, omegas), strict=True):
        np.testing.assert_allclose(a, b)
    with pytest.raises(ValueError, match="family must be one of"):
        wave_family("spline")


def test_the_shipped_tapered_wave_at_the_middle_speed_costs_under_0_9x_the_best_sinusoidal_gait():
    """docs/tasks.md#learned-wave-shapes: the tapered wave found for 0.100 m/s, swum again, is
    at v* (within 1 %) on the path for at most 0.9x the J/m of the best sinusoidal gait off the
    grids (the sinusoidal family's search) and of both grid fronts."""

    def at_middle_speed(path):
        doc = json.loads(path.read_text())
        (r,) = [r for r in doc["results"] if r["commanded_speed_m_s"] == 0.1]
        return r

    r = at_middle_speed(SHIPPED_TAPERED_WAVES)
    wave = (np.radians([r[k]]) for k in ("amplitudes_deg", "lags_deg", "omega_deg_s"))
    measured = measure_waves(*wave)
    assert measured["speed"][0] == pytest.approx(0.1, rel=0.01)
    assert measured["cross_track"][0] <= 0.03 and not measured["diverged"][0]
    assert measured["energy_per_m"][0] == pytest.approx(r["energy_per_m_j"], rel=1e-6)
    sinusoidal = at_middle_speed(SHIPPED_SINUSOIDAL_GAITS)
    assert np.ptp(sinusoidal["amplitudes_deg"]) == 0 and np.ptp(sinusoidal["lags_deg"]) == 0
    assert measured["energy_per_m"][0] <= 0.9 * sinusoidal["energy_per_m_j"]
    assert all(measured["energy_per_m"][0] <= 0.9 * j for j in r["front_energy_per_m_j"].values())


def _wave_env(**kwargs):
    import gymnasium as gym

    wave_track = {
        "modulate_frequency": True,
        "modulate_amplitude": True,
        "modulate_wave": True,
        "alpha_range_deg": (15.0, 45.0),
        "commanded_speed_range": (0.04, 0.16),
    }
    return gym.make("SnakePathFollowing-v0", **(wave_track | kwargs))


def test_los_wave_swims_each_knot_of_the_schedule_as_the_search_measured_it():
    """The shipped schedule's wave for a searched speed, held by the env as actions (with the
    env's own LOS steering, from on the path), swims at the search's speed and J/m (the same
    60 s episode; within 1e-4, the parameters being stored to 0.001 deg), so the five
    parameters map to the right actions."""
    from agents.rollout import rollout
    from baselines.gait_optimize import SHIPPED_WAVE_SCHEDULE, TaperedWaveLOS

    rows = json.loads(SHIPPED_WAVE_SCHEDULE.read_text())["results"]
    r = rows[len(rows) // 2]
    env = _wave_env(
        commanded_speed=r["commanded_speed_m_s"],
        start_offset_range=(0.0, 0.0),
        start_heading_max_deg=0.0,
        max_episode_seconds=60.0,
    )
    m = rollout(env, TaperedWaveLOS(env), seed=0).metrics
    assert m["steady_state_along_path_speed_m_s"] == pytest.approx(r["speed_m_s"], rel=1e-4)
    assert m["steady_state_energy_per_m_j"] == pytest.approx(r["energy_per_m_j"], rel=1e-4)


def test_los_wave_interpolates_between_knots_holds_the_ends_and_needs_the_wave_actions(tmp_path):
    from baselines.gait_optimize import TaperedWaveLOS

    doc = {
        "settings": {"family": "tapered"},
        "results": [
            {"commanded_speed_m_s": 0.1, "parameters": [40.0, 10.0, 50.0, -10.0, 120.0]},
            {"commanded_speed_m_s": 0.05, "parameters": [20.0, 0.0, 30.0, 10.0, 60.0]},
        ],
    }
    schedule = tmp_path / "schedule.json"
    schedule.write_text(json.dumps(doc))
    policy = TaperedWaveLOS(_wave_env(), schedule)
    # phi_0, omega, alpha, delta, amplitude taper, lag taper: normalized over the env's ranges
    # (omega 60-180, alpha 15-45, delta 20-90, tapers +-15 and +-30)
    mid = [(90 - 120) / 60, (30 - 30) / 15, (40 - 55) / 35, 5 / 15, 0.0]
    low = [(60 - 120) / 60, (20 - 30) / 15, (30 - 55) / 35, 0.0, 10 / 30]
    obs = _wave_env(commanded_speed=0.075).reset(seed=0)[0]
    np.testing.assert_allclose(policy.act(obs)[1:], mid, atol=1e-12)
    obs = _wave_env(commanded_speed=0.04).reset(seed=0)[0]  # below the first knot
    np.testing.assert_allclose(policy.act(obs)[1:], low, atol=1e-12)
    with pytest.raises(ValueError, match="needs an env with modulate_wave"):
        TaperedWaveLOS(_wave_env(modulate_wave=False), schedule)
    doc["settings"]["family"] = "free"
    schedule.write_text(json.dumps(doc))
    with pytest.raises(ValueError, match="not a search of the tapered family"):
        TaperedWaveLOS(_wave_env(), schedule)
    doc["settings"]["family"] = "tapered"
    del doc["results"][0]["parameters"]  # a search written before the vectors were kept
    schedule.write_text(json.dumps(doc))
    with pytest.raises(ValueError, match="holds no decision vectors"):
        TaperedWaveLOS(_wave_env(), schedule)
