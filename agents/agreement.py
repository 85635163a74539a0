"""Does a policy act as the yielding rule would? python -m agents.agreement --checkpoint F

Greedy episodes of one checkpoint (one trained with the rule's observation options,
junction_windows, lane_ahead and exit_room); prints, per speed command the rule would give, how many
robot steps it gave it, the share where the policy's action was the rule's, and the share
where the policy's speed command left the robot at the rule's speed, whatever its lane and
route (on paper decelerating stops a robot as stopping does; agents/studies/agreement.py).
"""
from __future__ import annotations

import argparse
import sys

from agents.studies.agreement import agreement
from agents.studies.jobs import whole_number
from agents.training.checkpoint import CheckpointError
from agents.training.config import ConfigError, make_env
from agents.training.evaluation import load_policy
from agents.training.seeds import SPARE_VALIDATION_SEED_BASE, TEST_SEED_BASE
from networks.layout import LayoutError


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="python -m agents.agreement", description=__doc__.split("\n\n")[0])
    parser.add_argument("--checkpoint", required=True, help="policy or checkpoint file (.pt)")
    parser.add_argument("--robots", type=whole_number("--robots"), default=40)
    parser.add_argument("--episodes", type=whole_number("--episodes"), default=1)
    parser.add_argument("--seeds", choices=("test", "validation"), default="validation",
                        help="validation seeds beyond those training evaluates on (the default), or test seeds")
    args = parser.parse_args(argv)
    try:
        learner, cfg, _ = load_policy(args.checkpoint, robots=args.robots)
        env = make_env(cfg)
        if not (env.junction_windows and env.lane_ahead and env.exit_room and env.route_actions == "compass"):
            raise ConfigError(f"{args.checkpoint} was trained without the yielding rule's observation "
                              "(junction_windows=true, lane_ahead=true, exit_room=true, compass routes); "
                              "there is nothing to compare")
    except (CheckpointError, ConfigError, LayoutError, OSError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    base = TEST_SEED_BASE if args.seeds == "test" else SPARE_VALIDATION_SEED_BASE
    try:
        table = agreement(env, learner, range(base, base + args.episodes))
    finally:
        env.close()
    print(f"{args.checkpoint}: {cfg.layout}, {args.robots} robots, {args.episodes} {args.seeds} episodes")
    print(table.to_string(index=False, float_format=lambda v: f"{v:.3f}"))
    return 0


if __name__ == "__main__":
    sys.exit(main())
