"""Jobs that run in a pool of processes, each one simulation at a time, and that a stopped
run skips when it is started again: the runner of the experiments and the comparison.

A job is done when its output file exists; every job body writes that file atomically,
so a killed run leaves nothing half-written and continues where it stopped.
"""
from __future__ import annotations

import argparse
import contextlib
import importlib
import multiprocessing
import signal
import sys
import time
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass
from pathlib import Path


@dataclass(frozen=True)
class Job:
    name: str
    body: str            # "module:function" that does it, called with args and output
    output: str          # the file whose presence means the job is done
    args: tuple          # keyword arguments as (key, value) pairs
    cost: float          # rough relative cost, to start the longest first

    def kwargs(self) -> dict:
        return dict(self.args)


def _end_with_the_runner():
    """A job process ends when the runner does, even when the runner is killed (Linux's
    PR_SET_PDEATHSIG): no orphaned training goes on using the cores. What it was writing is
    atomic, so nothing is half-written, and the next run resumes it."""
    if sys.platform.startswith("linux"):
        import ctypes
        ctypes.CDLL(None, use_errno=True).prctl(1, signal.SIGKILL)


def run_job(job: Job, log_dir: str) -> tuple[str, float]:
    """In a pool process (one SUMO at a time): run `job` with its output going to a log."""
    log = Path(log_dir) / (job.name.replace(" ", "_") + ".log")
    log.parent.mkdir(parents=True, exist_ok=True)
    start = time.perf_counter()
    with log.open("a") as f, contextlib.redirect_stdout(f), contextlib.redirect_stderr(f):
        module, function = job.body.split(":")
        getattr(importlib.import_module(module), function)(**job.kwargs(), output=job.output)
    return job.name, time.perf_counter() - start


def run_all(jobs: list[Job], parallel: int, log_dir: Path, label: str) -> list[str]:
    """Run the jobs whose output is missing, longest first, `parallel` at a time; return
    the names of those that failed (the others still run)."""
    todo = sorted((j for j in jobs if not Path(j.output).exists()), key=lambda j: -j.cost)
    if len(todo) < len(jobs):
        print(f"{label}: {len(jobs) - len(todo)} of {len(jobs)} already done")
    failed = []
    if not todo:
        return failed
    ctx = multiprocessing.get_context("spawn")
    # processes are reused from job to job (each job closes its simulation), which saves
    # importing torch and SUMO again for every one of the many short evaluations
    with ProcessPoolExecutor(max_workers=parallel, mp_context=ctx, initializer=_end_with_the_runner) as pool:
        futures = {pool.submit(run_job, j, str(log_dir)): j for j in todo}
        for k, fut in enumerate(as_completed(futures), 1):
            job = futures[fut]
            try:
                _, seconds = fut.result()
                print(f"{label} [{k}/{len(todo)}] {job.name}: {seconds:.0f} s", flush=True)
            except Exception as exc:  # one failed job must not stop the others
                failed.append(job.name)
                first = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
                print(f"{label} [{k}/{len(todo)}] {job.name}: FAILED ({first}); see {log_dir}", flush=True)
    return failed


def parallel_jobs(text: str) -> int:
    """The argparse type of a command's --jobs: how many jobs run at once, at least 1."""
    try:
        n = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"--jobs {text!r} must be a whole number") from None
    if n < 1:
        raise argparse.ArgumentTypeError(f"--jobs {n} must be at least 1")
    return n


def add_study_arguments(parser, quick_help: str):
    """The flags every resumable study takes: --quick (small, same code) and --jobs."""
    parser.add_argument("--quick", action="store_true", help=quick_help)
    parser.add_argument("--jobs", type=parallel_jobs, default=2, help="jobs run at once, each in its own process")


def exit_code(failed: list[str], what: str, log_dir: Path) -> int:
    """A study's exit code: 1, with a one-line error naming the failed jobs, if any failed."""
    if not failed:
        return 0
    shown = ", ".join(failed[:3]) + (f" and {len(failed) - 3} more" if len(failed) > 3 else "")
    print(f"error: {len(failed)} {what} failed ({shown}); their logs are in {log_dir}; "
          "run the same command again to retry them", file=sys.stderr)
    return 1
