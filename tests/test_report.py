"""The experiments' bookkeeping and `make report`: pooled R^2, per-episode tables, the plan,
resuming, and rebuilding every figure and summary.md from CSVs alone."""
import shutil
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from scipy import stats

from agents.studies import experiments
from agents.studies.jobs import Job, run_all
from analysis import report
from analysis.episodes import per_episode
from analysis.metrics import r_squared, r_squared_from_sums

REPO = Path(__file__).resolve().parents[1]


def test_pooled_r_squared_equals_r_squared_of_all_points():
    rng = np.random.default_rng(3)
    y = [rng.normal(10, 4, size=n) for n in (5, 17, 9)]
    y_hat = [v + rng.normal(0, 1.5, size=len(v)) for v in y]
    sums = [(len(a), a.sum(), (a ** 2).sum(), ((a - b) ** 2).sum()) for a, b in zip(y, y_hat)]
    n, sy, sy2, sse = (np.array(c) for c in zip(*sums))
    assert r_squared_from_sums(n, sy, sy2, sse) == pytest.approx(r_squared(np.concatenate(y), np.concatenate(y_hat)))
    assert np.isnan(r_squared_from_sums([3], [6.0], [12.0], [1.0]))   # Y constant (2, 2, 2)
    assert np.isnan(r_squared_from_sums([1], [2.0], [4.0], [0.0]))    # one point


def records(success, completion, idle):
    return pd.DataFrame({"seed": 7, "success": success, "collision": [not s for s in success],
                         "timed_out": False, "completion_time": completion, "idle_time": idle})


def test_per_episode_fleet_completion_needs_every_delivery():
    done = per_episode(records([True, True], [100.0, 140.0], [3.0, 5.0]), ["seed"]).iloc[0]
    assert done["fleet_completion_time"] == 140.0 and done["accumulated_idle_time"] == 8.0
    assert done["completion_time"] == 120.0 and done["success_rate"] == 1.0
    part = per_episode(records([True, False], [100.0, np.nan], [3.0, 5.0]), ["seed"]).iloc[0]
    assert np.isnan(part["fleet_completion_time"]) and part["collisions"] == 1 and part["success_rate"] == 0.5


def test_plan_trains_three_seeds_of_everything_and_evaluates_only_trained_policies(tmp_path):
    size = experiments.SIZES["quick"]
    trains, evals = experiments.plan(size, tmp_path)
    folders = {j.kwargs()["folder"] for j in trains}
    assert len(folders) == len(trains) == 21  # (1, 2, 4, 8 robots + 3 more learners at 8) x 3 seeds
    for algo in experiments.LEARNERS:
        assert {j.kwargs()["seed"] for j in trains if j.kwargs()["algo"] == algo} == set(size.seeds)
    for job in evals:
        if job.name.startswith("table3-bound"):   # the free-flow bound needs no policy
            assert "policy" not in job.kwargs() and job.kwargs()["seed_base"] == experiments.TABLE3_SEED_BASE
        elif experiments.job_controller(job) == "tracking":   # nor does tracking: it runs on the recipe's floor
            assert "policy" not in job.kwargs() and job.kwargs()["recipe"] == str(experiments.RECIPE)
        else:
            assert str(Path(job.kwargs()["policy"]).parent) in folders
    assert len({j.output for j in trains + evals}) == len(trains) + len(evals)
    # every training and the free-flow bound read the recipe: the default one, or the one given
    assert {j.kwargs()["recipe"] for j in trains} == {str(experiments.RECIPE)}
    other = tmp_path / "other.yaml"
    trains, evals = experiments.plan(size, tmp_path, other)
    assert {j.kwargs()["recipe"] for j in trains} == {str(other)}
    assert [j.kwargs()["recipe"] for j in evals if j.name.startswith("table3-bound")] == [str(other)]


