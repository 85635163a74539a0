"""Where a floor saturates: the junctions and stations that limit a fleet under the shield.

Under safety="shield" a junction is a zone that one robot holds at a time (sumo_env/zones.py),
so a junction held most of an episode is a queue that caps what the floor carries, whatever
the controller: its grants an hour times the seconds a grant lasts (from the grant until
the holder's rear has left) cannot pass 3600. Run with the tracking controller (each robot on
its shortest way), per junction: grants an hour, the share of the episode it was held, the
seconds a grant lasts, and the robot-seconds robots waited for it; per station: services an
hour (loads at a pick-up, unloads at a drop-off) and the share of its orders delivered.

Whether a station's own junctions are what make orders late: per station and episode, a
schedule that lets one robot at a time onto the station's aisle through its entry junction
(and, at a pick-up, off it through its exit junction) at that junction's measured seconds a
grant, in deadline order, from the earliest each robot could get there driving alone
(`schedule_late`). When it leaves nobody late, that junction's capacity alone does not
explain the missed orders: the time went in queues elsewhere. Each missed order of a
pick-up is also booked where it lost its time: at the pick-up (loaded too late to reach its
drop-off in time even at full speed, or never loaded) or after it.
And whether a pick-up lost its orders to the order it served them in or to how fast it
served: the orders that would still miss had its loads, at the instants they happened, gone
to its orders in deadline order (`missed_in_load_order`).

How a station serves, step by step (StationWatch): the robots it loads or unloads at once
while it serves anyone, and the share of the time it had work in reach (a robot serving
there, or one bound for it standing on its aisle) in which it served nobody. A station's robots
queue in its lane: one that has been served and waits to leave holds back those behind
it, which cannot start their dwell short of the load point, so a station starved this way
serves in batches however many robots wait for it.

What the junctions allow at best (junction_bound): with the ways the robots drove (WayWatch),
every junction's crossings, each holding it at least least_hold, in the order of when they
are due (the deadline less the rest of the task at full speed, counted short). A junction
whose crossings due by some time hold it longer than that time leaves robots late whatever
the order of its queue, so no queue order on those ways delivers more than success_bound.
It counts each junction alone: spill-back from one queue into the next, room on the aisles
and the stations' own service are left out, so the gap between the bound and the success
reached is time lost in queues that a better order might save.
"""
from __future__ import annotations

import heapq

import numpy as np
import pandas as pd

from agents.controllers.episode import run_episode
from agents.controllers.rules import TrackingController
from sumo_env.fleet import LOADING, TO_DROPOFF, TO_PICKUP, UNLOADING, free_time
from sumo_env.observation import STANDING
from sumo_env.zones import STOP_MARGIN


