"""What the step reads as arrays instead of per robot must say what the robots say: the
fleet's RobotArrays follow every robot, and the routing tables answer for many stations at
once as they do for one."""
import numpy as np

from agents.controllers.rules import TrackingController
from sumo_env.fleet import PHASES


def arrays_agree(fleet):
    a = fleet.arrays
    for r in fleet.robots:
        assert PHASES[a.phase[r.index]] == r.phase, r
        assert a.docking[r.index] == (r.docked_for != ""), r
        assert a.route_head[r.index] == (r.route[0] if r.route else -1), r
        assert a.route_next[r.index] == (r.route[1] if len(r.route) > 1 else -1), r


def test_robot_arrays_follow_phases_docking_and_routes_through_a_shift(make_env):
    env = make_env(layout="paper", num_robots=8, seed=3, safety="shield", lifelong=True, max_time=400.0)
    obs, _ = env.reset(seed=3)
    ctl, seen = TrackingController(), set()
    arrays_agree(env.fleet)
    while env.agents:
        obs, *_ = env.step(ctl.act(obs))
        obs = {a: obs[a] for a in env.agents}
        arrays_agree(env.fleet)
        seen |= {r.phase for r in env.robots}
    assert {"loading", "to_dropoff", "unloading", "done"} <= seen  # the shift went through the phases


def test_routes_answer_for_one_station_per_robot_as_for_each_station_alone(make_env):
    env = make_env(layout="paper", num_robots=4, seed=0, obstacles="random")
    env.reset(seed=0)
    routes, fl = env.routes, env.floor
    rng = np.random.default_rng(0)
    k = 300
    edge = rng.integers(0, len(fl.length), k)
    pos = rng.uniform(0, 1, k) * fl.length[edge]
    target = rng.integers(0, len(fl.station_names), k)
    through, direct = routes.toward(target, edge, pos)
    for s in np.unique(target):
        sel = target == s
        alone = routes.via_directions(int(s), edge[sel], pos[sel])
        assert np.array_equal(through[sel], alone)
        station = fl.stations[fl.station_names[s]]
        ahead = (edge[sel] == station.edge) & (pos[sel] <= station.end + 0.5)
        expected = np.where(ahead, np.maximum(station.end - pos[sel], 0.0), alone.min(axis=1))
        assert np.array_equal(direct[sel], expected)
        assert np.array_equal(routes.distance(int(s), edge[sel], pos[sel]), expected)
    # the best turn of every edge, from its start, as the table keeps it
    for s in range(len(fl.station_names)):
        for e in range(len(fl.length)):
            best = int(np.argmin(routes.via_directions(s, np.array([e]), np.array([0.0]))[0]))
            assert routes.best_direction(s, e) == best
