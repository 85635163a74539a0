"""The reservation planner: plans never put two robots on one segment at once, on random
task sets; following them, a fleet delivers without collisions even with SUMO's own
safety off; and the reservation table's rules checked by hand."""
import numpy as np
import pandas as pd
import pytest

from agents.controllers.planner import EXIT_RETRY, ReservationPlanner
from agents.controllers.reservation import CLEAR, HEADWAY, INF, Reservations, SegmentGraph, Stay
from sumo_env.gridlock import STATIONARY, gridlocked


def overlapping_pairs(graph, plans, sharing, since):
    """Independent of the planner's own check: every two stays on a one-robot segment whose
    occupied times [t_in, t_out + CLEAR] meet, except robots that stood side by side in
    their start cell; and more robots than a station's capacity at one moment."""
    bad = []
    by_resource = {}
    for robot, stays in plans.items():
        for s in stays:
            by_resource.setdefault(graph.resource[s.node], []).append((s.t_in, s.t_out + CLEAR, robot))
    for r, entries in by_resource.items():
        cap = graph.capacity[r]
        for a_in, a_end, a in entries:
            together = [b for b_in, b_end, b in entries
                        if b != a and b_in <= a_in <= b_end
                        and not (max(a_in, b_in) <= since and any({a, b} <= g for g in sharing))]
            if len(together) + 1 > cap:
                bad.append((r, a, together))
    return bad


@pytest.mark.parametrize("robots, seed", [(6, 1), (15, 2), (30, 3), (40, 4)])
def test_plans_never_share_a_segment_on_random_task_sets(make_env, robots, seed):
    env = make_env(layout="paper", num_robots=robots, safety="none", seed=seed)
    planner = ReservationPlanner(env, incremental=False)   # whole-fleet plans from wherever the fleet is
    obs, _ = env.reset(seed=seed)        # random start places and task set
    checked, planned, robots_seen = 0, 0, 0
    for step in range(400):
        if step % 100 == 0:              # plan again from wherever the fleet is now
            planner._episode = None
        actions = planner.act(obs)
        if step % 100 == 0:
            g = planner.graph
            assert overlapping_pairs(g, planner.plans, planner.sharing, int(planner.last_replan)) == []
            assert planner.reservation_conflicts() == []
            planned += sum(1 for i in planner.plans if planner.plans[i][-1].t_out < INF)
            robots_seen += len(planner.plans)
            checked += 1
        obs, *_ = env.step(actions)
        if not env.agents:
            break
    assert checked >= 2
    # most robots get a full plan (summed over the replans: one state mid-episode can hold a
    # ring of robots round a station's block that only moves all at once)
    assert planned >= 0.8 * robots_seen


def test_fleet_following_its_plans_never_collides_without_sumo_safety(make_env):
    env = make_env(layout="paper", num_robots=30, safety="none", seed=5)
    planner = ReservationPlanner(env)
    obs, _ = env.reset(seed=5)
    shared_cells = 0
    while env.agents:
        obs, *_ = env.step(planner.act(obs))
        # no two fronts in one cell or junction, but for robots still side by side where they started
        fs = env.fleet_state()
        g = planner.graph
        seen = {}
        for agent in env.agents:
            i = env.agent_index[agent]
            node = planner._where(i, fs)[0]
            if node >= 0 and g.capacity[g.resource[node]] == 1:
                other = seen.setdefault(g.resource[node], i)
                if other != i and not any({i, other} <= grp for grp in planner.sharing):
                    shared_cells += 1
    records = pd.DataFrame(env.episode_records())
    assert records["collision"].sum() == 0
    assert records["success"].all()
    assert shared_cells == 0


@pytest.mark.parametrize("robots, seed", [(20, 6), (40, 7)])
def test_incremental_plans_touch_few_robots_and_never_share_a_segment(make_env, robots, seed):
    """Saturated shift: every delivery hands out an order; only that robot and those in its
    way are planned again, and the plans left and new never put two robots on one segment."""
    env = make_env(layout="paper", num_robots=robots, safety="none", seed=seed, lifelong=True,
                   demand="saturated", max_time=500)
    planner = ReservationPlanner(env)
    obs, _ = env.reset(seed=seed)
    checked = 0
    while env.agents:
        before = planner.replans
        obs, *_ = env.step(planner.act(obs))
        if planner.replans > before:
            assert planner.reservation_conflicts() == []
            checked += 1
    records = pd.DataFrame(env.episode_records())
    assert records["collision"].sum() == 0 and records["deliveries"].sum() >= robots // 2
    assert checked >= 5 and planner.full_replans == 1          # the one at the start
    assert planner.replanned_robots < 0.5 * robots * planner.replans