def episode_tables(env, seed: int, controller=None) -> tuple[pd.DataFrame, pd.DataFrame, pd.DataFrame]:
    """One episode of `env` (safety="shield") on `seed` under `controller` (tracking when not
    given): (robot records with the seed and the episode's length in s, junction records,
    station rows)."""
    watch, ways = StationWatch(env), WayWatch(env)
    records = run_episode(env, controller or TrackingController(), seed,
                          on_step=lambda *step: (watch.step(*step), ways.step(*step)))
    junctions = pd.DataFrame(env.junction_records(),
                             columns=["junction", "grants", "held_s", "held_share", "robot_wait_s", "longest_wait_s",
                                      "free_wait_s"])
    tasks = pd.DataFrame(env.task_records())
    lay = env.layout
    hold = junctions.set_index("junction")
    hold = (hold["held_s"] / hold["grants"].where(hold["grants"] > 0)).to_dict()
    windows = {} if env.lifelong else arrival_windows(env)
    stations = []
    for kind, names, column, done in (("pick-up", lay.pickups, "pickup", "picked_up"),
                                      ("drop-off", lay.dropoffs, "dropoff", "delivered")):
        for name in names:
            mine = tasks[tasks[column] == name]
            served = mine[done].dropna()
            row = {"station": name, "kind": kind, "orders": len(mine), "services": len(served),
                   "delivered": int(mine["delivered"].notna().sum()),
                   "serving_s": float(served.max() - served.min()) if len(served) > 1 else 0.0,
                   "missed_at_pickup": np.nan, "missed_after_pickup": np.nan, "missed_in_load_order": np.nan,
                   "entry_schedule_late": np.nan, "exit_schedule_late": np.nan,
                   **watch.row(name)}
            if not env.lifelong:
                fl, edge = env.floor, env.floor.stations[name].edge
                entry, leave = fl.node_ids[fl.from_node[edge]], fl.node_ids[fl.to_node[edge]]
                row["entry_schedule_late"] = schedule_late(windows[name, "entry"], hold.get(entry, np.nan))
                if kind == "pick-up":
                    row["exit_schedule_late"] = schedule_late(windows[name, "exit"], hold.get(leave, np.nan))
                    at_pickup = lost_at_pickup(env, mine)
                    row["missed_at_pickup"] = int(at_pickup.sum())
                    row["missed_after_pickup"] = int((mine["delivered"].isna() & ~at_pickup).sum())
                    row["missed_in_load_order"] = missed_in_load_order(mine["picked_up"], latest_load(env, mine))
            stations.append(row)
    stations = pd.DataFrame(stations)
    records["duration_s"] = float(env.time)
    if not env.lifelong:
        for key, value in junction_bound(env, ways.ways).items():
            records[key] = value
    return records, junctions, stations


class StationWatch:
    """Per station, over an episode's steps: steps it served someone (`serving_steps`), robots
    served summed over those steps (`served_robot_steps`), and steps it served nobody while a
    robot bound for it stood on its aisle (`starved_steps`), read from the fleet manager's view
    (env.fleet_state) after every step. And how its robots came and went: robots bound for
    it that drove onto its aisle (`arrivals`), those of them that came by turning round at
    its entry junction, from the aisle's other direction (`arrivals_turned`), and for a pick-up
    the loaded robots that drove off its aisle (`departures`) and those that turned round at
    its exit junction (`departures_turned`): such robots cross the station's other junction
    too, where they meet its other traffic (aisles.no_turnarounds can forbid it)."""

    def __init__(self, env):
        self.env = env
        fl = env.floor
        names = fl.station_names
        self.index = {name: k for k, name in enumerate(names)}
        self.edge = np.array([fl.stations[name].edge for name in names], dtype=np.int64)
        self.reverse = np.array([fl.reverse[e][0] if fl.reverse[e] else -1 for e in range(len(fl.edge_ids))],
                                dtype=np.int64)
        self.serving, self.served, self.starved = (np.zeros(len(names), dtype=np.int64) for _ in range(3))
        self.arrivals, self.arrivals_turned, self.departures, self.departures_turned = (
            np.zeros(len(names), dtype=np.int64) for _ in range(4))
        self.last = None   # each robot's edge after the step before (the next one once in a junction)

    def step(self, *_):
        fs = self.env.fleet_state()
        phase = np.asarray(fs["phase"])
        to_k, to_m = phase == TO_PICKUP, phase == TO_DROPOFF
        at_k, at_m = phase == LOADING, phase == UNLOADING
        station = np.array([self.index[k] if (a or b) else self.index[m] if (c or d) else -1
                            for k, m, a, b, c, d in zip(fs["pickup"], fs["dropoff"], to_k, at_k, to_m, at_m)],
                           dtype=np.int64)
        dwelling = (at_k | at_m) & (station >= 0)
        count = np.bincount(station[dwelling], minlength=len(self.edge))
        bound = (to_k | to_m) & (station >= 0)
        standing = (bound & ~fs["internal"] & (fs["speed"] < STANDING)
                    & (fs["edge"] == self.edge[np.maximum(station, 0)]))
        waiting = np.bincount(station[standing], minlength=len(self.edge)) > 0
        self.serving += count > 0
        self.served += count
        self.starved += (count == 0) & waiting
        edge = np.asarray(fs["edge"], dtype=np.int64)
        if self.last is not None:
            moved = (edge != self.last) & (self.last >= 0) & (edge >= 0)
            turned = moved & (edge == self.reverse[np.maximum(self.last, 0)])
            arrive = moved & bound & (edge == self.edge[np.maximum(station, 0)])
            np.add.at(self.arrivals, station[arrive], 1)
            np.add.at(self.arrivals_turned, station[arrive & turned], 1)
            pickup = np.array([self.index[k] for k in fs["pickup"]], dtype=np.int64)
            leave = moved & (to_m | at_m) & (self.last == self.edge[pickup])
            np.add.at(self.departures, pickup[leave], 1)
            np.add.at(self.departures_turned, pickup[leave & turned], 1)
        self.last = edge.copy()

    def row(self, name: str) -> dict:
        k = self.index[name]
        return {"serving_steps": int(self.serving[k]), "served_robot_steps": int(self.served[k]),
                "starved_steps": int(self.starved[k]), "arrivals": int(self.arrivals[k]),
                "arrivals_turned": int(self.arrivals_turned[k]), "departures": int(self.departures[k]),
                "departures_turned": int(self.departures_turned[k])}


