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


def test_occupancy_grid_marks_neighbours_in_the_robot_frame():
    from sumo_env.observation import occupancy_grid
    # robot 0 at the origin heading east (+x); robot 1 heading north
    pos = np.array([[0.0, 0.0], [10.0, 10.0]])
    heading = np.array([[1.0, 0.0], [0.0, 1.0]])
    others = np.array([[2.2, 0.1],     # 2 m ahead of robot 0
                       [0.1, -1.6],    # to its right
                       [10.2, 12.4]])  # 2 m ahead of robot 1
    grid = occupancy_grid(pos, heading, others, patch=5, cell=1.0, same_set=False)
    assert grid.shape == (2, 5, 5)
    # row 0 is the far left, column 0 the far rear; the robot is in the middle cell (2, 2)
    assert grid[0, 2, 4] == 1 and grid[0, 4, 2] == 1 and grid[0].sum() == 2
    assert grid[1, 2, 4] == 1 and grid[1].sum() == 1


def test_environment_appends_the_grid_to_the_features(make_env):
    from sumo_env import OBS_SIZE
    env = make_env(layout="paper", num_robots=40, seed=0, occupancy_patch=9, patch_cell=4.0)
    obs, _ = env.reset(seed=0)
    vec = obs["A"]["observation"]
    assert vec.shape == (OBS_SIZE + 2 * 81,)
    assert env.observation_space("A")["observation"].shape == vec.shape
    grids = np.stack([o["observation"][OBS_SIZE:] for o in obs.values()])
    assert set(np.unique(grids)) <= {0.0, 1.0} and grids.sum() > 0  # a 36 m square around each robot: neighbours show


def test_junction_foes_pick_the_closest_arrival_from_another_aisle():
    from sumo_env.observation import junction_foes
    # junction 7: robot 0 arrives eastbound in 5 s, robot 1 northbound in 6 s (from 0's right),
    # robot 2 behind robot 0 on the same aisle (not a foe), robot 3 southbound in 20 s;
    # robot 4 alone at junction 9
    junction = np.array([7, 7, 7, 7, 9])
    approach = np.array([10, 11, 10, 12, 13])
    direction = np.array([1, 0, 1, 2, 3])
    eta = np.array([5.0, 6.0, 9.0, 20.0, 3.0])
    dist = eta * 1.0
    gap, foe_d, side = junction_foes(junction, approach, direction, eta, dist)
    np.testing.assert_allclose(gap[:4], [1.0, -1.0, -3.0, -11.0])
    np.testing.assert_allclose(foe_d[:4], [6.0, 5.0, 6.0, 9.0])
    # 1 (northbound) is on 0's right; 0 on 1's left; for 3 (southbound) the closest is 2,
    # eastbound, which comes from the west: 3's right
    assert side.tolist()[:4] == [1.0, -1.0, 1.0, 1.0]
    assert np.isinf(gap[4]) and side[4] == 0.0


def test_leg_ahead_is_the_way_from_the_pickup_to_the_dropoff_until_loaded(make_env):
    """leg_ahead=True appends one feature, after everything but the occupancy grid: the
    network distance K -> M of the robot's task (/ floor scale) while it heads for K, 0 once
    loaded; in a shift it follows each new order. The other features stay as they were."""
    from agents.controllers.rules import TrackingController
    plain = make_env(layout="paper", num_robots=4, seed=0)
    env = make_env(layout="paper", num_robots=4, seed=0, leg_ahead=True, lifelong=True, demand="saturated",
                   max_time=1200)
    obs, _ = env.reset(seed=3)
    plain_obs, _ = plain.reset(seed=3)
    for a in obs:
        np.testing.assert_array_equal(obs[a]["observation"][:-1], plain_obs[a]["observation"])
    assert env.observation_space("A")["observation"].shape == obs["A"]["observation"].shape
    controller, seen = TrackingController(), {"bound for K": 0, "loaded": 0, "orders": set()}
    while env.agents:
        for r in env.robots:
            if r.name not in obs:
                continue
            leg = obs[r.name]["observation"][-1] * env.floor.scale
            if r.phase in ("to_pickup", "loading"):
                assert np.isclose(leg, r.leg_distance, atol=1e-3) and leg > 0
                seen["bound for K"] += 1
                seen["orders"].add((r.name, r.task_id))
            elif r.phase in ("to_dropoff", "unloading"):
                assert leg == 0
                seen["loaded"] += 1
        obs, *_ = env.step(controller.act(obs))
    assert seen["bound for K"] and seen["loaded"] and len(seen["orders"]) > 4   # later orders too
