"""Training end to end on real SUMO runs: learning the tiny floor, the Ray runner with two
workers and two shards, resuming, the command lines and their errors."""
import subprocess
import sys

import numpy as np
import pandas as pd
import pytest

from agents import train
from agents.controllers.episode import run_episode
from agents.controllers.rules import TrackingController
from agents.evaluate import main as evaluate_main
from agents.training import checkpoint, evaluation
from agents.training.config import ConfigError, make_config, make_env, read_config_file
from agents.training.run import Progress, Run, exploration, lr_scale
from agents.training.seeds import TEST_SEED_BASE
from agents.training.worker import NStepAccumulator
from analysis.metrics import deliveries_per_hour

TINY = ["--layout", "tiny", "--robots", "1", "--quiet"]


def run_train(*args):
    return train.main([*TINY, *args])


def test_double_dqn_learns_the_tiny_floor(tmp_path):
    """One robot on the 3 x 3 floor: a random policy never delivers (0 of 40 episodes);
    after a short training the policy chosen on validation seeds delivers on unseen test
    seeds."""
    out = tmp_path / "run"
    code = run_train("--episodes", "60", "--out", str(out), "--seed", "1",
                     "--set", "learning_starts=500", "--set", "explore_episodes=25",
                     "--set", "eval_every=10", "--set", "eval_episodes=5",
                     "--set", "updates_per_step=1", "--set", "lr=0.0003")
    assert code == 0
    metrics = pd.read_csv(out / "metrics.csv")
    assert list(metrics["episode"]) == list(range(1, 61))
    assert (out / "checkpoint.pt").is_file() and (out / "policy.pt").is_file()
    evals = pd.read_csv(out / "eval.csv")
    best = checkpoint.load(out / "best_policy.pt")
    assert best["progress"]["best_eval"][0] == evals["success_rate"].max()
    learner, cfg, payload = evaluation.load_policy(out / "best_policy.pt")
    test = evaluation.evaluate(learner, cfg, range(TEST_SEED_BASE, TEST_SEED_BASE + 10), payload["obs_size"])
    assert test["success"].mean() >= 0.6, evals.to_string()


def test_ray_runner_two_workers_two_shards(tmp_path):
    """Both workers fill their shards, and the learner makes the updates a step it is asked
    for, however fast the workers run (on tiny they outran it: 0.51 a step asked for 2
    before the workers waited for it). The run is long enough (30 one-robot episodes) that
    neither worker can finish it alone while the other's actor is still starting: with 4
    episodes one worker did so when the machine was busy."""
    from agents.training.distributed import lag_limit
    out = tmp_path / "ray"
    code = run_train("--episodes", "30", "--workers", "2", "--out", str(out),
                     "--set", "replay_shards=2", "--set", "learning_starts=100", "--set", "eval_every=0",
                     "--set", "collect_steps=50", "--set", "updates_per_step=1")
    assert code == 0
    payload = checkpoint.load(out / "checkpoint.pt")
    p = payload["progress"]
    # owed from the first collects after learning starts, and at most lag_limit left at the end
    slack = 100 + 2 * 50 * 2 + lag_limit(make_config(overrides={"updates_per_step": 1, "collect_steps": 50}), 2)
    assert p["env_steps"] - slack <= p["updates"] <= p["env_steps"], p
    by_worker = payload["progress"]["transitions_by_worker"]
    assert set(by_worker) == {"0", "1"} and min(by_worker.values()) > 0
    in_shards = payload["progress"]["replay_by_worker"]
    assert set(in_shards) == {"0", "1"} and min(in_shards.values()) > 0
    assert payload["progress"]["updates"] > 0
    metrics = pd.read_csv(out / "metrics.csv")
    assert list(metrics["episode"]) == list(range(1, 31))
    # which worker finishes which episode is a race; each explored with its own epsilon
    assert set(metrics["explore"].round(6)) <= {round(0.4 ** 8, 6), 0.4}


