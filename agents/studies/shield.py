"""The shield at scale (`python -m agents.shield [--quick]`): the tracking controller under
zone control on every floor issue 14 names, one row per episode.

  paper     20, 40, 80 and 160 robots, fixed and random obstacles, 5 test seeds each;
  large     1000 robots, 2 episodes;
  random    20 floors drawn at random (1-3 lanes, aisles removed, 1-2 pick-ups and
            drop-offs, 10-60 robots), one episode each;
  lifelong  40 robots on paper, 2 shifts of 1800 s;
  *-admission  large at 1000 robots and paper at 160 again, with the shield's station
            admission (station_admission=ADMISSION, sumo_env/admission.py).
paper, large, random and lifelong run twice on the same seeds: with each junction's queue
first come, first served (zone_order "arrival") and least slack first ("slack", the
shield's default, sumo_env/zones.py); all of that again with balanced tracking (the
"controller" column: "tracking-balanced" takes the least full of equally short exits,
agents/controllers/rules.py); and everything so far once more with the shield's station
lanes (the "station_lanes" column: robots that do not dock at a station are kept out of
its lane, sumo_env/station_lanes.py); and all of that once more with robots leaving a
station first (the "exit_first" column: a robot just served goes first at the junction at
its station aisle's end, sumo_env/zones.py). The shield's defaults (least slack first,
station lanes, exit first) run once more, for both controllers, with room counted on the
lane a robot enters (the "lane_room" column, sumo_env/zones.py; the rest run without it).
Collisions are counted twice: by the environment and from SUMO's own --collision-output
file, which must agree. A robot is "stranded" when it stood still a minute or more while
holding a task (the watchdog); "stranded in a gridlock" when, for a minute or more, the
chain of robots it waited for ran into a cycle (sumo_env/gridlock.py), so that queueing
behind a busy station or junction is told apart from a gridlock. Every episode is a job of its own (agents.studies.jobs),
written atomically and skipped when done. Each row also names the episode's busiest
junction (the one held the longest share of the episode), its grants and the robot-seconds
spent waiting for it: where the floor's capacity ran out.
"""
from __future__ import annotations

import functools
import itertools
import tempfile
import time
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

import pandas as pd

from agents.studies.jobs import EPISODE_VERSION, Job, run_all
from agents.training.seeds import TEST_SEED_BASE
from analysis.episodes import write_csv_atomic
from analysis.metrics import lifelong_summary

SEED_BASE = TEST_SEED_BASE + 400_000   # test seeds of their own
# bump when episode_row's columns, or what a setting does, change: rows written before are run again
# (in a folder of their own), not mixed with new ones
ROWS_VERSION = 10
CONTROLLERS = ("tracking", "tracking-balanced")
ADMISSION = 8   # the station admission limit of the *-admission rows, chosen on a validation episode (README)


@dataclass(frozen=True)
class Size:
    paper_robots: tuple
    paper_seeds: int
    large_episodes: int
    random_floors: int
    shifts: int
    shift: float


SIZES = {"full": Size((20, 40, 80, 160), 5, 2, 20, 2, 1800.0),
         "quick": Size((20, 160), 1, 0, 4, 1, 900.0)}


def random_env(seed: int, folder: Path, **options):
    """The environment of random floor `seed`: floors are drawn until one builds and holds
    its fleet (10 to 60 robots, drawn with the floor), as the test does."""
    import sumo_env
    from agents.training.evaluation import random_floor_env
    return random_floor_env(seed, folder, lambda layout, rng: sumo_env.parallel_env(
        layout=layout, num_robots=int(rng.integers(10, 61)), seed=0, **options))[1]