def arrival_windows(env) -> dict[tuple[str, str], list[tuple[float, float]]]:
    """For each station's entry junction (onto the station's aisle; key (station, "entry")) and
    each pick-up's exit junction (off its aisle; (station, "exit")), per robot that must cross
    it to serve there: (the earliest its front can reach the junction's far side, or at the
    exit its near side, driving alone at full speed, the latest it may and still meet its
    deadline at full speed). The latest is the earliest plus the robot's slack, its deadline
    less its free time."""
    fl, lay, routes = env.floor, env.layout, env.fleet.routes
    v = lay.robot.max_speed
    out = {(name, side): [] for name in fl.station_names for side in ("entry", "exit")}
    for r in env.fleet.robots:
        start = env.starts[r.index]
        slack = r.deadline - free_time(lay, r.task_distance)
        k, m = fl.stations[r.pickup], fl.stations[r.dropoff]
        if not (start.edge == k.edge and start.pos < k.end):   # else it starts on K's aisle, before K
            to_k = routes.distance(routes.station_index(r.pickup), np.array([start.edge]), np.array([start.pos]))[0]
            out[r.pickup, "entry"].append(((to_k - k.end) / v, (to_k - k.end) / v + slack))
        to_k = (r.task_distance - r.leg_distance) / v   # to K's stop, then on to the aisle's end
        leave = to_k + lay.load_time + (fl.length[k.edge] - k.end) / v
        if r.leg_distance >= fl.length[k.edge] - k.end:   # else M lies ahead on K's aisle
            out[r.pickup, "exit"].append((leave, leave + slack))
        if r.leg_distance >= m.end:   # else K lies on M's aisle, before M
            reach = (r.task_distance - r.leg_distance) / v + lay.load_time + (r.leg_distance - m.end) / v
            out[r.dropoff, "entry"].append((reach, reach + slack))
    return out


def schedule_late(windows: list[tuple[float, float]], hold_s: float) -> float:
    """Robots left late by a schedule that passes one robot every `hold_s` seconds through a
    junction, in deadline order: each waits until its `windows` earliest, and one whose
    latest has passed is late (and gives up its turn). 0: that junction alone, at that rate,
    could pass them all in time (NaN when the junction never granted)."""
    if not windows:
        return 0
    if not np.isfinite(hold_s):
        return np.nan
    windows = sorted(windows)
    t, j, due, late = 0.0, 0, [], 0
    while j < len(windows) or due:
        if not due:
            t = max(t, windows[j][0])
        while j < len(windows) and windows[j][0] <= t:
            heapq.heappush(due, windows[j][1])
            j += 1
        latest = heapq.heappop(due)
        if t > latest:
            late += 1
        else:
            t += hold_s
    return late


