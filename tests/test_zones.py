"""Zone control under the shield (sumo_env/zones.py): one robot in a junction at a time,
granted first come first served (or least slack first), only with room to leave, and no
gridlock, on constructed cases and on floors generated at random."""
from pathlib import Path

import numpy as np
import pytest
import yaml

import sumo_env
from agents.controllers.episode import run_episode
from agents.controllers.rules import TrackingController
from sumo_env.actions import encode
from sumo_env.env import SHIELD_OFF
from sumo_env.gridlock import blockers, gridlocked, rearmost
from sumo_env.zones import LANES, ROOM_SLOTS, _room, room_key, stopping_speed


def write_layout(tmp_path, name, **fields):
    base = {"name": name, "description": f"test floor {name}", "aisles": {"lanes": 1, "lane_width": 1.0, "speed": 1.0},
            "stations": {"length": 4.0, "load_time": 2.0, "unload_time": 2.0}}
    base.update(fields)
    path = tmp_path / f"{name}.yaml"
    path.write_text(yaml.safe_dump(base, sort_keys=False))
    return str(path)


class Watch:
    """Checks at every step, from the environment's own state: at most one robot inside a
    junction, every robot inside a junction holds it, and the order of the grants."""

    def __init__(self, env):
        self.env, self.grants, self.max_inside = env, [], 0

    def __call__(self, *_):
        env = self.env
        z, st, fl = env._zones, env._state, env.floor
        live = np.array([env.agent_index[a] for a in env.agents], dtype=np.int64)
        inside = live[st["internal"][live]]
        nodes = fl.from_node[st["edge"][inside]]  # inside a junction, `edge` is the aisle ahead
        if len(nodes):
            self.max_inside = max(self.max_inside, int(np.bincount(nodes).max()))
        for i in inside:
            assert z.held[i] == fl.from_node[st["edge"][i]], f"{env.robots[i].name} is in a junction it does not hold"
        for i in np.flatnonzero(z.held >= 0):
            if not self.grants or (i, z.held[i]) not in [(g[0], g[1]) for g in self.grants[-50:]]:
                self.grants.append((int(i), int(z.held[i]), float(env.time)))


def run_watched(env, controller, seed):
    watch = Watch(env)
    records = run_episode(env, controller, seed, on_step=watch)
    return records, watch


def test_stopping_speed_stops_short_of_the_line():
    """From the capped speed, braking at decel in 1 s steps ends within the gap."""
    for gap in (0.0, 0.3, 1.0, 2.5, 7.0):
        v = float(stopping_speed(np.array([gap]), 1.0, 1.0)[0])
        travelled, speed = v, v
        while speed > 0:
            speed = max(0.0, speed - 1.0)
            travelled += speed
        assert travelled <= gap + 1e-9


def test_a_chain_of_waits_ending_in_a_cycle_is_a_gridlock_and_one_ending_in_progress_a_queue():
    """Robots 0-3 wait for each other at junctions (a ring), 4 waits for 0 behind it on its
    lane; 5 stands behind 6, who drives: only 0-4 are gridlocked."""
    n = 7
    st = {"edge": np.array([0, 1, 2, 3, 0, 5, 5]), "lane": np.zeros(n, dtype=np.int64),
          "pos": np.array([10.0, 10.0, 10.0, 10.0, 8.0, 3.0, 5.2]), "internal": np.zeros(n, dtype=bool)}
    standing = np.array([True] * 6 + [False])
    zone_blocker = np.array([1, 2, 3, 0, -1, -1, -1])
    rear = rearmost(st["edge"], st["pos"], np.arange(n), 6)
    b = blockers(st, np.ones(n, dtype=bool), standing, 1.0, 1.0, zone_blocker, rear)
    assert b.tolist() == [1, 2, 3, 0, 0, 6, 6]
    assert gridlocked(b).tolist() == [True] * 5 + [False, False]