def test_validation_on_another_fleet(tmp_path):
    """eval_robots validates on that fleet, not training's, in the process and on Ray's
    evaluator alike (validation_options gives both the same environment)."""
    from agents.training.config import validation_options
    out = tmp_path / "eval-fleet"
    assert train.main(["--layout", "tiny", "--robots", "1", "--quiet", "--episodes", "4", "--out", str(out),
                       "--set", "eval_robots=3", "--set", "eval_every=2", "--set", "eval_episodes=1",
                       "--set", "learning_starts=50"]) == 0
    assert (pd.read_csv(out / "metrics.csv")["robots"] == 1).all()
    assert (pd.read_csv(out / "eval_episodes.csv")["robots"] == 3).all()
    assert validation_options(make_config(overrides={"eval_robots": 3, "eval_shift": 600})) == {
        "lifelong": True, "demand": "saturated", "max_time": 600, "num_robots": 3}
    assert validation_options(make_config()) == {}


def test_a_fleet_drawn_per_episode_from_a_range(tmp_path):
    """With robots_max each training episode draws its fleet (the same for the same seed),
    metrics.csv says which, and validation keeps the `robots` fleet."""
    from agents.training.worker import RolloutWorker
    out = tmp_path / "range"
    code = train.main(["--layout", "tiny", "--robots", "1", "--quiet", "--episodes", "8", "--out", str(out),
                       "--set", "robots_max=6", "--set", "eval_every=4", "--set", "eval_episodes=1",
                       "--set", "learning_starts=50"])
    assert code == 0
    metrics = pd.read_csv(out / "metrics.csv")
    assert metrics["robots"].between(1, 6).all() and metrics["robots"].nunique() > 1
    assert (pd.read_csv(out / "eval_episodes.csv")["robots"] == 1).all()
    # the policy is evaluated on any fleet, also one beyond the range it trained on
    assert evaluate_main(["--checkpoint", str(out / "policy.pt"), "--robots", "8", "--episodes", "1",
                          "--out", str(tmp_path / "eval8.csv")]) == 0
    assert pd.read_csv(tmp_path / "eval8.csv")["robot"].nunique() == 8
    cfg = make_config(overrides={"layout": "tiny", "robots": 4, "robots_max": 160})
    worker = RolloutWorker.__new__(RolloutWorker)
    worker.cfg = cfg
    sizes = [worker.fleet_size(seed) for seed in range(2000)]
    assert sizes == [worker.fleet_size(seed) for seed in range(2000)]
    assert min(sizes) == 4 and max(sizes) == 160
    assert 0.35 < np.mean(np.array(sizes) <= 25) < 0.65  # log-uniform: half the episodes below sqrt(4 * 161)
    # fleet_draw=transitions: each size by ratio gives about as many transitions (robots a step)
    worker.cfg = make_config(overrides={"layout": "tiny", "robots": 4, "robots_max": 160, "fleet_draw": "transitions"})
    drawn = np.array([worker.fleet_size(seed) for seed in range(2000)])
    assert drawn.min() == 4 and drawn.max() <= 160 and np.mean(drawn <= 25) > 0.8
    assert 0.4 < drawn[drawn <= 25].sum() / drawn.sum() < 0.6
    assert drawn[drawn <= 25].sum() / drawn.sum() > 1.5 * np.array(sizes)[np.array(sizes) <= 25].sum() / np.sum(sizes)


