"""3-DOF surface model of the batoid body (surge, sway, yaw), batched over a leading axis.

Model: docs/batoid.md#body-model (thesis 2.4.1, appendix C). State of one robot, in the
ground frame::

    x = [x, dx, y, dy, psi, dpsi]          input u = [F_L, F_R] (fin forces, N)

arrays of shape (B, 6) and (B, 2). With ``M = m + m_a``, ``k = rho C_D / 2``:

    M ddx     = F_L cos(psi - phi) + F_R cos(psi + phi) - k (A_x|cos psi| + A_y|sin psi|) dx|dx|
    M ddy     = F_L sin(psi - phi) + F_R sin(psi + phi) - k (A_x|sin psi| + A_y|cos psi|) dy|dy|
    I_zz ddpsi = R (F_R - F_L) - k A_psi dpsi|dpsi|

(``drag_form="thesis"``, the default; the drag is signed so it always opposes motion). The
``"body"`` form applies the drag in the body frame instead, ``-k A_x u|u|`` in surge and
``-k A_y v|v|`` in sway with ``(u, v)`` the body-frame velocity; both agree at psi = 0.

The right-hand side is compiled with numba (one loop over the batch): a single-robot RK4 step
through :func:`envs.common.integrators.rk4_step` costs ~8 us this way against ~80 us in plain
numpy (most of what is left is the integrator's own array arithmetic), ~25 us when the forces
come from the thrust map at every stage (:meth:`envs.batoid.thrust.FinThrustMap.force_law`).
:func:`straight_line_jacobians` gives the analytic linearization about straight-line motion
that the LQR uses (docs/controllers.md#linearization); :meth:`BatoidBody.step_fin_law_linearized`
the Jacobian of a whole compiled step, carried through its RK4 stages with the model's
analytic slopes, that the EKF propagates its covariance with (docs/sensing.md#the-estimator).
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
from numba import njit

from envs.batoid.fin_law import fin_thrust, fin_thrust_slope
from envs.batoid.params import BodyParams
from envs.common.integrators import rk4_step

DRAG_FORMS = {"thesis": 0, "body": 1}
STATE_SIZE = 6
# State indices.
X, DX, Y, DY, PSI, DPSI = range(STATE_SIZE)
# The state entries the slopes of the fin-law model depend on through the surge speed.
_SLOPE_COLUMNS = (DX, DY, PSI)
# Order of the packed parameter vector of the compiled kernel.
P_M, P_K, P_AX, P_AY, P_APSI, P_IZZ, P_R, P_PHI = range(8)

# Fin forces: an array (B, 2) held over the step, or a function of the state (e.g. a thrust
# map evaluated at the current surge speed, see envs.batoid.thrust.FinThrustMap.force_law).
ForceInput = np.ndarray | Callable[[np.ndarray], np.ndarray]
# What the compiled RK4 gets when no Jacobian of the step is wanted.
_NO_SENSITIVITY = np.empty((0, STATE_SIZE, STATE_SIZE))


def _check_drag_form(drag_form: str) -> int:
    if drag_form not in DRAG_FORMS:
        raise ValueError(f"drag_form must be one of {sorted(DRAG_FORMS)} (got {drag_form!r})")
    return DRAG_FORMS[drag_form]


def parameter_vector(params: BodyParams) -> np.ndarray:
    """Packed scalars for the compiled kernel (order fixed by the ``P_*`` indices)."""
    return np.array(
        [
            params.total_mass,
            params.drag_factor,
            params.A_x,
            params.A_y,
            params.A_psi,
            params.I_zz,
            params.R,
            params.phi,
        ]
    )


@njit(cache=True)
def _robot_derivative(y, f_l, f_r, P, drag_form, out):
    """dx/dt of the body model for one robot's state ``y`` (6,) and fin forces into ``out``."""
    M = P[P_M]
    k = P[P_K]
    a_x = P[P_AX]
    a_y = P[P_AY]
    phi = P[P_PHI]
    dx = y[DX]
    dy = y[DY]
    psi = y[PSI]
    dpsi = y[DPSI]
    c = math.cos(psi)
    s = math.sin(psi)
    if drag_form == 0:
        # Thesis form: ground-frame drag with orientation-weighted areas.
        fx = f_l * math.cos(psi - phi) + f_r * math.cos(psi + phi)
        fx -= k * (a_x * abs(c) + a_y * abs(s)) * dx * abs(dx)
        fy = f_l * math.sin(psi - phi) + f_r * math.sin(psi + phi)
        fy -= k * (a_x * abs(s) + a_y * abs(c)) * dy * abs(dy)
    else:
        # Body form: fin forces (cos phi, -+sin phi) and drag in the body frame, rotated.
        u = dx * c + dy * s
        v = -dx * s + dy * c
        fu = (f_l + f_r) * math.cos(phi) - k * a_x * u * abs(u)
        fv = (f_r - f_l) * math.sin(phi) - k * a_y * v * abs(v)
        fx = fu * c - fv * s
        fy = fu * s + fv * c
    out[X] = dx
    out[DX] = fx / M
    out[Y] = dy
    out[DY] = fy / M
    out[PSI] = dpsi
    out[DPSI] = (P[P_R] * (f_r - f_l) - k * P[P_APSI] * dpsi * abs(dpsi)) / P[P_IZZ]


