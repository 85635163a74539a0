"""The episode's metrics per robot: steps, idle and waiting time, distance driven, the
stranded-robot watchdog, optional paths, and the record of each robot that the env hands
out in `infos[agent]["metrics"]` and `episode_records()`.
"""
from __future__ import annotations

import numpy as np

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

    def update(self, st: dict, robots, live: np.ndarray, view: dict, time: float):
        """Book-keeping for everyone who acted this step; `view` is Fleet.phases(live)."""
        dt = self.step_length
        still = (st["speed"][live] < STATIONARY) & ~view["dwelling"]
        self.steps[live] += 1
        self.idle[live] += np.where(still, dt, 0.0)
        if self.lifelong:
            self.waiting[live] += np.where(view["waiting"], dt, 0.0)
        # watchdog: how long each robot has stood still without interruption while holding a
        # task (not counting its dwell at a station): openTCS's "stranded vehicles"
        self.still_for[live] = np.where(still, self.still_for[live] + dt, 0.0)
        self.longest_still[live] = np.maximum(self.longest_still[live], self.still_for[live])
        self.distance[live] = st["odometer"][live]
        if self.record_paths:
            for i in live:
                r = robots[i]
                r.path.append((time, st["x"][i], st["y"][i], r.phase))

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
            "longest_standstill": float(self.longest_still[i]),
            "stranded": bool(self.stranded_after > 0 and self.longest_still[i] >= self.stranded_after),
        }
        if self.lifelong:
            rec.update(deliveries=r.deliveries, waiting_time=float(self.waiting[i]))
        sums = ledger.sums[i].tolist()
        rec.update({f"reward_{k}": v for k, v in zip(ledger.names, sums)})
        rec["reward_total"] = sum(sums)
        return rec
