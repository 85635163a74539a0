"""Lifelong operation: a seeded stream of orders, the next order at once on delivery,
parking when none waits, a fixed shift length, and the shift's figures."""
import math

import numpy as np
import pandas as pd
import pytest

from agents.controllers.rules import TrackingController
from analysis.metrics import lifelong_summary
from sumo_env.tasks import task_stream


def run_shift(env, seed):
    controller = TrackingController()
    obs, _ = env.reset(seed=seed)
    steps = 0
    while env.agents:
        obs, *_ = env.step(controller.act(obs))
        steps += 1
    return steps, pd.DataFrame(env.episode_records()), pd.DataFrame(env.task_records())


def test_busy_shift_hands_out_the_next_order_at_once(make_env):
    env = make_env(layout="tiny", num_robots=2, safety="shield", lifelong=True, arrival_rate=400.0, max_time=400)
    steps, robots, tasks = run_shift(env, seed=5)
    assert steps == 400                                  # the shift runs its fixed time
    assert (robots["outcome"] == "truncated").all()      # nobody leaves the floor
    assert robots["deliveries"].sum() >= 6 and (robots["deliveries"] >= 2).all()
    done = tasks[tasks["delivered"].notna()]
    assert (done["assigned"] >= done["arrival"]).all()
    assert (done["picked_up"] > done["assigned"]).all() and (done["delivered"] > done["picked_up"]).all()
    # with orders queued, a robot takes its next order in the step it delivers
    for robot, mine in done.sort_values("delivered").groupby("robot"):
        following = tasks[(tasks["robot"] == robot) & (tasks["assigned"] > 0)].sort_values("assigned")
        delivered_at = set(mine["delivered"])
        queued = following[following["arrival"] < following["assigned"]]
        assert set(queued["assigned"]) <= delivered_at
    assert (robots["waiting_time"] == 0).all()


def test_quiet_shift_parks_robots_and_calls_them_back(make_env):
    env = make_env(layout="tiny", num_robots=2, safety="shield", lifelong=True, arrival_rate=20.0, max_time=900)
    steps, robots, tasks = run_shift(env, seed=2)
    assert steps == 900
    assert (robots["waiting_time"] > 0).all()            # parked between orders
    later = tasks[tasks["arrival"] > 0]
    assert len(later) >= 2
    served = later[later["delivered"].notna()]
    assert len(served) >= 2                               # parked robots were called back and delivered
    # an order that arrives while a robot is parked is given out in the step it arrives
    assert (served["assigned"] - served["arrival"] < 1.0 + 1e-9).any()
    assert robots["collision"].sum() == 0 and not robots["stranded"].any()


def test_saturated_demand_gives_a_new_order_at_every_delivery(make_env):
    env = make_env(layout="tiny", num_robots=2, safety="shield", lifelong=True, demand="saturated", max_time=500)
    steps, robots, tasks = run_shift(env, seed=5)
    assert steps == 500
    done = tasks[tasks["delivered"].notna()]
    assert len(done) >= 4
    # every delivery brings a new order that arrives and is assigned, to that robot, the same step
    for row in done.itertuples():
        nxt = tasks[(tasks["arrival"] == row.delivered) & (tasks["robot"] == row.robot)]
        assert len(nxt) == 1 and float(nxt["assigned"].iloc[0]) == row.delivered
    assert (robots["waiting_time"] == 0).all()           # never parked: an order always waits
    assert lifelong_summary(robots, tasks, 500.0)["queue_time"] == 0.0
    # the same seed sets up the same episode as the stream, so the first orders are the same
    stream = make_env(layout="tiny", num_robots=2, safety="shield", lifelong=True, max_time=50)
    _, _, first = run_shift(stream, seed=5)
    assert first.loc[:1, ["pickup", "dropoff", "robot"]].equals(tasks.loc[:1, ["pickup", "dropoff", "robot"]])


def test_order_stream_is_seeded_and_has_its_rate():
    a = task_stream(np.random.default_rng(1), 120.0, 36000.0, ["K1", "K2"], ["M1"])
    b = task_stream(np.random.default_rng(1), 120.0, 36000.0, ["K1", "K2"], ["M1"])
    assert a == b
    assert abs(len(a) - 1200) < 4 * math.sqrt(1200)       # Poisson: 1200 expected in 10 h
    times = [t for t, _ in a]
    assert times == sorted(times) and 0 < times[0] and times[-1] < 36000
    assert {t.pickup for _, t in a} == {"K1", "K2"}


def test_same_seed_same_shift(make_env):
    env = make_env(layout="tiny", num_robots=2, safety="shield", lifelong=True, arrival_rate=100.0, max_time=200)
    first = run_shift(env, seed=9)[2]
    second = run_shift(env, seed=9)[2]
    pd.testing.assert_frame_equal(first, second)


def test_lifelong_summary_by_hand():
    robots = pd.DataFrame({"idle_time": [2.0, 4.0], "waiting_time": [10.0, 0.0], "collision": [False, True],
                           "stranded": [False, True]})
    tasks = pd.DataFrame({"arrival": [0.0, 0.0, 100.0, 500.0], "assigned": [0.0, 0.0, 160.0, np.nan],
                          "delivered": [150.0, 300.0, 400.0, np.nan], "deadline": [200.0, 250.0, 500.0, np.nan]})
    s = lifelong_summary(robots, tasks, duration_s=1800.0)
    assert s["delivered"] == 3 and s["throughput_per_h"] == pytest.approx(6.0)
    assert s["task_time"] == pytest.approx((150 + 300 + 240) / 3)
    assert s["queue_time"] == pytest.approx((0 + 0 + 60 + 1300) / 4)
    assert s["late"] == 1 and s["collisions"] == 1 and s["stranded"] == 1
    assert s["idle_time"] == 3.0 and s["waiting_time"] == 5.0


@pytest.mark.parametrize("kwargs, needle", [
    ({"lifelong": "yes"}, "lifelong="),
    ({"lifelong": True, "arrival_rate": 0}, "arrival_rate="),
    ({"lifelong": True, "max_time": -5}, "max_time="),
    ({"lifelong": True, "demand": "full"}, "demand="),
    ({"demand": "saturated"}, "lifelong=True"),
    ({"lifelong": True, "demand": "saturated", "arrival_rate": 50.0}, "arrival_rate="),
])
def test_bad_lifelong_options_are_named(make_env, kwargs, needle):
    from sumo_env import ConfigError
    with pytest.raises(ConfigError, match=needle):
        make_env(layout="tiny", num_robots=2, **kwargs)
