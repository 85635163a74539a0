"""Station admission, an option of the shield: at most `limit` robots bound for a station
within ADMISSION_RADIUS of it; the others wait where they are.

Why: with one robot in a junction at a time, a station's robots come and go one by one
through the junctions at its aisle's ends, and on a large floor a hundred robots or more
are bound for each station. Left alone they all drive up to it and queue on every aisle
that leads there, and those queues fill the aisles its served robots must leave by: a
loaded robot waits for room behind robots that wait for it to leave. The zones break such cycles one detour at a time, but the station stands idle
meanwhile. Held back outside the radius, the queue ahead stays short enough for the served
robots to get out.

The rules, each step, for robots on an aisle with a station still to reach:
  - inside: the way to its station (as Routes.distance gives it) is at most the radius;
  - a robot outside is held (its speed capped to 0) while `limit` robots bound for the same
    station are inside; a robot that holds a junction, is in one, or is being docked is
    never held;
  - which held robot goes first is not ruled: when room opens, every held robot of that
    station drives on until `limit` are inside again;
  - a held robot waits for the rearmost robot inside bound for its station (the one it would
    queue behind). So the zones' gridlock watch follows its chain of waits like any other:
    a held robot that stands BREAK_AFTER s in a cycle of waits is admitted (never held again
    on its way to that station), which moves it on and frees the aisle behind it.
"""
from __future__ import annotations

import numpy as np

ADMISSION_RADIUS = 40.0   # m of route to its station within which a robot is inside


class Admission:
    """Who is held back from which station this step, for one episode of `n` robots."""

    def __init__(self, routes, n: int, limit: int, radius: float = ADMISSION_RADIUS):
        self.routes, self.limit, self.radius = routes, int(limit), float(radius)
        self.admitted = -np.ones(n, dtype=np.int64)   # the station a robot was let through to (-1: none)
        self.held = np.zeros(n, dtype=bool)
        self.held_for = -np.ones(n, dtype=np.int64)   # the station a held robot is bound for
        self.wait_time = np.zeros(n)                  # s held, in all, per robot

    def update(self, st: dict, live: np.ndarray, view: dict, junction_held: np.ndarray):
        """Hold robots `live` (their `view` as Fleet.phases gives it) for this step; returns
        (held robots, whom each waits for: an array over the fleet, -1 none)."""
        n = self.held.shape[0]
        self.held[:] = False
        blocker = -np.ones(n, dtype=np.int64)
        target = view["target"]
        going = ~view["done"] & ~view["dwelling"] & (target >= 0)
        idx, target = live[going], target[going]
        if not len(idx):
            return idx, blocker
        dist = self.routes.distance(target, st["edge"][idx], st["pos"][idx])
        inside = dist <= self.radius
        stations = len(self.routes.station_edge)
        # the robots loading or unloading at the station count as inside too
        there = ~view["done"] & view["dwelling"] & (view["target"] >= 0)
        at, at_target = live[there], view["target"][there]
        count = np.bincount(target[inside], minlength=stations) + np.bincount(at_target, minlength=stations)
        # the rearmost robot inside, per station: the one farthest from it
        rear = -np.ones(stations, dtype=np.int64)
        far = -np.ones(stations)
        for k in np.flatnonzero(inside):
            s = target[k]
            if dist[k] > far[s]:
                far[s], rear[s] = dist[k], idx[k]
        for s, i in zip(at_target, at):
            if rear[s] < 0:
                rear[s] = i
        # a robot stays admitted while it is on its way to that station (not there yet, not elsewhere bound)
        bound_for = -np.ones(n, dtype=np.int64)
        bound_for[idx] = target
        self.admitted[self.admitted != bound_for] = -1
        free = ~st["internal"][idx] & ~view["docking"][going] & (junction_held[idx] < 0)
        held = free & ~inside & (count[target] >= self.limit) & (self.admitted[idx] != target)
        out = idx[held]
        self.held[out] = True
        self.held_for[out] = target[held]
        blocker[out] = rear[target[held]]
        return out, blocker

    def book(self, dt: float):
        """Another step of waiting for the robots held this step."""
        self.wait_time[self.held] += dt

    def admit(self, robots: np.ndarray):
        """Let `robots` (held ones that stood too long in a cycle of waits) through to the
        stations they are held for."""
        self.admitted[robots] = self.held_for[robots]
