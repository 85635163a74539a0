"""Detours in the robot records: junctions a robot left by an exit whose way on to its
target is longer than the shortest exit's, and the metres that added."""
import numpy as np
import pandas as pd
import pytest

from sumo_env.actions import encode


def test_detours_are_the_longer_exits_sumo_saw_robots_take(make_env):
    """Six robots with ranked route actions: A and B ask for the second-best exit wherever
    they may, the others for the best. Recounted from the roads SUMO reports for each robot, every
    aisle change by an exit longer than the shortest one is a detour of the same metres."""
    env = make_env(layout="paper", num_robots=6, safety="shield", route_actions="ranked")
    obs, _ = env.reset(seed=1_500_800_002)
    sumo, fl, routes, fleet = env._sumo, env.floor, env.routes, env.fleet
    last = {a: None for a in env.possible_agents}
    detours = {a: 0 for a in env.possible_agents}
    metres = {a: 0.0 for a in env.possible_agents}
    while env.agents:
        actions = {}
        for a in env.agents:
            second = encode(0, 0, 1)
            actions[a] = second if a in ("A", "B") and obs[a]["action_mask"][second] else encode(0, 0, 0)
        obs, _, _, _, _ = env.step(actions)
        for a in env.agents:
            road = sumo.vehicle.getRoadID(a)
            if road.startswith(":") or road not in fl.index:
                continue
            b = fl.index[road]
            came_from, last[a] = last[a], b
            if came_from is None or came_from == b:
                continue
            target = fleet.target_index(fleet.robots[env.agent_index[a]])
            ways = [fl.via[came_from, d] + routes.cost[target, f] if f >= 0 and not routes.is_blocked[f] else np.inf
                    for d, f in enumerate(fl.out[came_from])]
            taken = ways[list(fl.out[came_from]).index(b)]
            if taken - min(ways) > 0.01:
                detours[a] += 1
                metres[a] += taken - min(ways)
    records = pd.DataFrame(env.episode_records()).set_index("robot")
    assert records["detours"].to_dict() == detours
    assert records["detour_distance"].to_dict() == pytest.approx(metres, abs=1e-6)
    assert records.loc[["A", "B"], "detours"].min() > 0
    assert (records.drop(index=["A", "B"])["detours"] == 0).all()
