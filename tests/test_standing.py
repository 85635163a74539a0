"""Why robots stand without the shield (agents.standing): each standing robot step is booked
to exactly one cause, the first its observation shows."""
import numpy as np
import pytest

from agents.controllers.rules import YieldingController
from agents.studies.standing import CAUSES, StandingWatch, standing
from sumo_env.actions import encode


def _observation(env, **features):
    """A robot standing mid-aisle, nothing near it, every exit lane free."""
    x = np.zeros(len(env.feature_names), dtype=np.float32)
    for name in ("robot_q1_distance", "robot_q4_distance", "lane_ahead_distance", "junction_distance",
                 "junction_foe_distance", *(f"exit_{k}_room" for k in range(4))):
        x[env.feature_names.index(name)] = 2.0
    for name, value in features.items():
        x[env.feature_names.index(name)] = value
    return x


def test_each_cause_is_booked_where_the_observation_shows_it(make_env):
    env = make_env(layout="paper", num_robots=2, safety="none", **YieldingController.env_options)
    sp, sensor = env.layout.spacing, env.sensor_range
    at_junction = dict(junction_distance=1.5 / sp)
    held = dict(junction_clear_wait=0.5, junction_foe_eta_gap=-0.2, junction_foe_distance=0.1)
    cases = {
        "dwelling": dict(dwelling=1.0, lane_ahead_distance=0.1),   # dwelling comes first
        "queued": dict(lane_ahead_distance=1.5 / sensor, **at_junction, **held),
        "held_on": dict(**at_junction, **{**held, "junction_foe_distance": 0.0}),
        "held_coming": dict(**at_junction, **held),
        "tie_yield": dict(**at_junction, **{**held, "junction_foe_eta_gap": 0.0}, junction_foe_side=-1.0,
                          heading_north=1.0),
        "no_room": dict(**at_junction, exit_0_room=0.5 / sensor),   # route 0 is asked for below
        # a robot in the next lane, 0.5 m ahead and 1 m to the left, driving the same way
        "beside": dict(**at_junction, robot_q1_distance=np.hypot(0.5, 1.0) / sensor,
                       robot_q1_bearing=np.arctan2(1.0, 0.5) / np.pi, robot_q1_heading=0.0),
        "free": dict(**at_junction),
        "moving": dict(speed=0.5, **at_junction, **held),   # not standing: booked nowhere
    }
    watch = StandingWatch(env)
    observations = {name: {"observation": _observation(env, **f)} for name, f in cases.items()}
    watch.step(observations, dict.fromkeys(cases, encode(0, 0, 0)))
    assert watch.robot_steps == len(cases)
    expected = {cause: int(cause in cases) for cause in CAUSES}
    assert watch.steps == expected


def test_the_rule_at_a_crowd_books_every_standing_step_once(make_env):
    """On real episodes the causes add up to the standing robot steps, counted apart."""
    env = make_env(layout="paper", num_robots=60, safety="none", **YieldingController.env_options)
    rule = YieldingController(env)
    stood = []

    def count(observations, *_):
        speed = np.array([o["observation"][env.feature_names.index("speed")] for o in observations.values()])
        stood.append(int((speed * env.layout.robot.max_speed < 0.1).sum()))

    from agents.controllers.episode import run_episode
    seeds = [1_500_500_000]
    causes, episodes = standing(env, rule, seeds)
    run_episode(env, rule, seeds[0], on_step=count)   # the same episode again, counted by hand
    assert causes["robot_s_per_episode"].sum() == pytest.approx(sum(stood) * env.step_length)
    assert causes["share"].sum() == pytest.approx(1.0)
    assert (causes["robot_s_per_episode"] >= 0).all()
    assert causes.set_index("cause").loc["queued", "robot_s_per_episode"] > 0   # 60 robots do queue
    assert len(episodes) == 1 and 0 < episodes["standing_share"].iloc[0] < 1


@pytest.mark.parametrize("checkpoint, problem", [("agents/pretrained/ddqn-shield.pt", "runs under safety='shield'"),
                                                 ("agents/pretrained/ddqn-paper-8r.pt", "observes without junction_windows")])
def test_a_policy_it_cannot_read_is_refused_in_one_line(checkpoint, problem, capsys):
    from agents.standing import main
    assert main(["--checkpoint", checkpoint, "--robots", "4", "--episodes", "1"]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"error: {checkpoint} {problem}") and err.count("\n") == 1
