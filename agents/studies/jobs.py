"""Jobs that run in a pool of processes, each one simulation at a time, and that a stopped
run skips when it is started again: the runner of the experiments and the comparison.

A job is done when its output file exists; every job body writes that file atomically,
so a killed run leaves nothing half-written and continues where it stopped.

`Bar` is the progress bar of the long studies (experiments, compare, bench, soak): done,
total and time left on stderr, redrawn in place on a terminal and one line per step in a log.
"""
from __future__ import annotations

import argparse
import contextlib
import hashlib
import importlib
import multiprocessing
import os
import signal
import sys
import threading
import time
import traceback
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from dataclasses import dataclass
from pathlib import Path

from tqdm import tqdm


# Bumped with every change that alters episodes (and so rewrites tests/golden): the studies
# keep their episodes and trainings in folders named by it, so a study started again after
# such a change runs them again instead of reusing what the old simulation made.
# 2: every robot at speed factor 1, junction crossings measured over all their internal lanes.
# 3: the shield's rules by default: least slack first, station lanes, exit first (sumo_env.env.SHIELD_DEFAULTS).
# 4: the shield's room counted on the lane a robot enters (lane_room, one of SHIELD_DEFAULTS).
EPISODE_VERSION = 4


@dataclass(frozen=True)
class Job:
    name: str
    body: str            # "module:function" that does it, called with args and output
    output: str          # the file whose presence means the job is done
    args: tuple          # keyword arguments as (key, value) pairs
    cost: float          # rough relative cost, to start the longest first

    def kwargs(self) -> dict:
        return dict(self.args)


def file_digest(path) -> str:
    """A short digest of an input file (a policy), for the names of the job outputs made
    from it: another file under the same path gets jobs of its own, never the last one's
    results skipped as done."""
    p = Path(path)
    return hashlib.sha256(p.read_bytes()).hexdigest()[:12] if p.is_file() else "missing"


STOP_GRACE = 60.0   # s the runner waits, after Ctrl-C, for its jobs to stop on their own (a training saves first)
_job = {"running": False, "stopping": False}   # in a job process: whether a job runs, and whether it was told to stop


class JobStopped(Exception):
    """A job cut short by Ctrl-C; the runner is stopping too, and says so."""


def _end_with_the_runner():
    """A job process ends when the runner does, even when the runner is killed (Linux's
    PR_SET_PDEATHSIG): no orphaned training goes on using the cores. What it was writing is
    atomic, so nothing is half-written, and the next run resumes it. Ctrl-C, or the runner's
    SIGTERM after one, stops it without a traceback on the terminal (_stop_job)."""
    if sys.platform.startswith("linux"):
        import ctypes
        ctypes.CDLL(None, use_errno=True).prctl(1, signal.SIGKILL)
    signal.signal(signal.SIGINT, _stop_job)
    signal.signal(signal.SIGTERM, _stop_job)