def test_with_lane_room_a_queue_in_one_lane_leaves_the_other_lane_open():
    """Aisle 1 (two lanes, entered from aisle 0, lane to lane) has a robot standing 1.5 m in,
    in lane 1: with lane_room a robot on lane 0 of aisle 0 has room to cross into it and one on
    lane 1 has not; without it neither has (the whole aisle counts). Into aisle 2, whose one
    lane both lanes of aisle 0 lead into, the lane of the connection counts."""
    out = np.array([[1, 2, -1, -1], [-1, -1, -1, -1], [-1, -1, -1, -1]])
    lane_to = -np.ones((3, 4, 2), dtype=np.int64)
    lane_to[0, 0] = [0, 1]    # aisle 0 -> aisle 1: lane 0 -> 0, lane 1 -> 1
    lane_to[0, 1] = [0, 0]    # aisle 0 -> aisle 2 (one lane): both lanes -> 0
    edge, lane = np.array([0, 0, 1]), np.array([0, 1, 1])
    pos, speed = np.array([10.0, 10.0, 1.5]), np.zeros(3)
    there, docking = np.array([2]), np.zeros(1, dtype=bool)
    nobody = -np.ones(3, dtype=np.int64)
    room = _room(edge, lane, pos, speed, there, docking, nobody, nobody, 3, 1.0, 1.0, 5.0)
    for apart, expected in ((True, [True, False]), (False, [False, False])):
        assert [bool(room[room_key(0, 1, lane[i], out, lane_to, apart)]) for i in (0, 1)] == expected
    assert room_key(0, 2, 1, out, lane_to, True) == 2 * ROOM_SLOTS   # lane 0 of aisle 2
    assert room_key(0, 2, 1, out, lane_to, False) == 2 * ROOM_SLOTS + LANES   # aisle 2 as a whole
    # a robot granted into lane 0 of aisle 1 fills that lane and the aisle as a whole, not lane 1
    granted = np.array([1, -1, -1]), np.array([0, -1, -1])
    room = _room(edge, lane, pos, speed, np.array([], dtype=np.int64), docking[:0], *granted, 3, 1.0, 1.0, 5.0)
    assert not room[1 * ROOM_SLOTS + 0] and not room[1 * ROOM_SLOTS + LANES] and room[1 * ROOM_SLOTS + 1]


def test_four_robots_entering_one_junction_at_once(tmp_path):
    """A, B, C and D start at the same distance from the centre of a 3 x 3 floor, heading
    for it from its four sides: they cross it one at a time, in the order they asked."""
    layout = write_layout(tmp_path, "cross", grid={"columns": 3, "rows": 3, "spacing": 16.0},
                          pickups={"K1": [[2, 2], [2, 1]]}, dropoffs={"M1": [[0, 0], [0, 1]]},
                          robots={"A": [[0, 1], [1, 1]], "B": [[2, 1], [1, 1]], "C": [[1, 0], [1, 1]],
                                  "D": [[1, 2], [1, 1]]})
    env = sumo_env.parallel_env(layout=layout, num_robots=4, seed=0, safety="shield")
    try:
        records, watch = run_watched(env, TrackingController(), 2_000_000_000)
        centre = int(env.floor.to_node[env.floor.index["x0y1-x1y1"]])
        z = env._zones
        firsts = [g for g in watch.grants if g[1] == centre][:4]
        junctions = {j["junction"]: j for j in env.junction_records()}
        centre_id, duration = env.floor.node_ids[centre], env.time
    finally:
        env.close()
    assert records["success"].all() and not records["collision"].any()
    assert watch.max_inside == 1
    assert len({g[0] for g in firsts}) == 4          # each of the four crossed the centre
    times = [g[2] for g in firsts]
    assert times == sorted(times) and len(set(times)) == 4   # one after another
    assert (records["zone_grants"] >= 1).all() and records["zone_wait_time"].sum() > 0
    assert z.grants.sum() == records["zone_grants"].sum()
    # the junction records add up to the robots' own, and the centre was the busiest
    assert sum(j["grants"] for j in junctions.values()) == records["zone_grants"].sum()
    assert sum(j["robot_wait_s"] for j in junctions.values()) == pytest.approx(records["zone_wait_time"].sum())
    centre_record = junctions[centre_id]
    assert centre_record["grants"] >= 4 and centre_record["robot_wait_s"] > 0
    # free while waited at (a robot waiting a step or two for room behind the one before it)
    # only while it was not held, and for less than the robots waited
    assert 0 <= centre_record["free_wait_s"] <= min(centre_record["robot_wait_s"], duration - centre_record["held_s"])
    assert centre_record["longest_wait_s"] == pytest.approx(records["longest_zone_wait"].max())
    assert centre_record["held_s"] == max(j["held_s"] for j in junctions.values())
    assert centre_record["held_share"] == pytest.approx(centre_record["held_s"] / duration)
    assert 0 < centre_record["held_share"] <= 1


