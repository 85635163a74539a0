"""The robot ahead on a robot's own line of travel (lane_ahead=True) and the yielding rule,
which drives a fleet without the shield on what each robot observes."""
import numpy as np
import pytest
import torch

from agents.controllers.episode import run_episode
from agents.controllers.rules import YieldingController, shortest_direction
from sumo_env import kernels
from sumo_env.actions import encode


def test_lane_ahead_of_hand_made_places():
    # robot 0 heads east at 1 m/s; 1 is ahead on its line (0.5 m aside), 2 nearer but in the
    # next lane (1 m aside), 3 behind, 4 ahead but beyond the 10-m range
    pos = np.array([[0.0, 0.0], [3.0, 0.5], [2.0, -1.0], [-2.0, 0.0], [11.0, 0.0]])
    heading = np.array([[1.0, 0.0]] * 5)
    vel = np.array([[1.0, 0.0], [0.25, 0.0], [1.0, 0.0], [1.0, 0.0], [0.0, 0.0]])
    ahead, closing = kernels.lane_ahead(pos, heading, vel, 10.0, 0.8)
    assert ahead[0] == 3.0 and closing[0] == 0.75
    assert ahead[3] == 2.0 and closing[3] == 0.0     # robot 3 sees robot 0
    assert ahead[1] == 8.0                           # robot 1 sees robot 4 (0.5 m aside)
    assert np.isinf(ahead[2]) and np.isinf(ahead[4])   # 2's line is clear; 4 is the front one


def test_lane_ahead_is_the_leader_sumo_names(make_env):
    """Appended after every other feature, the others unchanged; on an aisle its distance is
    SUMO's own leader's (getLeader's gap to the leader's rear plus the minimum gap, and a robot
    length from centre to centre) wherever the two drive the same way."""
    from agents.controllers.rules import TrackingController
    plain = make_env(layout="paper", num_robots=40, seed=0)
    env = make_env(layout="paper", num_robots=40, seed=0, lane_ahead=True)
    assert env.feature_names[-2:] == ("lane_ahead_distance", "lane_ahead_closing")
    obs, _ = env.reset(seed=5)
    plain_obs, _ = plain.reset(seed=5)
    for a in obs:
        np.testing.assert_array_equal(obs[a]["observation"][:-2], plain_obs[a]["observation"])
    rb, sumo, checked = env.layout.robot, env._sumo, 0
    controller = TrackingController()
    for _ in range(150):
        obs, *_ = env.step(controller.act(obs))
        obs = {a: obs[a] for a in env.agents}   # the robots still on the floor
        for a, o in obs.items():
            leader = sumo.vehicle.getLeader(a, 6.0)
            if not leader or sumo.vehicle.getLaneID(a) != sumo.vehicle.getLaneID(leader[0]):
                continue
            if sumo.vehicle.getLaneID(a).startswith(":") or abs(sumo.vehicle.getAngle(a) - sumo.vehicle.getAngle(leader[0])) > 1:
                continue   # on a junction, or turned aside (changing lanes): another line of travel
            expected = leader[1] + rb.min_gap + rb.length
            if expected >= env.sensor_range:
                continue
            assert o["observation"][-2] * env.sensor_range == pytest.approx(expected, abs=1e-3), a
            checked += 1
    assert checked > 100


def test_a_wrong_lane_ahead_value_is_named(make_env):
    from sumo_env import ConfigError
    with pytest.raises(ConfigError, match="lane_ahead='yes' must be true or false"):
        make_env(layout="tiny", num_robots=1, lane_ahead="yes")


def test_yielding_needs_its_features(make_env):
    env = make_env(layout="tiny", num_robots=1, junction_windows=True)
    with pytest.raises(ValueError, match="lane_ahead=True"):
        YieldingController(env)


def _observation(env, **features):
    x = np.zeros(len(env.feature_names), dtype=np.float32)
    x[env.feature_names.index("robot_q1_distance")] = x[env.feature_names.index("robot_q4_distance")] = 2.0
    for name, value in features.items():
        x[env.feature_names.index(name)] = value
    return x


