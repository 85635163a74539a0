"""The environment on real libsumo runs: API, collisions, shield, idle time, determinism."""
import numpy as np
import pytest
from pettingzoo.test import parallel_api_test

from agents.controllers.rules import TrackingController
from agents.controllers.episode import run_episode
from sumo_env import OBS_SIZE, ConfigError
from sumo_env.actions import encode

ACCELERATE, HOLD, DECELERATE, STOP = range(4)
EAST = 1


@pytest.mark.parametrize("robots", [1, 4, 20])
def test_parallel_api(make_env, robots):
    env = make_env(layout="paper", num_robots=robots, seed=1)
    parallel_api_test(env, num_cycles=300)


def test_continuous_variant_api(make_env):
    env = make_env(layout="tiny", num_robots=2, seed=0, action_type="continuous")
    parallel_api_test(env, num_cycles=100)


def test_observation_is_fixed_size_float32_with_mask(make_env):
    env = make_env(layout="paper", num_robots=4, seed=0)
    obs, _ = env.reset(seed=0)
    for o in obs.values():
        assert o["observation"].shape == (OBS_SIZE,) and o["observation"].dtype == np.float32
        assert o["action_mask"].shape == (48,) and o["action_mask"].any()
    # A starts heading east on the top row: no aisle to the north at the junction ahead
    m = obs["A"]["action_mask"].reshape(4, 3, 4)
    assert m[:, :, 0].sum() == 0 and m[:, 0, 1].all()
    # on lane 0 of two: left allowed, right not
    assert m[0, 1].any() and not m[0, 2].any()


def drive_east_into_obstacle(env, steps=120):
    """tiny: robot A heads north from [0,0]; turn east twice into the obstacle aisle."""
    env.reset(seed=0)
    infos = {}
    for _ in range(steps):
        if not env.agents:
            break
        _, _, term, trunc, infos = env.step({"A": encode(ACCELERATE, 0, EAST)})
    return infos


def test_collision_with_parked_obstacle_fails_the_task(make_env):
    env = make_env(layout="tiny", num_robots=1, seed=0, safety="none")
    infos = drive_east_into_obstacle(env)
    rec = env.episode_records()[0]
    assert rec["outcome"] == "collision" and rec["collided_with"] == "Z1"
    assert not rec["success"] and env.agents == []
    assert infos["A"]["metrics"]["collision"]


@pytest.mark.parametrize("penalty", [-20.0, -100.0])
def test_collision_penalty_is_the_collision_event(make_env, penalty):
    env = make_env(layout="tiny", num_robots=1, seed=0, safety="none", reward="shaped", collision_penalty=penalty)
    infos = drive_east_into_obstacle(env)
    assert infos["A"]["metrics"]["outcome"] == "collision"
    assert infos["A"]["reward_terms"]["events"] == penalty
    assert env.episode_records()[0]["reward_events"] == penalty


@pytest.mark.parametrize("bad", [{"collision_penalty": 5.0}, {"collision_penalty": True},
                                 {"collision_penalty": -50.0, "reward": "paper"}])
def test_collision_penalty_bad_values(make_env, bad):
    with pytest.raises(ConfigError, match="collision_penalty"):
        make_env(layout="tiny", num_robots=1, seed=0, **bad)


def near_robot_steps(env, seed=1500500000):
    """Tracking on `env` under the shield: each robot step's near-robot term, in order."""
    observations, _ = env.reset(seed=seed)
    controller, terms = TrackingController(), []
    while env.agents:
        stepped, _, _, _, infos = env.step(controller.act(observations))
        terms += [infos[a]["reward_terms"]["near_robot"] for a in sorted(infos)]
        observations = {a: stepped[a] for a in env.agents}
    return np.array(terms)


def test_near_robot_weight_scales_the_near_robot_term(make_env):
    """The weight scales the penalty and nothing else: tracking drives the same way."""
    base, off, double = (near_robot_steps(make_env(layout="paper", num_robots=40, seed=0, safety="shield",
                                                   reward="shaped", near_robot_weight=w)) for w in (1.0, 0.0, 2.0))
    assert (base < 0).any() and len(base) == len(off) == len(double)
    assert (off == 0).all() and np.array_equal(double, 2 * base)


@pytest.mark.parametrize("bad", [{"near_robot_weight": -0.5}, {"near_robot_weight": True},
                                 {"near_robot_weight": "0"}, {"near_robot_weight": 0.0, "reward": "paper"}])
