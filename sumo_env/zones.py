"""Zone control, the shield's rule at junctions: one robot in a junction at a time.

Industrial fleet managers grant a junction (a "block" in openTCS, a traffic-control zone
in AGV traffic managers) to one vehicle at a time, and a vehicle enters only when it can
also leave. Under safety="shield" every junction is such a zone:

  - a robot asks for the junction ahead when it is one step short of the point where it
    would have to start braking for it (so a grant costs a moving robot no speed, and the
    junction is held no longer than the robot needs to cross it); the time it first asked
    is its place in the junction's queue (ties: the lower robot index first). With
    zone_order="slack" the queue is ordered by slack instead: the robot whose deadline is
    nearest after the time it still needs driving alone goes first (ties: who asked first,
    then the lower index), as a fleet manager that dispatches by transport orders'
    deadlines would; a robot with time to spare waits behind one about to be late (and
    none waits for ever behind newcomers: a waiting robot's slack falls a second every
    second, while a robot takes an order with at least deadline_slack of it);
  - a free junction goes to the first robot in its queue that is the front robot of its
    lane (one behind it could not enter anyway) and whose exit aisle has room for it
    to clear the junction: nobody's body within robot length + min gap of the exit's
    start, unless that robot drives on with free aisle ahead and so makes the room while
    the new one crosses. A robot whose exit is full lets the next one in the queue go, so
    nobody waits for an aisle that someone else could use. With the option lane_room the
    room is looked for in the lane of the exit the robot crosses into (a robot keeps its
    lane through a junction; the network's connections say which lane that is), not in
    the whole aisle: a queue in one lane, such as robots lining up to turn round at the
    next junction, no longer closes the others;
  - a robot without the grant has its speed capped so that it stops before the junction
    (the largest speed from which, in SUMO's 1 s steps at the robot's deceleration, it can
    still stop short of the stop line), whatever its controller asks;
  - the holder keeps its turn and its lane (its controller cannot change either),
    and releases the junction in the first step its rear has left it (positions are read once a
    1 s step, so a margin beyond that would often keep it held a whole step longer).

Why no cycle of waits can form at a junction (whatever the queue's order, and whether room
is counted by lane or by aisle): a robot inside a junction never waits, since it entered
only with room on its exit lane and only it is there; so
every wait is a robot on an aisle waiting either for the junction's holder, who is crossing
and will leave, or for room on its exit aisle. Waits for room can close a cycle only when a ring of aisles is full
bumper to bumper, each front robot waiting for the next aisle (on our floors typically round
a station: robots leaving it wait for an aisle full of robots coming round to enter it).
Such a cycle is detected (gridlock.py follows every standing robot's chain of waits) and,
once its robots have stood in it BREAK_AFTER seconds, broken: of its robots waiting at a
free junction for room, the one that has waited longest (ties: the lower index) is sent
through another exit that has room, and re-routed from there.

SUMO's own right of way is left to the zones (speed mode 23 instead of 31); its safe
car-following still keeps the distance on aisles, and lane changes stay SUMO's safe ones.

With the option exit_first a robot that has just loaded or unloaded and still stands on its
station's aisle goes first at the junction ahead, before the robots that asked earlier
(among such robots, and among the others, the queue's order holds). Why: a station's robots
queue in its lane and leave it through the one junction at the aisle's end, and SUMO starts
a robot's dwell only at its stop position, so a served robot that waits there for the
through traffic holds back the robots behind it, and the station serves nobody meanwhile
(the reservation planner's exit_priority gives such robots the same precedence). It
changes no argument above: the order of a queue plays no part in why no cycle can form. A
station lets out only the robots it has served, so with one task per robot nobody waits for
ever behind them; in a shift, a station served without pause could hold up the other ways
into its exit junction as long as it is fed (a bound this rule does not give: the longest
zone waits of agents.shield's lifelong rows say what it comes to).

With the option station_admission (admission.py) the zones also hold robots back from a
busy station, and with station_entry (station_entry.py) from a station's entry until it is
theirs; both kinds of wait join the chains the gridlock watch follows.

Each step's release, asks, grants and caps (`_grant`), the room per aisle (`_room`) and the
chain of waits (`_waits`) are compiled with numba, over the zone state's arrays in place; only
breaking a gridlock, which re-routes a robot, stays in Python (see kernels.py on why the
compiled passes give the same results bit for bit).
"""
from __future__ import annotations

