"""Space-time reservations on the aisle graph: the data and the search behind the
reservation planner (`agents.planner`).

The floor is cut into *segments*, the pieces of aisle a robot reserves:
  - cells: an aisle edge (one direction, all its lanes) cut into equal pieces of at most
    `cell_length` metres (2 by default, a robot's length and its gap, so that robots follow
    one another on a plan about as closely as they do on the floor), never shorter than a
    robot; one robot at a time;
  - junctions: the crossing at a node, one robot at a time whatever its turn;
  - stations: the whole edge of a pick-up or drop-off, a first-in first-out queue of as
    many robots as stand in file on its lane up to the stop's far end (robot length and gap
    each; or `station_capacity`): SUMO docks them one behind the other, none can overtake.
A *plan* is the list of segments a robot enters, each with its entry and exit time (whole
seconds). The reservation table holds every robot's plan and answers whether a new stay
[t_in, t_out] fits: a segment is occupied from t_in to t_out + CLEAR (the robot's rear
still in it), and on a station queue robots must also leave in the order they came.

`plan_route` is a safe-interval A* over (segment, entry time): from each segment it may
wait before moving on, and it enters the next segment at the earliest time of each window
in which that fits. The heuristic is the free-floor travel time, so plans are shortest in
time given the reservations of the robots planned before (prioritized planning). Its loop
runs compiled (`agents/controllers/compiled_search.py`, over the table's rows that
`Reservations` keeps in flat arrays beside its dictionaries); `plan_route_python` is the
same search in Python, the reference the compiled one is tested against.
"""
from __future__ import annotations

import heapq
import math
from dataclasses import dataclass

import numpy as np
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import dijkstra

from agents.controllers import compiled_search
from agents.controllers.intervals import BusyIntervals

CELL, JUNCTION, STATION = "cell", "junction", "station"
CLEAR = 2        # s a segment stays reserved after the front has left it (the rear, from rest)
HEADWAY = 1      # s between robots entering or leaving a station queue
INF = 10 ** 9    # an open-ended reservation: a robot without a plan holds its place


@dataclass(frozen=True)
class Stay:
    """One segment of a plan: entered at t_in, left (front into the next) at t_out. An
    `open` stay ends its plan: the robot is there at least until t_out, and when it leaves
    (or is removed) is for its next plan to say, so no departure order is promised for it."""
    node: int
    t_in: int
    t_out: int
    open: bool = False


