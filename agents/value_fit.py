"""Does a learner's Q fit the returns it collects? python -m agents.value_fit --checkpoint F

Greedy episodes of one checkpoint; prints fig. 10's R^2 of Q(s, a) against the discounted
return each robot then collected, the mean bias and the RMSE, in all, by the steps left
in the task and by the leg (to the pick-up or loaded to the drop-off), and how far an estimate that knew the exact steps left would get
(agents/studies/value_fit.py).
"""
from __future__ import annotations

import argparse
import sys

import pandas as pd

from agents.studies.jobs import whole_number
from agents.studies.value_fit import by_leg, diagnosis, fit_points, steps_left_ceiling
from agents.training.checkpoint import CheckpointError
from agents.training.config import ConfigError, make_env
from agents.training.evaluation import load_policy
from agents.training.seeds import SPARE_VALIDATION_SEED_BASE, TEST_SEED_BASE
from networks.layout import LayoutError


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="python -m agents.value_fit", description=__doc__.split("\n\n")[0])
    parser.add_argument("--checkpoint", required=True, help="policy or checkpoint file (.pt)")
    parser.add_argument("--layout", default=None, help="floor to fit on (default: the one it was trained on)")
    parser.add_argument("--robots", type=whole_number("--robots"), default=8)
    parser.add_argument("--episodes", type=whole_number("--episodes"), default=3)
    parser.add_argument("--seeds", choices=("test", "validation"), default="test",
                        help="test seeds (fig. 10's) or validation seeds beyond those training evaluates on, "
                             "for choosing a recipe without looking at the test set (default test)")
    args = parser.parse_args(argv)
    try:
        learner, cfg, _ = load_policy(args.checkpoint, robots=args.robots, layout=args.layout)
        env = make_env(cfg)
    except (CheckpointError, ConfigError, LayoutError, OSError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    base = TEST_SEED_BASE if args.seeds == "test" else SPARE_VALIDATION_SEED_BASE
    try:
        points, cut = [], 0
        for seed in range(base, base + args.episodes):
            p, c = fit_points(env, learner, seed, cfg.gamma)
            points.append(p)
            cut += c
    finally:
        env.close()
    points = pd.concat(points, ignore_index=True)
    table = diagnosis(points)
    print(f"{args.checkpoint}: {cfg.layout}, {args.robots} robots, {args.episodes} {args.seeds} episodes, "
          f"{cut} robots cut by the time limit left out")
    print(table.to_string(index=False, float_format=lambda v: f"{v:.3f}"))
    print()
    print(by_leg(points).to_string(index=False, float_format=lambda v: f"{v:.3f}"))
    print(f"\nR^2 of an estimate that knew each point's exact steps left (the mean Y of the others with as "
          f"many): {steps_left_ceiling(points):.3f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
