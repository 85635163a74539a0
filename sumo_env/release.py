"""Release in deadline order, an option of the fleet manager for one task per robot
(release_limit=N): at most N robots bound for each pick-up set off at once; the others wait
parked at their start places (a SUMO parking stop leaves the lane free) and set off, in the
order their orders are due, as the ones on their way load or drop out.

Why: a pick-up's robots queue in its lane and it loads them first come, first served, so it
serves them in the order they reach it, not the order they are due. Of 125 robots bound for
each pick-up of `large`, the near ones come first whatever their deadlines, and a robot with
a short way on to its drop-off, and so little slack, waits behind robots that could wait.
agents.bottlenecks' `missed_in_load_order` measures what that order costs (README,
"Orders lost to the order of service"). Held back where they start, the robots are kept out
of the aisles until their turn, and the queue at the pick-up is in deadline order but for
the N on their way together.

A robot is due by its latest load: its deadline less the way from the pick-up to its
drop-off at full speed and the unload (ties: the lower index first). A robot waiting to set
off is off its task for the controllers and the shield (its phase is "waiting", as a robot
parked in a lifelong shift), and its deadline runs: one released too late times out.
"""
from __future__ import annotations

import numpy as np
from libsumo import constants as tc

from sumo_env.fleet import LOADING, TO_PICKUP, WAITING


class Release:
    """Which robots of one episode's `fleet` have set off, and when (`set_off`, s; NaN: not yet)."""

    def __init__(self, fleet, limit: int):
        self.fleet, self.limit = fleet, int(limit)
        lay, robots = fleet.layout, fleet.robots
        self.latest = np.array([r.deadline - r.leg_distance / lay.robot.max_speed - lay.unload_time
                                for r in robots])
        self.pickup = np.array([fleet.routes.station_index(r.pickup) for r in robots], dtype=np.int64)
        self.set_off = np.full(len(robots), np.nan)
        # per pick-up, its robots in the order they are due; `next` is the first not yet let go
        due = np.lexsort((np.arange(len(robots)), self.latest))
        self.queues = {int(k): due[self.pickup[due] == k] for k in np.unique(self.pickup)}
        self.next = dict.fromkeys(self.queues, 0)

    def start(self, st: dict):
        """At the episode's start (after SUMO has put the robots on the floor): the first
        `limit` robots of each pick-up's queue set off, the others park where they stand."""
        fl, sim = self.fleet.floor, self.fleet.simulation.sumo
        for k, queue in self.queues.items():
            self.set_off[queue[:self.limit]] = 0.0
            self.next[k] = min(self.limit, len(queue))
            for i in queue[self.limit:]:
                r, edge = self.fleet.robots[i], int(st["edge"][i])
                pos = min(float(st["pos"][i]) + 0.5, float(fl.length[edge]) - 0.1)
                sim.vehicle.setStop(r.name, fl.edge_ids[edge], pos=pos, laneIndex=int(st["lane"][i]),
                                    duration=1e7, flags=tc.STOP_PARKING)
                r.phase = WAITING

    def step(self, st: dict, time: float, ended: dict):
        """After a step's task events (`ended`: the robots whose task ended in it): per
        pick-up, let go the next robots of its queue while fewer than `limit` are on their
        way to it or loading there."""
        robots = self.fleet.robots
        for k, queue in self.queues.items():
            going = sum(1 for i in queue[:self.next[k]] if robots[i].phase in (TO_PICKUP, LOADING) and i not in ended)
            while going < self.limit and self.next[k] < len(queue):
                i = int(queue[self.next[k]])
                self.next[k] += 1
                if i in ended or robots[i].phase != WAITING:
                    continue
                self._set_off(st, i, time)
                going += 1

    def _set_off(self, st: dict, i: int, time: float):
        """Robot i sets off now: off its parking place (or the one it has not reached yet),
        on the way to its pick-up."""
        fleet = self.fleet
        r, sim = fleet.robots[i], fleet.simulation.sumo
        r.phase = TO_PICKUP
        if sim.vehicle.isStopped(r.name):
            sim.vehicle.resume(r.name)
        elif sim.vehicle.getStops(r.name):
            sim.vehicle.replaceStop(r.name, 0, "")   # the parking place not reached yet
        fleet.simulation.set_route(r, fleet.first_path(r, int(st["edge"][i])))
        self.set_off[i] = time
