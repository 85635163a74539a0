"""`make soak`: a long training watched from outside, for leaks (`python -m agents.soak`).

1. Trains `--episodes` (300) episodes (on `tiny`, 2 robots, unless told otherwise) in one
   process (`--workers 0`) and samples the
   trainer's resident memory (RSS) every half second. The replay is kept small enough to
   fill during the warm-up, so what grows after it is a leak, not the pool filling up.
   Figure: RSS growth from the end of the warm-up to the end of the run (target: 10%).
2. Starts a 2-worker Ray training, SIGKILLs the trainer mid-run and checks that no process
   it started (Ray workers, SUMO) outlives it.
After each: no process of the run left alive and no temporary file left in the run folder
or the system's temporary directory. Prints a table and writes runs/soak/soak.csv.
"""
from __future__ import annotations

import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import pandas as pd
import psutil

from agents.studies.jobs import Bar


def episodes_logged(folder: Path) -> int:
    path = folder / "metrics.csv"
    return max(0, len(path.read_text().splitlines()) - 1) if path.exists() else 0


def temp_files() -> set:
    return set(Path(tempfile.gettempdir()).glob("*"))


def descendants(proc: psutil.Process) -> list[psutil.Process]:
    try:
        return proc.children(recursive=True)
    except psutil.NoSuchProcess:
        return []


def still_alive(processes, grace: float = 15.0) -> list[str]:
    _, alive = psutil.wait_procs(processes, timeout=grace)
    return [f"{p.pid} {p.name()}" for p in alive if p.is_running() and p.status() != psutil.STATUS_ZOMBIE]


def seconds_until_gone(processes, limit: float = 180.0) -> float:
    """How long the processes took to end (limit if some never did)."""
    start = time.perf_counter()
    psutil.wait_procs(processes, timeout=limit)
    return round(time.perf_counter() - start, 1)


def soak(folder: Path, layout: str, robots: int, episodes: int, warmup: int, capacity: int) -> dict:
    cmd = [sys.executable, "-m", "agents.train", "--layout", layout, "--robots", str(robots), "--episodes",
           str(episodes), "--out", str(folder), "--quiet", "--set", f"replay_capacity={capacity}",
           "--set", "eval_every=50", "--set", "checkpoint_every=50"]
    before = temp_files()
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    watched = psutil.Process(proc.pid)
    samples, children = [], set()
    start = time.perf_counter()
    bar = Bar(total=episodes, desc=f"soak: {episodes} episodes", unit="ep", smoothing=0, log_every=15)
    with bar:
        while proc.poll() is None:
            try:
                done, rss = episodes_logged(folder), watched.memory_info().rss
                samples.append((done, rss))
                children.update(descendants(watched))
            except psutil.NoSuchProcess:
                break
            if done > bar.n:
                bar.set_postfix_str(f"rss {rss / 2**20:.0f} MiB", refresh=False)
                bar.update(done - bar.n)
            time.sleep(0.5)
        if samples and episodes_logged(folder) > bar.n:  # the episodes of the last half second
            bar.set_postfix_str(f"rss {samples[-1][1] / 2**20:.0f} MiB", refresh=False)
            bar.update(episodes_logged(folder) - bar.n)
    err = proc.stderr.read()
    if proc.returncode != 0:
        raise SystemExit(f"error: the soak training failed ({err.strip().splitlines()[-1] if err.strip() else proc.returncode})")
    rss = pd.DataFrame(samples, columns=["episode", "rss"])
    at_warmup = rss[rss["episode"] >= warmup]["rss"]
    warm, peak_after, end = float(at_warmup.iloc[0]), float(at_warmup.max()), float(at_warmup.iloc[-1])
    return {"check": f"{episodes} episodes, {layout}, {robots} robots, workers 0",
            "seconds": round(time.perf_counter() - start, 1),
            "rss_after_warmup_mib": round(warm / 2**20, 1), "rss_end_mib": round(end / 2**20, 1),
            "rss_peak_after_warmup_mib": round(peak_after / 2**20, 1),
            "growth_after_warmup_pct": round(100 * (peak_after - warm) / warm, 2),
            "processes_left": "; ".join(still_alive(list(children))) or "none",
            "temp_files_left": "; ".join(str(p) for p in (temp_files() - before)
                                         | set(folder.glob(".*.tmp"))) or "none"}


def crash(folder: Path, layout: str, robots: int) -> dict:
    cmd = [sys.executable, "-m", "agents.train", "--layout", layout, "--robots", str(robots), "--episodes", "50",
           "--workers", "2", "--out", str(folder), "--quiet", "--set", "eval_every=0"]
    before = temp_files()
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    watched = psutil.Process(proc.pid)
    children: set = set()
    start = time.perf_counter()
    with Bar(total=3, desc="soak: Ray run until the kill", unit="ep", smoothing=0) as bar:
        while episodes_logged(folder) < 3 and proc.poll() is None and time.perf_counter() - start < 600:
            children.update(descendants(watched))
            if min(episodes_logged(folder), 3) > bar.n:
                bar.update(min(episodes_logged(folder), 3) - bar.n)
            time.sleep(0.5)
        bar.update(min(episodes_logged(folder), 3) - bar.n)
    children.update(descendants(watched))
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    # Ray's own node processes notice their driver's death on their own time
    gone_after = seconds_until_gone(list(children))
    return {"check": "Ray training, 2 workers, trainer SIGKILLed", "seconds": round(time.perf_counter() - start, 1),
            "processes_started": len(children), "all_gone_after_s": gone_after,
            "processes_left": "; ".join(still_alive(list(children), grace=0.1)) or "none",
            "temp_files_left": "; ".join(str(p) for p in (temp_files() - before)
                                         if not p.name.startswith("ray")) or "none"}
