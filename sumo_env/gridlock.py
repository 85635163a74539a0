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
doubling (log2 n array look-ups) finds where every chain ends. The passes are compiled with
numba (one loop instead of a dozen array calls a step; see kernels.py on why the results
are the same bit for bit).
"""
from __future__ import annotations

import numpy as np
from numba import njit

STATIONARY = 0.05   # m/s; slower than this a robot stands (records.py counts idle time by it too)
FOLLOW_GAP = 0.5    # m beyond the min gap within which the robot ahead holds one up


def blockers(st: dict, on_floor: np.ndarray, standing: np.ndarray, length: float, min_gap: float,
             zone_blocker: np.ndarray, rear: np.ndarray) -> np.ndarray:
    """Per robot, the robot it waits for (itself: it waits for nobody). `on_floor` and
    `standing` are masks over all robots; `zone_blocker[i]` is whom robot i waits for at
    the junction ahead (-1 none), as Zones._watch gives it; `rear` the rearmost robot of
    each aisle (rearmost() over the robots on aisles)."""
    return _blockers(st["edge"], st["lane"], st["pos"], st["internal"], on_floor, standing, float(length),
                     float(min_gap), zone_blocker, rear)


@njit(cache=True)
def _blockers(edge, lane, pos, internal, on_floor, standing, length, min_gap, zone_blocker, rear):
    n = on_floor.shape[0]
    out = np.arange(n)
    idx = np.flatnonzero(on_floor)
    # the robot ahead on the same aisle and lane (robots inside a junction are not on one):
    # robots on aisles in order of aisle, lane and position (ties by index), each held up by
    # the next one in that order when it is within a car-following gap
    a = idx[~internal[idx]]
    m = a.shape[0]
    if m:   # by aisle and lane (and index: the keys are unique), then by position within each lane
        lanes = lane[a].max() + 1
        a = a[np.argsort((edge[a] * lanes + lane[a]) * n + a)]
        start = 0
        for k in range(1, m + 1):
            if k < m and edge[a[k]] == edge[a[start]] and lane[a[k]] == lane[a[start]]:
                continue
            for u in range(start + 1, k):   # insertion sort by position: stable, so ties keep the index order
                v, w = a[u], u - 1
                while w >= start and pos[a[w]] > pos[v]:
                    a[w + 1] = a[w]
                    w -= 1
                a[w + 1] = v
            start = k
    for k in range(len(a) - 1):
        b, c = a[k], a[k + 1]
        if edge[b] == edge[c] and lane[b] == lane[c] and pos[c] - length - pos[b] <= min_gap + FOLLOW_GAP:
            out[b] = c
    # a robot inside a junction waits for the rearmost robot of the aisle it turns into
    for i in idx:
        if internal[i] and rear[edge[i]] >= 0:
            out[i] = rear[edge[i]]
    for i in range(n):
        if zone_blocker[i] >= 0 and out[i] == i:
            out[i] = zone_blocker[i]
        if not standing[i]:
            out[i] = i
    return out


@njit(cache=True)
def rearmost(edge: np.ndarray, pos: np.ndarray, idx: np.ndarray, n_edges: int) -> np.ndarray:
    """Per aisle, the rearmost of robots `idx` on it, on any lane (-1: none; of robots at
    the same place the first in `idx`)."""
    rear = np.full(n_edges, -1, dtype=np.int64)
    for i in idx:
        e = edge[i]
        if rear[e] < 0 or pos[i] < pos[rear[e]]:
            rear[e] = i
    return rear


@njit(cache=True)
def gridlocked(blocker: np.ndarray) -> np.ndarray:
    """Which robots' chains of waits run into a cycle (robots waiting for nobody map to
    themselves). After 2^k >= n doublings every chain has reached its end or its cycle."""
    n = blocker.shape[0]
    end = blocker.copy()
    for _ in range(max(1, int(np.ceil(np.log2(max(n, 2)))) + 1)):
        end = end[end]
    return blocker[end] != end


class GridlockWatch:
    """Per robot: seconds spent gridlocked now (`now`), in all (`total`), and the longest
    uninterrupted stretch (`longest`); advanced in place each step by the zones (zones._waits)."""

    def __init__(self, n: int, step_length: float):
        self.dt = step_length
        self.now, self.total, self.longest = np.zeros(n), np.zeros(n), np.zeros(n)
