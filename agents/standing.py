"""Why robots stand without the shield: python -m agents.standing [--checkpoint F] [--robots N]

Runs the yielding rule (or, with --checkpoint, a greedy policy trained with the rule's
observation: junction_windows, lane_ahead and exit_room) under safety "none" and books every
robot step spent standing to the first cause its observation shows: dwelling at a station,
queued behind a robot, or at its junction held by a robot crossing it, held by one that
arrives no later, yielding on a tie, waiting for room on its exit lane, waiting for the
robot beside it, or none of these (agents/studies/standing.py). Prints the robot-seconds per
episode and the share of all standing per cause, and each episode's success.
"""
from __future__ import annotations

import argparse
import sys

import sumo_env
from agents.controllers.policy import PolicyController
from agents.controllers.rules import YieldingController
from agents.studies.jobs import whole_number
from agents.studies.standing import CAUSES, observation_problem, standing
from agents.training.checkpoint import CheckpointError
from agents.training.config import ConfigError, make_env
from agents.training.evaluation import load_policy
from agents.training.seeds import SPARE_VALIDATION_SEED_BASE, TEST_SEED_BASE
from networks.layout import LayoutError
from sumo_env import SimulationError


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="python -m agents.standing", description=__doc__.split("\n\n")[0],
                                     epilog="causes, in the order they are booked: " + ", ".join(CAUSES))
    parser.add_argument("--checkpoint", help="a policy or checkpoint file (.pt) to run instead of the yielding rule")
    parser.add_argument("--layout", default=None, help="bundled layout name or layout file "
                        "(default: paper, or the one the checkpoint was trained on)")
    parser.add_argument("--robots", type=whole_number("--robots"), default=160)
    parser.add_argument("--episodes", type=whole_number("--episodes"), default=3)
    parser.add_argument("--seeds", choices=("test", "validation"), default="validation",
                        help="validation seeds beyond those training evaluates on (the default), or test seeds")
    args = parser.parse_args(argv)
    try:
        if args.checkpoint:
            learner, cfg, _ = load_policy(args.checkpoint, robots=args.robots, layout=args.layout)
            env = make_env(cfg)
            controller, who = PolicyController(learner, "policy", env.safety), args.checkpoint
        else:
            env = sumo_env.parallel_env(layout=args.layout or "paper", num_robots=args.robots, seed=0, safety="none",
                                        **YieldingController.env_options)
            controller, who = YieldingController(env), "the yielding rule"
    except (CheckpointError, ConfigError, LayoutError, OSError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    if problem := observation_problem(env):
        env.close()
        print(f"error: {who} {problem}", file=sys.stderr)
        return 2
    base = TEST_SEED_BASE if args.seeds == "test" else SPARE_VALIDATION_SEED_BASE
    try:
        causes, episodes = standing(env, controller, range(base, base + args.episodes))
    except SimulationError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 1
    finally:
        env.close()
    print(f"{who}: {env.layout.name}, {args.robots} robots, {args.episodes} {args.seeds} episodes, safety none")
    print(episodes.to_string(index=False, float_format=lambda v: f"{v:.3f}"))
    print("\nstanding by cause:")
    print(causes.to_string(index=False, float_format=lambda v: f"{v:.3f}"))
    return 0


if __name__ == "__main__":
    sys.exit(main())
