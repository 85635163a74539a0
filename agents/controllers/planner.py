"""The reservation planner: what a factory would run instead of a learned controller.

A central fleet manager plans every robot's route to its next station in space and time over the aisle graph
(prioritized planning: robots one after another, each with a safe-interval A* against the
reservations of those planned before it; see `agents.reservation`) and then lets each
robot into a segment only when its turn there has come:

  - the plans fix, for every segment, the order in which robots pass it (by planned time);
  - a robot may enter a segment only when every robot before it in that order has left it
    (a station queue: when fewer than its capacity are inside and all before it have
    entered), and into a junction only when the segment after it is its turn as well;
  - the robot drives at full speed while it can still stop before the first segment it
    has no turn on, and brakes otherwise.

Following the order, not the clock, keeps the fleet free of collisions and gridlock when
robots run late (an action-dependency graph, Hönig et al. 2019). A plan takes a robot to
its next station only (the pick-up, then the drop-off), and the robot is planned again
from where it stands when it has loaded, when it gets a new order (lifelong operation), when it has strayed
from its plan, when it is more than `retime_after` seconds behind its plan, when it stands
before a junction more than `early_by` seconds before its turn there while the robot whose
turn comes first is still on its way (it may fit in before that robot), when it stands
at a station it is done with (loaded or unloaded) waiting for its turn at the exit junction
(with the robots due there within `exit_priority` s that can still stop yielding: it is
planned before them, so the station is free for the next robot; one with no plan out of
the station is searched again every EXIT_RETRY s), and every
`replan_every` seconds while it stands without a full plan (every 6 x `replan_every` on its
way to the place where its partial plan lets it wait, reserved, until a plan fits).
Planning is incremental: only those robots, and the
robots whose remaining plans they would run into where they stand, are planned again,
against what is left of everyone else's plans; a robot keeps its plan's entry time for the
segment it is in, so its place in that segment's order holds, and every other stay is
searched against, so the plans stay conflict-free in one timeline and the order stays free
of cycles. The whole fleet is planned only at the start of an episode (or with
`incremental=False`, as before: a whole-fleet replan at every such event).

The planner acts through the same `act(observations)` as every controller, reading the
fleet's positions from `env.fleet_state()` as a fleet manager would. It needs none of
SUMO's safety: it runs with safety="none", its reservations alone keeping robots apart.
"""
from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from agents.controllers.rules import ACCELERATE, DECELERATE, HOLD, KEEP, RIGHT, STOP, shortest_direction
from agents.controllers.reservation import CELL, CLEAR, HEADWAY, INF, JUNCTION, STATION, Reservations, SegmentGraph, Stay, plan_route
from sumo_env.actions import encode
from sumo_env.gridlock import STATIONARY

TO_PICKUP, LOADING, TO_DROPOFF, UNLOADING = "to_pickup", "loading", "to_dropoff", "unloading"
STOP_MARGIN = 0.3   # m kept before a segment the robot has no turn on
SEARCH_METRES = 16000.0   # a search expands at most this many metres of cells (4000 cells of 4 m)
EXIT_RETRY = 2.0   # s between searches for a robot with no plan out of a station it is done with


