"""More than one simulation per process: the first environment runs on libsumo, any further
one on TraCI under a label of its own, with the same episodes for the same seed."""
from pettingzoo.test import parallel_api_test, parallel_seed_test

import sumo_env
from agents.controllers.episode import run_episode
from agents.controllers.rules import TrackingController


def test_a_second_environment_runs_through_traci_with_the_same_records(make_env):
    first = make_env(layout="paper", num_robots=12, seed=0, safety="shield")
    second = make_env(layout="paper", num_robots=12, seed=0, safety="shield")
    a = run_episode(first, TrackingController(), 2_000_000_007)
    b = run_episode(second, TrackingController(), 2_000_000_007)
    assert first._sumo.__name__ == "libsumo" and type(second._sumo).__name__ == "Connection"
    assert a.to_csv(index=False) == b.to_csv(index=False)


def test_traci_can_be_asked_for_and_libsumo_refuses_a_second_holder(make_env):
    traci_env = make_env(layout="tiny", num_robots=2, seed=0, backend="traci")
    traci_env.reset(seed=1)
    assert type(traci_env._sumo).__name__ == "Connection"
    holder = make_env(layout="tiny", num_robots=2, seed=0, backend="libsumo")
    holder.reset(seed=1)
    other = make_env(layout="tiny", num_robots=2, seed=0, backend="libsumo")
    try:
        other.reset(seed=1)
        raise AssertionError("a second libsumo simulation started")
    except RuntimeError as exc:
        assert "backend='auto' or 'traci'" in str(exc)


def test_pettingzoo_parallel_seed_test_builds_two_environments():
    parallel_seed_test(lambda: sumo_env.parallel_env(layout="tiny", num_robots=2))


def test_parallel_api_through_traci(make_env):
    parallel_api_test(make_env(layout="tiny", num_robots=2, seed=0, backend="traci"), num_cycles=200)
