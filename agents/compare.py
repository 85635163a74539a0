"""Tracking, the reservation planner and Double-DQN on one floor, one task each and in
lifelong shifts: python -m agents.compare [--quick] [--jobs 2] [--checkpoint F]

What runs, and how, is in agents/studies/compare.py. One row per episode goes to
reports/compare/episodes.csv (reports/quick/compare/ with --quick); `analysis.report`
draws the figure and writes the table in reports/summary.md. Resumable.
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

from agents.studies.compare import BUNDLED, SIZES, run
from agents.training import checkpoint
from agents.studies.jobs import add_study_arguments, exit_code
from networks.cli import ArgumentParser


def main(argv=None) -> int:
    p = ArgumentParser(prog="python -m agents.compare", description=__doc__.split("\n")[0],
                       formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    add_study_arguments(p, quick_help="one episode per setting and 900 s shifts, in minutes")
    p.add_argument("--checkpoint", default=str(BUNDLED), help="the Double-DQN policy to compare")
    p.add_argument("--runs", default="runs", help="folder for the per-episode results")
    p.add_argument("--reports", default="reports", help="folder of the reports")
    args = p.parse_args(argv)
    try:
        checkpoint.load(args.checkpoint)
    except checkpoint.CheckpointError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    root = Path(args.runs) / ("compare-quick" if args.quick else "compare")
    reports = Path(args.reports) / "quick" if args.quick else Path(args.reports)
    failed = run(SIZES["quick" if args.quick else "full"], root, reports, args.checkpoint, args.jobs)
    return exit_code(failed, "episodes", root / "logs")


if __name__ == "__main__":
    sys.exit(main())