def test_a_rerun_of_tracking_alone_trains_nothing_and_keeps_the_learners_rows(tmp_path, monkeypatch):
    """`--controllers tracking` (after a change to the shield): only tracking's evaluations
    run, no training, and gathering replaces tracking's rows in the reports while the
    learners' rows already there stay."""
    size = experiments.SIZES["quick"]
    ran = []
    monkeypatch.setattr(experiments, "run_all", lambda jobs, *a: ran.append([j.name for j in jobs]) or [])
    monkeypatch.setattr("analysis.report.build", lambda reports: [])
    reports, root = tmp_path / "reports", tmp_path / "runs"
    old = pd.DataFrame({"controller": ["ddqn", "ddqn", "tracking"], "train_seed": [0, 1, np.nan],
                        "seed": [5, 5, 5], "robots": 20, "success_rate": [0.5, 0.6, 0.7]})
    (reports / "fig11").mkdir(parents=True)
    old.to_csv(reports / "fig11" / "episodes.csv", index=False)
    new = experiments.eval_folder(root) / "fig11"
    new.mkdir(parents=True)
    pd.DataFrame({"controller": ["tracking"], "seed": [5], "robots": 20, "success_rate": [0.9]}).to_csv(
        new / "tracking-20r.csv", index=False)
    pd.DataFrame({"controller": ["ddqn"], "train_seed": [0], "seed": [5], "robots": 20,
                  "success_rate": [0.1]}).to_csv(new / "ddqn-s0-20r.csv", index=False)   # not rerun: ignored
    assert experiments.run(size, root, reports, 1, only=["fig11", "table3"], controllers=["tracking"]) == []
    trained, evaluated = ran
    assert trained == [] and evaluated and all(name.split()[1] == "tracking" for name in evaluated)
    assert {name.split()[0] for name in evaluated} == {"fig11", "table3"}
    table = pd.read_csv(reports / "fig11" / "episodes.csv")
    assert sorted(zip(table["controller"], table["success_rate"])) == [("ddqn", 0.5), ("ddqn", 0.6), ("tracking", 0.9)]
    assert not (reports / "fig7").exists()


def test_a_rerun_of_tracking_alone_redraws_its_paths_and_keeps_the_learners(tmp_path, monkeypatch):
    """fig13_14 with `--controllers tracking`: only tracking's paths job runs (it needs no
    policy), and gathering replaces tracking's paths and records while the Double-DQN's stay."""
    size = experiments.SIZES["quick"]
    ran = []
    monkeypatch.setattr(experiments, "run_all", lambda jobs, *a: ran.append([j.name for j in jobs]) or [])
    monkeypatch.setattr("analysis.report.build", lambda reports: [])
    reports, root = tmp_path / "reports", tmp_path / "runs"
    old, new = reports / "fig13_14", experiments.eval_folder(root) / "fig13_14"
    old.mkdir(parents=True)
    new.mkdir(parents=True)
    point = {"robot": "A", "t": 0.0, "y": 0.0, "phase": "start"}
    pd.DataFrame([{"controller": "ddqn", "x": 1.0, **point}, {"controller": "tracking", "x": 2.0, **point}]).to_csv(
        old / "paths.csv", index=False)
    pd.DataFrame({"controller": ["ddqn", "tracking"], "robot": "A", "completion_time": [478.0, 460.0]}).to_csv(
        old / "episodes.csv", index=False)
    pd.DataFrame([{"controller": "tracking", "x": 3.0, **point}]).to_csv(new / "paths-tracking.csv", index=False)
    pd.DataFrame({"controller": ["tracking"], "robot": "A", "completion_time": [462.0]}).to_csv(
        new / "episodes-tracking.csv", index=False)
    pd.DataFrame({"kind": ["aisle"], "x0": [0.0]}).to_csv(new / "map.csv", index=False)
    assert experiments.run(size, root, reports, 1, only=["fig13_14"], controllers=["tracking"]) == []
    assert ran == [[], ["fig13_14 tracking paths"]]
    paths, records = pd.read_csv(old / "paths.csv"), pd.read_csv(old / "episodes.csv")
    assert list(zip(paths["controller"], paths["x"])) == [("ddqn", 1.0), ("tracking", 3.0)]
    assert list(zip(records["controller"], records["completion_time"])) == [("ddqn", 478.0), ("tracking", 462.0)]
    assert (old / "map.csv").exists()