def test_a_robot_early_at_a_free_junction_goes_first_and_the_fleet_idles_less(make_env):
    """A robot standing at a junction well before its planned turn, while the robot whose turn
    comes first is still on its way, is planned again and may go first: some robots are, the
    plans stay conflict-free, nobody collides, and the fleet stands less than when every
    robot waits for its planned turn (the same episode with early_by=None)."""
    idle = {}
    for early_by in (None, 8.0):
        env = make_env(layout="paper", num_robots=30, safety="none", seed=5)
        planner = ReservationPlanner(env, early_by=early_by)
        obs, _ = env.reset(seed=5)
        while env.agents:
            before = planner.replans
            obs, *_ = env.step(planner.act(obs))
            if planner.replans > before:
                assert planner.reservation_conflicts() == []
        records = pd.DataFrame(env.episode_records())
        assert records["collision"].sum() == 0 and records["success"].all()
        assert bool(planner.advanced) == (early_by is not None)
        idle[early_by] = records["idle_time"].mean()
    assert idle[8.0] < idle[None]


def test_a_robot_done_at_a_station_leaves_before_the_through_traffic(make_env):
    """Saturated shift: a robot that has loaded or unloaded is planned before the robots due
    at its exit junction that can still stop. They yield: they are searched for after it,
    so its new plan crosses that junction before theirs do, unless one fits through in a
    gap before it (while it waits for the aisle after the junction); the plans stay
    conflict-free and nobody collides. With exit_priority=None nobody yields."""
    for exit_priority in (None, 20.0):
        env = make_env(layout="paper", num_robots=60, safety="none", seed=8, lifelong=True,
                       demand="saturated", max_time=400)
        planner = ReservationPlanner(env, exit_priority=exit_priority)
        # a small search budget, so that some robots done at a station find no plan out of it
        planner.max_expansions = 300
        searched = {}   # robot -> when it was last searched for
        order = []      # robots in the order they were searched for, in this step
        search = planner._plan_one

        def plan_one(i, *args, **kw):
            searched[i] = env.fleet_state()["time"]
            order.append(i)
            return search(i, *args, **kw)
        planner._plan_one = plan_one
        obs, _ = env.reset(seed=8)
        checked = held = after = 0
        while env.agents:
            before, planner.last_yields = planner.replans, []
            order.clear()
            fs = env.fleet_state()
            actions = planner.act(obs)
            if exit_priority is not None:
                # a robot standing with no plan out of a station it is done with is searched
                # for again every EXIT_RETRY s
                for i in env.fleet.robot_index.values():
                    plan, cur = planner.plans.get(i), planner.cur.get(i, 0)
                    if (plan is None or fs["parked"][i] or fs["speed"][i] >= STATIONARY
                            or planner._leaving(i, fs) is None):
                        continue
                    if cur + 1 >= len(plan) or plan[cur].t_out >= INF:
                        assert fs["time"] - searched[i] <= EXIT_RETRY
                        held += 1
            obs, *_ = env.step(actions)
            if planner.replans > before:
                assert planner.reservation_conflicts() == []
            g = planner.graph
            for leaving, junction, yielders in planner.last_yields:
                stays = planner.plans[leaving]
                if stays[-1].t_out >= INF:
                    continue    # no full plan yet: it holds its place at the station
                first = next(s.t_in for s in stays if g.resource[s.node] == junction)
                for o in yielders:
                    assert order.index(leaving) < order.index(o)
                    theirs = [s.t_in for s in planner.plans[o][planner.done_upto[o]:] if g.resource[s.node] == junction]
                    after += bool(theirs) and first < theirs[0]
                    checked += 1
        assert pd.DataFrame(env.episode_records())["collision"].sum() == 0
        assert (planner.yielded > 0) == (exit_priority is not None)
        assert (checked > 0) == (exit_priority is not None)
        assert (after > 0) == (exit_priority is not None)
        assert (held > 0) == (exit_priority is not None)


