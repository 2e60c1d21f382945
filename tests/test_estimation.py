"""Batoid EKF: Jacobian, missing fixes, and consistency / accuracy on seeded course runs.

The accuracy thresholds are the targets of the sensing work: position RMS error at GPS rate
at most the GPS noise sigma, heading RMS error at most 3 deg, and NEES consistent (its
average over the runs and GPS epochs inside the two-sided 95 % chi-square interval of a
consistent filter). Each course is run with 20 seeds (LQR on the estimate, actuator errors
and every sensor imperfection on).
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from scipy.linalg import expm

from envs.batoid.dynamics import BatoidBody, straight_line_jacobians
from envs.batoid.ekf import BatoidEKF, EKFConfig
from envs.batoid.params import BodyParams
from envs.batoid.sensors import SensorConfig, SensorModel
from estimation import __main__ as estimation_cli
from estimation.closed_loop import run_course
from estimation.validation import consistency

SEEDS = list(range(20))
COURSES = ("line", "square", "zigzag")
GPS_RATE = SensorConfig().gps_rate_hz


@pytest.mark.parametrize(
    ("field", "value"),
    [
        ("yaw_acceleration_noise", -1.0),
        ("acceleration_noise", 0.0),
        ("initial_speed_std", float("nan")),
    ],
)
def test_config_errors_name_the_field(field, value):
    with pytest.raises(ValueError, match=f"^{field} must"):
        EKFConfig(**{field: value})


def test_step_jacobian_is_the_linearized_flow():
    """At the free-swimming equilibrium of a symmetric gait (thrust balancing the drag at
    u*), the step's Jacobian is expm(A T): A the analytic straight-line linearization at u*
    plus the thrust's slope with the surge speed (B dF/du)."""
    params = BodyParams()
    period = 0.25
    ekf = BatoidEKF(1, period, body=BatoidBody(params))
    amplitude, frequency = math.radians(30.0), 1.4
    u_star = float(ekf.thrust_map.equilibrium_speed(amplitude, frequency))
    state = np.array([[0.0, u_star, 0.0, 0.0, 0.0, 0.0]])
    stall, inv_slip = ekf.thrust_map.law_coefficients(np.full((1, 2), amplitude), frequency)
    nxt = state.copy()
    jac = ekf.body.step_fin_law_linearized(nxt, stall, inv_slip, ekf.dt, ekf.n_substeps)
    np.testing.assert_allclose(nxt[0, 1], u_star, atol=1e-9)  # an equilibrium
    a, b = straight_line_jacobians(params, u_star)
    dforce_du = -2.0 * stall[0] * (1.0 - u_star * inv_slip[0]) * inv_slip[0]  # per fin
    a[:, 1] += b @ dforce_du  # surge speed = dx at psi = 0
    np.testing.assert_allclose(jac[0], expm(a * period), atol=1e-6)


def test_missing_fix_gives_no_position_gain_and_the_uncertainty_grows():
    b, period = 2, 0.25
    sensors = SensorModel(SensorConfig(), b, period)
    state, z = np.zeros((b, 6)), np.zeros((b, 2))
    ekf = BatoidEKF(b, period)
    ekf.reset(sensors.reset(np.arange(b), [0, 1], state, z, z, z))
    before = ekf.covariance[:, 0, 0].copy()
    m = sensors.measure(state, z, z, z)  # step 1: between fixes
    assert not m.gps_valid.any() and np.isnan(m.gps).all()
    ekf.update(m)
    assert np.all(np.isfinite(ekf.mean))
    assert np.all(ekf.covariance[:, 0, 0] >= before)
    with pytest.raises(ValueError, match="GPS fix"):
        ekf.reset(m)


@pytest.fixture(scope="module", params=COURSES)
def course_runs(request):
    return run_course(request.param, SEEDS, "estimate")


def test_estimator_is_consistent_and_accurate(course_runs):
    stats = consistency(course_runs, GPS_RATE)
    lo, hi = stats["nees_bounds_all_runs"]
    assert lo <= stats["mean_nees"] <= hi, stats
    # Epochs are correlated over tens of seconds, so the fraction of epochs whose 20-run
    # average is inside the bounds spreads widely around its nominal 0.95 (0.72-0.94 measured
    # on seeds 0-59 in groups of 20); 0.6 flags a filter that is inconsistent most of the time.
    assert stats["fraction_epochs_inside_bounds"] >= 0.6, stats
    assert stats["position_rms_m"] <= SensorConfig().gps_noise_std, stats
    assert stats["heading_rms_deg"] <= 3.0, stats


def test_overconfident_filter_fails_the_consistency_check():
    """The check can fail: a filter that believes the GPS three times better than it is."""
    believed = SensorConfig(gps_noise_std=SensorConfig().gps_noise_std / 3)
    wrong = consistency(
        run_course("line", SEEDS[:10], "estimate", believed_sensors=believed), GPS_RATE
    )
    assert wrong["mean_nees"] > wrong["nees_bounds_all_runs"][1], wrong


def test_lqr_on_the_estimate_costs_little_without_actuator_errors():
    """With the fins as calibrated, the thesis's loop (LQR on the estimate) completes every
    course like the LQR on the true state, with corner overshoot within 0.5 m of it."""
    for course in ("square", "zigzag"):
        runs = {
            fb: run_course(course, SEEDS[:5], fb, actuator_errors=False)
            for fb in ("true", "estimate")
        }
        for fb, episodes in runs.items():
            assert all(ep.metrics["completed"] for ep in episodes), (course, fb)
        overshoot = {
            fb: np.mean([ep.metrics["mean_corner_overshoot_m"] for ep in eps])
            for fb, eps in runs.items()
        }
        assert math.isclose(overshoot["true"], overshoot["estimate"], abs_tol=0.5), overshoot


@pytest.mark.parametrize(
    "argv", [["--courses", "circle"], ["--seeds", "0"], ["--first-seed", "-1"], ["--bogus"]]
)
def test_command_line_rejects_bad_input_with_exit_code_2(argv, capsys):
    with pytest.raises(SystemExit) as exc:
        estimation_cli.main(argv)
    assert exc.value.code == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "error" in err[0]


def test_command_line_json(capsys):
    assert estimation_cli.main(["--courses", "line", "--seeds", "1", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert set(out["line"]) == {"true", "estimate"}
    assert out["line"]["estimate"]["estimator"]["nees_dof"] == 9