class ReservationPlanner:
    name = "planner"
    safety = "none"

    def __init__(self, env, cell_length: float = 2.0, station_capacity: int | None = None, replan_every: float = 10.0,
                 incremental: bool = True, retime_after: float | None = 5.0, early_by: float | None = 8.0,
                 exit_priority: float | None = 20.0):
        if not cell_length > 0:
            raise ValueError(f"cell_length={cell_length!r} must be a positive number of metres (2.0 by default)")
        if early_by is not None and not early_by > 0:
            raise ValueError(f"early_by={early_by!r} must be a positive number of seconds (8.0 by default), "
                             "or None to keep robots waiting for their planned turn")
        if exit_priority is not None and not exit_priority > 0:
            raise ValueError(f"exit_priority={exit_priority!r} must be a positive number of seconds (20.0 by "
                             "default), or None to plan robots leaving a station like any other")
        if station_capacity is not None and not (isinstance(station_capacity, int) and station_capacity >= 1):
            raise ValueError(f"station_capacity={station_capacity!r} must be a whole number of robots, at least 1 "
                             "(or None: as many as stand in file up to each stop)")
        self.env = env
        self.cell_length, self.station_capacity = cell_length, station_capacity
        # a search reaches about as far whatever the cells: SEARCH_METRES of cells expanded
        self.max_expansions = max(1, round(SEARCH_METRES / cell_length))
        self.replan_every = replan_every
        self.graph = None
        self._graph_key = None
        self._episode = None
        self.replans = 0            # plannings, of the whole fleet or of some robots
        self.full_replans = 0       # plannings of the whole fleet
        self.replanned_robots = 0   # robots planned, summed over the plannings
        self.skipped_searches = 0   # searches left out: nothing had changed since the robot's last one failed
        self.incremental = incremental
        self.retime_after, self.retimed, self.retried = retime_after, {}, {}
        self.early_by, self.advanced = early_by, {}
        self.exit_priority, self.exit_checked = exit_priority, {}
        self.yielded = 0            # robots planned again to let a robot leaving a station go first
        self.last_yields = []
        self.dwell_started, self._dwell_phase = {}, {}
        self.plans, self.sharing = {}, set()

    # ------------------------------------------------------------------ planning
    def _ensure_graph(self, blocked):
        if self._graph_key != blocked:
            self.graph = SegmentGraph(self.env.floor, set(blocked), self.cell_length, self.station_capacity)
            self._graph_key = blocked

    def _goals(self, phase, pickup, dropoff):
        """The next station of the robot's task, with its dwell: (station, dwell) to plan to.
        A plan goes one leg at a time (to the pick-up, then from it to the drop-off once the
        robot has loaded), not over the whole task: the leg to the drop-off is planned
        against the reservations of when the robot can really leave the pick-up, not of
        minutes before, and the shorter search fits where a whole-task one runs out."""
        lay = self.env.layout
        if phase == TO_PICKUP:
            return [(pickup, math.ceil(lay.load_time))]
        if phase == LOADING:
            return [(pickup, 0)]  # its dwell is in its first stay
        return [(dropoff, math.ceil(lay.unload_time))]

    @staticmethod
    def _leg(fs, i):
        """Which leg of which task robot i is on: a new one is planned."""
        return fs["task"][i], fs["phase"][i] in (TO_DROPOFF, UNLOADING)

    def _where(self, i, fs):
        """The search node robot i's front is in (a junction crossing: the one its plan or
        its route says), and the node its rear is still in, or -1."""
        g = self.graph
        edge, pos = int(fs["edge"][i]), float(fs["pos"][i])
        if fs["internal"][i]:
            plan, cur = self.plans.get(i), self.cur.get(i, 0)
            if plan is not None:
                for j in (cur, cur + 1):
                    if j < len(plan) and g.kind[plan[j].node] == JUNCTION:
                        return plan[j].node, (plan[j - 1].node if j > 0 else -1)
            return g.junction_into.get(edge, -1), -1
        node = g.locate(edge, pos)
        if node < 0:
            return -1, -1
        rear = -1
        if pos - g.start[node] < g.robot_length + STOP_MARGIN:
            nodes = g.edge_nodes[edge]
            k = nodes.index(node)
            rear = nodes[k - 1] if k > 0 else g.junction_into.get(edge, -1)
        return node, rear

    def _start(self, i, fs, now, keep_order: bool = False):
        """(node, rear, t_in, rear_in) robot i is planned from, or None when it is on no
        segment. With `keep_order`, a robot still where its plan has it keeps the entry times
        of its plan there, and so its place in the order of those segments."""
        g = self.graph
        node, rear = self._where(i, fs)
        if node < 0:
            return None
        t_in, rear_in = now, now - 1
        queue = g.capacity[g.resource[node]] > 1
        if queue:  # inside a station queue: the front-most came first, whatever the plans said
            t_in = now - 1 - 2 * int(fs["pos"][i])
        plan, cur = self.plans.get(i), self.cur.get(i, 0)
        if keep_order and not queue and plan is not None and cur < len(plan) and plan[cur].node == node:
            t_in = min(t_in, plan[cur].t_in)
            if rear >= 0 and cur > 0 and g.resource[plan[cur - 1].node] == g.resource[rear]:
                rear_in = min(rear_in, plan[cur - 1].t_in)
        return node, rear, t_in, rear_in

    def replan(self, fs, live, only=None):
        """Plan robots from where they stand, one after another: every robot on the floor,
        or (`only`) those robots and the ones their new plans would run into where they
        stand (`_in_the_way`); everyone else keeps the plan it has, and its turns."""
        self._ensure_graph(fs["blocked"])
        g, now = self.graph, int(math.floor(fs["time"]))
        if only is not None and self.plans:
            live_set = set(live)
            chosen = {i for i in only if i in live_set}
            if self.exit_priority is not None:
                chosen |= self._yielding(chosen, fs, now, live_set)
            starts = {}
            for _ in range(6):  # grow the set until nobody outside it is in its way
                for i in chosen - set(starts):
                    starts[i] = self._start(i, fs, now, keep_order=True)
                self._plan_some(fs, now, chosen, starts)
                more = self._in_the_way(chosen, starts, live_set)
                if not more:
                    break
                chosen |= more
            else:
                only = None
            if only is not None:
                self.replanned_robots += sum(1 for i in chosen if starts[i] is not None)
        if only is None or not self.plans:
            self.plans, self.cur, self.done_upto = {}, {}, {}
            self.sharing, self.unplanned, self.legs_planned = set(), set(), {}
            self.full_replans += 1
            self.last_retry = fs["time"]
            chosen = set(live)
            starts = {i: self._start(i, fs, now) for i in live}
            self._plan_some(fs, now, chosen, starts)
            self.replanned_robots += sum(1 for i in chosen if starts[i] is not None)
        self.last_replan = fs["time"]
        self.legs_planned.update({i: self._leg(fs, i) for i in chosen})
        self.replans += 1
        self._build_order()

    def _plan_some(self, fs, now, chosen: set, starts: dict):
        """Plan the robots in `chosen` (from `starts`) against what is left of everyone
        else's plans, the front-most first."""
        g = self.graph
        self.res = Reservations(g)
        for k, stays in self.plans.items():  # what the others have not done yet
            if k not in chosen and self.done_upto[k] < len(stays):
                self.res.add(k, stays[self.done_upto[k]:])
        placed = {i: st for i, st in starts.items() if st is not None}
        for i in chosen:
            if i not in placed and i in self.plans:  # on no segment (a blocked aisle): nothing holds
                self.done_upto[i] = self.cur[i] = len(self.plans[i])
        # who shares a start cell with whom (side by side on two lanes, or a robot still in the
        # same cell as the one ahead of it): they may stay there together
        by_resource = {}
        for i, (node, *_) in placed.items():
            by_resource.setdefault(g.resource[node], []).append(i)
        # a robot's rear still in the cell the next robot's front is in (start places closer
        # than a cell and a robot length) is a start they share, too
        for i, (_, rear, *_) in placed.items():
            if rear >= 0:
                by_resource.setdefault(g.resource[rear], []).append(i)
        self.sharing = ({grp for grp in self.sharing if not grp & chosen}
                        | {frozenset(group) for group in by_resource.values() if len(group) > 1})
        for i, (node, rear, t_in, rear_in) in placed.items():
            self._hold_place(i, node, rear, t_in, now, rear_in)
        # front-most on its aisle first, robots at stations and in junctions before the rest
        order = sorted(placed, key=lambda i: (g.kind[placed[i][0]] not in (JUNCTION, STATION),
                                              -float(fs["pos"][i]), float(fs["deadline"][i])))
        pending = list(order)
        failed_at = {}   # robot -> the table's version just after its full search failed
        # passes: a robot blocked by one not yet planned may fit next time; in the last, who
        # still has no plan gets the way to the best place to wait (the rest next time)
        for last in (False, False, True):
            left = []
            for i in pending:
                if not last and failed_at.get(i) == self.res.version:
                    left.append(i)   # nothing changed since its search failed: it would fail again
                    self.skipped_searches += 1
                    continue
                node, rear, t_in, rear_in = placed[i]
                # robots outside `chosen` with stays where it stands are checked after (_in_the_way)
                outside = {x[2] for x in self.res.table.get(g.resource[node], ()) if x[2] not in chosen}
                sharing = frozenset(j for j in by_resource[g.resource[node]] if j != i) | outside
                version, held = self.res.version, self.plans[i]
                if not self._plan_one(i, node, rear, t_in, now, fs, sharing, partial=last, rear_in=rear_in):
                    left.append(i)
                    if self.plans[i] == held:   # it holds its place as before: the table is as it was
                        self.res.version = version
                    failed_at[i] = self.res.version
            pending = left
            if not pending:
                break
        self.unplanned = ({i for i in self.unplanned if i not in chosen}
                          | {i for i in placed if self.plans[i][-1].t_out >= INF})

    def _leaving(self, i, fs):
        """The station node robot i stands first in and is done with (loaded at its pick-up,
        unloaded at its drop-off, or a station on its way), or None."""
        g = self.graph
        node, _ = self._where(i, fs)
        if node < 0 or g.kind[node] != STATION or fs["phase"][i] in (LOADING, UNLOADING) or fs["internal"][i]:
            return None
        target = fs["pickup"][i] if fs["phase"][i] == TO_PICKUP else fs["dropoff"][i]
        if g.station_node.get(target) == node or self._queue_leader(i, node, fs, float(fs["pos"][i])) is not None:
            return None
        return node

    def _yielding(self, chosen: set, fs, now: int, live: set) -> set:
        """Robots due within `exit_priority` s at the junction by which a chosen robot leaves
        the station it is done with, and that can still stop before it: planned again with
        it, after it (robots at stations are planned first). Without this, a robot planned
        when it has loaded or unloaded fits in behind the through traffic planned before it
        and waits at the stop, and the station serves no one meanwhile; at 160 robots that
        was the planner's largest loss (unloaded robots standing at drop-offs)."""
        g = self.graph
        found = set()
        self.last_yields = []   # (robot leaving, its exit junction's resource, the robots yielding to it)
        for i in chosen:
            node = self._leaving(i, fs)
            if node is None:
                continue
            junction = g.resource[g.junction_after[g.edge[node]]]
            before = set(found)
            for t_in, o, jo in self.visits.get(junction, ()):
                if t_in > now + self.exit_priority:
                    break
                if o in chosen or o in found or o not in live or jo < self.done_upto[o] or jo >= len(self.plans[o]):
                    continue
                plan, cur = self.plans[o], self.cur[o]
                if jo <= cur or fs["internal"][o] or g.kind[plan[cur].node] != CELL:
                    continue   # in the junction already, or at a station (planned first anyway)
                room = g.end[plan[cur].node] - float(fs["pos"][o]) + sum(
                    g.end[s.node] - g.start[s.node] for s in plan[cur + 1:jo])
                if self._stopping_distance(float(fs["speed"][o])) <= room - STOP_MARGIN:
                    found.add(o)
            if found - before:
                self.last_yields.append((i, junction, found - before))
        self.yielded += len(found)
        return found

    def _in_the_way(self, chosen: set, starts: dict, live: set) -> set:
        """Robots outside `chosen` whose stays not yet left, where a chosen robot stands,
        no longer fit its new plan there (or would enter while it is there): they are planned
        again with it. Every other stay is searched against, so it fits by construction."""
        g, found = self.graph, set()
        for i in chosen:
            if starts.get(i) is None:
                continue
            first = self.plans[i][: 2 if starts[i][1] >= 0 else 1]  # its rear's stay and its own
            mine = Reservations(g)
            mine.add(i, first)
            for s in first:
                r = g.resource[s.node]
                for _, o, jo in self.visits.get(r, ()):
                    if o in chosen or o in found or o not in live or jo < self.done_upto[o] or jo >= len(self.plans[o]):
                        continue
                    so = self.plans[o][jo]
                    inside = self.cur[o] == jo
                    if inside and g.capacity[r] == 1:
                        self.sharing.add(frozenset((i, o)))
                        continue  # side by side in one cell, as in a whole replan
                    if inside:  # in the same station queue: its order there is where they stand
                        found.add(o)
                        continue
                    # a station queue: against everyone's stays there, as its room is shared
                    # by all of them (a chosen robot leaving later can fill it for a robot due
                    # in, though each pair of them fits)
                    table = mine if g.capacity[r] == 1 else self.res
                    if (not table.fits(so.node, so.t_in, so.t_out, o, open_=so.open)
                            or (so.t_in < s.t_in and not inside)):
                        found.add(o)
        return found

    def _hold_place(self, i, node, rear, t_in, now, rear_in=None):
        """A robot without a plan keeps its place (and its rear's) reserved, open-ended."""
        rear_in = now - 1 if rear_in is None else rear_in
        stays = ([Stay(rear, rear_in, now)] if rear >= 0 else []) + [Stay(node, t_in, INF, open=True)]
        self.res.remove(i)
        self.res.add(i, stays)
        self.plans[i] = stays
        self.cur[i] = len(stays) - 1
        self.done_upto[i] = 0

    def _plan_one(self, i, node, rear, t_in, now, fs, sharing, partial=False, rear_in=None) -> bool:
        g, lay = self.graph, self.env.layout
        phase = fs["phase"][i]
        goals = self._goals(phase, fs["pickup"][i], fs["dropoff"][i])
        pos = float(fs["pos"][i])
        remaining = max(0, math.ceil((g.end[node] - pos) / g.vmax)) if g.kind[node] != JUNCTION else g.travel[node]
        target = fs["pickup"][i] if phase in (TO_PICKUP, LOADING) else fs["dropoff"][i]
        if phase in (TO_PICKUP, TO_DROPOFF) and node == g.station_node.get(target):
            remaining += math.ceil(lay.load_time if phase == TO_PICKUP else lay.unload_time)  # docking there
        if phase in (LOADING, UNLOADING):
            started = self.dwell_started.get(i, fs["time"])
            dwell = lay.load_time if phase == LOADING else lay.unload_time
            remaining = math.ceil(max(0.0, started + dwell - fs["time"])) + (
                math.ceil((g.end[node] - pos) / g.vmax) if phase == LOADING else 1)
        first_stay = (now - t_in) + remaining
        self.res.remove(i)
        plan = plan_route(self.res, i, node, t_in, first_stay, goals, sharing=sharing, partial=partial,
                          max_expansions=self.max_expansions)
        rear_in = now - 1 if rear_in is None else rear_in
        if plan is None:
            self._hold_place(i, node, rear, t_in, now, rear_in)
            return False
        stays = ([Stay(rear, rear_in, now)] if rear >= 0 else []) + plan
        self.res.add(i, stays)
        self.plans[i] = stays
        self.cur[i] = 1 if rear >= 0 else 0
        self.done_upto[i] = 0
        return True

    def _build_order(self):
        """For every resource, the robots' stays in the order they are planned to come."""
        g = self.graph
        self.visits = {}
        for i, stays in self.plans.items():
            for j, s in enumerate(stays):
                self.visits.setdefault(g.resource[s.node], []).append((s.t_in, i, j))
        for v in self.visits.values():
            v.sort()

    # ------------------------------------------------------------------ execution
    def _turn(self, i, j) -> bool:
        """Whether stay j of robot i may be entered now: everyone before it there has left
        (a station queue: fewer than its capacity inside, and all before it in)."""
        g = self.graph
        r = g.resource[self.plans[i][j].node]
        inside, waiting = 0, False
        for _, o, jo in self.visits[r]:
            if o == i and jo == j:
                break
            if jo >= self.done_upto[o]:
                inside += 1
                if jo > self.cur[o]:
                    waiting = True
        if g.capacity[r] == 1:
            return inside == 0
        return inside < g.capacity[r] and not waiting

    def _track(self, i, fs) -> bool:
        """Move robot i's place in its plan on to where it is; False if it left its plan."""
        g, plan = self.graph, self.plans[i]
        node, rear = self._where(i, fs)
        cur = self.cur[i]
        now = int(math.floor(fs["time"]))
        for j in range(cur, min(cur + 4, len(plan))):
            if plan[j].node == node:
                if plan[j].t_in > now:
                    # ahead of its plan (everyone before it there has left): it holds the
                    # segment from now, so a robot planned later cannot be given it meanwhile
                    plan[j] = replace(plan[j], t_in=now)
                self.cur[i] = j
                # stays behind the rear are left (a junction's crossings are one resource:
                # the rear is in the one the plan went through, whichever `_where` names)
                keep_rear = rear >= 0 and j > 0 and g.resource[plan[j - 1].node] == g.resource[rear]
                self.done_upto[i] = max(self.done_upto[i], j - 1 if keep_rear else j)
                return True
        return False

    def _speed(self, i, fs) -> int:
        """Full speed while the robot can stop before the first segment it has no turn on."""
        g, plan, cur = self.graph, self.plans[i], self.cur[i]
        rb = self.env.layout.robot
        v, dt = float(fs["speed"][i]), self.env.step_length
        node = plan[cur].node
        if fs["internal"][i]:
            room = 0.5 * (g.end[node] - g.start[node])
        else:
            room = g.end[node] - float(fs["pos"][i])
        if plan[cur].t_out >= INF:
            room = -1.0  # no plan: hold the place
        leader = self._queue_leader(i, node, fs, float(fs["pos"][i])) if g.kind[node] == STATION else None
        if leader is not None:
            room = min(room, leader)
        j = cur + 1
        while room >= 0 and j < len(plan) and room < 12.0 and leader is None:
            nxt = plan[j].node
            ok = self._turn(i, j)
            if ok and g.kind[nxt] == JUNCTION and j + 1 < len(plan):
                ok = self._turn(i, j + 1)  # never stop inside a junction
            if not ok:
                break
            if g.kind[nxt] == STATION:  # a queue: drive up to the last robot in it
                leader = self._queue_leader(i, nxt, fs, -1.0)
                if leader is not None:
                    room += leader
                    break
            room += g.end[nxt] - g.start[nxt]
            j += 1
        else:
            if room >= 0 and j >= len(plan) and leader is None:
                # on to the station at the plan's end: its stop brakes the robot (a robot that
                # has loaded there gets its next plan before it acts again)
                return ACCELERATE
        free = room - STOP_MARGIN
        up = min(v + rb.accel * dt, rb.max_speed)
        if self._stopping_distance(up) <= free:
            return ACCELERATE
        if self._stopping_distance(v) <= free:
            return HOLD
        if self._stopping_distance(max(v - rb.decel * dt, 0.0)) <= free:
            return DECELERATE
        return STOP

    def _stopping_distance(self, v: float) -> float:
        """Metres a robot at speed v covers before it stands: one step at v, then braking."""
        return v * self.env.step_length + v * v / (2 * self.env.layout.robot.decel)

    def _queue_leader(self, i, node, fs, pos: float):
        """Distance from `pos` on a station segment's edge (-1: before it) to the rear of the
        nearest robot ahead in it, or None: inside a queue robots keep their distance."""
        ahead = self._ahead(i, node, fs, pos)
        if not ahead.any():
            return None
        rear = float(fs["pos"][ahead].min()) - self.graph.robot_length
        return rear - max(pos, 0.0)

    def _ahead(self, i, node, fs, pos: float) -> np.ndarray:
        """Which robots other than i stand on node's edge beyond `pos` (a mask over robots)."""
        ahead = ((fs["edge"] == self.graph.edge[node]) & ~fs["internal"] & (fs["pos"] > pos + 1e-6)
                 & ~np.array(fs["parked"]) & np.array([p != "done" for p in fs["phase"]]))
        ahead[i] = False
        return ahead

    def _lane(self, i, fs, mask) -> int:
        """Keep to the right-hand lane (the station lane): a robot on another lane moves
        over once nobody is beside it, so no robot overtakes another inside a queue."""
        if fs["lane"][i] == 0 or fs["internal"][i] or not mask.reshape(4, 3, 4)[0, RIGHT].any():
            return KEEP
        same = (fs["edge"] == fs["edge"][i]) & ~fs["internal"] & (np.abs(fs["pos"] - fs["pos"][i]) < 3.0)
        same[i] = False
        same &= np.array([p not in ("done",) for p in fs["phase"]]) & ~np.array(fs["parked"])
        return KEEP if same.any() else RIGHT

    def _direction(self, i, fs, observation, mask) -> int:
        """The aisle to take at the coming junction: the next edge of the plan."""
        g, plan = self.graph, self.plans[i]
        edge = int(fs["edge"][i])
        for s in plan[self.cur[i]:]:
            e = g.edge[s.node]
            if g.kind[s.node] != JUNCTION and e != edge:
                return int(self.env.floor.direction[e])
        return shortest_direction(observation, mask)

    def act(self, observations: dict) -> dict:
        env = self.env
        fs = env.fleet_state()
        index = env.agent_index
        live = [index[a] for a in observations]
        episode = id(env.robots)
        on_floor = [i for i in live if not fs["parked"][i]]
        for i in live:
            if fs["phase"][i] in (LOADING, UNLOADING):
                if self._dwell_phase.get(i) != (fs["phase"][i], fs["task"][i]):
                    self._dwell_phase[i] = (fs["phase"][i], fs["task"][i])
                    self.dwell_started[i] = fs["time"]
        if self._episode != episode:
            self._episode = episode
            self.dwell_started, self._dwell_phase, self.retimed, self.retried = {}, {}, {}, {}
            self.advanced, self.exit_checked = {}, {}
            self.replan(fs, on_floor)
            for i in on_floor:
                self._track(i, fs)
        else:
            gone = set(self.plans) - set(on_floor)
            for i in gone:  # delivered, collided, timed out or parked: its segments are free
                self.done_upto[i] = len(self.plans[i])
                self.cur[i] = len(self.plans[i])
            strayed = [i for i in on_floor if i not in self.plans or not self._track(i, fs)]
            new_leg = [i for i in on_floor if self.legs_planned.get(i) != self._leg(fs, i)]
            # robots without a full plan are searched again every replan_every s once they
            # stand where their partial plan ends, and every 6 x replan_every s on the way
            # there (most of the planner's computing at 160 robots is these searches failing)
            retrying = set()
            if self.unplanned and fs["time"] - self.last_retry >= self.replan_every:
                self.last_retry = fs["time"]
                for i in self.unplanned:
                    standing = self.cur.get(i, 0) >= len(self.plans[i]) - 1
                    if standing or fs["time"] - self.retried.get(i, -INF) >= 6 * self.replan_every:
                        retrying.add(i)
                        self.retried[i] = fs["time"]
            late = self._late(fs, on_floor) if self.retime_after is not None else []
            if self.early_by is not None:
                late += self._early(fs, on_floor, set(late))
            if self.exit_priority is not None:
                late += self._stuck_at_exit(fs, on_floor, set(late))
            if strayed or new_leg or retrying or late:
                # only the robots whose plans change (and those in their way), or everyone
                only = set(strayed) | set(new_leg) | set(late) | retrying
                self.replan(fs, on_floor, only if self.incremental else None)
                for i in on_floor:  # where everyone stands in the new plans
                    self._track(i, fs)
        actions = {}
        for agent, o in observations.items():
            i = index[agent]
            if i not in self.plans or self.cur[i] >= len(self.plans[i]):
                actions[agent] = encode(STOP, KEEP, shortest_direction(o["observation"], o["action_mask"]))
                continue
            actions[agent] = encode(self._speed(i, fs), self._lane(i, fs, o["action_mask"]),
                                    self._direction(i, fs, o["observation"], o["action_mask"]))
        return actions

    def _late(self, fs, on_floor) -> list[int]:
        """Robots whose plans say they should have left the segment they are in more than
        `retime_after` s ago (each at most every `replan_every` s): planned again, their stays
        move to when they can really be there, and robots waiting for their turn behind
        them may go first where there is room."""
        now, late = fs["time"], []
        for i in on_floor:
            plan, cur = self.plans.get(i), self.cur.get(i, 0)
            if (plan is not None and cur < len(plan) and plan[cur].t_out < now - self.retime_after
                    and now - self.retimed.get(i, -INF) >= self.replan_every):
                late.append(i)
                self.retimed[i] = now
        return late

    def _early(self, fs, on_floor, taken: set) -> list[int]:
        """Robots standing before a junction whose turn there is planned more than `early_by`
        s from now while the robot whose turn comes first is not yet at the junction (each at
        most every `replan_every` s): planned again from where they stand, a robot goes first
        where it can cross before that robot comes, and the order of the junction follows.
        (Before, such a robot stood at a junction no one was crossing until the robot on its
        way there had passed.)"""
        g, now, early = self.graph, fs["time"], []
        for i in on_floor:
            if i in taken or fs["speed"][i] >= STATIONARY or fs["phase"][i] in (LOADING, UNLOADING):
                continue
            plan, cur = self.plans.get(i), self.cur.get(i, 0)
            if plan is None or cur + 1 >= len(plan) or plan[cur].t_out >= INF:
                continue
            j = cur + 1
            if (g.kind[plan[j].node] != JUNCTION or plan[j].t_in < now + self.early_by
                    or now - self.advanced.get(i, -INF) < self.replan_every or self._turn(i, j)):
                continue
            first = next(((o, jo) for _, o, jo in self.visits[g.resource[plan[j].node]]
                          if jo >= self.done_upto[o]), None)
            if first is None or first[0] == i or self.cur[first[0]] >= first[1] - 1:
                continue   # its turn, or the robot before it is at the junction already
            self.advanced[i] = now
            early.append(i)
        return early

    def _stuck_at_exit(self, fs, on_floor, taken: set) -> list[int]:
        """Robots standing at a station they are done with whose turn at its exit junction is
        more than a second away (each at most every `replan_every` s), or that have no plan
        out of it at all (every EXIT_RETRY s: the station serves no one while it stands
        there): planned again, with the robots due there before them yielding (`_yielding`)."""
        now, stuck = fs["time"], []
        for i in on_floor:
            plan, cur = self.plans.get(i), self.cur.get(i, 0)
            if i in taken or fs["speed"][i] >= STATIONARY or plan is None:
                continue
            holding = cur + 1 >= len(plan) or plan[cur].t_out >= INF
            if now - self.exit_checked.get(i, -INF) < (EXIT_RETRY if holding else self.replan_every):
                continue
            if self._leaving(i, fs) is None:
                continue
            if holding or plan[cur + 1].t_in > now + 1 or not self._turn(i, cur + 1):
                self.exit_checked[i] = now
                stuck.append(i)
        return stuck

    def waits_for(self, fs) -> np.ndarray:
        """Per robot, the robot it stands waiting for (itself: it waits for nobody): the one
        before it in the order of the segment it may not enter yet (or of the aisle after the
        junction it may not cross yet), or the robot ahead of it in a station queue. Robots
        that move, dwell, or hold their place without a plan (waiting for a search, not for a
        robot) end a chain. A chain of waits that runs into a cycle (`gridlock.gridlocked`)
        is a gridlock; the execution order, from plans in one timeline, should never form one."""
        g, n = self.graph, len(fs["phase"])
        out = np.arange(n)
        for i, plan in self.plans.items():
            cur = self.cur.get(i, 0)
            if (fs["parked"][i] or fs["speed"][i] >= STATIONARY or cur >= len(plan) or plan[cur].t_out >= INF
                    or fs["phase"][i] in (LOADING, UNLOADING) or fs["phase"][i] == "done"):
                continue
            node = plan[cur].node
            if g.kind[node] == STATION and not fs["internal"][i]:
                ahead = np.flatnonzero(self._ahead(i, node, fs, float(fs["pos"][i])))
                if ahead.size:
                    out[i] = ahead[np.argmin(fs["pos"][ahead])]
                    continue
            for j in (cur + 1, cur + 2):
                if j >= len(plan) or (j == cur + 2 and g.kind[plan[cur + 1].node] != JUNCTION):
                    break
                if not self._turn(i, j):
                    first = next((o for _, o, jo in self.visits[g.resource[plan[j].node]]
                                  if jo >= self.done_upto[o] and o != i), None)
                    if first is not None:
                        out[i] = first
                    break
        return out

    def reservation_conflicts(self) -> list[tuple]:
        """Pairs of robots the current plans put on one segment at once (should be none):
        checked directly on the stays not left yet, for the tests."""
        left = {i: stays[self.done_upto[i]:] for i, stays in self.plans.items()}
        return conflicts(self.graph, left, self.sharing, int(math.floor(self.last_replan)))


