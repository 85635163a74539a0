"""Distributed training on Ray, the paper's Figure 6 in four parts:

1. data parallelism: N rollout workers (Ray actors, each with its own SUMO process and its
   own exploration eps_i = 0.4^(1 + 7 i / (N - 1)), as in Ape-X) act and collect in parallel;
   the learner, in the trainer's process, is the parameter server: it publishes its weights
   to a small ParameterServer actor, and each worker pulls the newest ones every
   `sync_every` environment steps;
2. distributed replay: the pool is split into shards (Ray actors); each worker writes its
   transitions in batches straight to its own shard, stored compactly (float16, packed
   masks); the learner keeps several sample requests in flight to the shards (prefetch),
   so the next batches travel while it trains on the current one, and sends the new
   priorities back without waiting;
3. stability: prioritized replay in every shard and soft target updates (agents/learners/dqn.py);
4. model capacity: the networks of agents/learners/networks.py.

The algorithm is the same object as in the one-process runner: only where its inputs come
from changes. `--ray-address auto|HOST:PORT` joins an existing cluster (`join_cluster`; every
node needs this package installed); otherwise the run starts a local Ray of its own, never
an existing one, and shuts it down at the end. A dead rollout worker or replay shard is
replaced and the run goes on (a dead shard's transitions are lost: `replay_lost`).

The learner keeps to `updates_per_step`: a worker whose collect comes back while the learner
owes more than one round of collects' updates (`lag_limit`) waits until it has caught up.
Without that, workers that take the CPU from the learner (2 workers on 2 cores) leave it
short of what the recipe asks (2.8 updates a step asked for 4), and the replay ratio
would depend on the machine.
"""
from __future__ import annotations

import os
import sys
from contextlib import contextmanager

import numpy as np
import ray
from ray.exceptions import RayActorError

from agents.learners import action_spec, make_learner
from agents.learners.replay import make_replay
from agents.training.run import WorkerFailure, beta, exploration, lr_scale, validation_seeds
from agents.training.config import ConfigError, make_env, validation_options
from agents.training.evaluation import greedy_episodes
from agents.training.worker import RolloutWorker

PREFETCH = 4  # sample requests in flight
MAX_RESTARTS = 3  # replacements of one worker (without a finished episode) or shard (without a sample) in a row


@ray.remote(num_cpus=0)
class ReplayShard:
    """One part of the replay pool; the workers that own it write, the learner samples."""

    def __init__(self, capacity: int, obs_size: int, spec: dict, prioritized: bool, alpha: float, seed: int):
        self.replay = make_replay(prioritized, capacity, obs_size, spec["mask_size"], spec["action_shape"],
                                  spec["action_dtype"], alpha=alpha, seed=seed)
        self.by_worker: dict[int, int] = {}

    def add(self, batch: dict, worker: int) -> int:
        self.replay.add(batch)
        n = len(batch["reward"])
        self.by_worker[worker] = self.by_worker.get(worker, 0) + n
        return n

    def sample(self, batch_size: int, beta_: float):
        if len(self.replay) < batch_size:
            return None
        return self.replay.sample(batch_size, beta_)

    def update_priorities(self, index, td_error):
        self.replay.update_priorities(index, td_error)

    def stats(self) -> dict:
        return {"size": len(self.replay), "by_worker": dict(self.by_worker), "nbytes": self.replay.nbytes}


@ray.remote(num_cpus=0)
class ParameterServer:
    """Holds the newest published weights; workers pull them when they are due."""

    def __init__(self):
        self.version, self.weights = -1, None

    def publish(self, weights: dict, version: int):
        self.version, self.weights = version, weights

    def latest(self, have: int):
        return (self.version, self.weights) if self.version > have else (self.version, None)