def test_the_free_flow_bound_is_the_slowest_robots_task_alone_and_no_fleet_beats_it(tmp_path):
    """The bound of each table3 seed, from the job `--only table3-bound` runs: the largest
    free time at reset, which is what the robots' records give (task distance at 1 m/s plus
    10 s at K and 10 s at M), and tracking's fleet completion on that seed is never below it."""
    out = tmp_path / "free_flow.csv"
    experiments.free_flow_job(robots=4, obstacles="fixed", episodes=2, seed_base=experiments.TABLE3_SEED_BASE,
                              output=str(out))
    bounds = pd.read_csv(out).set_index("seed")["free_flow_bound"]
    assert list(bounds.index) == [experiments.TABLE3_SEED_BASE, experiments.TABLE3_SEED_BASE + 1]
    from agents.controllers.episode import run_episode
    from agents.controllers.rules import TrackingController
    from agents.training.config import make_config, make_env, read_config_file
    env = make_env(make_config(read_config_file(experiments.RECIPE), {"robots": 4, "safety": "shield"}))
    try:
        for seed, bound in bounds.items():
            records = run_episode(env, TrackingController(), seed)
            assert bound == pytest.approx((records["task_distance"] / 1.0 + 20.0).max())
            assert records["success"].all() and records["completion_time"].max() >= bound
    finally:
        env.close()


def test_run_all_skips_jobs_already_done(tmp_path):
    out = tmp_path / "done.csv"
    out.write_text("x\n1\n")
    job = Job("already", "agents.studies.experiments:episodes_job", str(out), (("policy", "missing.pt"),), cost=1)
    assert run_all([job], 1, tmp_path / "logs", "test") == []  # would fail if it ran
    assert not (tmp_path / "logs").exists()