def test_a_junction_is_released_in_the_first_step_its_holders_rear_has_left_it(monkeypatch):
    """At every zone update of a 40-robot episode on `paper`: a holder whose rear is still
    in the junction, or who is still on its approach, keeps it; one whose rear has left it
    (on an aisle past the junction, rear at or beyond the aisle's start) has let it go in
    that very update, so the next robot can be granted it at once."""
    from sumo_env.zones import Zones
    checked = {"kept": 0, "released": 0}
    update = Zones.update

    def checking(self, st, arrays, live, view, time, set_route):
        held = self.held.copy()
        approach = self.approach.copy()
        update(self, st, arrays, live, view, time, set_route)
        on_floor = np.zeros(len(held), dtype=bool)
        on_floor[live[~view["done"]]] = True
        for i in np.flatnonzero((held >= 0) & on_floor):
            out = not st["internal"][i] and st["edge"][i] != approach[i] and st["pos"][i] >= self.length
            if out:
                assert self.holder[held[i]] != i, f"robot {i} still holds a junction its rear has left"
                checked["released"] += 1
            else:
                assert self.held[i] == held[i] and self.holder[held[i]] == i, f"robot {i} lost a junction it is in"
                checked["kept"] += 1

    monkeypatch.setattr(Zones, "update", checking)
    env = sumo_env.parallel_env(layout="paper", num_robots=40, seed=0, safety="shield")
    try:
        records = run_episode(env, TrackingController(), 2_000_000_000)
    finally:
        env.close()
    assert not records["collision"].any()
    assert checked["released"] > 100 and checked["kept"] > 100


class Circling:
    """Every robot turns left whenever it can (else straight, else right, else round):
    on a 2 x 2 floor the fleet drives round and round the block and jams it."""

    name, safety = "circling", "shield"

    def __init__(self, env):
        self.env = env

    def act(self, observations):
        env, out = self.env, {}
        for agent, o in observations.items():
            i = env.agent_index[agent]
            heading = int(env.floor.direction[env._state["edge"][i]])
            ok = o["action_mask"].reshape(4, 3, 4)[0, 0].astype(bool)
            turn = next(d for d in ((heading - 1) % 4, heading, (heading + 1) % 4, (heading + 2) % 4) if ok[d])
            out[agent] = encode(0, 0, turn)
        return out


RING = ["x0y0-x1y0", "x1y0-x1y1", "x1y1-x0y1", "x0y1-x0y0"]   # counter-clockwise round the block


