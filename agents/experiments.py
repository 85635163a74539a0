"""The paper's experiments, end to end: python -m agents.experiments [--quick] [--jobs 2]

Trains every learner fig. 7-14 and Table 3 need, evaluates them on test seeds and writes
reports/<experiment>/ (reports/quick/ with --quick); what each experiment runs is in
agents/studies/experiments.py. Resumable: a stopped run continues where it was.
"""
from __future__ import annotations

import sys
from pathlib import Path

from agents.studies.experiments import CONTROLLERS, EVALUATED, RECIPE, SIZES, run
from agents.studies.jobs import add_study_arguments, exit_code
from agents.training.config import ConfigError, make_config, read_config_file
from networks.cli import ArgumentParser, DefaultsHelpFormatter


def main(argv=None) -> int:
    p = ArgumentParser(prog="python -m agents.experiments", description=__doc__.split("\n")[0],
                       formatter_class=DefaultsHelpFormatter)
    add_study_arguments(p, quick_help="every experiment small (minutes), same code")
    p.add_argument("--runs", help="where training runs and evaluations go "
                                  "(default runs/experiments or runs/experiments-quick)")
    p.add_argument("--reports", help="where the per-experiment CSVs go (default reports or reports/quick)")
    p.add_argument("--recipe", help="the training recipe every run shares, a config file as agents.train --config "
                                    "takes (default agents/configs/experiments.yaml); give another --runs and "
                                    "--reports with it, so that its runs and figures stay apart")
    p.add_argument("--only", nargs="+", choices=EVALUATED,
                   help="run these experiments' evaluations only, with the training they need (table3-bound "
                        "needs none); the report is then rebuilt from every experiment's CSVs in --reports")
    p.add_argument("--controllers", nargs="+", choices=CONTROLLERS,
                   help="run these controllers' evaluations only, with the training they need (tracking needs "
                        "none); their rows in --reports are replaced and the other controllers' rows stay, e.g. "
                        "--controllers tracking after a change to the shield")
    args = p.parse_args(argv)
    recipe = Path(args.recipe) if args.recipe else RECIPE
    try:
        make_config(read_config_file(recipe))
    except ConfigError as exc:
        print(f"error: --recipe: {exc}", file=sys.stderr)
        return 2
    root = Path(args.runs or ("runs/experiments-quick" if args.quick else "runs/experiments"))
    failed = run(SIZES["quick" if args.quick else "full"], root,
                 Path(args.reports or ("reports/quick" if args.quick else "reports")), args.jobs, args.only,
                 recipe, args.controllers)
    return exit_code(failed, "jobs", root / "logs")


if __name__ == "__main__":
    sys.exit(main())
