"""Tracking, the reservation planner and the trained Double-DQN on one floor:
python -m agents.compare [--quick] [--jobs 2] [--checkpoint F]

Runs the three controllers on `paper` with 4, 8, 20 and 40 robots, on the same seeds:
  one-task   every robot carries one order (the paper's setting): success rate,
             collisions, fleet completion and idle time;
  lifelong   a shift of `shift` seconds with orders arriving at 6 per robot per hour
             (a seeded Poisson stream) and the next order handed out on delivery:
             throughput per hour, task time, idle time, collisions, stranded robots.
Each controller runs as it is meant to: tracking under SUMO's shield, the planner and
Double-DQN on their own (safety "none"; the planner keeps robots apart by its
reservations, the learner by what it learned). Double-DQN is the bundled policy
(agents/pretrained/ddqn-paper.pt, trained with 8 robots) unless --checkpoint names another.

One row per episode goes to reports/compare/episodes.csv (reports/quick/compare/ with
--quick); `analysis.report` draws the figure and writes the table in reports/summary.md.
Every episode is a job of its own, written atomically and skipped when done, so a stopped
run continues where it was.
"""
from __future__ import annotations

import argparse
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from agents.experiments import Job, run_all
from agents.worker import TEST_SEED_BASE, stack
from analysis.episodes import write_csv_atomic
from analysis.metrics import lifelong_summary
from networks.cli import ArgumentParser

CONTROLLERS = ("tracking", "planner", "ddqn")
ROBOTS = (4, 8, 20, 40)
MODES = ("one-task", "lifelong")
SEED_BASE = TEST_SEED_BASE + 300_000   # test seeds of their own
BUNDLED = Path(__file__).parent / "pretrained" / "ddqn-paper.pt"


@dataclass(frozen=True)
class Size:
    one_task_episodes: int
    lifelong_episodes: int
    shift: float  # s, the length of a lifelong episode


SIZES = {"full": Size(one_task_episodes=5, lifelong_episodes=2, shift=1800.0),
         "quick": Size(one_task_episodes=1, lifelong_episodes=1, shift=900.0)}


def plan(size: Size, root: Path, checkpoint: str) -> list[Job]:
    jobs = []
    for mode in MODES:
        episodes = size.one_task_episodes if mode == "one-task" else size.lifelong_episodes
        for robots in ROBOTS:
            for k in range(episodes):
                seed = SEED_BASE + k
                for controller in CONTROLLERS:
                    name = f"compare {controller} {mode} {robots}r {seed}"
                    out = root / "episodes" / f"{controller}-{mode}-{robots}r-{seed}.csv"
                    cost = robots * (size.shift / 600 if mode == "lifelong" else 1) * (4 if controller == "planner" else 1)
                    jobs.append(Job(name, "agents.compare:episode_job", str(out),
                                    (("controller", controller), ("mode", mode), ("robots", robots), ("seed", seed),
                                     ("shift", size.shift), ("checkpoint", checkpoint)), cost=cost))
    return jobs


def _environment(controller: str, mode: str, robots: int, shift: float, checkpoint: str):
    """The environment each controller runs in (the policy's settings for all three)."""
    import torch

    from agents.evaluate import load_policy
    from agents.worker import make_env
    torch.set_num_threads(1)
    learner, cfg, payload = load_policy(checkpoint, robots=robots, layout="paper", obstacles="fixed")
    options = dict(lifelong=True, max_time=shift) if mode == "lifelong" else {}
    if controller == "ddqn":
        return make_env(cfg, **options), learner
    safety = "shield" if controller == "tracking" else "none"
    return make_env(cfg, safety=safety, action_type="discrete", occupancy_patch=0, **options), None


