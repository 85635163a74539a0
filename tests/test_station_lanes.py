"""The shield's station lanes (sumo_env/station_lanes.py): robots not on their way to dock
are kept out of lane 0, the lane beside the stations."""
import types

import numpy as np
import pytest

import sumo_env
from agents.controllers.episode import run_episode
from agents.controllers.rules import TrackingController
from agents.training.config import ConfigError as TrainConfigError
from agents.training.config import make_config
from sumo_env import ConfigError
from sumo_env import actions as act
from sumo_env import kernels
from sumo_env.env import AGVFleetEnv
from sumo_env.station_lanes import StationLanes
from sumo_env.zones import BREAK_AFTER

SEED = 2_000_000_011


def view_of(n, target, docking=(), dwelling=(), done=(), waiting=()):
    flags = {k: np.isin(np.arange(n), v) for k, v in
             (("docking", docking), ("dwelling", dwelling), ("done", done), ("waiting", waiting))}
    return {"target": np.asarray(target), **flags}


def lane_commands(lane, lane_cmd, locked, kept_out, let_in, internal=None):
    """The lanes kernels.drive_commands sends robots 0..n-1 to (-1: none), all on aisle 0 of
    two lanes, acting, none docking, at full speed."""
    n = len(lane)
    internal = np.zeros(n, dtype=bool) if internal is None else internal
    out = kernels.drive_commands(np.ones(n), lane_cmd, np.zeros(n, dtype=np.int64), np.arange(n),
                                 np.zeros(n, dtype=np.int64), np.array([1.0]), 1.0, np.full(n, np.inf), internal, lane,
                                 np.array([2]), np.array([[1, -1, -1, -1]]), np.zeros(n, dtype=np.int64),
                                 np.ones(n, dtype=np.int64), np.zeros(n, dtype=bool), np.ones(n, dtype=bool), locked,
                                 np.zeros((0, 4), dtype=np.int64), kept_out, let_in)
    return out[2]


def test_who_is_kept_out_of_the_station_lane():
    """Aisles 0-3 of two lanes, aisle 4 of one; station 0 on aisle 1, station 1 on aisle 3.
    Kept out: a robot whose station is neither on its aisle nor on the one it turns into."""
    floor = types.SimpleNamespace(lanes=np.array([2, 2, 2, 2, 1]))
    lanes = StationLanes(floor, np.array([1, 3]), 9, on=True)
    #            0  1  2  3  4  5  6  7  8
    edge = np.array([0, 1, 0, 0, 4, 0, 0, 0, 2])
    target = [1, 0, 0, 1, 1, 1, 1, 1, 0]
    route_head = edge.copy()
    route_next = np.array([2, 2, 1, 2, 0, 2, 2, 2, 3])
    internal = np.zeros(9, dtype=bool)
    internal[5] = True
    st = {"edge": edge, "internal": internal}
    lanes.update(st, np.arange(9), view_of(9, target, docking=[6], dwelling=[7]), route_head, route_next, np.zeros(9))
    # 0: far from its station -> kept out; 1: on its station's aisle; 2: turns into it next;
    # 3: far -> kept out; 4: one-lane aisle; 5: in a junction; 6: docking; 7: dwelling;
    # 8: turns into another station's aisle, its own is elsewhere -> kept out
    np.testing.assert_array_equal(lanes.kept_out, [1, 0, 0, 1, 0, 0, 0, 0, 1])
    # robots not in idx keep what they had; a parked robot (waiting for an order) is not kept out
    lanes.update(st, np.array([0]), view_of(1, [-1], waiting=[0]), route_head, route_next, np.zeros(9))
    np.testing.assert_array_equal(lanes.kept_out, [0, 0, 0, 1, 0, 0, 0, 0, 1])
    assert not lanes.let_in.any()


