"""`make animate RUN=runs/<name>`: one episode as an animated GIF, for a person who would
rather watch than read a CSV. python -m agents.animate --checkpoint F | --controller tracking|tracking-balanced|planner

Robots are drawn on the floor (aisles, K, M, Z) coloured by the state of their task: blue
driving to the pick-up, cyan loading, orange driving to the drop-off, yellow unloading.
One frame every `--every` steps; the GIF is written atomically.
"""
from __future__ import annotations

import os
import sys
import tempfile
from pathlib import Path

import numpy as np
import torch
from PIL import Image

from agents.controllers.episode import run_episode
from agents.training import checkpoint
from agents.training.config import ConfigError, make_config
from agents.training.evaluation import RULE_CONTROLLERS, load_policy, policy_controller, rule_controller
from analysis.episodes import replace_atomic
from networks.cli import ArgumentParser
from networks.layout import LayoutError
from sumo_env import ConfigError as EnvConfigError
from sumo_env import SimulationError


class Filmed:
    """A controller that also films: before it acts it renders the floor every `every`
    steps (the first frame is the floor after reset), up to `max_frames` frames."""

    def __init__(self, controller, env, every: int, max_frames: int):
        self.controller, self.env, self.every, self.max_frames = controller, env, every, max_frames
        self.name, self.safety = controller.name, controller.safety
        self.frames: list[np.ndarray] = []
        self.steps = 0

    def act(self, observations: dict) -> dict:
        if self.steps % self.every == 0 and len(self.frames) < self.max_frames:
            self.frames.append(self.env.render())
        self.steps += 1
        return self.controller.act(observations)


def record_frames(env, controller, seed: int, every: int, max_frames: int) -> tuple[list[np.ndarray], list]:
    """The frames of one episode, the last one at its end, and its robot records."""
    filmed = Filmed(controller, env, every, max_frames)
    records = run_episode(env, filmed, seed)
    return filmed.frames + [env.render()], records.to_dict("records")


def write_gif(frames: list[np.ndarray], out: Path, fps: float):
    """Frames (H, W, 3) uint8 to a looping GIF, via a temporary file and a rename."""
    out.parent.mkdir(parents=True, exist_ok=True)
    images = [Image.fromarray(f) for f in frames]
    fd, tmp = tempfile.mkstemp(dir=out.parent, prefix=f".{out.name}.", suffix=".gif")
    os.close(fd)
    try:
        images[0].save(tmp, save_all=True, append_images=images[1:], duration=int(1000 / fps), loop=0)
        replace_atomic(tmp, out)
    finally:
        Path(tmp).unlink(missing_ok=True)


def policy_file(run: Path) -> Path:
    """A run folder's best validation policy, else its newest one."""
    for name in ("best_policy.pt", "policy.pt"):
        if (run / name).is_file():
            return run / name
    raise checkpoint.CheckpointError(f"{run} holds no best_policy.pt or policy.pt; give a run folder that "
                                     "`make train` wrote, or --checkpoint FILE")


def main(argv=None) -> int:
    p = ArgumentParser(prog="python -m agents.animate", description=" ".join(__doc__.split("\n\n")[0].split()))
    who = p.add_mutually_exclusive_group(required=True)
    who.add_argument("--run", help="a run folder (its best_policy.pt)")
    who.add_argument("--checkpoint", help="a policy file")
    who.add_argument("--controller", choices=RULE_CONTROLLERS, help="a fixed controller instead of a policy")
    p.add_argument("--layout", help="layout (default: as trained, or paper)")
    p.add_argument("--robots", type=int, help="robots (default: as trained, or 8)")
    p.add_argument("--seed", type=int, default=0, help="episode seed")
    p.add_argument("--every", type=int, default=4, help="steps between frames")
    p.add_argument("--fps", type=float, default=10.0, help="frames per second of the GIF")
    p.add_argument("--max-frames", type=int, default=400, help="frames taken along the way, at most this many (the "
                   "episode's last frame follows them)")
    p.add_argument("--out", help="GIF to write (default: episode.gif in the run folder, else reports/animations/)")
    args = p.parse_args(argv)
    if args.every < 1 or args.fps <= 0 or args.max_frames < 2:
        p.error("--every must be at least 1, --fps above 0 and --max-frames at least 2")
    torch.set_num_threads(1)
    try:
        if args.controller:
            cfg = make_config({}, {k: v for k, v in (("layout", args.layout), ("robots", args.robots)) if v})
            controller, env = rule_controller(args.controller, cfg, render_mode="rgb_array")
            default = (Path("reports") / "animations" /
                       f"{args.controller}-{cfg.layout}-{cfg.robots}r-s{args.seed}.gif")
        else:
            path = policy_file(Path(args.run)) if args.run else Path(args.checkpoint)
            learner, cfg, _ = load_policy(path, layout=args.layout, robots=args.robots)
            controller, env = policy_controller(learner, cfg, render_mode="rgb_array")
            default = (Path(args.run) / "episode.gif" if args.run else
                       Path("reports") / "animations" / f"{path.stem}-{cfg.layout}-{cfg.robots}r-s{args.seed}.gif")
        try:
            frames, records = record_frames(env, controller, args.seed, args.every, args.max_frames)
        finally:
            env.close()
    except (ConfigError, EnvConfigError, LayoutError, SimulationError, checkpoint.CheckpointError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    out = Path(args.out) if args.out else default
    write_gif(frames, out, args.fps)
    delivered = sum(r["success"] for r in records)
    print(f"{len(frames)} frames, {delivered} of {len(records)} robots delivered; wrote {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
