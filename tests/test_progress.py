"""The progress bars of the long commands: run_all's bar over its jobs (experiments and
compare), bench's over its parts and soak's over the training episodes it watches. Bars go
to stderr; the per-job lines and the tables stay on stdout."""
import re
import sys
from pathlib import Path

from agents.studies.jobs import Job, run_all


# job bodies: the pool's spawned processes import this module by name (pytest puts tests/ on
# sys.path, and spawn passes sys.path on to them)
def write_job(text: str, output: str) -> None:
    Path(output).write_text(text)


def failing_job(output: str) -> None:
    raise RuntimeError("this job fails on purpose")


def test_run_all_shows_a_bar_over_its_jobs_and_keeps_the_job_lines(tmp_path, capsys):
    module = Path(__file__).stem
    assert Path(sys.modules[__name__].__file__).parent in [Path(p) for p in sys.path if p]
    jobs = [Job(f"write {k}", f"{module}:write_job", str(tmp_path / f"{k}.txt"), (("text", str(k)),), cost=1 + k)
            for k in range(3)]
    jobs.append(Job("broken", f"{module}:failing_job", str(tmp_path / "never.txt"), (), cost=0.5))
    failed = run_all(jobs, 2, tmp_path / "logs", "demo")
    out, err = capsys.readouterr()
    assert failed == ["broken"]
    assert [(tmp_path / f"{k}.txt").read_text() for k in range(3)] == ["0", "1", "2"]
    # stdout: one line per job, as before, the failure with its reason and where its log is
    lines = out.splitlines()
    assert len(lines) == 4, out
    assert {re.sub(r"^demo \[\d/4\] ", "", line).split(":")[0] for line in lines} == {"write 0", "write 1",
                                                                                       "write 2", "broken"}
    assert sorted(int(re.match(r"demo \[(\d)/4\]", line).group(1)) for line in lines) == [1, 2, 3, 4]
    assert any("FAILED (this job fails on purpose); see" in line for line in lines), out
    log = (tmp_path / "logs" / "broken.log").read_text()   # the traceback, down to the job's own line
    assert "in failing_job" in log and log.strip().endswith("RuntimeError: this job fails on purpose")
    # stderr: the bar, ending at 4 of 4 jobs and all the work, with the time elapsed and left
    assert "demo 0/4 done" in err
    last = err.replace("\r", "\n").strip().splitlines()[-1]
    assert re.fullmatch(r"demo 4/4 done \|.*\| 100% of the work, \d\d:\d\d elapsed, \d\d:\d\d left", last), err
    assert "demo" not in out.replace("demo [", "")  # no bar on stdout

    # run again: everything written is skipped, only the failed job runs (and fails) again
    failed = run_all(jobs, 2, tmp_path / "logs", "demo")
    out, err = capsys.readouterr()
    assert failed == ["broken"]
    assert out.splitlines()[0] == "demo: 3 of 4 already done"
    assert "demo 1/1 done" in err


def test_bench_shows_a_bar_over_its_parts_with_the_figures_above_it(capsys):
    from agents.studies import bench
    table = bench.run(["learner"], quick=True)
    out, err = capsys.readouterr()
    assert set(table["section"]) == {"learner", "replay"}
    assert "3. learner and replay" in out and "Double-DQN updates per second" in out
    lines = err.strip().splitlines()  # not a terminal: one whole line per step
    assert lines[0].startswith("bench 0/1 parts done |") and lines[0].endswith("? left, now: learner"), err
    assert re.fullmatch(r"bench 1/1 parts done \|#+\| \d\d:\d\d elapsed, 00:00 left", lines[-1]), err
    assert "updates per second" not in err and "\r" not in err


def test_soak_shows_a_bar_over_the_episodes_it_watches(tmp_path, capsys):
    from agents.studies.soak import soak
    row = soak(tmp_path / "long", "tiny", 1, 4, 1, 5000)
    err = capsys.readouterr().err
    assert row["check"].startswith("4 episodes")
    assert err.startswith("soak: 4 episodes:   0%|"), err
    last = err.strip().splitlines()[-1]
    assert re.match(r"soak: 4 episodes: 100%\|#+\| 4/4 \[\d\d:\d\d<00:00, .*ep.*, rss \d+ MiB\]$", last), err
