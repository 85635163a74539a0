"""Exit traffic (exit_traffic=True): eight observation features that say how full each aisle
leaving the coming junction is, so that a route action can spread a crowd."""
import numpy as np
import pytest

from sumo_env import OBS_SIZE, ConfigError
from sumo_env.actions import encode
from sumo_env.observation import EXIT_TRAFFIC_FEATURES, FAR, exit_traffic

ZONE = 2   # the shield's two zone features come before the exit traffic


def test_exit_traffic_of_hand_made_aisles():
    # aisle 0 leads to 1 (slot 0) and 2 (slot 1); aisle 1 leads to 0 (slot 2); aisle 2 to nothing
    out = np.array([[1, 2, -1, -1], [-1, -1, 0, -1], [-1, -1, -1, -1]])
    lanes, length = np.array([1, 2, 1]), np.array([10.0, 10.0, 4.0])
    # on aisle 1: three robots, one standing; on aisle 2: one standing; aisle 0 empty
    on_edge = np.array([1, 1, 1, 2])
    speed = np.array([1.0, 0.05, 0.8, 0.0])
    occupancy, standing = exit_traffic(np.array([0, 1, 2]), out, on_edge, speed, lanes, length, 2.0)
    assert occupancy[0].tolist() == [3 / 10, 1 / 2, FAR, FAR]   # 2 lanes x 10 m / 2 m hold 10; 4 m / 2 m hold 2
    assert standing[0].tolist() == [1 / 3, 1.0, FAR, FAR]
    assert occupancy[1].tolist() == [FAR, FAR, 0.0, FAR] and standing[1].tolist() == [FAR, FAR, 0.0, FAR]
    assert (occupancy[2] == FAR).all() and (standing[2] == FAR).all()


def test_exit_traffic_counts_what_sumo_counts(make_env):
    """60 robots driving their shortest ways under the shield, route actions by rank: each
    robot's features, put back in compass order, are the robots SUMO has on each exit aisle
    over what the aisle holds, and the share of them slower than 0.1 m/s."""
    env = make_env(layout="paper", num_robots=60, safety="shield", exit_traffic=True, route_actions="ranked")
    obs, _ = env.reset(seed=1_500_800_001)
    assert len(next(iter(obs.values()))["observation"]) == OBS_SIZE + ZONE + len(EXIT_TRAFFIC_FEATURES)
    sumo, fl, rb = env._sumo, env.floor, env.layout.robot
    fleet = set(env.possible_agents)
    holds = np.maximum(fl.lanes * fl.length / (rb.length + rb.min_gap), 1.0)
    checked = busy = 0
    for step in range(90):
        if step % 10 == 9:
            for a, o in obs.items():
                road = sumo.vehicle.getRoadID(a)
                if road.startswith(":") or road not in fl.index:
                    continue
                e = fl.index[road]
                ranks = env._observer.route_order[env.agent_index[a]]
                got = o["observation"][OBS_SIZE + ZONE:]
                occupancy, standing = np.full(4, FAR), np.full(4, FAR)
                occupancy[ranks], standing[ranks] = got[:4], got[4:]   # rank k is slot ranks[k]
                for d in range(4):
                    f = fl.out[e, d]
                    if f < 0:
                        assert occupancy[d] == FAR and standing[d] == FAR
                        continue
                    robots = [v for v in sumo.edge.getLastStepVehicleIDs(fl.edge_ids[f]) if v in fleet]
                    still = sum(sumo.vehicle.getSpeed(v) < 0.1 for v in robots)
                    assert occupancy[d] == pytest.approx(len(robots) / holds[f], abs=1e-6)
                    assert standing[d] == pytest.approx(still / len(robots) if robots else 0.0, abs=1e-6)
                    checked += 1
                    busy += len(robots) > 0
        obs, _, _, _, _ = env.step({a: encode(0, 0, 0) for a in env.agents})
        obs = {a: obs[a] for a in env.agents}
    assert checked > 500 and busy > 50   # the case is tested on full aisles, not only empty ones


