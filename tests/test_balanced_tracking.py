"""Balanced tracking: tracking that takes the least full of equally short exits; and the
environment's feature_names, by which it finds the exits' traffic in the observation."""
import numpy as np
import pytest

from agents.controllers.episode import run_episode
from agents.controllers.rules import TIE, BalancedTrackingController, TrackingController
from sumo_env import OBS_FEATURES
from sumo_env.actions import decode, encode
from sumo_env.observation import EXIT_TRAFFIC_FEATURES, FAR, JUNCTION_WINDOW_FEATURES, LEG_AHEAD_FEATURES
from sumo_env.zones import ZONE_FEATURES


def test_feature_names_say_what_each_place_of_the_observation_holds(make_env):
    env = make_env(layout="paper", num_robots=8, seed=0, safety="shield", junction_windows=True, exit_traffic=True,
                   leg_ahead=True, occupancy_patch=3)
    assert env.feature_names == (tuple(OBS_FEATURES) + JUNCTION_WINDOW_FEATURES + ZONE_FEATURES
                                 + EXIT_TRAFFIC_FEATURES + LEG_AHEAD_FEATURES)
    obs, _ = env.reset(seed=1_500_800_002)
    at = {name: i for i, name in enumerate(env.feature_names)}
    vectors = np.stack([o["observation"] for o in obs.values()])
    assert vectors.shape[1] == len(env.feature_names) + 2 * 3 * 3   # the occupancy patch follows the features
    assert set(np.unique(vectors[:, at["junction_claim"]])) <= {-1.0, 0.0, 1.0}
    occupancy = vectors[:, [at[f"exit_{k}_occupancy"] for k in range(4)]]
    assert ((occupancy >= 0) & (occupancy <= FAR)).all() and (occupancy == FAR).any()   # FAR: no aisle there
    assert (vectors[:, at["loaded"]] == 0).all() and (vectors[:, at["leg_ahead_distance"]] > 0).all()
    plain = make_env(layout="tiny", num_robots=1, seed=0)
    assert plain.feature_names == tuple(OBS_FEATURES)
    assert plain.observation_space(plain.possible_agents[0])["observation"].shape == (len(OBS_FEATURES),)


def vector(env, detours, occupancy, standing):
    at = {name: i for i, name in enumerate(env.feature_names)}
    vec = np.zeros(len(env.feature_names), dtype=np.float32)
    for d, way in enumerate(("north", "east", "south", "west")):
        vec[at[f"route_detour_{way}"]] = detours[d]
        vec[at[f"exit_{d}_occupancy"]], vec[at[f"exit_{d}_standing"]] = occupancy[d], standing[d]
    return vec


def mask(route_ok):
    m = np.zeros(48, dtype=np.int8)
    for speed in range(4):
        for lane in range(3):
            for route, ok in enumerate(route_ok):
                m[encode(speed, lane, route)] = ok
    return m


def test_of_equally_short_exits_the_least_full_is_taken(make_env):
    env = make_env(layout="tiny", num_robots=1, seed=0, safety="shield", exit_traffic=True)
    balanced, tracking = BalancedTrackingController(env), TrackingController()
    cases = {   # (detours in aisle lengths, occupancy, standing, route_ok) -> the way balanced takes
        # north and east equally short: east is emptier, tracking takes north all the same
        "tie": (([0, 0, 2, FAR], [0.5, 0.1, 0, FAR], [0, 0, 0, FAR], [1, 1, 1, 0]), 1),
        # within TIE of the shortest counts as equally short; standing robots count extra
        "near tie": (([TIE, 0, 2, FAR], [0.3, 0.2, 0, FAR], [0, 1, 0, FAR], [1, 1, 1, 0]), 0),
        # a longer way is never taken for being empty
        "detour": (([0, 2, FAR, FAR], [0.9, 0, FAR, FAR], [1, 0, FAR, FAR], [1, 1, 0, 0]), 0),
        # equally full: the shorter way, then the lower slot
        "full tie": (([0.2, 0, 0, FAR], [0.4, 0.4, 0.4, FAR], [0, 0, 0, FAR], [1, 1, 1, 0]), 1),
        # an exit without an aisle is never taken, however empty it looks
        "no aisle": (([0, 0, FAR, FAR], [0.6, 0, 0.7, FAR], [0, 0, 0, FAR], [1, 0, 1, 0]), 0),
    }
    for name, ((detours, occupancy, standing, route_ok), way) in cases.items():
        obs = {"A": {"observation": vector(env, detours, occupancy, standing), "action_mask": mask(route_ok)}}
        speed, lane, route = decode(balanced.act(obs)["A"])
        assert (int(speed), int(lane), int(route)) == (0, 0, way), name   # full speed, keep lane, that way
    tie = cases["tie"][0]
    obs = {"A": {"observation": vector(env, *tie[:3]), "action_mask": mask(tie[3])}}
    assert decode(tracking.act(obs)["A"])[2] == 0


def test_it_needs_the_exits_traffic_by_compass_way(make_env):
    for options, says in (({}, "with exit_traffic=True "), ({"exit_traffic": True, "route_actions": "ranked"},
                                                            "with route_actions='compass' "),
                          ({"route_actions": "ranked"}, "with exit_traffic=True and route_actions='compass' ")):
        env = make_env(layout="tiny", num_robots=1, seed=0, safety="shield", **options)
        with pytest.raises(ValueError, match=says + r"\(BalancedTrackingController.env_options gives them\)"):
            BalancedTrackingController(env)
    BalancedTrackingController(make_env(layout="tiny", num_robots=1, seed=0, safety="shield",
                                        **BalancedTrackingController.env_options))


def test_balanced_tracking_spreads_a_fleet_without_a_collision(make_env):
    """40 robots on paper under the shield: every robot delivered, none collided, and at
    junctions with equally short exits it did not go the way tracking goes every time."""
    env = make_env(layout="paper", num_robots=40, seed=0, safety="shield", exit_traffic=True)
    balanced, tracking = BalancedTrackingController(env), TrackingController()
    differ = []

    def count(observations, actions, *_):
        theirs = tracking.act(observations)
        differ.append(sum(decode(actions[a])[2] != decode(theirs[a])[2] for a in actions))

    records = run_episode(env, balanced, 1_500_800_003, on_step=count)
    assert (records["success"] == 1.0).all() and records["collision"].sum() == 0
    assert records["controller"].unique().tolist() == ["tracking-balanced"]
    assert sum(differ) > 0
