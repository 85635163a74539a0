"""Ranked route actions (route_actions="ranked"): the route action is an exit's rank by the
way on to the target, so rank 0 keeps a robot on its shortest way on any floor."""
import numpy as np
import pytest

from agents.training.config import make_config
from agents.training.evaluation import rule_env
from sumo_env import OBS_FEATURES
from sumo_env.actions import ACTION_LAYOUTS, balanced_exits, encode, ranked_exits

DETOURS = [OBS_FEATURES.index(f"route_detour_{d}") for d in ("north", "east", "south", "west")]
NORTH, EAST, SOUTH, WEST = range(4)


def test_exits_rank_by_their_way_then_straight_right_left_back():
    inf = np.inf
    through = np.array([[50.0, 30.0, inf, 30.0],    # heading north: east and west tie, east is right
                        [40.0, 40.0, 40.0, 40.0],   # heading east: straight, right (south), left, back
                        [10.0, inf, 99.0, 5.0]])    # west has no aisle; east is cut off by obstacles
    exists = np.array([[True, True, False, True], [True] * 4, [True, True, True, False]])
    heading = np.array([NORTH, EAST, SOUTH])
    order = ranked_exits(through, exists, heading)
    assert order[0].tolist() == [EAST, WEST, NORTH, SOUTH]
    assert order[1].tolist() == [EAST, SOUTH, NORTH, WEST]
    assert order[2].tolist() == [NORTH, SOUTH, EAST, WEST]
    # ways equal to the centimetre tie, whatever float rounding gave them
    near = ranked_exits(np.array([[30.0 + 1e-9, 30.0, inf, inf]]), np.array([[True, True, False, False]]),
                        np.array([EAST]))
    assert near[0].tolist() == [EAST, NORTH, SOUTH, WEST]


def test_rank_zero_takes_the_shortest_way_and_the_mask_counts_the_exits(make_env):
    env = make_env(layout="paper", num_robots=8, seed=0, route_actions="ranked", safety="shield")
    obs, _ = env.reset(seed=1_500_700_000)
    steps = 0
    while env.agents:
        order = env._observer.route_order
        for agent, o in obs.items():
            i = env.agent_index[agent]
            mask = o["action_mask"].reshape(4, 3, 4)[0, 0]
            compass = env.floor.out[env._state["edge"][i]] >= 0
            assert mask.tolist() == sorted(compass.tolist(), reverse=True)  # ranks 0..k-1 for k exits
            detour = o["observation"][DETOURS]
            best = order[i, 0]
            assert compass[best] and detour[best] <= detour[compass].min() + 1e-6  # ties within float rounding
        obs, _, _, _, _ = env.step({a: encode(0, 0, 0) for a in env.agents})
        steps += 1
    # always accelerating on the shortest way, under the shield, delivers every task
    records = env.episode_records()
    assert steps > 100 and all(r["outcome"] == "delivered" for r in records)


def test_ranked_and_compass_layouts_differ_and_rules_keep_compass_actions():
    assert ACTION_LAYOUTS["ranked"] != ACTION_LAYOUTS["compass"]
    cfg = make_config({"route_actions": "ranked", "robots": 2, "layout": "tiny"})
    env = rule_env(cfg, "shield")
    try:
        assert env.route_actions == "compass"
    finally:
        env.close()


def test_a_wrong_route_actions_value_is_named(make_env):
    from sumo_env import ConfigError
    with pytest.raises(ConfigError, match="route_actions='by-angle' is unknown"):
        make_env(layout="tiny", num_robots=1, route_actions="by-angle")


def test_a_checkpoint_is_read_with_the_route_actions_it_was_trained_on(tmp_path):
    import torch

    from agents.training import checkpoint
    payload = torch.load("agents/pretrained/ddqn-paper.pt", map_location="cpu", weights_only=False)
    payload["config"] = {**payload["config"], "route_actions": "ranked",   # (the rule reads compass routes only)
                         "explore_teacher": "random", "teacher_margin": 0.0}
    torch.save(payload, tmp_path / "mislabelled.pt")  # compass actions, a ranked config
    with pytest.raises(checkpoint.CheckpointError, match="ranked-by-way"):
        checkpoint.load(tmp_path / "mislabelled.pt")
    payload["action_layout"] = ACTION_LAYOUTS["ranked"]
    torch.save(payload, tmp_path / "ranked.pt")
    assert checkpoint.load(tmp_path / "ranked.pt")["config"]["route_actions"] == "ranked"
    from agents.training.evaluation import load_policy
    _, cfg, _ = load_policy(tmp_path / "ranked.pt")
    assert cfg.route_actions == "ranked"


def test_shortest_route_actions_see_what_ranked_ones_see_but_keep_to_the_shortest_way(make_env):
    """route_actions="shortest": the same observations as "ranked" (and the same action
    layout, so a ranked policy runs in it), only rank 0 allowed, and a robot that asks for
    another rank all the same drives its shortest way: no detours, where the same requests
    with ranked actions make some."""
    assert ACTION_LAYOUTS["shortest"] == ACTION_LAYOUTS["ranked"]
    def episode(route_actions):
        env = make_env(layout="paper", num_robots=6, route_actions=route_actions, safety="shield", exit_traffic=True)
        obs, _ = env.reset(seed=1_500_700_001)
        seen = []
        while env.agents:
            seen.append({a: (o["observation"].copy(), o["action_mask"].copy()) for a, o in obs.items()})
            obs, _, _, _, _ = env.step({a: encode(0, 0, 1 if a in ("A", "B") else 0) for a in env.agents})
            obs = {a: obs[a] for a in env.agents}
        records = env.episode_records()
        env.close()
        return seen, {r["robot"]: r["detours"] for r in records}
    shortest, shortest_detours = episode("shortest")
    ranked, ranked_detours = episode("ranked")
    assert sum(ranked_detours.values()) > 0 and sum(shortest_detours.values()) == 0
    # they start from the same observations; only the route part of the mask differs
    first = shortest[0]
    for agent, (observation, mask) in first.items():
        ranked_observation, ranked_mask = ranked[0][agent]
        assert np.array_equal(observation, ranked_observation)
        by_route = mask.reshape(4, 3, 4)
        assert not by_route[..., 1:].any() and np.array_equal(by_route[..., 0], ranked_mask.reshape(4, 3, 4)[..., 0])
    for step in shortest:
        for observation, mask in step.values():
            assert not mask.reshape(4, 3, 4)[..., 1:].any()


