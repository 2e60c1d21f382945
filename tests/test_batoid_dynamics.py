"""Batoid 3-DOF body (docs/batoid.md#body-model): drag, forms, Jacobians, yaw sign, batching."""

from __future__ import annotations

import math

import numpy as np
import pytest

from envs.batoid.dynamics import (
    DPSI,
    DX,
    DY,
    PSI,
    BatoidBody,
    body_velocity,
    nominal_fin_force,
    straight_line_jacobians,
    surge_speed,
)
from envs.batoid.fin_law import slip_thrust
from envs.batoid.params import BodyParams


def random_states(rng: np.random.Generator, n: int, psi: float | None = None) -> np.ndarray:
    y = np.empty((n, 6))
    y[:, [0, 2]] = rng.uniform(-5, 5, (n, 2))
    y[:, [DX, DY]] = rng.uniform(-0.3, 0.3, (n, 2))
    y[:, PSI] = rng.uniform(-math.pi, math.pi, n) if psi is None else psi
    y[:, DPSI] = rng.uniform(-1, 1, n)
    return y


@pytest.mark.parametrize("drag_form", ["thesis", "body"])
def test_drag_opposes_motion(drag_form):
    rng = np.random.default_rng(0)
    p = BodyParams()
    y = random_states(rng, 500)
    d = BatoidBody(p, drag_form).derivative(y, np.zeros((500, 2)))
    # Kinetic energy only decreases without fin forces.
    power = p.total_mass * (y[:, DX] * d[:, DX] + y[:, DY] * d[:, DY])
    power += p.I_zz * y[:, DPSI] * d[:, DPSI]
    assert np.all(power < 0)
    assert np.all(y[:, DPSI] * d[:, DPSI] <= 0)
    if drag_form == "thesis":  # ground-frame drag: each component opposes its velocity
        assert np.all(y[:, DX] * d[:, DX] <= 0) and np.all(y[:, DY] * d[:, DY] <= 0)


@pytest.mark.parametrize("phi", [0.0, 0.3])
def test_thesis_and_body_forms_agree_at_zero_heading(phi):
    rng = np.random.default_rng(1)
    p = BodyParams(phi=phi)
    y = random_states(rng, 200, psi=0.0)
    forces = rng.uniform(0, 2, (200, 2))
    thesis = BatoidBody(p, "thesis").derivative(y, forces)
    body = BatoidBody(p, "body").derivative(y, forces)
    np.testing.assert_allclose(thesis, body, rtol=1e-12, atol=1e-15)
    # ... and differ once turned.
    y[:, PSI] = 0.7
    assert not np.allclose(
        BatoidBody(p, "thesis").derivative(y, forces), BatoidBody(p, "body").derivative(y, forces)
    )


@pytest.mark.parametrize("drag_form", ["thesis", "body"])
@pytest.mark.parametrize("phi", [0.0, 0.25])
@pytest.mark.parametrize("v0", [0.05, 0.15, 0.21])
def test_analytic_jacobians_match_central_differences(drag_form, phi, v0):
    p = BodyParams(phi=phi)
    body = BatoidBody(p, drag_form)
    u0 = nominal_fin_force(p, v0)
    x0 = np.array([1.5, v0, -2.0, 0.0, 0.0, 0.0])
    f0 = np.array([u0, u0])
    np.testing.assert_allclose(
        body.derivative(x0[None], f0[None])[0, [DX, DY, DPSI]], 0, atol=1e-15
    )
    a, b = straight_line_jacobians(p, v0, drag_form)
    h = 1e-7
    eye6, eye2 = np.eye(6) * h, np.eye(2) * h
    f = body.derivative
    a_fd = (f(x0 + eye6, np.tile(f0, (6, 1))) - f(x0 - eye6, np.tile(f0, (6, 1)))).T / (2 * h)
    b_fd = (f(np.tile(x0, (2, 1)), f0 + eye2) - f(np.tile(x0, (2, 1)), f0 - eye2)).T / (2 * h)
    np.testing.assert_allclose(a, a_fd, rtol=1e-6, atol=1e-6 * np.abs(a).max())
    np.testing.assert_allclose(b, b_fd, rtol=1e-6, atol=1e-6 * np.abs(b).max())


