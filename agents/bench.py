"""Performance figures: python -m agents.bench [--quick] [--only PART ...]

The whole suite (agents/studies/bench.py lists its parts) writes one row per figure, with
its unit, target and the command that reproduces it, to reports/bench/bench.csv, or with
--quick to reports/quick/bench/bench.csv, leaving the committed full results alone.

With --robots, only the step benchmark: env.step against the bare libsumo loop at each
fleet size, printed as a table (--profile adds cProfile's hottest functions, --split the
step's CPU time split into SUMO's own step, the subscription read and ours):
    python -m agents.bench --robots 4 20 160 --steps 200
--repeats N alternates N env and bare runs in one process and shows the medians (on a noisy
machine the ratio of one pair can be off by half).
"""
from __future__ import annotations

import sys
import time
from pathlib import Path

import pandas as pd

from agents.studies import bench, env_bench
from agents.studies.jobs import whole_number
from analysis.episodes import write_csv_atomic
from networks.cli import ArgumentParser
from networks.layout import LayoutError
from sumo_env import ConfigError
from sumo_env.env import ZONE_ORDERS, shield_rules_text



# the step benchmark's options: flag, default, help, argparse keywords. Their defaults are filled
# in after parsing, so that one given without --robots is refused instead of silently ignored.
STEP_OPTIONS = [
    ("--layout", "paper", "layout name or file", {}),
    ("--steps", 200, "steps per run", dict(type=int)),
    ("--seed", 0, "the episode's seed", dict(type=int)),
    ("--safety", "shield", "safety layer", dict(choices=["none", "shield", "sumo"])),
    ("--backend", "auto", "SUMO's binding", dict(choices=["auto", "libsumo", "traci"])),
    ("--zone-order", "the shield's, slack", "under the shield, a junction's queue: first come, first served "
     "(arrival), or least slack first (slack)",
     dict(choices=list(ZONE_ORDERS))),
    ("--repeats", 1, "env and bare runs, alternating in one process; the medians are shown",
     dict(type=whole_number("--repeats"))),
]


def _key(flag: str) -> str:
    return flag[2:].replace("-", "_")


def step_table(args) -> int:
    for k, n in enumerate(args.robots):
        r = env_bench.measure(args.layout, n, args.steps, args.seed, args.safety, args.backend, args.repeats,
                              args.zone_order)
        if k == 0:   # after the first measurement: a bad option stops before anything is printed
            print(f"safety {args.safety}" + (shield_rules_text(r) if args.safety == "shield" else ""))
            print(f"{'layout':>8} {'robots':>7} {'steps':>6} {'reset (s)':>10} {'env (ms)':>9} {'bare (ms)':>10} "
                  f"{'ratio':>6} {'robots acting':>14} {'us/robot':>9}")
        print(f"{r['layout']:>8} {r['robots']:>7} {r['steps']:>6} {r['reset_s']:>10.2f} {r['env_step_ms']:>9.2f} "
              f"{r['bare_step_ms']:>10.2f} {r['overhead']:>6.2f} {r['mean_robots']:>14.1f} {r['us_per_robot_step']:>9.1f}"
              + (f"   ratios {r['ratios']}" if args.repeats > 1 else ""))
    if args.split:
        runs = max(3, args.repeats)
        print(f"\nwhere a step goes (CPU ms, medians of {runs}): SUMO's step and the subscription read inside "
              "env.step, the rest (ours); the bare loop's step")
        for n in args.robots:
            r = env_bench.split(args.layout, n, args.steps, args.seed, args.safety, runs, args.zone_order)
            print(f"{args.layout:>8} {n:>5} robots: env {r['env_ms']:.3f} = SUMO step {r['sumo_step_ms']:.3f} "
                  f"+ read {r['read_ms']:.3f} + ours {r['ours_ms']:.3f}; bare {r['bare_ms']:.3f} "
                  f"(SUMO step {r['bare_step_ms']:.3f}); ratio {r['ratio']:.2f}, with nothing of ours {r['floor']:.2f}")
    if args.profile:
        for n in args.robots:
            env_bench.profile(args.layout, n, args.steps, args.seed, args.safety, zone_order=args.zone_order)
    return 0


def main(argv=None) -> int:
    p = ArgumentParser(prog="python -m agents.bench", description=__doc__.split("\n")[0])
    p.add_argument("--quick", action="store_true", help="fewer steps, no collection or time-to-learn")
    p.add_argument("--out", help="CSV to write (default reports/bench/bench.csv, "
                                 "with --quick reports/quick/bench/bench.csv)")
    p.add_argument("--only", nargs="+", choices=bench.PARTS, help="run only these parts")
    step = p.add_argument_group("the step benchmark alone (with --robots)")
    step.add_argument("--robots", type=int, nargs="+", help="fleet sizes; runs only the step benchmark")
    for flag, default, text, kinds in STEP_OPTIONS:
        step.add_argument(flag, default=None, help=f"{text} (default: {default})", **kinds)
    step.add_argument("--profile", action="store_true", help="also print cProfile's hottest functions of env.step")
    step.add_argument("--split", action="store_true",
                      help="also split env.step's CPU time into SUMO's step, the subscription read and ours")
    args = p.parse_args(argv)
    given = [flag for flag, *_ in STEP_OPTIONS if getattr(args, _key(flag)) is not None]
    given += [flag for flag in ("--profile", "--split") if getattr(args, _key(flag))]
    for flag, default, *_ in STEP_OPTIONS:
        if getattr(args, _key(flag)) is None and flag != "--zone-order":   # None: the shield's own order
            setattr(args, _key(flag), default)
    if not args.robots and given:
        one = len(given) == 1
        print(f"error: {' '.join(given)} belong{'s' if one else ''} to the step benchmark; add --robots N "
              f"(the fleet sizes), or drop {'it' if one else 'them'} for the whole suite", file=sys.stderr)
        return 2
    if args.robots:
        if args.zone_order not in (None, "arrival") and args.safety != "shield":
            print(f"error: --zone-order {args.zone_order} orders the shield's junction queues, which --safety "
                  f"{args.safety} has none; use --safety shield or drop --zone-order", file=sys.stderr)
            return 2
        try:
            return step_table(args)
        except (ConfigError, LayoutError) as exc:   # a bad fleet size, layout or option: one line
            print(f"error: {exc}", file=sys.stderr)
            return 2
    parts = args.only or ["environment", "learner", "memory", "planner"] + ([] if args.quick else ["collection", "learning"])
    out = Path(args.out or ("reports/quick/bench/bench.csv" if args.quick else "reports/bench/bench.csv"))
    start = time.perf_counter()
    table = bench.run(parts, args.quick)
    if args.only and out.exists():  # rerunning some parts: keep the other parts' rows
        kept = pd.read_csv(out)
        table = pd.concat([kept[~kept["section"].isin(set(table["section"]))], table], ignore_index=True)
    write_csv_atomic(table, out)
    print(f"\n{len(table)} figures in {time.perf_counter() - start:.0f} s; wrote {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
