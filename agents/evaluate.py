"""Evaluate a trained policy greedily on unseen seeds: python -m agents.evaluate --checkpoint F

Runs `--episodes` episodes on the held-out test seeds (from 2,000,000,000 up; training
episodes never use seeds above 10^9) and writes one row per robot and episode: the
environment's episode record (outcome, success, collisions, completion and idle time,
reward terms). `--baseline tracking` (under the shield), `tracking-balanced` (the same,
spreading equally short ways by the exits' traffic), `planner` (on its own reservations)
and/or `yielding` (without a shield, on what each robot observes) runs those controllers
on the same seeds as well, so they can be compared robot for robot. `--mode saturated`
(an order always waiting) or `--mode lifelong` (a Poisson stream of orders) evaluates in
shifts of `--shift` seconds instead, and the table gives deliveries an hour; a policy
trained in shifts is evaluated in them. `--floors random` puts each episode on a floor of
its own, drawn from the episode's seed (networks/random_floor.py: 3-5 x 3-5 junctions, 1-3
lanes, aisles removed, one or two stations of each kind), floors no training uses; rows
name their floor.
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import torch

from agents.training import checkpoint
from agents.training.config import ConfigError, make_config
from agents.training.evaluation import (RULE_CONTROLLERS, comparison, evaluate, evaluate_on_random_floors, evaluate_rule,
                                       load_policy)
from agents.training.seeds import TEST_SEED_BASE
from analysis.episodes import file_problem, write_csv_atomic
from networks.cli import ArgumentParser, DefaultsHelpFormatter
from networks.layout import LayoutError, load_layout
from sumo_env import ConfigError as EnvConfigError
from sumo_env import SimulationError
from sumo_env.actions import BALANCED_RANKS, RANK_0_ONLY, ROUTE_ACTIONS
from sumo_env.env import SHIELD_DEFAULTS, ZONE_ORDERS, shield_rules_text


def default_out(checkpoint_path: Path) -> Path:
    """evaluate.csv in the checkpoint's run folder, or reports/eval/<name>.csv for a policy
    that lives elsewhere (such as the bundled one)."""
    if (checkpoint_path.parent / "config.yaml").is_file():
        return checkpoint_path.parent / "evaluate.csv"
    return Path("reports") / "eval" / f"{checkpoint_path.stem}.csv"


EVAL_MODES = ("one-task", "lifelong", "saturated")
SHIELD_RULES = (("--station-lanes", "station_lanes"), ("--exit-first", "exit_first"),
                ("--station-entry", "station_entry"), ("--lane-room", "lane_room"),
                ("--keep-off-stations", "keep_off_stations"),
                ("--arrive-by-entry", "arrive_by_entry"))   # flag, config key


def shift_options(mode: str | None, shift: float | None) -> dict:
    """The config keys `--mode` and `--shift` set (none given: the run's own)."""
    options = {}
    if mode is not None:
        options["lifelong"] = mode != "one-task"
        if mode != "one-task":
            options["demand"] = "stream" if mode == "lifelong" else "saturated"
    if shift is not None:
        if mode == "one-task":
            raise ConfigError(f"--shift {shift:g} is the length of a shift; drop it or use --mode saturated or lifelong")
        options["shift"] = shift
    return options


def main(argv=None) -> int:
    p = ArgumentParser(prog="python -m agents.evaluate", description=__doc__.split("\n")[0],
                                formatter_class=DefaultsHelpFormatter)
    p.add_argument("--checkpoint", required=True, help="policy.pt or checkpoint.pt of a run")
    p.add_argument("--episodes", type=int, default=50, help="evaluation episodes")
    p.add_argument("--robots", type=int, help="robots per episode (default: as trained)")
    p.add_argument("--layout", help="layout (default: as trained)")
    p.add_argument("--floors", choices=("layout", "random"), default="layout",
                   help="every episode on the layout, or each on a floor drawn at random from its seed")
    p.add_argument("--obstacles", choices=("fixed", "random"), help="obstacle placement (default: as trained)")
    p.add_argument("--seed", type=int, default=TEST_SEED_BASE, help="first evaluation seed")
    p.add_argument("--baseline", nargs="+", choices=RULE_CONTROLLERS, default=[],
                   help="also run these controllers on the same seeds (tracking under the shield, balanced "
                   "tracking under the shield, the reservation planner on its own reservations)")
    p.add_argument("--mode", choices=EVAL_MODES, help="one task per robot, or shifts with a stream of orders "
                   "(lifelong) or one always waiting (saturated) (default: as trained)")
    p.add_argument("--shift", type=float, help="seconds per shift, with --mode lifelong or saturated "
                   "(default: as trained, 1800)")
    p.add_argument("--zone-order", choices=ZONE_ORDERS, help="under the shield, a junction's queue: first come, "
                   "first served (arrival) or least slack first (slack); tracking beside it too (default: as trained)")
    p.add_argument("--station-lanes", action=argparse.BooleanOptionalAction,
                   help="under the shield, keep robots not on their way to dock out of the stations' lane, or not; "
                        "tracking beside it too (default: as trained)")
    p.add_argument("--exit-first", action=argparse.BooleanOptionalAction,
                   help="under the shield, a robot just served at a station goes first at the junction at its "
                        "aisle's end, or not; tracking beside it too (default: as trained)")
    p.add_argument("--station-entry", action=argparse.BooleanOptionalAction,
                   help="under the shield, a robot docks only when it holds its station's entry, one at a time, "
                        "into a free bay, or not; tracking beside it too (default: as trained)")
    p.add_argument("--lane-room", action=argparse.BooleanOptionalAction,
                   help="under the shield, a junction is granted when the lane of the exit a robot crosses into "
                        "has room for it (not the whole aisle), or not; tracking beside it too (default: as trained)")
    p.add_argument("--arrive-by-entry", action=argparse.BooleanOptionalAction,
                   help="under the shield, robots bound for a pick-up keep off its exit junction (they come onto "
                        "its aisle by the entry), or not; tracking beside it too (default: as trained)")
    p.add_argument("--keep-off-stations", action=argparse.BooleanOptionalAction,
                   help="under the shield, robots' ways keep off the junctions of the stations they are not bound "
                        "for, or not; tracking beside it too (default: as trained)")
    p.add_argument("--route-actions", choices=ROUTE_ACTIONS[1:],
                   help="for a policy trained with ranked route actions: rank the exits by the way on (ranked) or, "
                   "of equally short ways, the least full first (balanced); for one that keeps to rank 0: the "
                   "shortest way (shortest) or balanced tracking's (shortest-balanced) (default: as trained)")
    p.add_argument("--out", help="CSV to write (default: evaluate.csv in the checkpoint's run folder, "
                                 "else reports/eval/<name>.csv)")
    args = p.parse_args(argv)
    try:
        if args.episodes < 1:
            raise ConfigError(f"--episodes {args.episodes} must be at least 1")
        if not 0 <= args.seed <= 2**31 - 1 - args.episodes:
            raise ConfigError(f"--seed {args.seed} is out of range; use 0 to {2**31 - 1 - args.episodes}")
        if args.floors == "random" and args.layout:
            raise ConfigError(f"--layout {args.layout} and --floors random both choose the floor; give one of them")
        torch.set_num_threads(1)
        learner, cfg, payload = load_policy(args.checkpoint, robots=args.robots, layout=args.layout,
                                            obstacles=args.obstacles, **shift_options(args.mode, args.shift))
        if args.zone_order and args.zone_order != cfg.zone_order:
            if cfg.safety != "shield":
                raise ConfigError(f"--zone-order {args.zone_order} orders the shield's junction queues, and "
                                  f"{args.checkpoint} was trained with safety {cfg.safety}; drop --zone-order or "
                                  "evaluate a policy trained under the shield (agents/pretrained/ddqn-shield.pt)")
            cfg = make_config(cfg.to_dict(), {"zone_order": args.zone_order})
        for flag, key in SHIELD_RULES:
            given = getattr(args, key)
            if given is not None and given != getattr(cfg, key):
                if cfg.safety != "shield":
                    raise ConfigError(f"{flag} is a rule of the shield, and {args.checkpoint} was trained with "
                                      f"safety {cfg.safety}; drop {flag} or evaluate a policy trained under the "
                                      "shield (agents/pretrained/ddqn-shield.pt)")
                cfg = make_config(cfg.to_dict(), {key: given})
        if args.route_actions and args.route_actions != cfg.route_actions:
            family = RANK_0_ONLY if args.route_actions in RANK_0_ONLY else ("ranked", "balanced")
            if cfg.route_actions not in family:
                raise ConfigError(f"--route-actions {args.route_actions} re-ranks the exits of a policy trained with "
                                  f"{' or '.join(family)} route actions, and {args.checkpoint} was trained with "
                                  f"{cfg.route_actions} ones; drop --route-actions")
            cfg = make_config(cfg.to_dict(), {"route_actions": args.route_actions})
        seeds = list(range(args.seed, args.seed + args.episodes))
        out = Path(args.out) if args.out else default_out(Path(args.checkpoint))
        if problem := file_problem(out, "--out"):
            raise ConfigError(problem)
        if args.floors == "random":
            records = evaluate_on_random_floors(learner, cfg, seeds, payload["obs_size"], args.baseline)
        else:
            records = pd.concat([evaluate(learner, cfg, seeds, payload["obs_size"]),
                                 *(evaluate_rule(name, cfg, seeds) for name in dict.fromkeys(args.baseline))],
                                ignore_index=True)
    except (ConfigError, EnvConfigError, LayoutError, SimulationError, checkpoint.CheckpointError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("error: stopped (Ctrl-C); no table was written", file=sys.stderr)
        return 130
    if args.route_actions:   # the rows say how the policy ranked its exits (the rule controllers: by compass)
        records["route_actions"] = np.where(records["controller"] == cfg.algo, cfg.route_actions, "compass")
    for _, key in SHIELD_RULES:   # the rows say whether the shield kept a rule given by its flag
        if getattr(args, key) is not None:
            records[key] = getattr(args, key) & (records["safety"] == "shield")
    out.parent.mkdir(parents=True, exist_ok=True)
    write_csv_atomic(records, out)
    shifts = f", {cfg.demand} shifts of {cfg.shift:g} s" if cfg.lifelong else ""
    floors = f"{args.episodes} random floors" if args.floors == "random" else cfg.layout
    ranks = ", equally short ways least full first" if cfg.route_actions in BALANCED_RANKS else ""
    print(f"{cfg.algo} from {args.checkpoint} on {floors}, {cfg.robots} robots, safety {cfg.safety}"
          f"{shield_rules_text(vars(cfg)) if cfg.safety == 'shield' else ''}{ranks}, "
          f"obstacles {cfg.obstacles}{shifts}, seeds {seeds[0]}..{seeds[-1]}")
    # the rule controllers run under the policy's shield, or the shield's defaults beside a policy without it
    rules = shield_rules_text(vars(cfg) if cfg.safety == "shield" else SHIELD_DEFAULTS)
    beside = {"tracking": f"tracking under the shield ({rules[2:]})",
              "tracking-balanced": f"balanced tracking under the shield ({rules[2:]})",
              "planner": "the planner on its own reservations",
              "yielding": "yielding without a shield, on what each robot observes"}
    if args.baseline:
        print("beside it: " + "; ".join(beside[name] for name in dict.fromkeys(args.baseline)))
    print()
    layout = None if args.floors == "random" else load_layout(cfg.layout)   # random floors: a layout each
    print(comparison(records, cfg.shift if cfg.lifelong else None, layout).to_string(float_format=lambda v: f"{v:.3f}"))
    print(f"\nwrote {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