def _fin_law_inputs(rng: np.random.Generator, n: int) -> tuple[np.ndarray, ...]:
    """States with surge speeds of both signs (a third at rest: the thrust law's kink and,
    at psi = 0, the thesis drag's), fin-law coefficients, a fifth in force mode (1/U = 0)."""
    y = random_states(rng, n)
    y[: n // 3, [DX, DY, DPSI]] = 0.0
    y[: n // 6, PSI] = 0.0
    stall = rng.uniform(0.0, 0.5, (n, 2))
    inv_slip = rng.uniform(0.0, 6.0, (n, 2))
    inv_slip[-n // 5 :] = 0.0
    return y, stall, inv_slip


def _central_differences(fn, y: np.ndarray, h: float) -> np.ndarray:
    """d fn(y) / dy (B, 6, 6) by central differences of a batched fn (B, 6) -> (B, 6)."""
    cols = [(fn(y + h * e) - fn(y - h * e)) / (2 * h) for e in np.eye(6)]
    return np.stack(cols, axis=2)


@pytest.mark.parametrize("drag_form", ["thesis", "body"])
def test_fin_law_slopes_match_central_differences(drag_form):
    """The analytic slopes of the fin-law model, away from and at its kinks (where central
    differences carry an O(h) error from the curvature on the one side)."""
    body = BatoidBody(drag_form=drag_form)
    y, stall, inv_slip = _fin_law_inputs(np.random.default_rng(4), 300)
    derivative, jac = body.fin_law_linearization(y, stall, inv_slip)
    forces = np.column_stack(
        [slip_thrust(stall[:, i], inv_slip[:, i], surge_speed(y)) for i in (0, 1)]
    )
    np.testing.assert_allclose(derivative, body.derivative(y, forces), rtol=1e-12, atol=1e-15)
    fd = _central_differences(lambda z: body.fin_law_linearization(z, stall, inv_slip)[0], y, 1e-7)
    at_rest = np.arange(len(y)) < len(y) // 3
    np.testing.assert_allclose(jac[~at_rest], fd[~at_rest], rtol=1e-6, atol=1e-7)
    np.testing.assert_allclose(jac[at_rest], fd[at_rest], atol=1e-5)


@pytest.mark.parametrize("drag_form", ["thesis", "body"])
def test_linearized_step_is_the_step_and_its_jacobian(drag_form):
    """step_fin_law_linearized advances exactly as step_fin_law and returns the Jacobian of
    the 10-substep advance (checked against central differences of the step)."""
    body = BatoidBody(drag_form=drag_form)
    y, stall, inv_slip = _fin_law_inputs(np.random.default_rng(5), 120)
    dt, n_steps = 0.025, 10

    def step(z):
        z = z.copy()
        body.step_fin_law(z, stall, inv_slip, dt, n_steps)
        return z

    advanced = y.copy()
    jac = body.step_fin_law_linearized(advanced, stall, inv_slip, dt, n_steps)
    np.testing.assert_array_equal(advanced, step(y))
    np.testing.assert_allclose(jac, _central_differences(step, y, 1e-6), rtol=1e-6, atol=1e-7)


def test_nominal_force_balances_surge_drag():
    p = BodyParams(phi=0.2)
    v0 = 0.15
    u0 = nominal_fin_force(p, v0)
    assert 2 * u0 * math.cos(p.phi) == pytest.approx(0.5 * p.rho * p.C_D * p.A_x * v0**2)


def test_differential_thrust_yaws_towards_the_weaker_fin():
    body = BatoidBody()
    y = np.array([[0.0, 0.1, 0.0, 0.0, 0.0, 0.0]])
    d = body.derivative(y, np.array([[0.0, 0.1]]))
    assert d[0, DPSI] > 0  # right fin stronger: turns left (counter-clockwise)
    assert d[0, DPSI] == pytest.approx(0.2 * 0.1 / 0.25)
    y = body.step(y, np.array([[0.0, 0.1]]), 0.01, 1000)
    assert y[0, PSI] > 0 and y[0, 2] > 0  # heading and path both turned left
    y = body.step(np.zeros((1, 6)), np.array([[0.1, 0.0]]), 0.01, 300)
    assert y[0, PSI] < 0


def test_batch_rows_are_independent_and_callable_forces_match_arrays():
    rng = np.random.default_rng(2)
    body = BatoidBody()
    y = random_states(rng, 8)
    forces = rng.uniform(0, 1, (8, 2))
    batch = body.step(y, forces, 0.01, 50)
    for i in range(8):
        np.testing.assert_allclose(
            body.step(y[i : i + 1], forces[i : i + 1], 0.01, 50)[0], batch[i]
        )
    np.testing.assert_allclose(body.step(y, lambda s: forces, 0.01, 50), batch)
    assert np.all(np.isfinite(batch))


def test_body_velocity_rotates_into_the_body_frame():
    y = np.array([[0.0, 0.0, 0.0, 0.2, math.pi / 2, 0.0]])
    surge, sway = body_velocity(y)
    assert surge[0] == pytest.approx(0.2) and sway[0] == pytest.approx(0.0, abs=1e-15)


def test_parameters_are_validated():
    with pytest.raises(ValueError, match="BodyParams.C_D"):
        BodyParams(C_D=0.0)
    with pytest.raises(ValueError, match="BodyParams.phi"):
        BodyParams(phi=2.0)
    with pytest.raises(ValueError, match="BodyParams.m"):
        BodyParams(m=float("nan"))
    with pytest.raises(ValueError, match="drag_form"):
        BatoidBody(drag_form="ground")


@pytest.mark.parametrize("drag_form", ["thesis", "body"])
def test_compiled_fin_law_step_matches_the_thrust_map_path(drag_form):
    """The env's compiled ``step_fin_law`` integrates the same thing as ``step`` driven by
    ``FinThrustMap.force_law`` (the path the thrust-map facts are tested on)."""
    from envs.batoid.thrust import FinThrustMap

    rng = np.random.default_rng(3)
    state = random_states(rng, 8)
    amplitude = np.radians(rng.uniform(0.0, 30.0, (8, 2)))
    frequency = rng.uniform(0.8, 2.0, (8, 2))
    thrust_map = FinThrustMap()
    body = BatoidBody(drag_form=drag_form)
    expected = body.step(state, thrust_map.force_law(amplitude, frequency), 0.025, 40)
    compiled = state.copy()
    body.step_fin_law(compiled, *thrust_map.law_coefficients(amplitude, frequency), 0.025, 40)
    np.testing.assert_allclose(compiled, expected, rtol=0, atol=1e-12)
