"""Collection throughput of the training runners: python -m agents.throughput --workers 0 1 2

Trains the same config for a few episodes with each worker count (in a temporary folder)
and prints the steady-state rate of transitions stored per second (agents/studies/throughput.py).
"""
from __future__ import annotations

import sys

from agents.studies.throughput import measure
from agents.training.config import ConfigError, parse_sets
from networks.cli import ArgumentParser, DefaultsHelpFormatter


def main(argv=None) -> int:
    p = ArgumentParser(prog="python -m agents.throughput", description=__doc__.split("\n")[0],
                       formatter_class=DefaultsHelpFormatter)
    p.add_argument("--workers", type=int, nargs="+", default=[0, 1, 2], help="worker counts to measure")
    p.add_argument("--episodes", type=int, default=12, help="episodes per measurement")
    p.add_argument("--warmup", type=int, default=2, help="episodes not counted")
    p.add_argument("--robots", type=int, default=8)
    p.add_argument("--layout", default="paper")
    p.add_argument("--algo", default="ddqn")
    p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                   help="config override for every measurement, e.g. --set updates_per_step=0")
    args = p.parse_args(argv)
    if args.episodes < args.warmup + 2:
        p.error(f"--episodes {args.episodes} must be at least --warmup + 2")
    try:
        overrides = parse_sets(args.set)
        table = measure(args.workers, args.episodes, args.warmup, args.robots, args.layout, args.algo, overrides)
    except ConfigError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    print(f"\n{args.algo} on {args.layout}, {args.robots} robots, {args.episodes} episodes each "
          f"(first {args.warmup} not counted)")
    print(table.to_string(index=False, float_format=lambda v: f"{v:.2f}"))
    return 0


if __name__ == "__main__":
    sys.exit(main())