def _stop_job(signum, frame):
    """In a job process: a running job gets a KeyboardInterrupt, as it would alone (a training
    saves its checkpoint; its output goes to its log); an idle process starts no other job and
    ends when the runner closes the pool. Only the first signal counts, so that a second
    cannot cut a checkpoint being saved."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_IGN)
    _job["stopping"] = True
    if _job["running"]:
        raise KeyboardInterrupt


def run_job(job: Job, log_dir: str) -> tuple[str, float]:
    """In a pool process (one SUMO at a time): run `job` with its output going to a log."""
    if _job["stopping"]:
        raise JobStopped(job.name)
    log = Path(log_dir) / (job.name.replace(" ", "_") + ".log")
    log.parent.mkdir(parents=True, exist_ok=True)
    start = time.perf_counter()
    _job["running"] = True
    try:
        with log.open("a") as f, contextlib.redirect_stdout(f), contextlib.redirect_stderr(f):
            module, function = job.body.split(":")
            try:
                getattr(importlib.import_module(module), function)(**job.kwargs(), output=job.output)
            except Exception:   # the log says where it failed, not only the line the study prints
                traceback.print_exc(file=f)
                raise
    except BaseException:
        if _job["stopping"]:
            raise JobStopped(job.name) from None
        raise
    finally:
        _job["running"] = False
    return job.name, time.perf_counter() - start


def run_all(jobs: list[Job], parallel: int, log_dir: Path, label: str) -> list[str]:
    """Run the jobs whose output is missing, longest first, `parallel` at a time; return
    the names of those that failed (the others still run).

    One line per finished job goes to stdout; a bar on stderr shows the jobs done, the share
    of the work done (weighted by the jobs' costs) and the time left at the pace so far."""
    todo = sorted((j for j in jobs if not Path(j.output).exists()), key=lambda j: -j.cost)
    if len(todo) < len(jobs):
        print(f"{label}: {len(jobs) - len(todo)} of {len(jobs)} already done", flush=True)
    failed = []
    if not todo:
        return failed
    ctx = multiprocessing.get_context("spawn")
    # each job's share of the bar: its cost plus a start-up common to all (a process, a
    # policy, a SUMO reset), half an average job's (in a --quick run it is nearer a whole one)
    start_up = 0.5 * sum(max(j.cost, 0.0) for j in todo) / len(todo) or 1.0
    weight = {id(j): max(j.cost, 0.0) + start_up for j in todo}
    # the time left at the average pace (smoothing 0): the longest jobs run first, so the
    # last few to end say little about the ones still to come
    bar = Bar(total=sum(weight.values()), desc=f"{label} 0/{len(todo)}", smoothing=0,
              bar_format="{desc} done |{bar}| {percentage:3.0f}% of the work, {elapsed} elapsed, {remaining} left")
    # processes are reused from job to job (each job closes its simulation), which saves
    # importing torch and SUMO again for every one of the many short evaluations
    # Ctrl-C is remembered as well as raised: a KeyboardInterrupt that lands inside the
    # executor's own machinery (starting a job process) can be lost there, and the flag,
    # checked twice a second, still stops the run
    stop = {"asked": False}
    previous = signal.getsignal(signal.SIGINT)

    def ask_stop(signum, frame):
        stop["asked"] = True
        raise KeyboardInterrupt

    signal.signal(signal.SIGINT, ask_stop)
    try:
        with bar, ProcessPoolExecutor(max_workers=parallel, mp_context=ctx, initializer=_end_with_the_runner) as pool:
            try:
                futures = {pool.submit(run_job, j, str(log_dir)): j for j in todo}
                _collect(futures, bar, weight, label, log_dir, failed, stop)
            except KeyboardInterrupt:   # the jobs running are stopped; what is done stays done (atomic outputs)
                _stop_pool(pool)
                print(f"error: stopped (Ctrl-C); the {label} jobs finished are kept, the others were not written: "
                      "run the same command again to go on", file=sys.stderr)
                raise SystemExit(130) from None
    finally:
        signal.signal(signal.SIGINT, previous)
    return failed


def _stop_pool(pool):
    """After Ctrl-C: no new job starts; every job process is told (SIGTERM, which _stop_job
    turns into the KeyboardInterrupt a training saves its checkpoint on) and given STOP_GRACE
    seconds to end, then killed."""
    processes = list(getattr(pool, "_processes", {}).values())
    pool.shutdown(wait=False, cancel_futures=True)
    for process in processes:   # (those Ctrl-C reached from the terminal ignore this second signal)
        if process.is_alive():
            os.kill(process.pid, signal.SIGTERM)
    deadline = time.monotonic() + STOP_GRACE
    for process in processes:
        process.join(max(deadline - time.monotonic(), 0.0))
        if process.is_alive():
            process.kill()


def _finished(futures: dict, stop: dict):
    """The futures as they finish (those finishing together in the order submitted), with a
    KeyboardInterrupt as soon as `stop` says Ctrl-C was pressed."""
    order = {fut: k for k, fut in enumerate(futures)}
    pending = set(futures)
    while pending:
        if stop["asked"]:
            raise KeyboardInterrupt
        done, pending = wait(pending, timeout=0.5, return_when=FIRST_COMPLETED)
        yield from sorted(done, key=order.get)


def _collect(futures: dict, bar, weight: dict, label: str, log_dir: Path, failed: list, stop: dict):
    """run_all's loop over the jobs as they finish: a line and a step of the bar for each,
    and the names of those that failed added to `failed`."""
    for k, fut in enumerate(_finished(futures, stop), 1):
        job = futures[fut]
        try:
            _, seconds = fut.result()
            bar.say(f"{label} [{k}/{len(futures)}] {job.name}: {seconds:.0f} s")
        except Exception as exc:  # one failed job must not stop the others
            failed.append(job.name)
            first = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
            bar.say(f"{label} [{k}/{len(futures)}] {job.name}: FAILED ({first}); see {log_dir}")
        bar.set_description_str(f"{label} {k}/{len(futures)}", refresh=False)
        bar.update(weight[id(job)])


class _Nowhere:
    def write(self, text: str) -> int:
        return len(text)

    def flush(self):
        pass


class Bar(tqdm):
    """The progress bar of a long study (tqdm, on stderr).

    On a terminal it is redrawn in place, and every `tick` seconds too, so the clock and the
    time left move on during a long step. Anywhere else (a pipe, a log file, CI) it writes
    one whole line each time it moves (at most one per `log_every` seconds, and the last),
    instead of one line of carriage returns. `say` prints a line to stdout above the bar;
    within `printing_above()`, all of stdout goes there."""

    def __init__(self, *args, tick: float | None = 1.0, log_every: float = 0.0, **kwargs):
        self.live = _is_terminal(sys.stderr)
        self._stderr = sys.stderr
        self._shown = None
        self._log_every, self._logged_at = log_every, -float("inf")
        self._stop = threading.Event()
        kwargs.setdefault("dynamic_ncols", True)
        super().__init__(*args, file=self._stderr if self.live else _Nowhere(), miniters=0, leave=True, **kwargs)
        if self.live and tick:
            threading.Thread(target=self._tick, args=(tick,), daemon=True).start()

    def _tick(self, seconds: float):
        while not self._stop.wait(seconds):
            self.refresh()

    def update(self, n=1):
        """Move on by `n` and show it now (tqdm alone may wait for its `mininterval`)."""
        moved = super().update(n)
        self.refresh()
        return moved

    def display(self, msg=None, pos=None):
        if self.live:
            return super().display(msg, pos)
        # a line when the bar has moved (not for the clock), at most one per `log_every`
        # seconds but always the last
        shown = (self.n, self.total, self.desc, self.postfix)
        now = time.monotonic()
        due = now - self._logged_at >= self._log_every or self.n >= (self.total or float("inf"))
        if msg is None and shown != self._shown and due:
            self._shown, self._logged_at = shown, now
            self._stderr.write(str(self) + "\n")
            self._stderr.flush()
        return True

    def say(self, line: str, file=None):
        """Print `line` (to stdout) above the bar."""
        with self.get_lock():
            if self.live:
                self.clear(nolock=True)
            print(line, file=file or sys.stdout, flush=True)
            if self.live:
                self.refresh(nolock=True)

    @contextlib.contextmanager
    def printing_above(self):
        """Within: every line printed to stdout goes above the bar, not into it."""
        lines = _Lines(self.say, sys.stdout)
        try:
            with contextlib.redirect_stdout(lines):
                yield self
        finally:
            lines.close()

    def close(self):
        self._stop.set()
        super().close()


class _Lines:
    """A stdout that hands whole lines to `say` (a line written in pieces, as print does,
    must not be split by the bar)."""

    def __init__(self, say, stream):
        self.say, self.stream, self.pending = say, stream, ""

    def write(self, text: str) -> int:
        self.pending += text
        if "\n" in self.pending:
            done, _, self.pending = self.pending.rpartition("\n")
            self.say(done, file=self.stream)
        return len(text)

    def flush(self):
        self.stream.flush()

    def close(self):
        if self.pending:
            self.say(self.pending, file=self.stream)
            self.pending = ""

    def __getattr__(self, name):
        return getattr(self.stream, name)


def _is_terminal(stream) -> bool:
    try:
        return stream.isatty()
    except (AttributeError, ValueError):
        return False


def whole_number(flag: str, minimum: int = 1):
    """An argparse type for `flag`: a whole number, at least `minimum`, refused in one line otherwise."""
    def parse(text: str) -> int:
        try:
            n = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{flag} {text!r} must be a whole number") from None
        if n < minimum:
            raise argparse.ArgumentTypeError(f"{flag} {n} must be at least {minimum}")
        return n
    return parse


def add_study_arguments(parser, quick_help: str):
    """The flags every resumable study takes: --quick (small, same code) and --jobs."""
    parser.add_argument("--quick", action="store_true", help=quick_help)
    parser.add_argument("--jobs", type=whole_number("--jobs"), default=2, help="jobs run at once, each in its own process")


def exit_code(failed: list[str], what: str, log_dir: Path) -> int:
    """A study's exit code: 1, with a one-line error naming the failed jobs, if any failed."""
    if not failed:
        return 0
    shown = ", ".join(failed[:3]) + (f" and {len(failed) - 3} more" if len(failed) > 3 else "")
    print(f"error: {len(failed)} {what} failed ({shown}); their logs are in {log_dir}; "
          "run the same command again to retry them", file=sys.stderr)
    return 1
