"""The travelling-wave search: its batch episodes, its cost, the shipped waves' claim, the CLI."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from baselines.gait_optimize import (
    INFEASIBLE,
    SHIPPED_WAVES,
    SPEED_TOLERANCE,
    _split,
    cost,
    main,
    measure_waves,
    optimize,
    sinusoidal_start,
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
    x0 = sinusoidal_start(0.1, 8)
    start = measure_waves(*_split(x0[:, None], 8), seconds=10.0)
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
    [["--speeds", "fast"], ["--speeds", "0"], ["--generations", "0"], ["--seconds", "1"]],
)
def test_cli_rejects_bad_input_with_exit_2(argv, tmp_path):
    with pytest.raises(SystemExit) as exit_:
        main([*argv, "--out", str(tmp_path)])
    assert exit_.value.code == 2


def test_cli_writes_the_waves_and_the_plane(tmp_path, capsys):
    argv = ["--speeds", "0.1", "--generations", "1", "--population", "2", "--seconds", "10"]
    assert main([*argv, "--out", str(tmp_path)]) == 0
    doc = json.loads((tmp_path / "gait_optimize.json").read_text())
    (r,) = doc["results"]
    assert r["commanded_speed_m_s"] == 0.1 and doc["settings"]["generations"] == 1
    assert set(r["front_energy_per_m_j"]) == {"delta 40 deg", "every delta"}
    assert (tmp_path / "gait_optimize.png").stat().st_size > 10_000
    assert "x the front (every delta)" in capsys.readouterr().out