# ---------------------------------------------------------------------------- hand-made CSVs
def hand_made_reports(root: Path):
    """Raw CSVs of every experiment, small and with known values."""
    rows = []
    for robots in (1, 8):
        for seed, level in enumerate((0.6, 0.8, 1.0)):
            for episode in (2, 4):
                for eval_seed in (0, 1):
                    rows.append({"algo": "ddqn", "train_seed": seed, "robots": robots, "episode": episode,
                                 "seed": eval_seed, "success_rate": level * episode / 4,
                                 "collisions": 0, "reward_per_step": 0.5})
    fig7 = pd.DataFrame(rows)
    fig8 = pd.concat([fig7[fig7["robots"] == 8], fig7[fig7["robots"] == 8].assign(algo="td3")])
    for name, frame in (("fig7", fig7), ("fig8", fig8)):
        (root / name).mkdir(parents=True)
        frame.to_csv(root / name / "episodes.csv", index=False)
    (root / "fig9").mkdir()
    pd.DataFrame([{"algo": a, "train_seed": s, "robots": 8, "episode": e, "reward_per_step": e / 10 + s,
                   "success_rate": 0.5} for a in ("ddqn", "dqn") for s in range(3) for e in range(1, 21)]
                 ).to_csv(root / "fig9" / "episodes.csv", index=False)
    (root / "fig10").mkdir()
    fit = []
    for s in range(3):
        y = np.arange(10.0) + s
        y_hat = y + (0.5 if s else -0.5)
        fit.append({"algo": "ddqn", "train_seed": s, "robots": 8, "seed": 0, "points": 10, "sum_y": y.sum(),
                    "sum_y2": (y ** 2).sum(), "sum_sq_error": ((y - y_hat) ** 2).sum(), "sum_y_hat": y_hat.sum(),
                    "truncated_robots": 0})
    pd.DataFrame(fit).to_csv(root / "fig10" / "episodes.csv", index=False)
    for exp in ("fig11", "fig12"):
        (root / exp).mkdir()
        cap = [{"controller": "ddqn", "train_seed": s, "obstacles": "fixed", "seed": k, "robots": n,
                "success_rate": 0.7 + 0.1 * s, "collisions": 1, "timeouts": 0, "completion_time": 300.0,
                "fleet_completion_time": np.nan, "accumulated_idle_time": 4.0, "idle_time": 0.5}
               for s in range(3) for n in (20, 40) for k in range(2)]
        cap += [{"controller": "tracking", "obstacles": "fixed", "seed": k, "robots": n, "success_rate": 0.9,
                 "collisions": 0, "timeouts": 0, "completion_time": 320.0, "fleet_completion_time": np.nan,
                 "accumulated_idle_time": 9.0, "idle_time": 1.0} for n in (20, 40) for k in range(6)]
        pd.DataFrame(cap).to_csv(root / exp / "episodes.csv", index=False)
    (root / "table3").mkdir()
    t3 = [{"controller": c, "train_seed": s, "obstacles": "fixed", "seed": k, "robots": 4, "success_rate": 1.0,
           "collisions": 0, "timeouts": 0, "completion_time": 200.0, "fleet_completion_time": base + 10 * s,
           "accumulated_idle_time": 2.0, "idle_time": 0.5}
          for c, base in (("ddqn", 400.0), ("dqn", 420.0)) for s in range(3) for k in range(2)]
    t3 += [{"controller": "tracking", "obstacles": "fixed", "seed": k, "robots": 4, "success_rate": 1.0,
            "collisions": 0, "timeouts": 0, "completion_time": 210.0, "fleet_completion_time": 450.0 + k,
            "accumulated_idle_time": 6.0, "idle_time": 1.5} for k in range(6)]
    pd.DataFrame(t3).to_csv(root / "table3" / "episodes.csv", index=False)
    pd.DataFrame({"seed": range(6), "robots": 4, "free_flow_bound": 400.0}).to_csv(root / "table3" / "free_flow.csv",
                                                                                   index=False)
    f = root / "fig13_14"
    f.mkdir()
    pd.DataFrame([{"kind": "aisle", "name": "", "x0": 0, "y0": 0, "x1": 28, "y1": 0},
                  {"kind": "pickup", "name": "K1", "x0": 10, "y0": 0, "x1": 10, "y1": 0},
                  {"kind": "dropoff", "name": "M1", "x0": 20, "y0": 0, "x1": 20, "y1": 0},
                  {"kind": "obstacle", "name": "Z1", "x0": 5, "y0": 0, "x1": 5, "y1": 0}]).to_csv(f / "map.csv", index=False)
    paths = []
    for c in ("ddqn", "tracking"):
        for robot in ("A", "D"):
            paths.append({"controller": c, "robot": robot, "t": 0.0, "x": 0.0, "y": 0.0, "phase": "start"})
            paths += [{"controller": c, "robot": robot, "t": float(t), "x": 3.0 * t, "y": 4.0 * t,
                       "phase": "to_pickup" if t < 3 else "to_dropoff"} for t in range(1, 6)]
    pd.DataFrame(paths).to_csv(f / "paths.csv", index=False)
    pd.DataFrame([{"controller": c, "robot": r, "outcome": "delivered", "completion_time": 50.0, "idle_time": 1.0}
                  for c in ("ddqn", "tracking") for r in ("A", "D")]).to_csv(f / "episodes.csv", index=False)
    (root / "compare").mkdir()
    rows = [{"controller": c, "mode": "one-task", "robots": n, "seed": k, "success_rate": level - 0.1 * k,
             "collisions": k, "timeouts": 0, "stranded": 0, "idle_time": 2.0, "completion_time": 300.0,
             "fleet_completion_time": 500.0, "wall_s": 1.0}
            for c, level in (("tracking", 0.9), ("planner", 1.0), ("ddqn", 0.8)) for n in (4, 8) for k in range(2)]
    rows += [{"controller": c, "mode": "lifelong", "robots": n, "seed": k, "orders": 10, "delivered": d,
              "throughput_per_h": 2.0 * d + k, "task_time": 400.0, "queue_time": 10.0, "late": 0, "idle_time": 3.0,
              "waiting_time": 1.0, "collisions": 0, "stranded": 0, "shift_s": 1800.0, "wall_s": 2.0}
             for c, d in (("tracking", 8), ("planner", 9), ("ddqn", 7)) for n in (4, 8) for k in range(2)]
    rows += [{**r, "mode": "saturated", "queue_time": 0.0, "throughput_per_h": r["throughput_per_h"] + 10}
             for r in rows if r["mode"] == "lifelong"]
    pd.DataFrame(rows).to_csv(root / "compare" / "episodes.csv", index=False)
    (root / "compare-tiny").mkdir()   # make compare LAYOUT=tiny
    pd.DataFrame([{**r, "layout": "tiny"} for r in rows]).to_csv(root / "compare-tiny" / "episodes.csv", index=False)


