"""The room at the start of each exit lane (exit_room=True), and a robot's earliest arrival at
the junction ahead: what a robot without the shield needs so as not to stand in a junction."""
import numpy as np
import pytest

from sumo_env.observation import FAR, earliest_arrival, exit_room


def test_exit_room_of_hand_made_places():
    # aisle 0 leads north into aisle 1 (two lanes, lane l into lane l) and south into aisle 2
    # (one lane, reached from lane 1 of aisle 0 only); aisle 3 is empty
    out = np.array([[1, -1, 2, -1], [-1] * 4, [-1] * 4, [3, -1, -1, -1]])
    lane_to = -np.ones((4, 4, 2), dtype=np.int64)
    lane_to[0, 0] = [0, 1]
    lane_to[0, 2] = [-1, 0]
    lane_to[3, 0] = [0, 0]
    lanes, length = np.array([2, 2, 1, 1]), np.array([20.0, 20.0, 20.0, 30.0])
    rear_edge, rear_lane, rear_pos = np.array([1, 1, 1, 2]), np.array([0, 1, 1, 0]), np.array([2.0, 5.0, 9.0, 7.0])
    crossing_edge, crossing_lane = np.array([1]), np.array([1])   # one robot crossing into aisle 1, lane 1
    edge, lane = np.array([0, 0, 3]), np.array([1, 0, 0])
    room = exit_room(edge, lane, out, lane_to, lanes, rear_edge, rear_lane, rear_pos, crossing_edge, crossing_lane,
                     length, 1.5, 20.0)
    assert room[0].tolist() == [3.5, 20.0, 7.0, 20.0]   # the rearmost at 5 m less the one crossing in
    assert room[1].tolist() == [2.0, 20.0, 7.0, 20.0]   # no connection from lane 0 south: aisle 2's fullest lane
    assert room[2].tolist() == [20.0, 20.0, 20.0, 20.0]   # an empty aisle; no exits
    # a robot whose station is on aisle 1 docks from its lane 0, whatever lane it comes in by
    docking = exit_room(edge, lane, out, lane_to, lanes, rear_edge, rear_lane, rear_pos, crossing_edge,
                        crossing_lane, length, 1.5, 20.0, station_edge=np.array([1, 2, 0]))
    assert docking[0].tolist() == [2.0, 20.0, 7.0, 20.0]


def test_exit_room_is_what_sumo_has_on_the_exit_lanes(make_env):
    """Appended after every other feature, the others unchanged; for every robot on an aisle
    and each exit, the free length SUMO's own lane lists give: the rear of the rearmost robot on
    the lane it crosses into, less a robot and its gap for each robot inside the junction on
    its way there (a robot bound for a station on that aisle: the station lane)."""
    from agents.controllers.rules import TrackingController
    plain = make_env(layout="paper", num_robots=60, seed=0)
    env = make_env(layout="paper", num_robots=60, seed=0, exit_room=True)
    names = env.feature_names[-4:]
    assert names == tuple(f"exit_{k}_room" for k in range(4))
    obs, _ = env.reset(seed=7)
    plain_obs, _ = plain.reset(seed=7)
    for a in obs:
        np.testing.assert_array_equal(obs[a]["observation"][:-4], plain_obs[a]["observation"])
    fl, rb, sumo, controller = env.floor, env.layout.robot, env._sumo, TrackingController()
    checked = full = 0
    for _ in range(120):
        obs, *_ = env.step(controller.act(obs))
        obs = {a: obs[a] for a in env.agents}
        rear, crossing = {}, {}
        for a in obs:
            lane_id = sumo.vehicle.getLaneID(a)
            if lane_id.startswith(":"):
                route, k = sumo.vehicle.getRoute(a), sumo.vehicle.getRouteIndex(a)
                key = (fl.index[route[k + 1]], fl.into_lane[lane_id])
                crossing[key] = crossing.get(key, 0) + 1
            elif lane_id:
                key = (fl.index[sumo.vehicle.getRoadID(a)], sumo.vehicle.getLaneIndex(a))
                rear[key] = min(rear.get(key, np.inf), sumo.vehicle.getLanePosition(a) - rb.length)
        for a, o in obs.items():
            lane_id = sumo.vehicle.getLaneID(a)
            if not lane_id or lane_id.startswith(":"):
                continue
            e, lane = fl.index[sumo.vehicle.getRoadID(a)], sumo.vehicle.getLaneIndex(a)
            i = env.agent_index[a]
            station = env.fleet.station_edge[env.fleet.phases(np.array([i]))["target"][0]]
            for k in range(4):
                f = fl.out[e, k]
                if f < 0:
                    assert o["observation"][-4 + k] == FAR
                    continue
                into = [0] if f == station else [fl.lane_to[e, k, lane]] if fl.lane_to[e, k, lane] >= 0 else range(fl.lanes[f])
                expected = min(min(rear.get((f, g), fl.length[f]), fl.length[f])
                               - (rb.length + rb.min_gap) * crossing.get((f, g), 0) for g in into)
                expected = min(max(expected, 0.0), FAR * env.sensor_range)
                assert o["observation"][-4 + k] * env.sensor_range == pytest.approx(expected, abs=1e-3), (a, k)
                checked += 1
                full += expected < rb.length
    assert checked > 1000 and full > 20   # full exit lanes were among them