def latest_load(env, orders: pd.DataFrame) -> pd.Series:
    """Per order of `orders` (task records of one pick-up): the latest it may be loaded and
    still reach its drop-off by the deadline at full speed."""
    lay, robots = env.layout, env.fleet.robots
    leg = orders["task"].map(lambda k: robots[k].leg_distance)
    return orders["deadline"] - leg / lay.robot.max_speed - lay.unload_time


def lost_at_pickup(env, orders: pd.DataFrame) -> pd.Series:
    """Of `orders` (task records of one pick-up), the missed ones that lost their time at the
    pick-up: never loaded, or loaded too late to reach the drop-off by the deadline at full speed."""
    return orders["delivered"].isna() & ~(orders["picked_up"] <= latest_load(env, orders))


def missed_in_load_order(loaded: pd.Series, latest: pd.Series) -> int:
    """Orders of one pick-up that would still be loaded too late (or never) had the loads it
    made, at the instants they happened, gone to its orders in deadline order: whether the
    station lost its orders to the order it served them in or to how fast it served. Each
    order, the one to be loaded soonest first, takes the earliest load left if that one is
    in time (its in-time loads are a prefix of the instants, nested in those of every later
    order, so this matches as many orders as any assignment can)."""
    instants = np.sort(loaded.dropna().to_numpy(dtype=float))
    j, matched = 0, 0
    for due in np.sort(latest.to_numpy(dtype=float)):
        if j < len(instants) and instants[j] <= due:
            j, matched = j + 1, matched + 1
    return len(latest) - matched


def junction_table(junctions: pd.DataFrame, total_s: float, episodes: int, top: int,
                   by: str = "held_share") -> pd.DataFrame:
    """The `top` junctions by `by` (the share of the time they were held, robot_wait_s, or
    free_waiting_share), over `episodes` episodes of `total_s` seconds in all: grants an
    hour, held share, seconds a grant lasts, robot-seconds waited per episode, the longest
    single wait and the share of the time it stood free while a robot waited at it."""
    if junctions.empty:
        return pd.DataFrame(columns=["junction", "grants_per_h", "held_share", "s_per_grant",
                                     "robot_wait_s", "longest_wait_s", "free_waiting_share"])
    g = junctions.groupby("junction")
    out = pd.DataFrame({"grants_per_h": g["grants"].sum() / total_s * 3600.0,
                        "held_share": g["held_s"].sum() / total_s,
                        "s_per_grant": g["held_s"].sum() / g["grants"].sum().clip(lower=1),
                        "robot_wait_s": g["robot_wait_s"].sum() / episodes,
                        "longest_wait_s": g["longest_wait_s"].max(),
                        "free_waiting_share": g["free_wait_s"].sum() / total_s})
    return out.sort_values(by, ascending=False, kind="stable").head(top).reset_index()


def station_table(stations: pd.DataFrame, total_s: float) -> pd.DataFrame:
    """Per station over episodes of `total_s` seconds in all: orders, services an hour, the
    share of its orders delivered, where its missed orders lost their time, how it served
    (robots at once, the share of its time with work in reach that it served nobody), and
    the shares of its robots that came onto (left, for a pick-up) its aisle by turning round."""
    g = stations.groupby(["station", "kind"], sort=False)
    out = pd.DataFrame({"orders": g["orders"].sum(), "services_per_h": g["services"].sum() / total_s * 3600.0,
                        "serving_per_h": g["services"].sum() / g["serving_s"].sum().replace(0, np.nan) * 3600.0,
                        "delivered_share": g["delivered"].sum() / g["orders"].sum().replace(0, np.nan),
                        "missed_at_pickup": g["missed_at_pickup"].sum(min_count=1),
                        "missed_after_pickup": g["missed_after_pickup"].sum(min_count=1),
                        "missed_in_load_order": g["missed_in_load_order"].sum(min_count=1),
                        "entry_schedule_late": g["entry_schedule_late"].sum(min_count=1),
                        "exit_schedule_late": g["exit_schedule_late"].sum(min_count=1),
                        "at_once": g["served_robot_steps"].sum() / g["serving_steps"].sum().replace(0, np.nan),
                        "starved_share": g["starved_steps"].sum()
                        / (g["serving_steps"].sum() + g["starved_steps"].sum()).replace(0, np.nan),
                        "arrived_turning_round": g["arrivals_turned"].sum() / g["arrivals"].sum().replace(0, np.nan),
                        "left_turning_round": g["departures_turned"].sum() / g["departures"].sum().replace(0, np.nan)})
    counts = [c for c in out if c.startswith(("missed", "entry", "exit"))]
    return out.astype({c: "Int64" for c in counts}).reset_index()


