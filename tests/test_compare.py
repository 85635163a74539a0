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
    assert set(table["mode"]) == set(MODES) and set(table["controller"]) == {"tracking", "planner", "ddqn"}
    saturated = table[table["mode"] == "saturated"]
    assert (saturated["queue_time"] == 0).all() and (saturated["delivered"] >= 2).all()
    assert not (tmp_path / "reports" / "quick" / "compare").exists()   # paper's results are left alone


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