def test_training_on_random_floors_and_evaluating_on_unseen_ones(tmp_path, capsys):
    """With random_floors a share of the training episodes runs on floors drawn from
    training's floor seeds (the same floor for the same episode seed), metrics.csv names
    each episode's floor and validation keeps the layout; agents.evaluate --floors random
    then puts the policy and tracking on floors drawn from test seeds, one per episode."""
    from agents.training.worker import RolloutWorker
    out = tmp_path / "floors"
    assert train.main(["--layout", "tiny", "--robots", "2", "--quiet", "--episodes", "6", "--out", str(out),
                       "--set", "random_floors=2", "--set", "eval_every=3", "--set", "eval_episodes=1",
                       "--set", "learning_starts=50"]) == 0
    metrics = pd.read_csv(out / "metrics.csv")
    assert set(metrics["floor"]) <= {"tiny", "random1200000000", "random1200000001"}
    assert metrics["floor"].nunique() > 1
    worker = RolloutWorker.__new__(RolloutWorker)
    worker.cfg, worker.floors = make_config(overrides={"random_floors": 2}), ["a.yaml", "b.yaml"]
    floors = [worker.floor(seed) for seed in range(400)]
    assert floors == [worker.floor(seed) for seed in range(400)]
    assert 0.4 < floors.count(None) / 400 < 0.6 and {"a.yaml", "b.yaml"} <= set(floors)
    table = tmp_path / "unseen.csv"
    assert evaluate_main(["--checkpoint", str(out / "policy.pt"), "--floors", "random", "--robots", "3",
                          "--episodes", "2", "--baseline", "tracking", "planner", "--out", str(table)]) == 0
    assert "on 2 random floors" in capsys.readouterr().out
    rows = pd.read_csv(table)
    assert set(rows["floor"]) == {f"random{TEST_SEED_BASE}", f"random{TEST_SEED_BASE + 1}"}
    per_floor = rows.groupby(["floor", "controller"])["robot"].nunique()
    assert (per_floor == 3).all() and len(per_floor) == 6   # all three controllers, every robot, on each floor
    # the floor of a seed is the same whoever drives it: the same task distances
    distances = rows.groupby(["floor", "controller"])["task_distance"].sum().unstack()
    assert (distances.nunique(axis=1) == 1).all()


def test_evaluate_on_random_floors_refuses_a_layout_and_an_impossible_fleet(tmp_path, capsys):
    assert evaluate_main(["--checkpoint", "agents/pretrained/ddqn-paper.pt", "--floors", "random", "--layout", "tiny",
                          "--out", str(tmp_path / "x.csv")]) == 2
    assert "--layout tiny and --floors random both choose the floor" in capsys.readouterr().err
    assert evaluate_main(["--checkpoint", "agents/pretrained/ddqn-paper.pt", "--floors", "random", "--robots", "900",
                          "--episodes", "1", "--out", str(tmp_path / "x.csv")]) == 2
    err = capsys.readouterr().err
    assert "builds and holds the fleet; use fewer robots" in err and len(err.strip().splitlines()) == 1
    assert not (tmp_path / "x.csv").exists()


def test_training_and_validation_in_shifts(tmp_path):
    """lifelong=true trains in saturated shifts: every episode lasts the shift (under the
    shield nobody collides out of it), the metrics and the validation count deliveries an
    hour (as a tracking shift's records give them), best_policy.pt is the evaluation with
    the most, and agents.evaluate runs the policy in shifts by default and in one-task
    episodes on request."""
    out = tmp_path / "shifts"
    code = train.main(["--layout", "tiny", "--robots", "2", "--quiet", "--episodes", "4", "--out", str(out),
                       "--set", "lifelong=true", "--set", "shift=240", "--set", "safety=shield", "--set", "eval_every=2",
                       "--set", "eval_episodes=1", "--set", "learning_starts=50"])
    assert code == 0
    metrics = pd.read_csv(out / "metrics.csv")
    assert (metrics["sim_steps"] == 240).all()
    assert (metrics["deliveries_per_hour"] >= 0).all() and metrics["deliveries_per_hour"].notna().all()
    evals = pd.read_csv(out / "eval.csv")
    assert len(evals) == 2 and evals["deliveries_per_hour"].notna().all()
    per_episode = pd.read_csv(out / "eval_episodes.csv")
    assert np.allclose(per_episode.groupby("episode")["deliveries_per_hour"].mean(), evals["deliveries_per_hour"])
    best = checkpoint.load(out / "best_policy.pt")
    assert best["progress"]["best_eval"][0] == evals["deliveries_per_hour"].max()
    # the tracking controller on the same shift delivers: the rate is a real count
    env = make_env(make_config(overrides={"layout": "tiny", "robots": 2, "lifelong": True, "shift": 240,
                                                "safety": "shield"}))
    try:
        records = run_episode(env, TrackingController(), 1)
    finally:
        env.close()
    assert deliveries_per_hour(records, 240) == 3600 * records["deliveries"].sum() / 240 > 0
    table = tmp_path / "shifts.csv"
    assert evaluate_main(["--checkpoint", str(out / "policy.pt"), "--episodes", "1", "--out", str(table),
                          "--baseline", "tracking"]) == 0
    shifts = pd.read_csv(table)
    assert "deliveries" in shifts and set(shifts["controller"]) == {"ddqn", "tracking"}
    assert evaluate_main(["--checkpoint", str(out / "policy.pt"), "--episodes", "1", "--out", str(table),
                          "--mode", "one-task"]) == 0
    assert "deliveries" not in pd.read_csv(table)