@njit(cache=True)
def _derivative_kernel(y, forces, P, drag_form, out):
    """dx/dt of the body model for every row of ``y`` into ``out``."""
    for b in range(y.shape[0]):
        _robot_derivative(y[b], forces[b, 0], forces[b, 1], P, drag_form, out[b])


@njit(cache=True)
def _fin_law_derivative(y, stall, inv_slip, P, drag_form, out):
    """As above with the fin thrust law :func:`envs.batoid.fin_law.fin_thrust` at the current
    surge speed u (U = inf, i.e. inv_slip = 0, holds a force constant)."""
    u = y[DX] * math.cos(y[PSI]) + y[DY] * math.sin(y[PSI])
    f_l = fin_thrust(stall[0], inv_slip[0], u)
    f_r = fin_thrust(stall[1], inv_slip[1], u)
    _robot_derivative(y, f_l, f_r, P, drag_form, out)


@njit(cache=True)
def _abs_slope(x):
    """d|x|/dx, 0 at the kink x = 0 (the mean of the one-sided slopes)."""
    if x > 0.0:
        return 1.0
    if x < 0.0:
        return -1.0
    return 0.0


@njit(cache=True)
def _fin_law_jacobian(y, stall, inv_slip, P, drag_form, jac):
    """d/dy (6, 6) of :func:`_fin_law_derivative` into ``jac``.

    The thrust enters through the surge speed u = dx cos psi + dy sin psi, whose partials over
    (dx, dy, psi) are (cos psi, sin psi, v) with v the sway speed. At the C0 kinks (u = 0 in
    the thrust law, cos psi = 0 or sin psi = 0 in the thesis drag) the slope is the mean of the
    one-sided ones, as central differences give.
    """
    M = P[P_M]
    k = P[P_K]
    a_x = P[P_AX]
    a_y = P[P_AY]
    phi = P[P_PHI]
    dx = y[DX]
    dy = y[DY]
    psi = y[PSI]
    c = math.cos(psi)
    s = math.sin(psi)
    u = dx * c + dy * s
    v = -dx * s + dy * c
    f_l = fin_thrust(stall[0], inv_slip[0], u)
    f_r = fin_thrust(stall[1], inv_slip[1], u)
    g_l = fin_thrust_slope(stall[0], inv_slip[0], u)
    g_r = fin_thrust_slope(stall[1], inv_slip[1], u)
    du = (c, s, v)  # du / d(dx, dy, psi)
    jac[:, :] = 0.0
    jac[X, DX] = 1.0
    jac[Y, DY] = 1.0
    jac[PSI, DPSI] = 1.0
    if drag_form == 0:
        c_l = math.cos(psi - phi)
        c_r = math.cos(psi + phi)
        s_l = math.sin(psi - phi)
        s_r = math.sin(psi + phi)
        thrust_x = g_l * c_l + g_r * c_r  # d(thrust along x) / du
        thrust_y = g_l * s_l + g_r * s_r
        for i in range(3):
            jac[DX, _SLOPE_COLUMNS[i]] = thrust_x * du[i] / M
            jac[DY, _SLOPE_COLUMNS[i]] = thrust_y * du[i] / M
        area_x = a_x * abs(c) + a_y * abs(s)
        area_y = a_x * abs(s) + a_y * abs(c)
        d_area_x = -a_x * _abs_slope(c) * s + a_y * _abs_slope(s) * c  # d area_x / d psi
        d_area_y = a_x * _abs_slope(s) * c - a_y * _abs_slope(c) * s
        jac[DX, DX] -= 2.0 * k * area_x * abs(dx) / M
        jac[DY, DY] -= 2.0 * k * area_y * abs(dy) / M
        jac[DX, PSI] -= (f_l * s_l + f_r * s_r + k * d_area_x * dx * abs(dx)) / M
        jac[DY, PSI] += (f_l * c_l + f_r * c_r - k * d_area_y * dy * abs(dy)) / M
    else:
        fu = (f_l + f_r) * math.cos(phi) - k * a_x * u * abs(u)
        fv = (f_r - f_l) * math.sin(phi) - k * a_y * v * abs(v)
        dfu_du = (g_l + g_r) * math.cos(phi) - 2.0 * k * a_x * abs(u)
        dfv_du = (g_r - g_l) * math.sin(phi)
        dfv_dv = -2.0 * k * a_y * abs(v)
        dv = (-s, c, -u)  # dv / d(dx, dy, psi)
        for i in range(3):
            dfu = dfu_du * du[i]
            dfv = dfv_du * du[i] + dfv_dv * dv[i]
            jac[DX, _SLOPE_COLUMNS[i]] = (dfu * c - dfv * s) / M
            jac[DY, _SLOPE_COLUMNS[i]] = (dfu * s + dfv * c) / M
        jac[DX, PSI] -= (fu * s + fv * c) / M  # the body frame turning with psi
        jac[DY, PSI] += (fu * c - fv * s) / M
    yaw = P[P_R] * (g_r - g_l) / P[P_IZZ]
    for i in range(3):
        jac[DPSI, _SLOPE_COLUMNS[i]] = yaw * du[i]
    jac[DPSI, DPSI] = -2.0 * k * P[P_APSI] * abs(y[DPSI]) / P[P_IZZ]


