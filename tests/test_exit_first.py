"""Robots leaving a station first (exit_first, sumo_env/zones.py): a robot just served at a
station goes before the robots that asked earlier at the junction at its aisle's end."""
from __future__ import annotations

import numpy as np

import sumo_env
from agents.controllers.episode import run_episode
from agents.controllers.rules import TrackingController
from sumo_env.zones import queue_order
from tests.test_zones import run_watched


def test_the_queue_puts_robots_leaving_a_station_first_and_keeps_its_order_among_the_rest():
    waiting = np.array([7, 2, 5, 9, 4])
    asked_at = np.zeros(10)
    asked_at[[7, 2, 5, 9, 4]] = [3.0, 5.0, 1.0, 5.0, 2.0]
    slack = np.zeros(10)
    slack[[7, 2, 5, 9, 4]] = [40.0, 10.0, 30.0, 20.0, 10.0]
    nobody = np.zeros(10, dtype=np.bool_)
    leaving = nobody.copy()
    leaving[[9, 2]] = True

    def robots(by_slack, who):
        return waiting[queue_order(waiting, asked_at, by_slack, slack, who)].tolist()

    assert robots(False, nobody) == [5, 4, 7, 2, 9]           # first come; 2 and 9 tie, the lower index first
    assert robots(True, nobody) == [4, 2, 9, 5, 7]            # least slack; 4 and 2 tie, who asked first
    assert robots(False, leaving) == [2, 9, 5, 4, 7]          # the leaving ones first, each group in its order
    assert robots(True, leaving) == [2, 9, 4, 5, 7]


def served_episode(exit_first: bool, seed: int = 2_000_000_001):
    """Twelve robots for one pick-up on `tiny`: its queue fills the aisle, and the robots that
    have loaded leave it through one junction. At every step the robots leaving a station
    are found from the episode itself (on the aisle where they were last served, and not
    off it since, not dwelling) and checked against the zones' flags. Returns the records,
    the watch and counts: the steps a robot was leaving, and the grants to a leaving robot
    while a robot that had asked before it still waited for that junction."""
    env = sumo_env.parallel_env(layout="tiny", num_robots=12, seed=0, safety="shield", exit_first=exit_first,
                                zone_order="arrival", station_lanes=False)   # the one rule, against none
    served_on, leaving = {}, set()   # robot -> the aisle it was served on; those leaving at the next step
    seen = {"leaving": 0, "overtaking": 0}
    holders = {}

    def check(*_):
        z, st = env._zones, env._state
        # the zones flagged, at the start of this step, the robots found leaving after the last one
        assert set(np.flatnonzero(z.leaving).tolist()) == (leaving if exit_first else set())
        seen["leaving"] += len(leaving)
        for j, h in enumerate(z.holder.tolist()):   # this step's grants
            if h >= 0 and holders.get(j) != h and h in leaving:
                seen["overtaking"] += int(((z.asked == j) & (z.asked_at < z.asked_at[h])).any())
            holders[j] = h
        live = np.array([env.agent_index[a] for a in env.agents], dtype=np.int64)
        view = env.fleet.phases(live)
        dwelling = live[view["dwelling"] & ~view["done"]].tolist()
        served_on.update((i, int(st["edge"][i])) for i in dwelling)
        for i in [i for i, e in served_on.items() if e != st["edge"][i]]:
            del served_on[i]
        leaving.clear()
        leaving.update(set(served_on) - set(dwelling))

    try:
        records, watch = run_watched(env, TrackingController(), seed)
        run_episode(env, TrackingController(), seed, on_step=check)
    finally:
        env.close()
    return records, watch, seen


def test_with_exit_first_robots_that_have_loaded_go_before_those_that_asked_earlier():
    """The queue behind the pick-up fills its aisle; with exit_first a loaded robot leaving
    it is granted its junction ahead of robots waiting there longer, more often than first
    come, first served lets it (there only when the earlier robot's exit was full); every
    robot is still served, with one robot in a junction at a time and no collision."""
    counts = {}
    for exit_first in (False, True):
        records, watch, counts[exit_first] = served_episode(exit_first)
        assert records["success"].all() and not records["collision"].any()
        assert watch.max_inside == 1
    assert counts[True]["leaving"] > 0
    assert counts[True]["overtaking"] > counts[False]["overtaking"], counts