@pytest.mark.parametrize("exit_priority", [0, -5.0])
def test_an_exit_priority_that_is_not_positive_is_refused_in_one_line(exit_priority):
    with pytest.raises(ValueError, match=f"exit_priority={exit_priority!r} must be a positive number of seconds"):
        ReservationPlanner(None, exit_priority=exit_priority)


@pytest.mark.parametrize("early_by", [0, -1.0])
def test_an_early_by_that_is_not_positive_is_refused_in_one_line(early_by):
    with pytest.raises(ValueError, match=f"early_by={early_by!r} must be a positive number of seconds"):
        ReservationPlanner(None, early_by=early_by)


def test_a_plan_goes_to_the_next_station_and_the_leg_after_is_planned_once_the_robot_has_loaded(make_env):
    """Plans go one leg at a time: a robot on its way to (or at) its pick-up has a plan that
    ends there, and in the step its loading ends it gets a plan from there to its drop-off."""
    env = make_env(layout="paper", num_robots=20, safety="none", seed=5, lifelong=True, demand="saturated",
                   max_time=300)
    planner = ReservationPlanner(env)
    obs, _ = env.reset(seed=5)
    phases, legs = {}, 0
    while env.agents:
        actions = planner.act(obs)
        fs, g = env.fleet_state(), planner.graph
        for i in env.fleet.robot_index.values():
            plan = planner.plans.get(i)
            if plan is None or fs["parked"][i] or plan[-1].t_out >= INF:
                continue   # off the floor, or no full plan (it holds its place)
            heading = fs["pickup"][i] if fs["phase"][i] in ("to_pickup", "loading") else fs["dropoff"][i]
            assert plan[-1].node == g.station_node[heading]
            if phases.get(i) == "loading" and fs["phase"][i] == "to_dropoff":
                assert planner.legs_planned[i] == (fs["task"][i], True)   # planned in this step
                legs += 1
        phases = {i: fs["phase"][i] for i in env.fleet.robot_index.values()}
        obs, *_ = env.step(actions)
    assert legs > 0
    assert pd.DataFrame(env.episode_records())["collision"].sum() == 0


def test_the_execution_order_forms_no_cycle_of_waits_in_a_saturated_shift(make_env):
    """Robots wait for one another in the order of the plans (waits_for), and those waits
    never close into a cycle: a gridlock."""
    env = make_env(layout="paper", num_robots=40, safety="none", seed=6, lifelong=True, demand="saturated",
                   max_time=300)
    planner = ReservationPlanner(env)
    obs, _ = env.reset(seed=6)
    waiting = 0
    while env.agents:
        actions = planner.act(obs)
        blocker = planner.waits_for(env.fleet_state())
        waiting += int((blocker != np.arange(len(blocker))).sum())
        assert not gridlocked(blocker).any()
        obs, *_ = env.step(actions)
    assert waiting > 0


def test_two_robots_each_first_where_the_other_goes_are_a_cycle_of_waits(tiny_graph):
    """A constructed order: robot 0 waits for robot 1, first in the cell robot 0 goes to; if
    robot 1 goes on into robot 0's cell, they wait for each other (a gridlock), else not."""
    g = tiny_graph
    a = next(n for n, k in enumerate(g.kind) if k == "cell" and g.kind[g.succ[n][0]] == "cell")
    b = g.succ[a][0]
    planner = ReservationPlanner(None)
    planner.graph = g
    fs = {"phase": ["to_pickup"] * 2, "speed": np.zeros(2), "parked": [False, False],
          "internal": np.zeros(2, bool), "edge": np.full(2, g.edge[a]), "pos": np.array([g.start[a], g.start[b]])}
    elsewhere = next(n for n, k in enumerate(g.kind) if k == "cell" and n not in (a, b))
    for then, cycle in ((a, True), (elsewhere, False)):   # robot 1 goes on into a, where robot 0 stands, or elsewhere
        second = Stay(then, 12, 14)
        planner.plans = {0: [Stay(a, 0, 10), Stay(b, 10, 12)], 1: [Stay(b, 0, 10), second]}
        planner.cur, planner.done_upto = {0: 0, 1: 0}, {0: 0, 1: 0}
        planner._build_order()
        blocker = planner.waits_for(fs)
        assert blocker[0] == 1   # robot 1 is first in b
        assert blocker[1] == (0 if cycle else 1)
        assert list(gridlocked(blocker)) == [cycle, cycle]


