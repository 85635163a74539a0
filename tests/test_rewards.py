"""Every reward term of eq. (3)-(8) at and around its breakpoints."""
import numpy as np
import pytest

from sumo_env import rewards as rw

EPS = 1e-6


@pytest.mark.parametrize("d, expected", [
    (0.0, -1), (1 - EPS, -1), (1.0, -1), (1.5, 0), (2.0, 1), (2 + EPS, 1), (np.inf, 1)])
def test_robot_robot(d, expected):
    assert rw.robot_robot(d) == pytest.approx(expected, abs=1e-5)


@pytest.mark.parametrize("d, expected", [
    (0.0, 1), (0.5 - EPS, 1), (0.5, -1), (0.75, -0.5), (1.0, 0), (1 + EPS, -1), (50.0, -1)])
def test_robot_target(d, expected):
    # as transcribed: +1 inside 0.5 m, 2d - 2 between 0.5 and 1 m, -1 beyond
    assert rw.robot_target(d) == pytest.approx(expected, abs=1e-5)


@pytest.mark.parametrize("d, expected", [
    (0.5, -1), (1 - EPS, -1), (1.0, 0), (1.25, 0.5), (1.5, 1), (1.5 + EPS, 1), (np.inf, 1)])
def test_robot_obstacle(d, expected):
    assert rw.robot_obstacle(d) == pytest.approx(expected, abs=1e-5)


@pytest.mark.parametrize("v, expected", [
    (0.0, -1), (0.2 - EPS, -1), (0.2, -3), (0.8, 0), (1.0, 1), (1 + EPS, -1)])
def test_speed(v, expected):
    assert rw.speed(v) == pytest.approx(expected, abs=1e-5)


@pytest.mark.parametrize("a, expected", [
    (-1.0, -1), (0.0, -1), (0.2 - EPS, -1), (0.2, 1), (0.5, 2.5)])
def test_acceleration(a, expected):
    assert rw.acceleration(a) == pytest.approx(expected, abs=1e-5)


def test_total_is_sum_of_terms_vectorised():
    terms = rw.paper_terms(np.array([0.5, 3.0]), np.array([0.1, 5.0]), np.array([np.inf, 1.25]),
                           np.array([1.0, 0.0]), np.array([0.5, 0.0]))
    total = sum(terms.values())
    np.testing.assert_allclose(total, [-1 + 1 + 1 + 1 + 2.5, 1 - 1 + 0.5 - 1 - 1])


def test_progress_shaping_is_potential_difference():
    assert rw.progress(-10.0, -9.0, 1.0) == pytest.approx(1.0)
    assert rw.progress(-10.0, -10.0, 0.9) == pytest.approx(1.0)  # gamma * phi' - phi
