"""Training on a Ray cluster started with `ray start --head`, and a local run beside one.

The head is this test's own: a free port, its own temp dir (so its address file is not
/tmp/ray's, which other Ray users on the machine read), started with --block in a new
process group and stopped by killing that group, never with `ray stop` (which stops every
Ray of the user on the machine)."""
import os
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import pandas as pd
import psutil
import pytest

REPO = Path(__file__).resolve().parents[1]
RAY = str(Path(sys.executable).with_name("ray"))
TINY = ["--layout", "tiny", "--robots", "1", "--quiet", "--set", "eval_every=0", "--set", "learning_starts=100",
        "--set", "collect_steps=50"]


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def clean_env(**extra) -> dict:
    env = {k: v for k, v in os.environ.items() if not k.startswith("RAY_")}
    return {**env, **extra}


def stop_group(proc: subprocess.Popen, started: list[psutil.Process]):
    """SIGTERM the head's process group (`ray start --block` then stops its node), then
    SIGKILL whatever of it is left."""
    for sig in (signal.SIGTERM, signal.SIGKILL):
        try:
            os.killpg(proc.pid, sig)
        except ProcessLookupError:
            pass
        alive = [p for p in started if p.is_running() and p.status() != psutil.STATUS_ZOMBIE]
        _, alive = psutil.wait_procs(alive, timeout=20)
        if not alive:
            break
        for p in alive:  # a process that left the group (Ray workers start their own sessions)
            try:
                p.kill()
            except psutil.NoSuchProcess:
                pass
    try:
        proc.wait(timeout=10)
    except subprocess.TimeoutExpired:
        proc.kill()


@pytest.fixture(scope="module")
def head():
    """A Ray head on a free port; yields (address, base), base/ray being its temp dir.
    `ray start` turns token authentication on only where a token exists (~/.ray/auth_token;
    a local Ray run writes one): on a fresh machine the test first makes one, as the README
    tells a user to, so that the head wants it."""
    if not (Path.home() / ".ray" / "auth_token").exists():
        subprocess.run([RAY, "get-auth-token", "--generate"], check=True, capture_output=True, timeout=60,
                       env=clean_env())
    base = Path(tempfile.mkdtemp(prefix="rayh", dir="/tmp"))  # short: Ray's socket paths must fit 107 bytes
    port = free_port()
    proc = subprocess.Popen([RAY, "start", "--head", "--block", "--port", str(port), "--temp-dir", str(base / "ray"),
                             "--num-cpus", "2", "--include-dashboard", "false", "--disable-usage-stats",
                             "--ray-client-server-port", str(free_port()),
                             "--dashboard-agent-listen-port", str(free_port())],
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=clean_env(),
                            start_new_session=True)
    started: list[psutil.Process] = []
    try:
        address_file = base / "ray" / "ray_current_cluster"
        for _ in range(600):  # ray start writes the address file once the head is up
            if address_file.exists() and address_file.read_text().strip():
                break
            if proc.poll() is not None:
                raise AssertionError(f"ray start --head exited with {proc.returncode}")
            time.sleep(0.1)
        else:
            raise AssertionError("the Ray head did not come up")
        yield f"127.0.0.1:{port}", base
    finally:
        if proc.poll() is None:
            started = [psutil.Process(proc.pid), *psutil.Process(proc.pid).children(recursive=True)]
        stop_group(proc, started)
        shutil.rmtree(base, ignore_errors=True)


def train(out: Path, *args, env: dict) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "agents.train", *TINY, "--out", str(out), *args], cwd=REPO,
                          capture_output=True, text=True, timeout=300, env=env)


def test_training_joins_a_ray_start_head_by_address_and_a_local_run_beside_it_starts_its_own(head, tmp_path):
    address, base = head
    # (a) through the head, by address, with the token ray start uses (~/.ray/auth_token)
    joined = train(tmp_path / "joined", "--episodes", "3", "--workers", "2", "--ray-address", address, env=clean_env())
    assert joined.returncode == 0, joined.stderr
    assert "Traceback" not in joined.stderr
    metrics = pd.read_csv(tmp_path / "joined" / "metrics.csv")
    assert list(metrics["episode"]) == [1, 2, 3] and set(metrics["worker"]) <= {0, 1}
    # (b) a local run beside the head: RAY_ADDRESS names the head and the head's address file is
    # where Ray looks for "the cluster on this machine" (RAY_TMPDIR/ray), yet the run starts its own
    local = train(tmp_path / "local", "--episodes", "2", "--workers", "2",
                  env=clean_env(RAY_ADDRESS=address, RAY_TMPDIR=str(base)))
    assert local.returncode == 0, local.stderr
    assert "num_cpus and num_gpus must not be provided" not in local.stderr
    assert len(pd.read_csv(tmp_path / "local" / "metrics.csv")) == 2
    # the head still runs and still answers (an explicit address needs the token mode said)
    status = subprocess.run([RAY, "status", "--address", address], capture_output=True, text=True, timeout=60,
                            env=clean_env(RAY_AUTH_MODE="token"))
    assert status.returncode == 0, status.stderr


def test_a_refused_token_is_one_line_and_nothing_written(head, tmp_path):
    address, _ = head
    out = tmp_path / "refused"
    proc = train(out, "--episodes", "1", "--workers", "2", "--ray-address", address,
                 env=clean_env(RAY_AUTH_TOKEN="0" * 32))
    lines = [line for line in proc.stderr.splitlines() if line.strip()]
    assert proc.returncode == 2, proc.stderr
    assert len(lines) == 1 and lines[0].startswith("error: could not join the Ray cluster at " + address), proc.stderr
    assert "refused the token" in lines[0] and "RAY_AUTH_TOKEN" in lines[0]
    assert not out.exists()
