"""Watch a fleet in sumo-gui: python -m agents.gui [--layout paper] [--controller tracking|tracking-balanced|planner | --checkpoint F]

One episode in a sumo-gui window sized to show the whole floor, robots coloured by task
phase (blue to the pick-up, cyan loading, orange to the drop-off, yellow unloading, pink
parked), stations drawn by SUMO and obstacles in red (sumo_env/gui.py). Needs a display:
on a machine without one, run it under `xvfb-run -a` and save what the window shows with
--screenshot. The controllers run as `make compare` runs them: tracking under the shield,
the planner and a policy with safety "none" (a policy: as it was trained).
"""
from __future__ import annotations

import sys
from pathlib import Path

import torch

from agents.controllers.episode import run_episode
from agents.training import checkpoint
from agents.training.config import ConfigError, make_config
from agents.training.evaluation import RULE_CONTROLLERS, load_policy, policy_controller, rule_controller
from networks.cli import ArgumentParser
from networks.layout import LayoutError
from sumo_env import ConfigError as EnvConfigError
from sumo_env import SimulationError


class Screenshot:
    """After `at` steps, ask sumo-gui for a PNG of its view (written at the next step)."""

    def __init__(self, env, at: int, out: Path | None):
        self.env, self.at, self.out, self.steps = env, at, out, 0

    def __call__(self, *_):
        self.steps += 1
        if self.out is not None and self.steps == self.at:
            self.out.parent.mkdir(parents=True, exist_ok=True)
            self.env._sumo.gui.screenshot("View #0", str(self.out.resolve()))


def main(argv=None) -> int:
    p = ArgumentParser(prog="python -m agents.gui", description=__doc__.split("\n")[0])
    who = p.add_mutually_exclusive_group()
    who.add_argument("--controller", choices=RULE_CONTROLLERS, default="tracking")
    who.add_argument("--checkpoint", help="a trained policy instead of a fixed controller")
    p.add_argument("--layout", help="layout (default: paper, or as the policy was trained)")
    p.add_argument("--robots", type=int, help="robots (default 8, or as trained)")
    p.add_argument("--seed", type=int, default=0, help="episode seed")
    p.add_argument("--screenshot", help="PNG of the window after --screenshot-at steps")
    p.add_argument("--screenshot-at", type=int, default=60, help="step of the screenshot")
    args = p.parse_args(argv)
    torch.set_num_threads(1)
    try:
        if args.checkpoint:
            learner, cfg, _ = load_policy(args.checkpoint, layout=args.layout, robots=args.robots)
            controller, env = policy_controller(learner, cfg, render_mode="human")
        else:
            cfg = make_config({}, {k: v for k, v in (("layout", args.layout), ("robots", args.robots)) if v})
            controller, env = rule_controller(args.controller, cfg, render_mode="human")
        shot = Screenshot(env, args.screenshot_at, Path(args.screenshot) if args.screenshot else None)
        try:
            records = run_episode(env, controller, args.seed, on_step=shot)
        finally:
            env.close()
    except (ConfigError, EnvConfigError, LayoutError, SimulationError, checkpoint.CheckpointError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    print(f"{int(records['success'].sum())} of {len(records)} robots delivered in {shot.steps} steps"
          + (f"; screenshot {args.screenshot}" if args.screenshot and shot.steps >= args.screenshot_at else ""))
    return 0


if __name__ == "__main__":
    sys.exit(main())
