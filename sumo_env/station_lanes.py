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
  - a robot docking, dwelling or parked, one whose station is that near, and one in a
    junction are not kept out (a robot holding its junction keeps its lane, zones.py, and
    moves over on the next aisle); docking then takes it into lane 0 (fleet.py);
  - on an aisle of one lane nothing changes: there is no other lane to drive in.

The action masks forbid a robot kept out in lane 1 to move right; in lane 0 it is moved
left whatever it asks (like the zones' speed cap, which the masks do not show either), so
that every lane move stays in its mask and controllers that read the routes from the "keep
lane" actions still find them. Without the option nobody is kept out and the episodes are
those of the shield without it, bit for bit.
"""
from __future__ import annotations

import numpy as np


class StationLanes:
    """Who is kept out of the station lane, per robot of the fleet, as last observed; with
    the option off (`on` False) nobody ever is."""

    def __init__(self, floor, station_edge: np.ndarray, n: int, on: bool):
        self.on, self.lanes = on, floor.lanes
        self.station_edge = np.asarray(station_edge, dtype=np.int64)   # the aisle of each station
        self.kept_out = np.zeros(n, dtype=bool)

    def update(self, st: dict, idx: np.ndarray, view: dict, route_head: np.ndarray, route_next: np.ndarray):
        """Who of robots `idx` (their phases `view`, as Fleet.phases gives them) is kept out
        of lane 0 until the next step; the others of the fleet keep what they had."""
        if not self.on:
            return
        edge = st["edge"][idx]
        target = view["target"]
        own = np.where(target >= 0, self.station_edge[np.maximum(target, 0)], -1)   # its station's aisle
        ahead = np.where(route_head[idx] == edge, route_next[idx], -1)              # the aisle it turns into
        free = ~view["docking"] & ~view["dwelling"] & ~view["done"] & ~view["waiting"] & ~st["internal"][idx]
        self.kept_out[idx] = free & (edge != own) & (ahead != own) & (self.lanes[edge] > 1)