@njit(cache=True)
def _fin_law_linearization_kernel(y, stall, inv_slip, P, drag_form, out, jac):
    """:func:`_fin_law_derivative` and :func:`_fin_law_jacobian` of every row of ``y``."""
    for b in range(y.shape[0]):
        _fin_law_derivative(y[b], stall[b], inv_slip[b], P, drag_form, out[b])
        _fin_law_jacobian(y[b], stall[b], inv_slip[b], P, drag_form, jac[b])


@njit(cache=True)
def _stage_tangent(y, sens, d_prev, h, stall, inv_slip, P, drag_form, jac, out):
    """out = J(y) (sens + h d_prev): how an RK4 stage's slope at ``y`` = start + h * (previous
    slope) moves with the step's start. J's structure is used: the position rows copy the
    velocities and no slope depends on the position, so only the velocity and heading rows of
    the stage's sensitivity enter."""
    _fin_law_jacobian(y, stall, inv_slip, P, drag_form, jac)
    for j in range(STATE_SIZE):
        s_dx = sens[DX, j] + h * d_prev[DX, j]
        s_dy = sens[DY, j] + h * d_prev[DY, j]
        s_psi = sens[PSI, j] + h * d_prev[PSI, j]
        s_dpsi = sens[DPSI, j] + h * d_prev[DPSI, j]
        out[X, j] = s_dx
        out[Y, j] = s_dy
        out[PSI, j] = s_dpsi
        for i in (DX, DY, DPSI):
            out[i, j] = (
                jac[i, DX] * s_dx + jac[i, DY] * s_dy + jac[i, PSI] * s_psi + jac[i, DPSI] * s_dpsi
            )


