"""agents.choose: one policy chosen among runs on spare validation shifts, by its worst ratio
to tracking over the fleet sizes, copied where asked with the table that chose it."""
import shutil

import pandas as pd
import pytest

from agents import choose
from agents.studies.compare import BUNDLED_SHIELD
from agents.studies.choose import NothingDelivered, ranking
from agents.studies.jobs import EPISODE_VERSION
from agents.training.seeds import SPARE_VALIDATION_SEED_BASE, TEST_SEED_BASE


def shifts(rows):
    return pd.DataFrame([{"candidate": c, "robots": n, "seed": s, "deliveries_per_hour": d, "collisions": 0,
                          "idle_time_s": 0.0, "detours": 0.0} for c, n, s, d in rows])


def test_the_worst_ratio_ranks_then_the_mean_then_the_order_given():
    table = ranking(shifts([
        ("tracking", 40, 1, 100.0), ("tracking", 40, 2, 120.0), ("tracking", 160, 1, 200.0),
        ("steady", 40, 1, 110.0), ("steady", 40, 2, 110.0), ("steady", 160, 1, 210.0),    # 1.000 and 1.05
        ("uneven", 40, 1, 150.0), ("uneven", 40, 2, 150.0), ("uneven", 160, 1, 190.0),    # 1.364 but 0.95
        ("twin", 40, 1, 110.0), ("twin", 40, 2, 110.0), ("twin", 160, 1, 210.0),          # as steady, given later
    ]), ["uneven", "steady", "twin"])
    best = table[table["rank"] == 1]
    assert set(best["candidate"]) == {"steady"}
    assert best.set_index("robots")["tracking_per_hour"].to_dict() == {40: 110.0, 160: 200.0}
    assert best["score"].iloc[0] == pytest.approx(1.0)
    assert table.groupby("candidate")["rank"].first().to_dict() == {"steady": 1, "twin": 2, "uneven": 3}
    with pytest.raises(NothingDelivered, match="longer --shift"):
        ranking(shifts([("tracking", 40, 1, 0.0), ("a", 40, 1, 5.0)]), ["a"])
    with pytest.raises(NothingDelivered, match="none of the runs delivered"):
        ranking(shifts([("tracking", 40, 1, 5.0), ("a", 40, 1, 0.0), ("b", 40, 1, 0.0)]), ["a", "b"])


@pytest.fixture(scope="module")
def two_runs(tmp_path_factory):
    """Two candidates that deliver in a short shift: copies of the bundled shield policy (they
    tie, so the order given decides; the ranking rule itself is tested above)."""
    root = tmp_path_factory.mktemp("runs")
    for name in ("s0", "s1"):
        (root / name).mkdir()
        shutil.copyfile(BUNDLED_SHIELD, root / name / "best_policy.pt")
    return root


def test_it_copies_the_best_ranked_run_and_writes_the_table_beside_it(two_runs, tmp_path, capsys):
    out = tmp_path / "bundle" / "chosen.pt"
    args = ["--runs", str(two_runs / "s0"), str(two_runs / "s1"), "--robots", "4", "8", "--shifts", "1",
            "--shift", "600", "--out", str(out), "--work", str(tmp_path / "work"), "--jobs", "1"]
    assert choose.main(args) == 0
    table = pd.read_csv(out.with_suffix(".choice.csv"))
    assert sorted(table["candidate"].unique()) == ["s0", "s1"] and set(table["robots"]) == {4, 8}
    assert (table["tracking_per_hour"] > 0).all() and (table["deliveries_per_hour"] > 0).all()
    assert table.loc[table["rank"] == 1, "candidate"].unique().tolist() == ["s0"]   # a tie: the first given
    assert out.read_bytes() == BUNDLED_SHIELD.read_bytes()
    # every shift on spare validation seeds, none on test seeds, each a file of its own
    files = sorted((tmp_path / "work" / f"shifts-e{EPISODE_VERSION}").glob("*.csv"))
    seeds = pd.concat([pd.read_csv(f) for f in files])["seed"]
    assert len(files) == 3 * 2 and set(seeds) == {SPARE_VALIDATION_SEED_BASE} and (seeds < TEST_SEED_BASE).all()
    # a second call reruns nothing and chooses the same
    capsys.readouterr()
    assert choose.main(args) == 0
    assert "6 of 6 already done" in capsys.readouterr().out
    assert out.read_bytes() == BUNDLED_SHIELD.read_bytes()


