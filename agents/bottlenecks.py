"""Where a floor saturates: python -m agents.bottlenecks [--layout L] [--robots N]

Runs the tracking controller under the shield (one robot in a junction at a time) for
`--episodes` episodes and prints the junctions held the longest share of the time, with
their grants an hour and the seconds a grant lasts, and each station's services an hour and
the share of its orders delivered (agents/studies/bottlenecks.py). A junction held most of
the time is the queue that caps the floor: add an aisle around it, move a station, or run
fewer robots. `--lifelong` runs shifts of `--shift` s instead of one task per robot;
`--csv DIR` writes the three tables there as CSV.
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

import sumo_env
from agents.studies.bottlenecks import run
from agents.studies.jobs import whole_number
from agents.training.seeds import SPARE_VALIDATION_SEED_BASE, TEST_SEED_BASE
from analysis.episodes import write_csv_atomic
from networks.cli import ArgumentParser
from networks.layout import LayoutError
from sumo_env import ConfigError, SimulationError


def positive_seconds(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        value = float("nan")
    if not value > 0:
        raise argparse.ArgumentTypeError(f"--shift {text!r} must be a positive number of seconds")
    return value


def main(argv=None) -> int:
    p = ArgumentParser(prog="python -m agents.bottlenecks", description=__doc__.split("\n")[0],
                       formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    p.add_argument("--layout", default="paper", help="bundled layout name or layout file")
    p.add_argument("--robots", type=whole_number("--robots"), default=40)
    p.add_argument("--episodes", type=whole_number("--episodes"), default=3)
    p.add_argument("--obstacles", choices=("fixed", "random"), default="fixed")
    p.add_argument("--lifelong", action="store_true", help="shifts with a stream of orders instead of one task each")
    p.add_argument("--shift", type=positive_seconds, default=1800.0, help="length of a lifelong shift, s")
    p.add_argument("--seeds", choices=("validation", "test"), default="validation",
                   help="validation seeds (for choosing a layout) or the test seeds the studies report on")
    p.add_argument("--top", type=whole_number("--top"), default=10, help="junctions listed")
    p.add_argument("--csv", help="folder to write junctions.csv, stations.csv and episodes.csv to")
    args = p.parse_args(argv)
    options = dict(lifelong=True, max_time=args.shift) if args.lifelong else {}
    try:
        env = sumo_env.parallel_env(layout=args.layout, num_robots=args.robots, seed=0, safety="shield",
                                    obstacles=args.obstacles, **options)
    except (ConfigError, LayoutError, OSError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    base = SPARE_VALIDATION_SEED_BASE if args.seeds == "validation" else TEST_SEED_BASE
    try:
        tables = run(env, range(base, base + args.episodes), args.top)
    except SimulationError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 1
    finally:
        env.close()
    what = f"{args.shift:.0f}-s shifts" if args.lifelong else "one task per robot"
    print(f"{env.layout.name}: {args.robots} robots, {args.episodes} {args.seeds} episodes, {what}, "
          "tracking under the shield")
    print(tables["episodes"].to_string(index=False, float_format=lambda v: f"{v:.3f}"))
    print(f"\njunctions held the longest share of the time (of {args.episodes} episodes):")
    print(tables["junctions"].to_string(index=False, float_format=lambda v: f"{v:.3f}"))
    print("\nstations:")
    print(tables["stations"].to_string(index=False, float_format=lambda v: f"{v:.3f}"))
    if args.csv:
        for name, table in tables.items():
            write_csv_atomic(table, Path(args.csv) / f"{name}.csv")
        print(f"\nwrote {args.csv}/junctions.csv, stations.csv and episodes.csv")
    return 0


if __name__ == "__main__":
    sys.exit(main())
