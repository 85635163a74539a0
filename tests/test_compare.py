"""`make compare` on another floor than paper: every controller in every setting (one task,
demand-limited and saturated shifts), its own folder of results, and rows that say where
they ran."""
import pandas as pd

from agents import compare
from agents.studies.compare import MODES, SIZES, folder, plan


def test_compare_runs_on_a_named_layout(tmp_path):
    assert compare.main(["--quick", "--layout", "tiny", "--robots", "2", "--jobs", "1",
                         "--runs", str(tmp_path / "runs"), "--reports", str(tmp_path / "reports")]) == 0
    table = pd.read_csv(tmp_path / "reports" / "quick" / "compare-tiny" / "episodes.csv")
    assert set(table["layout"]) == {"tiny"} and set(table["robots"]) == {2}
    assert set(table["mode"]) == set(MODES) and set(table["controller"]) == {"tracking", "tracking-balanced", "planner", "ddqn",
                                                                                "ddqn-shield"}
    assert (table.loc[table["controller"] == "ddqn-shield", "collisions"] == 0).all()   # run under the shield
    saturated = table[table["mode"] == "saturated"]
    assert (saturated["queue_time"] == 0).all() and (saturated["delivered"] >= 2).all()
    assert not (tmp_path / "reports" / "quick" / "compare").exists()   # paper's results are left alone
    from analysis.report import build
    build(tmp_path / "reports" / "quick")   # the summary's heading names the controllers that ran there
    summary = (tmp_path / "reports" / "quick" / "summary.md").read_text()
    assert ("## Comparison on tiny: Double-DQN (proposed), tracking, balanced tracking, reservation planner and "
            "Double-DQN under the shield") in summary


def test_full_compare_covers_4_to_160_robots_and_five_shifts_per_setting(tmp_path):
    jobs = plan(SIZES["full"], tmp_path, "policy.pt", "paper")
    runs = {(dict(j.args)["mode"], dict(j.args)["robots"]) for j in jobs}
    assert {r for _, r in runs} == {4, 8, 20, 40, 80, 160}
    for mode in ("lifelong", "saturated"):
        seeds = {dict(j.args)["seed"] for j in jobs if dict(j.args)["mode"] == mode}
        assert len(seeds) >= 5
    assert folder("paper") == "compare" and folder("large") == "compare-large"


def test_compare_can_run_some_settings_and_controllers_on_the_full_runs_seeds(tmp_path):
    some = plan(SIZES["full"], tmp_path, "policy.pt", "paper", (20, 160), ("saturated",), ("tracking", "planner"))
    args = [dict(j.args) for j in some]
    assert {a["mode"] for a in args} == {"saturated"} and {a["controller"] for a in args} == {"tracking", "planner"}
    assert len(some) == 2 * 2 * SIZES["full"].lifelong_episodes
    every = {j.output for j in plan(SIZES["full"], tmp_path, "policy.pt", "paper", (20, 160))}
    assert {j.output for j in some} < every     # the same episodes (and files) as in the whole comparison


def test_a_run_of_some_settings_updates_their_rows_and_keeps_the_rest(tmp_path):
    """gather: rerunning one controller replaces its rows and leaves the others' rows."""
    from agents.studies.compare import gather
    from agents.studies.jobs import Job

    def episodes(controller, value):
        jobs = []
        for seed in (1, 2):
            out = tmp_path / "runs" / f"{controller}-{seed}-{value}.csv"
            out.parent.mkdir(parents=True, exist_ok=True)
            pd.DataFrame([{"mode": "saturated", "robots": 20, "controller": controller, "seed": seed,
                           "throughput_per_h": value}]).to_csv(out, index=False)
            jobs.append(Job(f"{controller} {seed}", "x:y", str(out), (), 1.0))
        return jobs

    reports = tmp_path / "reports"
    gather(episodes("tracking", 100.0) + episodes("planner", 90.0), reports)
    table = pd.read_csv(gather(episodes("planner", 95.0), reports))
    assert len(table) == 4
    by = table.set_index(["controller", "seed"])["throughput_per_h"]
    assert by["tracking"].tolist() == [100.0, 100.0] and by["planner"].tolist() == [95.0, 95.0]


def test_validation_seeds_run_the_same_settings_on_seeds_apart_from_the_test_seeds(tmp_path):
    from agents.training.seeds import TEST_SEED_BASE, VALIDATION_SEED_BASE
    test = plan(SIZES["full"], tmp_path, "policy.pt", "paper", (40,), ("saturated",), ("planner",))
    val = plan(SIZES["full"], tmp_path, "policy.pt", "paper", (40,), ("saturated",), ("planner",), "validation")
    test_seeds = {dict(j.args)["seed"] for j in test}
    val_seeds = {dict(j.args)["seed"] for j in val}
    assert len(val_seeds) == len(test_seeds) and not val_seeds & test_seeds
    assert all(VALIDATION_SEED_BASE <= s < TEST_SEED_BASE for s in val_seeds)
    assert folder("paper", "validation") == "compare-validation" and folder("large", "validation") == "compare-large-validation"


def test_a_policy_is_known_by_its_file_not_its_path_and_ddqn_shield_must_be_a_shield_policy(tmp_path, capsys):
    """Another policy under the same --checkpoint path gets episodes of its own (never the
    last one's, skipped as done); a policy trained without the shield is refused as
    ddqn-shield in one line, before anything runs."""
    from agents.studies.compare import BUNDLED, BUNDLED_SHIELD
    policy = tmp_path / "policy.pt"
    policy.write_bytes(BUNDLED.read_bytes())
    first = {dict(j.args)["controller"]: j.output for j in plan(SIZES["quick"], tmp_path, str(policy), "tiny", (2,),
                                                                  ("one-task",), shield_checkpoint=str(policy))}
    policy.write_bytes(BUNDLED_SHIELD.read_bytes())
    second = {dict(j.args)["controller"]: j.output for j in plan(SIZES["quick"], tmp_path, str(policy), "tiny", (2,),
                                                                   ("one-task",), shield_checkpoint=str(policy))}
    assert first["tracking"] == second["tracking"] and first["planner"] == second["planner"]
    assert first["ddqn"] != second["ddqn"] and first["ddqn-shield"] != second["ddqn-shield"]
    code = compare.main(["--quick", "--layout", "tiny", "--robots", "2", "--controllers", "ddqn-shield",
                         "--shield-checkpoint", str(BUNDLED), "--runs", str(tmp_path / "runs"),
                         "--reports", str(tmp_path / "reports")])
    err = capsys.readouterr().err.strip()
    assert code == 2 and err.startswith("error: ") and "\n" not in err and "trained with safety none" in err
    assert not (tmp_path / "runs").exists() and not (tmp_path / "reports").exists()
