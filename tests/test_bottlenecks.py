"""python -m agents.bottlenecks: the junctions and stations that cap a floor under the shield."""
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd

import sumo_env
from agents.controllers.episode import run_episode
from agents.controllers.rules import TrackingController
from agents.studies.bottlenecks import (
    StationWatch, WayWatch, episode_tables, late_at_least, least_hold, run, station_table,
)

REPO = Path(__file__).resolve().parents[1]


def test_the_tables_add_up_to_the_episodes_records():
    env = sumo_env.parallel_env(layout="tiny", num_robots=3, seed=0, safety="shield")
    try:
        tables = run(env, [1_500_500_000, 1_500_500_001], top=50)
    finally:
        env.close()
    episodes, junctions, stations = tables["episodes"], tables["junctions"], tables["stations"]
    hours = episodes["duration_s"].sum() / 3600.0
    assert len(episodes) == 2 and (episodes["success"] == 1.0).all() and (episodes["gridlocked"] == 0).all()
    # a junction is held one grant at a time: grants an hour x seconds a grant = the share held
    assert ((junctions["held_share"] > 0) & (junctions["held_share"] <= 1)).all()
    np.testing.assert_allclose(junctions["grants_per_h"] * junctions["s_per_grant"] / 3600.0, junctions["held_share"])
    assert list(junctions["held_share"]) == sorted(junctions["held_share"], reverse=True)
    # free while waited at: a part of the episode, and never more than it was not held
    assert ((junctions["free_waiting_share"] >= 0) & (junctions["free_waiting_share"] <= 1 - junctions["held_share"] + 1e-9)).all()
    # every robot of each episode loaded at the pick-up and unloaded at the drop-off once
    assert set(stations["station"]) == {"K1", "M1"} and (stations["orders"] == 6).all()
    np.testing.assert_allclose(stations["services_per_h"] * hours, 6.0)
    assert (stations["delivered_share"] == 1.0).all()


def test_a_shift_counts_deliveries_an_hour():
    env = sumo_env.parallel_env(layout="tiny", num_robots=2, seed=0, safety="shield", lifelong=True, max_time=300.0)
    try:
        tables = run(env, [1_500_500_000], top=5)
        delivered = sum(r["deliveries"] for r in env.episode_records())
    finally:
        env.close()
    episodes = tables["episodes"]
    assert "success" not in episodes and episodes["duration_s"].tolist() == [300.0]
    assert delivered > 0 and episodes["deliveries_per_h"].tolist() == [delivered * 12.0]


