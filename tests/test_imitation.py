"""DAgger from the yielding rule (agents.imitate): a Q network fitted on the states of the
rule's and its own greedy episodes, labelled by the rule."""
import numpy as np
import pandas as pd
import torch

RULE_KEYS = ["--set", "junction_windows=true", "--set", "lane_ahead=true", "--set", "exit_room=true",
             "--set", "junction_tie=true"]


def test_the_margin_update_alone_makes_the_teachers_action_greedy():
    from agents.learners import make_learner
    from agents.training.config import make_config
    from sumo_env.actions import N_ACTIONS
    cfg = make_config(overrides={"lr": 0.001, "seed": 0})
    rng = np.random.default_rng(0)
    learner = make_learner(cfg, 61)
    wanted = rng.integers(0, N_ACTIONS, 64)
    obs = rng.normal(size=(64, 61)).astype(np.float32)
    lookup = {row.tobytes(): a for row, a in zip(obs, wanted)}
    learner.teacher = lambda x: np.array([lookup[row.tobytes()] for row in x])
    first = learner.imitation_update(obs)
    for _ in range(300):
        last = learner.imitation_update(obs)
    q = learner.q(torch.as_tensor(obs)).detach().numpy()
    assert last < 0.1 * first and (q.argmax(axis=1) == wanted).all()


def test_imitate_writes_policies_a_run_and_the_evaluation_load(tmp_path, capsys):
    from agents.imitate import main
    from agents.training.config import make_env
    from agents.training.evaluation import load_policy
    out = tmp_path / "imitation"
    code = main(RULE_KEYS + ["--set", "layout=tiny", "--set", "robots=2", "--set", "eval_episodes=1",
                             "--fleets", "2", "3", "--rounds", "1", "--updates", "5", "--out", str(out)])
    assert code == 0, capsys.readouterr().err
    rounds = pd.read_csv(out / "rounds.csv")
    assert rounds.driver.tolist() == ["rule", "network"]
    assert rounds.states.iloc[1] > rounds.states.iloc[0] > 0   # every round's states are kept
    for name in ("policy.pt", "best_policy.pt"):
        learner, cfg, payload = load_policy(out / name, robots=2)
        env = make_env(cfg)
        obs, _ = env.reset(seed=1_500_700_010)
        agents = list(obs)
        actions = learner.act(np.stack([obs[a]["observation"] for a in agents]),
                              np.stack([obs[a]["action_mask"] for a in agents]), 0.0, np.random.default_rng(0))
        env.close()
        assert len(actions) == len(agents) and cfg.junction_tie


def test_imitate_refuses_a_config_the_rule_cannot_read(tmp_path, capsys):
    from agents.imitate import main
    out = tmp_path / "imitation"
    assert main(["--set", "layout=tiny", "--set", "robots=2", "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert len(err.splitlines()) == 1 and "imitation learns the yielding rule" in err and "junction_windows=True" in err
    assert not out.exists()
    assert main(RULE_KEYS + ["--set", "algo=td3", "--out", str(out)]) == 2
    assert "use ddqn or dqn" in capsys.readouterr().err and not out.exists()


def test_imitate_labels_each_random_floors_states_by_that_floors_rule(tmp_path, monkeypatch):
    """The rule reads distances in its floor's aisle lengths: the states of a training floor
    20 m apart are labelled by the rule of that floor, not by the 14-m layout's."""
    from agents.controllers.rules import YieldingController
    from agents.training.config import make_config
    from agents.training.imitation import imitate
    labelled = []   # the aisle length of the rule behind each labelling (a call without a mask)
    actions = YieldingController.actions

    def recording(self, obs, mask=None):
        if mask is None:
            labelled.append(self._spacing)
        return actions(self, obs, mask)

    monkeypatch.setattr(YieldingController, "actions", recording)
    cfg = make_config({"layout": "tiny", "robots": 2, "eval_episodes": 1, "junction_windows": True,
                       "lane_ahead": True, "exit_room": True, "junction_tie": True})
    _, _, alone, _ = imitate(cfg, [2], rounds=0, updates=1)
    assert set(labelled) == {14.0}
    labelled.clear()
    _, _, both, _ = imitate(cfg, [2], rounds=0, updates=1, floors=2, floor_robots=2)   # floors 14 and 20 m apart
    assert set(labelled) == {14.0, 20.0}
    assert both.states.iloc[0] > alone.states.iloc[0]   # the floors' states are kept beside the layout's


def test_imitate_refuses_bad_floor_counts(tmp_path, capsys):
    from agents.imitate import main
    out = tmp_path / "imitation"
    assert main(RULE_KEYS + ["--floors", "-1", "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert len(err.splitlines()) == 1 and "--floors must be 0 or more" in err and not out.exists()
    assert main(RULE_KEYS + ["--set", "random_floors=5", "--out", str(out)]) == 2
    assert "takes its random floors from --floors N" in capsys.readouterr().err and not out.exists()