class PackedRing(Circling):
    """Circling, after its first step has packed every robot onto the ring round the
    block, in lane `lane` (0 unless told), bumper to bumper: each aisle of the ring is full
    and its front robot waits for room on the next one, a cycle no grant can undo."""

    lane = 0

    def act(self, observations):
        env = self.env
        if not getattr(self, "packed", False):
            self.packed = True
            fl, sim = env.floor, env._sumo
            places = [(e, p) for e in RING for p in np.arange(1.6, fl.length[fl.index[e]] - 0.3, 2.0)]
            assert len(places) == len(env.robots)
            for r, (e, p) in zip(env.robots, places):
                x, y = fl.lane_point(fl.index[e], self.lane, float(p))
                sim.vehicle.moveToXY(r.name, e, self.lane, float(x), float(y), keepRoute=0)
            sim.simulationStep()
            for r, (e, _) in zip(env.robots, places):
                k = RING.index(e)
                env._simulation.set_route(r, [fl.index[x] for x in (RING[k:] + RING[:k]) * 2][:6])
            env._simulation.read_state(env._state, env.robots, np.arange(len(env.robots)))
        return super().act(observations)


def ring_episode(tmp_path, monkeypatch, break_after, station_lanes=False):
    """The packed ring (in lane 1 with station_lanes, where nobody's station is on it: all
    are kept out of lane 0); the breaker and the station lanes' let-in after `break_after` s."""
    import sumo_env.station_lanes as station_lanes_module
    import sumo_env.zones as zones
    monkeypatch.setattr(zones, "BREAK_AFTER", break_after)
    monkeypatch.setattr(station_lanes_module, "BREAK_AFTER", break_after)
    layout = write_layout(tmp_path, "ring", grid={"columns": 2, "rows": 2, "spacing": 12.0},
                          aisles={"lanes": 2, "lane_width": 1.0, "speed": 1.0},
                          pickups={"K1": [[0, 0], [0, 1]]}, dropoffs={"M1": [[1, 1], [1, 0]]},
                          robots={"A": [[1, 0], [0, 0]]}, extra_starts={"spacing": 2.0})
    env = sumo_env.parallel_env(layout=layout, num_robots=16, seed=0, safety="shield", max_time=300,
                                stranded_after=60.0, station_lanes=station_lanes)
    controller = PackedRing(env)
    controller.lane = 1 if station_lanes else 0
    try:
        records, watch = run_watched(env, controller, 2_000_000_000)
        ring_junctions = {env.floor.node_ids[int(env.floor.to_node[env.floor.index[e]])] for e in RING}
        junctions = {j["junction"]: j for j in env.junction_records() if j["junction"] in ring_junctions}
        return records, watch, env._zones.detours, junctions, env.time
    finally:
        env.close()


def test_a_ring_of_robots_around_a_block_is_found_and_broken(tmp_path, monkeypatch):
    """Sixteen robots fill the ring round a block and each wants the next aisle. With the
    gridlock breaker off they stand for good (the watchdog flags them all); with it, one
    robot is sent another way and the ring moves again."""
    records, _, detours, junctions, duration = ring_episode(tmp_path, monkeypatch, break_after=1e9)
    assert detours == 0 and records["stranded"].all()
    assert records["stranded_in_gridlock"].all()  # the watch sees the ring as a gridlock
    # while the ring stands, each of its junctions stands free and its front robot waits there for room
    assert len(junctions) == 4 and all(j["free_wait_s"] >= records["gridlock_time"].min() for j in junctions.values())
    assert all(j["free_wait_s"] + j["held_s"] <= duration for j in junctions.values())
    records, watch, detours, _, _ = ring_episode(tmp_path, monkeypatch, break_after=10.0)
    assert detours >= 1
    assert not records["stranded"].any(), records[["robot", "longest_standstill"]].to_string()
    assert not records["stranded_in_gridlock"].any()
    assert not records["collision"].any() and watch.max_inside == 1


