"""The four-quadrant features on hand-placed robots."""
import numpy as np

from sumo_env.observation import headings, nearest_per_quadrant, quadrant_of


def test_quadrants_follow_the_robot_frame():
    # x forward, y left: q1 front-left, q2 rear-left, q3 rear-right, q4 front-right
    assert list(quadrant_of(np.array([1, -1, -1, 1]), np.array([1, 1, -1, -1]))) == [0, 1, 2, 3]


def test_nearest_robot_per_quadrant_heading_east():
    # robot 0 at the origin heading east (SUMO angle 90); others around it
    pos = np.array([[0, 0], [3, 2], [5, 1], [-2, 1], [-1, -1], [2, -4], [30, 0]], dtype=float)
    angle = np.array([90, 90, 90, 270, 90, 90, 90], dtype=float)
    head = headings(angle)
    vel = head * np.array([1, 0, 0, 1, 0, 0, 0])[:, None]
    d, b, c, h = nearest_per_quadrant(pos, head, vel, pos, vel, head, 10.0, same_set=True)
    np.testing.assert_allclose(d[0], [np.hypot(3, 2), np.hypot(2, 1), np.hypot(1, 1), np.hypot(2, 4)])
    assert np.isclose(b[0, 0], np.arctan2(2, 3))             # front-left, bearing to the left
    assert np.isclose(c[0, 0], 3 / np.hypot(3, 2))           # robot 0 drives at it: closing
    assert np.isclose(abs(h[0, 1]), np.pi)                   # the rear-left one faces the other way
    assert np.isinf(d[6]).sum() == 4                         # robot 6 is alone within 10 m


def test_no_self_match_and_sensor_range():
    pos = np.array([[0, 0], [0, 20]], dtype=float)
    head = headings(np.array([0.0, 0.0]))
    d, *_ = nearest_per_quadrant(pos, head, np.zeros((2, 2)), pos, np.zeros((2, 2)), head, 10.0, same_set=True)
    assert np.isinf(d).all()