@ray.remote(num_cpus=1)
class RemoteWorker:
    """A RolloutWorker in its own process, writing to its replay shard."""

    def __init__(self, cfg, index: int, shard, params):
        import torch
        torch.set_num_threads(1)
        self.worker = RolloutWorker(cfg, index)
        self.shard, self.params = shard, params
        self.sync_every = cfg.sync_every
        self.since_sync = cfg.sync_every  # pull before the first step

    def pid(self) -> int:
        return os.getpid()

    def set_shard(self, shard):
        """Write to `shard` from the next collect on (the old one died)."""
        self.shard = shard

    def collect(self, steps: int, explore: float, episodes_started: int | None = None) -> dict:
        if episodes_started is not None:
            self.worker.episodes_started = episodes_started
        if self.since_sync >= self.sync_every:
            version, weights = ray.get(self.params.latest.remote(self.worker.weights_version))
            if weights is not None:
                self.worker.set_weights(weights, version)
            self.since_sync = 0
        batch, taken, finished = self.worker.collect(steps, explore)
        self.since_sync += taken
        n = len(batch["reward"])
        if n:
            self.shard.add.remote(batch, self.worker.index)  # calls from one actor arrive in order
        return {"worker": self.worker.index, "transitions": n, "steps": taken, "episode": finished,
                "episodes_started": self.worker.episodes_started, "weights_version": self.worker.weights_version}


@ray.remote(num_cpus=0)
class Evaluator:
    """Greedy evaluations on the validation seeds, in their own SUMO process."""

    def __init__(self, cfg, obs_size: int):
        import torch
        torch.set_num_threads(1)
        self.env = make_env(cfg, **validation_options(cfg))
        self.policy = make_learner(cfg, obs_size)

    def evaluate(self, weights: dict, seeds: list[int]):
        self.policy.load_policy_state(weights)
        return greedy_episodes(self.env, self.policy, seeds)


def _start_ray(cfg):
    """Join `cfg.ray_address`, or start a local Ray of our own; False if this process
    already runs Ray (e.g. agents.train joined the cluster before writing anything)."""
    if ray.is_initialized():
        return False
    if cfg.ray_address:
        join_cluster(cfg.ray_address)
    else:
        start_local_ray(cfg.workers)
    return True


def start_local_ray(workers: int) -> None:
    """A Ray of this run's own, whatever else is on the machine: address="local" never
    joins a cluster started with `ray start` (nor the address file one leaves in /tmp/ray),
    and the RAY_ADDRESS environment variable does not redirect it; `--ray-address auto`
    is the way to join one."""
    ray.init(address="local", num_cpus=max(os.cpu_count() or 1, workers), include_dashboard=False,
             log_to_driver=False, configure_logging=False)


class ClusterError(ConfigError):
    """The Ray cluster named by --ray-address cannot be joined; the message says why and what to do."""


CONNECT_TIMEOUT_S = 5.0
TOKEN_FIX = ("put the head's token (its ~/.ray/auth_token, or `ray get-auth-token` there) in ~/.ray/auth_token "
             "here, or in RAY_AUTH_TOKEN or a file named by RAY_AUTH_TOKEN_PATH")


def _token_available() -> bool:
    if os.environ.get("RAY_AUTH_TOKEN"):
        return True
    path = os.environ.get("RAY_AUTH_TOKEN_PATH") or os.path.expanduser("~/.ray/auth_token")
    try:
        return os.path.getsize(path) > 0
    except OSError:
        return False


def _use_token_auth() -> None:
    """Send the token from now on (Ray only does this by itself for a cluster it finds with
    address "auto", not for an explicit HOST:PORT)."""
    os.environ["RAY_AUTH_MODE"] = "token"
    from ray._raylet import Config
    Config.initialize("")


