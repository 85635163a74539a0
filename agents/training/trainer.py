"""A training run from start to end: a fresh run folder or one resumed from its
checkpoint, the learner, the progress bar, and the runner the config asks for (one
process, or Ray). `agents.train` and the studies that train (experiments, bench,
throughput) all start runs through `train`."""
from __future__ import annotations

import sys
import tempfile
from pathlib import Path

import numpy as np
import torch
from tqdm import tqdm

from agents.learners import make_learner
from agents.training import checkpoint
from agents.training.config import ConfigError, make_config, make_env
from agents.training.local import train_in_process
from agents.training.run import Progress, Run, WorkerFailure
from agents.training.worker import training_floors


def default_name(cfg) -> str:
    return f"{cfg.algo}-{cfg.layout}-{fleet_label(cfg)}r-s{cfg.seed}"


def fleet_label(cfg) -> str:
    return f"{cfg.robots}-{cfg.robots_max}" if cfg.robots_max > cfg.robots else str(cfg.robots)


def train(cfg, out: Path | None = None, resume: bool = False, given: frozenset = frozenset(),
          quiet: bool = False) -> int:
    """Train `cfg` into `out` (default runs/<algo>-<layout>-<robots>r-s<seed>), or with
    `resume` continue the run there: its own config, with the keys in `given` taken from
    `cfg` (e.g. more episodes). Returns the exit code; a wrong option raises ConfigError
    or CheckpointError before anything is written."""
    progress, learner_state = None, None
    if resume:
        if out is None:
            raise ConfigError("--resume needs --out, the run folder to continue")
        payload = checkpoint.load(Path(out) / "checkpoint.pt", need_full=True)
        cfg = make_config(payload["config"], {k: v for k, v in cfg.to_dict().items() if k in given})
        if cfg.algo != payload["algo"]:
            raise ConfigError(f"the run in {out} trains {payload['algo']}; drop --algo or start a new run")
        progress = Progress(**payload["progress"])
        learner_state = payload["learner"]
        if progress.episodes >= cfg.episodes:
            print(f"{out} has already trained {progress.episodes} of {cfg.episodes} episodes; "
                  "raise --episodes to train more", file=sys.stderr)
            return 0
    out = Path(out or Path("runs") / default_name(cfg))
    if not resume and any((out / f).exists() for f in ("checkpoint.pt", "metrics.csv")):
        raise ConfigError(f"{out} already holds a run; add --resume to continue it, or choose another --out "
                          "(or delete the folder)")
    return _train(cfg, out, progress, learner_state, _tensorboard(cfg, out), quiet)


def _tensorboard(cfg, out: Path):
    if not cfg.tensorboard:
        return None
    try:
        from torch.utils.tensorboard import SummaryWriter
    except ImportError:
        raise ConfigError("tensorboard=true needs the tensorboard package; run "
                          ".venv/bin/pip install -e '.[tensorboard]', or drop the option") from None
    return SummaryWriter(str(out / "tensorboard"))


def _start_from(learner, cfg, obs_size: int):
    """`init_policy`: the weights of a trained run (its checkpoint.pt: every network and the
    optimizer) or of a policy file (DQN family: the Q network, which is all it has)."""
    payload = checkpoint.load(cfg.init_policy, obs_size=obs_size, algo=cfg.algo)
    if not payload.get("policy_only"):
        learner.load_state_dict(payload["learner"])
    elif hasattr(learner, "start_from_policy"):
        learner.start_from_policy(payload["learner"])
    else:
        raise ConfigError(f"init_policy {cfg.init_policy} holds only the actor of a {cfg.algo} run; give that run's "
                          "checkpoint.pt, which has its critics too")


def _train(cfg, out: Path, progress, learner_state, tensorboard, quiet: bool) -> int:
    torch.manual_seed(cfg.seed)
    np.random.seed(cfg.seed)
    torch.set_num_threads(cfg.torch_threads)
    # the environment is built first: a bad layout or robot count fails before anything is written
    probe = make_env(cfg)
    obs_size = probe.observation_space(probe.possible_agents[0])["observation"].shape[0]
    probe.close()
    if cfg.robots_max:  # the largest fleet a training episode may draw must fit the floor too
        make_env(cfg, num_robots=cfg.robots_max).close()
    if cfg.eval_robots:  # and validation's
        make_env(cfg, num_robots=cfg.eval_robots).close()
    if cfg.random_floors:  # and the random floors must hold it (the workers draw them again)
        with tempfile.TemporaryDirectory(prefix="training-floors-") as folder:
            training_floors(cfg, folder)
    learner = make_learner(cfg, obs_size, device=cfg.device)
    if learner_state is not None:
        learner.load_state_dict(learner_state)
    elif cfg.init_policy:
        _start_from(learner, cfg, obs_size)
    run = Run(cfg, out, progress, tensorboard)
    bar = tqdm(total=cfg.episodes, initial=run.progress.episodes, desc=f"{cfg.algo} {fleet_label(cfg)} robots",
               unit="ep", disable=quiet, dynamic_ncols=True)
    try:
        if cfg.workers == 0:
            train_in_process(cfg, run, learner, bar)
        else:
            from agents.training.distributed import train_on_ray
            train_on_ray(cfg, run, learner, obs_size, bar)
    except KeyboardInterrupt:
        run.save(learner, obs_size)
        print(f"\ninterrupted: saved {run.checkpoint_path}; continue with --resume --out {out}", file=sys.stderr)
        return 130
    except WorkerFailure as exc:
        run.save(learner, obs_size)
        print(f"\nerror: {exc}; saved {run.checkpoint_path}, continue with --resume --out {out}", file=sys.stderr)
        return 1
    finally:
        bar.close()
        if tensorboard is not None:
            tensorboard.close()
    p = run.progress
    print(f"trained {p.episodes} episodes, {p.transitions} transitions, {p.updates} updates "
          f"in {run.wall_time:.0f} s ({p.transitions / max(run.wall_time, 1e-9):.0f} transitions/s); wrote {out}")
    return 0