import numpy as np
from numba import njit

from sumo_env.gridlock import STATIONARY, GridlockWatch, _blockers, gridlocked, rearmost

STOP_MARGIN = 0.2    # m short of the stop line where a robot without the grant stops
BREAK_AFTER = 10.0   # s a cycle of full aisles stands before it is broken
LANES = 16           # lanes an aisle may have at most (to index robots by aisle and lane)
ROOM_SLOTS = LANES + 1   # room is kept per aisle and lane, and in slot LANES for the aisle as a whole
MOVING = 0.5         # m/s; a robot this fast with free aisle ahead makes room as the next one crosses
SPEED_MODE = 23      # SUMO speed mode under the zones: safe speed, accel and decel limits, no right of way
ZONE_FEATURES = ("junction_claim", "junction_wait")  # appended to the observation under the shield


@njit(cache=True)
def stopping_speed(gap, decel: float, dt: float):
    """The largest speed v for the next step after which a robot can still stop within
    `gap` metres: v * dt + v^2 / (2 decel) <= gap (SUMO moves v * dt in the step, then
    brakes at `decel`)."""
    gap = np.maximum(gap, 0.0)
    return decel * (np.sqrt(dt * dt + 2.0 * gap / decel) - dt)


class Zones:
    """Grants, waits and speed caps of the junction zones for one episode.

    Per robot (indexed like the fleet): `held` the junction it holds (-1 none), `asked`
    the junction it waits for (-1 none) and since when; per junction `holder`. Records:
    time spent waiting, longest single wait and number of grants per robot."""

    def __init__(self, floor, robot_spec, step_length: float, n: int, stranded_after: float = 60.0,
                 admission=None, order: str = "arrival", exit_first: bool = False, entries=None,
                 lane_room: bool = False):
        self.floor, self.dt = floor, step_length
        self.lane_room = lane_room                    # room on the exit's lane a robot enters, not the whole aisle
        self.order = order                            # the queue's order: "arrival" or "slack"
        self.exit_first = exit_first                  # robots leaving a station go first
        self.served_on = -np.ones(n, dtype=np.int64)  # the station aisle a robot was served on, until it leaves it
        self.leaving = np.zeros(n, dtype=bool)        # served there and not dwelling: goes first (exit_first)
        self.slack = np.zeros(n)                      # with "slack": each robot's seconds to spare (Fleet.slack)
        self.admission = admission                    # admission.Admission, or None: nobody held back
        self.entries = entries                        # station_entry.StationEntries, or None: docking is SUMO's
        self.length, self.gap, self.decel = robot_spec.length, robot_spec.min_gap, robot_spec.decel
        self.accel, self.max_speed = robot_spec.accel, robot_spec.max_speed
        # the longest a robot needs from the stop line until its rear has left a junction
        self.crossing_time = (float(floor.via.max()) + self.length) / robot_spec.max_speed
        self.holder = -np.ones(int(floor.to_node.max()) + 1, dtype=np.int64)
        self.held = -np.ones(n, dtype=np.int64)
        self.approach = -np.ones(n, dtype=np.int64)   # the aisle a holder came from
        self.exit = -np.ones(n, dtype=np.int64)       # the aisle a holder turns into
        self.exit_lane = -np.ones(n, dtype=np.int64)  # and the lane of it (with lane_room; -1: the whole aisle)
        self.asked = -np.ones(n, dtype=np.int64)
        self.asked_at = np.zeros(n)
        self.wait_time = np.zeros(n)                  # s waited for junctions, in all
        self.longest_wait = np.zeros(n)
        self.grants = np.zeros(n, dtype=np.int64)
        # per junction: grants, seconds held, robot-seconds waited, the longest single wait
        nodes = len(self.holder)
        self.junction_grants = np.zeros(nodes, dtype=np.int64)
        self.junction_held, self.junction_wait, self.junction_longest = np.zeros(nodes), np.zeros(nodes), np.zeros(nodes)
        self.junction_free_wait = np.zeros(nodes)     # seconds it stood free while a robot waited at it (for room)
        self.cap = np.full(n, np.inf)                 # this step's speed cap per robot
        self.capped_docking = np.zeros(n, dtype=bool)  # SUMO drives them; capped by setSpeed
        self.detour_edge = -np.ones(n, dtype=np.int64)  # sent through another exit from this aisle
        self.detours = 0
        self.stranded_after = stranded_after
        self.gridlock = GridlockWatch(n, step_length)  # who stands in a cycle of waits, and how long

    # ------------------------------------------------------------------ one step
    def update(self, st: dict, arrays, live: np.ndarray, view: dict, time: float, set_route):
        """Release, ask, grant and cap for the robots `live`, before their actions are
        applied (`view`: their phases, as Fleet.phases gives them; `arrays`: the fleet's
        RobotArrays, for the routes). `set_route(i, d)` re-routes robot i through direction
        d at the junction ahead; True if it could. With order "slack", `self.slack` must hold
        each live robot's seconds to spare this step (Fleet.slack; the environment sets it)."""
        fl = self.floor
        edge = st["edge"]
        adm = self.admission
        if adm is not None:   # held robots that stood too long in a cycle of waits go on
            adm.admit(np.flatnonzero(adm.held & (self.gridlock.now >= BREAK_AFTER)))
        if self.exit_first:
            self._leaving(edge, live, view)
        still, still_exits, room, on_floor = _grant(
            edge, st["pos"], st["internal"], st["speed"], st["lane"], live, view["done"], view["dwelling"],
            view["docking"], arrays.route_head, arrays.route_next, fl.length, fl.to_node, fl.out, fl.lane_to,
            self.lane_room, self.holder, self.held, self.approach, self.exit, self.exit_lane, self.asked,
            self.asked_at, self.cap, self.detour_edge,
            self.wait_time, self.longest_wait, self.grants, self.junction_grants, self.junction_wait,
            self.junction_longest, self.junction_held, self.junction_free_wait, float(time), self.dt, self.length, self.gap, self.decel,
            self.accel, self.max_speed, self.crossing_time, self.order == "slack", self.slack, self.leaving)
        if len(still):
            detours = self.detours
            self._break_cycles(st, arrays, live, ~view["done"], view["docking"], still, time, set_route)
            if self.detours != detours:   # the robot just sent another way waits for that exit now
                still_exits = self._exit_of(arrays, still, edge[still])
        held_back = _NOBODY
        if adm is not None:
            held, held_back = adm.update(st, live, view, self.held)
            self.cap[held] = 0.0
            adm.book(self.dt)
        if self.entries is not None:   # robots waiting for a station's entry wait for whoever is in it
            self.entries.update(st, live, view, time, self.cap)
            blocker = self.entries.blocker
            held_back = blocker if adm is None else np.where(held_back >= 0, held_back, blocker)
        self._watch(st, live, on_floor, view, room if len(room) else None, still, still_exits, held_back)

    def _leaving(self, edge: np.ndarray, live: np.ndarray, view: dict):
        """Bring `leaving` up to date: robots dwelling at a station are served on its aisle,
        and leave it when they are on another (a robot turning round onto it again is not
        leaving)."""
        served = self.served_on
        dwelling = live[view["dwelling"] & ~view["done"]]
        served[dwelling] = edge[dwelling]
        served[(served >= 0) & (served != edge)] = -1
        self.leaving[:] = served >= 0
        self.leaving[dwelling] = False

    def _watch(self, st, live, on_floor, view, room, waiting, exits, held_back):
        """Who waits for whom at the junctions (the holder, or whoever fills the exit) and at
        the stations' admission (`held_back`, per robot: -1 none), and with the robots ahead on
        the aisles, who is gridlocked (gridlock.py). `waiting` are the robots still waiting
        after this step's grants, `exits` the aisles they turn into."""
        g = self.gridlock
        self.blocker = _waits(st["edge"], st["lane"], st["pos"], st["internal"], st["speed"], on_floor, live,
                              view["dwelling"], waiting, exits, room if room is not None else _NO_ROOM, self.holder,
                              self.asked, self.exit, self.exit_lane, self.floor.out, self.floor.lane_to,
                              self.lane_room, len(self.floor.length), self.length, self.gap,
                              g.now, g.total, g.longest, g.dt, held_back)

    @staticmethod
    def _exit_of(arrays, idx: np.ndarray, edge: np.ndarray) -> np.ndarray:
        """The aisles robots `idx` on `edge` turn into at the junction ahead (-1: none planned)."""
        return np.where(arrays.route_head[idx] == edge, arrays.route_next[idx], -1)

    def _room(self, st: dict, live: np.ndarray, present: np.ndarray, docking: np.ndarray) -> np.ndarray:
        """Per aisle: whether a robot granted now can clear the junction into it. Nobody may
        be granted into it already, and its rearmost robot (on any lane: robots change
        lanes, docking ones into the station's) must leave room for one more (rear beyond
        robot length + min gap), now or by the time the new one is across: when it drives
        at least MOVING m/s, is not about to stop at a station, and has free aisle ahead."""
        keep = present & ~st["internal"][live]
        return _room(st["edge"], st["lane"], st["pos"], st["speed"], live[keep], docking[keep], self.exit,
                     self.exit_lane, len(self.floor.length), self.length, self.gap, self.crossing_time)

    # ------------------------------------------------------------------ gridlock
    def _break_cycles(self, st, arrays, live, present, docking, waiting, time, set_route):
        """Robots that have stood BREAK_AFTER s in a cycle of waits (gridlock.py) and wait at
        a free junction for room on their exit: the longest waiter of them (ties: the lower
        index) is sent through another exit of its junction that has room, and re-routed
        from there; one a step, so that the room it makes is seen before the next."""
        stuck = waiting[(self.gridlock.now[waiting] >= BREAK_AFTER) & (self.holder[self.asked[waiting]] < 0)]
        if not len(stuck):
            return
        room = self._room(st, live, present, docking)
        fl, edge = self.floor, st["edge"]
        for i in sorted(stuck, key=lambda i: (self.asked_at[i], i)):
            e = int(edge[i])
            f = int(self._exit_of(arrays, i, e))
            for d in range(4):
                g = fl.out[e, d]
                if (g >= 0 and g != f and room[room_key(e, g, int(st["lane"][i]), fl.out, fl.lane_to, self.lane_room)]
                        and set_route(i, d)):
                    self.detours += 1
                    self.detour_edge[i] = e
                    return

    # ------------------------------------------------------------------ what others read
    def locked(self, idx: np.ndarray, edge: np.ndarray) -> np.ndarray:
        """Which of robots `idx` (on aisles `edge`) keep their turn: they hold the junction
        ahead, or were sent through another exit to break a gridlock."""
        return (self.held[idx] >= 0) | (self.detour_edge[idx] == edge)

    def cap_docking(self, set_speed, names, idx, docking, cap):
        """Robots SUMO drives while it docks them get the zone cap through setSpeed, and
        SUMO's speed back (-1) when the cap lifts."""
        for k in (docking & (np.isfinite(cap) | self.capped_docking[idx])).nonzero()[0]:
            capped = bool(np.isfinite(cap[k]))
            set_speed(names[k], float(cap[k]) if capped else -1.0)
            self.capped_docking[idx[k]] = capped

    def features(self, idx: np.ndarray, time: float) -> np.ndarray:
        """ZONE_FEATURES of robots `idx`: +1 holds its next junction, -1 waits for it, 0 no
        claim; and how long it has waited, in minutes (clipped at 2)."""
        return _features(idx, self.held, self.asked, self.asked_at, float(time))

    def junction_records(self, duration: float) -> list[dict]:
        """Per junction that granted or kept anyone waiting: grants, the seconds it was held
        and their share of `duration` (the episode so far), the robot-seconds robots waited
        for it, the longest single wait, and the seconds it stood free while a robot waited
        at it (for room on its exit, or behind one that did). The busiest junctions are a
        floor's bottlenecks; one free while robots wait at it is held up by the aisles beyond
        it (spill-back), not by its own traffic."""
        ids = self.floor.node_ids
        return [{"junction": ids[j], "grants": int(self.junction_grants[j]), "held_s": float(self.junction_held[j]),
                 "held_share": float(self.junction_held[j] / duration) if duration > 0 else 0.0,
                 "robot_wait_s": float(self.junction_wait[j]), "longest_wait_s": float(self.junction_longest[j]),
                 "free_wait_s": float(self.junction_free_wait[j])}
                for j in np.flatnonzero((self.junction_grants > 0) | (self.junction_wait > 0))]

    def record(self, i: int) -> dict:
        g = self.gridlock
        out = {"zone_wait_time": float(self.wait_time[i]), "longest_zone_wait": float(self.longest_wait[i]),
               "zone_grants": int(self.grants[i]), "gridlock_time": float(g.total[i]),
               "stranded_in_gridlock": bool(self.stranded_after > 0 and g.longest[i] >= self.stranded_after)}
        if self.admission is not None:
            out["admission_wait_time"] = float(self.admission.wait_time[i])
        if self.entries is not None:
            out.update(self.entries.record(i))
        return out


