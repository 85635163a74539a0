"""Who goes first on a tie at a junction (junction_tie=True): the fixed convention the
yielding rule keeps, given to a robot as a feature of its own."""
import numpy as np
import pandas as pd
import pytest

from sumo_env.observation import TIE_GAP, junction_tie


def test_the_convention_on_hand_made_ties():
    # columns per robot: clear_wait, eta_gap, foe_distance, heading_east, heading_north, foe_side
    rows = np.array([
        [0.6, 0.0, 0.05, 1.0, 0.0, 1.0],      # across, driving east: goes
        [0.6, 0.0, 0.05, 0.0, 1.0, -1.0],     # across, driving north: yields to the east-west one
        [0.6, 0.0, 0.05, 0.0, 1.0, 0.0],      # head on, driving north: goes
        [0.6, 0.0, 0.05, 0.0, -1.0, 0.0],     # head on, driving south: yields
        [0.6, 0.0, 0.05, -1.0, 0.0, 0.0],     # head on, driving west: yields
        [0.6, 0.0, 0.05, 1.0, 0.0, 0.0],      # head on, driving east: goes
        [0.6, 2 * TIE_GAP, 0.05, 1.0, 0.0, 1.0],   # one arrives first: no tie
        [0.6, 0.0, 0.0, 1.0, 0.0, 1.0],       # the foe is on the junction already: no tie
        [0.0, 0.0, 0.05, 0.0, 1.0, -1.0],     # nobody holds the junction for it: no tie
    ])
    assert junction_tie(*rows.T).tolist() == [1, -1, 1, -1, -1, 1, 0, 0, 0]


def test_the_feature_is_appended_and_the_rule_drives_as_without_it(make_env):
    """The feature follows every other, the others unchanged, and says at every step what the
    yielding rule decides its ties by; the rule's episodes are the same with it and without."""
    from agents.controllers.episode import run_episode
    from agents.controllers.rules import YieldingController
    from agents.controllers.policy import stack
    options = dict(layout="paper", num_robots=40, seed=0, junction_windows=True, lane_ahead=True, exit_room=True)
    plain, env = make_env(**options), make_env(**options, junction_tie=True)
    assert env.feature_names == plain.feature_names + ("junction_tie",)
    seen = {1: 0, -1: 0}

    def check(observations, *_):
        obs = stack(observations, list(observations), "observation")
        f = {name: obs[:, i].astype(np.float64) for i, name in enumerate(env.feature_names)}
        tie = junction_tie(f["junction_clear_wait"], f["junction_foe_eta_gap"], f["junction_foe_distance"],
                           f["heading_east"], f["heading_north"], f["junction_foe_side"])
        np.testing.assert_array_equal(f["junction_tie"], tie)
        for k in seen:
            seen[k] += int((tie == k).sum())

    with_tie = run_episode(env, YieldingController(env), 1_500_500_030, on_step=check)
    without = run_episode(plain, YieldingController(plain), 1_500_500_030)
    pd.testing.assert_frame_equal(with_tie, without)
    assert seen[1] > 0 and seen[-1] > 0   # 40 robots meet at junctions at the same moment


def test_junction_tie_needs_the_windows_and_a_truth_value(make_env):
    from sumo_env import ConfigError
    with pytest.raises(ConfigError, match="junction_tie=true reads the junction's windows .* set junction_windows=true"):
        make_env(layout="tiny", num_robots=1, junction_tie=True)
    with pytest.raises(ConfigError, match="junction_tie='yes' must be true or false"):
        make_env(layout="tiny", num_robots=1, junction_windows=True, junction_tie="yes")


def test_a_training_config_with_the_tie_but_no_windows_is_refused():
    from agents.training.config import ConfigError, make_config
    with pytest.raises(ConfigError, match="set junction_windows=true too"):
        make_config(overrides={"junction_tie": True})