def test_planner_runs_a_lifelong_shift(make_env):
    env = make_env(layout="paper", num_robots=8, safety="none", lifelong=True, arrival_rate=80.0, max_time=700)
    planner = ReservationPlanner(env)
    obs, _ = env.reset(seed=3)
    while env.agents:
        obs, *_ = env.step(planner.act(obs))
    robots = pd.DataFrame(env.episode_records())
    tasks = pd.DataFrame(env.task_records())
    assert robots["collision"].sum() == 0
    assert tasks["delivered"].notna().sum() >= 8
    assert (robots["deliveries"] >= 1).all()
    assert planner.replans > 1                     # replanned when new orders were handed out


def test_robots_called_from_their_parking_place_hold_no_turn_until_they_are_back_on_the_lane(make_env):
    """Robots park beside the station they served; called at about the same time, each must
    wait for a gap to drive back onto the lane. Until SUMO lets it on, a robot holds no place
    in any segment's order, so the robots on the lane never wait for one that cannot move.
    On this shift (40 robots, a seed where it happened) the old planner ordered the robots
    parked along M2 first; one that got on stood less than a minimum gap behind another,
    which therefore could not get on, and the fleet locked up from about 600 s (64
    deliveries in the shift, 30 robots stranded)."""
    env = make_env(layout="paper", num_robots=40, seed=1_500_300_002, safety="none", lifelong=True, max_time=1800)
    planner = ReservationPlanner(env)
    obs, _ = env.reset(seed=1_500_300_002)
    called_off_lane = 0
    while env.agents:
        fs = env.fleet_state()   # what the planner sees as it acts
        actions = planner.act(obs)
        for i, parked in enumerate(fs["parked"]):
            if parked and i in planner.plans:
                assert planner.cur[i] >= len(planner.plans[i]), f"robot {i} is off the lane but holds a turn"
            called_off_lane += parked and fs["phase"][i] != "waiting"
        obs, *_ = env.step(actions)
    robots = pd.DataFrame(env.episode_records())
    tasks = pd.DataFrame(env.task_records())
    assert robots["collision"].sum() == 0
    assert tasks["delivered"].notna().sum() >= 110
    assert robots["stranded"].sum() <= 5
    assert called_off_lane > 0                     # the case happened: robots with an order still off the lane


@pytest.fixture(scope="module")
def tiny_graph():
    import sumo_env
    env = sumo_env.parallel_env(layout="tiny", num_robots=1)
    graph = SegmentGraph(env.floor, set(), cell_length=4.0, station_capacity=2)
    env.close()
    return graph


def test_one_robot_cells_keep_their_clearance(tiny_graph):
    g = tiny_graph
    cell = next(n for n, k in enumerate(g.kind) if k == "cell")
    res = Reservations(g)
    res.add("a", [Stay(cell, 10, 20)])
    assert not res.fits(cell, 15, 18, "b")                 # inside a's stay
    assert not res.fits(cell, 20 + CLEAR, 30, "b")         # a's rear is still there
    assert res.fits(cell, 21 + CLEAR, 30, "b")
    assert not res.fits(cell, 0, 10, "b") and res.fits(cell, 0, 10 - CLEAR - 1, "b")
    assert res.fits(cell, 15, 18, "a")                     # its own stay is no obstacle
    assert res.fits(cell, 15, 18, "b", sharing={"a"})      # side by side at the start


