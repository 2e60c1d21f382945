"""Path geometry shared by the tasks: straight segments and batched waypoint courses."""

from __future__ import annotations

import math

import numpy as np
import pytest

from envs.common.path import CourseBatch, Segment, wrap_angle

SQUARE = np.array([[0.0, 0.0], [10.0, 0.0], [10.0, 10.0], [0.0, 10.0], [0.0, 0.0]])


def test_segment_frame_round_trip():
    seg = Segment.between((1.0, 1.0), (1.0, 5.0))  # pointing +y
    coords = seg.to_frame(np.array([[0.0, 3.0]]))
    np.testing.assert_allclose(coords, [[2.0, 1.0]])  # 2 m along, 1 m to the left
    np.testing.assert_allclose(seg.from_frame(coords), [[0.0, 3.0]])
    assert seg.heading_error(math.pi) == pytest.approx(math.pi / 2)
    assert wrap_angle(3 * math.pi / 2) == pytest.approx(-math.pi / 2)


def test_switching_on_normal_line_and_acceptance_circle():
    courses = CourseBatch(1, acceptance_radius=0.5)
    courses.set_course(0, SQUARE)
    courses.update(np.array([[9.0, -3.0]]))  # before the normal line, outside the circle
    assert courses.segment[0] == 0
    courses.update(np.array([[10.1, -3.0]]))  # past the normal line through (10, 0)
    assert courses.segment[0] == 1
    position = np.array([[10.2, 9.6]])  # inside the circle around (10, 10)
    courses.update(position)
    along, cross, heading, length = courses.errors(position)
    assert courses.segment[0] == 2 and cross[0] == pytest.approx(0.4)
    assert heading[0] == pytest.approx(math.pi) and length[0] == pytest.approx(10.0)
    assert courses.progress(position)[0] == pytest.approx(20.0 - 0.2)
    assert courses.next_turn()[0] == pytest.approx(math.pi / 2)


def test_completion_is_reported_once():
    courses = CourseBatch(2, acceptance_radius=0.5)
    for i in range(2):
        courses.set_course(i, SQUARE[:2])
    done = courses.update(np.array([[10.0, 0.2], [5.0, 0.0]]))
    assert done.tolist() == [True, False]
    assert courses.update(np.array([[10.0, 0.2], [5.0, 0.0]])).tolist() == [False, False]
    assert courses.next_turn().tolist() == [0.0, 0.0]  # last segment: no turn


def test_courses_of_different_lengths_share_the_batch():
    courses = CourseBatch(2, acceptance_radius=0.5)
    courses.set_course(0, SQUARE[:2])
    courses.set_course(1, SQUARE)  # grows the padded storage
    np.testing.assert_array_equal(courses.course(0), SQUARE[:2])
    np.testing.assert_array_equal(courses.course(1), SQUARE)
    position = np.array([[12.0, 1.0], [5.0, -1.0]])
    along, cross, _, _ = courses.errors(position)
    np.testing.assert_allclose(along, [12.0, 5.0])
    np.testing.assert_allclose(cross, [1.0, -1.0])
    # Robot 0 completes its one leg; the padding beyond it never switches it further.
    assert courses.update(position).tolist() == [True, False]
    assert courses.segment.tolist() == [0, 0]
    np.testing.assert_allclose(courses.progress(position), [10.0, 5.0])


def test_heading_error_wraps_on_a_westward_segment():
    courses = CourseBatch(1, acceptance_radius=0.5)
    courses.set_course(0, np.array([[0.0, 0.0], [-10.0, 0.0]]))
    _, _, heading, _ = courses.errors(np.zeros((1, 2)))
    assert wrap_angle(math.pi - 0.1 - heading[0]) == pytest.approx(-0.1)


@pytest.mark.parametrize(
    "waypoints", [[[0.0, 0.0]], [[0.0, 0.0], [0.0, 0.0]], [[0.0, 0.0], [np.nan, 1.0]]]
)
def test_bad_courses_are_rejected(waypoints):
    with pytest.raises(ValueError, match="waypoints"):
        CourseBatch(1, 0.5).set_course(0, np.array(waypoints))
