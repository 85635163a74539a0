"""fleet_density=True: one more observation feature, how full the floor is, so that one Q
trained over many fleet sizes can tell them apart."""
import numpy as np
import pytest

from agents.controllers.rules import TrackingController
from sumo_env import ConfigError
from sumo_env.observation import DENSITY_LANE_M


def test_it_follows_every_other_feature_and_leaves_them_unchanged(make_env):
    plain = make_env(layout="paper", num_robots=20, seed=0, junction_windows=True)
    env = make_env(layout="paper", num_robots=20, seed=0, junction_windows=True, fleet_density=True)
    assert env.feature_names == plain.feature_names + ("fleet_density",)
    obs, _ = env.reset(seed=3)
    plain_obs, _ = plain.reset(seed=3)
    for a in obs:
        np.testing.assert_array_equal(obs[a]["observation"][:-1], plain_obs[a]["observation"])


def test_it_is_the_robots_on_the_floor_per_100_m_of_lane(make_env):
    """The same for every robot of a step (those whose task ended in it too), and it falls
    as robots deliver and leave the floor."""
    env = make_env(layout="paper", num_robots=40, seed=0, fleet_density=True)
    fl = env.floor
    lane_units = float(np.sum(fl.lanes * fl.length)) / DENSITY_LANE_M
    controller, seen = TrackingController(), []
    observations, _ = env.reset(seed=11)
    while env.agents:
        values = {float(o["observation"][-1]) for o in observations.values()}
        assert len(values) == 1
        seen.append(values.pop())
        assert seen[-1] == pytest.approx(len(env.agents) / lane_units, rel=1e-6)
        observations, *_ = env.step(controller.act({a: observations[a] for a in env.agents}))
    assert seen[0] == pytest.approx(40 / lane_units, rel=1e-6) and min(seen) < seen[0]


def test_a_wrong_value_is_named(make_env):
    with pytest.raises(ConfigError, match="fleet_density='yes' must be true or false"):
        make_env(layout="tiny", num_robots=1, fleet_density="yes")
