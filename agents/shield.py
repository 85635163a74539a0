"""The shield at scale: python -m agents.shield [--quick] [--jobs 2]

Tracking under zone control on paper (20-160 robots, fixed and random obstacles), on
large (1000 robots), on 20 random floors and in lifelong shifts at 40 robots, and large
(1000) and paper (160) again with the station admission; paper, large, random and
lifelong each with the junction queue first come, first served and least slack first, and
with tracking and balanced tracking, each without and with the station lanes, and all of
that without and with robots leaving a station first (exit first); collisions
from the environment and from SUMO's own collision output side by side
(agents/studies/shield.py). Writes reports/shield/episodes.csv and summary.csv
(reports/quick/shield/ with --quick) and prints the summary. Resumable.
"""
from __future__ import annotations

import sys
from pathlib import Path

from agents.studies.jobs import add_study_arguments, exit_code
from agents.studies.shield import SIZES, run
from networks.cli import ArgumentParser, DefaultsHelpFormatter


def main(argv=None) -> int:
    p = ArgumentParser(prog="python -m agents.shield", description=__doc__.split("\n")[0],
                       formatter_class=DefaultsHelpFormatter)
    add_study_arguments(p, quick_help="one seed per setting, no 1000-robot floor, 4 random floors")
    p.add_argument("--runs", default="runs", help="folder for the per-episode results")
    p.add_argument("--reports", default="reports", help="folder of the reports")
    args = p.parse_args(argv)
    root = Path(args.runs) / ("shield-quick" if args.quick else "shield")
    reports = Path(args.reports) / "quick" if args.quick else Path(args.reports)
    failed, table = run(SIZES["quick" if args.quick else "full"], root, reports, args.jobs)
    if table is not None:
        print(table.to_string(index=False, float_format=lambda v: f"{v:.3f}"))
        print(f"\nwrote {reports / 'shield'}/episodes.csv and summary.csv")
    return exit_code(failed, "episodes", root / "logs")


if __name__ == "__main__":
    sys.exit(main())
