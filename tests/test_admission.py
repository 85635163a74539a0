"""Station admission under the shield (sumo_env/admission.py): robots bound for a station
wait outside ADMISSION_RADIUS while `limit` robots bound for it are inside."""
import numpy as np
import pytest

import sumo_env
from agents.bottlenecks import main as bottlenecks
from agents.controllers.episode import run_episode
from agents.controllers.rules import TrackingController
from sumo_env import ConfigError
from sumo_env.admission import ADMISSION_RADIUS
from sumo_env.zones import Zones, _waits

SEED = 2_000_000_003


class AdmissionWatch:
    """At every step, from the state the zones decided on: every held robot is outside the
    radius of the station it is held for, capped to a stop, and that station has `limit`
    robots bound for it inside (or loading or unloading there)."""

    def __init__(self, env, monkeypatch):
        self.env, self.held_steps, self.held_robots = env, 0, set()
        update = Zones.update

        def watched(zones, st, arrays, live, view, time, set_route):
            update(zones, st, arrays, live, view, time, set_route)
            self.check(st, live, view)
        monkeypatch.setattr(Zones, "update", watched)

    def check(self, st, live, view):
        env = self.env
        adm, z = env._zones.admission, env._zones
        held = np.flatnonzero(adm.held)
        if not len(held):
            return
        on_task = ~view["done"] & (view["target"] >= 0)
        idx, target = live[on_task], view["target"][on_task]
        dist = env.routes.distance(target, st["edge"][idx], st["pos"][idx])
        there = view["dwelling"][on_task]
        for i in held:
            k = int(np.flatnonzero(idx == i)[0])
            s = target[k]
            assert adm.held_for[i] == s
            assert dist[k] > ADMISSION_RADIUS, f"{env.robots[i].name} is held {dist[k]:.1f} m from its station"
            assert z.cap[i] == 0.0
            inside = ((target == s) & ((dist <= ADMISSION_RADIUS) | there)).sum()
            assert inside >= adm.limit, f"{env.robots[i].name} is held with {inside} inside"
        self.held_steps += len(held)
        self.held_robots.update(int(i) for i in held)


def test_robots_wait_outside_a_station_with_its_limit_inside(monkeypatch):
    """40 robots, at most 3 bound for a station near it: robots are held, only as the rules say,
    and every one is still delivered without a collision."""
    env = sumo_env.parallel_env(layout="paper", num_robots=40, seed=0, safety="shield", station_admission=3)
    watch = AdmissionWatch(env, monkeypatch)
    try:
        records = run_episode(env, TrackingController(), SEED)
    finally:
        env.close()
    assert watch.held_steps > 0 and len(watch.held_robots) > 10
    assert not records["collision"].any() and records["success"].mean() >= 0.9
    waited = records.set_index("robot")["admission_wait_time"]
    assert waited.sum() == pytest.approx(watch.held_steps * env.step_length)
    assert (waited > 0).sum() == len(watch.held_robots)


def test_without_admission_the_records_are_as_before():
    """The option off adds no column, so the episode records of every run without it are unchanged."""
    env = sumo_env.parallel_env(layout="tiny", num_robots=4, seed=0, safety="shield")
    try:
        records = run_episode(env, TrackingController(), SEED)
    finally:
        env.close()
    assert "admission_wait_time" not in records.columns
    assert env._zones.admission is None


@pytest.mark.parametrize("value, safety, words", [(-1, "shield", "whole number"), (True, "shield", "whole number"),
                                                   (2.5, "shield", "whole number"), (4, "none", "safety='shield'")])
def test_a_wrong_admission_is_refused_in_one_line(value, safety, words):
    with pytest.raises(ConfigError, match=words) as err:
        sumo_env.parallel_env(layout="tiny", num_robots=2, safety=safety, station_admission=value)
    assert "\n" not in str(err.value)


def test_bottlenecks_refuses_a_negative_admission(capsys):
    with pytest.raises(SystemExit) as exit_:
        bottlenecks(["--admission", "-2"])
    assert exit_.value.code == 2
    assert "--admission -2 must be at least 0" in capsys.readouterr().err


def test_a_held_robot_in_a_cycle_of_waits_is_seen_gridlocked():
    """Robot 0 is held back waiting for robot 1, who stands right behind it on its lane: a
    cycle the gridlock clocks count. Robot 2 is held back for robot 3, who drives: a queue."""
    n = 4
    edge, lane = np.array([0, 0, 1, 2]), np.zeros(n, dtype=np.int64)
    pos, speed = np.array([10.0, 8.0, 5.0, 5.0]), np.array([0.0, 0.0, 0.0, 1.0])
    none = -np.ones(n, dtype=np.int64)
    now, total, longest = np.zeros(n), np.zeros(n), np.zeros(n)
    held_back = np.array([1, -1, 3, -1])
    no_exits, no_lanes = -np.ones((3, 4), dtype=np.int64), -np.ones((3, 4, 1), dtype=np.int64)   # no junction asked
    for _ in range(3):
        _waits(edge, lane, pos, np.zeros(n, dtype=bool), speed, np.ones(n, dtype=bool), np.arange(n),
               np.zeros(n, dtype=bool), none[:0], none[:0], np.zeros(0, dtype=bool), -np.ones(3, dtype=np.int64),
               none, none, none, no_exits, no_lanes, False, 3, 1.0, 1.0, now, total, longest, 1.0, held_back)
    assert now.tolist() == [3.0, 3.0, 0.0, 0.0]
    without = np.zeros(n)
    _waits(edge, lane, pos, np.zeros(n, dtype=bool), speed, np.ones(n, dtype=bool), np.arange(n),
           np.zeros(n, dtype=bool), none[:0], none[:0], np.zeros(0, dtype=bool), -np.ones(3, dtype=np.int64),
           none, none, none, no_exits, no_lanes, False, 3, 1.0, 1.0, without, np.zeros(n), np.zeros(n), 1.0, none)
    assert without.tolist() == [0.0] * 4   # not held back, robot 0 waits for nobody
