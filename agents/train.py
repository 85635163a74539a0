"""Train a fleet controller: python -m agents.train --algo ddqn --robots 8

Double-DQN (the paper's learner), DQN, DDPG or TD3 on a layout. `--workers 0` (the default)
runs everything in this process with no Ray; `--workers N` starts a local Ray with N rollout
workers and N replay shards; `--ray-address ADDR` joins an existing Ray cluster. The run is
written to runs/<name>/ (see agents/run.py); `--resume` continues it from its checkpoint.
"""
from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import torch
from tqdm import tqdm

from agents import checkpoint
from agents.algorithms import action_spec, make_learner
from agents.config import ALGOS, ConfigError, TrainConfig, make_config, read_config_file
from agents.replay import make_replay
from agents.run import Progress, Run, WorkerFailure, beta, exploration, validation_seeds
from agents.worker import RolloutWorker
from networks.cli import ArgumentParser
from networks.layout import LayoutError
from sumo_env import ConfigError as EnvConfigError


def train_in_process(cfg, run: Run, learner, bar) -> None:
    """One rollout worker, the replay and the learner in this process: collect a few steps,
    store them, then do `updates_per_step` learner updates per environment step."""
    worker = RolloutWorker(cfg, index=0)
    worker.policy = learner  # same process: act with the learner's own network
    p = run.progress
    worker.episodes_started = p.episodes_started.get("0", 0)
    spec = action_spec(cfg.algo)
    replay = make_replay(cfg.replay == "prioritized", cfg.replay_capacity, worker.obs_size, spec["mask_size"],
                         spec["action_shape"], spec["action_dtype"], alpha=cfg.alpha, seed=cfg.seed)
    owed = 0.0
    try:
        while p.episodes < cfg.episodes:
            eps = exploration(cfg, 0, 1, p.episodes)
            batch, steps, finished = worker.collect(cfg.collect_steps, eps)
            replay.add(batch)
            n = len(batch["reward"])
            p.transitions += n
            p.transitions_by_worker["0"] = p.transitions_by_worker.get("0", 0) + n
            p.env_steps += steps
            if len(replay) >= max(cfg.learning_starts, cfg.batch_size):
                owed += steps * cfg.updates_per_step
                b = beta(cfg, p.episodes)
                while owed >= 1:
                    sample = replay.sample(cfg.batch_size, b)
                    info = learner.update(sample)
                    replay.update_priorities(sample["index"], info["td_error"])
                    run.learner_step(info)
                    owed -= 1
            if finished is None:
                continue
            p.episodes_started["0"] = worker.episodes_started
            run.episode_finished(finished)
            bar.update(1)
            stop = False
            if run.evaluation_due():
                row = run.record_evaluation(worker.evaluate(validation_seeds(cfg)), learner, worker.obs_size)
                stop = run.target_reached(row)
            if run.checkpoint_due() or p.episodes >= cfg.episodes or stop:
                run.save(learner, worker.obs_size)
            bar.set_postfix(run.postfix())
            if stop:
                break
    finally:
        worker.close()


def default_name(cfg) -> str:
    return f"{cfg.algo}-{cfg.layout}-{cfg.robots}r-s{cfg.seed}"


def parse_args(argv):
    p = ArgumentParser(prog="python -m agents.train", description=__doc__.split("\n")[0])
    p.add_argument("--algo", choices=ALGOS, help="learner (default ddqn)")
    p.add_argument("--layout", help="bundled layout name or .yaml file (default paper)")
    p.add_argument("--robots", type=int, help="robots per episode (default 8)")
    p.add_argument("--episodes", type=int, help="training episodes (default 200, Table 2)")
    p.add_argument("--workers", type=int, help="Ray rollout workers; 0 = no Ray, one process (default 0)")
    p.add_argument("--ray-address", dest="ray_address", help="join this Ray cluster instead of starting one")
    p.add_argument("--seed", type=int, help="run seed (default 0)")
    p.add_argument("--config", help="YAML file with any config keys (see agents/config.py)")
    p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                   help="override any config key, e.g. --set lr=0.0005 (repeatable)")
    p.add_argument("--out", help="run folder (default runs/<algo>-<layout>-<robots>r-s<seed>)")
    p.add_argument("--resume", action="store_true", help="continue the run in --out from its checkpoint.pt")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    return p.parse_args(argv)