@njit(cache=True)
def _rk4_fin_law(state, sensitivity, stall, inv_slip, P, drag_form, dt, n_steps):
    """Classical RK4 of every robot in place, fin thrust re-evaluated at each stage.

    If ``sensitivity`` has a row per robot (B, 6, 6), it receives the Jacobian of the whole
    advance, d state_end / d state_start: the tangent of the same stages, carried alongside
    (exact for the discrete step; an empty (0, 6, 6) array skips it). The state's arithmetic
    is the same either way.
    """
    tangent = sensitivity.shape[0] == state.shape[0]
    k1 = np.empty(STATE_SIZE)
    k2 = np.empty(STATE_SIZE)
    k3 = np.empty(STATE_SIZE)
    k4 = np.empty(STATE_SIZE)
    yt = np.empty(STATE_SIZE)
    shape = (STATE_SIZE, STATE_SIZE)
    jac = np.empty(shape)
    d1, d2, d3, d4 = np.empty(shape), np.empty(shape), np.empty(shape), np.empty(shape)
    for b in range(state.shape[0]):
        y = state[b]
        sens = sensitivity[b] if tangent else jac  # (unused without a tangent: one type for numba)
        if tangent:
            for i in range(STATE_SIZE):
                for j in range(STATE_SIZE):
                    sens[i, j] = 1.0 if i == j else 0.0
        for _ in range(n_steps):
            _fin_law_derivative(y, stall[b], inv_slip[b], P, drag_form, k1)
            if tangent:
                _stage_tangent(y, sens, sens, 0.0, stall[b], inv_slip[b], P, drag_form, jac, d1)
            for i in range(STATE_SIZE):
                yt[i] = y[i] + 0.5 * dt * k1[i]
            _fin_law_derivative(yt, stall[b], inv_slip[b], P, drag_form, k2)
            if tangent:
                _stage_tangent(yt, sens, d1, 0.5 * dt, stall[b], inv_slip[b], P, drag_form, jac, d2)
            for i in range(STATE_SIZE):
                yt[i] = y[i] + 0.5 * dt * k2[i]
            _fin_law_derivative(yt, stall[b], inv_slip[b], P, drag_form, k3)
            if tangent:
                _stage_tangent(yt, sens, d2, 0.5 * dt, stall[b], inv_slip[b], P, drag_form, jac, d3)
            for i in range(STATE_SIZE):
                yt[i] = y[i] + dt * k3[i]
            _fin_law_derivative(yt, stall[b], inv_slip[b], P, drag_form, k4)
            if tangent:
                _stage_tangent(yt, sens, d3, dt, stall[b], inv_slip[b], P, drag_form, jac, d4)
            for i in range(STATE_SIZE):
                y[i] += dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])
            if tangent:
                for i in range(STATE_SIZE):
                    for j in range(STATE_SIZE):
                        sens[i, j] += (
                            dt / 6.0 * (d1[i, j] + 2.0 * d2[i, j] + 2.0 * d3[i, j] + d4[i, j])
                        )


def surge_speed(state: np.ndarray) -> np.ndarray:
    """Body-frame surge speed u = dx cos(psi) + dy sin(psi) [m/s], shape (B,)."""
    psi = state[:, PSI]
    return state[:, DX] * np.cos(psi) + state[:, DY] * np.sin(psi)


