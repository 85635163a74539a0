"""Choose the policy to bundle among training runs: python -m agents.choose --runs A B C --out F

Each run's best_policy.pt and the tracking controller drive the same saturated shifts on
spare validation seeds (never test seeds) at every fleet size of --robots; the run whose
worst ratio to tracking is highest is copied to --out (agents/studies/choose.py says why
and how). The table goes to --out's name with .choice.csv, so that the bundled file says
how it was chosen. Resumable: shifts already run are kept in --work.
"""
from __future__ import annotations

import os
import shutil
import sys
from pathlib import Path

from agents.studies.choose import NothingDelivered, candidate, env_options, run
from agents.studies.jobs import exit_code, whole_number
from agents.training import checkpoint
from agents.training.config import ConfigError, make_env
from agents.training.evaluation import load_policy
from analysis.episodes import file_problem, write_csv_atomic
from networks.cli import ArgumentParser, DefaultsHelpFormatter
from networks.layout import LayoutError
from sumo_env import ConfigError as EnvConfigError


MAX_SHIFT = 86400.0   # s: a day


def check(args):
    """Everything that can be wrong before a shift runs, in one line each."""
    if args.shifts is None:   # larger fleets' shifts cost more and vary less
        args.shifts = [10 if n <= 40 else 5 for n in args.robots]
    elif len(args.shifts) == 1:
        args.shifts = args.shifts * len(args.robots)
    if len(args.shifts) != len(args.robots):
        raise ConfigError(f"--shifts gives {len(args.shifts)} counts for {len(args.robots)} fleet sizes in --robots; "
                          "give one count per fleet size")
    if len(set(args.robots)) < len(args.robots):
        raise ConfigError(f"--robots {' '.join(map(str, args.robots))} names a fleet size twice; give each once")
    if not args.out.endswith(".pt"):
        raise ConfigError(f"--out {args.out} must name a .pt file, such as agents/pretrained/ddqn-shield.pt")
    out = Path(args.out)
    for path, flag in ((out, "--out"), (out.with_suffix(".choice.csv"), "--out's table")):
        if problem := file_problem(path, flag):
            raise ConfigError(problem)
    if not 60 <= args.shift <= MAX_SHIFT:
        raise ConfigError(f"--shift {args.shift:g} must be a shift's length in seconds, 60 to {MAX_SHIFT:g} (a day)")
    candidates = [candidate(r) for r in args.runs]
    names = [c.name for c in candidates]
    if len({c.policy.resolve() for c in candidates}) < len(candidates):
        raise ConfigError(f"--runs names one run twice ({', '.join(args.runs)}); give each run once")
    if len(set(names)) < len(names) or "tracking" in names:
        raise ConfigError(f"the runs must have different names, none 'tracking' (got {', '.join(names)}); rename a folder")
    floors = set()
    for c in candidates:
        if not c.policy.is_file():
            raise ConfigError(f"{c.policy} does not exist; give run folders that hold a best_policy.pt, or policy files")
        for n in args.robots:
            _, cfg, _ = load_policy(c.policy, **env_options(n, args.shift))
        floors.add((cfg.layout, cfg.safety, cfg.obstacles))
    if len(floors) > 1:
        raise ConfigError(f"the runs were trained on different floors or safety settings {sorted(floors)}; "
                          "choose among runs of one recipe")
    for n in args.robots:   # the floor has start places for every fleet (the environment says if not)
        make_env(load_policy(candidates[0].policy, **env_options(n, args.shift))[1]).close()
    return candidates


def main(argv=None) -> int:
    p = ArgumentParser(prog="python -m agents.choose", description=__doc__.split("\n")[0],
                       formatter_class=DefaultsHelpFormatter)
    p.add_argument("--runs", nargs="+", required=True, help="run folders (their best_policy.pt) or policy files")
    p.add_argument("--robots", nargs="+", type=whole_number("--robots"), default=[40, 160], help="fleet sizes")
    p.add_argument("--shifts", nargs="+", type=whole_number("--shifts"),
                   help="saturated shifts per fleet size: one count for all, or one per --robots "
                        "(default: 10 for up to 40 robots, else 5)")
    p.add_argument("--shift", type=float, default=1800.0, help="seconds per shift")
    p.add_argument("--out", required=True, help="where the chosen policy is copied, e.g. agents/pretrained/ddqn-shield.pt")
    p.add_argument("--work", help="folder for the shifts (default: runs/choose-<name of --out>)")
    p.add_argument("--jobs", type=whole_number("--jobs"), default=2, help="shifts run at once, each in its own process")
    args = p.parse_args(argv)
    try:
        candidates = check(args)
    except (ConfigError, EnvConfigError, LayoutError, checkpoint.CheckpointError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    out = Path(args.out)
    root = Path(args.work) if args.work else Path("runs") / f"choose-{out.stem}"
    try:
        failed, table = run(candidates, args.robots, args.shifts, args.shift, root, args.jobs)
    except NothingDelivered as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"error: stopped (Ctrl-C); the shifts done are kept in {root}: run the same command again to go on",
              file=sys.stderr)
        return 130
    if table is None:
        return exit_code(failed, "shifts", root / "logs")
    chosen = next(c for c in candidates if c.name == table.loc[0, "candidate"])
    out.parent.mkdir(parents=True, exist_ok=True)
    partial = out.with_name(f".{out.name}.tmp")
    try:   # the policy first, then the table that says why it was chosen
        shutil.copyfile(chosen.policy, partial)
        os.replace(partial, out)
    finally:
        partial.unlink(missing_ok=True)
    write_csv_atomic(table, out.with_suffix(".choice.csv"))
    print(table.to_string(index=False, float_format=lambda v: f"{v:.3f}"))
    print(f"\nchose {chosen.name} ({chosen.policy}): copied to {out}; the table is in {out.with_suffix('.choice.csv')}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