def conflicts(graph: SegmentGraph, plans: dict, sharing=(), since: int = -INF) -> list[tuple]:
    """(resource, robot a, robot b) for every two stays that overlap where only one robot
    may be (cells, junctions), and for station queues every moment with more robots than the
    capacity or a robot leaving before one that came in earlier. Robots in one of the
    `sharing` groups stood in the same cell when planned at time `since` and may stay
    there together until they leave."""
    by_res = {}
    for robot, stays in plans.items():
        for s in stays:
            by_res.setdefault(graph.resource[s.node], []).append((s.t_in, s.t_out, robot, s.open))
    found = []
    for r, entries in by_res.items():
        entries.sort()
        cap = graph.capacity[r]
        for k, (a_in, a_out, a, _) in enumerate(entries):
            for b_in, b_out, b, b_open in entries[k + 1:]:
                if a == b or (max(a_in, b_in) <= since and any({a, b} <= grp for grp in sharing)):
                    continue  # both were in this segment, side by side, when they were planned
                if cap == 1 and b_in <= a_out + CLEAR:
                    found.append((r, a, b))
                if cap > 1 and not b_open and b_out < a_out + HEADWAY:
                    found.append((r, a, b))
            if cap > 1:
                inside = sum(1 for b_in, b_out, _, _ in entries if b_in <= a_in <= b_out + CLEAR)
                if inside > cap:
                    found.append((r, a, "over capacity"))
    return found

