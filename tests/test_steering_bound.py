"""The straight-swim bound on the steering convergence time (evaluation/steering_bound.py)."""

from __future__ import annotations

import math

import pytest

from agents.config import load_config
from evaluation import steering_bound
from evaluation.steering_bound import GaitLimits, straight_swim_bound

ENV_ID = "SnakePathFollowing-v0"
LIMITS = GaitLimits(speed_m_s=0.1, yaw_rate_rad_s=math.radians(45.0), turn_radius_m=0.05)


def test_facing_the_path_the_bound_is_the_straight_swim():
    # 2 m off on the left (+y), heading -90 deg: straight at the path, no turn first
    bound = straight_swim_bound(2.0, -math.pi / 2, 1.0, LIMITS, band_m=0.1)
    assert bound == pytest.approx((2.0 - 0.1 - 0.1) / 0.1, rel=1e-6)


def _continuous_minimum(first_turn_rad: float) -> float:
    """min over beta of (first_turn + beta) / r + 1.8 m / (v sin beta), by scipy."""
    from scipy.optimize import minimize_scalar

    def time(beta):
        return (first_turn_rad + beta) / LIMITS.yaw_rate_rad_s + 1.8 / (0.1 * math.sin(beta))

    return minimize_scalar(time, bounds=(0.1, math.pi / 2), method="bounded").fun


def test_along_the_path_the_bound_adds_the_turn_or_swims_obliquely():
    along = straight_swim_bound(2.0, 0.0, 1.0, LIMITS, band_m=0.1)
    # turning first and swimming at beta: slightly oblique beats the 20 s of a square approach
    assert along == pytest.approx(_continuous_minimum(0.0), rel=1e-3)
    assert 19.0 < along < 20.0
    # facing away (+90 deg) adds a quarter turn: 2 s
    away = straight_swim_bound(2.0, math.pi / 2, 1.0, LIMITS, band_m=0.1)
    assert away == pytest.approx(_continuous_minimum(math.pi / 2), rel=1e-3)
    assert away == pytest.approx(along + 2.0, rel=1e-3)
    # the right side mirrors the left
    assert straight_swim_bound(2.0, 0.0, -1.0, LIMITS, band_m=0.1) == pytest.approx(along)


def test_inside_the_turning_margin_only_the_turn_counts():
    bound = straight_swim_bound(0.15, 0.0, 1.0, LIMITS, band_m=0.1)
    assert 0.0 < bound <= 2.0 + 1e-9


@pytest.fixture(scope="module")
def steering_kwargs():
    return dict(load_config("configs/snake_steer_ppo.yaml").env.kwargs)


def test_measured_gait_limits_are_the_paper_gaits(steering_kwargs):
    limits = steering_bound.measure_gait(ENV_ID, steering_kwargs)
    # lateral undulation alpha 30 deg, omega 120 deg/s: ~0.14 m/s straight, and with phi_0 at
    # 30 deg it turns almost on the spot (docs/learning.md#a-bound-on-the-convergence-time)
    assert 0.12 < limits.speed_m_s < 0.16
    assert 35.0 < math.degrees(limits.yaw_rate_rad_s) < 60.0
    assert limits.turn_radius_m < 0.15


def test_paper_los_never_beats_the_bound(steering_kwargs, tmp_path):
    """LOS swims at the gait's speed, so it converges no sooner than the bound on any episode."""
    from swimbots_cli.evaluate import main as evaluate

    out = tmp_path / "los"
    args = ["--controller", "los", "--suite", "randomized", "--episodes", "1", "--no-baseline"]
    assert evaluate([*args, "--out", str(out)]) == 0
    limits = steering_bound.measure_gait(ENV_ID, steering_kwargs)
    bounds = steering_bound.suite_bounds(steering_kwargs, "randomized", 1, limits, ENV_ID)
    summary = steering_bound.compare(bounds, out)["los"]
    assert summary["episodes"] == 10
    assert summary["below_bound"] == 0
    assert 1.0 < summary["median_ratio"] < 3.0


def test_bad_inputs_are_one_line_errors(tmp_path, capsys):
    assert steering_bound.main(["--config", "configs/batoid_sensing_ppo.yaml"]) == 2
    assert "the bound needs a steering-only env" in capsys.readouterr().err
    assert steering_bound.main(["--compare", str(tmp_path)]) == 2
    assert "not an evaluation's metrics.json" in capsys.readouterr().err