def test_station_queues_are_first_in_first_out_and_bounded(tiny_graph):
    g = tiny_graph
    station = g.station_node["K1"]
    res = Reservations(g)
    res.add("a", [Stay(station, 10, 40)])
    assert res.fits(station, 12, 45, "b")                  # behind a, out after a
    assert not res.fits(station, 12, 35, "b")              # would leave before a
    assert not res.fits(station, 10, 45, "b")              # both in at once: no headway
    assert res.fits(station, 12, 35, "b", open_=True)      # b ends its plan there: no exit promised
    res.add("b", [Stay(station, 12, 45)])
    assert not res.fits(station, 14, 50, "c")              # capacity 2: a and b are inside
    assert res.fits(station, 40 + CLEAR + HEADWAY, 50, "c")
    assert not res.fits(station, 5, 38, "c")               # a third robot inside at 12
    res.add("x", [Stay(station, 60, INF, open=True)])      # a robot holding its place, with no plan
    assert not res.fits(station, 62, 70, "c")              # nobody behind it gets out
    assert res.fits(station, 62, 70, "c", open_=True)      # but one may queue behind it to dock


def _scan_fits(stays, t_in, t_out):
    """A one-robot segment's rule read off every stay, as the table once checked it."""
    return all(t_in > b + CLEAR or a > t_out + CLEAR for a, b in stays)


@pytest.mark.parametrize("seed", range(6))
def test_safe_interval_lookups_answer_as_a_scan_of_every_stay(tiny_graph, seed):
    """The busy intervals (agents.intervals) give the same answers as reading every stay:
    whether a stay fits, and the exit times at which the search tries the next segment."""
    import random

    from agents.controllers.reservation import exit_times
    rng = random.Random(seed)
    g = tiny_graph
    here, there = [n for n, k in enumerate(g.kind) if k == "cell"][:2]
    for _ in range(60):
        res = Reservations(g)
        stays = {here: [], there: []}
        for node in (here, there):
            for k in range(rng.randrange(0, 8)):
                a = rng.randrange(0, 150)
                b = INF if rng.random() < 0.1 else a + rng.randrange(0, 12)
                res.add(f"r{node}-{k}", [Stay(node, a, b)])
                stays[node].append((a, b))
        for _ in range(20):
            a = rng.randrange(0, 160)
            b = a + rng.randrange(0, 15)
            assert res.fits(there, a, b, "me") == _scan_fits(stays[there], a, b)
        t_in = rng.randrange(0, 120)
        lo = t_in + rng.randrange(0, 5)
        hi = lo + rng.randrange(0, 60)
        nstay = rng.randrange(1, 8)
        free_after = res.free_after(here)
        expected, was_free = [], False
        for t in range(lo, hi + 1):   # second by second
            if t <= free_after and not _scan_fits(stays[here], t_in, t):
                break
            free = _scan_fits(stays[there], t, t + nstay)
            if free and not was_free:
                expected.append(t)
            was_free = free
        got = list(exit_times(res, "me", here, t_in, lo, hi, free_after, (), there, nstay, False))
        assert got == expected
        # the robot's own stays there: the lookups step aside for the scan
        res.add("me", [Stay(there, 0, 3)])
        assert res.busy(there, "me") is None and res.busy(there, "other") is not None


def test_a_goal_cut_off_by_robots_holding_their_places_is_refused_without_a_search(tiny_graph):
    """Robots that hold a one-robot segment with no end from now on close it for good: a
    goal behind such segments cannot be reached, and the search says so at once."""
    from agents.controllers.reservation import plan_route
    g = tiny_graph
    goal = g.station_node["K1"]
    before_goal = [n for n in range(len(g.kind)) if goal in g.succ[n]]
    start = next(n for n, k in enumerate(g.kind) if k == "cell" and n not in before_goal
                 and g.time_to["K1"][n] < float("inf") and g.resource[n] not in {g.resource[b] for b in before_goal})
    res = Reservations(g)
    for k, n in enumerate(before_goal):
        res.add(f"x{k}", [Stay(n, 5, INF, open=True)])
    closed = {g.resource[n] for n in before_goal}
    assert res.closed_from(5, "me") == closed and res.closed_from(4, "me") == set()
    assert res.closed_from(5, "x0") == {g.resource[n] for n in before_goal[1:]}   # its own hold is no wall
    assert not g.reaches(start, [goal], closed) and g.reaches(start, [goal], set())
    assert plan_route(res, "me", start, 10, 1, [("K1", 2)]) is None
    # held from later on: not closed now, and a robot early enough gets through before
    late = Reservations(g)
    for k, n in enumerate(before_goal):
        late.add(f"x{k}", [Stay(n, 500, INF, open=True)])
    assert late.closed_from(10, "me") == set()
    plan = plan_route(late, "me", start, 10, 1, [("K1", 2)])
    assert plan is not None and plan[-1].node == goal


