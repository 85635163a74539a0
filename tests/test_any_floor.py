"""Floors that are not grids: networks from SUMO's netgenerate (--rand, --spider) and the
bundled plant, with stations placed on their edges by id. The environment passes
PettingZoo's API test on them, the tracking controller under the shield delivers every
robot without a collision, the planner's plans never share a segment, and an edit saved
to a network-backed layout's file is what the next run uses."""
from __future__ import annotations

import sys
from pathlib import Path
from xml.etree import ElementTree

import numpy as np
import pandas as pd
import pytest
import sumolib
from pettingzoo.test import parallel_api_test

from agents.controllers.planner import ReservationPlanner
from agents.controllers.rules import TrackingController
from networks.build import build_network
from networks.layout import load_layout
from sumo_env import slots
from sumo_env.floor import Floor

sys.path.insert(0, str(Path(__file__).parent))
from netfloors import netgenerate, place  # noqa: E402
from test_planner import overlapping_pairs  # noqa: E402


@pytest.fixture(scope="module", params=["rand", "spider"])
def generated(request, tmp_path_factory):
    """A netgenerate floor with two K, two M and two named starts; its layout file."""
    folder = tmp_path_factory.mktemp(request.param)
    net = netgenerate(request.param, folder / f"gen-{request.param}.net.xml")
    return place(net, folder / f"gen-{request.param}.yaml")


def run(env, controller):
    obs, _ = env.reset(seed=3)
    while env.agents:
        obs, *_ = env.step(controller.act(obs))
    return pd.DataFrame(env.episode_records())


def test_generated_floor_passes_the_parallel_api_test(make_env, generated):
    env = make_env(layout=str(generated), num_robots=3, seed=0, max_time=60)
    parallel_api_test(env, num_cycles=40)


@pytest.mark.parametrize("layout_robots", [("generated", 8), ("plant", 30)])
def test_tracking_under_the_shield_delivers_everyone_without_collision(make_env, generated, layout_robots):
    layout, robots = layout_robots
    env = make_env(layout=str(generated) if layout == "generated" else layout, num_robots=robots,
                   safety="shield", seed=3)
    records = run(env, TrackingController())
    assert records["collision"].sum() == 0
    assert (records["outcome"] == "delivered").all(), records["outcome"].value_counts().to_dict()


def test_planner_plans_never_share_a_segment_on_generated_floors(make_env, generated):
    """The planner cuts each edge into equal cells of about 4 m and puts a robot in the cell
    its front is in, and in the one behind while its rear is still there. On the spider
    floor start places 4 m apart put one robot's rear in the cell the next robot's front is
    in: a start the two share, as robots side by side do (before that rule, the strict xfail
    of this test). On the random floor it holds since the incremental planner (before it, a
    robot stopped with its front just past a cell boundary left its rear in the cell given
    to the next robot); on the plant (test below) and on the grids too."""
    env = make_env(layout=str(generated), num_robots=10, safety="none", seed=4)
    planner = ReservationPlanner(env)
    obs, _ = env.reset(seed=4)
    for step in range(300):
        if step % 100 == 0:              # plan again from wherever the fleet is now
            planner._episode = None
        actions = planner.act(obs)
        if step % 100 == 0:
            assert overlapping_pairs(planner.graph, planner.plans, planner.sharing, int(planner.last_replan)) == []
        obs, *_ = env.step(actions)
        if not env.agents:
            break


def test_planner_delivers_on_the_plant_without_collision(make_env):
    env = make_env(layout="plant", num_robots=10, safety="none", seed=4)
    records = run(env, ReservationPlanner(env))
    assert records["collision"].sum() == 0
    assert records["success"].all()


@pytest.mark.parametrize("seed", [4, 5])
def test_planner_keeps_40_robots_apart_on_the_plant(make_env, seed):
    """At 40 robots robots meet at the plant's junctions, where a robot could enter while the
    one before it still had its rear inside (it had come through another crossing node of
    the same junction): 1 and 2 collisions on these seeds before that fix."""
    env = make_env(layout="plant", num_robots=40, safety="none", seed=0)
    planner = ReservationPlanner(env)
    obs, _ = env.reset(seed=seed)
    while env.agents:
        obs, *_ = env.step(planner.act(obs))
    records = pd.DataFrame(env.episode_records())
    assert records["collision"].sum() == 0


def test_lifelong_shift_on_the_plant(make_env):
    env = make_env(layout="plant", num_robots=6, safety="shield", lifelong=True, arrival_rate=60.0, max_time=500,
                   seed=2)
    obs, _ = env.reset(seed=2)
    ctl = TrackingController()
    while env.agents:
        obs, *_ = env.step(ctl.act(obs))
    records = pd.DataFrame(env.episode_records())
    assert records["collision"].sum() == 0
    assert records["deliveries"].sum() >= 6


def test_on_a_grid_the_slots_are_the_compass_ways():
    """The slot each exit takes is where its junction-to-junction vector points most."""
    fl = Floor(build_network("paper"))
    net = sumolib.net.readNet(str(fl.built.net_file))
    compass = np.array([[0, 1], [1, 0], [0, -1], [-1, 0]])
    for i, eid in enumerate(fl.edge_ids):
        e = net.getEdge(eid)
        vec = np.subtract(e.getToNode().getCoord(), e.getFromNode().getCoord())
        assert fl.direction[i] == int(np.argmax(compass @ vec))


