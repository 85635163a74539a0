"""Telling a gridlock from a queue: who each standing robot waits for, and whether that
chain of waits ever reaches a robot that makes progress.

A robot that stands still waits for one other robot (its blocker):
  - the robot ahead of it on its lane, when that one is within a car-following gap;
  - in a junction: the rearmost robot on the aisle it turns into;
  - before a junction (zone control): the junction's holder, or, when the junction is free
    but the aisle it turns into is full, that aisle's rearmost robot.
A robot that moves, dwells at a station, or stands for no other robot (it is about to be
granted, or SUMO holds it for a lane change) ends its chain. Following blockers from a
standing robot either ends at such a robot, and the robot is queueing behind progress, or
runs into a cycle, and it is gridlocked: nobody on that cycle can move until one of them
is sent another way. The blockers form a function on the robots, so one pass of pointer
doubling (log2 n array look-ups) finds where every chain ends.
"""
from __future__ import annotations

import numpy as np

STATIONARY = 0.05   # m/s; slower than this a robot stands (records.py counts idle time by it too)
FOLLOW_GAP = 0.5    # m beyond the min gap within which the robot ahead holds one up


def blockers(st: dict, on_floor: np.ndarray, standing: np.ndarray, length: float, min_gap: float,
             zone_blocker: np.ndarray, rear: np.ndarray) -> np.ndarray:
    """Per robot, the robot it waits for (itself: it waits for nobody). `on_floor` and
    `standing` are masks over all robots; `zone_blocker[i]` is whom robot i waits for at
    the junction ahead (-1 none), as Zones._watch gives it; `rear` the rearmost robot of
    each aisle (rearmost() over the robots on aisles)."""
    n = len(on_floor)
    out = np.arange(n)
    idx = np.flatnonzero(on_floor)
    if not len(idx):
        return out
    edge, lane, pos, internal = st["edge"][idx], st["lane"][idx], st["pos"][idx], st["internal"][idx]
    # the robot ahead on the same aisle and lane (robots inside a junction are not on one)
    on_aisle = ~internal
    a = idx[on_aisle]
    order = np.lexsort((pos[on_aisle], lane[on_aisle], edge[on_aisle]))
    a, e, l, p = a[order], edge[on_aisle][order], lane[on_aisle][order], pos[on_aisle][order]
    same = (e[1:] == e[:-1]) & (l[1:] == l[:-1])
    close = same & (p[1:] - length - p[:-1] <= min_gap + FOLLOW_GAP)
    behind, ahead = a[:-1][close], a[1:][close]
    # a robot inside a junction waits for the rearmost robot of the aisle it turns into
    crossing = idx[internal]
    rear_of_exit = rear[st["edge"][crossing]]
    out[crossing] = np.where(rear_of_exit >= 0, rear_of_exit, crossing)
    out[behind] = ahead
    zoned = (zone_blocker >= 0) & (out == np.arange(n))
    out[zoned] = zone_blocker[zoned]
    moving = ~standing
    out[moving] = np.flatnonzero(moving)
    return out


def rearmost(edge: np.ndarray, pos: np.ndarray, idx: np.ndarray, n_edges: int) -> np.ndarray:
    """Per aisle, the rearmost of robots `idx` on it, on any lane (-1: none)."""
    rear = np.full(n_edges, -1, dtype=np.int64)
    order = np.lexsort((pos[idx], edge[idx]))
    e = edge[idx][order]
    first = np.concatenate(([True], e[1:] != e[:-1])) if len(e) else np.zeros(0, dtype=bool)
    rear[e[first]] = idx[order][first]
    return rear


def gridlocked(blocker: np.ndarray) -> np.ndarray:
    """Which robots' chains of waits run into a cycle (robots waiting for nobody map to
    themselves). After 2^k >= n doublings every chain has reached its end or its cycle."""
    n = len(blocker)
    end = blocker.copy()
    for _ in range(max(1, int(np.ceil(np.log2(max(n, 2)))) + 1)):
        end = end[end]
    return blocker[end] != end


class GridlockWatch:
    """Per robot: seconds spent gridlocked, and the longest uninterrupted stretch."""

    def __init__(self, n: int, step_length: float):
        self.dt = step_length
        self.now, self.total, self.longest = np.zeros(n), np.zeros(n), np.zeros(n)

    def update(self, locked: np.ndarray):
        self.now = np.where(locked, self.now + self.dt, 0.0)
        self.total += np.where(locked, self.dt, 0.0)
        self.longest = np.maximum(self.longest, self.now)