@njit(cache=True)
def _features(idx, held, asked, asked_at, time):
    """Zones.features in one pass."""
    out = np.empty((idx.shape[0], 2))
    for k in range(idx.shape[0]):
        i = idx[k]
        out[k, 0] = 1.0 if held[i] >= 0 else (-1.0 if asked[i] >= 0 else 0.0)
        out[k, 1] = min((time - asked_at[i]) / 60.0, 2.0) if asked[i] >= 0 else 0.0
    return out


@njit(cache=True)
def room_key(e, f, lane, out, lane_to, lanes_apart):
    """Where Zones' room for a robot on lane `lane` of aisle e, turning into aisle f, is kept:
    with `lanes_apart`, the slot of the lane of f it crosses into (a robot keeps its lane through a
    junction: lane_to says which lane of f that is); else, or when the network has no such
    connection, the slot of f as a whole."""
    if lanes_apart and 0 <= lane < lane_to.shape[2]:
        for d in range(4):
            if out[e, d] == f and lane_to[e, d, lane] >= 0:
                return f * ROOM_SLOTS + lane_to[e, d, lane]
    return f * ROOM_SLOTS + LANES


@njit(cache=True)
def _room(edge, lane, pos, speed, there, docking, exits, exit_lanes, n_edges, length, gap, crossing_time):
    """Zones._room over robots `there` (on aisles; `docking` theirs), per room slot (room_key):
    in each lane, and in the aisle as a whole, the rearmost robot and the one after it (by
    position, ties by their order in `there`) decide. A robot granted into an aisle fills its
    lane and the whole aisle."""
    n_keys = n_edges * ROOM_SLOTS
    rear, second = np.full(n_keys, -1, dtype=np.int64), np.full(n_keys, -1, dtype=np.int64)
    rear_k = np.full(n_keys, -1, dtype=np.int64)   # where the rearmost stands in `there`
    for k in range(there.shape[0]):
        i = there[k]
        for slot in (LANES, lane[i]):   # the whole aisle; its lane, when it is on one (not parked off it)
            if slot < 0 or slot > LANES:
                continue
            e = edge[i] * ROOM_SLOTS + slot
            if rear[e] < 0 or pos[i] < pos[rear[e]]:
                second[e], rear[e], rear_k[e] = rear[e], i, k
            elif second[e] < 0 or pos[i] < pos[second[e]]:
                second[e] = i
    room = np.ones(n_keys, dtype=np.bool_)
    needed = length + gap
    for e in range(n_keys):
        i = rear[e]
        if i < 0:
            continue
        ahead = pos[second[e]] - length - pos[i] if second[e] >= 0 else np.inf
        advance = speed[i] * crossing_time
        free_now = pos[i] - length >= needed
        free_soon = (speed[i] >= MOVING and not docking[rear_k[e]] and ahead >= advance + gap
                     and pos[i] - length + advance >= needed)
        if not (free_now or free_soon):
            room[e] = False
    for i in range(exits.shape[0]):
        f = exits[i]
        if f >= 0:
            room[f * ROOM_SLOTS + LANES] = False
            if exit_lanes[i] >= 0:
                room[f * ROOM_SLOTS + exit_lanes[i]] = False
    return room