def test_near_robot_weight_bad_values(make_env, bad):
    with pytest.raises(ConfigError, match="near_robot_weight"):
        make_env(layout="tiny", num_robots=1, seed=0, **bad)


def test_shield_stops_short_of_the_obstacle(make_env):
    env = make_env(layout="tiny", num_robots=1, seed=0, safety="shield")
    drive_east_into_obstacle(env)
    assert env.agents == ["A"] and env.robots[0].outcome == "running"
    st = env._state
    assert env.floor.edge_ids[st["edge"][0]] == "x1y1-x2y1"
    assert st["speed"][0] == 0.0
    obstacle_front = env.floor.length[st["edge"][0]] / 2 + 0.5 - 1.0  # obstacle rear bumper
    assert st["pos"][0] < obstacle_front


def test_idle_time_counts_time_held_still(make_env):
    env = make_env(layout="tiny", num_robots=1, seed=0)
    env.reset(seed=0)
    for _ in range(3):
        env.step({"A": encode(ACCELERATE, 0, EAST)})
    for _ in range(7):
        env.step({"A": encode(STOP, 0, EAST)})
    for _ in range(3):
        env.step({"A": encode(ACCELERATE, 0, EAST)})
    assert env.record(env.robots[0])["idle_time"] == pytest.approx(7.0)


def test_tracking_controller_delivers_all_four_on_paper(make_env):
    controller = TrackingController()
    env = make_env(layout="paper", num_robots=4, seed=0, safety=controller.safety)
    records = run_episode(env, controller, seed=0)
    assert list(records["robot"]) == ["A", "B", "C", "D"]
    assert records["success"].all()
    assert (records["completion_time"] > 0).all() and (records["completion_time"] <= records["deadline"]).all()


def test_every_robot_drives_at_the_robots_full_speed_and_the_way_it_drives_is_measured(make_env):
    """The robots are machines of one type: every one has SUMO speed factor 1 (SUMO's
    default speedDev of 0.1 would draw each a factor from 0.8 to 1.2, so that some drove
    at 0.8 m/s where the robot spec says 1), and so alone on its way a robot under the
    tracking controller drives its shortest way at full speed. The way's length counts
    every internal lane of a junction crossing (SUMO splits a left turn or a turn-round
    at an internal junction into two), so the distance it drives is its task distance to
    within the lanes it turns from, and it finishes within a few seconds (starting and
    docking) of its free-flow time."""
    import libsumo
    from sumo_env.fleet import free_time
    env = make_env(layout="paper", num_robots=40, seed=0, safety="shield")
    env.reset(seed=2)
    assert {libsumo.vehicle.getSpeedFactor(r.name) for r in env.robots} == {1.0}
    assert libsumo.vehicletype.getSpeedDeviation("agv") == 0.0
    fl = env.floor   # a left turn at an inner junction (4 m across): two internal lanes, over 4 m in all
    assert fl.via[fl.index["x8y0-x8y1"], 3] > 4.0 and fl.out[fl.index["x8y0-x8y1"], 3] == fl.index["x8y1-x7y1"]
    lone = make_env(layout="paper", num_robots=1, seed=0, safety="shield")
    for seed in range(4):
        r = run_episode(lone, TrackingController(), seed=seed).iloc[0]
        assert r["success"] and r["idle_time"] == 0
        assert 0 <= r["distance"] - r["task_distance"] < 0.03 * r["task_distance"]
        assert 0 <= r["completion_time"] - free_time(lone.layout, r["distance"]) <= 6


def random_episode(env, seed, steps=150):
    rng = np.random.default_rng(seed)
    trace = []
    obs, _ = env.reset(seed=seed)
    for _ in range(steps):
        if not env.agents:
            break
        acts = {a: int(rng.choice(np.flatnonzero(obs[a]["action_mask"]))) for a in env.agents}
        obs, rew, *_ = env.step(acts)
        trace.append((sorted(rew.items()), {a: o["observation"].tobytes() for a, o in obs.items()}))
    return trace, env.episode_records()


def test_same_seed_same_episode(make_env):
    env = make_env(layout="paper", num_robots=12, seed=3)
    a = random_episode(env, seed=5)
    b = random_episode(env, seed=5)
    c = random_episode(env, seed=6)
    assert a[0] == b[0] and a[1] == b[1]
    assert a[0] != c[0]


def test_reward_terms_in_infos_sum_to_reward(make_env):
    for mode in ("paper", "shaped"):
        env = make_env(layout="tiny", num_robots=2, seed=0, reward=mode)
        env.reset(seed=0)
        _, rew, _, _, infos = env.step({a: encode(ACCELERATE, 0, EAST) for a in env.agents})
        for a in rew:
            assert rew[a] == pytest.approx(sum(infos[a]["reward_terms"].values()))
        env.close()