def test_a_tie_at_a_junction_lets_one_go(make_env):
    """Two robots that would reach a junction at the same moment each see the other as
    arriving no later: a fixed rule lets one go (across: the one driving east or west; head
    on: the one driving north or east); a foe that is earlier, or on the junction, is waited for."""
    env = make_env(layout="paper", num_robots=2, safety="none", **YieldingController.env_options)
    controller = YieldingController(env)

    def waits(x):   # one robot's observation
        return bool(controller._must_wait(x[None])[0])
    held = dict(junction_clear_wait=0.5, junction_foe_distance=0.05, junction_foe_eta_gap=0.0)
    east, north, west, south = (dict(heading_east=1.0), dict(heading_north=1.0), dict(heading_east=-1.0),
                                dict(heading_north=-1.0))
    assert not waits(_observation(env, junction_foe_side=1.0, **held, **east))     # across
    assert waits(_observation(env, junction_foe_side=-1.0, **held, **north))
    for heading, goes in ((east, True), (north, True), (west, False), (south, False)):   # head on
        assert waits(_observation(env, junction_foe_side=0.0, **held, **heading)) is not goes
    earlier = {**held, "junction_foe_eta_gap": -0.1}
    assert waits(_observation(env, junction_foe_side=1.0, **earlier, **east))
    on_it = {**held, "junction_foe_distance": 0.0}
    assert waits(_observation(env, junction_foe_side=0.0, **on_it, **east))
    assert not waits(_observation(env, **east))   # a clear junction


def test_the_rule_enters_a_junction_only_with_room_beyond_it(make_env):
    """A robot 1.5 m before its junction whose shortest exit lane is full stops short of the
    junction; standing there, it takes the shortest way on through an exit with room, and
    with no exit that has room it waits. A free exit lets it drive on."""
    env = make_env(layout="paper", num_robots=2, safety="none", **YieldingController.env_options)
    controller, sp, sensor = YieldingController(env), env.layout.spacing, env.sensor_range
    free = {f"exit_{k}_room": 2.0 for k in range(4)}
    ways = dict(route_detour_north=0.0, route_detour_east=0.5, route_detour_south=2.5, route_detour_west=2.5,
                heading_north=1.0, lane_ahead_distance=2.0)

    def act(speed, at=1.5, **room):   # (speed command, route) for one robot `at` m before the junction
        x = _observation(env, junction_distance=at / sp, speed=speed, **ways, **{**free, **room})
        a = int(controller.actions(x[None])[0])
        return a // 12, a % 4
    assert act(1.0) == (0, 0)                              # room: on at full speed, north
    assert act(1.0, exit_0_room=0.5 / sensor) == (2, 0)    # full: brakes so as to stop 1 m short
    assert act(0.0, at=1.0, exit_0_room=0.0) == (0, 1)     # standing there: east, which has room
    speed, route = act(0.0, at=1.0, exit_0_room=0.0, exit_1_room=0.0)
    assert route == 0 and speed != 0                       # no exit with room (on its ways): it waits


def test_yielding_drives_a_crowd_without_the_shield(make_env):
    """40 robots on paper under safety none: the rule delivers nearly all and none collides,
    where the same robots at full speed on the same ways collide."""
    env = make_env(layout="paper", num_robots=40, safety="none", **YieldingController.env_options)
    records = run_episode(env, YieldingController(env), seed=1_500_700_003)
    assert (records.outcome == "collision").sum() == 0
    assert (records.outcome == "delivered").mean() >= 0.95

    class FullSpeed:
        name = "full speed"

        def act(self, observations):
            return {a: encode(0, 0, shortest_direction(o["observation"], o["action_mask"])) for a, o in observations.items()}
    records = run_episode(env, FullSpeed(), seed=1_500_700_003)
    assert (records.outcome == "collision").sum() >= 5


def test_the_teacher_keys_are_refused_without_what_the_rule_reads():
    from agents.training.config import ConfigError, make_config
    with pytest.raises(ConfigError, match="explore_teacher=yielding .* junction_windows=true, lane_ahead=true, exit_room=true"):
        make_config(overrides={"explore_teacher": "yielding"})
    with pytest.raises(ConfigError, match="teacher_margin=1.0 .* compile=false"):
        make_config(overrides={"teacher_margin": 1.0, "junction_windows": True, "lane_ahead": True, "exit_room": True,
                               "compile": True})
    with pytest.raises(ConfigError, match="algo ddqn/dqn"):
        make_config(overrides={"algo": "td3", "explore_teacher": "yielding", "junction_windows": True,
                               "lane_ahead": True, "exit_room": True})
    with pytest.raises(ConfigError, match="explore_teacher='copy' is unknown"):
        make_config(overrides={"explore_teacher": "copy"})


