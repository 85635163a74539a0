"""Evaluate a trained policy greedily on unseen seeds: python -m agents.evaluate --checkpoint F

Runs `--episodes` episodes on the held-out test seeds (from 2,000,000,000 up; training
never uses seeds above 10^9) and writes one row per robot and episode: the environment's
episode record (outcome, success, collisions, completion and idle time, reward terms).
`--baseline tracking` runs the tracking controller on the same seeds as well, so the two
can be compared robot for robot.
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

import pandas as pd
import torch

from agents import checkpoint
from agents.algorithms import make_learner
from agents.config import ConfigError, make_config
from agents.controllers import TrackingController
from agents.rollout import run_episode
from agents.worker import TEST_SEED_BASE, greedy_episodes, make_env
from analysis.episodes import write_csv_atomic
from networks.cli import ArgumentParser
from networks.layout import LayoutError
from sumo_env import ConfigError as EnvConfigError
from sumo_env import SimulationError


def load_policy(path, **env_overrides):
    """The learner of a checkpoint, ready to act, and the config it was trained with
    (with `env_overrides` such as layout or robots applied)."""
    payload = checkpoint.load(path)
    overrides = {k: v for k, v in env_overrides.items() if v is not None}
    cfg = make_config(payload["config"], overrides)
    learner = make_learner(cfg, payload["obs_size"])
    state = payload["learner"]
    if payload.get("policy_only"):
        learner.load_policy_state(state)
    else:
        learner.load_state_dict(state)
    return learner, cfg, payload


def evaluate(learner, cfg, seeds, obs_size: int) -> pd.DataFrame:
    env = make_env(cfg)
    try:
        got = env.observation_space(env.possible_agents[0])["observation"].shape[0]
        if got != obs_size:
            raise checkpoint.CheckpointError(f"the checkpoint expects {obs_size} observation values but this "
                                             f"environment gives {got}; evaluate with its own occupancy_patch")
        mask_key = "action_mask" if learner.discrete else "route_mask"
        records = greedy_episodes(env, learner, mask_key, seeds)
    finally:
        env.close()
    records.insert(0, "controller", cfg.algo)
    return records


def evaluate_tracking(cfg, seeds) -> pd.DataFrame:
    controller = TrackingController()
    env = make_env(cfg, safety=controller.safety, action_type="discrete", occupancy_patch=0, reward=cfg.reward)
    try:
        return pd.concat([run_episode(env, controller, seed=int(s)) for s in seeds], ignore_index=True)
    finally:
        env.close()


def comparison(records: pd.DataFrame) -> pd.DataFrame:
    """Success rate, collisions, mean completion and idle time per controller."""
    g = records.groupby("controller", sort=False)
    out = pd.DataFrame({
        "episodes": g["seed"].nunique(),
        "robots": g.size(),
        "success_rate": g["success"].mean(),
        "collisions": g["collision"].sum(),
        "timeouts": g["timed_out"].sum(),
        "completion_time_s": records[records["success"]].groupby("controller", sort=False)["completion_time"].mean(),
        "idle_time_s": g["idle_time"].mean(),
    })
    return out


def default_out(checkpoint_path: Path) -> Path:
    """evaluate.csv in the checkpoint's run folder, or reports/eval/<name>.csv for a policy
    that lives elsewhere (such as the bundled one)."""
    if (checkpoint_path.parent / "config.yaml").is_file():
        return checkpoint_path.parent / "evaluate.csv"
    return Path("reports") / "eval" / f"{checkpoint_path.stem}.csv"


def main(argv=None) -> int:
    p = ArgumentParser(prog="python -m agents.evaluate", description=__doc__.split("\n")[0],
                                formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    p.add_argument("--checkpoint", required=True, help="policy.pt or checkpoint.pt of a run")
    p.add_argument("--episodes", type=int, default=50, help="evaluation episodes")
    p.add_argument("--robots", type=int, help="robots per episode (default: as trained)")
    p.add_argument("--layout", help="layout (default: as trained)")
    p.add_argument("--obstacles", choices=("fixed", "random"), help="obstacle placement (default: as trained)")
    p.add_argument("--seed", type=int, default=TEST_SEED_BASE, help="first evaluation seed")
    p.add_argument("--baseline", choices=("tracking",), help="also run this controller on the same seeds")
    p.add_argument("--out", help="CSV to write (default: evaluate.csv in the checkpoint's run folder, "
                                 "else reports/eval/<name>.csv)")
    args = p.parse_args(argv)
    try:
        if args.episodes < 1:
            raise ConfigError(f"--episodes {args.episodes} must be at least 1")
        if not 0 <= args.seed <= 2**31 - 1 - args.episodes:
            raise ConfigError(f"--seed {args.seed} is out of range; use 0 to {2**31 - 1 - args.episodes}")
        torch.set_num_threads(1)
        learner, cfg, payload = load_policy(args.checkpoint, robots=args.robots, layout=args.layout,
                                            obstacles=args.obstacles)
        seeds = list(range(args.seed, args.seed + args.episodes))
        out = Path(args.out) if args.out else default_out(Path(args.checkpoint))
        records = evaluate(learner, cfg, seeds, payload["obs_size"])
        if args.baseline == "tracking":
            records = pd.concat([records, evaluate_tracking(cfg, seeds)], ignore_index=True)
    except (ConfigError, EnvConfigError, LayoutError, SimulationError, checkpoint.CheckpointError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    out.parent.mkdir(parents=True, exist_ok=True)
    write_csv_atomic(records, out)
    print(f"{cfg.algo} from {args.checkpoint} on {cfg.layout}, {cfg.robots} robots, safety {cfg.safety}, "
          f"obstacles {cfg.obstacles}, seeds {seeds[0]}..{seeds[-1]}\n")
    print(comparison(records).to_string(float_format=lambda v: f"{v:.3f}"))
    print(f"\nwrote {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