def run_episode(controller: str, mode: str, robots: int, seed: int, shift: float, checkpoint: str) -> dict:
    """One episode of one controller; its row of figures."""
    from agents.controllers import TrackingController
    from agents.planner import ReservationPlanner
    env, learner = _environment(controller, mode, robots, shift, checkpoint)
    try:
        if controller == "tracking":
            act = TrackingController().act
        elif controller == "planner":
            act = ReservationPlanner(env).act
        else:
            rng = np.random.default_rng(0)

            def act(observations):
                agents = list(observations)
                chosen = learner.act(stack(observations, agents, "observation"),
                                     stack(observations, agents, "action_mask"), 0.0, rng)
                return dict(zip(agents, chosen))
        start = time.perf_counter()
        observations, _ = env.reset(seed=seed)
        while env.agents:
            observations, *_ = env.step(act(observations))
            observations = {a: observations[a] for a in env.agents}
        wall = time.perf_counter() - start
        robots_df = pd.DataFrame(env.episode_records())
        tasks = pd.DataFrame(env.task_records())
    finally:
        env.close()
    row = {"controller": controller, "mode": mode, "robots": robots, "seed": seed}
    if mode == "lifelong":
        row.update(lifelong_summary(robots_df, tasks, shift))
        row["shift_s"] = shift
    else:
        delivered = robots_df[robots_df["success"]]
        row.update({
            "success_rate": float(robots_df["success"].mean()),
            "collisions": int(robots_df["collision"].sum()),
            "timeouts": int(robots_df["timed_out"].sum()),
            "stranded": int(robots_df["stranded"].sum()),
            "idle_time": float(robots_df["idle_time"].mean()),
            "completion_time": float(delivered["completion_time"].mean()) if len(delivered) else float("nan"),
            "fleet_completion_time": (float(robots_df["completion_time"].max())
                                      if len(delivered) == len(robots_df) else float("nan")),
        })
    row["wall_s"] = round(wall, 2)
    return row


def episode_job(controller, mode, robots, seed, shift, checkpoint, output) -> None:
    row = run_episode(controller, mode, robots, seed, shift, checkpoint)
    write_csv_atomic(pd.DataFrame([row]), Path(output))


def gather(jobs: list[Job], reports: Path) -> Path | None:
    files = [Path(j.output) for j in jobs if Path(j.output).exists()]
    if not files:
        return None
    table = pd.concat([pd.read_csv(f) for f in sorted(files)], ignore_index=True)
    table = table.sort_values(["mode", "robots", "controller", "seed"], kind="stable").reset_index(drop=True)
    out = reports / "compare" / "episodes.csv"
    out.parent.mkdir(parents=True, exist_ok=True)
    write_csv_atomic(table, out)
    return out


def main(argv=None) -> int:
    p = ArgumentParser(prog="python -m agents.compare", description=__doc__.split("\n")[0],
                       formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    p.add_argument("--quick", action="store_true", help="one episode per setting and 900 s shifts, in minutes")
    p.add_argument("--jobs", type=int, default=2, help="episodes run at once, one process each")
    p.add_argument("--checkpoint", default=str(BUNDLED), help="the Double-DQN policy to compare")
    p.add_argument("--runs", default="runs", help="folder for the per-episode results")
    p.add_argument("--reports", default="reports", help="folder of the reports")
    args = p.parse_args(argv)
    if args.jobs < 1:
        print(f"error: --jobs {args.jobs} must be at least 1", file=sys.stderr)
        return 2
    from agents import checkpoint as ckpt
    try:
        ckpt.load(args.checkpoint)
    except ckpt.CheckpointError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    size = SIZES["quick" if args.quick else "full"]
    root = Path(args.runs) / ("compare-quick" if args.quick else "compare")
    reports = Path(args.reports) / "quick" if args.quick else Path(args.reports)
    jobs = plan(size, root, args.checkpoint)
    start = time.perf_counter()
    failed = run_all(jobs, args.jobs, root / "logs", "compare")
    out = gather(jobs, reports)
    print(f"gathered {out} in {time.perf_counter() - start:.0f} s")
    if failed:
        print(f"error: {len(failed)} episodes failed ({', '.join(failed[:3])}); see {root / 'logs'} "
              "and run again to retry them", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