def test_a_wrong_exit_room_value_is_named(make_env):
    from sumo_env import ConfigError
    with pytest.raises(ConfigError, match="exit_room='yes' must be true or false"):
        make_env(layout="tiny", num_robots=1, exit_room="yes")


def test_earliest_arrival_speeds_up_by_steps():
    # SUMO's Euler step: speed up by accel, then move by the new speed (accel 0.5, top 1 m/s)
    t = earliest_arrival(np.array([0.49, 2.0, 3.0, 0.0]), np.array([0.0, 0.0, 1.0, 0.0]), 0.5, 1.0, 1.0)
    np.testing.assert_allclose(t, [0.98, 2.5, 3.0, 0.0])


def test_a_robot_standing_before_a_junction_waits_for_one_on_it(make_env):
    """Junction windows reckon arrivals at a robot's earliest: robot 0 has just entered a
    junction at 1 m/s (the longest crossing, 5 m, and its length to go); robot 1 stands 1 m
    before it on another aisle. At its speed robot 1 would never arrive; speeding up it is
    there in 1.5 s, while robot 0 holds the junction for 6 s."""
    env = make_env(layout="paper", num_robots=2, junction_windows=True)
    observer = env._observer
    st = {"speed": np.array([1.0, 0.0]), "odometer": np.array([30.0, 12.0])}
    idx, node = np.array([0, 1]), np.array([7, 7])
    span = observer.junction_span[7]
    assert span == 5.0
    wait, slack = observer._windows(st, idx, node, np.array([-1, 3]), np.array([True, False]), np.array([0.0, 1.0]))
    assert wait.tolist() == [0.0, pytest.approx(span + 1.0 - 1.5)]
    assert slack[0] == pytest.approx(1.5 - (span + 1.0))   # robot 1 could arrive before robot 0 has left


def test_a_robot_parked_beside_its_aisle_holds_no_lane_of_it():
    """In a shift a robot waiting for an order parks: SUMO keeps its aisle as its road but
    gives it no lane. exit_room leaves it out, and the shift runs to its end."""
    from agents.controllers.rules import YieldingController
    from sumo_env import AGVFleetEnv
    env = AGVFleetEnv(layout="tiny", num_robots=2, safety="none", junction_windows=True, lane_ahead=True,
                         exit_room=True, lifelong=True, demand="stream", max_time=300.0)
    rule = YieldingController(env)
    parked_on_aisle = 0
    try:
        obs, _ = env.reset(seed=2_000_300_000)
        while env.agents:
            obs, *_ = env.step(rule.act(obs))
            st = env._state
            parked_on_aisle += int(((st["edge"] >= 0) & (st["lane"] < 0)).sum())
            obs = {a: obs[a] for a in env.agents}
    finally:
        env.close()
    assert parked_on_aisle > 0   # the case arose, and the observation was made all the same