def test_without_a_mask_the_rule_acts_as_with_it(make_env):
    """The learner's replay keeps no mask of s: the moves the observation implies give the
    same actions as the environment's mask, step by step through a crowded episode."""
    env = make_env(layout="paper", num_robots=60, safety="none", **YieldingController.env_options)
    rule = YieldingController(env)
    obs, _ = env.reset(seed=1_500_700_004)
    steps = 0
    while env.agents and steps < 250:
        agents = list(obs)
        x = np.stack([obs[a]["observation"] for a in agents])
        masked = rule.actions(x, np.stack([obs[a]["action_mask"] for a in agents]))
        np.testing.assert_array_equal(rule.actions(x), masked)
        obs, *_ = env.step(dict(zip(agents, masked.tolist())))
        obs = {a: obs[a] for a in env.agents}
        steps += 1
    assert steps == 250


def test_the_margin_loss_makes_the_teachers_action_greedy():
    """With teacher_margin and no reward to tell actions apart, a few hundred updates make the
    teacher's action the greedy one on the batch's states, by at least most of the margin."""
    from agents.learners import make_learner
    from agents.learners.dqn import TEACHER_GAP
    from agents.training.config import make_config
    from sumo_env.actions import N_ACTIONS
    cfg = make_config(overrides={"teacher_margin": 1.0, "junction_windows": True, "lane_ahead": True,
                                 "exit_room": True, "lr": 0.001, "seed": 0})
    rng = np.random.default_rng(0)
    size = 60   # the observation with junction windows, lane ahead and exit room
    learner = make_learner(cfg, size)
    wanted = rng.integers(0, N_ACTIONS, 64)
    obs = rng.normal(size=(64, size)).astype(np.float32)
    lookup = {row.tobytes(): a for row, a in zip(obs, wanted)}
    learner.teacher = lambda x: np.array([lookup[row.tobytes()] for row in x])
    b = {"obs": obs, "action": rng.integers(0, N_ACTIONS, 64), "reward": np.zeros(64, dtype=np.float32),
         "next_obs": obs, "next_mask": np.ones((64, N_ACTIONS), dtype=bool), "done": np.ones(64, dtype=np.float32),
         "discount": np.full(64, 0.99, dtype=np.float32), "weight": np.ones(64, dtype=np.float32)}
    before = (learner.act(obs, np.ones((64, N_ACTIONS), dtype=np.int8), 0.0, rng) == wanted).mean()
    for _ in range(300):
        learner.update(b)
    q = learner.q(torch.as_tensor(obs)).detach().numpy()
    assert before < 0.2 and (q.argmax(axis=1) == wanted).all()
    lead = q[np.arange(64), wanted] - np.where(np.arange(N_ACTIONS) == wanted[:, None], -np.inf, q).max(axis=1)
    assert np.median(lead) > 0.5 * TEACHER_GAP