def run(env, seeds, top: int = 10, by: str = "held_share", controller=None) -> dict[str, pd.DataFrame]:
    """Episodes of `env` on `seeds` under `controller` (tracking when not given): {"junctions",
    "stations", "episodes"} tables (per episode its success, or in a lifelong shift its
    deliveries an hour)."""
    parts = [episode_tables(env, s, controller) for s in seeds]
    records, junctions, stations = (pd.concat(p, ignore_index=True) for p in zip(*parts))
    g = records.groupby("seed")
    if env.lifelong:   # a shift: deliveries an hour (every robot's task is cut at the shift's end)
        outcome = (g["deliveries"].sum() / g["duration_s"].first() * 3600.0).rename("deliveries_per_h")
    else:
        outcome = g["success"].mean()
    bound = {} if env.lifelong else dict(success_bound=("success_bound", "first"),
                                         bound_junction=("bound_junction", "first"))
    episodes = pd.concat([outcome, g.agg(collisions=("collision", "sum"), gridlocked=("stranded_in_gridlock", "sum"),
                                         zone_wait_s=("zone_wait_time", "mean"), idle_s=("idle_time", "mean"),
                                         duration_s=("duration_s", "first"), **bound)],
                         axis=1).reset_index()
    total_s = float(episodes["duration_s"].sum())
    return {"junctions": junction_table(junctions, total_s, len(episodes), top, by),
            "stations": station_table(stations, total_s), "episodes": episodes}


# ---------------------------------------------------------------- what zone control allows at best

def least_hold(via: np.ndarray, robot, dt: float) -> np.ndarray:
    """The fewest seconds a crossing of length `via` holds a junction under zone control:
    from the grant (a robot stands at least STOP_MARGIN short of the junction, or asks
    sooner when it moves) until its rear has left, at most at full speed, in whole steps
    (grants and releases happen at steps). A robot granted from a standstill loses
    v / (2 accel) to accelerating; one granted on the move asked at least two steps'
    driving at accel * dt earlier; the lesser of the two is counted."""
    v, a = robot.max_speed, robot.accel
    lost = min(v / (2 * a), 2 * min(a * dt, v) * dt / v)
    return np.ceil(((STOP_MARGIN + via + robot.length) / v + lost) / dt - 1e-9) * dt


class WayWatch:
    """The edges each robot drove onto, in order, read from the fleet manager's view after
    every step (an edge once each time it is entered; while a robot crosses a junction the
    view gives the edge after it)."""

    def __init__(self, env):
        self.env, self.ways, self.last = env, None, None

    def step(self, *_):
        if self.ways is None:   # the episode's first step: the start places are known now
            self.ways = [[start.edge] for start in self.env.starts]
            self.last = np.array([start.edge for start in self.env.starts], dtype=np.int64)
        edge = np.asarray(self.env.fleet_state()["edge"], dtype=np.int64)
        for i in np.flatnonzero((edge != self.last) & (edge >= 0)):
            self.ways[i].append(int(edge[i]))
        self.last = np.where(edge >= 0, edge, self.last)