def test_report_rebuilds_every_experiment_from_csvs_alone(tmp_path):
    hand_made_reports(tmp_path)
    assert report.main(["--reports", str(tmp_path)]) == 0
    for exp, _ in report.EXPERIMENTS:
        assert (tmp_path / exp / "aggregated.csv").stat().st_size > 0
        assert list((tmp_path / exp).glob("*.png")), exp
    summary = (tmp_path / "summary.md").read_text()
    assert "Not run yet" not in summary and summary.count("**Paper:**") == len(report.EXPERIMENTS) + 1
    assert "## Comparison on tiny" in summary and (tmp_path / "compare-tiny" / "aggregated.csv").exists()

    # fig7 at 8 robots, episode 4: per-seed means 0.6, 0.8, 1.0 -> mean 0.8, t interval with 2 dof
    agg = pd.read_csv(tmp_path / "fig7" / "aggregated.csv")
    row = agg[(agg["metric"] == "success_rate") & (agg["robots"] == 8) & (agg["episode"] == 4)].iloc[0]
    half = stats.t.ppf(0.975, 2) * np.std([0.6, 0.8, 1.0], ddof=1) / np.sqrt(3)
    assert row["mean"] == pytest.approx(0.8) and row["ci_high"] == pytest.approx(0.8 + half)
    assert row["n"] == 3

    # fig10: R^2 per seed from the sums; y = 0..9 (+s), error 0.5 everywhere: 1 - 2.5 / 82.5
    fit = pd.read_csv(tmp_path / "fig10" / "aggregated.csv")
    r2 = fit[fit["metric"] == "r_squared"].iloc[0]
    assert r2["mean"] == pytest.approx(1 - 2.5 / 82.5)
    bias = fit[fit["metric"] == "bias"].iloc[0]
    assert bias["mean"] == pytest.approx((-0.5 + 0.5 + 0.5) / 3)

    # table3: tracking has no training seed, its spread is over its 6 episodes
    t3 = pd.read_csv(tmp_path / "table3" / "table3.csv")
    tr = t3[(t3["controller"] == "tracking") & (t3["metric"] == "fleet_completion_time")].iloc[0]
    assert tr["n"] == 6 and tr["mean"] == pytest.approx(452.5)
    over = t3[(t3["controller"] == "tracking") & (t3["metric"] == "completion_over_bound")].iloc[0]
    assert over["mean"] == pytest.approx(452.5 / 400.0)
    assert "fleet completion / free-flow bound" in summary and "tracking 1.125 to 1.137" in summary

    # compare: spread over episodes; the planner's lifelong throughput 18 and 19 -> 18.5
    cmp = pd.read_csv(tmp_path / "compare" / "aggregated.csv")
    thr = cmp[(cmp["metric"] == "throughput_per_h") & (cmp["controller"] == "planner") & (cmp["robots"] == 8)].iloc[0]
    assert thr["mode"] == "lifelong" and thr["n"] == 2 and thr["mean"] == pytest.approx(18.5)
    assert "8 robots lifelong: highest throughput reservation planner (18.50)" in summary
    assert "8 robots saturated: highest throughput reservation planner (28.50)" in summary
    assert "Saturated (an order always waits): throughput" in summary
    assert "4 robots one-task: highest success rate reservation planner (0.95)" in summary

    # rebuilding gives the same files
    before = summary
    assert report.main(["--reports", str(tmp_path)]) == 0
    assert (tmp_path / "summary.md").read_text() == before


def test_report_on_an_empty_folder_says_what_to_run(tmp_path, capsys):
    assert report.main(["--reports", str(tmp_path)]) == 2
    assert "make experiments" in capsys.readouterr().err
    assert not (tmp_path / "summary.md").exists()