def queue_room(station, robot) -> int:
    """How many robots stand in file on a station's lane from the aisle's start up to the
    far end of its stop (robot length and min gap each): the station queue's capacity."""
    return max(1, int(station.end // (robot.length + robot.min_gap)))


class SegmentGraph:
    """The search graph. A search node is a cell or station segment of an edge, or the
    crossing of a junction *coming from* a given edge (the turns allowed depend on it);
    `resource[node]` is what is reserved: the segment, or the junction itself."""

    def __init__(self, floor, blocked_edges: set[int], cell_length: float = 2.0,
                 station_capacity: int | None = None):
        self.floor = floor
        rb = floor.layout.robot
        self.vmax, self.robot_length = rb.max_speed, rb.length
        station_of_edge = {s.edge: s for s in floor.stations.values()}
        self.kind, self.edge, self.start, self.end, self.travel, self.resource = [], [], [], [], [], []
        self.capacity: list[int] = []     # per resource
        self.edge_nodes: dict[int, list[int]] = {}   # edge -> its segment nodes, in order
        self.junction_after: dict[int, int] = {}     # edge -> node crossing its end junction
        junction_resource: dict[int, int] = {}
        self.station_node: dict[str, int] = {}
        for e in range(len(floor.edge_ids)):
            if e in blocked_edges:
                continue
            length = float(floor.length[e])
            if e in station_of_edge:
                bounds = [(0.0, length)]
            else:
                # at most cell_length long, and never shorter than a robot (whose body must
                # span at most two cells: the one its front is in and its rear's)
                n = max(1, min(math.ceil(length / cell_length - 1e-9), int(length // self.robot_length)))
                bounds = [(length * k / n, length * (k + 1) / n) for k in range(n)]
            nodes = []
            for a, b in bounds:
                kind = STATION if e in station_of_edge else CELL
                capacity = (1 if kind == CELL else station_capacity if station_capacity is not None
                            else queue_room(station_of_edge[e], rb))
                nodes.append(self._add(kind, e, a, b, math.ceil((b - a) / self.vmax - 1e-9),
                                       self._new_resource(kind, capacity)))
            self.edge_nodes[e] = nodes
            if e in station_of_edge:
                self.station_node[station_of_edge[e].name] = nodes[0]
            node = int(floor.to_node[e])
            if node not in junction_resource:
                junction_resource[node] = self._new_resource(JUNCTION, 1)
            crossing = float(max(floor.via[e][floor.out[e] >= 0], default=1.0))
            self.junction_after[e] = self._add(JUNCTION, e, length, length + crossing,
                                               max(1, math.ceil(crossing / self.vmax - 1e-9)), junction_resource[node])
        self.succ: list[list[int]] = [[] for _ in self.kind]
        for e, nodes in self.edge_nodes.items():
            for a, b in zip(nodes, nodes[1:]):
                self.succ[a].append(b)
            self.succ[nodes[-1]].append(self.junction_after[e])
        # a crossing of the junction at each edge's start (any edge leading in: one resource)
        self.junction_into: dict[int, int] = {}
        for e in self.edge_nodes:
            for f in floor.out[e]:
                if f >= 0 and int(f) in self.edge_nodes:
                    self.succ[self.junction_after[e]].append(self.edge_nodes[int(f)][0])
                    self.junction_into.setdefault(int(f), self.junction_after[e])
        travel = np.array(self.travel, dtype=np.int64)
        # free-floor time from entering a node to entering each station's segment
        n = len(self.kind)
        rows = [a for a in range(n) for _ in self.succ[a]]
        cols = [b for a in range(n) for b in self.succ[a]]
        graph = csr_matrix((travel[rows].astype(float), (rows, cols)), shape=(n, n))
        targets = list(self.station_node)
        to = dijkstra(graph.T.tocsr(), directed=True, indices=[self.station_node[s] for s in targets])
        self.time_to = {s: to[k] for k, s in enumerate(targets)}
        self.time_to_list = {s: to[k].tolist() for k, s in enumerate(targets)}   # fast to index

    def arrays(self) -> compiled_search.GraphArrays:
        """The graph as the compiled search reads it (built on first use)."""
        if getattr(self, "_arrays", None) is None:
            self._arrays = compiled_search.GraphArrays(self)
        return self._arrays

    def _new_resource(self, kind: str, capacity: int) -> int:
        self.capacity.append(capacity)
        return len(self.capacity) - 1

    def _add(self, kind, edge, start, end, travel, resource) -> int:
        self.kind.append(kind)
        self.edge.append(edge)
        self.start.append(start)
        self.end.append(end)
        self.travel.append(travel)
        self.resource.append(resource)
        return len(self.kind) - 1

    def reaches(self, start: int, goals: list[int], closed: set[int]) -> bool:
        """Whether a way leads from `start` through each of `goals` in turn that enters no
        node of a `closed` resource (time left aside)."""
        for goal in goals:
            seen, todo = {start}, [start]
            while todo and goal not in seen:
                for m in self.succ[todo.pop()]:
                    if m not in seen and self.resource[m] not in closed:
                        seen.add(m)
                        todo.append(m)
            if goal not in seen:
                return False
            start = goal
        return True

    def locate(self, edge: int, pos: float) -> int:
        """The node a robot's front is in on an aisle at `pos`, or -1 (a blocked aisle)."""
        nodes = self.edge_nodes.get(edge)
        if nodes is None:
            return -1
        for nd in nodes:
            if pos < self.end[nd]:
                return nd
        return nodes[-1]


class Reservations:
    """Every robot's stays, per resource: resource -> list of (t_in, t_out, robot)."""

    def __init__(self, graph: SegmentGraph):
        self.graph = graph
        self.table: dict[int, list] = {}
        self.latest: dict[int, int] = {}   # resource -> a time after which nothing is reserved
        self.held: dict = {}               # robot -> resources it has entries on
        self._busy: dict[int, BusyIntervals] = {}   # one-robot resource -> its busy intervals, while unchanged
        self.held_open: dict = {}          # robot -> {one-robot resource: entry} of its open-ended stays
        self.version = 0                   # counts changes: an unchanged table gives a search the same answer
        self.rows = compiled_search.StayArrays(len(graph.capacity))   # the same stays, for the compiled search
        self.codes: dict = {}              # robot -> its number in `rows`

    def add(self, robot, stays: list[Stay]):
        self.version += 1
        if not stays:
            return
        code = self.codes.setdefault(robot, len(self.codes))
        resource, latest, table = self.graph.resource, self.latest, self.table
        held = self.held.setdefault(robot, set())
        rows = []
        for s in stays:
            r = resource[s.node]
            rows.append((r, s.t_in, s.t_out, code, s.open))
            table.setdefault(r, []).append((s.t_in, s.t_out, robot, s.open))
            latest[r] = max(latest.get(r, -INF), s.t_in, s.t_out) + CLEAR + HEADWAY
            held.add(r)
            self._busy.pop(r, None)
            if s.t_out >= INF and self.graph.capacity[r] == 1:
                spots = self.held_open.setdefault(robot, {})
                spots[r] = min(spots.get(r, INF), s.t_in)
        # the same stays and `latest` for the compiled search, in one numpy call each
        self.rows.add(code, rows)
        touched = [x[0] for x in rows]
        self.rows.latest[touched] = [latest[r] for r in touched]

    def remove(self, robot):
        self.version += 1
        self.held_open.pop(robot, None)
        if robot in self.codes:
            self.rows.remove(self.codes[robot])
        for r in self.held.pop(robot, ()):
            self._busy.pop(r, None)
            self.table[r] = [x for x in self.table[r] if x[2] != robot]
            self.latest[r] = max((max(x[0], x[1]) + CLEAR + HEADWAY for x in self.table[r]), default=-INF)
            self.rows.latest[r] = self.latest[r]

    def closed_from(self, t: int, robot) -> set[int]:
        """One-robot resources another robot holds from t or before with no end: nobody else
        enters them at t or later."""
        return {r for o, spots in self.held_open.items() if o != robot for r, t_in in spots.items() if t_in <= t}

    def free_after(self, node: int) -> int:
        return self.latest.get(self.graph.resource[node], -INF)

    def busy(self, node: int, robot) -> BusyIntervals | None:
        """The busy intervals of node's resource if one robot at a time may be there and
        `robot` has no stay of its own there (else None: ask `fits`)."""
        res = self.graph.resource[node]
        if self.graph.capacity[res] != 1 or res in self.held.get(robot, ()):
            return None
        busy = self._busy.get(res)
        if busy is None:
            busy = self._busy[res] = BusyIntervals([(x[0], x[1] + CLEAR) for x in self.table.get(res, ())])
        return busy

    def fits(self, node: int, t_in: int, t_out: int, robot, sharing=(), open_: bool = False) -> bool:
        """Whether `robot` may occupy node's resource from t_in to t_out (+ CLEAR), beside
        the robots in `sharing` (robots that start in the same cell, side by side); `open_`
        for the stay that ends a plan."""
        if not sharing:
            busy = self.busy(node, robot)
            if busy is not None:
                return busy.fits(t_in, t_out + CLEAR)
        res = self.graph.resource[node]
        others = [x for x in self.table.get(res, ()) if x[2] != robot and x[2] not in sharing]
        if not others:
            return True
        end = t_out + CLEAR
        cap = self.graph.capacity[res]
        if cap == 1:
            return all(t_in > x[1] + CLEAR or x[0] > end for x in others)
        # a station queue: first in, first out (none leaves before one that came in earlier),
        # at most `cap` inside at once
        for o_in, o_out, _, o_open in others:
            if o_in <= t_in:
                if t_in < o_in + HEADWAY or (not open_ and t_out < o_out + HEADWAY):
                    return False
            elif o_in < t_in + HEADWAY or (not o_open and o_out < t_out + HEADWAY):
                return False
        overlapping = [(x[0], x[1] + CLEAR) for x in others if x[0] <= end and x[1] + CLEAR >= t_in]
        if len(overlapping) < cap:
            return True
        points = sorted({max(t_in, a) for a, _ in overlapping} | {t_in})
        return all(sum(a <= p <= b for a, b in overlapping) < cap for p in points)

    def in_file(self, node: int, t_in: int, t_out: int, sharing) -> bool:
        """Robots that start together in a station queue (`sharing`) stand in file there:
        leaving at t_out, none leaves before one ahead of it (an earlier t_in) nor after one
        behind it, whatever the queue's capacity allows (`fits` leaves them out)."""
        if self.graph.capacity[self.graph.resource[node]] == 1:
            return True
        for o_in, o_out, o, o_open in self.table.get(self.graph.resource[node], ()):
            if o in sharing and ((o_in < t_in and t_out < o_out + HEADWAY)
                                 or (o_in > t_in and not o_open and o_out < t_out + HEADWAY)):
                return False
        return True


def exit_times(res: Reservations, robot, node: int, t_in: int, lo: int, hi: int, here_free_after: int,
               hold_sharing, nxt: int, nstay: int, last: bool):
    """The times in [lo, hi] at which `robot`, in `node` since t_in, may leave it for `nxt`
    (staying there `nstay` s, `last`: the stay that ends its plan): the first second of
    each window in which nxt is free, for as long as the robot can still hold node (checked
    up to `here_free_after`, beside `hold_sharing`). On one-robot segments from the busy
    intervals (`agents/controllers/intervals.py`), elsewhere second by second."""
    here = res.busy(node, robot) if here_free_after < INF and not hold_sharing else None
    there = res.busy(nxt, robot)
    if here is not None and there is not None:
        breaks = max(lo, here.earliest_start_ending_from(t_in) - CLEAR)   # first exit it cannot wait for
        yield from there.window_starts(lo, breaks - 1 if breaks <= min(here_free_after, hi) else hi, nstay + CLEAR)
        return
    next_free_after = res.free_after(nxt)
    was_free = False
    for t_out in range(lo, hi + 1):
        if t_out <= here_free_after and not res.fits(node, t_in, t_out, robot, hold_sharing):
            return  # cannot hold this segment any longer
        free = ((t_out > next_free_after or res.fits(nxt, t_out, t_out + nstay, robot, open_=last))
                and (not hold_sharing or res.in_file(node, t_in, t_out, hold_sharing)))
        if free and not was_free:
            yield t_out
        was_free = free
        if free and t_out > next_free_after and t_out > here_free_after:
            return  # free from here on: no later window to try


def _legs(g, goals: list[tuple[str, int]]):
    """Per goal of a plan: its station node, its dwell, the free-floor times to it from every
    node, and the free-floor time from reaching it on (the legs after it and the last dwell)."""
    goal_node = [g.station_node[s] for s, _ in goals]
    dwell = [d for _, d in goals]
    time_to = [g.time_to_list[s] for s, _ in goals]
    after = [sum(dwell[k - 1] + time_to[k][goal_node[k - 1]] for k in range(leg + 1, len(goals))) + dwell[-1]
             for leg in range(len(goals))]
    return goal_node, dwell, time_to, after


def plan_route(res: Reservations, robot, start: int, t_start: int, first_stay: int, goals: list[tuple[str, int]],
               sharing=(), horizon: int = 2400, max_expansions: int = 4000, max_wait: int = 120,
               partial: bool = False) -> list[Stay] | None:
    """Earliest-arrival plan for `robot` entering node `start` at `t_start` and staying
    there at least `first_stay` s, then visiting `goals` in order: (station, dwell s)
    pairs; its stay in each goal's station segment includes the dwell. After the last
    goal the robot leaves the floor (delivered and removed, or parked). None if no plan
    fits the reservations within `horizon` s or `max_expansions` search steps; with
    `partial`, the way to the place nearest the goal where the robot can then wait for as
    long as it takes (a cell nobody else has reserved from then on) instead, if any.
    The search of `plan_route_python`, compiled (`compiled_search.search`): the same plans."""
    g = res.graph
    goal_node, dwell, time_to, after = _legs(g, goals)
    leg0 = 0
    while leg0 < len(goals) and start == goal_node[leg0]:   # starting in (or at) a goal
        leg0 += 1
    if leg0 == len(goals):  # already at the last goal: stay until done
        stay = Stay(start, t_start, t_start + first_stay, open=True)
        return [stay] if res.fits(start, stay.t_in, stay.t_out, robot, sharing, open_=True) else None
    h0 = time_to[leg0][start] + after[leg0]
    if not math.isfinite(h0):
        return None
    arrays = g.arrays()
    if not partial:
        closed = np.zeros(len(g.capacity), np.bool_)
        closed[list(res.closed_from(t_start, robot))] = True
        if not compiled_search.reaches(arrays.succ_ptr, arrays.succ, arrays.resource, start,
                                       np.array(goal_node[leg0:], np.int64), closed):
            return None   # robots holding their places for good cut it off: no search would get through
    shared = np.zeros(len(res.codes) + 1, np.bool_)
    for o in sharing:
        if o in res.codes:
            shared[res.codes[o]] = True
    outcome, nodes, t_ins, parents, k, last_node, last_in, last_stay = compiled_search.search(
        arrays.succ_ptr, arrays.succ, arrays.resource, arrays.travel, arrays.junction, arrays.capacity,
        res.rows.rows, res.rows.n, res.rows.latest, res.codes.get(robot, -2), shared, bool(sharing),
        start, t_start, first_stay, leg0, float(h0), np.array(goal_node, np.int64), np.array(dwell, np.int64),
        arrays.time_to_of(tuple(s for s, _ in goals)), np.array(after, np.float64),
        horizon, max_expansions, max_wait, partial)
    if outcome == compiled_search.NOT_FOUND:
        return None
    if outcome == compiled_search.FOUND:
        stays, t_next = [Stay(int(last_node), int(last_in), int(last_in + last_stay), open=True)], int(last_in)
    else:
        stays, t_next = [], INF
    while k >= 0:
        ti = int(t_ins[k])
        stays.append(Stay(int(nodes[k]), ti, t_next, open=t_next == INF))
        t_next, k = ti, parents[k]
    return stays[::-1]


def plan_route_python(res: Reservations, robot, start: int, t_start: int, first_stay: int,
                      goals: list[tuple[str, int]], sharing=(), horizon: int = 2400, max_expansions: int = 4000,
                      max_wait: int = 120, partial: bool = False) -> list[Stay] | None:
    """`plan_route` in Python, as the search was first written: the reference the compiled
    search is tested against (the same arguments, the same plans)."""
    g = res.graph
    goal_node, dwell, time_to, after = _legs(g, goals)

    def h(node, leg):  # free-floor time still needed, from entering `node` with `leg` goals reached
        if leg == len(goals):
            return 0
        return time_to[leg][node] + after[leg]   # inf where no way leads on

    leg0 = 0
    stay0 = first_stay
    while leg0 < len(goals) and start == goal_node[leg0]:   # starting in (or at) a goal
        leg0 += 1
    if leg0 == len(goals):  # already at the last goal: stay until done
        stay = Stay(start, t_start, t_start + stay0, open=True)
        return [stay] if res.fits(start, stay.t_in, stay.t_out, robot, sharing, open_=True) else None
    h0 = h(start, leg0)
    if not math.isfinite(h0):
        return None
    if not partial and not g.reaches(start, goal_node[leg0:], res.closed_from(t_start, robot)):
        return None   # robots holding their places for good cut it off: no search would get through
    counter = 0
    # state: (f, tie, t_in, node, leg, min_stay, parent index); parents kept in a list
    frontier = [(t_start + h0, 0, t_start, start, leg0, stay0, -1)]
    parents: list[tuple] = []
    seen = set()
    best_rest = None  # partial plans: (time still to go, index in parents) of the best place to wait
    limit = t_start + horizon
    while frontier and counter < max_expansions:
        f, _, t_in, node, leg, min_stay, parent = heapq.heappop(frontier)
        key = (node, t_in, leg)
        if key in seen:
            continue
        seen.add(key)
        parents.append((node, t_in, parent))
        me = len(parents) - 1
        counter += 1
        # a place to wait: a one-robot cell (never a junction, where nobody may stand)
        if (partial and me > 0 and g.capacity[g.resource[node]] == 1 and g.kind[node] != JUNCTION
                and res.fits(node, t_in, INF, robot)):
            rest = f - t_in
            if best_rest is None or rest < best_rest[0]:
                best_rest = (rest, me)
        # past this time nothing else is reserved (holding a station queue longer can still
        # break the order of robots that came in after, so it is always checked)
        here_free_after = (res.free_after(node) if g.capacity[g.resource[node]] == 1 and node != start
                           else INF)
        hold_sharing = sharing if node == start and t_in == t_start else ()
        lo = t_in + min_stay
        hi = min(lo + max_wait, limit)
        for nxt in g.succ[node]:
            nleg = leg + 1 if nxt == goal_node[leg] else leg
            if nleg == len(goals):
                nstay = g.travel[nxt] + dwell[-1]
            else:
                nstay = g.travel[nxt] + (dwell[leg] if nleg > leg else 0)
            hn = h(nxt, nleg)
            if not math.isfinite(hn):
                continue
            for t_out in exit_times(res, robot, node, t_in, lo, hi, here_free_after,
                                    hold_sharing, nxt, nstay, nleg == len(goals)):
                if (nxt, t_out, nleg) in seen:
                    continue
                if nleg == len(goals):  # arrived: the plan ends with the last dwell
                    stays = [Stay(nxt, t_out, t_out + nstay, open=True)]
                    t_next, k = t_out, me
                    while k >= 0:
                        nd, ti, k = parents[k]
                        stays.append(Stay(nd, ti, t_next))
                        t_next = ti
                    return stays[::-1]
                heapq.heappush(frontier, (t_out + hn, counter * 1000 + len(frontier), t_out, nxt, nleg, nstay, me))
    if best_rest is None:
        return None
    stays, t_next, k = [], INF, best_rest[1]
    while k >= 0:
        nd, ti, k = parents[k]
        stays.append(Stay(nd, ti, t_next, open=t_next == INF))
        t_next = ti
    return stays[::-1]
