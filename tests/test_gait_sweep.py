"""The gait-sweep baseline: LOS over a grid of sinusoidal gaits, the front, its read-out."""

from __future__ import annotations

import json

import gymnasium as gym
import pytest

from agents.rollout import rollout
from baselines.gait_sweep import (
    SHIPPED_SWEEP,
    GaitPoint,
    SweepGaitLOS,
    best_energy_per_metre,
    front,
    gait_for_speed,
    load_front,
    main,
    measure_gait,
    plot,
)


def _point(speed, jpm, cross=0.01, gait="lateral"):
    return GaitPoint(gait, 30.0, 120.0, 40.0, speed, jpm, cross, False)


def test_front_keeps_the_gaits_no_faster_cheaper_gait_beats_and_that_hold_the_path():
    points = [
        _point(0.05, 20.0),
        _point(0.06, 25.0),  # beaten by the faster, cheaper one below
        _point(0.07, 24.0),
        _point(0.10, 40.0),
        _point(0.12, 30.0, cross=0.05),  # cheaper, but does not hold the path
        _point(0.15, 60.0, gait="eel"),
        _point(0.15, 70.0),  # as fast, dearer
    ]
    best = front(points)
    assert [(p.speed_m_s, p.energy_per_m_j) for p in best] == [
        (0.05, 20.0),
        (0.07, 24.0),
        (0.10, 40.0),
        (0.15, 60.0),
    ]
    assert best_energy_per_metre(0.085, best) == pytest.approx(32.0)
    assert best_energy_per_metre(0.15, best) == pytest.approx(60.0)
    with pytest.raises(ValueError, match="outside the gait front's range"):
        best_energy_per_metre(0.2, best)


def test_the_reference_gait_measures_like_the_env_episode():
    """Lateral undulation 30 deg, 120 deg/s with LOS from on the path: ~0.13 m/s, ~51 J/m
    (docs/tasks.md#gait-modulation), holding the path to about a centimetre."""
    p = measure_gait("lateral", 30.0, 120.0)
    assert p.speed_m_s == pytest.approx(0.131, abs=0.005)
    assert p.energy_per_m_j == pytest.approx(51.0, rel=0.05)
    assert p.holds_path and p.cross_track_m < 0.02


def test_quick_cli_writes_the_grid_the_front_and_the_plane(tmp_path):
    assert main(["--quick", "--out", str(tmp_path)]) == 0
    doc = json.loads((tmp_path / "gait_sweep.json").read_text())
    assert (tmp_path / "gait_sweep.png").stat().st_size > 10_000
    plot(doc, tmp_path / "with_policy.png", {"a policy": [(0.1, 40.0), (0.15, 50.0)]})
    assert (tmp_path / "with_policy.png").stat().st_size > 10_000
    assert len(doc["points"]) == 2 * 3 * 3
    best = load_front(tmp_path / "gait_sweep.json")
    speeds = [p["speed_m_s"] for p in best]
    energies = [p["energy_per_m_j"] for p in best]
    assert speeds == sorted(speeds) and energies == sorted(energies)
    lo, hi = doc["front_speed_range_m_s"]
    assert (lo, hi) == (speeds[0], speeds[-1])
    assert all(lo <= v <= hi for v in doc["commanded_speeds_m_s"])
    # Slower gaits cost less per metre: the slowest gait of the grid is on the front.
    assert lo == min(p["speed_m_s"] for p in doc["points"] if p["cross_track_m"] <= 0.03)


def test_a_larger_phase_lag_cruises_slowly_on_less_energy_than_the_shipped_front():
    """docs/tasks.md#the-phase-lag: lateral undulation at alpha 40 deg, omega 75 deg/s with
    delta 70 deg (outside the shipped sweep, which keeps delta at 40) cruises at ~0.045 m/s for
    ~15 J/m, about 0.7x the shipped front's J/m at that speed."""
    p = measure_gait("lateral", 40.0, 75.0, delta_deg=70.0)
    assert p.delta_deg == 70.0 and p.holds_path
    assert p.speed_m_s == pytest.approx(0.0445, abs=0.003)
    assert p.energy_per_m_j < 0.75 * best_energy_per_metre(p.speed_m_s, load_front(SHIPPED_SWEEP))