def test_one_task_training_validated_in_shifts(tmp_path):
    """eval_shift trains on one-task episodes but validates in saturated shifts of that
    length: the evaluations count deliveries an hour, best_policy.pt keeps the most, and
    that policy, rerun by agents.evaluate on the same validation seed in the same shift,
    delivers exactly what validation recorded, with the same detours per robot."""
    out = tmp_path / "onetask"
    code = train.main(["--layout", "tiny", "--robots", "2", "--quiet", "--episodes", "4", "--out", str(out),
                       "--set", "eval_shift=240", "--set", "safety=shield", "--set", "eval_every=2",
                       "--set", "eval_episodes=1", "--set", "learning_starts=50"])
    assert code == 0
    metrics = pd.read_csv(out / "metrics.csv")
    assert metrics["success_rate"].notna().all() and metrics["deliveries_per_hour"].isna().all()  # one task each
    evals = pd.read_csv(out / "eval.csv")
    assert len(evals) == 2 and evals["deliveries_per_hour"].notna().all() and (evals["success_rate"] == 0).all()
    best = checkpoint.load(out / "best_policy.pt")
    assert best["progress"]["best_eval"][0] == evals["deliveries_per_hour"].max()
    best_episode = best["progress"]["best_eval"][2]
    recorded = pd.read_csv(out / "eval_episodes.csv").set_index("episode").loc[best_episode]
    table = tmp_path / "rerun.csv"
    assert evaluate_main(["--checkpoint", str(out / "best_policy.pt"), "--episodes", "1", "--mode", "saturated",
                          "--shift", "240", "--seed", str(int(recorded["seed"])), "--out", str(table)]) == 0
    rerun = pd.read_csv(table)
    assert deliveries_per_hour(rerun, 240) == recorded["deliveries_per_hour"]
    assert rerun["detours"].mean() == pytest.approx(recorded["detours"])   # per robot, as the records count them
    assert metrics["detours"].notna().all() and (metrics["detours"] >= 0).all()


@pytest.mark.parametrize("overrides, words", [
    ({"lifelong": True, "target_success": 0.9}, "target_success=0.9 is a one-task success rate"),
    ({"lifelong": True, "shift": 10}, "shift=10.0 is out of range"),
    ({"eval_shift": 30}, "eval_shift=30.0 is too short for a shift"),
    ({"eval_shift": 600, "lifelong": True}, "lifelong=true already validates in shifts"),
    ({"eval_shift": 600, "target_success": 0.9}, "target_success=0.9 is a one-task success rate"),
    ({"demand": "always"}, "demand='always' is unknown"),
    ({"reward": "paper", "near_robot_weight": 0.0}, "near_robot_weight=0.0 weighs a term of the shaped reward"),
    ({"near_robot_weight": -1}, "near_robot_weight=-1.0 is out of range"),
])
def test_bad_shift_and_reward_keys(overrides, words):
    with pytest.raises(ConfigError, match=words.replace("(", r"\(")):
        make_config(overrides=overrides)


def test_evaluate_refuses_a_shift_length_for_one_task_episodes(tmp_path, capsys):
    assert evaluate_main(["--checkpoint", "agents/pretrained/ddqn-paper.pt", "--mode", "one-task", "--shift", "600",
                          "--out", str(tmp_path / "x.csv")]) == 2
    assert "--shift 600 is the length of a shift" in capsys.readouterr().err
    assert not (tmp_path / "x.csv").exists()