def plan(size: Size, root: Path) -> list[Job]:
    from sumo_env.env import ZONE_ORDERS
    jobs = []

    def add(setting, layout, obstacles, robots, seed, mode="one-task", cost=1.0, admission=0, order="arrival",
            controller="tracking", lanes=False, first=False, lane_room=False):
        name = (f"{setting}-{layout}-{obstacles}-{robots}r-{seed}" + ("" if order == "arrival" else f"-{order}")
                + ("" if controller == "tracking" else f"-{controller}") + ("-station-lanes" if lanes else "")
                + ("-exit-first" if first else "") + ("-lane-room" if lane_room else ""))
        out = root / f"episodes-v{ROWS_VERSION}-e{EPISODE_VERSION}" / f"{name}.csv"
        jobs.append(Job(f"shield {setting} {layout} {obstacles} {robots}r {seed} {order} {controller}"
                        + (" station-lanes" if lanes else "") + (" exit-first" if first else "")
                        + (" lane-room" if lane_room else ""),
                        "agents.studies.shield:episode_job",
                        str(out), (("setting", setting), ("layout", layout), ("obstacles", obstacles),
                                   ("robots", robots), ("seed", seed), ("mode", mode), ("shift", size.shift),
                                   ("admission", admission), ("order", order), ("controller", controller),
                                   ("station_lanes", lanes), ("exit_first", first), ("lane_room", lane_room)),
                        cost=cost))
    combos = [(controller, order, lanes, first, False) for controller, order, lanes, first
              in itertools.product(CONTROLLERS, ZONE_ORDERS, (False, True), (False, True))]
    combos += [(controller, "slack", True, True, True) for controller in CONTROLLERS]   # the shield's defaults
    for controller, order, lanes, first, lane_room in combos:
        add_setting = functools.partial(add, order=order, controller=controller, lanes=lanes, first=first,
                                        lane_room=lane_room)
        for obstacles in ("fixed", "random"):
            for robots in size.paper_robots:
                for k in range(size.paper_seeds):
                    add_setting("paper", "paper", obstacles, robots, SEED_BASE + k, cost=robots / 40)
        for k in range(size.large_episodes):
            add_setting("large", "large", "fixed", 1000, SEED_BASE + k, cost=40)
        for k in range(size.random_floors):
            add_setting("random", "random", "fixed", 0, SEED_BASE + 1000 + k, cost=0.5)
        for k in range(size.shifts):
            add_setting("lifelong", "paper", "fixed", 40, SEED_BASE + 2000 + k, mode="lifelong",
                        cost=size.shift / 300)
    for k in range(size.large_episodes):   # the same episodes with station admission
        add("large-admission", "large", "fixed", 1000, SEED_BASE + k, cost=40, admission=ADMISSION)
    for k in range(size.paper_seeds):
        add("paper-admission", "paper", "fixed", 160, SEED_BASE + k, cost=4, admission=ADMISSION)
    return jobs


def sumo_collisions(path: Path) -> int:
    """Collisions in SUMO's --collision-output file that involve a robot (not two obstacles)."""
    if not path.exists() or path.stat().st_size == 0:
        return 0
    return sum(1 for c in ET.parse(path).getroot().iter("collision"))