def test_gait_for_speed_reads_only_the_gaits_of_the_asked_phase_lag():
    """In a sweep over delta, the gait for a speed comes from the asked delta's own grid (the
    env's, for SweepGaitLOS), not from a cheaper gait at another delta."""
    points = [
        GaitPoint("lateral", 20.0, 60.0, delta, speed, jpm, 0.01, False)
        for delta, speed, jpm in ((40.0, 0.04, 20.0), (70.0, 0.04, 12.0))
    ] + [
        GaitPoint("lateral", 20.0, 90.0, delta, speed, jpm, 0.01, False)
        for delta, speed, jpm in ((40.0, 0.06, 30.0), (70.0, 0.06, 18.0))
    ]
    assert gait_for_speed(0.05, points, "lateral") == pytest.approx((20.0, 75.0, 25.0))
    assert gait_for_speed(0.05, points, "lateral", 70.0) == pytest.approx((20.0, 75.0, 15.0))
    with pytest.raises(ValueError, match="delta 50 deg"):
        gait_for_speed(0.05, points, "lateral", 50.0)


@pytest.mark.parametrize(
    "argv",
    [
        ["--alpha-deg", "30:10:5"],
        ["--omega-deg-s", "fast"],
        ["--gaits", "crawl"],
        ["--seconds", "0"],
        ["--delta-deg", "40"],
    ],
)
def test_cli_rejects_bad_input_with_exit_2(argv, tmp_path):
    with pytest.raises(SystemExit) as exit_:
        main([*argv, "--out", str(tmp_path)])
    assert exit_.value.code == 2


GAIT_TRACK = {
    "gait": "lateral",
    "modulate_frequency": True,
    "modulate_amplitude": True,
    "omega_range_deg_s": (60.0, 180.0),
    "alpha_range_deg": (15.0, 45.0),
}


def test_the_shipped_sweeps_gait_for_a_speed_costs_what_the_front_says():
    doc = json.loads(SHIPPED_SWEEP.read_text())
    for v in doc["commanded_speeds_m_s"]:
        alpha, omega, jpm = gait_for_speed(v, doc["points"], "lateral")
        assert 15.0 <= alpha <= 45.0 and 60.0 <= omega <= 180.0
        assert jpm == pytest.approx(best_energy_per_metre(v, doc["front"]), rel=0.03)
    with pytest.raises(ValueError, match="reaches"):
        gait_for_speed(0.5, doc["points"], "lateral")


def test_sweep_gait_los_holds_the_commanded_speed_at_the_fronts_cost():
    """The classical answer as a policy: from on the path at 0.1 m/s it swims within 2 % of
    v* for what the front predicts (interpolated gait measured again: within 3 %)."""
    env = gym.make(
        "SnakePathFollowing-v0",
        **GAIT_TRACK,
        commanded_speed=0.1,
        start_offset_range=(0.0, 0.0),
        start_heading_max_deg=0.0,
        max_episode_seconds=60.0,
    )
    m = rollout(env, SweepGaitLOS(env), seed=0).metrics
    assert abs(m["speed_error_frac"]) < 0.02
    front_jpm = best_energy_per_metre(0.1, load_front(SHIPPED_SWEEP))
    assert m["steady_state_energy_per_m_j"] == pytest.approx(front_jpm, rel=0.03)
    assert m["steady_state_mean_abs_cross_track_m"] < 0.02
    with pytest.raises(ValueError, match="needs an env with a commanded speed"):
        SweepGaitLOS(gym.make("SnakePathFollowing-v0", modulate_frequency=True))
