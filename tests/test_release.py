"""Release in deadline order (release_limit, sumo_env/release.py): at most N robots bound for
each pick-up on their way at once; the others parked where they start, off the lane, and let
go in the order their orders are due."""
import pandas as pd
import pytest

import sumo_env
from agents.controllers.episode import run_episode
from agents.controllers.rules import TrackingController
from sumo_env import ConfigError

SEED = 1_500_500_000


def test_robots_set_off_in_deadline_order_at_most_the_limit_at_a_time():
    env = sumo_env.parallel_env(layout="paper", num_robots=12, seed=0, safety="shield", release_limit=2)
    most, off_lane_while_waiting, on_lane_while_waiting = {}, 0, 0

    def watch(*_):
        nonlocal off_lane_while_waiting, on_lane_while_waiting
        fs = env.fleet_state()
        for k in ("K1", "K2"):
            going = sum(1 for i, p in enumerate(fs["phase"]) if fs["pickup"][i] == k and p in ("to_pickup", "loading"))
            most[k] = max(most.get(k, 0), going)
        waiting = [i for i, p in enumerate(fs["phase"]) if p == "waiting"]
        off_lane_while_waiting += sum(fs["parked"][i] and env._state["off_lane"][i] for i in waiting)
        on_lane_while_waiting += sum(not env._state["off_lane"][i] for i in waiting)

    try:
        run_episode(env, TrackingController(), SEED, on_step=watch)
        records = pd.DataFrame(env.episode_records())
        latest = env.fleet.release.latest
    finally:
        env.close()
    assert most == {"K1": 2, "K2": 2}
    # the parked robots stand off the lane (after the first steps, while they pull in)
    assert off_lane_while_waiting > 10 * on_lane_while_waiting
    records["latest"] = latest
    assert (records["set_off_time"] == 0).sum() == 4 and records["set_off_time"].notna().all()
    for _, mine in records.groupby("pickup"):
        order = mine.sort_values(["latest"], kind="stable")
        assert order["set_off_time"].is_monotonic_increasing   # due first, off first
    assert records["success"].mean() == 1.0


def test_without_a_limit_everyone_sets_off_at_once_and_records_say_nothing_of_it():
    env = sumo_env.parallel_env(layout="tiny", num_robots=3, seed=0, safety="shield")
    try:
        run_episode(env, TrackingController(), SEED)
        assert env.fleet.release is None and "set_off_time" not in env.episode_records()[0]
    finally:
        env.close()


def test_a_robot_let_go_too_late_times_out():
    # no slack: a robot that waits for another to load cannot make its deadline
    env = sumo_env.parallel_env(layout="tiny", num_robots=3, seed=0, safety="shield", release_limit=1,
                                deadline_factor=1.0, deadline_slack=0.0)
    try:
        run_episode(env, TrackingController(), SEED)
        records = pd.DataFrame(env.episode_records())
    finally:
        env.close()
    late = records[records["set_off_time"].isna() | (records["set_off_time"] > 0)]
    assert len(late) >= 1 and (late["outcome"] == "timeout").all()


@pytest.mark.parametrize("value", [-1, 1.5, True, "4"])
def test_a_wrong_limit_is_refused_in_one_line(value):
    with pytest.raises(ConfigError, match="release_limit"):
        sumo_env.parallel_env(layout="tiny", num_robots=2, release_limit=value)


def test_a_limit_in_a_lifelong_shift_is_refused():
    with pytest.raises(ConfigError, match="lifelong"):
        sumo_env.parallel_env(layout="tiny", num_robots=2, release_limit=2, lifelong=True)
