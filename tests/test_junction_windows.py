"""Junction windows (junction_windows=True): two observation features that say when the
junction ahead is clear of robots from other aisles, and the slack to the next one."""
import numpy as np

from sumo_env import OBS_FEATURES, OBS_SIZE
from sumo_env.actions import encode
from sumo_env.observation import junction_windows

WAIT, SLACK = OBS_SIZE, OBS_SIZE + 1


def test_windows_of_hand_made_arrivals():
    # a and c come by the same aisle (approach 1), b by another, d heads for another junction
    junction = np.array([0, 0, 0, 1])
    approach = np.array([1, 2, 1, 3])
    arrive = np.array([0.0, 3.0, 8.0, 0.0])
    leave = np.array([5.0, 9.0, 12.0, 4.0])
    wait, slack = junction_windows(junction, approach, arrive, leave)
    assert wait.tolist() == [0.0, 2.0, 1.0, 0.0]      # b waits for a; c for b
    assert slack.tolist() == [-2.0, -1.0, np.inf, np.inf]  # b arrives before a has left; c before b has


def test_every_junction_collision_was_seen_coming(make_env):
    """80 robots told to drive their shortest ways at full speed, safety none: every collision
    inside a junction is between robots of which one saw, in one of the 3 steps before, the
    junction held when it would arrive or a robot from another aisle arriving before it
    would have left (a robot that has just left the junction ahead of another on the same
    exit is no longer on it, so a merge may be seen a step or two early)."""
    env = make_env(layout="paper", num_robots=80, junction_windows=True, route_actions="ranked")
    obs, _ = env.reset(seed=1_500_700_001)
    assert len(next(iter(obs.values()))["observation"]) == OBS_SIZE + 2
    assert OBS_FEATURES[-1] == "junction_foe_side"
    sumo, junction_collisions, recent = env._sumo, 0, []
    for _ in range(120):
        recent = recent[-2:] + [{a: o["observation"][WAIT] > 0 or o["observation"][SLACK] < 0 for a, o in obs.items()}]
        obs, _, _, _, _ = env.step({a: encode(0, 0, 0) for a in env.agents})
        for c in sumo.simulation.getCollisions():
            if c.lane.startswith(":"):
                junction_collisions += 1
                assert any(w.get(r, False) for w in recent for r in (c.collider, c.victim)), (c.collider, c.victim, c.lane)
        obs = {a: obs[a] for a in env.agents}
    assert junction_collisions >= 3  # the case is tested, not avoided


def test_a_wrong_junction_windows_value_is_named(make_env):
    import pytest

    from sumo_env import ConfigError
    with pytest.raises(ConfigError, match="junction_windows='yes' must be true or false"):
        make_env(layout="tiny", num_robots=1, junction_windows="yes")