def test_searches_left_out_when_nothing_changed_give_the_same_plans(make_env, monkeypatch):
    """A robot whose full search failed is not searched again in the next pass while the
    reservation table is unchanged (its version): the actions are those of a planner that
    searches every time (a table whose version never repeats)."""
    import itertools

    from agents.controllers import planner as planner_module

    class AlwaysChanged(Reservations):
        counter = itertools.count()
        version = property(lambda self: next(self.counter), lambda self, value: None)

    def run():
        env = make_env(layout="tiny", num_robots=24, safety="none", lifelong=True, demand="saturated", max_time=150.0)
        planner = ReservationPlanner(env)
        obs, _ = env.reset(seed=5)
        actions = []
        while env.agents:
            act = planner.act(obs)
            actions.append(sorted(act.items()))
            obs, *_ = env.step(act)
            obs = {a: obs[a] for a in env.agents}
        return actions, planner.skipped_searches

    actions, skipped = run()
    monkeypatch.setattr(planner_module, "Reservations", AlwaysChanged)
    every_time, none_skipped = run()
    assert skipped > 0 and none_skipped == 0
    assert actions == every_time


@pytest.mark.parametrize("cell_length", [2.0, 0.4])
def test_cells_are_at_most_cell_length_and_never_shorter_than_a_robot(cell_length):
    import sumo_env
    from agents.controllers.reservation import CELL
    env = sumo_env.parallel_env(layout="paper", num_robots=1)
    graph = SegmentGraph(env.floor, set(), cell_length=cell_length)
    robot = env.layout.robot.length
    env.close()
    cells = [(graph.end[k] - graph.start[k], graph.edge[k]) for k, kind in enumerate(graph.kind) if kind == CELL]
    assert all(length >= robot - 1e-9 for length, _ in cells)
    if cell_length >= robot:
        assert all(length <= cell_length + 1e-9 for length, _ in cells)
    # each aisle is cut into equal cells that cover it
    for edge, nodes in graph.edge_nodes.items():
        if graph.kind[nodes[0]] == CELL:
            assert graph.start[nodes[0]] == 0 and abs(graph.end[nodes[-1]] - float(env.floor.length[edge])) < 1e-9


def test_a_cell_length_that_is_not_positive_is_refused_in_one_line():
    with pytest.raises(ValueError, match="cell_length=0 must be a positive number of metres"):
        ReservationPlanner(None, cell_length=0)


@pytest.mark.parametrize("capacity", [0, -2, 2.5])
def test_a_station_capacity_that_is_no_whole_number_of_robots_is_refused_in_one_line(capacity):
    with pytest.raises(ValueError, match=f"station_capacity={capacity!r} must be a whole number of robots"):
        ReservationPlanner(None, station_capacity=capacity)


@pytest.mark.parametrize("layout", ["paper", "tiny", "plant"])
def test_a_station_queue_holds_the_robots_that_stand_in_file_up_to_its_stop(layout):
    """A station's queue capacity: robots of length + min gap standing one behind the other
    on its lane from the aisle's start up to the stop's far end, and no more; an explicit
    station_capacity overrides it."""
    import sumo_env
    env = sumo_env.parallel_env(layout=layout, num_robots=1)
    floor, robot = env.floor, env.layout.robot
    env.close()
    graph = SegmentGraph(floor, set())
    pitch = robot.length + robot.min_gap
    for name, station in floor.stations.items():
        cap = graph.capacity[graph.resource[graph.station_node[name]]]
        assert cap * pitch <= station.end + 1e-9 < (cap + 1) * pitch
        assert station.end <= floor.length[station.edge]
    fixed = SegmentGraph(floor, set(), station_capacity=2)
    assert {fixed.capacity[fixed.resource[n]] for n in fixed.station_node.values()} == {2}