def test_shaped_progress_rewards_driving_towards_the_target(make_env):
    from agents.controllers.rules import shortest_direction
    env = make_env(layout="tiny", num_robots=1, seed=0, reward="shaped")
    obs, _ = env.reset(seed=0)
    gained = []
    for _ in range(10):
        d = shortest_direction(obs["A"]["observation"], obs["A"]["action_mask"])
        obs, _, _, _, infos = env.step({"A": encode(ACCELERATE, 0, d)})
        gained.append(infos["A"]["reward_terms"]["progress"])
    assert gained[-1] > 0.5  # at full speed on the shortest way: about +1 per step


def test_rgb_render(make_env):
    env = make_env(layout="tiny", num_robots=2, seed=0, render_mode="rgb_array")
    env.reset(seed=0)
    frame = env.render()
    assert frame.ndim == 3 and frame.shape[2] == 3 and frame.dtype == np.uint8
    assert frame.std() > 0


@pytest.mark.parametrize("kwargs, needle", [
    ({"num_robots": 100000}, "start places"),
    ({"num_robots": 0}, "num_robots"),
    ({"safety": "maybe"}, "safety"),
    ({"reward": "dense"}, "reward"),
    ({"action_type": "multi"}, "action_type"),
    ({"allocator": "random"}, "allocator"),
    ({"step_length": 0}, "step_length"),
])
def test_bad_options_are_named(make_env, kwargs, needle):
    with pytest.raises(ConfigError, match=needle) as exc:
        make_env(layout="tiny", **kwargs)
    assert "\n" not in str(exc.value)


def test_human_render_needs_a_display(make_env, monkeypatch):
    monkeypatch.delenv("DISPLAY", raising=False)
    with pytest.raises(ConfigError, match="display"):
        make_env(layout="tiny", render_mode="human")


def test_allocators_assign_every_task_once(make_env):
    from sumo_env.tasks import allocate
    cost = np.array([[1.0, 5.0, 9.0], [1.0, 2.0, 9.0], [9.0, 9.0, 1.0]])
    assert sorted(allocate(cost, "optimal")) == [0, 1, 2]
    assert list(allocate(cost, "optimal")) == [0, 1, 2]
    assert list(allocate(cost, "nearest")) == [0, 1, 2]
    greedy_bad = np.array([[1.0, 2.0], [1.0, 100.0]])
    assert list(allocate(greedy_bad, "nearest")) == [0, 1]   # robot 0 grabs task 0 first
    assert list(allocate(greedy_bad, "optimal")) == [1, 0]   # the optimum leaves it to robot 1


def test_random_obstacles_move_per_seed_and_keep_stations_reachable(make_env):
    env = make_env(layout="paper", num_robots=4, seed=0, obstacles="random")
    env.reset(seed=1)
    first = dict(env.obstacles)
    env.reset(seed=2)
    assert env.obstacles != first and len(env.obstacles) == len(env.layout.obstacles)
    stations = [s.edge for s in env.floor.stations.values()]
    assert np.isfinite(env.routes.cost[:, stations]).all()


def test_robot_robot_collisions_end_both_tasks(make_env):
    env = make_env(layout="paper", num_robots=40, seed=0, safety="none")
    rng = np.random.default_rng(0)
    obs, _ = env.reset(seed=0)
    while env.agents:
        obs, *_ = env.step({a: int(rng.choice(np.flatnonzero(obs[a]["action_mask"]))) for a in env.agents})
    rec = {r["robot"]: r for r in env.episode_records()}
    hits = [r for r in rec.values() if r["outcome"] == "collision" and r["collided_with"] in rec]
    assert hits, "random driving without the shield should make robots collide"
    for r in hits:
        assert rec[r["collided_with"]]["outcome"] == "collision"


def test_watchdog_flags_a_robot_stuck_behind_an_obstacle(make_env):
    """A constructed blockage: under the shield, robot A keeps asking to drive east into the
    obstacle's aisle and stands behind Z1 for good. Holding its task without moving for
    longer than `stranded_after`, it is flagged as stranded (and the time is recorded)."""
    env = make_env(layout="tiny", num_robots=1, seed=0, safety="shield", stranded_after=30.0)
    drive_east_into_obstacle(env, steps=120)
    rec = env.record(env.robots[0])
    assert rec["outcome"] == "running" and rec["stranded"]
    assert rec["longest_standstill"] >= 30.0


