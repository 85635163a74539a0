"""What a machine can do to a run: a SIGKILLed Ray rollout worker or replay shard, an error inside SUMO, a
SIGKILLed trainer; and what a run must be: deterministic, with collisions counted as SUMO
counts them."""
import signal
import subprocess
import sys
import time
import xml.etree.ElementTree as ET
from pathlib import Path

import libsumo
import numpy as np
import pandas as pd
import psutil

from agents import train
from agents.training import checkpoint
from agents.training.config import make_config
from agents.training.run import METRIC_COLUMNS
from agents.training.worker import RolloutWorker

REPO = Path(__file__).resolve().parents[1]
TINY = ["--layout", "tiny", "--robots", "1", "--quiet"]


def train_command(out: Path, *args) -> list[str]:
    return [sys.executable, "-m", "agents.train", *TINY, "--out", str(out), *args]


def wait_for(condition, timeout: float, what: str):
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if condition():
            return
        time.sleep(0.2)
    raise AssertionError(f"timed out waiting for {what}")


def episodes_logged(out: Path) -> int:
    path = out / "metrics.csv"
    return max(0, len(path.read_text().splitlines()) - 1) if path.exists() else 0


def kill_own(trainer: psutil.Process, actor: str):
    """SIGKILL one of the trainer's own `ray::<actor>` processes (other runs' Ray processes
    are left alone)."""
    victims = [p for p in psutil.process_iter(["cmdline"])
               if any(f"ray::{actor}" in part for part in (p.info["cmdline"] or []))
               and trainer in _ancestors(p)]
    assert victims, f"no Ray {actor} process found"
    victims[0].send_signal(signal.SIGKILL)