@pytest.mark.parametrize("folder", ["reports", "reports/huber10"])
def test_committed_summary_is_what_the_committed_csvs_give(tmp_path, folder):
    """reports/summary.md in the repository (and the delta-10 run's beside it) is rebuilt,
    number for number, from its CSVs."""
    src = REPO / folder
    if not (src / "summary.md").exists():
        pytest.skip("no committed experiment results")
    # the paper's experiments, and the comparisons the report finds beside them (compare-<name>/)
    for exp in [e for e, _ in report.EXPERIMENTS] + sorted(f.name for f in src.glob("compare-*")):
        for name in ("episodes.csv", "map.csv", "paths.csv", "free_flow.csv"):
            if (src / exp / name).exists():
                (tmp_path / exp).mkdir(exist_ok=True)
                shutil.copy(src / exp / name, tmp_path / exp / name)
    assert report.main(["--reports", str(tmp_path)]) == 0
    # (a summary names its own folder where it says what is not run yet)
    assert (tmp_path / "summary.md").read_text().replace(str(tmp_path), folder) == (src / "summary.md").read_text()


def test_bench_writes_its_figures_and_rerunning_a_part_keeps_the_others(tmp_path):
    """`make bench` parts write one row per figure with unit, target and command (no
    timing is asserted); --only replaces that part's rows and keeps the rest."""
    from agents import bench
    out = tmp_path / "bench.csv"
    pd.DataFrame([{"quick": False, "section": "memory", "figure": "kept", "value": 1.0, "unit": "MiB",
                   "target": "", "parameters": "{}", "command": "x"}]).to_csv(out, index=False)
    assert bench.main(["--quick", "--only", "learner", "--out", str(out)]) == 0
    table = pd.read_csv(out)
    assert set(table["section"]) == {"memory", "learner", "replay"}
    assert (table["figure"] == "kept").sum() == 1
    learner = table[table["section"] == "learner"]
    rates = learner[learner["figure"].str.contains("per second")]   # (a difference of two timings may be < 0)
    assert rates["figure"].str.contains("updates per second").any() and (rates["value"] > 0).all()
    assert learner["value"].notna().all()
    assert table["command"].notna().all()


def test_step_split_adds_up_and_counts_sumo_in_both_loops(capsys):
    """`python -m agents.bench --robots N --split`: env.step's CPU time split into SUMO's
    step, the subscription read and the rest; SUMO's step is counted inside both loops."""
    from agents import bench
    from agents.studies.env_bench import split
    r = split("tiny", 3, 20, repeats=1)
    assert r["sumo_step_ms"] > 0 and r["read_ms"] > 0 and 0 < r["bare_step_ms"] <= r["bare_ms"]
    assert abs(r["sumo_step_ms"] + r["read_ms"] + r["ours_ms"] - r["env_ms"]) < 1e-9
    assert r["floor"] == pytest.approx((r["sumo_step_ms"] + r["read_ms"]) / r["bare_ms"])
    assert bench.main(["--robots", "3", "--layout", "tiny", "--steps", "10", "--split"]) == 0
    assert "with nothing of ours" in capsys.readouterr().out


def test_the_step_benchmark_refuses_a_bad_option_in_one_line(capsys):
    """`python -m agents.bench --robots N` with an option the environment refuses: one
    error line, exit 2, and no table begun."""
    from agents import bench
    assert bench.main(["--robots", "3", "--layout", "tiny", "--steps", "5", "--safety", "none",
                       "--zone-order", "slack"]) == 2
    out = capsys.readouterr()
    assert out.out == "" and out.err.strip().count("\n") == 0 and "use --safety shield or drop --zone-order" in out.err
    assert bench.main(["--robots", "3", "--layout", "tiny", "--steps", "5", "--layout", "no-such-floor"]) == 2
    out = capsys.readouterr()
    assert out.out == "" and out.err.strip().count("\n") == 0 and "no-such-floor" in out.err
    assert bench.main(["--robots", "3", "--layout", "tiny", "--steps", "5", "--zone-order", "slack"]) == 0
    out = capsys.readouterr().out
    assert "tiny" in out and "least slack first" in out


def test_step_benchmark_options_without_robots_are_refused(tmp_path, capsys):
    """An option of the step benchmark given without --robots would be ignored by the whole
    suite: refused in one line, exit 2, nothing written."""
    from agents import bench
    out = tmp_path / "bench.csv"
    assert bench.main(["--quick", "--only", "learner", "--zone-order", "slack", "--split", "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.strip().count("\n") == 0 and "--zone-order --split belong to the step benchmark" in err
    assert not out.exists()