def test_watchdog_leaves_a_delivering_fleet_alone(make_env):
    """The tracking controller's fleet on paper waits at junctions and dwells at stations,
    but never for a minute: nobody is flagged."""
    env = make_env(layout="paper", num_robots=4, seed=0, safety="shield")
    records = run_episode(env, TrackingController(), seed=0)
    assert records["success"].all()
    assert not records["stranded"].any() and (records["longest_standstill"] < 60).all()


class WaitForTheNext:
    """A constructed gridlock: robot k drives only once robot k+1 (in a cycle) has moved,
    the wait-for cycle a fleet falls into when each robot waits for space another holds.
    A robot outside the cycle drives as the tracking controller does."""

    name = "wait_for_the_next"

    def __init__(self, env, cycle):
        self.env, self.cycle, self.tracking = env, cycle, TrackingController()

    def act(self, observations):
        actions = self.tracking.act(observations)
        speed = self.env.fleet_state()["speed"]
        for k, agent in enumerate(self.cycle):
            nxt = self.env.agent_index[self.cycle[(k + 1) % len(self.cycle)]]
            if agent in actions and speed[nxt] < 0.05:
                actions[agent] = encode(STOP, 0, actions[agent] % 4)
        return actions


def test_watchdog_flags_a_constructed_gridlock(make_env):
    env = make_env(layout="paper", num_robots=4, seed=0, safety="shield", stranded_after=60.0, max_time=150)
    records = run_episode(env, WaitForTheNext(env, ["A", "B", "C"]), seed=0).set_index("robot")
    # A, B and C wait on each other for the whole episode, D drives on
    assert records.loc[["A", "B", "C"], "stranded"].all()
    assert (records.loc[["A", "B", "C"], "longest_standstill"] >= 140).all()
    assert not records.loc["D", "stranded"]


def test_a_robot_that_moves_on_along_its_route_keeps_sumos_route(make_env):
    """A robot that drives onto the next aisle of its route with two more of it ahead keeps
    SUMO's route (no setRoute); ours stays what SUMO drives from the robot's place on."""
    from agents.controllers.rules import TrackingController
    env = make_env(layout="paper", num_robots=20, seed=3, safety="shield")
    obs, _ = env.reset(seed=3)
    ctl, sim = TrackingController(), env._sumo
    calls = {"set": 0, "kept": 0}
    set_route, move_on = env._simulation.set_route, env._simulation.move_on
    env._simulation.set_route = lambda r, edges: (calls.__setitem__("set", calls["set"] + 1), set_route(r, edges))[1]
    env._simulation.move_on = lambda r: (calls.__setitem__("kept", calls["kept"] + 1), move_on(r))[1]
    try:
        for _ in range(120):
            obs, *_ = env.step(ctl.act(obs))
            obs = {a: obs[a] for a in env.agents}
            for a in env.agents:
                r = env.robots[env.agent_index[a]]
                sumo_route = sim.vehicle.getRoute(a)
                assert list(sumo_route[r.route_offset:]) == [env.floor.edge_ids[e] for e in r.route]
                assert sim.vehicle.getRouteIndex(a) >= r.route_offset
    finally:
        env._simulation.set_route, env._simulation.move_on = set_route, move_on
    assert calls["kept"] > 0 and calls["set"] > 0


def test_a_speed_is_sent_to_sumo_only_when_it_changes(make_env):
    """SUMO keeps a speed set by setSpeed until another is set, so a robot told to stand
    still gets setSpeed once, not every step; a new command is sent at once."""
    from sumo_env.actions import encode
    env = make_env(layout="paper", num_robots=4, seed=0, safety="shield")
    obs, _ = env.reset(seed=0)
    sent = []
    set_speed = env._sumo.vehicle.setSpeed
    env._sumo.vehicle.setSpeed = lambda name, v: (sent.append((name, v)), set_speed(name, v))[1]
    try:
        stop = {a: encode(3, 0, int(np.flatnonzero(o["action_mask"])[0] % 4)) for a, o in obs.items()}
        obs, *_ = env.step(stop)
        first = len(sent)
        assert first == 4 and all(v == 0.0 for _, v in sent)
        for _ in range(3):
            env.step({a: stop[a] for a in env.agents})
        assert len(sent) == first     # still standing: nothing new to send
        go = {a: encode(0, 0, stop[a] % 4) for a in env.agents}
        env.step(go)
        assert len(sent) == first + 4 and all(v > 0 for _, v in sent[first:])
    finally:
        env._sumo.vehicle.setSpeed = set_speed