def _resolve(address: str) -> str:
    """HOST:PORT of `address`. "auto" is RAY_ADDRESS, else the head `ray start` started on
    this machine (its address file in /tmp/ray, or $RAY_TMPDIR/ray); never, as Ray's own
    "auto" would, whichever Ray process happens to run here (another run's private one)."""
    from ray._private import services
    given = address
    if address == "auto":
        address = os.environ.get("RAY_ADDRESS") or services.find_bootstrap_address(None)
        if not address:
            raise ClusterError("could not join the Ray cluster at auto (no head started with `ray start` on "
                               "this machine, and RAY_ADDRESS is not set); start one with `ray start --head "
                               "--port 6379`, or give --ray-address HOST:PORT")
    host, _, port = address.rpartition(":")
    if not host or not port.isdigit() or not 0 < int(port) < 65536 or "://" in address:
        raise ClusterError(f"could not join the Ray cluster at {given} (not HOST:PORT); give --ray-address auto "
                           "or HOST:PORT, the head's address as `ray start --head` prints it")
    try:
        resolved = services.canonicalize_bootstrap_address(address)
    except Exception as exc:
        resolved, reason = None, str(exc).splitlines()[0] if str(exc) else type(exc).__name__
    else:
        reason = "not HOST:PORT"
    if not resolved:
        raise ClusterError(f"could not join the Ray cluster at {given} ({reason}); give --ray-address auto or "
                           "HOST:PORT, the head's address as `ray start --head` prints it")
    return resolved


@contextmanager
def _quiet_stderr():
    """Ray's C++ client logs every failed attempt to fd 2; the probe's failures become one ClusterError."""
    sys.stderr.flush()
    saved = os.dup(2)
    try:
        with open(os.devnull, "w") as null:
            os.dup2(null.fileno(), 2)
        yield
    finally:
        os.dup2(saved, 2)
        os.close(saved)


def _probe(address: str, shown: str) -> None:
    """Reach the cluster's GCS within a few seconds, with the token if it wants one."""
    import socket
    from ray._raylet import InnerGcsClient
    from ray.exceptions import AuthenticationError
    host, _, port = address.rpartition(":")
    try:
        socket.create_connection((host.strip("[]"), int(port)), timeout=CONNECT_TIMEOUT_S).close()
    except (OSError, ValueError) as exc:
        reason = "timed out" if isinstance(exc, TimeoutError) else (getattr(exc, "strerror", None) or str(exc))
        raise ClusterError(f"could not join the Ray cluster at {shown} ({reason}); check the address and "
                           "that the head runs (`ray start --head --port PORT` prints it), and that this "
                           "machine can reach that port") from None
    for attempt in range(2):
        try:
            with _quiet_stderr():
                InnerGcsClient.standalone(address, None, int(CONNECT_TIMEOUT_S * 1000))
            return
        except AuthenticationError:
            if attempt == 0 and not os.environ.get("RAY_AUTH_MODE") and _token_available():
                _use_token_auth()
                continue
            why = ("the cluster refused the token" if os.environ.get("RAY_AUTH_MODE") == "token"
                   and _token_available() else "the cluster wants a token and none was found")
            raise ClusterError(f"could not join the Ray cluster at {shown} ({why}); {TOKEN_FIX}") from None
        except Exception as exc:
            raise ClusterError(f"could not join the Ray cluster at {shown} ({type(exc).__name__}: "
                               f"{str(exc).splitlines()[0] if str(exc) else 'no answer'}); is that the port "
                               "of a Ray head (`ray start --head --port PORT`)?") from None


def join_cluster(address: str) -> None:
    """Join the cluster at `address` ("auto" or HOST:PORT), or raise ClusterError, a
    one-line reason and fix, within about 20 s (Ray by itself retries for minutes and
    fails with a traceback)."""
    resolved = _resolve(address)
    shown = address if address == resolved else f"{address} ({resolved})"
    _probe(resolved, shown)
    try:
        ray.init(address=resolved, log_to_driver=False, configure_logging=False)
    except Exception as exc:
        raise ClusterError(f"could not join the Ray cluster at {shown} ({type(exc).__name__}: "
                           f"{str(exc).splitlines()[0] if str(exc) else ''}); check that every node runs the "
                           "same Ray version as this machine") from None


def lag_limit(cfg, n_workers: int) -> float:
    """Updates the learner may owe before returning workers wait: one round of collects."""
    return max(1.0, cfg.updates_per_step * cfg.collect_steps * n_workers)


