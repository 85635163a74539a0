"""The episode's metrics per robot: steps, idle and waiting time, distance driven, detours,
the stranded-robot watchdog, optional paths, and the record of each robot that the env
hands out in `infos[agent]["metrics"]` and `episode_records()`.
"""
from __future__ import annotations

import numpy as np
from numba import njit

from sumo_env.gridlock import STATIONARY  # slower than this counts as standing still (idle time)



class Records:
    """Per-robot counters of one episode, updated once a step for the robots that acted."""

    def __init__(self, num_robots: int, step_length: float, lifelong: bool, stranded_after: float,
                 record_paths: bool):
        n = num_robots
        self.step_length, self.lifelong = step_length, lifelong
        self.stranded_after, self.record_paths = stranded_after, record_paths
        self.steps, self.idle, self.distance = np.zeros(n, dtype=np.int64), np.zeros(n), np.zeros(n)
        self.still_for, self.longest_still = np.zeros(n), np.zeros(n)  # the stranded-robot watchdog
        self.waiting = np.zeros(n)
        # detours: junctions left by an exit whose way on to the target is longer than the
        # shortest exit's, and the metres that added (a route choice, not a car-following one)
        self.last_edge = -np.ones(n, dtype=np.int64)
        self.detours, self.detour_distance = np.zeros(n, dtype=np.int64), np.zeros(n)

    def update(self, st: dict, robots, live: np.ndarray, view: dict, time: float):
        """Book-keeping for everyone who acted this step; `view` is Fleet.phases(live)."""
        _book(live, st["speed"], st["odometer"], view["dwelling"], view["waiting"], self.lifelong, self.step_length,
              self.steps, self.idle, self.waiting, self.still_for, self.longest_still, self.distance)
        if self.record_paths:
            for i in live:
                r = robots[i]
                r.path.append((time, st["x"][i], st["y"][i], r.phase))

    def count_detours(self, st: dict, live: np.ndarray, view: dict, routes):
        """Count the robots `live` that entered an aisle this step by a longer way on to
        their target than the shortest exit of the junction behind them offered (`routes`:
        floor.Routes; `view` is Fleet.phases(live)). Robots parked without an order do not count."""
        edge = st["edge"][live]
        came_from = self.last_edge[live]
        self.last_edge[live] = edge
        turned = (came_from >= 0) & (edge != came_from) & ~view["waiting"]
        if not turned.any():
            return
        i, a, b = live[turned], came_from[turned], edge[turned]
        through = routes.via_directions(view["target"][turned], a, routes.floor.length[a])   # (k, 4) from a's end
        # inf where b is no exit of a (a jump, e.g. a teleport) or no exit had a way: not counted
        chosen = np.where(routes.floor.out[a] == b[:, None], through, np.inf).min(axis=1)
        extra = chosen - through.min(axis=1)
        counted = np.isfinite(extra) & (extra > 0.01)
        self.detours[i[counted]] += 1            # each live robot once: no repeated indices
        self.detour_distance[i[counted]] += extra[counted]

    def record(self, r, ledger) -> dict:
        """The episode record of one robot: its task, outcome and summed reward terms
        (from the RewardLedger `ledger`)."""
        i = r.index
        rec = {
            "robot": r.name, "pickup": r.pickup, "dropoff": r.dropoff,
            "outcome": r.outcome, "success": r.outcome == "delivered",
            "collision": r.outcome == "collision", "collided_with": r.collided_with,
            "timed_out": r.outcome == "timeout",
            "completion_time": r.completion_time, "idle_time": float(self.idle[i]),
            "distance": float(self.distance[i]),
            "task_distance": r.task_distance, "deadline": r.deadline, "steps": int(self.steps[i]),
            "detours": int(self.detours[i]), "detour_distance": float(self.detour_distance[i]),
            "longest_standstill": float(self.longest_still[i]),
            "stranded": bool(self.stranded_after > 0 and self.longest_still[i] >= self.stranded_after),
        }
        if self.lifelong:
            rec.update(deliveries=r.deliveries, waiting_time=float(self.waiting[i]))
        sums = ledger.sums[i].tolist()
        rec.update({f"reward_{k}": v for k, v in zip(ledger.names, sums)})
        rec["reward_total"] = sum(sums)
        return rec


@njit(cache=True)
def _book(live, speed, odometer, dwelling, waiting, lifelong, dt, steps, idle, waiting_time, still_for,
          longest_still, distance):
    """Records.update's counters for robots `live` (`dwelling`, `waiting` theirs), in place:
    steps, idle time (standing, not dwelling at a station), time parked waiting for an order
    (lifelong), the watchdog's uninterrupted standstill and its longest, distance driven.
    The watchdog is openTCS's "stranded vehicles": how long a robot has stood still while
    holding a task, not counting its dwell at a station."""
    for k in range(live.shape[0]):
        i = live[k]
        still = speed[i] < STATIONARY and not dwelling[k]
        steps[i] += 1
        idle[i] += dt if still else 0.0
        if lifelong:
            waiting_time[i] += dt if waiting[k] else 0.0
        still_for[i] = still_for[i] + dt if still else 0.0
        longest_still[i] = max(longest_still[i], still_for[i])
        distance[i] = odometer[i]