def test_balanced_ranks_put_the_least_full_of_equally_short_ways_first():
    inf = np.inf
    tie = 14.0   # m: half a 28-m aisle
    through = np.array([[50.0, 30.0, inf, 36.0],    # heading north: west is within the tie of east
                        [40.0, 40.0, 40.0, 40.0],   # heading east: all equal, loads decide
                        [30.0, 30.0, 100.0, 5.0],   # west has no aisle; south is no way within the tie
                        [30.0, 30.0, 30.0, inf]])   # equal loads: ranked's order (way, then straight first)
    exists = np.array([[True, True, False, True], [True] * 4, [True, True, True, False], [True] * 4])
    heading = np.array([NORTH, EAST, SOUTH, NORTH])
    load = np.array([[0.0, 0.8, 6.0, 0.1],
                     [0.5, 0.0, 1.2, 0.5],
                     [0.9, 0.2, 0.0, 6.0],
                     [0.0, 0.0, 0.0, 0.0]])
    order = balanced_exits(through, exists, heading, load, tie)
    assert order[0].tolist() == [WEST, EAST, NORTH, SOUTH]   # west (0.1) before east (0.8), then by way
    assert order[1].tolist() == [EAST, NORTH, WEST, SOUTH]   # east 0.0; north (left) before west (back), both 0.5
    assert order[2].tolist() == [EAST, NORTH, SOUTH, WEST]   # the empty south is 70 m longer: not a tie
    assert order[3].tolist() == ranked_exits(through, exists, heading)[3].tolist()


def test_balanced_rank_zero_spreads_a_fleet_and_delivers_under_the_shield(make_env):
    """Every robot on rank 0: with balanced ranks the robots of a 40-robot episode take other
    exits than with ranked ones somewhere, never a way longer than the tie, and all deliver
    without a collision; a ranked policy's checkpoint runs with either ranking."""
    assert ACTION_LAYOUTS["balanced"] == ACTION_LAYOUTS["ranked"]
    taken = {}
    for route_actions in ("ranked", "balanced"):
        env = make_env(layout="paper", num_robots=40, seed=0, route_actions=route_actions, safety="shield")
        obs, _ = env.reset(seed=1_500_700_002)
        turns = []
        while env.agents:
            order = env._observer.route_order
            for agent, o in obs.items():
                i = env.agent_index[agent]
                detour = o["observation"][DETOURS]
                compass = env.floor.out[env._state["edge"][i]] >= 0
                if compass.any() and np.isfinite(detour[compass]).any():
                    assert detour[order[i, 0]] <= detour[compass].min() + 0.5 + 1e-6
                turns.append(int(order[i, 0]))
            obs, _, _, _, _ = env.step({a: encode(0, 0, 0) for a in env.agents})
            obs = {a: obs[a] for a in env.agents}
        records = env.episode_records()
        assert all(r["outcome"] == "delivered" for r in records) and not any(r["collision"] for r in records)
        taken[route_actions] = turns
    assert taken["ranked"] != taken["balanced"]


def test_shortest_balanced_keeps_every_robot_on_balanced_rank_zero(make_env):
    """route_actions="shortest-balanced": balanced ranks' observations, only rank 0 allowed,
    and any route asked for means rank 0: robots that ask for ranks 1 to 3 drive the same
    episode, record for record, as robots that keep to rank 0 with balanced ranks (balanced
    tracking's ways), which is not the shortest-ways episode."""
    assert ACTION_LAYOUTS["shortest-balanced"] == ACTION_LAYOUTS["balanced"]

    def episode(route_actions, route):
        env = make_env(layout="paper", num_robots=40, route_actions=route_actions, safety="shield", exit_traffic=True)
        obs, _ = env.reset(seed=1_500_700_002)
        first = {a: (o["observation"].copy(), o["action_mask"].copy()) for a, o in obs.items()}
        masks = []
        while env.agents:
            masks += [o["action_mask"].reshape(4, 3, 4) for o in obs.values()]
            obs, _, _, _, _ = env.step({a: encode(0, 0, route(i)) for i, a in enumerate(env.agents)})
            obs = {a: obs[a] for a in env.agents}
        records = env.episode_records()
        return first, masks, records

    first, masks, records = episode("shortest-balanced", lambda i: 1 + i % 3)
    balanced_first, _, balanced_records = episode("balanced", lambda i: 0)
    _, _, shortest_records = episode("shortest", lambda i: 0)
    assert records == balanced_records and records != shortest_records
    assert all(r["outcome"] == "delivered" for r in records)
    assert not any(m[..., 1:].any() for m in masks)
    for agent, (observation, mask) in first.items():
        assert np.array_equal(observation, balanced_first[agent][0])
        assert np.array_equal(mask.reshape(4, 3, 4)[..., 0], balanced_first[agent][1].reshape(4, 3, 4)[..., 0])
