"""Tracking, the reservation planner and Double-DQN, without and under the shield, on one floor.

One task each and lifelong shifts (demand-limited and saturated):
python -m agents.compare [--quick] [--layout paper] [--robots 4 8 20 40 80 160] [--jobs 2] [--checkpoint F]
    [--shield-checkpoint F] [--modes one-task lifelong saturated] [--controllers tracking planner ddqn ddqn-shield]
    [--seeds test|validation]

What runs, and how, is in agents/studies/compare.py. One row per episode goes to
reports/compare/episodes.csv (reports/quick/compare/ with --quick; another layout
than paper: compare-<layout>/; on the validation seeds, for choosing a controller's settings:
compare-validation/); `analysis.report`
draws the figure and writes the table in reports/summary.md. Resumable.
"""
from __future__ import annotations

import sys
from pathlib import Path

from agents.studies.compare import (BUNDLED, BUNDLED_SHIELD, CONTROLLERS, MODES, SEED_BASES, SIZES, check_floor,
                                    folder, run)
from agents.training import checkpoint
from agents.studies.jobs import add_study_arguments, exit_code, whole_number
from networks.cli import ArgumentParser, DefaultsHelpFormatter


def main(argv=None) -> int:
    p = ArgumentParser(prog="python -m agents.compare", description=__doc__.split("\n")[0],
                       formatter_class=DefaultsHelpFormatter)
    add_study_arguments(p, quick_help="4, 20 and 40 robots, one episode per setting and 600 s shifts, in minutes")
    p.add_argument("--layout", default="paper", help="the floor: a bundled layout's name or a layout .yaml")
    p.add_argument("--robots", type=whole_number("--robots"), nargs="+", default=None,
                   help="fleet sizes to run (default: 4 8 20 40 80 160; with --quick 4 20 40)")
    p.add_argument("--modes", nargs="+", choices=MODES, default=list(MODES), help="settings to run")
    p.add_argument("--controllers", nargs="+", choices=CONTROLLERS, default=list(CONTROLLERS),
                   help="controllers to run")
    p.add_argument("--checkpoint", default=str(BUNDLED), help="the Double-DQN policy to compare")
    p.add_argument("--shield-checkpoint", default=str(BUNDLED_SHIELD),
                   help="the Double-DQN policy trained under the shield (controller ddqn-shield)")
    p.add_argument("--seeds", choices=list(SEED_BASES), default="test",
                   help="test seeds (the reported figures) or validation seeds (for choosing settings)")
    p.add_argument("--runs", default="runs", help="folder for the per-episode results")
    p.add_argument("--reports", default="reports", help="folder of the reports")
    args = p.parse_args(argv)
    # a setting or controller named twice is run once (dict keeps the order given)
    args.controllers, args.modes = list(dict.fromkeys(args.controllers)), list(dict.fromkeys(args.modes))
    args.robots = list(dict.fromkeys(args.robots)) if args.robots else None
    try:
        checkpoint.load(args.checkpoint)
        if "ddqn-shield" in args.controllers:
            safety = checkpoint.load(args.shield_checkpoint)["config"].get("safety")
            if safety != "shield":
                raise checkpoint.CheckpointError(
                    f"--shield-checkpoint {args.shield_checkpoint} was trained with safety {safety}, not under the "
                    "shield; give a policy trained with --set safety=shield, or compare it as --checkpoint")
    except checkpoint.CheckpointError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    size = SIZES["quick" if args.quick else "full"]
    problem = check_floor(args.layout, args.robots or size.robots)
    if problem:
        print(f"error: {problem}", file=sys.stderr)
        return 2
    root = Path(args.runs) / (folder(args.layout, args.seeds) + ("-quick" if args.quick else ""))
    reports = Path(args.reports) / "quick" if args.quick else Path(args.reports)
    failed = run(size, root, reports, args.checkpoint, args.jobs, args.layout, args.robots, args.modes,
                 args.controllers, args.seeds, args.shield_checkpoint)
    return exit_code(failed, "episodes", root / "logs")


if __name__ == "__main__":
    sys.exit(main())