def test_exits_of_a_junction_take_distinct_slots_by_heading():
    assert slots.assign([90.0, 0.0, 270.0, 180.0]) == [0, 1, 2, 3]
    # a diagonal north-east exit beside an exit due north takes the east slot
    assert slots.assign([90.0, 45.0]) == [0, 1]
    assert sorted(slots.assign([10.0, 20.0, 30.0, 40.0])) == [0, 1, 2, 3]
    with pytest.raises(ValueError):
        slots.assign([0.0, 72.0, 144.0, 216.0, 288.0])


def test_plant_floor_is_what_the_issue_asks_for():
    lay = load_layout("plant")
    fl = Floor(build_network(lay))
    net = sumolib.net.readNet(lay.network)
    lengths = {round(x, 1) for x in fl.length}
    assert len(lengths) >= 4                                   # aisles of different lengths
    headings = [slots.heading(net.getEdge(e).getShape()) for e in fl.edge_ids]
    assert any(min(h % 90, 90 - h % 90) > 20 for h in headings)  # a diagonal
    assert any(not fl.reverse[i] for i in range(len(fl.edge_ids)))  # one-way aisles
    bay = fl.stations["K1"].edge                               # a station in a dead-end bay
    assert len(net.getEdge(fl.edge_ids[bay]).getToNode().getOutgoing()) == 1
    blocked = {e for a in lay.obstacles.values() for e in fl.aisle_edges(a)}
    assert len(fl.named_starts) + len(fl.extra_starts(blocked)) >= 30


def set_speed(net_file: Path, edge: str, speed: float) -> None:
    """What netedit writes when an edge's speed is changed: every lane's speed attribute."""
    tree = ElementTree.parse(net_file)
    for e in tree.getroot().iter("edge"):
        if e.get("id") == edge:
            for lane in e.iter("lane"):
                lane.set("speed", f"{speed:.2f}")
    tree.write(net_file, encoding="UTF-8", xml_declaration=True)


def test_an_edit_saved_to_the_network_is_what_the_next_run_uses(tmp_path, make_env):
    """Eject a grid layout, slow one aisle down in its network file as netedit would, and
    the next environment (and the built network it runs) has the new speed."""
    from networks.eject import eject
    path = eject("tiny", tmp_path, "tiny-edited")
    lay = load_layout(path)
    edge = lay.edge_of(lay.pickups["K1"])
    before = Floor(build_network(lay))
    assert before.speed[before.index[edge]] == pytest.approx(1.0)
    set_speed(Path(lay.network), edge, 0.4)
    env = make_env(layout=str(path), num_robots=2, safety="shield", seed=1)
    fl = env.floor
    assert fl.speed[fl.index[edge]] == pytest.approx(0.4)
    assert sumolib.net.readNet(str(fl.built.net_file)).getEdge(edge).getSpeed() == pytest.approx(0.4)
    records = run(env, TrackingController())      # and the fleet drives on it
    assert records["success"].all()


def test_ejected_layout_is_the_same_floor(tmp_path):
    from networks.eject import eject
    grid = Floor(build_network("paper"))
    ejected = Floor(build_network(load_layout(eject("paper", tmp_path))))
    assert grid.edge_ids == ejected.edge_ids
    assert (grid.out == ejected.out).all() and (grid.direction == ejected.direction).all()
    assert {k: (s.edge, s.start, s.end) for k, s in grid.stations.items()} == \
           {k: (s.edge, s.start, s.end) for k, s in ejected.stations.items()}
    assert [(s.edge, s.pos) for s in grid.named_starts] == [(s.edge, s.pos) for s in ejected.named_starts]


@pytest.mark.parametrize("algo", ["ddqn", "dqn", "ddpg", "td3"])
def test_every_learner_trains_evaluates_and_animates_on_the_plant(tmp_path, algo):
    """Part 4: every learner runs on a floor that is not a grid (the plant's route slots by
    heading): two training episodes with updates, then its policy evaluated on a test seed
    and drawn as an animation."""
    from PIL import Image

    from agents import animate, train
    from agents.training import evaluation
    from agents.training.seeds import TEST_SEED_BASE
    out = tmp_path / algo
    assert train.main(["--algo", algo, "--layout", "plant", "--robots", "3", "--episodes", "2", "--quiet",
                       "--out", str(out), "--set", "learning_starts=200"]) == 0
    metrics = pd.read_csv(out / "metrics.csv")
    assert len(metrics) == 2 and metrics["updates"].iloc[-1] > 0
    learner, cfg, payload = evaluation.load_policy(out / "policy.pt")
    assert cfg.layout == "plant"
    test = evaluation.evaluate(learner, cfg, [TEST_SEED_BASE], payload["obs_size"])
    assert len(test) == 3
    gif = tmp_path / f"{algo}.gif"
    assert animate.main(["--checkpoint", str(out / "policy.pt"), "--robots", "3", "--every", "20",
                         "--max-frames", "4", "--out", str(gif)]) == 0
    assert Image.open(gif).n_frames >= 2