def whole_ways(env, driven: list[list[int]]) -> list[tuple[list[int], int]]:
    """Per robot of the episode just run (one task each): the way it drove, completed for a
    robot that did not deliver with the shortest way on (Routes.best at each junction, as
    tracking drives it) to what it still had to reach, and where in it the pick-up's edge
    stands (where it loaded: the last time it entered it)."""
    fl, routes = env.floor, env.routes
    picked = {t["robot"]: t["picked_up"] for t in env.task_records()}
    out = []
    for r, way in zip(env.fleet.robots, driven):
        way = list(way)
        k, m = fl.stations[r.pickup].edge, fl.stations[r.dropoff].edge
        todo = [] if r.outcome == "delivered" else [r.dropoff] if not np.isnan(picked[r.name]) else [r.pickup, r.dropoff]
        for name in todo:
            s, goal = fl.station_names.index(name), fl.stations[name].edge
            while way[-1] != goal:
                way.append(int(fl.out[way[-1], routes.best[s, way[-1]]]))
            if name == r.pickup:
                split = len(way) - 1
        if r.pickup not in todo:
            split = max(x for x, e in enumerate(way) if e == k and m in way[x + 1:])
        out.append((way, split))
    return out


def late_at_least(crossings: list[tuple[float, float]]) -> int:
    """The fewest of `crossings` ((due by, seconds it holds the junction), one at a time from
    time 0) that cannot be in time: for every due time T, the crossings due by T hold it
    for their sum by T at the earliest, what exceeds T must be late, and each late one
    takes at most the longest hold."""
    crossings = sorted(crossings)
    by = np.array([c[0] for c in crossings])
    held = np.cumsum([c[1] for c in crossings])
    excess = float(np.max(held - by)) if crossings else 0.0
    return int(np.ceil(excess / max(c[1] for c in crossings) - 1e-9)) if excess > 1e-9 else 0


def junction_bound(env, driven: list[list[int]]) -> dict:
    """An upper bound on the share of robots the episode just run (one task each) could have
    delivered under zone control, whatever the order of its queues: every robot keeps the
    way it drove (`driven`, WayWatch.ways; whole_ways completes it), a junction passes one
    robot at a time, each crossing holding it at least least_hold. A crossing is due by the robot's deadline less what its
    task needs after it at full speed, counted short (the aisles' lengths to the stations'
    first stop positions, no junctions, both dwells still to come). If the crossings of a
    junction due by T hold it longer than T in all, the excess cannot be in time, and each
    late crossing is at most the longest of them: that many robots are late at least. Returns
    {"success_bound", "bound_junction", "bound_late"} for the junction that leaves the most
    late (success_bound 1.0, no junction, when none need be)."""
    fl, lay, dt = env.floor, env.layout, env.step_length
    length, rb = fl.length, lay.robot
    due: dict[int, list] = {}
    for r, (way, split) in zip(env.fleet.robots, whole_ways(env, driven)):
        k, m = fl.stations[r.pickup], fl.stations[r.dropoff]
        after = np.zeros(len(way))   # metres still to drive from the start of each edge of the way, counted short
        for x in range(len(way) - 1, -1, -1):
            e = way[x]
            if x == len(way) - 1:
                after[x] = m.start
            elif x == split:
                after[x] = length[e] - k.end + after[x + 1] + k.start   # from its stop on, plus reaching it
            else:
                after[x] = length[e] + after[x + 1]
        for x in range(len(way) - 1):
            e, f = way[x], way[x + 1]
            if f not in fl.out[e]:   # not one crossing (never on our floors): counted as none, the bound stays one
                continue
            d = int(np.flatnonzero(fl.out[e] == f)[0])
            rest = max(after[x + 1] - rb.length, 0.0)   # its front is a robot length into f
            dwells = (lay.load_time if x < split else 0.0) + lay.unload_time
            due.setdefault(int(fl.to_node[e]), []).append(
                (r.deadline - rest / rb.max_speed - dwells, float(least_hold(fl.via[e, d], rb, dt))))
    best = {"success_bound": 1.0, "bound_junction": "", "bound_late": 0}
    for j, crossings in due.items():
        late = late_at_least(crossings)
        if late > best["bound_late"]:
            best = {"success_bound": 1.0 - late / len(env.fleet.robots), "bound_junction": fl.node_ids[j],
                    "bound_late": late}
    return best