def episode_row(setting, layout, obstacles, robots, seed, mode, shift, admission=0, order="arrival",
                controller="tracking", station_lanes=False, exit_first=False, lane_room=False) -> dict:
    import sumo_env
    from agents.controllers.episode import run_episode
    from agents.controllers.rules import BalancedTrackingController, TrackingController
    balanced = controller == "tracking-balanced"
    with tempfile.TemporaryDirectory(prefix="shield-") as tmp:
        collisions_file = Path(tmp) / "collisions.xml"
        options = dict(safety="shield", collision_output=str(collisions_file), station_admission=admission,
                       zone_order=order, station_lanes=station_lanes, exit_first=exit_first, lane_room=lane_room,
                       station_entry=False,   # every rule named, whatever the shield's defaults
                       **(BalancedTrackingController.env_options if balanced else {}))
        if mode == "lifelong":
            options.update(lifelong=True, max_time=shift)
        if setting == "random":
            env = random_env(seed, Path(tmp), **options)
        else:
            env = sumo_env.parallel_env(layout=layout, num_robots=robots, seed=0, obstacles=obstacles, **options)
        try:
            start = time.perf_counter()
            records = run_episode(env, BalancedTrackingController(env) if balanced else TrackingController(), seed)
            wall = time.perf_counter() - start
            tasks = pd.DataFrame(env.task_records())
            junctions = pd.DataFrame(env.junction_records())
            zones, robots = env._zones, env.num_robots
        finally:
            env.close()
        sumo_count = sumo_collisions(collisions_file)
    row = {"setting": setting, "controller": controller, "layout": layout, "obstacles": obstacles, "mode": mode,
           "robots": robots, "seed": seed, "admission": admission, "zone_order": order,
           "station_lanes": bool(station_lanes), "exit_first": bool(exit_first), "lane_room": bool(lane_room),
           "collisions": int(records["collision"].sum()), "sumo_collisions": sumo_count,
           "stranded": int(records["stranded"].sum()), "stranded_in_gridlock": int(records["stranded_in_gridlock"].sum()),
           "gridlock_time": float(records["gridlock_time"].mean()), "zone_wait_time": float(records["zone_wait_time"].mean()),
           "longest_zone_wait": float(records["longest_zone_wait"].max()),
           "zone_grants": int(records["zone_grants"].sum()), "detours": int(zones.detours),
           "idle_time": float(records["idle_time"].mean())}
    if len(junctions):   # the bottleneck: the junction held the longest share of the episode
        busiest = junctions.loc[junctions["held_s"].idxmax()]
        row.update(busiest_junction=busiest["junction"], busiest_held_share=round(float(busiest["held_share"]), 4),
                   busiest_grants=int(busiest["grants"]), busiest_robot_wait_s=float(busiest["robot_wait_s"]))
    if mode == "lifelong":
        summary = lifelong_summary(records, tasks, shift)
        row.update(deliveries_per_hour=summary["throughput_per_h"], success_rate=float("nan"))
    else:
        row.update(success_rate=float(records["success"].mean()), timeouts=int(records["timed_out"].sum()))
    row["wall_s"] = round(wall, 2)
    return row


def episode_job(setting, layout, obstacles, robots, seed, mode, shift, output, admission=0, order="arrival",
                controller="tracking", station_lanes=False, exit_first=False, lane_room=False) -> None:
    row = episode_row(setting, layout, obstacles, robots, seed, mode, shift, admission, order, controller,
                      station_lanes, exit_first, lane_room)
    write_csv_atomic(pd.DataFrame([row]), Path(output))


def summary(table: pd.DataFrame) -> pd.DataFrame:
    """Per setting, controller, queue order, station lanes, exit first and room by lane: episodes, collisions
    (environment and SUMO), the worst episode's success, the mean success, stranded robots, the longest zone wait."""
    keys = ["setting", "controller", "zone_order", "station_lanes", "exit_first", "lane_room", "mode", "obstacles",
            "robots"]
    g = table.groupby(keys, sort=False)
    out = g.agg(episodes=("seed", "size"), collisions=("collisions", "sum"), sumo_collisions=("sumo_collisions", "sum"),
                success_mean=("success_rate", "mean"), success_min=("success_rate", "min"),
                stranded=("stranded", "sum"), stranded_in_gridlock=("stranded_in_gridlock", "sum"),
                longest_zone_wait=("longest_zone_wait", "max"),
                detours=("detours", "sum"), idle_time=("idle_time", "mean"))
    if "busiest_held_share" in table:
        out["busiest_held_share"] = g["busiest_held_share"].mean()
    if "deliveries_per_hour" in table:
        out["deliveries_per_hour"] = g["deliveries_per_hour"].mean()
    out = out.reset_index()
    out["zone_order"] = pd.Categorical(out["zone_order"], ["arrival", "slack"])
    out["controller"] = pd.Categorical(out["controller"], CONTROLLERS)
    return out.sort_values(["setting", "obstacles", "robots", "lane_room", "exit_first", "station_lanes", "controller",
                            "zone_order"], kind="stable").reset_index(drop=True)


def run(size: Size, root: Path, reports: Path, parallel: int) -> tuple[list[str], pd.DataFrame | None]:
    jobs = plan(size, root)
    failed = run_all(jobs, parallel, root / "logs", "shield")
    files = [Path(j.output) for j in jobs if Path(j.output).exists()]
    if not files:
        return failed, None
    table = pd.concat([pd.read_csv(f) for f in sorted(files)], ignore_index=True)
    write_csv_atomic(table, reports / "shield" / "episodes.csv")
    table = summary(table)
    write_csv_atomic(table, reports / "shield" / "summary.csv")
    return failed, table