def build_config(args) -> TrainConfig:
    overrides = {}
    for item in args.set:
        if "=" not in item:
            raise ConfigError(f"--set {item!r} needs the form KEY=VALUE, e.g. --set lr=0.0005")
        key, value = item.split("=", 1)
        overrides[key.strip()] = value
    for f in ("algo", "layout", "robots", "episodes", "workers", "ray_address", "seed"):
        value = getattr(args, f)
        if value is not None:
            overrides[f] = value
    file_values = read_config_file(args.config) if args.config else {}
    return make_config(file_values, overrides)


def main(argv=None) -> int:
    args = parse_args(argv)
    try:
        cfg = build_config(args)
        progress, learner_state = None, None
        if args.resume:
            if not args.out:
                raise ConfigError("--resume needs --out, the run folder to continue")
            payload = checkpoint.load(Path(args.out) / "checkpoint.pt", need_full=True)
            # the run's own config, with only the flags given now on top (e.g. more --episodes)
            given = {k: v for k, v in cfg.to_dict().items() if k in _explicit_keys(args)}
            cfg = make_config(payload["config"], given)
            if cfg.algo != payload["algo"]:
                raise ConfigError(f"the run in {args.out} trains {payload['algo']}; drop --algo or start a new run")
            progress = Progress(**payload["progress"])
            learner_state = payload["learner"]
            if progress.episodes >= cfg.episodes:
                print(f"{args.out} has already trained {progress.episodes} of {cfg.episodes} episodes; "
                      "raise --episodes to train more", file=sys.stderr)
                return 0
        out = Path(args.out or Path("runs") / default_name(cfg))
        if not args.resume and any((out / f).exists() for f in ("checkpoint.pt", "metrics.csv")):
            raise ConfigError(f"{out} already holds a run; add --resume to continue it, or choose another --out "
                              "(or delete the folder)")
        tensorboard = _tensorboard(cfg, out)
        return _train(cfg, out, progress, learner_state, tensorboard, args.quiet)
    except (ConfigError, EnvConfigError, LayoutError, checkpoint.CheckpointError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2


def _explicit_keys(args) -> set:
    keys = {f for f in ("algo", "layout", "robots", "episodes", "workers", "ray_address", "seed")
            if getattr(args, f) is not None}
    keys |= {item.split("=", 1)[0].strip() for item in args.set if "=" in item}
    return keys


def _tensorboard(cfg, out: Path):
    if not cfg.tensorboard:
        return None
    try:
        from torch.utils.tensorboard import SummaryWriter
    except ImportError:
        raise ConfigError("tensorboard=true needs the tensorboard package; run "
                          ".venv/bin/pip install tensorboard, or drop the option") from None
    return SummaryWriter(str(out / "tensorboard"))


def _train(cfg, out: Path, progress, learner_state, tensorboard, quiet: bool) -> int:
    torch.manual_seed(cfg.seed)
    np.random.seed(cfg.seed)
    torch.set_num_threads(cfg.torch_threads)
    # the environment is built first: a bad layout or robot count fails before anything is written
    from agents.worker import make_env
    probe = make_env(cfg)
    obs_size = probe.observation_space(probe.possible_agents[0])["observation"].shape[0]
    probe.close()
    learner = make_learner(cfg, obs_size)
    if learner_state is not None:
        learner.load_state_dict(learner_state)
    run = Run(cfg, out, progress, tensorboard)
    bar = tqdm(total=cfg.episodes, initial=run.progress.episodes, desc=f"{cfg.algo} {cfg.robots} robots",
               unit="ep", disable=quiet, dynamic_ncols=True)
    try:
        if cfg.workers == 0:
            train_in_process(cfg, run, learner, bar)
        else:
            from agents.distributed import train_on_ray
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


if __name__ == "__main__":
    sys.exit(main())