_NO_ROOM = np.zeros(0, dtype=np.bool_)   # no robot waits: room was not needed this step
_NOBODY = np.zeros(0, dtype=np.int64)    # no admission: nobody is held back at a station


@njit(cache=True)
def _waits(edge, lane, pos, internal, speed, on_floor, live, dwelling, waiting, exits, room, holder, asked,
           exit_of, exit_lane, out, lane_to, lanes_apart, n_edges, length, gap, now, total, longest, dt, held_back):
    """Zones._watch in one pass: whom each waiting robot waits for at its junction (the
    holder; or, when its exit is full, whoever fills it: a robot granted into it, else its
    rearmost) or, held back from its station, at the admission (`held_back`); who stands
    (slower than STATIONARY, not dwelling), the blockers of gridlock.py, and the gridlock
    clocks `now`, `total` and `longest` advanced in place. Returns the blockers."""
    n = on_floor.shape[0]
    rear = rearmost(edge, pos, np.flatnonzero(on_floor & ~internal), n_edges)
    zone_blocker = np.full(n, -1, dtype=np.int64)
    if waiting.shape[0]:
        # per room slot (room_key): a robot granted into it, else its rearmost
        filling = np.full(n_edges * ROOM_SLOTS, -1, dtype=np.int64)
        for e in range(n_edges):
            filling[e * ROOM_SLOTS + LANES] = rear[e]
        if lanes_apart:
            for i in np.flatnonzero(on_floor & ~internal):
                if 0 <= lane[i] < LANES:
                    e = edge[i] * ROOM_SLOTS + lane[i]
                    if filling[e] < 0 or pos[i] < pos[filling[e]]:
                        filling[e] = i
        for i in range(n):
            if exit_of[i] >= 0:
                filling[exit_of[i] * ROOM_SLOTS + LANES] = i
                if exit_lane[i] >= 0:
                    filling[exit_of[i] * ROOM_SLOTS + exit_lane[i]] = i
        for k in range(waiting.shape[0]):
            i, f = waiting[k], exits[k]
            if holder[asked[i]] >= 0:
                zone_blocker[i] = holder[asked[i]]
            elif f >= 0:
                key = room_key(edge[i], f, lane[i], out, lane_to, lanes_apart)
                if not room[key]:
                    zone_blocker[i] = filling[key]
    for i in range(held_back.shape[0]):
        if held_back[i] >= 0:
            zone_blocker[i] = held_back[i]
    standing = np.zeros(n, dtype=np.bool_)
    for k in range(live.shape[0]):
        i = live[k]
        standing[i] = speed[i] < STATIONARY and not dwelling[k] and on_floor[i]
    blocker = _blockers(edge, lane, pos, internal, on_floor, standing, length, gap, zone_blocker, rear)
    locked = gridlocked(blocker)
    for i in range(n):
        if locked[i] and standing[i]:
            now[i] += dt
            total[i] += dt
        else:
            now[i] = 0.0
        longest[i] = max(longest[i], now[i])
    return blocker