@pytest.mark.parametrize("args, words", [
    (["--runs", "{runs}/s0", "--robots", "2", "3", "--shifts", "1", "2", "3"],
     "--shifts gives 3 counts for 2 fleet sizes"),
    (["--runs", "{runs}/s0", "--robots", "4", "4"], "names a fleet size twice"),
    (["--runs", "{runs}/nowhere"], "nowhere does not exist"),
    (["--runs", "{runs}/s0", "{runs}/s0/"], "names one run twice"),
    (["--runs", "{runs}/s0", "{tmp}/s0"], "the runs must have different names"),
    (["--runs", "{runs}/s0", "--robots", "100000"], "has only"),
    (["--runs", "{runs}/s0", "--shift", "20"], "--shift 20 must be a shift's length"),
    (["--runs", "{runs}/s0", "--shift", "nan"], "--shift nan must be a shift's length"),
    (["--runs", "{runs}/s0", "--out", "{tmp}/chosen.csv"], "must name a .pt file"),
    (["--runs", "{runs}/s0", "--out", "{tmp}/a-file/chosen.pt"], "is a file, not a folder"),
    (["--runs", "{runs}/s0", "--out", "{tmp}/folder.pt"], "is a folder; give a file name"),
])
def test_bad_input_is_one_line_and_nothing_is_written(two_runs, tmp_path, capsys, args, words):
    (tmp_path / "s0").mkdir()
    shutil.copyfile(BUNDLED_SHIELD, tmp_path / "s0" / "best_policy.pt")
    (tmp_path / "a-file").write_text("not a folder\n")
    (tmp_path / "folder.pt").mkdir()
    before = sorted(tmp_path.rglob("*"))
    argv = [a.format(runs=two_runs, tmp=tmp_path) for a in args]
    if "--out" not in argv:
        argv += ["--out", str(tmp_path / "chosen.pt")]
    argv += ["--work", str(tmp_path / "work")]
    assert choose.main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("error: ") and "\n" not in err and words in err, err
    assert sorted(tmp_path.rglob("*")) == before


def test_ctrl_c_stops_the_shifts_in_one_line_and_a_rerun_goes_on(tmp_path):
    """SIGINT once the shifts are under way: exit 130, one error line, no traceback from the
    runner or its job processes, no policy or table written, no job process left."""
    import signal
    import subprocess
    import sys
    import time
    out = tmp_path / "chosen.pt"
    cmd = [sys.executable, "-m", "agents.choose", "--runs", str(BUNDLED_SHIELD), "--robots", "40", "--shifts", "4",
           "--out", str(out), "--work", str(tmp_path / "work"), "--jobs", "2"]
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    seen, start = "", time.time()
    while "choose 0/" not in seen and time.time() - start < 60:   # the bar: the job processes are starting
        seen += proc.stderr.read(1)
    time.sleep(1.0)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=60)
    text = seen + err   # the bar's lines, then the one error line
    assert proc.returncode == 130, text
    assert text.count("error: ") == 1 and "Traceback" not in text and "KeyboardInterrupt" not in text, text
    assert text.strip().splitlines()[-1].endswith("error: stopped (Ctrl-C); the choose jobs finished are kept, "
                                                  "the others were not written: run the same command again to go on")
    assert not out.exists() and not out.with_suffix(".choice.csv").exists()
    left = subprocess.run(["pgrep", "-f", str(tmp_path / "work")], capture_output=True, text=True).stdout
    assert left == ""