def test_with_station_lanes_a_ring_in_lane_1_is_found_and_broken(tmp_path, monkeypatch):
    """The packed ring in lane 1, every robot kept out of lane 0 (nobody's station is on
    it). With the breaker and the let-in off the robots stand for good; with both on
    (after 10 s) the ring moves again and nobody collides. (Here the breaker does it: all
    robots of the ring are let into the empty lane 0 at once, where it stands as full.)"""
    records, _, detours, _, _ = ring_episode(tmp_path, monkeypatch, break_after=1e9, station_lanes=True)
    assert detours == 0 and records["stranded_in_gridlock"].all()
    records, watch, detours, _, _ = ring_episode(tmp_path, monkeypatch, break_after=10.0, station_lanes=True)
    assert not records["stranded_in_gridlock"].any(), records[["robot", "longest_standstill"]].to_string()
    assert not records["collision"].any() and watch.max_inside == 1


def test_a_full_station_queue_keeps_junctions_clear(tmp_path):
    """Twelve robots for one pick-up station: the queue backs up along its aisle, never into
    the junction before it, and every robot is served."""
    env = sumo_env.parallel_env(layout="tiny", num_robots=12, seed=0, safety="shield")
    try:
        records, watch = run_watched(env, TrackingController(), 2_000_000_001)
    finally:
        env.close()
    assert records["success"].all() and not records["collision"].any()
    assert watch.max_inside == 1
    assert records["longest_zone_wait"].max() > 0
    assert records["gridlock_time"].sum() == 0  # a queue behind a station is not a gridlock


@pytest.mark.parametrize("k, rules", [(k, {}) for k in range(20)] + [(k, SHIELD_OFF) for k in range(4)])
def test_tracking_under_the_shield_never_collides_on_random_floors(tmp_path, k, rules):
    """20 floors drawn at random, 1-3 lanes, aisles removed, 1-2 pick-ups and drop-offs,
    10-60 robots, under the shield with its rules (least slack first, station lanes, whose
    robots moved out of lane 0 change lanes only as SUMO's safe lane change allows, and exit
    first): no collision, never two robots in a junction, nobody in a junction it does not
    hold (Watch checks the last two at every step). Four of them again with none of its rules."""
    from agents.studies.shield import random_env
    env = random_env(1000 + k, tmp_path, safety="shield", **rules)
    try:
        records, watch = run_watched(env, TrackingController(), 2_000_000_000 + k)
    finally:
        env.close()
    assert not records["collision"].any(), records[records["collision"]].to_string()
    assert watch.max_inside <= 1
    # (how many are delivered, and gridlocks on crowded small floors, are figures of
    # `python -m agents.shield`, not a promise this test makes)


def test_the_gridlock_watch_sees_the_exit_a_detour_gave(tmp_path, monkeypatch):
    """The robot the breaker sends another way waits, from that step on, for its new exit:
    the wait graph the watch builds uses every waiting robot's exit as its route has it now
    (an earlier version kept the exit from before the detour for that step)."""
    import sumo_env.zones as zones
    seen = {"steps": 0, "detoured": 0}
    watch = zones.Zones._watch

    def checked(self, st, live, on_floor, view, room, waiting, exits, held_back):
        now = self._exit_of(self._arrays, waiting, st["edge"][waiting])
        assert (exits == now).all()
        seen["steps"] += 1
        seen["detoured"] += int((self.detour_edge[waiting] >= 0).sum())
        return watch(self, st, live, on_floor, view, room, waiting, exits, held_back)

    update = zones.Zones.update

    def keeping_arrays(self, st, arrays, *args):
        self._arrays = arrays
        return update(self, st, arrays, *args)

    monkeypatch.setattr(zones.Zones, "_watch", checked)
    monkeypatch.setattr(zones.Zones, "update", keeping_arrays)
    _, _, detours, _, _ = ring_episode(tmp_path, monkeypatch, break_after=10.0)
    assert detours >= 1 and seen["steps"] > 0 and seen["detoured"] >= 1


