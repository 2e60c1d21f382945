"""The fin thrust law F = F_s (1 - u+ / U)+^2, compiled once (Cloitre 2013 facts; docs/batoid.md).

One definition for every caller: :func:`fin_thrust` is the scalar law that the compiled body
kernel (:mod:`envs.batoid.dynamics`) evaluates at every RK4 stage (and
:func:`fin_thrust_slope` its slope, for the kernel's Jacobian), and :func:`slip_thrust` is
the same function as a broadcasting numpy ufunc for the thrust map (:mod:`envs.batoid.thrust`)
and the reported fin forces. ``inv_slip`` is 1 / U (0 holds the force ``stall`` constant).
"""

from __future__ import annotations

from numba import njit, vectorize


@njit(cache=True)
def fin_thrust(stall: float, inv_slip: float, surge: float) -> float:
    """stall * (1 - min(u+ / U, 1))^2 for one fin at surge speed u [N]."""
    slip = min(max(surge, 0.0) * inv_slip, 1.0)
    return stall * (1.0 - slip) ** 2


@njit(cache=True)
def fin_thrust_slope(stall: float, inv_slip: float, surge: float) -> float:
    """d :func:`fin_thrust` / du [N s/m]. At u = 0, the law's kink, the mean of the one-sided
    slopes (0 below, the slope at 0+ above), which is what central differences give there."""
    slip = min(max(surge, 0.0) * inv_slip, 1.0)
    slope = -2.0 * stall * inv_slip * (1.0 - slip)  # 0 once the slip is clipped at 1
    if surge > 0.0:
        return slope
    if surge == 0.0:
        return 0.5 * slope
    return 0.0


@vectorize(["float64(float64, float64, float64)"], cache=True)
def slip_thrust(stall, inv_slip, surge):
    """:func:`fin_thrust` broadcast over arrays (a numpy ufunc) [N]."""
    return fin_thrust(stall, inv_slip, surge)
