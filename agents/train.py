"""Train a fleet controller: python -m agents.train --algo ddqn --robots 8

Double-DQN (the paper's learner), DQN, DDPG or TD3 on a layout. `--workers 0` (the default)
runs everything in this process with no Ray; `--workers N` starts a local Ray with N rollout
workers and N replay shards, whatever other Ray runs on the machine; `--ray-address auto|HOST:PORT`
joins an existing Ray cluster instead (README, "Scale out"). The run is written to runs/<name>/ (see agents/training/run.py); `--resume` continues it from its checkpoint.
"""
from __future__ import annotations

import sys
from pathlib import Path

from agents.training import checkpoint
from agents.training.config import ALGOS, ConfigError, TrainConfig, make_config, parse_sets, read_config_file
from agents.training.trainer import train
from networks.cli import ArgumentParser
from networks.layout import LayoutError
from sumo_env import ConfigError as EnvConfigError


def parse_args(argv):
    p = ArgumentParser(prog="python -m agents.train", description=__doc__.split("\n")[0])
    p.add_argument("--algo", choices=ALGOS, help="learner (default ddqn)")
    p.add_argument("--layout", help="bundled layout name or .yaml file (default paper)")
    p.add_argument("--robots", type=int, help="robots per episode (default 8)")
    p.add_argument("--episodes", type=int, help="training episodes (default 200, Table 2)")
    p.add_argument("--workers", type=int, help="Ray rollout workers; 0 = no Ray, one process (default 0)")
    p.add_argument("--ray-address", dest="ray_address", metavar="auto|HOST:PORT",
                   help="join this Ray cluster (with --workers N) instead of starting a local Ray")
    p.add_argument("--seed", type=int, help="run seed (default 0)")
    p.add_argument("--config", help="YAML file with any config keys (see agents/training/config.py)")
    p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                   help="override any config key, e.g. --set lr=0.0005 (repeatable)")
    p.add_argument("--out", help="run folder (default runs/<algo>-<layout>-<robots>r-s<seed>)")
    p.add_argument("--resume", action="store_true", help="continue the run in --out from its checkpoint.pt")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    return p.parse_args(argv)


def build_config(args) -> TrainConfig:
    overrides = parse_sets(args.set)
    for f in ("algo", "layout", "robots", "episodes", "workers", "ray_address", "seed"):
        value = getattr(args, f)
        if value is not None:
            overrides[f] = value
    file_values = read_config_file(args.config) if args.config else {}
    return make_config(file_values, overrides)


def main(argv=None) -> int:
    args = parse_args(argv)
    joined = False
    try:
        cfg = build_config(args)
        joined = _join_cluster_first(cfg, args)
        return train(cfg, Path(args.out) if args.out else None, resume=args.resume,
                     given=frozenset(_explicit_keys(args)), quiet=args.quiet)
    except (ConfigError, EnvConfigError, LayoutError, checkpoint.CheckpointError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    finally:
        if joined:
            import ray
            ray.shutdown()


def _join_cluster_first(cfg, args) -> bool:
    """Join the Ray cluster the run will use before anything is written, so that an
    unreachable address or a missing token is one line and no half-made run folder.
    A resumed run uses the address of its own config unless --ray-address is given."""
    address, workers = cfg.ray_address, cfg.workers
    if args.resume and args.out and (Path(args.out) / "checkpoint.pt").exists():
        try:
            saved = checkpoint.load(Path(args.out) / "checkpoint.pt", need_full=True)["config"]
        except checkpoint.CheckpointError:
            return False  # train() says what is wrong with it
        if args.ray_address is None:
            address = saved.get("ray_address", "")
        if args.workers is None and "workers" not in _explicit_keys(args):
            workers = saved.get("workers", 0)
    if not address:
        return False
    if workers == 0:
        raise ConfigError(f"--ray-address {address} needs rollout workers to send there; add --workers N")
    from agents.training.distributed import join_cluster
    join_cluster(address)
    return True


def _explicit_keys(args) -> set:
    keys = {f for f in ("algo", "layout", "robots", "episodes", "workers", "ray_address", "seed")
            if getattr(args, f) is not None}
    keys |= {item.split("=", 1)[0].strip() for item in args.set if "=" in item}
    return keys


if __name__ == "__main__":
    sys.exit(main())
