"""Teach a Q network the yielding rule by DAgger: python -m agents.imitate --out runs/NAME

Round 0 lets the rule drive one training episode per fleet size (and with --floors N one on
each of N random training floors); each later round lets the network drive them. Every
state is labelled by the rule and the network is fitted on all of them with
teacher_margin's DQfD margin (agents/training/imitation.py). Writes
runs/NAME/policy.pt (the last round), best_policy.pt (the best validation success) and
rounds.csv; `--set init_policy=runs/NAME/best_policy.pt` starts a Double-DQN run from it.
The config needs the rule's observation (junction_windows, lane_ahead and exit_room; add
junction_tie=true so that the network sees who goes first on a tie).
"""
from __future__ import annotations

import sys
from pathlib import Path

from agents.training import checkpoint
from agents.training.config import ConfigError, make_config, parse_sets, read_config_file, save_config
from agents.training.imitation import imitate
from networks.cli import ArgumentParser, DefaultsHelpFormatter
from networks.layout import LayoutError
from sumo_env import ConfigError as EnvConfigError


def parse_args(argv):
    p = ArgumentParser(prog="python -m agents.imitate", description=__doc__.split("\n")[0],
                       formatter_class=DefaultsHelpFormatter)
    p.add_argument("--config", default="agents/configs/ddqn-paper.yaml",
                   help="YAML file of training keys: the network, the floor and the validation")
    p.add_argument("--set", action="append", metavar="KEY=VALUE", help="override a config key (repeatable)")
    p.add_argument("--fleets", type=int, nargs="+", default=[40, 80, 160],
                   help="fleet sizes of each round's episodes")
    p.add_argument("--floors", type=int, default=0,
                   help="random training floors (networks/random_floor.py, training seeds) each round also drives")
    p.add_argument("--floor-robots", type=int, default=20, help="robots per episode on those floors")
    p.add_argument("--rounds", type=int, default=4, help="rounds driven by the network after the rule's")
    p.add_argument("--updates", type=int, default=10000, help="margin updates after each round")
    p.add_argument("--batch", type=int, default=512, help="states per margin update")
    p.add_argument("--out", required=True, help="folder to write (must not hold a run yet)")
    return p.parse_args(argv)


def main(argv=None) -> int:
    args = parse_args(argv)
    out = Path(args.out)
    try:
        cfg = make_config(read_config_file(args.config), {"workers": 0, **parse_sets(args.set or [])})
        if cfg.algo not in ("ddqn", "dqn"):
            raise ConfigError(f"algo={cfg.algo} has no Q network to teach the rule's discrete actions; use ddqn or dqn")
        if cfg.random_floors:
            raise ConfigError("imitation takes its random floors from --floors N (each round one episode on each), "
                              "not from random_floors; use random_floors=0")
        if args.rounds < 0 or args.updates < 1 or args.batch < 1 or min(args.fleets) < 1:
            raise ConfigError("--rounds must be 0 or more; --updates, --batch and every --fleets size at least 1")
        if args.floors < 0 or args.floor_robots < 1:
            raise ConfigError("--floors must be 0 or more and --floor-robots at least 1")
        if (out / "policy.pt").exists():
            raise ConfigError(f"{out} holds an imitation already; give another --out or remove it")

        def report(row):
            print(f"round {row.round} ({row.driver} drove): {row.states} states, loss {row.loss:.4f}, "
                  f"validation success {row.success_rate:.3f} ({row.collisions} collided, {row.timeouts} timed out)",
                  flush=True)

        learner, (score, best_state, best_round), table, obs_size = imitate(
            cfg, args.fleets, args.rounds, args.updates, batch=args.batch, on_round=report, floors=args.floors,
            floor_robots=args.floor_robots)
    except (ConfigError, EnvConfigError, LayoutError, checkpoint.CheckpointError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    out.mkdir(parents=True, exist_ok=True)
    save_config(cfg, out / "config.yaml")
    progress = {"rounds": args.rounds, "updates": args.updates * (args.rounds + 1), "fleets": args.fleets,
                "floors": args.floors, "floor_robots": args.floor_robots}
    checkpoint.save(out / "policy.pt", cfg=cfg.to_dict(), obs_size=obs_size, learner_state=learner.policy_state(),
                    progress=progress, policy_only=True)
    checkpoint.save(out / "best_policy.pt", cfg=cfg.to_dict(), obs_size=obs_size, learner_state=best_state,
                    progress={**progress, "best_round": best_round}, policy_only=True)
    table.to_csv(out / "rounds.csv", index=False)
    print(f"wrote {out}: policy.pt (round {args.rounds}), best_policy.pt (round {best_round}, "
          f"validation success {score:.3f}), rounds.csv")
    return 0


if __name__ == "__main__":
    sys.exit(main())
