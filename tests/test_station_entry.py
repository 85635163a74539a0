"""Station entries as zones (station_entry=True, sumo_env/station_entry.py): a robot docks only
when it holds its station's entry, which one robot holds at a time and is granted only
when the station has a free bay."""
from __future__ import annotations

import numpy as np
import pytest

import sumo_env
from agents.controllers.episode import run_episode
from agents.controllers.rules import TrackingController
from tests.test_zones import run_watched, write_layout


def slow_station_floor(tmp_path):
    """`tiny`'s grid with two lanes and a 20-s load: robots for the pick-up arrive faster
    than its two bays serve them, so a queue forms at its entry."""
    return write_layout(tmp_path, "slow", grid={"columns": 3, "rows": 3, "spacing": 14.0},
                        aisles={"lanes": 2, "lane_width": 1.0, "speed": 1.0},
                        pickups={"K1": [[1, 2], [2, 2]]}, dropoffs={"M1": [[2, 0], [1, 0]]},
                        robots={"A": [[0, 0], [0, 1]], "B": [[0, 2], [1, 2]]},
                        extra_starts={"spacing": 4.0}, stations={"length": 4.0, "load_time": 20.0, "unload_time": 2.0})


@pytest.mark.parametrize("lanes", [False, True])
def test_one_robot_enters_a_station_at_a_time_and_only_into_a_free_bay(tmp_path, lanes):
    """At every step: at most one robot holds a station's entry; a robot starts docking only
    in a step it holds its station's entry; and no more robots dock or dwell at a station
    than it has bays. Robots wait for the entry, every robot is served, nobody collides
    or is stranded in a gridlock, and one robot at most is in a junction."""
    env = sumo_env.parallel_env(layout=slow_station_floor(tmp_path), num_robots=10, seed=0, safety="shield",
                                station_entry=True, station_lanes=lanes)
    docking_before = np.zeros(env.num_robots, dtype=bool)
    seen = {"started": 0}

    def check(*_):
        e, fleet = env._zones.entries, env.fleet
        live = np.array([env.agent_index[a] for a in env.agents], dtype=np.int64)
        view = fleet.phases(live)
        holders = e.holder[e.holder >= 0]
        assert len(holders) == len(set(holders.tolist()))   # nobody holds two entries
        docking = fleet.arrays.docking.copy()
        started = np.flatnonzero(docking & ~docking_before)
        assert e.allowed[started].all(), f"robots {started} docked without holding the entry"
        seen["started"] += len(started)
        docking_before[:] = docking
        busy = ~view["done"] & (view["target"] >= 0) & (view["docking"] | view["dwelling"])
        assert np.all(np.bincount(view["target"][busy], minlength=len(e.bays)) <= e.bays)

    try:
        records, watch = run_watched(env, TrackingController(), 2_000_000_003)
        run_episode(env, TrackingController(), 2_000_000_003, on_step=check)
    finally:
        env.close()
    assert records["success"].all() and not records["collision"].any()
    assert not records["stranded_in_gridlock"].any() and watch.max_inside == 1
    assert records["entry_wait_time"].sum() > 0 and seen["started"] >= env.num_robots
    assert (env._zones.entries.bays == 2).all()
