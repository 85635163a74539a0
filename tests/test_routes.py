"""The ways robots take (floor.Routes): distances by the network, and the one preference
the ways add to them, keeping robots bound for a station off its exit junction where an
obstacle closes an aisle out of it."""
import numpy as np
import pytest

from sumo_env.floor import EXIT_DETOUR, THROUGH_DETOUR, Routes

SOUTH_OF_K1_EXIT = ((5, 7), (5, 8))   # on paper: the aisle south of x5y8, the end of K1's aisle x4y8 -> x5y8


def _floor(make_env):
    env = make_env(layout="paper", num_robots=4, safety="shield")
    env.reset(seed=1_500_800_000)
    fl = env.floor
    fixed = {e for aisle in env.layout.obstacles.values() for e in fl.aisle_edges(aisle)}
    return env, fl, fixed


def test_without_a_closed_in_station_exit_the_ways_are_the_shortest(make_env):
    """paper's own obstacles close no aisle out of a station's exit junction: the ways are
    chosen by the driving distance itself, so every episode on it is as before."""
    env, fl, fixed = _floor(make_env)
    routes = Routes(fl, fixed)
    assert routes.route_cost is routes.cost
    assert env.routes.route_cost is env.routes.cost


def test_robots_bound_for_a_station_keep_off_its_closed_in_exit(make_env):
    """With the aisle south of K1's exit junction closed, only K1's ways change, each by at
    most the penalty of one crossing. The distances (deadlines, rewards) stay the network's. A robot
    reaching x6y7 from the east is 0.6 m nearer K1 through x5y8 (north, then west along K1's
    aisle to turn round at x4y8) than by x5y7 and x4y7 (west). It now takes the west way,
    and the observation's ways and the SUMO route agree."""
    _, fl, fixed = _floor(make_env)
    closed = fixed | set(fl.aisle_edges(SOUTH_OF_K1_EXIT))
    routes = Routes(fl, closed)
    k1 = routes.station_index("K1")
    penalty = EXIT_DETOUR * fl.layout.spacing
    others = [s for s in range(len(fl.station_names)) if s != k1]
    np.testing.assert_array_equal(routes.route_cost[others], routes.cost[others])
    reach = np.isfinite(routes.cost[k1])
    extra = routes.route_cost[k1, reach] - routes.cost[k1, reach]
    assert extra.min() >= -1e-9 and extra.max() == pytest.approx(penalty)

    e = fl.index["x7y7-x6y7"]
    at_end = np.array([fl.length[e]])
    by_distance = routes.via_directions(k1, np.array([e]), at_end)[0]
    by_route = routes.via_directions(k1, np.array([e]), at_end, routes.route_cost)[0]
    north, west = (list(fl.edge_ids).index(name) for name in ("x6y7-x6y8", "x6y7-x5y7"))
    directions = list(fl.out[e])
    d_north, d_west = directions.index(north), directions.index(west)
    assert by_distance[d_north] < by_distance[d_west] < by_distance[d_north] + 1.0
    assert by_route[d_north] == pytest.approx(by_distance[d_north] + penalty)
    assert by_route[d_west] == by_distance[d_west]
    assert int(np.argmin(by_route)) == d_west
    through, direct = routes.toward(k1, np.array([e]), at_end)
    np.testing.assert_allclose(through[0], by_route)
    assert direct[0] == pytest.approx(by_distance.min())
    assert routes.path(k1, e)[1] == west


def _walk(routes, s: int, e: int, others: set) -> tuple[list, float, int]:
    """The way routes.best drives from the start of edge e to station s: its edges, its
    length and how many of the junctions `others` it crosses."""
    fl = routes.floor
    edges, length = [e], 0.0
    while edges[-1] != routes.station_edge[s]:
        cur = edges[-1]
        d = routes.best[s, cur]
        length += fl.length[cur] + fl.via[cur, d]
        edges.append(int(fl.out[cur, d]))
        assert len(edges) < 200
    crossings = sum(int(fl.to_node[x]) in others for x in edges[:-1])
    return edges, length + routes.station_end[s], crossings


def _changed_ways(plain, changed, s: int, blocked: set, junctions: set):
    """Per edge whose way to station s differs between the Routes `plain` and `changed`:
    ((length, crossings of `junctions`) by plain, the same by changed)."""
    for e in range(len(plain.floor.edge_ids)):
        if e in plain.station_edge or e in blocked or not np.isfinite(plain.cost[s, e]):
            continue
        way, length, crossings = _walk(plain, s, e, junctions)
        new_way, new_length, new_crossings = _walk(changed, s, e, junctions)
        if new_way != way:
            yield (length, crossings), (new_length, new_crossings)


def test_keep_off_stations_trades_at_most_half_an_aisle_a_junction_for_keeping_off(make_env):
    """With keep_off_stations every robot not bound for a station counts a way through either
    junction of its aisle half an aisle longer. On paper, wherever that changes a way: the new one
    crosses fewer such junctions, and is longer by at most half an aisle for each junction it
    keeps off. Distances stay the network's, and without the rule the ways are the shortest."""
    _, fl, fixed = _floor(make_env)
    plain, keep = Routes(fl, fixed), Routes(fl, fixed, keep_off_stations=True)
    np.testing.assert_array_equal(keep.cost, plain.cost)
    assert plain.route_cost is plain.cost
    step = THROUGH_DETOUR * fl.layout.spacing
    ends = {s: {int(fl.from_node[k]), int(fl.to_node[k])} for s, k in enumerate(keep.station_edge)}
    changed = 0
    for s in range(len(fl.station_names)):
        others = set().union(*(ends[t] for t in ends if t != s)) - ends[s]
        for (length, crossings), (kept_length, kept_crossings) in _changed_ways(plain, keep, s, fixed, others):
            changed += 1
            assert kept_crossings < crossings
            assert kept_length - length <= step * (crossings - kept_crossings) + 1e-6
    assert changed > 0


def test_arrive_by_entry_keeps_robots_bound_for_a_pick_up_off_its_exit_junction(make_env):
    """With arrive_by_entry, on paper's own obstacles (no exit closed in): only the pick-ups'
    ways change, each by at most one EXIT_DETOUR, and wherever a way to a pick-up changes,
    the new one crosses the pick-up's exit junction fewer times (not at all) and is longer by
    at most that detour. The drop-offs' ways and every distance stay as they were."""
    _, fl, fixed = _floor(make_env)
    plain, entry = Routes(fl, fixed), Routes(fl, fixed, arrive_by_entry=True)
    np.testing.assert_array_equal(entry.cost, plain.cost)
    penalty = EXIT_DETOUR * fl.layout.spacing
    changed = 0
    for s, name in enumerate(fl.station_names):
        if fl.stations[name].kind != "pickup":
            np.testing.assert_array_equal(entry.route_cost[s], plain.cost[s])
            continue
        exit_junction = {int(fl.to_node[entry.station_edge[s]])}
        for (length, crossings), (new_length, new_crossings) in _changed_ways(plain, entry, s, fixed, exit_junction):
            changed += 1
            assert new_crossings < crossings and new_crossings == 0
            assert new_length - length <= penalty + 1e-6
    assert changed > 0
