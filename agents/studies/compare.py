"""Tracking, balanced tracking, the reservation planner and the trained Double-DQN on one floor
(`python -m agents.compare [--quick] [--layout paper] [--robots 4 8 ...] [--jobs 2] [--checkpoint F]`).

Runs the controllers on a floor (`paper` unless --layout names another) with 4 to
160 robots, on the same seeds, in three settings:
  one-task   every robot carries one order (the paper's setting): success rate,
             collisions, fleet completion and idle time;
  lifelong   demand-limited: a shift of `shift` seconds with orders arriving at 6 per robot
             per hour (a seeded Poisson stream) and the next order handed out on delivery:
             throughput per hour, queue time (how long orders wait for a robot), task time,
             idle time, collisions, stranded robots; the stream caps the throughput;
  saturated  the same shift with an order always waiting (demand="saturated": a robot that
             delivers gets a new order at once), so deliveries an hour measure what the floor
             carries under each controller, its capacity.
"tracking-balanced" is tracking that takes the least full of equally short exits
(agents/controllers/rules.py), what a fleet manager's load balancing adds to fixed routes.
Each controller runs as it is meant to: tracking (both) under the shield's zone control, the planner and
Double-DQN on their own (safety "none"; the planner keeps robots apart by its
reservations, the learner by what it learned). Double-DQN is the bundled policy
(agents/pretrained/ddqn-paper.pt: taught the yielding rule, then trained with 40 to 160 robots)
unless --checkpoint names another.
"ddqn-shield" is the learned controller under the shield, where no robot can collide and the
policy's job is efficiency: agents/pretrained/ddqn-shield.pt (trained with 40 robots, chosen
by agents.choose) unless --shield-checkpoint names another.

One row per episode goes to reports/compare/episodes.csv (reports/quick/compare/ with
--quick; another floor than paper: reports/compare-<layout>/); `analysis.report` draws the figure and writes the table in reports/summary.md.
Every episode is a job of its own, written atomically and skipped when done, so a stopped
run continues where it was.
"""
from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path

import pandas as pd

from agents.controllers.episode import run_episode
from agents.studies.jobs import EPISODE_VERSION, Job, file_digest, run_all
from agents.training.seeds import TEST_SEED_BASE, VALIDATION_SEED_BASE
from analysis.episodes import write_csv_atomic
from analysis.metrics import lifelong_summary

CONTROLLERS = ("tracking", "tracking-balanced", "planner", "ddqn", "ddqn-shield")
LEARNED = ("ddqn", "ddqn-shield")   # the controllers that are a trained policy
ROBOTS = (4, 8, 20, 40, 80, 160)
MODES = ("one-task", "lifelong", "saturated")
SHIFT_MODES = {"lifelong": "stream", "saturated": "saturated"}   # mode -> the env's demand
SEED_BASE = TEST_SEED_BASE + 300_000   # test seeds of their own
# --seeds validation: the same episodes' counterparts on validation seeds, for choosing a
# controller's settings without looking at the test seeds the reported figures come from
SEED_BASES = {"test": SEED_BASE, "validation": VALIDATION_SEED_BASE + 300_000}
BUNDLED = Path(__file__).parent.parent / "pretrained" / "ddqn-paper.pt"
BUNDLED_SHIELD = Path(__file__).parent.parent / "pretrained" / "ddqn-shield.pt"


@dataclass(frozen=True)
class Size:
    one_task_episodes: int
    lifelong_episodes: int   # shifts per setting, demand-limited and saturated each
    shift: float             # s, the length of a lifelong episode
    robots: tuple = ROBOTS   # the fleet sizes run unless --robots says otherwise


SIZES = {"full": Size(one_task_episodes=5, lifelong_episodes=5, shift=1800.0),
         "quick": Size(one_task_episodes=1, lifelong_episodes=1, shift=600.0, robots=(4, 20, 40))}


def plan(size: Size, root: Path, checkpoint: str, layout: str = "paper", robots_run=None, modes=MODES,
         controllers=CONTROLLERS, seeds: str = "test", shield_checkpoint: str = str(BUNDLED_SHIELD)) -> list[Job]:
    """Every episode as a job; the rule controllers take the floor and robots from
    `checkpoint`'s config, ddqn-shield is `shield_checkpoint`'s policy."""
    jobs = []
    for mode in modes:
        episodes = size.one_task_episodes if mode == "one-task" else size.lifelong_episodes
        for robots in robots_run or size.robots:
            for k in range(episodes):
                seed = SEED_BASES[seeds] + k
                for controller in controllers:
                    name = f"compare {layout} {controller} {mode} {robots}r {seed}"
                    policy = shield_checkpoint if controller == "ddqn-shield" else checkpoint
                    tag = f"{controller}-{file_digest(policy)}" if controller in LEARNED else controller
                    out = root / f"episodes-e{EPISODE_VERSION}" / f"{tag}-{mode}-{robots}r-{seed}.csv"
                    cost = robots * (size.shift / 600 if mode != "one-task" else 1) * (2 if controller == "planner" else 1)
                    jobs.append(Job(name, "agents.studies.compare:episode_job", str(out),
                                    (("controller", controller), ("mode", mode), ("robots", robots), ("seed", seed),
                                     ("shift", size.shift), ("checkpoint", policy), ("layout", layout)),
                                    cost=cost))
    return jobs


