"""The junction connections networks/build.py writes, and the junction study
(agents/studies/junctions.py) that measures them."""
from __future__ import annotations

import sumolib

from agents.studies import junctions
from networks.build import NetOptions, _turn, build_network

RANK = {"r": 0, "s": 1, "l": 2, "t": 3}  # right to left as seen by a robot on the approach


def connections(net_file):
    net = sumolib.net.readNet(str(net_file))
    out = {}
    for edge in net.getEdges():
        out[edge.getID()] = [(c.getFromLane().getIndex(), c.getTo().getID(), c.getDirection())
                             for conns in edge.getOutgoing().values() for c in conns]
    return out


def test_turns_on_the_grid():
    assert _turn((0, 0), (0, 1), (0, 2)) == "s"
    assert _turn((0, 0), (0, 1), (1, 1)) == "r"     # heading north, east is on the right
    assert _turn((0, 0), (0, 1), (-1, 1)) == "l"
    assert _turn((0, 0), (0, 1), (0, 0)) == "t"
    assert _turn((1, 1), (0, 1), (0, 2)) == "r"     # heading west, north is on the right


def test_lane_connections_do_not_cross_within_an_approach(tmp_path):
    """"lanes": the connections of one approach never cross (a lane further left never
    turns further right), and every edge still leads to every aisle it led to before."""
    everything = connections(build_network("paper", out_dir=tmp_path / "all",
                                           options=NetOptions(connections="all")).net_file)
    lanes = connections(build_network("paper", out_dir=tmp_path / "lanes",
                                      options=NetOptions(connections="lanes")).net_file)
    assert set(lanes) == set(everything)
    for edge, conns in lanes.items():
        assert {to for _, to, _ in conns} == {to for _, to, _ in everything[edge]}, edge
        for lane_a, _, dir_a in conns:
            for lane_b, _, dir_b in conns:
                if lane_a < lane_b:
                    assert RANK[dir_a] <= RANK[dir_b], (edge, lane_a, dir_a, lane_b, dir_b)
    crossing = [(e, a, b) for e, conns in everything.items() for a in conns for b in conns
                if a[0] < b[0] and RANK[a[2]] > RANK[b[2]]]
    assert crossing, "today's all-lanes-to-all-turns network has crossing connections"


def test_no_turnarounds_option(tmp_path):
    conns = connections(build_network("tiny", out_dir=tmp_path,
                                      options=NetOptions(turnarounds="none")).net_file)
    assert all(d != "t" for cs in conns.values() for _, _, d in cs)


def test_pair_classes():
    north_left0 = ("x3y4-x3y3", "x3y3-x4y3", 0, "l")
    south_left1 = ("x3y2-x3y3", "x3y3-x2y3", 1, "l")
    north_round = ("x3y4-x3y3", "x3y3-x3y4", 1, "t")
    assert junctions.pair_class(north_left0, south_left1) == "crossing"
    assert junctions.pair_detail(north_left0, south_left1) == "l0/l1 opposite"
    assert junctions.pair_class(north_left0, north_round) == "turn-round"
    assert junctions.pair_class(north_left0, None) == "off-link"


def test_study_runs_one_episode():
    rows = junctions.run(["today"], robots=(4,), seeds=1, one_lane_robots=(), workers=1, progress=None)
    assert len(rows) == 1
    row = rows.iloc[0]
    assert row["setting"] == "today" and row["robots"] == 4 and row["floor"] == "paper"
    assert 0.0 <= row["success"] <= 1.0
    assert not junctions.table(rows).empty