def test_a_robot_kept_out_is_let_in_while_it_stands_in_a_gridlock():
    """Robots 0-2 far from their station on aisle 0; 0 has stood BREAK_AFTER s in a cycle of
    waits, 1 a second less, 2 stood in one long but its station is on the aisle ahead (it
    is not kept out). 0 is let in; once it is out of the cycle it is kept out again."""
    floor = types.SimpleNamespace(lanes=np.array([2, 2, 2]))
    lanes = StationLanes(floor, np.array([2, 1]), 3, on=True)
    st = {"edge": np.array([0, 0, 0]), "internal": np.zeros(3, dtype=bool)}
    route_head, route_next = np.array([0, 0, 0]), np.array([1, 1, 1])
    view = view_of(3, [0, 0, 1])
    lanes.update(st, np.arange(3), view, route_head, route_next, np.array([BREAK_AFTER, BREAK_AFTER - 1, 60.0]))
    np.testing.assert_array_equal(lanes.let_in, [1, 0, 0])
    np.testing.assert_array_equal(lanes.kept_out, [0, 1, 0])
    lanes.update(st, np.arange(3), view, route_head, route_next, np.zeros(3))   # it moved
    np.testing.assert_array_equal(lanes.let_in, [0, 0, 0])
    np.testing.assert_array_equal(lanes.kept_out, [1, 1, 0])


def test_a_kept_out_robot_moves_left_and_never_right_into_lane_0():
    """The compiled commands: in lane 0 a kept-out robot changes left whatever it asks
    (unless it holds its junction); in lane 1 it cannot move right; others do as asked."""
    n = 5
    idx, edge = np.arange(n), np.zeros(n, dtype=np.int64)
    lane = np.array([0, 0, 1, 1, 0])
    kept = np.array([True, True, True, False, True])
    lane_cmd = np.array([0, 2, 2, 2, 0])   # keep, right, right, right, keep
    locked = np.array([False, False, False, False, True])
    np.testing.assert_array_equal(lane_commands(lane, lane_cmd, locked, kept, np.zeros(n, dtype=bool)),
                                  [1, 1, -1, 0, -1])
    masks = kernels.discrete_masks(idx, edge, lane, np.zeros(n, dtype=bool), np.array([2]), np.zeros(n, dtype=bool),
                                   np.zeros(n, dtype=bool), np.ones((n, 4), dtype=bool), kept).reshape(n, 4, 3, 4)
    right = masks[:, :, act.LANES.index("right"), :].any(axis=(1, 2))
    keep = masks[:, :, act.LANES.index("keep"), :].all(axis=(1, 2))
    np.testing.assert_array_equal(right, [False, False, False, True, False])
    assert keep.all()   # the routes stay readable from the "keep lane" actions


@pytest.mark.parametrize("lane, asked, locked, internal, lane_to", [
    (1, "keep", False, False, 0), (1, "left", False, False, 0),   # moved right whatever it asked
    (0, "keep", False, False, -1),                                # already in lane 0
    (1, "keep", True, False, -1), (1, "keep", False, True, -1),   # holding its junction, inside one
])
def test_a_robot_let_in_moves_right_whatever_it_asks(lane, asked, locked, internal, lane_to):
    """Let into the station lane to leave a gridlock, a robot changes right from lane 1."""
    one = np.ones(1, dtype=bool)
    assert lane_commands(np.array([lane]), np.array([act.LANES.index(asked)]), locked & one, ~one, one,
                         internal & one).tolist() == [lane_to]

def lane_zero_share(station_lanes: bool):
    """Of the robot-steps of robots on an aisle of two lanes whose station is neither on it
    nor on the aisle ahead (and that neither dock nor dwell), the share spent in lane 0; and
    the episode's records."""
    env = sumo_env.parallel_env(layout="paper", num_robots=40, seed=0, safety="shield", station_lanes=station_lanes)
    fleet_steps, in_lane_0 = [0], [0]

    def on_step(*_):
        st, fleet = env._state, env.fleet
        live = np.array([env.agent_index[a] for a in env.agents], dtype=np.int64)
        if not len(live):
            return
        view = fleet.phases(live)
        edge = st["edge"][live]
        own = fleet.station_edge[np.maximum(view["target"], 0)]
        ahead = np.where(fleet.arrays.route_head[live] == edge, fleet.arrays.route_next[live], -1)
        far = (~view["docking"] & ~view["dwelling"] & ~view["done"] & ~st["internal"][live]
               & (edge != own) & (ahead != own))
        fleet_steps[0] += int(far.sum())
        in_lane_0[0] += int((far & (st["lane"][live] == 0)).sum())

    try:
        records = run_episode(env, TrackingController(), SEED, on_step)
    finally:
        env.close()
    return in_lane_0[0] / fleet_steps[0], records


