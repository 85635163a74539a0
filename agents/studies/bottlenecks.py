"""Where a floor saturates: the junctions and stations that limit a fleet under the shield.

Under safety="shield" a junction is a zone that one robot holds at a time (sumo_env/zones.py),
so a junction held most of an episode is a queue that caps what the floor carries, whatever
the controller: its grants an hour times the seconds a grant lasts (from the grant until
the holder's rear has left) cannot pass 3600. Run with the tracking controller (each robot on
its shortest way), per junction: grants an hour, the share of the episode it was held, the
seconds a grant lasts, and the robot-seconds robots waited for it; per station: services an
hour (loads at a pick-up, unloads at a drop-off) and the share of its orders delivered.
"""
from __future__ import annotations

import numpy as np
import pandas as pd

from agents.controllers.episode import run_episode
from agents.controllers.rules import TrackingController


def episode_tables(env, seed: int) -> tuple[pd.DataFrame, pd.DataFrame, pd.DataFrame]:
    """One tracking episode of `env` (safety="shield") on `seed`: (robot records with the
    seed and the episode's length in s, junction records, station rows)."""
    records = run_episode(env, TrackingController(), seed)
    junctions = pd.DataFrame(env.junction_records(),
                             columns=["junction", "grants", "held_s", "held_share", "robot_wait_s", "longest_wait_s"])
    tasks = pd.DataFrame(env.task_records())
    lay = env.layout
    stations = []
    for kind, names, column, done in (("pick-up", lay.pickups, "pickup", "picked_up"),
                                      ("drop-off", lay.dropoffs, "dropoff", "delivered")):
        for name in names:
            mine = tasks[tasks[column] == name]
            stations.append({"station": name, "kind": kind, "orders": len(mine), "services": int(mine[done].notna().sum()),
                             "delivered": int(mine["delivered"].notna().sum())})
    stations = pd.DataFrame(stations)
    records["duration_s"] = float(env.time)
    return records, junctions, stations


def junction_table(junctions: pd.DataFrame, total_s: float, episodes: int, top: int,
                   by: str = "held_share") -> pd.DataFrame:
    """The `top` junctions by `by` (the share of the time they were held, or robot_wait_s),
    over `episodes` episodes of `total_s` seconds in all: grants an hour, held share, seconds
    a grant lasts, robot-seconds waited per episode and the longest single wait."""
    if junctions.empty:
        return pd.DataFrame(columns=["junction", "grants_per_h", "held_share", "s_per_grant",
                                     "robot_wait_s", "longest_wait_s"])
    g = junctions.groupby("junction")
    out = pd.DataFrame({"grants_per_h": g["grants"].sum() / total_s * 3600.0,
                        "held_share": g["held_s"].sum() / total_s,
                        "s_per_grant": g["held_s"].sum() / g["grants"].sum().clip(lower=1),
                        "robot_wait_s": g["robot_wait_s"].sum() / episodes,
                        "longest_wait_s": g["longest_wait_s"].max()})
    return out.sort_values(by, ascending=False, kind="stable").head(top).reset_index()


def station_table(stations: pd.DataFrame, total_s: float) -> pd.DataFrame:
    """Per station over episodes of `total_s` seconds in all: orders, services an hour, and
    the share of its orders delivered."""
    g = stations.groupby(["station", "kind"], sort=False)
    out = pd.DataFrame({"orders": g["orders"].sum(), "services_per_h": g["services"].sum() / total_s * 3600.0,
                        "delivered_share": g["delivered"].sum() / g["orders"].sum().replace(0, np.nan)})
    return out.reset_index()


def run(env, seeds, top: int = 10, by: str = "held_share") -> dict[str, pd.DataFrame]:
    """Tracking episodes of `env` on `seeds`: {"junctions", "stations", "episodes"} tables
    (per episode its success, or in a lifelong shift its deliveries an hour)."""
    parts = [episode_tables(env, s) for s in seeds]
    records, junctions, stations = (pd.concat(p, ignore_index=True) for p in zip(*parts))
    g = records.groupby("seed")
    if env.lifelong:   # a shift: deliveries an hour (every robot's task is cut at the shift's end)
        outcome = (g["deliveries"].sum() / g["duration_s"].first() * 3600.0).rename("deliveries_per_h")
    else:
        outcome = g["success"].mean()
    episodes = pd.concat([outcome, g.agg(collisions=("collision", "sum"), zone_wait_s=("zone_wait_time", "mean"),
                                         idle_s=("idle_time", "mean"), duration_s=("duration_s", "first"))],
                         axis=1).reset_index()
    total_s = float(episodes["duration_s"].sum())
    return {"junctions": junction_table(junctions, total_s, len(episodes), top, by),
            "stations": station_table(stations, total_s), "episodes": episodes}
