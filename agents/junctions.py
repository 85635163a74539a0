"""Collisions of tracking under the shield per junction setting: python -m agents.junctions

Runs tracking (safety="shield", fixed obstacles) on paper and on a one-lane-each-way
variant of it for each named setting (network variant, step length), from seed
2_000_000_000 up, and prints SUMO's collisions per episode by type and by the links the
two robots were on (agents/studies/junctions.py). --csv keeps the per-episode rows.
"""
from __future__ import annotations

import sys

import pandas as pd

from agents.studies.junctions import SETTINGS, pair_counts, run, table
from networks.cli import ArgumentParser, DefaultsHelpFormatter


def main(argv=None) -> int:
    p = ArgumentParser(prog="python -m agents.junctions", description=__doc__.split("\n")[0],
                       formatter_class=DefaultsHelpFormatter)
    p.add_argument("--settings", nargs="+", default=["today"],
                   help="settings to measure: " + "; ".join(f"{k}: {s.note}" for k, s in SETTINGS.items()))
    p.add_argument("--robots", type=int, nargs="+", default=[20, 40, 80, 160], help="fleet sizes on paper")
    p.add_argument("--seeds", type=int, default=3, help="seeds per fleet size on paper")
    p.add_argument("--one-lane-robots", type=int, nargs="*", default=[24],
                   help="fleet sizes on the one-lane-each-way floor (none: skip it)")
    p.add_argument("--one-lane-seeds", type=int, default=3)
    p.add_argument("--workers", type=int, default=2, help="episodes at a time, one process each")
    p.add_argument("--csv", help="write the per-episode rows here")
    p.add_argument("--pairs", action="store_true", help="also list junction collisions by the pair of links")
    args = p.parse_args(argv)
    unknown = [s for s in args.settings if s not in SETTINGS]
    if unknown:
        p.error(f"unknown setting(s) {', '.join(unknown)}; choose from {', '.join(SETTINGS)}")
    episodes = run(args.settings, args.robots, args.seeds, args.one_lane_robots, args.one_lane_seeds, args.workers)
    if args.csv:
        episodes.to_csv(args.csv, index=False)
    with pd.option_context("display.width", 250, "display.max_columns", 40):
        print("\nper episode (means); robots collided counts both robots of a pair, the SUMO types count pairs")
        print(table(episodes).to_string(index=False, float_format=lambda v: f"{v:.2f}"))
        if args.pairs:
            print("\njunction collisions by links (turn + from-lane of each robot; their approaches)")
            print(pair_counts(episodes).to_string(index=False))
    return 0


if __name__ == "__main__":
    sys.exit(main())
