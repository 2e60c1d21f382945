"""LQR waypoint controller of the batoid (spec §4), closed loop on the §3 body model."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pytest

from baselines.lqr import (
    LQRConfig,
    LQRWaypointController,
    design_lqr,
    regulated_state,
    regulation_forces,
)
from envs.batoid.dynamics import PSI, BatoidBody
from envs.batoid.params import BodyParams
from envs.batoid.thrust import FinThrustMap

DT = 0.01  # RK4 step [s]
CONTROL_PERIOD = 0.1  # [s]
LINE = np.array([[0.0, 0.0], [10.0, 0.0], [200.0, 0.0]])
SQUARE = np.array([[0.0, 0.0], [10.0, 0.0], [10.0, 10.0], [0.0, 10.0], [0.0, 0.0]])
OFF_LINE_START = (0.0, 0.0, 1.0, 0.0, math.radians(45.0), 0.0)  # 1 m left, 45 deg off, at rest


@dataclass
class Run:
    time: np.ndarray
    cross_track: np.ndarray  # on the active segment [m]
    segment: np.ndarray
    finished_at: float | None


def closed_loop(
    waypoints: np.ndarray, start, duration: float, mode: str = "force", drag_form: str = "thesis"
) -> Run:
    """Simulate the controller on the body; gait mode drives the body through the thrust map."""
    thrust_map = FinThrustMap()
    ctrl = LQRWaypointController(waypoints, thrust_map=thrust_map if mode == "gait" else None)
    body = BatoidBody(drag_form=drag_form)
    y = np.array(start, dtype=float)[None]
    substeps = round(CONTROL_PERIOD / DT)
    n = round(duration / CONTROL_PERIOD)
    time, cross, seg = np.empty(n), np.empty(n), np.empty(n, dtype=int)
    finished_at = None
    for k in range(n):
        if mode == "force":
            y = body.step(y, ctrl.forces(y[0])[None], DT, substeps)
        else:
            amp, freq = ctrl.gait(y[0])
            y = body.step(y, thrust_map.force_law(amp[None], freq[None]), DT, substeps)
        err = ctrl.update_segment(y[0])
        time[k], cross[k], seg[k] = (k + 1) * CONTROL_PERIOD, err.cross_track, ctrl.segment
        if ctrl.finished and finished_at is None:
            finished_at = time[k]
    assert np.all(np.isfinite(y))
    return Run(time, cross, seg, finished_at)


def second_half_mean(run: Run) -> float:
    return float(np.mean(np.abs(run.cross_track[run.time >= run.time[-1] / 2])))


def test_design_is_stable_and_symmetric():
    d = design_lqr()
    assert np.all(d.closed_loop_poles.real < 0)
    assert d.nominal_force == pytest.approx(0.5 * 0.5 * 1000 * 0.1 * 0.015 * 0.15**2)
    # Speed error acts on both fins alike; the lateral states act differentially.
    assert d.K[0, 0] == pytest.approx(d.K[1, 0])
    np.testing.assert_allclose(d.K[0, 1:], -d.K[1, 1:])


@pytest.mark.parametrize("phi", [0.0, 0.2])
def test_body_form_linearization_is_rejected(phi):
    with pytest.raises(ValueError, match="not controllable"):
        design_lqr(BodyParams(phi=phi), LQRConfig(drag_form="body"))
    assert np.all(design_lqr(BodyParams(phi=phi)).closed_loop_poles.real < 0)


def test_config_is_validated():
    with pytest.raises(ValueError, match="LQRConfig.design_speed"):
        LQRConfig(design_speed=-0.1)
    with pytest.raises(ValueError, match="LQRConfig.state_deviation"):
        LQRConfig(state_deviation=(1.0, 1.0))
    with pytest.raises(ValueError, match="waypoints"):
        LQRWaypointController(np.array([[0.0, 0.0]]))


def test_regulation_law_signs_and_saturation():
    d = design_lqr()
    on_line = regulation_forces(d, 0.0, 0.0, d.design_speed, 0.0, 0.0, 1.0)
    np.testing.assert_allclose(on_line, [d.nominal_force, d.nominal_force])
    left = regulation_forces(d, 0.5, 0.0, d.design_speed, 0.0, 0.0, 1.0)
    assert left[0] > left[1]  # left of the path: push harder on the left, turn right
    slow = regulation_forces(d, 0.0, 0.0, 0.0, 0.0, 0.0, 0.05)
    np.testing.assert_allclose(slow, [0.05, 0.05])  # speed up, saturated at max_force
    batch = regulation_forces(d, np.zeros(4), np.zeros(4), np.full(4, 0.3), 0, 0, 1.0)
    assert batch.shape == (4, 2) and np.all(batch >= 0)
    # The body velocity rotated by the heading error is the segment-frame velocity.
    z = regulated_state(0.0, math.pi / 2, 0.2, 0.0, 0.0, 0.15)
    np.testing.assert_allclose(z, [-0.15, 0.0, 0.2, math.pi / 2, 0.0], atol=1e-15)


def test_segment_switching_on_normal_line_and_acceptance_circle():
    ctrl = LQRWaypointController(SQUARE, config=LQRConfig(acceptance_radius=0.5))
    state = np.zeros(6)
    state[[0, 2]] = (9.0, -3.0)  # before the normal line, outside the circle
    ctrl.update_segment(state)
    assert ctrl.segment == 0
    state[[0, 2]] = (10.1, -3.0)  # past the normal line through (10, 0)
    ctrl.update_segment(state)
    assert ctrl.segment == 1
    state[[0, 2]] = (10.2, 9.6)  # inside the circle around (10, 10)
    err = ctrl.update_segment(state)
    assert ctrl.segment == 2 and err.cross_track == pytest.approx(0.4)
    ctrl.reset()
    assert ctrl.segment == 0 and not ctrl.finished


def test_force_mode_converges_to_the_line(capsys):
    run = closed_loop(LINE, OFF_LINE_START, 150.0)
    mean = second_half_mean(run)
    with capsys.disabled():
        print(f"\n[batoid LQR] line, force mode: mean |e| 2nd half {mean:.4f} m")
    assert mean < 0.1
    assert np.abs(run.cross_track[-100:]).max() < 0.05


def test_square_course_statistics_and_corner_overshoot(capsys):
    run = closed_loop(SQUARE, (0.0, 0.0, 0.0, 0.0, 0.0, 0.0), 400.0)
    assert run.finished_at is not None
    # Left turns: overshoot is the largest excursion to the right of each new segment.
    overshoot = [float(np.max(-run.cross_track[run.segment == s])) for s in (1, 2, 3)]
    abs_e = np.abs(run.cross_track[run.time <= run.finished_at])
    corners = ", ".join(f"{o:.2f}" for o in overshoot)
    with capsys.disabled():
        print(
            f"\n[batoid LQR] 10 m square, force mode: finished at {run.finished_at:.1f} s, "
            f"mean |e| {abs_e.mean():.3f} m, RMS {np.sqrt(np.mean(abs_e**2)):.3f} m, "
            f"max {abs_e.max():.3f} m, corner overshoot {corners} m"
        )
    # Momentum carries the robot through the corners (spec §3): metres, but bounded.
    assert all(0.5 < o < 4.0 for o in overshoot)


def test_gait_mode_through_the_thrust_map_converges(capsys):
    run = closed_loop(LINE, OFF_LINE_START, 150.0, mode="gait")
    mean = second_half_mean(run)
    with capsys.disabled():
        print(f"\n[batoid LQR] line, gait mode: mean |e| 2nd half {mean:.4f} m")
    assert mean < 0.1


def test_gait_is_within_bounds_and_needs_a_thrust_map():
    ctrl = LQRWaypointController(LINE, thrust_map=FinThrustMap())
    state = np.array(OFF_LINE_START)
    amp, freq = ctrl.gait(state)
    assert amp.shape == freq.shape == (2,)
    assert np.all((amp >= 0) & (amp <= math.radians(30.0))) and np.all(freq == 1.4)
    with pytest.raises(ValueError, match="thrust_map"):
        LQRWaypointController(LINE).gait(state)


def test_robust_to_the_body_frame_drag_form():
    """Designed on the thesis drag form, the loop also holds the line on the body-frame form."""
    run = closed_loop(LINE, OFF_LINE_START, 150.0, drag_form="body")
    assert second_half_mean(run) < 0.1


def test_heading_wraps_through_the_segment_frame():
    ctrl = LQRWaypointController(np.array([[0.0, 0.0], [-10.0, 0.0]]))
    state = np.zeros(6)
    state[PSI] = math.pi - 0.1  # heading west-ish, segment points west
    err = ctrl.update_segment(state)
    assert err.heading_error == pytest.approx(-0.1)
