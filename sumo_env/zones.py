"""Zone control, the shield's rule at junctions: one robot in a junction at a time.

Industrial fleet managers grant a junction (a "block" in openTCS, a traffic-control zone
in AGV traffic managers) to one vehicle at a time, and a vehicle enters only when it can
also leave. Under safety="shield" every junction is such a zone:

  - a robot asks for the junction ahead when it is one step short of the point where it
    would have to start braking for it (so a grant costs a moving robot no speed, and the
    junction is held no longer than the robot needs to cross it); the time it first asked
    is its place in the junction's queue (ties: the lower robot index first);
  - a free junction goes to the first robot in its queue that is the front robot of its
    lane (one behind it could not enter anyway) and whose exit aisle has room for it
    to clear the junction: nobody's body within robot length + min gap of the exit's
    start, unless that robot drives on with free aisle ahead and so makes the room while
    the new one crosses. A robot whose exit is full lets the next one in the queue go, so
    nobody waits for an aisle that someone else could use;
  - a robot without the grant has its speed capped so that it stops before the junction
    (the largest speed from which, in SUMO's 1 s steps at the robot's deceleration, it can
    still stop short of the stop line), whatever its controller asks;
  - the holder keeps its turn and its lane (its controller cannot change either),
    and releases the junction in the first step its rear has left it (positions are read once a
    1 s step, so a margin beyond that would often keep it held a whole step longer).

Why no cycle of waits can form at a junction: a robot inside a junction never waits, since
it entered only with room on its exit and only it is there; so every wait is a robot on an
aisle waiting either for the junction's holder, who is crossing and will leave, or for room
on its exit aisle. Waits for room can close a cycle only when a ring of aisles is full
bumper to bumper, each front robot waiting for the next aisle (on our floors typically round
a station: robots leaving it wait for an aisle full of robots coming round to enter it).
Such a cycle is detected (gridlock.py follows every standing robot's chain of waits) and,
once its robots have stood in it BREAK_AFTER seconds, broken: of its robots waiting at a
free junction for room, the one that has waited longest (ties: the lower index) is sent
through another exit that has room, and re-routed from there.

SUMO's own right of way is left to the zones (speed mode 23 instead of 31); its safe
car-following still keeps the distance on aisles, and lane changes stay SUMO's safe ones.
"""
from __future__ import annotations

import numpy as np

from sumo_env.gridlock import STATIONARY, GridlockWatch, blockers, gridlocked, rearmost

STOP_MARGIN = 0.2    # m short of the stop line where a robot without the grant stops
BREAK_AFTER = 10.0   # s a cycle of full aisles stands before it is broken
LANES = 16           # lanes an aisle may have at most (to index robots by aisle and lane)
MOVING = 0.5         # m/s; a robot this fast with free aisle ahead makes room as the next one crosses
SPEED_MODE = 23      # SUMO speed mode under the zones: safe speed, accel and decel limits, no right of way
ZONE_FEATURES = ("junction_claim", "junction_wait")  # appended to the observation under the shield