def test_least_slack_first_grants_the_robot_nearest_to_its_deadline(tmp_path):
    """zone_order="slack" on the four-way case: of the robots waiting for the centre, each
    grant goes to the one with the least slack (deadline less the time it still needs), so
    the order differs from first come, first served; still one robot in it at a time."""
    layout = write_layout(tmp_path, "cross", grid={"columns": 3, "rows": 3, "spacing": 16.0},
                          pickups={"K1": [[2, 2], [2, 1]]}, dropoffs={"M1": [[0, 0], [0, 1]]},
                          robots={"A": [[0, 1], [1, 1]], "B": [[2, 1], [1, 1]], "C": [[1, 0], [1, 1]],
                                  "D": [[1, 2], [1, 1]]})
    orders = {}
    for order in ("arrival", "slack"):
        env = sumo_env.parallel_env(layout=layout, num_robots=4, seed=0, safety="shield", zone_order=order)
        chosen = []

        def check(*_):
            z = env._zones
            centre = int(env.floor.to_node[env.floor.index["x0y1-x1y1"]])
            holder = int(z.holder[centre])
            waiting = np.flatnonzero(z.asked == centre)
            if holder >= 0 and (not chosen or chosen[-1] != holder):
                chosen.append(holder)
                if order == "slack" and len(waiting):
                    assert z.slack[holder] <= z.slack[waiting].min() + 1e-9

        try:
            records, watch = run_watched(env, TrackingController(), 2_000_000_000)
            run_episode(env, TrackingController(), 2_000_000_000, on_step=check)
        finally:
            env.close()
        assert records["success"].all() and not records["collision"].any() and watch.max_inside == 1
        orders[order] = chosen[:4]
    assert sorted(orders["slack"]) == sorted(orders["arrival"]) == [0, 1, 2, 3]
    assert orders["slack"] != orders["arrival"], orders


def test_zone_order_is_checked_in_one_line():
    for kwargs, says in ((dict(safety="shield", zone_order="fastest"), "zone_order='fastest' is unknown"),
                         (dict(safety="none", zone_order="slack"), "rule of the shield")):
        with pytest.raises(sumo_env.ConfigError, match=says):
            sumo_env.parallel_env(layout="tiny", num_robots=2, seed=0, **kwargs)


def test_a_policy_trained_with_least_slack_first_is_compared_with_rules_in_their_own_settings():
    """zone_order is the shield's: tracking beside a slack-trained policy queues by slack too,
    and the planner, which runs without the shield, has no queue order to be refused."""
    from agents.training.config import make_config, make_env
    from agents.training.evaluation import rule_controller
    cfg = make_config({"layout": "tiny", "robots": 2, "safety": "shield", "zone_order": "slack"})
    for name, order in (("tracking", "slack"), ("tracking-balanced", "slack"), ("planner", "arrival")):
        _, env = rule_controller(name, cfg)
        try:
            assert env.zone_order == order
            assert env.exit_traffic == (name == "tracking-balanced")   # the balanced one reads the exits' traffic
        finally:
            env.close()
    from agents.training.config import ConfigError
    with pytest.raises(ConfigError, match="safety=none has none; use safety=shield or zone_order=arrival"):
        make_config({"layout": "tiny", "robots": 2, "zone_order": "slack"})


def test_a_policy_is_evaluated_under_another_junction_order_beside_tracking(tmp_path, capsys):
    """`agents.evaluate --zone-order arrival` runs the shield policy (trained least slack
    first) and tracking with the junction queue by arrival; on a policy trained without the
    shield it is refused in one line."""
    import pandas as pd
    from agents import evaluate
    out, pretrained = tmp_path / "ev.csv", Path(__file__).resolve().parents[1] / "agents" / "pretrained"
    assert evaluate.main(["--checkpoint", str(pretrained / "ddqn-shield.pt"), "--robots", "4", "--episodes", "1",
                          "--zone-order", "arrival", "--baseline", "tracking", "tracking-balanced", "--out", str(out)]) == 0
    said = capsys.readouterr().out
    assert "balanced tracking under the shield (first come first served" in said and "least slack" not in said
    rows = pd.read_csv(out)
    assert set(rows["controller"]) == {"ddqn", "tracking", "tracking-balanced"}
    assert set(rows["safety"]) == {"shield"} and set(rows["zone_order"]) == {"arrival"}   # the rows say how they ran
    assert evaluate.main(["--checkpoint", str(pretrained / "ddqn-paper.pt"), "--robots", "4", "--episodes", "1",
                          "--zone-order", "slack", "--out", str(tmp_path / "no.csv")]) == 2
    err = capsys.readouterr().err
    assert "trained with safety none; drop --zone-order" in err and err.strip().count("\n") == 0
    assert not (tmp_path / "no.csv").exists()


