"""The compiled safe-interval A* (agents/controllers/compiled_search.py) gives the plans of
the search in Python (`plan_route_python`), state for state: on random reservation tables
of robots walking the aisle graph (cells, junctions and station queues, robots holding
their places for good, robots sharing a start), full and partial searches, and tables that
have had robots removed and added again many times over."""
import random

import pytest

from agents.controllers.reservation import INF, Reservations, SegmentGraph, Stay, plan_route, plan_route_python


@pytest.fixture(scope="module", params=["tiny", "paper"])
def graph(request):
    import sumo_env
    env = sumo_env.parallel_env(layout=request.param, num_robots=1)
    g = SegmentGraph(env.floor, set(), cell_length=2.0 if request.param == "paper" else 4.0)
    env.close()
    return g


def random_walk(g, rng, t0):
    """Stays of a robot driving (and now and then waiting) along the graph from a random node;
    sometimes ending in a place it holds for good."""
    node, t, stays = rng.randrange(len(g.kind)), t0, []
    for _ in range(rng.randrange(1, 40)):
        t_out = t + g.travel[node] + (rng.randrange(0, 15) if rng.random() < 0.3 else 0)
        stays.append(Stay(node, t, t_out))
        if not g.succ[node]:
            break
        node, t = rng.choice(g.succ[node]), t_out
    if rng.random() < 0.15 and g.kind[stays[-1].node] != "junction":
        last = stays[-1]
        stays[-1] = Stay(last.node, last.t_in, INF, open=True)
    return stays


def random_table(g, rng, robots):
    """A table of `robots` random walks, and the walks by robot."""
    res, walks = Reservations(g), {}
    for k in range(robots):
        walks[k] = random_walk(g, rng, rng.randrange(0, 200))
        res.add(k, walks[k])
    return res, walks


def compare(res, walks, g, rng, robot, searches):
    stations = list(g.station_node)
    others = sorted(k for k in walks if k != robot)
    for _ in range(searches):
        start, t_start, sharing = rng.randrange(len(g.kind)), rng.randrange(0, 150), ()
        if rng.random() < 0.4:   # starting where robots it may stay beside have stays (often a station queue)
            sharing = frozenset(rng.sample(others, rng.randrange(1, 4)))
            theirs = [(s.node, s.t_in) for o in sharing for s in walks[o]]
            in_station = [x for x in theirs if g.kind[x[0]] == "station"]
            start, t_start = rng.choice(in_station if in_station and rng.random() < 0.7 else theirs)
            t_start += rng.randrange(-2, 3)
        goals = [(s, rng.randrange(0, 8)) for s in rng.sample(stations, rng.choice([1, 2]))]
        kw = dict(sharing=sharing, partial=rng.random() < 0.4, max_expansions=rng.choice([50, 400, 1500]),
                  max_wait=rng.choice([20, 120]), horizon=rng.choice([300, 2400]))
        args = (res, robot, start, t_start, rng.randrange(0, 6), goals)
        assert plan_route(*args, **kw) == plan_route_python(*args, **kw), (args[1:], kw)


@pytest.mark.parametrize("seed", range(4))
def test_compiled_search_plans_as_the_python_search_on_random_tables(graph, seed):
    rng = random.Random(seed)
    for _ in range(6):
        res, walks = random_table(graph, rng, rng.choice([5, 30, 120]))
        compare(res, walks, graph, rng, "me", 15)


def test_compiled_search_plans_as_the_python_search_on_a_table_changed_many_times(graph):
    """Robots removed and planned again (the table's rows drop the dead ones now and then),
    and the searching robot's own stays left in the table (they are no obstacle to it)."""
    rng = random.Random(7)
    res, walks = random_table(graph, rng, 60)
    res.add("nobody", [])   # a robot with no stays at all
    for step in range(400):
        k = rng.randrange(60)
        res.remove(k)
        walks[k] = random_walk(graph, rng, rng.randrange(0, 200))
        res.add(k, walks[k])
        if step % 40 == 0:
            compare(res, walks, graph, rng, rng.randrange(60), 5)
    assert res.rows.n < 2 * sum(len(v) for v in res.table.values()) + 1100   # dead rows were dropped
