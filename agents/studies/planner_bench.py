"""What the reservation planner's computing costs against the simulated time it plans for.

    python -m agents.bench --only planner
    python -m agents.studies.planner_bench --robots 40 160 --shift 600   # some sizes, one line each

One saturated lifelong shift (an order always waiting, so orders are handed out as often
as the floor allows) with the planner acting for the fleet: the seconds spent in
`planner.act` (planning and the per-step execution order) per simulated second, and the
shift's deliveries, collisions and stranded robots beside it, so a faster planner that
plans worse shows; and the robots stranded in a gridlock: those that stood `stranded_after`
(60 s) or longer at a stretch in a cycle of waits of the planner's execution order
(`ReservationPlanner.waits_for`), apart from the watchdog's robots that waited that long
behind progress (in a station queue, say)."""
from __future__ import annotations

import json
import sys
import time

import numpy as np
import pandas as pd

import sumo_env
from sumo_env.gridlock import gridlocked
from agents.controllers.planner import ReservationPlanner
from agents.training.seeds import TEST_SEED_BASE
from agents.studies.compare import check_floor
from agents.studies.jobs import whole_number
from analysis.metrics import lifelong_summary
from networks.cli import ArgumentParser

SEED = TEST_SEED_BASE + 400_000   # a test seed of its own


def measure(layout: str, robots: int, shift: float, seed: int = SEED, incremental: bool = True) -> dict:
    env = sumo_env.parallel_env(layout=layout, num_robots=robots, seed=seed, safety="none", lifelong=True,
                                demand="saturated", max_time=shift)
    planner = ReservationPlanner(env, incremental=incremental)
    try:
        obs, _ = env.reset(seed=seed)
        planning = 0.0
        in_cycle, longest = np.zeros(robots), np.zeros(robots)   # s in a cycle of waits: now, longest stretch
        while env.agents:
            t = time.perf_counter()
            actions = planner.act(obs)
            planning += time.perf_counter() - t
            locked = gridlocked(planner.waits_for(env.fleet_state()))
            in_cycle = np.where(locked, in_cycle + env.step_length, 0.0)
            longest = np.maximum(longest, in_cycle)
            obs, *_ = env.step(actions)
            obs = {a: obs[a] for a in env.agents}
        summary = lifelong_summary(pd.DataFrame(env.episode_records()), pd.DataFrame(env.task_records()), shift)
    finally:
        env.close()
    return {"layout": layout, "robots": robots, "shift_s": shift, "planning_s_per_sim_s": planning / shift,
            "plannings": planner.replans, "whole_fleet_plannings": planner.full_replans,
            "robots_planned": planner.replanned_robots, "searches_skipped": planner.skipped_searches,
            **{k: summary[k] for k in ("throughput_per_h", "collisions", "stranded")},
            "stranded_in_gridlock": int((longest >= env.stranded_after).sum()), "longest_gridlock_s": float(longest.max())}


def main(argv=None) -> int:
    p = ArgumentParser(prog="python -m agents.studies.planner_bench", description=__doc__.split("\n")[0])
    p.add_argument("--robots", type=whole_number("--robots"), nargs="+", default=[40, 160], help="fleet sizes")
    p.add_argument("--shift", type=whole_number("--shift"), default=1800, help="simulated seconds per shift")
    p.add_argument("--layout", default="paper")
    p.add_argument("--seed", type=int, default=SEED)
    p.add_argument("--whole-fleet", action="store_true", help="replan the whole fleet at every event (incremental=False)")
    args = p.parse_args(argv)
    problem = check_floor(args.layout, args.robots)
    if problem:
        print(f"error: {problem}", file=sys.stderr)
        return 2
    for robots in args.robots:
        print(json.dumps(measure(args.layout, robots, float(args.shift), args.seed, not args.whole_fleet)), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
