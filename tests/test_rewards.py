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


def test_the_compiled_pass_gives_the_terms_bit_for_bit():
    rng = np.random.default_rng(0)
    n, fleet = 200, 300
    idx = np.sort(rng.choice(fleet, size=n, replace=False))
    d_robot, d_target, d_obst = (np.where(rng.random(n) < 0.1, np.inf, rng.uniform(0, 3, n)) for _ in range(3))
    v, a = rng.uniform(-0.1, 1.2, fleet), rng.uniform(-1, 1, fleet)
    v[idx[:4]], a[idx[:4]] = [0.2, 1.0, 0.2 - EPS, 1.0 + EPS], [0.2, 0.2 - EPS, 0.0, -0.0]
    terms = rw.paper_terms(d_robot, d_target, d_obst, v[idx], a[idx])
    matrix = rw.paper_matrix(d_robot, d_target, d_obst, v, a, idx)
    assert matrix.tobytes() == np.stack([terms[t] for t in rw.TERMS], axis=1).tobytes()


def test_progress_is_distance_covered_in_steps():
    assert rw.progress(10.0, 9.0) == pytest.approx(1.0)
    assert rw.progress(10.0, 10.0) == pytest.approx(0.0)   # standing still earns nothing
    assert rw.progress(10.0, 10.5) == pytest.approx(-0.5)  # driving away costs


def test_shaped_terms_keep_only_the_near_miss_penalties():
    t = rw.shaped_terms(np.array([5.0, 5.0]), np.array([4.0, 5.0]), np.array([0.0, rw.DELIVERY_BONUS]),
                        np.array([1.25, np.inf]), np.array([0.5, 3.0]))
    np.testing.assert_allclose(t["progress"], [1.0, 0.0])
    np.testing.assert_allclose(t["near_robot"], [-0.5, 0.0])     # on eq. 3's ramp; far pays nothing
    np.testing.assert_allclose(t["near_obstacle"], [-1.0, 0.0])
    np.testing.assert_allclose(t["events"], [0.0, 20.0])
    np.testing.assert_allclose(t["time"], [-rw.TIME_COST, -rw.TIME_COST])