def body_velocity(state: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Surge and sway speeds (u, v) in the body frame [m/s], each of shape (B,)."""
    psi = state[:, PSI]
    return surge_speed(state), -state[:, DX] * np.sin(psi) + state[:, DY] * np.cos(psi)


class BatoidBody:
    """The compiled body model for one parameter set and drag form, batched over robots."""

    def __init__(self, params: BodyParams | None = None, drag_form: str = "thesis") -> None:
        self.params = params or BodyParams()
        self.drag_form = drag_form
        self._form = _check_drag_form(drag_form)
        self._P = parameter_vector(self.params)

    def derivative(self, state: np.ndarray, forces: np.ndarray) -> np.ndarray:
        """dx/dt, shape (B, 6), for states (B, 6) and fin forces (B, 2) [N]."""
        out = np.empty_like(state)
        _derivative_kernel(state, forces, self._P, self._form, out)
        return out

    def step(
        self, state: np.ndarray, forces: ForceInput, dt: float, n_steps: int = 1
    ) -> np.ndarray:
        """The state after ``n_steps`` RK4 steps of ``dt`` seconds (``state`` is not modified).

        ``forces`` is a (B, 2) array held constant, or a function of the state evaluated at
        every RK4 stage (speed-dependent fin thrust).
        """
        if callable(forces):
            force_of = forces

            def rhs(_t: float, y: np.ndarray) -> np.ndarray:
                return self.derivative(y, force_of(y))
        else:
            held = np.ascontiguousarray(forces, dtype=float)

            def rhs(_t: float, y: np.ndarray) -> np.ndarray:
                return self.derivative(y, held)

        y = np.asarray(state, dtype=float)
        for i in range(n_steps):
            y = rk4_step(rhs, i * dt, y, dt)
        return y

    def step_fin_law(
        self,
        state: np.ndarray,
        stall: np.ndarray,
        inv_slip: np.ndarray,
        dt: float,
        n_steps: int = 1,
    ) -> None:
        """Advance ``state`` (B, 6) in place by ``n_steps`` compiled RK4 steps.

        Each fin pushes ``stall * (1 - u+ * inv_slip)+^2`` at the current surge speed u
        (the thrust map's law for a gait held over the steps, see
        :meth:`envs.batoid.thrust.FinThrustMap.law_coefficients`); ``inv_slip = 0`` holds
        the force ``stall`` constant (force mode). Same scheme as :meth:`step`, compiled.
        """
        self._advance_fin_law(state, _NO_SENSITIVITY, stall, inv_slip, dt, n_steps)

    def step_fin_law_linearized(
        self,
        state: np.ndarray,
        stall: np.ndarray,
        inv_slip: np.ndarray,
        dt: float,
        n_steps: int = 1,
    ) -> np.ndarray:
        """:meth:`step_fin_law` (``state`` advanced in place, bit for bit the same) and the
        Jacobian of the advance, d state_end / d state_start, shape (B, 6, 6), carried through
        the RK4 stages (the linearized flow the EKF propagates its covariance with)."""
        sensitivity = np.empty((len(state), STATE_SIZE, STATE_SIZE))
        self._advance_fin_law(state, sensitivity, stall, inv_slip, dt, n_steps)
        return sensitivity

    def fin_law_linearization(
        self, state: np.ndarray, stall: np.ndarray, inv_slip: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        """dx/dt (B, 6) with the fin thrust law at each state's surge speed, and its Jacobian
        d(dx/dt)/dx (B, 6, 6); the law's coefficients as in :meth:`step_fin_law`."""
        y = np.ascontiguousarray(state, dtype=float)
        out = np.empty_like(y)
        jac = np.empty((len(y), STATE_SIZE, STATE_SIZE))
        _fin_law_linearization_kernel(
            y,
            np.ascontiguousarray(stall, dtype=float),
            np.ascontiguousarray(inv_slip, dtype=float),
            self._P,
            self._form,
            out,
            jac,
        )
        return out, jac

    def _advance_fin_law(self, state, sensitivity, stall, inv_slip, dt, n_steps) -> None:
        _rk4_fin_law(
            state,
            sensitivity,
            np.ascontiguousarray(stall, dtype=float),
            np.ascontiguousarray(inv_slip, dtype=float),
            self._P,
            self._form,
            float(dt),
            int(n_steps),
        )


def nominal_fin_force(params: BodyParams, v0: float) -> float:
    """u0, each fin's force for steady straight motion: 2 u0 cos(phi) = k A_x v0^2."""
    return params.drag_factor * params.A_x * v0**2 / (2.0 * math.cos(params.phi))


def straight_line_jacobians(
    params: BodyParams, v0: float, drag_form: str = "thesis"
) -> tuple[np.ndarray, np.ndarray]:
    """Analytic A = df/dx (6, 6) and B = df/du (6, 2) about straight-line motion.

    Operating point: psi0 = 0, dx0 = v0, dy0 = dpsi0 = 0, F_L0 = F_R0 = u0 (any x, y: the
    position does not enter). Two terms need a comment:

    * ``A_y |sin psi| dx|dx|`` (thesis surge drag) has a kink at psi = 0; its symmetric
      derivative, 0, is used (the drag grows with |psi| on both sides, an even effect).
    * d(ddy)/dpsi: in the thesis form the thrust turns with the body while the y drag
      (``dy|dy|``, zero slope at dy = 0) does not, so it is 2 u0 cos(phi) / M = k A_x v0^2 / M.
      In the body form the surge drag turns with the thrust and cancels it: 0. The lateral
      force left (``+-sin(phi) / M`` per fin) comes from the same differential thrust as the
      yaw moment, so the cross-track is then not controllable to first order, for any phi
      (the LQR is designed on the thesis form).
    The quadratic sway and yaw drags have zero slope at zero sway speed and yaw rate.
    """
    form = _check_drag_form(drag_form)
    p = params
    M = p.total_mass
    k = p.drag_factor
    u0 = nominal_fin_force(p, v0)
    A = np.zeros((STATE_SIZE, STATE_SIZE))
    A[X, DX] = A[Y, DY] = A[PSI, DPSI] = 1.0
    A[DX, DX] = -2.0 * k * p.A_x * abs(v0) / M
    if form == DRAG_FORMS["thesis"]:
        A[DY, PSI] = 2.0 * u0 * math.cos(p.phi) / M
    B = np.zeros((STATE_SIZE, 2))
    B[DX, :] = math.cos(p.phi) / M
    B[DY, :] = (-math.sin(p.phi) / M, math.sin(p.phi) / M)
    B[DPSI, :] = (-p.R / p.I_zz, p.R / p.I_zz)
    return A, B