@njit(cache=True)
def _grant(edge, pos, internal, speed, lane, live, done, dwelling, docking, route_head, route_next,
           length, to_node, out, lane_to, lanes_apart, holder, held, approach, exit_of, exit_lane, asked, asked_at, cap,
           detour_edge, wait_time,
           longest_wait, grants, junction_grants, junction_wait, junction_longest, junction_held, junction_free_wait,
           time, dt,
           robot_length, gap, decel, accel, max_speed, crossing_time, by_slack, slack, leaving):
    """Zones.update's release, asks, grants, caps and wait records in one pass, as the
    module docstring gives the rules (the zone state arrays are updated in place; `done`,
    `dwelling` and `docking` are per robot of `live`, as Fleet.phases gives them).
    Returns the robots still waiting after the grants, the aisles they turn into, the
    room per aisle (empty when nobody waited) and which robots are on the floor."""
    n = held.shape[0]
    cap[:] = np.inf
    # on the floor: live and not done (parked, lifelong); those on an aisle can fill it (_room)
    on_floor = np.zeros(n, dtype=np.bool_)
    keep = np.zeros(live.shape[0], dtype=np.bool_)
    for k in range(live.shape[0]):
        on_floor[live[k]] = not done[k]
        keep[k] = not done[k] and not internal[live[k]]
    there, there_docking = live[keep], docking[keep]
    # release: the holder's rear has left the junction, or the holder left the floor
    for i in range(n):
        if held[i] >= 0 and (not on_floor[i] or (not internal[i] and edge[i] != approach[i]
                                                  and pos[i] >= robot_length)):
            holder[held[i]] = -1
            held[i] = approach[i] = exit_of[i] = exit_lane[i] = -1
    # a detour's lock holds only on the aisle it was given on
    for i in range(n):
        if detour_edge[i] >= 0 and edge[i] != detour_edge[i]:
            detour_edge[i] = -1
    # who is near the junction ahead of it, on an aisle: within one step of look-ahead beyond
    # its braking distance at the fastest it may drive next step; a robot that asked keeps
    # its claim until it has crossed
    near = np.zeros(live.shape[0], dtype=np.bool_)
    for k in range(live.shape[0]):
        i = live[k]
        if not dwelling[k] and not internal[i]:
            dist = length[edge[i]] - pos[i]
            v = min(speed[i] + accel * dt, max_speed)
            near[k] = (dist <= 2 * v * dt + v * v / (2 * decel) + STOP_MARGIN + 0.05) or asked[i] == to_node[edge[i]]
    idx = live[near]
    # a robot that is no longer near what it asked for has moved on (or turned back)
    asking = np.zeros(n, dtype=np.bool_)
    for i in idx:
        asking[i] = held[i] != to_node[edge[i]]
    for i in range(n):
        if asked[i] >= 0 and not asking[i]:
            asked[i] = -1
    for i in idx:
        if asking[i] and asked[i] != to_node[edge[i]]:
            asked[i], asked_at[i] = to_node[edge[i]], time
    waiting = idx[asking[idx]]
    # only the front robot of each lane can enter: one behind it waits for it anyway (of
    # robots at the same place the first in idx); the robots near junctions grouped by lane
    key = edge[idx] * LANES + lane[idx]
    by_lane = np.argsort(key, kind="mergesort")
    front = np.zeros(n, dtype=np.bool_)
    g = 0
    while g < by_lane.shape[0]:
        lead, h = idx[by_lane[g]], g + 1
        while h < by_lane.shape[0] and key[by_lane[h]] == key[by_lane[g]]:
            if pos[idx[by_lane[h]]] > pos[lead]:
                lead = idx[by_lane[h]]
            h += 1
        front[lead] = True
        g = h
    if waiting.shape[0] == 0:
        _book_held(holder, junction_held, dt)
        return waiting, waiting, np.zeros(0, dtype=np.bool_), on_floor
    room = _room(edge, lane, pos, speed, there, there_docking, exit_of, exit_lane, length.shape[0], robot_length, gap,
                 crossing_time)
    exits = np.where(route_head[waiting] == edge[waiting], route_next[waiting], -1)
    for k in queue_order(waiting, asked_at, by_slack, slack, leaving):
        i, f = waiting[k], exits[k]
        j = asked[i]
        slot = room_key(edge[i], f, lane[i], out, lane_to, lanes_apart) if f >= 0 else -1
        if holder[j] >= 0 or not front[i] or (f >= 0 and not room[slot]):
            continue
        holder[j], held[i], asked[i] = i, j, -1
        approach[i], exit_of[i] = edge[i], f
        exit_lane[i] = slot - f * ROOM_SLOTS if f >= 0 and slot - f * ROOM_SLOTS < LANES else -1
        grants[i] += 1
        junction_grants[j] += 1
        if f >= 0:
            room[f * ROOM_SLOTS + LANES] = False
            if exit_lane[i] >= 0:
                room[slot] = False
    left = asked[waiting] >= 0
    still, still_exits = waiting[left], exits[left]
    free_waited = np.zeros(holder.shape[0], dtype=np.bool_)   # junctions free while someone waits at them
    for i in still:   # capped to stop short of the junction; the wait booked
        cap[i] = stopping_speed(length[edge[i]] - pos[i] - STOP_MARGIN, decel, dt)
        wait_time[i] += dt
        waited = time - asked_at[i] + dt
        longest_wait[i] = max(longest_wait[i], waited)
        j = asked[i]
        junction_wait[j] += dt
        junction_longest[j] = max(junction_longest[j], waited)
        if holder[j] < 0 and not free_waited[j]:
            free_waited[j] = True
            junction_free_wait[j] += dt
    _book_held(holder, junction_held, dt)
    return still, still_exits, room, on_floor


@njit(cache=True)
def queue_order(waiting, asked_at, by_slack, slack, leaving):
    """The order in which robots `waiting` are considered for their junctions (positions in
    `waiting`): first come, first served, ties by the lower index; by_slack: least slack
    first, ties so; robots `leaving` a station before all others, in that order among
    themselves (all False without exit_first)."""
    order = np.argsort(waiting, kind="mergesort")
    order = order[np.argsort(asked_at[waiting[order]], kind="mergesort")]
    if by_slack:
        order = order[np.argsort(slack[waiting[order]], kind="mergesort")]
    return order[np.argsort(~leaving[waiting[order]], kind="mergesort")]


@njit(cache=True)
def _book_held(holder, junction_held, dt):
    """Another step of holding for every junction held after this step's grants."""
    for j in range(holder.shape[0]):
        if holder[j] >= 0:
            junction_held[j] += dt
