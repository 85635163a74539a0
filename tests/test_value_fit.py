"""Fig. 10's fit: the points it pools, the sums fig10 is built from, and the diagnosis
command that tells where a learner's Q is off."""
import numpy as np
import pandas as pd
import pytest

from agents import value_fit as command
from agents.studies import value_fit
from agents.training.config import make_env
from agents.training.evaluation import load_policy
from analysis.metrics import discounted_returns, r_squared, r_squared_from_sums


def test_diagnosis_bias_and_bins_from_hand_made_points():
    points = pd.DataFrame({"robot": "a", "t": range(8), "steps_left": [200, 100, 50, 30, 10, 6, 3, 1],
                           "y": [10.0, 9, 8, 7, 6, 5, 4, 3], "q": [12.0, 11, 10, 9, 8, 7, 6, 5]})
    table = value_fit.diagnosis(points).set_index("steps_left")
    assert table.loc["all", "points"] == 8
    assert table.loc["all", "bias"] == pytest.approx(2.0)     # Q is 2 above Y everywhere
    assert table.loc["all", "rmse"] == pytest.approx(2.0)
    assert table.loc["all", "r_squared"] == pytest.approx(r_squared(points["y"], points["q"]))
    assert table.loc["(0, 5]", "points"] == 2 and table.loc["(5, 20]", "points"] == 2
    assert table.loc["(20, 60]", "points"] == 2 and table.loc["(60, 150]", "points"] == 1
    assert table.loc["(150, inf]", "points"] == 1
    points["loaded"] = [False, False, False, True, True, True, True, True]
    points.loc[points["loaded"], "q"] -= 4.0      # Q 2 above Y on the way to the pick-up, 2 below it loaded
    legs = value_fit.by_leg(points).set_index("leg")
    assert legs.loc["to pick-up", "points"] == 3 and legs.loc["to drop-off", "points"] == 5
    assert legs.loc["to pick-up", "bias"] == pytest.approx(2.0)
    assert legs.loc["to drop-off", "bias"] == pytest.approx(-2.0)


def test_steps_left_ceiling_from_hand_made_points():
    # Y is a function of steps left alone: the left-out means give it back exactly
    steps = np.repeat([1, 2, 3, 4], 3)
    exact = pd.DataFrame({"steps_left": steps, "y": steps * 2.0})
    assert value_fit.steps_left_ceiling(exact) == pytest.approx(1.0)
    # Y unrelated to steps left: no better than the mean (R^2 at most 0)
    rng = np.random.default_rng(0)
    noise = pd.DataFrame({"steps_left": steps, "y": rng.normal(size=len(steps))})
    assert value_fit.steps_left_ceiling(noise) <= 0.0
    # the point scored is left out: two points per steps left, each predicted by the other
    pairs = pd.DataFrame({"steps_left": [1, 1, 2, 2], "y": [0.0, 2.0, 10.0, 12.0]})
    others = np.array([2.0, 0.0, 12.0, 10.0])
    assert value_fit.steps_left_ceiling(pairs) == pytest.approx(r_squared(pairs["y"], others))


def test_points_are_each_robots_discounted_return_and_the_sums_pool_them():
    learner, cfg, _ = load_policy("agents/pretrained/ddqn-paper.pt", layout="tiny", robots=2)
    env = make_env(cfg)
    rewards: dict[str, list] = {}
    try:
        points, cut = value_fit.fit_points(env, learner, 5, cfg.gamma)
        stats = value_fit.fit_statistics(env, learner, 5, cfg.gamma)   # the same greedy episode again
        # the rewards of that episode, collected independently of fit_points
        from agents.controllers.episode import run_episode
        from agents.controllers.policy import PolicyController
        run_episode(env, PolicyController(learner, "p", env.safety), 5,
                    on_step=lambda o, a, r, te, tr: [rewards.setdefault(k, []).append(r[k]) for k in o])
    finally:
        env.close()
    assert cut == 0 and set(points["robot"]) == set(rewards)
    for robot, own in points.groupby("robot"):
        np.testing.assert_allclose(own["y"].to_numpy(), discounted_returns(rewards[robot], cfg.gamma))
        assert own["steps_left"].iloc[-1] == 1 and own["steps_left"].iloc[0] == len(rewards[robot])
        # a robot starts empty and ends its task loaded (it unloads at the drop-off), and never unloads midway
        legs = own["loaded"].to_numpy()
        assert not legs[0] and legs[-1] and (np.diff(legs.astype(int)) >= 0).all()
    assert stats["points"] == len(points)
    assert stats["sum_y"] == pytest.approx(points["y"].sum())
    assert r_squared_from_sums(stats["points"], stats["sum_y"], stats["sum_y2"], stats["sum_sq_error"]) \
        == pytest.approx(r_squared(points["y"], points["q"]))


def test_command_refuses_a_corrupt_checkpoint_in_one_line(tmp_path, capsys):
    bad = tmp_path / "policy.pt"
    bad.write_bytes(b"not a checkpoint")
    assert command.main(["--checkpoint", str(bad), "--episodes", "1"]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and str(bad) in err


def test_command_diagnoses_the_bundled_policy(capsys):
    assert command.main(["--checkpoint", "agents/pretrained/ddqn-paper.pt", "--layout", "tiny", "--robots", "2", "--episodes", "1",
                           "--seeds", "validation"]) == 0
    out = capsys.readouterr().out
    assert "r_squared" in out and "all" in out and "bias" in out
    assert "knew each point's exact steps left" in out
    assert "to pick-up" in out and "to drop-off" in out


def test_command_refuses_an_unknown_floor_in_one_line(capsys):
    assert command.main(["--checkpoint", "agents/pretrained/ddqn-paper.pt", "--layout", "nowhere"]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "nowhere" in err