def test_it_prints_and_writes_its_tables_and_refuses_a_bad_layout_in_one_line(tmp_path):
    cmd = [sys.executable, "-m", "agents.bottlenecks", "--layout", "tiny", "--robots", "2", "--episodes", "1"]
    done = subprocess.run(cmd + ["--controller", "tracking-balanced", "--csv", str(tmp_path / "out")], cwd=REPO,
                          capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    assert "junctions by held_share" in done.stdout and "stations:" in done.stdout
    assert "balanced tracking under the shield" in done.stdout
    assert set(pd.read_csv(tmp_path / "out" / "stations.csv")["station"]) == {"K1", "M1"}
    for name in ("episodes", "junctions", "stations"):   # every row says how its episodes ran
        rows = pd.read_csv(tmp_path / "out" / f"{name}.csv")
        assert (rows["layout"] == "tiny").all() and (rows["robots"] == 2).all()
        assert (rows["zone_order"] == "slack").all() and rows["station_lanes"].all() and (rows["station_admission"] == 0).all()
        assert (rows["controller"] == "tracking-balanced").all() and (rows["obstacles"] == "fixed").all()
        assert (rows["seeds"] == "validation").all() and rows["shift_s"].isna().all() and not rows["lifelong"].any()
    bad = subprocess.run(cmd[:3] + ["--layout", "nowhere", "--csv", str(tmp_path / "bad")], cwd=REPO,
                         capture_output=True, text=True, timeout=120)
    lines = [line for line in bad.stderr.splitlines() if line.strip()]
    assert bad.returncode == 2 and len(lines) == 1 and lines[0].startswith("error:"), bad.stderr
    assert not (tmp_path / "bad").exists()
    many = subprocess.run(cmd[:3] + ["--layout", "tiny", "--robots", "500"], cwd=REPO, capture_output=True,
                          text=True, timeout=120)
    assert many.returncode == 2 and "num_robots=500" in many.stderr and len(many.stderr.strip().splitlines()) == 1
    one = subprocess.run(cmd + ["--first-seed", "2000400003", "--csv", str(tmp_path / "one")], cwd=REPO,
                         capture_output=True, text=True, timeout=120)   # one episode of a study, looked into
    assert one.returncode == 0 and "1 episode from seed 2000400003" in one.stdout, one.stderr
    rows = pd.read_csv(tmp_path / "one" / "episodes.csv")
    assert rows["seed"].tolist() == [2000400003] and rows["seeds"].tolist() == ["from 2000400003"]
    assert rows["success_bound"].between(rows["success"], 1.0).all()


def test_bad_flags_and_an_unwritable_csv_folder_stop_before_the_run_in_one_line(tmp_path):
    a_file = tmp_path / "a_file"
    a_file.write_text("")
    (tmp_path / "taken" / "stations.csv").mkdir(parents=True)
    cases = [(["--shift", "600"], "add --lifelong"), (["--lifelong", "--shift", "inf"], "at most 86400"),
             (["--first-seed", "-1"], "--first-seed -1 must be at least"),
             (["--csv", str(a_file)], "is a file, not a folder"),
             (["--csv", str(tmp_path / "taken")], "stations.csv there is a folder"),
             (["--csv", str(a_file / "inside")], "cannot be made in")]
    for extra, says in cases:
        bad = subprocess.run([sys.executable, "-m", "agents.bottlenecks", "--layout", "tiny", "--robots", "2",
                              "--episodes", "1", *extra], cwd=REPO, capture_output=True, text=True, timeout=120)
        lines = [line for line in bad.stderr.splitlines() if line.strip()]
        assert bad.returncode == 2 and len(lines) == 1 and says in lines[0], (extra, bad.stderr)
        assert bad.stdout == "", extra   # refused before any episode ran
    assert list((tmp_path / "taken").iterdir()) == [tmp_path / "taken" / "stations.csv"]


def test_a_deadline_order_schedule_passes_robots_one_at_a_time():
    from agents.studies.bottlenecks import schedule_late
    # one robot every 5 s from t=0: the second due by 5 makes it, the third (also due by 5) not
    assert schedule_late([(0.0, 0.0), (0.0, 5.0), (0.0, 5.0)], 5.0) == 1
    # deadline order, not arrival order: the one due by 6 goes before the one due by 100
    assert schedule_late([(0.0, 100.0), (0.0, 6.0), (0.0, 11.0)], 5.0) == 0
    # nobody waits before the earliest it could get there; a faster junction leaves nobody late
    assert schedule_late([(20.0, 20.0), (0.0, 1.0)], 10.0) == 0 and schedule_late([(20.0, 20.0), (0.0, 1.0)], 21.0) == 1
    assert schedule_late([(0.0, 0.0), (0.0, 5.0), (0.0, 5.0)], 2.5) == 0
    assert schedule_late([], 5.0) == 0 and np.isnan(schedule_late([(0.0, 1.0)], float("nan")))


def test_missed_orders_are_booked_at_the_pick_up_or_after_it():
    # no slack at all: every robot that meets anyone on the way misses its deadline
    env = sumo_env.parallel_env(layout="tiny", num_robots=4, seed=0, safety="shield", deadline_factor=1.0,
                                deadline_slack=0.0)
    try:
        tables = run(env, [1_500_500_000, 1_500_500_001], top=5)
    finally:
        env.close()
    k = tables["stations"].set_index("station").loc["K1"]
    missed = round(k["orders"] * (1 - k["delivered_share"]))
    assert missed > 0 and k["missed_at_pickup"] + k["missed_after_pickup"] == missed
    # deadline order over the same loads misses no more at the pick-up than the order it served in
    assert 0 <= k["missed_in_load_order"] <= k["missed_at_pickup"]
    m = tables["stations"].set_index("station").loc["M1"]
    assert m["missed_at_pickup"] is pd.NA and m["exit_schedule_late"] is pd.NA
    assert k["entry_schedule_late"] >= 0 and k["exit_schedule_late"] >= 0


def test_loads_in_deadline_order_miss_only_what_the_instants_cannot_serve():
    from agents.studies.bottlenecks import missed_in_load_order
    due = pd.Series([10.0, 100.0, 20.0])
    # loaded at 5, 15 and 30 in the wrong order (the one due by 20 last): in deadline order none misses
    assert missed_in_load_order(pd.Series([5.0, 30.0, 15.0]), due) == 0
    # the first load comes after the earliest due: that order misses, and its instant goes to the next
    assert missed_in_load_order(pd.Series([12.0, 15.0, 30.0]), due) == 1
    # an order never loaded misses, whatever the order
    assert missed_in_load_order(pd.Series([5.0, np.nan, 15.0]), due) == 1
    assert missed_in_load_order(pd.Series([np.nan] * 3), due) == 3
    assert missed_in_load_order(pd.Series([], dtype=float), pd.Series([], dtype=float)) == 0


def test_a_station_is_starved_when_nobody_dwells_there_while_a_robot_bound_for_it_stands_on_its_aisle(monkeypatch):
    env = sumo_env.parallel_env(layout="tiny", num_robots=2, seed=0, safety="shield")
    try:
        env.reset(seed=1_500_500_000)
        k1 = env.floor.stations["K1"].edge
        watch = StationWatch(env)
        state = {"phase": ["loading", "to_pickup"], "pickup": ["K1", "K1"], "dropoff": ["M1", "M1"],
                 "edge": np.array([k1, k1]), "internal": np.array([False, False]), "speed": np.array([0.0, 0.0])}
        steps = [("loading", 0.0),      # one loads, one stands behind it: served, not starved
                 ("to_dropoff", 0.0),   # the first left, the second stands short of the load point: starved
                 ("to_dropoff", 1.0),   # the second drives up to it: neither
                 ("to_dropoff", 0.0)]   # and stands again: starved
        for first, second_speed in steps:
            monkeypatch.setattr(env, "fleet_state", lambda f=first, v=second_speed: {
                **state, "phase": [f, "to_pickup"], "speed": np.array([0.0, v])})
            watch.step()
        row = watch.row("K1")
    finally:
        env.close()
    assert row == {"serving_steps": 1, "served_robot_steps": 1, "starved_steps": 2,
                   "arrivals": 0, "arrivals_turned": 0, "departures": 0, "departures_turned": 0}


def test_robots_that_turn_round_onto_or_off_a_station_aisle_are_counted(monkeypatch):
    """Four robots in one step on tiny: two bound for K1 drive onto its aisle, one turning
    round at its entry junction (from the aisle's other direction), one straight on; two
    loaded there drive off it, one turning round at its exit junction, one turning right."""
    env = sumo_env.parallel_env(layout="tiny", num_robots=2, seed=0, safety="shield")
    try:
        env.reset(seed=1_500_500_000)
        i = env.floor.index
        k1, back, west, south = i["x1y2-x2y2"], i["x2y2-x1y2"], i["x0y2-x1y2"], i["x2y2-x2y1"]
        watch = StationWatch(env)
        before = np.array([back, west, k1, k1])
        after = np.array([k1, k1, back, south])
        for edge in (before, after, after):   # the third step: nobody moves, nothing more is counted
            monkeypatch.setattr(env, "fleet_state", lambda e=edge: {
                "phase": ["to_pickup", "to_pickup", "to_dropoff", "to_dropoff"], "pickup": ["K1"] * 4,
                "dropoff": ["M1"] * 4, "edge": e, "internal": np.zeros(4, dtype=bool), "speed": np.ones(4)})
            watch.step()
        stations = pd.DataFrame([{"station": "K1", "kind": "pick-up", "orders": 4, "services": 0, "delivered": 0,
                                  "serving_s": 0.0, "missed_at_pickup": 0, "missed_after_pickup": 0, "missed_in_load_order": 0,
                                  "entry_schedule_late": 0, "exit_schedule_late": 0, **watch.row("K1")}])
    finally:
        env.close()
    assert watch.row("K1")["arrivals"] == 2 and watch.row("K1")["arrivals_turned"] == 1
    assert watch.row("K1")["departures"] == 2 and watch.row("K1")["departures_turned"] == 1
    table = station_table(stations, 3600.0)
    assert table.loc[0, "arrived_turning_round"] == 0.5 and table.loc[0, "left_turning_round"] == 0.5


def test_no_robot_turns_round_onto_a_station_aisle_where_the_layout_forbids_it(tmp_path):
    """On paper with 12 robots some robot bound for K1 comes onto its aisle by turning round
    at x4y8; with aisles.no_turnarounds at K1's two junctions none does, and none leaves
    it so."""
    import yaml
    data = yaml.safe_load((REPO / "networks" / "layouts" / "paper.yaml").read_text())
    data["name"], data["aisles"]["no_turnarounds"] = "paper-k1-bn", [[4, 8], [5, 8]]
    (tmp_path / "k1.yaml").write_text(yaml.safe_dump(data))
    shares = {}
    for layout in ("paper", str(tmp_path / "k1.yaml")):
        env = sumo_env.parallel_env(layout=layout, num_robots=12, seed=0, safety="shield")
        try:
            _, _, stations = episode_tables(env, 5)
        finally:
            env.close()
        k1 = station_table(stations, 3600.0).set_index("station").loc["K1"]
        shares[layout] = (k1["arrived_turning_round"], k1["left_turning_round"])
    assert shares["paper"][0] > 0
    assert shares[str(tmp_path / "k1.yaml")] == (0.0, 0.0)


def test_robots_served_count_each_dwell_step_of_each_robot():
    env = sumo_env.parallel_env(layout="tiny", num_robots=3, seed=0, safety="shield")
    try:
        _, _, stations = episode_tables(env, 1_500_500_000)
        dwell = {"K1": env.layout.load_time, "M1": env.layout.unload_time}
        dt = env.step_length
    finally:
        env.close()
    stations = stations.set_index("station")
    for name, seconds in dwell.items():
        assert stations.loc[name, "served_robot_steps"] == stations.loc[name, "orders"] * seconds / dt
        assert stations.loc[name, "serving_steps"] <= stations.loc[name, "served_robot_steps"]


def test_a_junction_is_held_at_least_the_least_hold_of_each_crossing_the_robots_drove():
    """40 robots on paper, every one delivered: the crossings of the ways WayWatch recorded
    are the junctions' grants one for one, and each junction was held at least the sum of
    least_hold over them (the floor junction_bound counts with)."""
    env = sumo_env.parallel_env(layout="paper", num_robots=40, seed=0, safety="shield")
    try:
        ways = WayWatch(env)
        records = run_episode(env, TrackingController(), 1_500_500_000, on_step=ways.step)
        fl, rb = env.floor, env.layout.robot
        crossings, least = {}, {}
        for way in ways.ways:
            for e, f in zip(way, way[1:]):
                j = fl.node_ids[fl.to_node[e]]
                crossings[j] = crossings.get(j, 0) + 1
                least[j] = least.get(j, 0.0) + float(least_hold(fl.via[e, list(fl.out[e]).index(f)], rb, env.step_length))
        held = {r["junction"]: (r["grants"], r["held_s"]) for r in env.junction_records() if r["grants"]}
    finally:
        env.close()
    assert (records["outcome"] == "delivered").all()
    assert {j: g for j, (g, _) in held.items()} == crossings
    assert all(held[j][1] >= least[j] - 1e-9 for j in held), {j: (held[j][1], least[j]) for j in held if held[j][1] < least[j]}
    assert np.isclose(float(least_hold(np.array(5.0), rb, 1.0)), 8.0)   # 0.2 + 5 + 1 m at 1 m/s, 1 s to speed up: 7.2 s, in whole steps


def test_late_at_least_counts_what_one_junction_cannot_pass_in_time():
    assert late_at_least([]) == 0
    assert late_at_least([(5.0, 5.0), (10.0, 5.0), (15.0, 5.0)]) == 0      # back to back, each just in time
    assert late_at_least([(12.0, 5.0), (5.0, 5.0), (10.0, 5.0)]) == 1      # 15 s of holds due by 12: 3 s over
    assert late_at_least([(4.0, 2.0)] * 5) == 3                            # 10 s due by 4: 6 s over, 2 s each


def test_no_episode_delivers_more_than_its_junction_bound():
    """Deadlines with no slack at 160 robots: the bound says some junction cannot pass its
    robots in time, names it, and the episode delivers no more than it allows."""
    env = sumo_env.parallel_env(layout="paper", num_robots=160, seed=0, safety="shield", deadline_factor=1.0,
                                deadline_slack=60.0)
    try:
        records, _, _ = episode_tables(env, 1_500_500_000)
    finally:
        env.close()
    bound = records["success_bound"].iloc[0]
    assert bound < 1.0 and records["bound_junction"].iloc[0].startswith("x")
    assert (records["outcome"] == "delivered").mean() <= bound