def stopping_speed(gap: np.ndarray, decel: float, dt: float) -> np.ndarray:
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

    def __init__(self, floor, robot_spec, step_length: float, n: int, stranded_after: float = 60.0):
        self.floor, self.dt = floor, step_length
        self.length, self.gap, self.decel = robot_spec.length, robot_spec.min_gap, robot_spec.decel
        self.accel, self.max_speed = robot_spec.accel, robot_spec.max_speed
        # the longest a robot needs from the stop line until its rear has left a junction
        self.crossing_time = (float(floor.via.max()) + self.length) / robot_spec.max_speed
        self.holder = -np.ones(int(floor.to_node.max()) + 1, dtype=np.int64)
        self.held = -np.ones(n, dtype=np.int64)
        self.approach = -np.ones(n, dtype=np.int64)   # the aisle a holder came from
        self.exit = -np.ones(n, dtype=np.int64)       # the aisle a holder turns into
        self.asked = -np.ones(n, dtype=np.int64)
        self.asked_at = np.zeros(n)
        self.wait_time = np.zeros(n)                  # s waited for junctions, in all
        self.longest_wait = np.zeros(n)
        self.grants = np.zeros(n, dtype=np.int64)
        # per junction: grants, seconds held, robot-seconds waited, the longest single wait
        nodes = len(self.holder)
        self.junction_grants = np.zeros(nodes, dtype=np.int64)
        self.junction_held, self.junction_wait, self.junction_longest = np.zeros(nodes), np.zeros(nodes), np.zeros(nodes)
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
        d at the junction ahead; True if it could."""
        fl, n_len = self.floor, self.length
        self.cap[:] = np.inf
        edge, pos, internal = st["edge"], st["pos"], st["internal"]
        present, moving = ~view["done"], ~view["dwelling"]   # done: parked (lifelong)
        on_floor = np.zeros(len(self.held), dtype=bool)
        on_floor[live[present]] = True

        # release: the holder's rear has left the junction, or the holder left the floor
        for i in np.flatnonzero(self.held >= 0):
            if not on_floor[i] or (not internal[i] and edge[i] != self.approach[i] and pos[i] >= n_len):
                self.holder[self.held[i]] = -1
                self.held[i] = self.approach[i] = self.exit[i] = -1

        # a detour's lock holds only on the aisle it was given on
        self.detour_edge[(self.detour_edge >= 0) & (edge != self.detour_edge)] = -1

        # who is near the junction ahead of it, on an aisle
        idx = live[moving & ~internal[live]]
        dist = fl.length[edge[idx]] - pos[idx]
        # the fastest it may drive next step, and one step of look-ahead beyond its braking
        # distance from there; a robot that asked keeps its claim until it has crossed
        v = np.minimum(st["speed"][idx] + self.accel * self.dt, self.max_speed)
        near = ((dist <= 2 * v * self.dt + v * v / (2 * self.decel) + STOP_MARGIN + 0.05)
                | (self.asked[idx] == fl.to_node[edge[idx]]))
        idx, dist = idx[near], dist[near]
        node = fl.to_node[edge[idx]]
        asking = self.held[idx] != node
        # a robot that is no longer near what it asked for has moved on (or turned back)
        still_near = np.zeros(len(self.asked), dtype=bool)
        still_near[idx[asking]] = True
        stale = (self.asked >= 0) & ~still_near
        self.asked[stale] = -1
        new = idx[asking][self.asked[idx[asking]] != node[asking]]
        self.asked[new] = fl.to_node[edge[new]]
        self.asked_at[new] = time

        waiting = idx[asking]
        room, still, still_exits = None, waiting[:0], waiting[:0]
        # only the front robot of each lane can enter: one behind it waits for it anyway
        key = edge[idx] * LANES + st["lane"][idx]
        order = np.lexsort((-pos[idx], key))
        first = np.zeros(len(idx), dtype=bool)
        if len(idx):
            first[order[np.concatenate(([True], key[order][1:] != key[order][:-1]))]] = True
        front = np.zeros(len(self.held), dtype=bool)
        front[idx[first]] = True
        if len(waiting):
            room = self._room(st, live, present, view["docking"])
            exits = self._exit_of(arrays, waiting, edge[waiting])
            order = np.lexsort((waiting, self.asked_at[waiting]))
            for k in order:
                i, j, f = waiting[k], self.asked[waiting[k]], exits[k]
                if self.holder[j] >= 0 or not front[i] or (f >= 0 and not room[f]):
                    continue
                self.holder[j], self.held[i], self.asked[i] = i, j, -1
                self.approach[i], self.exit[i] = edge[i], f
                self.grants[i] += 1
                self.junction_grants[j] += 1
                if f >= 0:
                    room[f] = False
            left = self.asked[waiting] >= 0
            still, still_exits = waiting[left], exits[left]
            gap = fl.length[edge[still]] - pos[still] - STOP_MARGIN
            self.cap[still] = stopping_speed(gap, self.decel, self.dt)
            self.wait_time[still] += self.dt
            self.longest_wait[still] = np.maximum(self.longest_wait[still], time - self.asked_at[still] + self.dt)
            np.add.at(self.junction_wait, self.asked[still], self.dt)
            np.maximum.at(self.junction_longest, self.asked[still], time - self.asked_at[still] + self.dt)
            detours = self.detours
            self._break_cycles(st, arrays, live, present, view["docking"], still, time, set_route)
            if self.detours != detours:   # the robot just sent another way waits for that exit now
                still_exits = self._exit_of(arrays, still, edge[still])
        self.junction_held[self.holder >= 0] += self.dt
        self._watch(st, live, on_floor, view, room, still, still_exits)

    def _watch(self, st, live, on_floor, view, room, waiting, exits):
        """Who waits for whom at the junctions (the holder, or whoever fills the exit), and
        with the robots ahead on the aisles, who is gridlocked (gridlock.py). `waiting` are
        the robots still waiting after this step's grants, `exits` the aisles they turn into."""
        n = len(self.held)
        zone_blocker = -np.ones(n, dtype=np.int64)
        on_aisle = np.flatnonzero(on_floor & ~st["internal"])
        rear = rearmost(st["edge"], st["pos"], on_aisle, len(self.floor.length))
        if len(waiting):
            holder = self.holder[self.asked[waiting]]
            filling = rear.copy()   # whoever fills an exit: a robot granted into it, else its rearmost
            granted = np.flatnonzero(self.exit >= 0)
            filling[self.exit[granted]] = granted
            full = (exits >= 0) & ~room[np.maximum(exits, 0)]
            zone_blocker[waiting] = np.where(holder >= 0, holder, np.where(full, filling[np.maximum(exits, 0)], -1))
        standing = np.zeros(n, dtype=bool)
        standing[live] = (st["speed"][live] < STATIONARY) & ~view["dwelling"] & on_floor[live]
        self.blocker = blockers(st, on_floor, standing, self.length, self.gap, zone_blocker, rear)
        self.gridlock.update(gridlocked(self.blocker) & standing)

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
        room = np.ones(len(self.floor.length), dtype=bool)
        keep = present & ~st["internal"][live]
        there, docking = live[keep], docking[keep]
        edge, pos, speed = st["edge"][there], st["pos"][there], st["speed"][there]
        order = np.lexsort((pos, edge))
        edge, pos, speed, docking = edge[order], pos[order], speed[order], docking[order]
        rear = np.concatenate(([True], edge[1:] != edge[:-1]))   # the rearmost robot of each aisle
        nxt = np.concatenate((edge[1:] == edge[:-1], [False]))   # it has another robot ahead on the aisle
        ahead = np.where(nxt, np.concatenate((pos[1:], [0.0])) - self.length - pos, np.inf)
        advance = speed * self.crossing_time
        needed = self.length + self.gap
        free_now = pos - self.length >= needed
        free_soon = ((speed >= MOVING) & ~docking & (ahead >= advance + self.gap)
                     & (pos - self.length + advance >= needed))
        room[edge[rear & ~(free_now | free_soon)]] = False
        room[self.exit[self.exit >= 0]] = False
        return room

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
                if g >= 0 and g != f and room[g] and set_route(i, d):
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
        for k in np.flatnonzero(docking & (np.isfinite(cap) | self.capped_docking[idx])):
            capped = bool(np.isfinite(cap[k]))
            set_speed(names[k], float(cap[k]) if capped else -1.0)
            self.capped_docking[idx[k]] = capped

    def features(self, idx: np.ndarray, time: float) -> np.ndarray:
        """ZONE_FEATURES of robots `idx`: +1 holds its next junction, -1 waits for it, 0 no
        claim; and how long it has waited, in minutes (clipped at 2)."""
        claim = np.where(self.held[idx] >= 0, 1.0, np.where(self.asked[idx] >= 0, -1.0, 0.0))
        waited = np.where(self.asked[idx] >= 0, np.minimum((time - self.asked_at[idx]) / 60.0, 2.0), 0.0)
        return np.stack([claim, waited], axis=1)

    def junction_records(self, duration: float) -> list[dict]:
        """Per junction that granted or kept anyone waiting: grants, the seconds it was held
        and their share of `duration` (the episode so far), the robot-seconds robots waited
        for it and the longest single wait. The busiest junctions are a floor's bottlenecks."""
        ids = self.floor.node_ids
        return [{"junction": ids[j], "grants": int(self.junction_grants[j]), "held_s": float(self.junction_held[j]),
                 "held_share": float(self.junction_held[j] / duration) if duration > 0 else 0.0,
                 "robot_wait_s": float(self.junction_wait[j]), "longest_wait_s": float(self.junction_longest[j])}
                for j in np.flatnonzero((self.junction_grants > 0) | (self.junction_wait > 0))]

    def record(self, i: int) -> dict:
        g = self.gridlock
        return {"zone_wait_time": float(self.wait_time[i]), "longest_zone_wait": float(self.longest_wait[i]),
                "zone_grants": int(self.grants[i]), "gridlock_time": float(g.total[i]),
                "stranded_in_gridlock": bool(self.stranded_after > 0 and g.longest[i] >= self.stranded_after)}