def test_agreement_counts_the_steps_a_policy_acts_as_the_rule(make_env):
    """A policy that is the rule agrees on every step of every speed command it gives; one
    that never brakes agrees on none of the braking steps; one that decelerates where the
    rule stops agrees on none of them exactly, yet leaves the robot at the rule's speed on
    every one: paper's robots brake by 1 m/s a step from at most 1 m/s, so decelerating
    stops them too."""
    from agents.studies.agreement import agreement
    env = make_env(layout="paper", num_robots=40, safety="none", **YieldingController.env_options)
    rule = YieldingController(env)

    class Rule:   # the rule, through the learner's act
        discrete = True

        def act(self, obs, mask, explore, rng):
            return rule.actions(obs, mask)

    class Cruise(Rule):   # the rule's routes, always at full speed
        def act(self, obs, mask, explore, rng):
            return rule.actions(obs, mask) % 12

    class DecelerateForStop(Rule):   # the rule, but decelerate where it stops
        def act(self, obs, mask, explore, rng):
            taught = rule.actions(obs, mask)
            return np.where(taught // 12 == 3, taught - 12, taught)

    same = agreement(env, Rule(), [1_500_700_003]).set_index("rule's speed")
    assert same.loc["accelerate", "robot_steps"] > 1000 and (same["agreed_share"].dropna() == 1.0).all()
    assert (same["same_speed_share"].dropna() == 1.0).all()
    cruise = agreement(env, Cruise(), [1_500_700_003]).set_index("rule's speed")
    assert cruise.loc["stop", "robot_steps"] > 0 and cruise.loc["stop", "agreed_share"] == 0.0
    assert cruise.loc["stop", "same_speed_share"] == 0.0   # accelerating never leaves a robot standing
    assert cruise.loc["accelerate", "agreed_share"] == 1.0
    soft = agreement(env, DecelerateForStop(), [1_500_700_003]).set_index("rule's speed")
    assert soft.loc["stop", "robot_steps"] > 0 and soft.loc["stop", "agreed_share"] == 0.0
    assert env.layout.robot.decel >= env.layout.robot.max_speed and soft.loc["stop", "same_speed_share"] == 1.0


def test_agreement_refuses_a_policy_without_the_rules_observation(capsys):
    from agents.agreement import main
    assert main(["--checkpoint", "agents/pretrained/ddqn-shield.pt", "--robots", "4"]) == 2
    err = capsys.readouterr().err
    assert len(err.splitlines()) == 1 and "junction_windows=true, lane_ahead=true, exit_room=true" in err


def test_the_margin_loss_takes_the_labels_stored_with_the_batch():
    """Training's workers label each state as they make it ("told", the rule of the floor it
    was made on): the learner uses those labels and needs no teacher of its own; a batch with
    states nobody labelled and no teacher to label them is refused."""
    from agents.learners import make_learner
    from agents.learners.replay import UNLABELLED
    from agents.training.config import make_config
    from sumo_env.actions import N_ACTIONS
    cfg = make_config(overrides={"teacher_margin": 1.0, "junction_windows": True, "lane_ahead": True,
                                 "exit_room": True, "lr": 0.001, "seed": 0})
    rng = np.random.default_rng(1)
    learner = make_learner(cfg, 60)
    wanted = rng.integers(0, N_ACTIONS, 64)
    obs = rng.normal(size=(64, 60)).astype(np.float32)
    b = {"obs": obs, "action": rng.integers(0, N_ACTIONS, 64), "reward": np.zeros(64, dtype=np.float32),
         "next_obs": obs, "next_mask": np.ones((64, N_ACTIONS), dtype=bool), "done": np.ones(64, dtype=np.float32),
         "discount": np.full(64, 0.99, dtype=np.float32), "weight": np.ones(64, dtype=np.float32), "told": wanted}
    assert learner.teacher is None
    for _ in range(300):
        learner.update(b)
    assert (learner.q(torch.as_tensor(obs)).detach().numpy().argmax(axis=1) == wanted).all()
    b["told"] = np.where(np.arange(64) < 3, UNLABELLED, wanted)
    with pytest.raises(RuntimeError, match="no teacher to label them"):
        learner.update(b)


def test_training_workers_label_each_floors_states_by_that_floors_rule(monkeypatch):
    """With teacher_margin and random_floors, every transition a worker makes carries the
    action the rule built for the floor it drives gave on that state, with the step's mask
    (the rule reads distances in its floor's aisle lengths), and the replay keeps it."""
    from agents.learners.replay import make_replay
    from agents.training.config import make_config
    from agents.training.worker import RolloutWorker
    labelled = []   # (aisle length of the rule, its actions) of each labelling with a mask
    actions = YieldingController.actions

    def recording(self, obs, mask=None):
        out = actions(self, obs, mask)
        if mask is not None:
            labelled.append((self._spacing, out.copy()))
        return out

    monkeypatch.setattr(YieldingController, "actions", recording)
    cfg = make_config({"layout": "tiny", "robots": 2, "n_step": 1, "teacher_margin": 1.0, "junction_windows": True,
                       "lane_ahead": True, "exit_room": True, "junction_tie": True, "random_floors": 2,
                       "random_floor_share": 1.0})
    worker = RolloutWorker(cfg)
    try:
        spacings, replay = set(), None
        for _ in range(3):   # three episodes, each on one of the two training floors
            finished = None
            while finished is None:
                labelled.clear()
                batch, _, finished = worker.collect(200, explore=0.3)
                # n_step 1: each robot step is one transition, in the order the robots were labelled
                made = np.concatenate([a for _, a in labelled]) if labelled else np.zeros(0, dtype=np.int64)
                np.testing.assert_array_equal(batch["told"], made)
                assert {s for s, _ in labelled} <= {worker.env.layout.spacing}   # the rule of the floor driven
                spacings |= {s for s, _ in labelled}
                replay = replay or make_replay(False, 100_000, worker.obs_size, batch["next_mask"].shape[1], seed=0)
                replay.add(batch)
        assert 20.0 in spacings   # tiny's aisles are 14 m: a training floor's rule labelled
        sample = replay.sample(256)
        assert (sample["told"] >= 0).all() and set(sample["told"]) <= set(replay.told[:len(replay)].tolist())
    finally:
        worker.close()