def test_sigkilled_rollout_worker_and_replay_shard_are_replaced_and_no_episode_is_lost_or_doubled(tmp_path):
    """One 2-worker Ray training of 24 episodes takes both faults: after two episodes one of its
    rollout workers is SIGKILLed, after four one of its replay shards. The worker is
    replaced and no episode is lost or recorded twice; the shard is replaced empty and its
    transitions are counted as lost. (Tiny episodes end two a second or faster: the 20 after
    the shard's kill leave the learner time to find it dead while the run goes on.)"""
    out = tmp_path / "ray"
    proc = subprocess.Popen(train_command(out, "--episodes", "24", "--workers", "2", "--set", "eval_every=0",
                                          "--set", "learning_starts=100", "--set", "collect_steps=50"),
                            cwd=REPO, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        trainer = psutil.Process(proc.pid)
        wait_for(lambda: episodes_logged(out) >= 2, 300, "two episodes")
        kill_own(trainer, "RemoteWorker")
        wait_for(lambda: episodes_logged(out) >= 4, 300, "four episodes")
        kill_own(trainer, "ReplayShard")
        _, stderr = proc.communicate(timeout=600)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 0, stderr
    assert "starting a replacement" in stderr
    assert "replay shard" in stderr and "starting an empty replacement" in stderr
    metrics = pd.read_csv(out / "metrics.csv")
    assert list(metrics["episode"]) == list(range(1, 25))
    assert not metrics.duplicated(["worker", "seed"]).any()  # no episode recorded twice
    assert metrics["replay_lost"].iloc[0] == 0 and metrics["replay_lost"].is_monotonic_increasing
    progress = checkpoint.load(out / "checkpoint.pt")["progress"]
    assert progress["worker_restarts"] == 1
    assert progress["replay_lost"] > 0
    assert metrics["replay_lost"].iloc[-1] <= progress["replay_lost"]


def _ancestors(process: psutil.Process) -> list:
    try:
        return process.parents()
    except psutil.NoSuchProcess:
        return []


def test_sumo_error_mid_episode_is_a_failed_episode_and_the_worker_goes_on(monkeypatch):
    cfg = make_config({"layout": "tiny", "robots": 1})
    worker = RolloutWorker(cfg, index=0)
    try:
        real_step = libsumo.simulationStep
        calls = {"n": 0}

        def failing_step(*args):
            calls["n"] += 1
            if calls["n"] == 30:  # what libsumo raises when, say, a vehicle cannot be found
                raise libsumo.TraCIException("Vehicle 'A' is not known (injected)")
            return real_step(*args)

        monkeypatch.setattr(libsumo, "simulationStep", failing_step)
        batch, steps, finished = worker.collect(1000, explore=1.0)
        assert finished is not None and "Vehicle 'A' is not known" in finished["error"]
        assert np.isnan(finished["success_rate"]) and 0 < steps < 30  # reset steps SUMO too
        assert len(batch["reward"]) > 0  # the steps before the failure are kept
        # the next episode runs on a fresh simulation, to its end
        while True:
            _, _, finished = worker.collect(1000, explore=1.0)
            if finished is not None:
                break
        assert "error" not in finished and finished["robots"] == 1
        assert worker.episodes_started == 2
    finally:
        worker.close()


def test_failed_episode_is_one_metrics_row_with_its_reason(tmp_path, monkeypatch):
    real_step = libsumo.simulationStep
    calls = {"n": 0}

    def failing_step(*args):
        calls["n"] += 1
        if calls["n"] == 40:
            raise libsumo.FatalTraCIError("connection closed by SUMO (injected)")
        return real_step(*args)

    monkeypatch.setattr(libsumo, "simulationStep", failing_step)
    out = tmp_path / "run"
    assert train.main([*TINY, "--episodes", "3", "--out", str(out), "--set", "eval_every=0",
                       "--set", "learning_starts=50"]) == 0
    metrics = pd.read_csv(out / "metrics.csv")
    assert list(metrics["episode"]) == [1, 2, 3] and list(metrics.columns) == METRIC_COLUMNS
    assert metrics["error"].notna().sum() == 1
    assert "connection closed by SUMO" in metrics["error"].dropna().iloc[0]


def test_sigkilled_training_resumes_from_its_last_checkpoint(tmp_path):
    out = tmp_path / "killed"
    args = ["--episodes", "10", "--set", "checkpoint_every=2", "--set", "eval_every=0",
            "--set", "learning_starts=100"]
    proc = subprocess.Popen(train_command(out, *args), cwd=REPO, stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL)
    try:
        wait_for(lambda: episodes_logged(out) >= 5, 120, "five episodes")
        proc.send_signal(signal.SIGKILL)
        proc.wait(timeout=30)
    finally:
        if proc.poll() is None:
            proc.kill()
    logged = episodes_logged(out)
    saved = checkpoint.load(out / "checkpoint.pt", need_full=True)["progress"]["episodes"]
    assert 0 <= logged - saved <= 2  # at most one checkpoint interval lost
    resumed = subprocess.run(train_command(out, "--resume", "--episodes", "10"), cwd=REPO, capture_output=True,
                             text=True, timeout=180)
    assert resumed.returncode == 0, resumed.stderr
    metrics = pd.read_csv(out / "metrics.csv")
    assert list(metrics["episode"]) == list(range(1, 11))  # none missing, none twice
    assert metrics["seed"].is_unique
    assert checkpoint.load(out / "checkpoint.pt")["progress"]["episodes"] == 10
    assert not list(out.glob(".*.tmp"))  # a temporary file left by the kill is cleared on resume


def test_training_with_one_process_is_deterministic(tmp_path):
    """Two runs with the same seed give the same metrics, column for column, apart from
    the clock."""
    frames = []
    for name in ("a", "b"):
        out = tmp_path / name
        assert train.main([*TINY, "--episodes", "3", "--seed", "4", "--out", str(out), "--set", "eval_every=0",
                           "--set", "learning_starts=100"]) == 0
        frames.append(pd.read_csv(out / "metrics.csv").drop(columns=["wall_time", "transitions_per_s"]))
    pd.testing.assert_frame_equal(frames[0], frames[1])
    assert frames[0]["updates"].iloc[-1] > 0  # the learner did train, so its updates were reproduced too


def test_collisions_counted_as_sumo_counts_them(make_env, tmp_path):
    """Random driving with safety none: every robot the environment ends with a collision
    appears in SUMO's own collision output, and every robot there was ended by one."""
    for seed in (0, 1):
        out = tmp_path / f"collisions-{seed}.xml"
        env = make_env(layout="paper", num_robots=30, seed=seed, safety="none", collision_output=out)
        rng = np.random.default_rng(seed)
        obs, _ = env.reset(seed=seed)
        while env.agents:
            obs, *_ = env.step({a: int(rng.choice(np.flatnonzero(obs[a]["action_mask"]))) for a in env.agents})
        records = env.episode_records()
        env.close()
        ours = {r["robot"] for r in records if r["outcome"] == "collision"}
        robots = {r["robot"] for r in records}
        theirs = set()
        for c in ET.parse(out).getroot().iter("collision"):
            theirs |= {c.get("collider"), c.get("victim")} & robots
        assert ours, "random driving without the shield should collide"
        assert ours == theirs