def test_a_ranked_policy_is_evaluated_with_balanced_ranks_and_a_compass_one_is_refused(tmp_path, capsys):
    """`agents.evaluate --route-actions balanced` ranks the shield policy's exits with equally
    short ways least full first, and the rows say so; a policy whose route actions are compass
    ways, or one that only ever took rank 0 (the bundled shield policy, balanced tracking's
    way), cannot be re-ranked so: one line, exit 2, nothing written. A policy that keeps to
    rank 0 can keep to the shortest way instead (shortest), and a ranked one cannot."""
    import pandas as pd
    from agents import evaluate
    from agents.training import checkpoint
    out, pretrained = tmp_path / "ev.csv", Path(__file__).resolve().parents[1] / "agents" / "pretrained"
    # a ranked policy: the bundled shield policy's weights (the same action layout) as if trained ranked
    payload = checkpoint.load(pretrained / "ddqn-shield.pt")
    assert payload["config"]["route_actions"] == "shortest-balanced"
    checkpoint.save(tmp_path / "ranked.pt", cfg={**payload["config"], "route_actions": "ranked"},
                    obs_size=payload["obs_size"], learner_state=payload["learner"], progress=payload["progress"],
                    policy_only=True)
    assert evaluate.main(["--checkpoint", str(tmp_path / "ranked.pt"), "--robots", "4", "--episodes", "1",
                          "--route-actions", "balanced", "--baseline", "tracking", "--out", str(out)]) == 0
    assert "equally short ways least full first" in capsys.readouterr().out
    rows = pd.read_csv(out).set_index("controller")["route_actions"]
    assert set(rows["ddqn"]) == {"balanced"} and set(rows["tracking"]) == {"compass"}
    assert evaluate.main(["--checkpoint", str(pretrained / "ddqn-paper.pt"), "--robots", "4", "--episodes", "1",
                          "--route-actions", "balanced", "--out", str(tmp_path / "no.csv")]) == 2
    err = capsys.readouterr().err
    assert "trained with compass ones; drop --route-actions" in err and err.strip().count("\n") == 0
    assert evaluate.main(["--checkpoint", str(pretrained / "ddqn-shield.pt"), "--robots", "4", "--episodes", "1",
                          "--route-actions", "balanced", "--out", str(tmp_path / "no.csv")]) == 2
    err = capsys.readouterr().err
    assert "trained with shortest-balanced ones; drop --route-actions" in err and err.strip().count("\n") == 0
    assert evaluate.main(["--checkpoint", str(tmp_path / "ranked.pt"), "--robots", "4", "--episodes", "1",
                          "--route-actions", "shortest-balanced", "--out", str(tmp_path / "no.csv")]) == 2
    err = capsys.readouterr().err
    assert "trained with shortest or shortest-balanced route actions" in err and "trained with ranked ones" in err
    assert not (tmp_path / "no.csv").exists()
    # one that keeps to balanced tracking's rank 0 keeps to the shortest way instead
    assert evaluate.main(["--checkpoint", str(pretrained / "ddqn-shield.pt"), "--robots", "4", "--episodes", "1",
                          "--route-actions", "shortest", "--out", str(out)]) == 0
    assert "equally short ways least full first" not in capsys.readouterr().out
    assert set(pd.read_csv(out).set_index("controller")["route_actions"]["ddqn"]) == {"shortest"}