def check_floor(layout: str, robots) -> str | None:
    """None if `layout` loads and has start places for the largest fleet, else the one-line
    problem and its fix (before any episode runs or anything is written)."""
    import sumo_env
    from networks.layout import LayoutError
    try:
        sumo_env.parallel_env(layout=layout, num_robots=max(robots)).close()
    except (LayoutError, sumo_env.ConfigError) as exc:
        problem = " ".join(str(exc).split())
        if isinstance(exc, sumo_env.ConfigError) and "start places" in problem:
            problem += f"; or pass --robots with smaller fleets than {max(robots)}"
        return f"--layout {layout}: {problem}"
    return None


def _controller_and_env(controller: str, mode: str, robots: int, shift: float, checkpoint: str,
                        layout: str = "paper"):
    """The controller and the environment it runs in (the policy's floor and robots for all
    three; each controller with the safety it is meant for)."""
    import torch

    from agents.training.evaluation import load_policy, policy_controller, rule_controller
    torch.set_num_threads(1)
    learner, cfg, _ = load_policy(checkpoint, robots=robots, layout=layout, obstacles="fixed", lifelong=False)
    options = dict(lifelong=True, max_time=shift, demand=SHIFT_MODES[mode]) if mode in SHIFT_MODES else {}
    if controller in LEARNED:   # in the safety it was trained for
        return policy_controller(learner, cfg, controller, **options)
    return rule_controller(controller, cfg, **options)


def episode_row(controller: str, mode: str, robots: int, seed: int, shift: float, checkpoint: str,
                layout: str = "paper") -> dict:
    """One episode of one controller; its row of figures."""
    ctl, env = _controller_and_env(controller, mode, robots, shift, checkpoint, layout)
    try:
        start = time.perf_counter()
        robots_df = run_episode(env, ctl, seed)
        wall = time.perf_counter() - start
        tasks = pd.DataFrame(env.task_records())
    finally:
        env.close()
    row = {"layout": layout, "controller": controller, "mode": mode, "robots": robots, "seed": seed}
    if mode in SHIFT_MODES:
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


def episode_job(controller, mode, robots, seed, shift, checkpoint, output, layout="paper") -> None:
    row = episode_row(controller, mode, robots, seed, shift, checkpoint, layout)
    write_csv_atomic(pd.DataFrame([row]), Path(output))


def folder(layout: str, seeds: str = "test") -> str:
    """The folder name of a comparison: `compare` on paper, `compare-<layout>` elsewhere;
    `-validation` after it on the validation seeds."""
    name = "compare" if layout == "paper" else f"compare-{Path(layout).stem}"
    return name if seeds == "test" else f"{name}-{seeds}"


EPISODE_KEY = ["mode", "robots", "controller", "seed"]   # what names one episode of a comparison


def gather(jobs: list[Job], reports: Path, name: str = "compare") -> Path | None:
    """The episodes of `jobs` into reports/<name>/episodes.csv. Rows already there for
    other episodes are kept, so a run of some settings only (--robots, --modes,
    --controllers) updates those rows and leaves the rest of the table as it was."""
    files = [Path(j.output) for j in jobs if Path(j.output).exists()]
    if not files:
        return None
    table = pd.concat([pd.read_csv(f) for f in sorted(files)], ignore_index=True)
    out = reports / name / "episodes.csv"
    if out.exists():
        kept = pd.read_csv(out)
        new = pd.MultiIndex.from_frame(table[EPISODE_KEY])
        table = pd.concat([kept[~pd.MultiIndex.from_frame(kept[EPISODE_KEY]).isin(new)], table], ignore_index=True)
    table = table.sort_values(EPISODE_KEY, kind="stable").reset_index(drop=True)
    out.parent.mkdir(parents=True, exist_ok=True)
    write_csv_atomic(table, out)
    return out


def run(size: Size, root: Path, reports: Path, checkpoint: str, parallel: int, layout: str = "paper",
        robots=None, modes=MODES, controllers=CONTROLLERS, seeds: str = "test",
        shield_checkpoint: str = str(BUNDLED_SHIELD)) -> list[str]:
    """Every episode of the comparison (the ones not done yet), then the gathered table;
    the names of the episodes that failed."""
    jobs = plan(size, root, checkpoint, layout, robots, modes, controllers, seeds, shield_checkpoint)
    start = time.perf_counter()
    failed = run_all(jobs, parallel, root / "logs", "compare")
    out = gather(jobs, reports, folder(layout, seeds))
    print(f"gathered {out} in {time.perf_counter() - start:.0f} s")
    return failed