def test_exploration_schedules():
    cfg = make_config(overrides={"explore_start": 1.0, "explore_final": 0.1, "explore_episodes": 10})
    # one worker: linear from start to final, then flat
    assert [exploration(cfg, 0, 1, e) for e in (0, 5, 10, 50)] == pytest.approx([1.0, 0.55, 0.1, 0.1])
    # several workers: Ape-X, eps_i = 0.4^(1 + 7 i / (N - 1)), fixed for the run
    assert [exploration(cfg, i, 3, 99) for i in range(3)] == pytest.approx([0.4, 0.4 ** 4.5, 0.4 ** 8])


def test_learning_rate_falls_linearly_to_lr_decay_and_is_constant_by_default():
    from agents.learners import make_learner
    cfg = make_config(overrides={"lr": 0.001, "lr_decay": 0.1, "episodes": 100})
    assert [lr_scale(cfg, e) for e in (0, 50, 100, 120)] == pytest.approx([1.0, 0.55, 0.1, 0.1])
    assert {lr_scale(make_config(overrides={"episodes": 100}), e) for e in (0, 37, 100)} == {1.0}
    for algo in ("ddqn", "td3"):
        learner = make_learner(make_config(overrides={"algo": algo, "lr": 0.001, "actor_lr": 0.0004}), 8)
        learner.scale_lr(0.5)
        optimizers = [learner.optimizer] if algo == "ddqn" else [learner.critic_optimizer, learner.actor_optimizer]
        assert [g["lr"] for o in optimizers for g in o.param_groups] == pytest.approx([0.0005, 0.0002][:len(optimizers)])
    with pytest.raises(ConfigError, match="lr_decay"):
        make_config(overrides={"lr_decay": 0.0})


def test_held_random_actions_last_their_drawn_duration_while_allowed():
    from agents.learners import make_learner
    from agents.training.worker import RepeatedExploration
    learner = make_learner(make_config(), 8)
    explore = RepeatedExploration(4.0, np.random.default_rng(0))
    agents, obs = ["a", "b"], np.zeros((2, 8), dtype=np.float32)
    mask = np.zeros((2, 48), dtype=np.int8)
    mask[:, 10:20] = 1
    greedy = learner.act(obs, mask, 0.0, np.random.default_rng(0))
    first = explore.act(learner, agents, obs, mask, eps=1.0)
    assert mask[[0, 1], first].all()
    held = {a: explore.held[a][1] for a in agents}
    for step in range(1, 6):
        got = explore.act(learner, agents, obs, mask, eps=0.0)
        for k, a in enumerate(agents):
            if step <= held[a]:
                assert got[k] == first[k]  # still held, though epsilon is now 0
            else:
                assert got[k] == greedy[k]
    # an action the mask no longer allows is dropped at once
    explore.act(learner, agents, obs, mask, eps=1.0)
    other = np.zeros_like(mask)
    other[:, 30] = 1
    assert (explore.act(learner, agents, obs, other, eps=0.0) == 30).all()
    # the durations have the asked-for mean (a zeta distribution, tail cut at 1000 steps)
    durations = np.minimum(explore.rng.zipf(explore.exponent, 100_000), 1000)
    assert 2.5 < durations.mean() < 4.0 and np.median(durations) == 1


def test_resume_continues_without_duplicate_episodes(tmp_path):
    out = tmp_path / "resume"
    assert run_train("--episodes", "3", "--out", str(out), "--set", "checkpoint_every=1",
                     "--set", "eval_every=0", "--set", "learning_starts=100") == 0
    assert run_train("--episodes", "3", "--out", str(out)) == 2  # already a run there: refused
    assert run_train("--episodes", "5", "--out", str(out), "--resume") == 0
    metrics = pd.read_csv(out / "metrics.csv")
    assert list(metrics["episode"]) == [1, 2, 3, 4, 5]
    assert metrics["seed"].is_unique  # the resumed run went on to new training seeds
    assert checkpoint.load(out / "checkpoint.pt")["progress"]["episodes"] == 5