def test_with_station_lanes_robots_drive_past_stations_in_the_travel_lane():
    """Tracking keeps its lane: without the option, the robots that have docked once drive
    on in lane 0. With it, robots far from their station leave lane 0 within a step or two,
    and every robot is still delivered without a collision."""
    without, _ = lane_zero_share(False)
    share, records = lane_zero_share(True)
    assert without > 0.3
    assert share < 0.05
    assert not records["collision"].any() and records["success"].all()


SHIELD_RULES = [("--station-lanes", "station_lanes", "station lanes kept for docking"),
                ("--exit-first", "exit_first", "robots leaving a station first"),
                ("--station-entry", "station_entry", "station entries as zones")]   # flag, column, says
RULE_KEYS = [column for _, column, _ in SHIELD_RULES]


@pytest.mark.parametrize("key", RULE_KEYS)
@pytest.mark.parametrize("value, safety, words", [(1, "shield", "true or false"), (True, "none", "safety='shield'")])
def test_a_wrong_rule_of_the_shield_is_refused_in_one_line(key, value, safety, words):
    with pytest.raises(ConfigError, match=words) as err:
        sumo_env.parallel_env(layout="tiny", num_robots=2, safety=safety, **{key: value})
    assert "\n" not in str(err.value)


@pytest.mark.parametrize("key", RULE_KEYS)
def test_a_training_config_passes_a_rule_of_the_shield_to_its_environment(key):
    from agents.training.config import make_env
    cfg = make_config({"safety": "shield", key: True, "layout": "tiny", "robots": 2})
    env = make_env(cfg)
    try:
        assert isinstance(env, AGVFleetEnv) and getattr(env, key)
    finally:
        env.close()
    with pytest.raises(TrainConfigError, match=f"{key}=true") as err:
        make_config({key: True})
    assert "\n" not in str(err.value)


@pytest.mark.parametrize("flag, column, says", SHIELD_RULES)
def test_the_shield_policy_and_tracking_are_evaluated_with_a_rule_of_the_shield(tmp_path, capsys, flag, column,
                                                                                 says):
    """`agents.evaluate --station-lanes` (and `--exit-first`, zones.py) runs the shield
    policy and tracking beside it with that rule, and the rows say so; on a policy trained
    without the shield it is refused in one line, nothing written."""
    from pathlib import Path

    import pandas as pd

    from agents import evaluate
    out, pretrained = tmp_path / "ev.csv", Path(__file__).resolve().parents[1] / "agents" / "pretrained"
    assert evaluate.main(["--checkpoint", str(pretrained / "ddqn-shield.pt"), "--robots", "4", "--episodes", "1",
                          flag, "--baseline", "tracking", "planner", "--out", str(out)]) == 0
    assert says in capsys.readouterr().out
    rows = pd.read_csv(out).groupby("controller")[column].agg(set)
    assert rows["ddqn"] == {True} and rows["tracking"] == {True} and rows["planner"] == {False}
    assert evaluate.main(["--checkpoint", str(pretrained / "ddqn-paper.pt"), "--robots", "4", "--episodes", "1",
                          flag, "--out", str(tmp_path / "no.csv")]) == 2
    err = capsys.readouterr().err
    assert f"trained with safety none; drop {flag}" in err and err.strip().count("\n") == 0
    assert not (tmp_path / "no.csv").exists()


@pytest.mark.parametrize("flag, column, says", SHIELD_RULES)
def test_bottlenecks_runs_with_a_rule_of_the_shield_and_its_rows_say_so(tmp_path, capsys, flag, column, says):
    import pandas as pd

    from agents.bottlenecks import main as bottlenecks
    assert bottlenecks(["--layout", "tiny", "--robots", "4", "--episodes", "1", flag, "--csv", str(tmp_path)]) == 0
    assert says in capsys.readouterr().out
    assert set(pd.read_csv(tmp_path / "episodes.csv")[column]) == {True}
    # and --no-<rule> runs without it (station lanes and exit first are on by default)
    assert bottlenecks(["--layout", "tiny", "--robots", "4", "--episodes", "1", "--no-" + flag[2:],
                        "--csv", str(tmp_path)]) == 0
    assert says not in capsys.readouterr().out
    assert set(pd.read_csv(tmp_path / "episodes.csv")[column]) == {False}