def test_a_wrong_exit_traffic_value_is_named(make_env):
    with pytest.raises(ConfigError, match="exit_traffic='yes' must be true or false"):
        make_env(layout="tiny", num_robots=1, exit_traffic="yes")


def test_a_policy_trained_without_exit_traffic_is_refused_with_the_options_to_use(tmp_path, capsys):
    from agents import train
    out = tmp_path / "run"
    code = train.main(["--layout", "tiny", "--robots", "1", "--quiet", "--episodes", "1", "--out", str(out),
                       "--set", "init_policy=agents/pretrained/ddqn-paper.pt", "--set", "exit_traffic=true"])
    err = capsys.readouterr().err.strip()
    assert code == 2 and len(err.splitlines()) == 1 and not out.exists()
    assert "expects observations of 59 values but this environment gives 58" in err
    assert "(safety=none, occupancy_patch=0, junction_windows=true, exit_traffic=false, leg_ahead=false, lane_ahead=true, exit_room=true, junction_tie=true, fleet_density=false)" in err


def test_the_shield_recipe_trains_on_exit_traffic_and_balanced_short_ways_under_the_shields_rules():
    from agents.training.config import make_config, make_env, read_config_file
    from sumo_env.env import SHIELD_DEFAULTS
    cfg = make_config(read_config_file("agents/configs/ddqn-shield.yaml"))
    assert (cfg.safety, cfg.route_actions, cfg.exit_traffic, cfg.robots) == ("shield", "shortest-balanced", True, 40)
    assert {k: getattr(cfg, k) for k in SHIELD_DEFAULTS} == SHIELD_DEFAULTS
    env = make_env(cfg)
    try:
        assert env.observation_space(env.possible_agents[0])["observation"].shape == (OBS_SIZE + ZONE + 8,)
    finally:
        env.close()


def test_exit_traffic_leaves_out_robots_parked_for_want_of_an_order(make_env):
    """In a thin stream of orders robots park beside their aisle until called; SUMO's
    parking stop takes them off the lane, and the exit traffic counts what SUMO has on each
    exit's lanes, so a parked robot is not traffic (nor standing traffic)."""
    # the case as it was built, with the shield's rules off: they change where robots stand,
    # not what the exit traffic counts
    env = make_env(layout="tiny", num_robots=4, safety="shield", exit_traffic=True, route_actions="ranked",
                   lifelong=True, demand="stream", arrival_rate=1.0, max_time=400, zone_order="arrival",
                   station_lanes=False, exit_first=False)
    obs, _ = env.reset(seed=1_500_800_003)
    sumo, fl, rb = env._sumo, env.floor, env.layout.robot
    holds = np.maximum(fl.lanes * fl.length / (rb.length + rb.min_gap), 1.0)
    parked_beside_an_exit = 0
    for step in range(300):
        obs, _, _, _, _ = env.step({a: encode(0, 0, 0) for a in env.agents})
        obs = {a: obs[a] for a in env.agents}
        parked = {a for a in env.agents if sumo.vehicle.isStoppedParking(a)}
        waiting = env.fleet.phases(np.arange(env.num_robots))["waiting"]
        if waiting.sum() != len(parked):   # a robot pulling up to its parking place: still on the lane
            continue
        for a, o in obs.items():
            road = sumo.vehicle.getRoadID(a)
            if road.startswith(":") or road not in fl.index or a in parked:
                continue
            e = fl.index[road]
            ranks = env._observer.route_order[env.agent_index[a]]
            got = o["observation"][OBS_SIZE + ZONE:]
            occupancy = np.full(4, FAR)
            occupancy[ranks] = got[:4]
            for d in range(4):
                f = fl.out[e, d]
                if f < 0:
                    continue
                on_lanes = [v for v in sumo.edge.getLastStepVehicleIDs(fl.edge_ids[f]) if v in env.agent_index]
                assert occupancy[d] == pytest.approx(len(on_lanes) / holds[f], abs=1e-6)
                parked_beside_an_exit += sum(sumo.vehicle.getRoadID(p) == fl.edge_ids[f] for p in parked)
    assert parked_beside_an_exit > 20   # the case arose: parked robots stood on exits that were checked