@pytest.mark.parametrize("args, words", [
    (["--algo", "ppo"], "invalid choice"),
    (["--set", "lr=-1"], "lr=-1.0 is out of range"),
    (["--set", "gama=0.9"], "unknown config key 'gama'"),
    (["--set", "batch_size=many"], "batch_size='many' must be a whole number"),
    (["--set", "replay=huge"], "replay='huge' is unknown"),
    (["--set", "encoder=conv"], "needs the occupancy grid"),
    (["--robots", "0"], "robots=0 is out of range"),
    (["--robots", "500"], "has only"),
    (["--robots", "4", "--set", "robots_max=2"], "robots_max=2 is below robots=4"),
    (["--set", "fleet_draw=transitions"], "fleet_draw=transitions says how training episodes draw their fleet"),
    (["--set", "fleet_draw=sizes"], "fleet_draw='sizes' is unknown; use one of episodes, transitions"),
    (["--algo", "td3", "--set", "explore_repeat=4"], "explore_repeat=4.0 holds random discrete actions"),
    (["--set", "robots_max=500"], "num_robots=500 but layout 'tiny' has only"),
    (["--layout", "nowhere"], "nowhere"),
    (["--set", "noequals"], "KEY=VALUE"),
    (["--resume"], "--resume needs --out"),
])
def test_bad_training_options_fail_in_one_line(tmp_path, capsys, args, words):
    """In-process, so the sixteen cases cost no interpreter start-ups; the subprocess
    test below checks the real command's exit code and stderr once."""
    out = tmp_path / "bad"
    argv = ["--layout", "tiny", "--quiet", *([] if "--resume" in args else ["--out", str(out)]), *args]
    try:
        code = train.main(argv)
    except SystemExit as exc:  # argparse's own refusals
        code = exc.code
    stderr = capsys.readouterr().err
    assert code == 2, stderr
    lines = [line for line in stderr.strip().splitlines() if line.strip()]
    assert words in lines[-1], stderr
    assert "Traceback" not in stderr
    assert not out.exists()


def test_a_bad_option_fails_in_one_line_from_the_command(tmp_path):
    out = tmp_path / "bad"
    cmd = [sys.executable, "-m", "agents.train", "--layout", "tiny", "--quiet", "--out", str(out),
           "--set", "lr=-1"]
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
    assert proc.returncode == 2, proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: "), proc.stderr
    assert "lr=-1.0 is out of range" in lines[0]
    assert not out.exists()


def test_config_file_values_and_errors(tmp_path):
    good = tmp_path / "good.yaml"
    good.write_text("algo: td3\nbatch_size: 64\nhidden: [32, 32]\n")
    cfg = make_config(read_config_file(good), {"lr": "0.0005"})
    assert (cfg.algo, cfg.batch_size, cfg.hidden, cfg.lr) == ("td3", 64, [32, 32], 0.0005)
    assert cfg.optimizer == "adam"  # TD3's own default
    assert make_config(overrides={"optimizer_eps": "1e-8"}).optimizer_eps == 1e-8   # YAML 1.1 reads it as text
    bad = tmp_path / "bad.yaml"
    bad.write_text("algo: [unclosed\n")
    with pytest.raises(ConfigError, match="not valid YAML"):
        read_config_file(bad)
    with pytest.raises(ConfigError, match="does not exist"):
        read_config_file(tmp_path / "missing.yaml")
    listing = tmp_path / "list.yaml"
    listing.write_text("- 1\n- 2\n")
    with pytest.raises(ConfigError, match="mapping"):
        read_config_file(listing)


def test_n_step_returns_sum_discounted_rewards_and_stop_at_the_task_end():
    acc = NStepAccumulator(3, 0.5)
    out = {k: [] for k in ("obs", "action", "reward", "next_obs", "next_mask", "done", "discount", "told")}
    for t in range(5):
        ended = [t == 4]
        acc.step(["A"], np.array([[t]]), np.array([t]), np.array([1.0 + t]), np.array([[t + 1]]),
                 np.ones((1, 2)), np.array([float(ended[0])]), ended, out, told=np.array([10 + t]))
    # t=0..2 -> first transition once three rewards are in: 1 + 0.5 * 2 + 0.25 * 3
    assert out["reward"][0] == pytest.approx(1 + 1 + 0.75)
    assert out["discount"][0] == pytest.approx(0.125) and out["next_obs"][0][0] == 3
    # at the task end the last three starts are flushed with shorter horizons
    assert [o[0] for o in out["obs"]] == [0, 1, 2, 3, 4]
    assert out["reward"][-1] == pytest.approx(5.0) and out["discount"][-1] == pytest.approx(0.5)
    assert out["reward"][-2] == pytest.approx(4 + 0.5 * 5) and out["done"][-1] == 1.0
    assert out["told"] == [10, 11, 12, 13, 14]   # each transition keeps the label of its first state
    assert not acc.pending


