"""Station lanes, an option of the shield (station_lanes=True): the lane beside the stations
is kept for the robots on their way to dock.

Why: every station stands beside its aisle's rightmost lane (lane 0), and at a junction
every lane leads on into the lane of the same index (networks/build.py). A robot that has
docked once is in lane 0 and, keeping its lane, drives the rest of its way there: it queues
behind every robot that docks, dwells or waits to leave at a station it passes, and the
robots of an aisle come to its junction in one file while the other lane stands empty. A
fleet manager keeps its vehicles in the travel lanes and sends them to a station's lane
only to dock; with this option the shield does the same:

  - a robot whose own station (the one it drives to) is neither on its aisle nor on the
    aisle its route turns into at the junction ahead is kept out of lane 0: in lane 0 it
    is moved one lane left (SUMO's safe lane change, for which it slows down to find a gap,
    asked for again each step until it is made), and from lane 1 it may not move right,
    whatever its controller asks;
  - a robot kept out that has stood BREAK_AFTER seconds in a cycle of waits (a gridlock,
    gridlock.py) is let in while it stands in the cycle: from lane 1 the shield moves it
    right into lane 0 (SUMO's safe lane change again); once it moves it is kept out again.
    Why: with lane 0 kept free, the robots of a ring of queues round a pick-up all stand in
    lane 1; the ring holds half the robots it held before and the zones' breaker (zones.py)
    may find no exit with room, while lane 0 beside the ring stands half empty (a ring
    that stands whole in lane 1 moves over whole and stands as full in lane 0: there the
    breaker ends it, tests/test_zones.py);
  - a robot docking, dwelling or parked, one whose station is that near, and one in a
    junction are neither kept out nor let in (a robot holding its junction keeps its lane,
    zones.py, and moves over on the next aisle); docking takes it into lane 0 (fleet.py);
  - on an aisle of one lane nothing changes: there is no other lane to drive in.

The action masks forbid a robot kept out in lane 1 to move right; in lane 0 it is moved
left, and a robot let in is moved right, whatever it asks (like the zones' speed cap,
which the masks do not show either), so that every lane move stays in its mask and
controllers that read the routes from the "keep lane" actions still find them. Without the
option nobody is kept out or let in and the episodes are those of the shield without it,
bit for bit.
"""
from __future__ import annotations

import numpy as np

from sumo_env.zones import BREAK_AFTER


class StationLanes:
    """Who is kept out of the station lane (`kept_out`) and who is let into it to leave a
    gridlock (`let_in`), per robot of the fleet, as last observed; with the option off (`on`
    False) nobody ever is either."""

    def __init__(self, floor, station_edge: np.ndarray, n: int, on: bool):
        self.on, self.lanes = on, floor.lanes
        self.station_edge = np.asarray(station_edge, dtype=np.int64)   # the aisle of each station
        self.kept_out = np.zeros(n, dtype=bool)
        self.let_in = np.zeros(n, dtype=bool)

    def update(self, st: dict, idx: np.ndarray, view: dict, route_head: np.ndarray, route_next: np.ndarray,
               gridlocked_for: np.ndarray):
        """Who of robots `idx` (their phases `view`, as Fleet.phases gives them) is kept out
        of lane 0, and who is let into it, until the next step; the others of the fleet
        keep what they had. `gridlocked_for`: per robot of the fleet, the seconds it has
        stood in a cycle of waits (GridlockWatch.now)."""
        if not self.on:
            return
        edge = st["edge"][idx]
        target = view["target"]
        own = np.where(target >= 0, self.station_edge[np.maximum(target, 0)], -1)   # its station's aisle
        ahead = np.where(route_head[idx] == edge, route_next[idx], -1)              # the aisle it turns into
        free = ~view["docking"] & ~view["dwelling"] & ~view["done"] & ~view["waiting"] & ~st["internal"][idx]
        far = free & (edge != own) & (ahead != own) & (self.lanes[edge] > 1)
        let_in = far & (gridlocked_for[idx] >= BREAK_AFTER)
        self.kept_out[idx] = far & ~let_in
        self.let_in[idx] = let_in