def train_on_ray(cfg, run, learner, obs_size: int, bar) -> None:
    started_here = _start_ray(cfg)
    p = run.progress
    n_workers = cfg.workers
    n_shards = cfg.replay_shards or n_workers
    spec = action_spec(cfg.algo)
    rng = np.random.default_rng([cfg.seed, 99])
    try:
        def new_shard(s: int):
            return ReplayShard.remote(max(1, cfg.replay_capacity // n_shards), obs_size, spec,
                                      cfg.replay == "prioritized", cfg.alpha, cfg.seed * 1000 + s)

        shards = [new_shard(s) for s in range(n_shards)]
        shard_generation = [0] * n_shards  # how many times each shard was replaced
        shard_restarts_in_a_row = [0] * n_shards
        params = ParameterServer.remote()
        version = 0
        params.publish.remote(learner.policy_state(), version)
        workers = [RemoteWorker.remote(cfg, i, shards[i % n_shards], params) for i in range(n_workers)]
        evaluator = Evaluator.remote(cfg, obs_size) if cfg.eval_every > 0 else None
        shard_size = np.zeros(n_shards)
        restarts_in_a_row = [0] * n_workers

        def replace_worker(i: int, exc: Exception):
            """A worker process died (killed, out of memory, a crash in SUMO's C++): start
            a new one with the same index; its unfinished episode is lost, not recorded."""
            restarts_in_a_row[i] += 1
            if restarts_in_a_row[i] > MAX_RESTARTS:
                raise WorkerFailure(f"rollout worker {i} died {MAX_RESTARTS + 1} times in a row "
                                    f"({type(exc).__name__}); check memory and the Ray logs in /tmp/ray") from None
            p.worker_restarts += 1
            print(f"\nrollout worker {i} died ({type(exc).__name__}); starting a replacement "
                  f"({p.worker_restarts} so far)", file=sys.stderr, flush=True)
            workers[i] = RemoteWorker.remote(cfg, i, shards[i % n_shards], params)
            submit(i, first=True)

        def replace_shard(s: int, exc: Exception):
            """A replay shard died: start an empty one in its place; what it held is lost,
            counted in `replay_lost`. Its workers write to the new one from their next
            collect on; what a collect already under way sends to the dead one is lost too."""
            shard_restarts_in_a_row[s] += 1
            if shard_restarts_in_a_row[s] > MAX_RESTARTS:
                raise WorkerFailure(f"replay shard {s} died {MAX_RESTARTS + 1} times in a row "
                                    f"({type(exc).__name__}); check memory (replay_capacity) and the Ray logs "
                                    "in /tmp/ray") from None
            lost = int(shard_size[s])
            p.replay_lost += lost
            print(f"\nreplay shard {s} died ({type(exc).__name__}); starting an empty replacement, "
                  f"{lost} transitions lost ({p.replay_lost} so far)", file=sys.stderr, flush=True)
            shards[s] = new_shard(s)
            shard_generation[s] += 1
            shard_size[s] = 0
            for i in range(s, n_workers, n_shards):
                workers[i].set_shard.remote(shards[s])
            in_flight[:] = [(t, r) for t, r in in_flight if t != s]
            release_held()  # the new shard fills only from its workers' collects

        def evaluate(weights):
            nonlocal evaluator
            for attempt in range(2):
                try:
                    return ray.get(evaluator.evaluate.remote(weights, validation_seeds(cfg)))
                except RayActorError:
                    if attempt:
                        raise
                    print("\nthe evaluator died; starting a new one", file=sys.stderr, flush=True)
                    evaluator = Evaluator.remote(cfg, obs_size)

        def submit(i: int, first: bool = False):
            start = p.episodes_started.get(str(i), 0) if first else None
            ref = workers[i].collect.remote(cfg.collect_steps, exploration(cfg, i, n_workers, p.episodes), start)
            pending[ref] = i
            generation_at[ref] = shard_generation[i % n_shards]

        pending: dict = {}
        generation_at: dict = {}  # collect -> the generation of its shard when it was sent
        in_flight: list = []
        held: list = []  # workers waiting for the learner to catch up
        limit = lag_limit(cfg, n_workers)

        def release_held():
            for i in held:
                submit(i)
            held.clear()
        for i in range(n_workers):
            submit(i, first=True)
        owed = 0.0
        published_at = 0
        stop = False
        while p.episodes < cfg.episodes and not stop:
            can_learn = (p.transitions >= max(cfg.learning_starts, cfg.batch_size) and owed >= 1
                         and shard_size.sum() > 0)
            ready = ray.wait(list(pending), num_returns=1, timeout=0 if can_learn else 1.0)[0] if pending else []
            for ref in ready:
                i = pending.pop(ref)
                generation = generation_at.pop(ref)
                try:
                    result = ray.get(ref)
                except RayActorError as exc:
                    replace_worker(i, exc)
                    continue
                n = result["transitions"]
                p.transitions += n
                p.env_steps += result["steps"]
                key = str(i)
                p.transitions_by_worker[key] = p.transitions_by_worker.get(key, 0) + n
                p.episodes_started[key] = result["episodes_started"]
                if generation == shard_generation[i % n_shards]:
                    shard_size[i % n_shards] += n
                else:  # written to a shard that has died since
                    p.replay_lost += n
                if p.transitions >= max(cfg.learning_starts, cfg.batch_size):
                    owed += result["steps"] * cfg.updates_per_step
                if learner.updates > published_at:
                    version += 1
                    params.publish.remote(learner.policy_state(), version)
                    published_at = learner.updates
                if result["episode"] is not None:
                    restarts_in_a_row[i] = 0
                if result["episode"] is not None and p.episodes < cfg.episodes and not stop:
                    run.episode_finished(result["episode"])
                    bar.update(1)
                    if run.evaluation_due() and evaluator is not None:
                        row = run.record_evaluation(evaluate(learner.policy_state()), learner, obs_size)
                        stop = run.target_reached(row)
                    if run.checkpoint_due() or p.episodes >= cfg.episodes or stop:
                        run.save(learner, obs_size)
                    bar.set_postfix(run.postfix())
                if owed > limit:
                    held.append(i)
                else:
                    submit(i)
            if held and (not can_learn or owed <= limit):
                release_held()
            if not can_learn or stop:
                continue
            # keep PREFETCH sample requests in flight, each to a shard chosen by its size
            while len(in_flight) < PREFETCH:
                s = int(rng.choice(n_shards, p=shard_size / shard_size.sum()))
                in_flight.append((s, shards[s].sample.remote(cfg.batch_size, beta(cfg, p.episodes))))
            s, ref = in_flight.pop(0)
            try:
                batch = ray.get(ref)
            except RayActorError as exc:
                replace_shard(s, exc)
                continue
            if batch is None:  # that shard is still filling: its workers must write first
                release_held()
                continue
            shard_restarts_in_a_row[s] = 0
            batch = {k: np.array(v) for k, v in batch.items()}  # Ray hands out read-only arrays
            learner.scale_lr(lr_scale(cfg, p.episodes))
            info = learner.update(batch)
            shards[s].update_priorities.remote(batch["index"], info["td_error"])
            run.learner_step(info)
            owed -= 1
        # what the shards actually hold, per worker (the learner sampled from these)
        p.replay_by_worker = {}
        for s, ref in enumerate([shard.stats.remote() for shard in shards]):
            try:
                stats = ray.get(ref)
            except RayActorError as exc:  # died since the learner last sampled from it
                p.replay_lost += int(shard_size[s])
                print(f"\nreplay shard {s} died before the run ended ({type(exc).__name__}); "
                      f"{int(shard_size[s])} transitions lost ({p.replay_lost} so far)", file=sys.stderr, flush=True)
                continue
            p.replay_by_worker.update({str(w): n for w, n in stats["by_worker"].items()})
        if p.episodes >= cfg.episodes:
            run.save(learner, obs_size)
    finally:
        if started_here:
            ray.shutdown()
