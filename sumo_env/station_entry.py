"""Station entries as zones, an option of the shield (station_entry=True): a robot docks at
its station only when it holds the station's entry.

Why: the issue's zone control makes each junction a zone one robot holds, and the place
where robots turn off the aisle into a station is the other place where they merge. A
fleet manager grants a station's entry like a junction: to one vehicle at a time, and only
when the station has a free bay for it, so that no vehicle stands half in a station it
cannot enter. Under the shield without this option SUMO's stop queue does the same by
itself, less strictly: every robot on a station's aisle heads for the station at once, and
those that find it full queue in its lane.

The rules, each step, for every station:
  - the entry is held by at most one robot: the one docking through it, from its grant until
    its rear is past the station's start (or it is dwelling, or off the station's aisle);
  - a robot bound for the station, on its aisle, driving and not yet docking, waits for the
    entry from the step it is there (its place in the queue; ties: the lower index);
  - a free entry goes to the first robot in the queue when the station has a free bay: the
    robots docking there, dwelling there and standing in its span in lane 0 (served robots
    waiting to leave) are fewer than its bays (the station's length, plus one gap, over a
    robot's length plus its gap);
  - a robot that waits has its speed capped so that it stops before the station's start
    (zones.stopping_speed), and it is not docked (fleet.py docks only the holder);
  - a waiting robot waits for the holder, or for the robot in the station's span nearest its
    end (bays free from the front, as robots leave forward): the zones' gridlock watch
    follows these waits like any other.
Why no cycle of waits forms here that the zones do not already see: a robot waits for an
entry only for a robot inside the station or entering it, which waits for nothing but its
dwell or the junction ahead; so a cycle through an entry runs through a junction, where the
zones' watch and breaker find it (zones.py).
"""
from __future__ import annotations

import numpy as np

from sumo_env.gridlock import STATIONARY
from sumo_env.zones import STOP_MARGIN, stopping_speed


class StationEntries:
    """Who holds and who waits for each station's entry, for one episode of `n` robots."""

    def __init__(self, floor, station_edge: np.ndarray, robot_spec, step_length: float, n: int):
        stations = [floor.stations[name] for name in floor.station_names]
        self.edge = np.asarray(station_edge, dtype=np.int64)
        self.start = np.array([s.start for s in stations])
        self.end = np.array([s.end for s in stations])
        self.length, self.gap, self.decel, self.dt = robot_spec.length, robot_spec.min_gap, robot_spec.decel, step_length
        self.bays = np.maximum(1, ((self.end - self.start + self.gap) // (self.length + self.gap)).astype(np.int64))
        m = len(stations)
        self.holder = -np.ones(m, dtype=np.int64)
        self.asked = -np.ones(n, dtype=np.int64)      # the station whose entry a robot waits for
        self.asked_at = np.zeros(n)
        self.allowed = np.zeros(n, dtype=bool)        # holds its station's entry: may be docked
        self.blocker = -np.ones(n, dtype=np.int64)    # whom a waiting robot waits for (-1 none)
        self.wait_time = np.zeros(n)                  # s waited for entries, in all, per robot

    def update(self, st: dict, live: np.ndarray, view: dict, time: float, cap: np.ndarray):
        """Release, ask, grant and cap for the robots `live` (`view`: Fleet.phases(live));
        lowers `cap` (per robot of the fleet) for the robots that wait."""
        edge, pos, lane, internal = st["edge"], st["pos"], st["lane"], st["internal"]
        target, done, dwelling, docking = view["target"], view["done"], view["dwelling"], view["docking"]
        on_floor = live[~done]
        where = -np.ones(len(self.asked), dtype=np.int64)   # a robot's place in `live` (-1: not live)
        where[live] = np.arange(len(live))
        # release: the holder's rear is past the start, or it dwells, is done or off the aisle
        for s in np.flatnonzero(self.holder >= 0):
            h = self.holder[s]
            k = where[h]
            gone = k < 0 or done[k] or dwelling[k]
            if gone or internal[h] or edge[h] != self.edge[s] or pos[h] - self.length >= self.start[s]:
                self.holder[s] = -1
        # who is in each station: docking or dwelling there, or standing in its span in lane 0
        m = len(self.holder)
        bound = ~done & (target >= 0)
        there = bound & ((docking & (edge[live] == self.edge[np.maximum(target, 0)])) | dwelling)
        count = np.bincount(target[there], minlength=m)
        front = -np.ones(m, dtype=np.int64)
        front_pos = np.full(m, -np.inf)
        for k in np.flatnonzero(there):
            s = target[k]
            if pos[live[k]] > front_pos[s]:
                front_pos[s], front[s] = pos[live[k]], live[k]
        for i in on_floor:   # others standing in a span in lane 0: served robots waiting to leave, a queue
            if internal[i] or lane[i] != 0 or st["speed"][i] >= STATIONARY:
                continue
            for s in np.flatnonzero(self.edge == edge[i]):
                inside = pos[i] > self.start[s] and pos[i] - self.length < self.end[s]
                k = where[i]
                mine = target[k] == s and (docking[k] or dwelling[k])
                if inside and not mine:
                    count[s] += 1
                    if pos[i] > front_pos[s]:
                        front_pos[s], front[s] = pos[i], i
        # who waits: bound for the station, on its aisle, driving, not docking, not holding
        asking = bound & ~dwelling & ~docking & ~internal[live] & (edge[live] == self.edge[np.maximum(target, 0)])
        idx = live[asking]
        stay = np.zeros(len(self.asked), dtype=bool)
        stay[idx] = self.asked[idx] == target[asking]
        self.asked[~stay] = -1
        fresh = idx[~stay[idx]]
        self.asked[fresh], self.asked_at[fresh] = target[asking][~stay[idx]], time
        self.allowed[:] = False
        for s in np.flatnonzero(self.holder >= 0):
            self.allowed[self.holder[s]] = True
        # grants: first come (ties: the lower index), one a step per station, with a free bay
        order = idx[np.lexsort((idx, self.asked_at[idx]))]
        for i in order:
            s = self.asked[i]
            if self.holder[s] < 0 and count[s] < self.bays[s]:
                self.holder[s], self.allowed[i] = i, True
                self.asked[i] = -1
                count[s] += 1
        self.blocker[:] = -1
        for i in order:
            s = self.asked[i]
            if s < 0:
                continue
            cap[i] = min(cap[i], stopping_speed(self.start[s] - pos[i] - STOP_MARGIN, self.decel, self.dt))
            self.blocker[i] = self.holder[s] if self.holder[s] >= 0 else front[s]
            self.wait_time[i] += self.dt

    def record(self, i: int) -> dict:
        return {"entry_wait_time": float(self.wait_time[i])}