def test_throughput_command_reports_a_rate(capsys):
    from agents import throughput
    assert throughput.main(["--workers", "0", "--episodes", "4", "--warmup", "1", "--layout", "tiny",
                            "--robots", "2"]) == 0
    out = capsys.readouterr().out
    assert "transitions_per_s" in out
    with pytest.raises(SystemExit) as exit_:
        throughput.main(["--episodes", "2", "--warmup", "2"])
    assert exit_.value.code == 2
    assert capsys.readouterr().err.startswith("error: --episodes 2 must be at least --warmup + 2")


BUNDLED = "agents/pretrained/ddqn-paper.pt"
BUNDLED_SEES = ["--set", "junction_windows=true", "--set", "lane_ahead=true", "--set", "exit_room=true",
                "--set", "junction_tie=true"]   # the observation the bundled policy was trained on


def test_init_policy_starts_from_a_trained_policy_and_fine_tunes_it(tmp_path):
    """`init_policy`: the run starts with the bundled policy's weights (before its first
    update the run's policy is that policy, greedy delivery included) and then learns on."""
    start = checkpoint.load(BUNDLED)["learner"]
    out = tmp_path / "warm"
    code = run_train("--episodes", "1", "--out", str(out), "--set", f"init_policy={BUNDLED}", *BUNDLED_SEES,
                     "--set", "learning_starts=100000", "--set", "eval_every=0")
    assert code == 0
    kept = checkpoint.load(out / "policy.pt")["learner"]
    assert all(np.array_equal(start[k].numpy(), kept[k].numpy()) for k in start)   # no update yet: the same net
    full = checkpoint.load(out / "checkpoint.pt")["learner"]
    assert all(np.array_equal(full["q"][k].numpy(), full["q_target"][k].numpy()) for k in full["q"])
    out2 = tmp_path / "tuned"
    assert run_train("--episodes", "1", "--out", str(out2), "--set", f"init_policy={BUNDLED}", *BUNDLED_SEES,
                     "--set", "learning_starts=50", "--set", "eval_every=0") == 0
    tuned = checkpoint.load(out2 / "policy.pt")["learner"]
    assert not all(np.array_equal(start[k].numpy(), tuned[k].numpy()) for k in start)   # and then it learns


@pytest.mark.parametrize("algo, path, expected", [
    ("ddqn", "missing.pt", "does not exist"),
    ("td3", BUNDLED, "holds a ddqn learner"),
])
def test_init_policy_refuses_what_it_cannot_start_from(tmp_path, capsys, algo, path, expected):
    out = tmp_path / "run"
    code = run_train("--algo", algo, "--episodes", "1", "--out", str(out), "--set", f"init_policy={path}")
    err = capsys.readouterr().err.strip()
    assert code != 0 and expected in err and len(err.splitlines()) == 1
    assert not out.exists()


def test_the_progress_bar_shows_how_often_each_transition_was_replayed(tmp_path):
    """updates x batch / transitions: 100 updates of 120 over 2400 transitions is 5.0."""
    cfg = make_config(overrides={"layout": "tiny", "robots": 1})
    run = Run(cfg, tmp_path, Progress(transitions=2400, updates=100))
    run.recent = [{"success_rate": 1.0, "reward_per_step": 0.5, "transitions_per_s": 900.0, "robots": 1}]
    assert run.postfix()["replays"] == "5.0"
    assert Run(cfg, tmp_path / "fresh").postfix() == {}
