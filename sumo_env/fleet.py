"""The fleet's tasks in one episode: which robot carries which order, its phase, deadline and
route to the next station; docking at the stations; and, in lifelong operation, the order
stream, the dispatch of orders to free robots and parking the robots left without one.

The per-step state arrays (see simulation.empty_state) are passed in; what the fleet keeps
is its own book-keeping, per robot (`Robot`) and as arrays for the vectorised layers.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from libsumo import constants as tc

from sumo_env import kernels
from sumo_env.tasks import allocate, make_tasks, random_task, task_stream

# Phases of a robot's task
TO_PICKUP, LOADING, TO_DROPOFF, UNLOADING, DONE = "to_pickup", "loading", "to_dropoff", "unloading", "done"
WAITING = "waiting"  # lifelong operation: parked beside the aisle, no order to carry
PHASES = (TO_PICKUP, LOADING, TO_DROPOFF, UNLOADING, DONE, WAITING)  # RobotArrays.phase codes them by position


def free_time(layout, task_distance: float) -> float:
    """A task driven alone at full speed plus its dwells at K and M (s): the time its
    deadline is reckoned from, and (the slowest robot's) the free-flow bound on a fleet's
    completion."""
    return task_distance / layout.robot.max_speed + layout.load_time + layout.unload_time


@dataclass
class Robot:
    """Book-keeping for one robot's task during an episode. Once the fleet has made its
    RobotArrays (`arrays`), every change of phase, docked_for or route is copied there."""
    name: str
    index: int
    pickup: str
    dropoff: str
    deadline: float
    task_distance: float
    leg_distance: float                         # network distance K -> M
    phase: str = TO_PICKUP
    outcome: str = "running"
    collided_with: str = ""
    completion_time: float = math.nan
    route: list = field(default_factory=list)   # edge indices of the SUMO route
    route_offset: int = 0                       # SUMO's route index of route[0]
    docked_for: str = ""                        # station whose stop is set
    path: list = field(default_factory=list)
    task_id: int = 0                            # lifelong: the order carried (index in task_records)
    deliveries: int = 0
    arrays: "RobotArrays | None" = field(default=None, repr=False, compare=False)

    def __setattr__(self, name, value):
        object.__setattr__(self, name, value)
        if name in RobotArrays.FOLLOWED and self.arrays is not None:
            self.arrays.follow(self, name)


class RobotArrays:
    """What the per-step layers read of every robot, as arrays kept up to date by the robots
    themselves (Robot.__setattr__): the phase (its index in PHASES), whether a station stop
    is set, and the first two edges of the route (-1: none). Reading them is a few array
    look-ups a step instead of a Python pass over the robots per layer."""
    FOLLOWED = ("phase", "docked_for", "route")
    LOADED = np.array([p in (TO_DROPOFF, UNLOADING) for p in PHASES])
    DWELLING = np.array([p in (LOADING, UNLOADING, WAITING) for p in PHASES])
    FINISHED = np.array([p in (DONE, WAITING) for p in PHASES])  # "done" in Fleet.phases: off the task
    WAITING_CODE = PHASES.index(WAITING)

    def __init__(self, robots: list[Robot]):
        n = len(robots)
        self.phase = np.zeros(n, dtype=np.int64)
        self.docking = np.zeros(n, dtype=bool)
        self.route_head = -np.ones(n, dtype=np.int64)
        self.route_next = -np.ones(n, dtype=np.int64)
        for r in robots:
            r.arrays = self
            for name in self.FOLLOWED:
                self.follow(r, name)

    def follow(self, r: Robot, name: str):
        i = r.index
        if name == "phase":
            self.phase[i] = PHASES.index(r.phase)
        elif name == "docked_for":
            self.docking[i] = r.docked_for != ""
        else:
            route = r.route
            self.route_head[i] = route[0] if route else -1
            self.route_next[i] = route[1] if len(route) > 1 else -1


@dataclass
class StepEvents:
    """What happened to the fleet's tasks in one step, by robot index."""
    ended: dict = field(default_factory=dict)      # robot -> "collision", "delivered" or "timeout"
    picked_up: list = field(default_factory=list)
    delivered: list = field(default_factory=list)
    assigned: list = field(default_factory=list)   # lifelong: took a new order
    parked: list = field(default_factory=list)     # lifelong: pulled off to wait for one


class Fleet:
    """The robots and their tasks for one episode, from the initial allocation on.

    `simulation` is the episode's Simulation: docking, dispatch and parking command SUMO
    through it. Draws from `rng` in the order the episode set-up has always drawn them."""

    def __init__(self, rng, floor, layout, routes, simulation, names, starts, allocator: str,
                 deadline_factor: float, deadline_slack: float, lifelong: bool):
        self.floor, self.layout, self.routes, self.simulation = floor, layout, routes, simulation
        self.allocator, self.lifelong = allocator, lifelong
        self.release = None   # release.Release with release_limit (one task per robot), set by the environment
        self.deadline_factor, self.deadline_slack = deadline_factor, deadline_slack
        fl, lay, n = floor, layout, len(names)
        tasks = make_tasks(rng, n, list(lay.pickups), list(lay.dropoffs))
        start_edge = np.array([s.edge for s in starts])
        start_pos = np.array([s.pos for s in starts])
        k_index = {k: routes.station_index(k) for k in lay.pickups}
        cost = np.stack([routes.distance(k_index[t.pickup], start_edge, start_pos) for t in tasks], axis=1)
        assignment = allocate(np.where(np.isfinite(cost), cost, 1e9), allocator)

        self.robots: list[Robot] = []
        for i, name in enumerate(names):
            task = tasks[assignment[i]]
            k = fl.stations[task.pickup]
            d_km = routes.distance(routes.station_index(task.dropoff), np.array([k.edge]), np.array([k.end]))[0]
            task_distance = cost[i, assignment[i]] + d_km
            self.robots.append(Robot(name, i, task.pickup, task.dropoff,
                                     deadline=float(deadline_factor * free_time(lay, task_distance) + deadline_slack),
                                     task_distance=float(task_distance), leg_distance=float(d_km)))
        # each robot's K and M as station indices, deadline and task start, as arrays
        self.stations_of = np.array([[routes.station_index(r.pickup), routes.station_index(r.dropoff)]
                                     for r in self.robots], dtype=np.int64).reshape(-1, 2)
        self.deadlines = np.array([r.deadline for r in self.robots])
        self.task_start = np.zeros(n)  # when each robot took its task (lifelong: a new one on delivery)
        self.tasks = [{"task": k, "pickup": r.pickup, "dropoff": r.dropoff, "arrival": 0.0, "assigned": 0.0,
                       "robot": r.name, "picked_up": math.nan, "delivered": math.nan, "deadline": r.deadline}
                      for k, r in enumerate(self.robots)]
        for k, r in enumerate(self.robots):
            r.task_id = k
        self.queue: list[int] = []  # lifelong: orders that arrived and wait for a robot
        self.stream, self.stream_next = [], 0
        self.saturated_rng = None   # lifelong, demand "saturated": draws each delivering robot's next order
        self.leg_distances = np.array([r.leg_distance for r in self.robots])
        self.station_edge = np.array([fl.stations[name].edge for name in fl.station_names], dtype=np.int64)
        self.arrays = RobotArrays(self.robots)
        self.names = [r.name for r in self.robots]  # by robot index, for the per-step dicts
        self.robot_index = {name: i for i, name in enumerate(self.names)}

    def open_stream(self, rng, arrival_rate: float, until: float, saturated: bool = False):
        """Lifelong operation: the seeded Poisson stream of orders arriving over [0, until),
        or (`saturated`) no stream but a new random order for each robot the moment it
        delivers. Both draw the same one number from `rng`, so the rest of the episode's
        set-up is the same for a seed either way."""
        stream_rng = np.random.default_rng(int(rng.integers(0, 2**31 - 1)))
        lay = self.layout
        if saturated:
            self.saturated_rng = stream_rng
            return
        self.stream = task_stream(stream_rng, arrival_rate, until, list(lay.pickups), list(lay.dropoffs))

    def target_index(self, robot: Robot) -> int:
        return int(self.stations_of[robot.index, 0 if robot.phase in (TO_PICKUP, LOADING) else 1])

    def first_path(self, robot: Robot, edge: int) -> list[int]:
        """The shortest way from `edge` to the robot's next station."""
        return self.routes.path(self.target_index(robot), edge)

    def slack(self, st: dict, idx: np.ndarray, time: float) -> np.ndarray:
        """Per robot of `idx`: the seconds its task can still lose and make its deadline, that
        is the deadline less `time` less what it still needs driving alone at full speed (to
        its station, then to the drop-off if it has not loaded yet) with its dwells. The
        shield's zone_order="slack" lets the least of it go first."""
        lay = self.layout
        v = lay.robot.max_speed
        before = self.arrays.phase[idx] <= PHASES.index(LOADING)   # to K or loading there
        target = self.stations_of[idx, np.where(before, 0, 1)]
        rest = (self.routes.distance(target, st["edge"][idx], st["pos"][idx]) / v + lay.unload_time
                + np.where(before, lay.load_time + self.leg_distances[idx] / v, 0.0))
        return self.deadlines[idx] - time - rest

    def phases(self, idx) -> dict[str, np.ndarray]:
        """What the per-step computations need to know of robots `idx`: whether each is
        loaded, dwelling at a station, being docked, done, parked waiting for an order
        (lifelong), and its target station."""
        a = self.arrays
        loaded, dwelling, docking, done, waiting, target = kernels.phase_view(
            np.asarray(idx, dtype=np.int64), a.phase, a.docking, self.stations_of, a.LOADED, a.DWELLING, a.FINISHED,
            a.WAITING_CODE)
        return {"loaded": loaded, "dwelling": dwelling, "docking": docking, "done": done, "waiting": waiting,
                "target": target}

    # ------------------------------------------------------------------ task events
    def advance(self, sim, st: dict, time: float, live: np.ndarray, agent_index: dict) -> StepEvents:
        """Read this step's task events from SUMO (`sim`, after the step): collisions,
        arrivals at stations and the ends of loading and unloading; then missed deadlines,
        or in lifelong operation the dispatch of orders. Sets each ended robot's outcome."""
        ev, robots = StepEvents(), self.robots
        ended = ev.ended
        freed: list[int] = []  # lifelong: robots that delivered this step
        for c in sim.simulation.getCollisions():
            for me, other in ((c.collider, c.victim), (c.victim, c.collider)):
                i = agent_index.get(me)
                if i is not None and robots[i].phase != DONE and i not in ended:
                    ended[i] = "collision"
                    robots[i].collided_with = other.split("/")[0]
        for vid in sim.simulation.getStopStartingVehiclesIDList():
            i = agent_index.get(vid)
            if i is not None and i not in ended:
                r = robots[i]
                r.phase = LOADING if r.phase == TO_PICKUP else UNLOADING if r.phase == TO_DROPOFF else r.phase
        for vid in sim.simulation.getStopEndingVehiclesIDList():
            i = agent_index.get(vid)
            if i is None or i in ended:
                continue
            r = robots[i]
            if r.phase == LOADING:
                r.phase = TO_DROPOFF
                ev.picked_up.append(i)
                self.tasks[r.task_id]["picked_up"] = time
                self.simulation.set_route(r, self.first_path(r, int(st["edge"][i])))
            elif r.phase == UNLOADING:
                ev.delivered.append(i)
                self.tasks[r.task_id]["delivered"] = time
                if self.lifelong:
                    r.deliveries += 1
                    if math.isnan(r.completion_time):
                        r.completion_time = time
                    freed.append(i)
                else:
                    ended[i] = "delivered"
        if self.lifelong:
            for i in ended:  # a robot that collided leaves; its order goes back to the queue
                r = robots[i]
                if r.phase != WAITING and math.isnan(self.tasks[r.task_id]["delivered"]):
                    self.queue.insert(0, r.task_id)
            self._dispatch(st, time, freed, ev)
        else:
            for i in live[self.deadlines[live] <= time]:
                if i not in ended:
                    ended[i] = "timeout"
            if self.release is not None:   # release_limit: the next robots set off
                self.release.step(st, time, ended)
        for i, why in ended.items():
            robots[i].outcome = why
            if why == "delivered":
                robots[i].completion_time = time
        return ev

    # ------------------------------------------------------------------ docking
    def docking(self, r: Robot, station: str):
        """Docking is automatic, as on a real AGV: from the moment its stop is set until it
        leaves the station, SUMO's own safe driving takes the robot into the station and
        queues it behind others there; its speed and lane actions are masked meanwhile.
        (Under speedMode 0 a commanded speed overrides the stop, so a learner would have to
        hit the stop position to the decimetre.)"""
        r.docked_for = station
        simulation = self.simulation
        mode = 31 if station else simulation.speed_mode
        if simulation.safety == "none":
            simulation.sumo.vehicle.setSpeedMode(r.name, mode)
        if station:
            simulation.sumo.vehicle.setSpeed(r.name, -1)  # hand the speed back to SUMO
            simulation.sent_speed[r.index] = np.nan

    def dock(self, st: dict, idx: np.ndarray, view: dict | None = None, allowed: np.ndarray | None = None):
        """Set the SUMO stop at the station when a robot is on the station's aisle ahead of it
        with room to brake; it then keeps to the station lane (lane actions masked). A `view`
        handed in (Fleet.phases(idx)) is kept up to date: its "docking" afterwards. With
        `allowed` (per robot of the fleet: it holds its station's entry, station_entry.py)
        only those robots start docking."""
        fl, lay, sim = self.floor, self.layout, self.simulation.sumo
        rb = lay.robot
        view = self.phases(idx) if view is None else view
        # only robots driving to a station, on an aisle, and on their station's aisle or docked
        driving = ~view["dwelling"] & ~view["done"] & ~st["internal"][idx]
        near = (st["edge"][idx] == self.station_edge[view["target"]]) | view["docking"]
        for i in idx[driving & near]:
            r = self.robots[i]
            name = r.pickup if r.phase == TO_PICKUP else r.dropoff
            station = fl.stations[name]
            if r.docked_for == name or st["edge"][i] != station.edge:
                if r.docked_for and st["edge"][i] != station.edge:
                    self.docking(r, "")  # left the station's aisle (done, or overshot: try again)
                continue
            braking = st["speed"][i] ** 2 / (2 * rb.decel) + 0.5
            if st["pos"][i] + braking > station.end or (allowed is not None and not allowed[i]):
                continue
            dwell = lay.load_time if r.phase == TO_PICKUP else lay.unload_time
            if r.route[0] != station.edge or len(r.route) < 2:
                self.simulation.set_route(r, self.first_path(r, station.edge))
            sim.vehicle.setStop(r.name, name, duration=max(dwell, self.simulation.step_length * 0.5),
                                flags=tc.STOP_CONTAINER_STOP)
            if st["lane"][i] != 0:
                sim.vehicle.changeLane(r.name, 0, 1e6)
            self.docking(r, name)
        view["docking"] = self.arrays.docking[idx]

    # ------------------------------------------------------------------ lifelong operation
    def _dispatch(self, st: dict, time: float, freed: list[int], ev: StepEvents):
        """Queue the orders that have arrived, give them to free robots with the allocator
        (robots that just delivered, and parked ones), and park the robots left without one."""
        arrived = []
        while self.stream_next < len(self.stream) and self.stream[self.stream_next][0] <= time:
            arrived.append(self.stream[self.stream_next])
            self.stream_next += 1
        if self.saturated_rng is not None:  # saturated demand: a new order for every robot that delivered
            lay = self.layout
            arrived += [(time, random_task(self.saturated_rng, list(lay.pickups), list(lay.dropoffs))) for _ in freed]
        for at, task in arrived:
            self.queue.append(len(self.tasks))
            self.tasks.append({"task": len(self.tasks), "pickup": task.pickup, "dropoff": task.dropoff,
                               "arrival": at, "assigned": math.nan, "robot": "", "picked_up": math.nan,
                               "delivered": math.nan, "deadline": math.nan})
        ended = ev.ended
        free = list(freed) + [i for i, r in enumerate(self.robots) if r.phase == WAITING and i not in ended]
        if free and self.queue:
            k_index = [self.routes.station_index(self.tasks[t]["pickup"]) for t in self.queue]
            edges, pos = st["edge"][free], st["pos"][free]
            cost = np.stack([self.routes.distance(k, edges, pos) for k in k_index], axis=1)
            cost = np.where(np.isfinite(cost), cost, 1e9)
            # the older order first among equally near ones
            cost = cost + 1e-3 * np.arange(len(self.queue))[None, :]
            if len(free) <= len(self.queue):
                pick = allocate(cost, self.allocator)
                pairs = list(zip(free, pick))
            else:  # more robots than orders: each order to a robot
                pick = allocate(cost.T, self.allocator)
                pairs = [(free[p], t) for t, p in enumerate(pick)]
            taken = {t for _, t in pairs}
            for i, t in pairs:
                self._assign(st, time, self.robots[i], self.queue[t])
                ev.assigned.append(i)
            self.queue = [q for t, q in enumerate(self.queue) if t not in taken]
        for i in freed:
            if self.robots[i].phase == UNLOADING:
                self._park(st, self.robots[i])
                ev.parked.append(i)

    def _assign(self, st: dict, time: float, r: Robot, task_id: int):
        """Robot r takes order `task_id` now: new K and M, deadline and route; off the parking."""
        task, i, lay, sim = self.tasks[task_id], r.index, self.layout, self.simulation.sumo
        r.task_id, r.pickup, r.dropoff, r.phase = task_id, task["pickup"], task["dropoff"], TO_PICKUP
        task["assigned"], task["robot"] = time, r.name
        k_idx, m_idx = self.routes.station_index(r.pickup), self.routes.station_index(r.dropoff)
        k = self.floor.stations[r.pickup]
        edge, pos = np.array([st["edge"][i]]), np.array([st["pos"][i]])
        d_k = float(self.routes.distance(k_idx, edge, pos)[0])
        d_km = float(self.routes.distance(m_idx, np.array([k.edge]), np.array([k.end]))[0])
        r.deadline = task["deadline"] = float(time + self.deadline_factor * free_time(lay, d_k + d_km)
                                              + self.deadline_slack)
        r.task_distance, r.leg_distance = d_k + d_km, d_km
        self.stations_of[i] = [k_idx, m_idx]
        self.deadlines[i], self.task_start[i], self.leg_distances[i] = r.deadline, time, d_km
        if r.docked_for:
            self.docking(r, "")
        if sim.vehicle.isStopped(r.name):
            sim.vehicle.resume(r.name)
        elif sim.vehicle.getStops(r.name):
            sim.vehicle.replaceStop(r.name, 0, "")  # the parking place not reached yet
        self.simulation.set_route(r, self.routes.path(k_idx, int(st["edge"][i])))

    def _park(self, st: dict, r: Robot):
        """No order waits: the robot pulls off beside the aisle just past the station it
        served (a SUMO parking stop leaves the lane free) until the allocator calls it."""
        i = r.index
        if r.docked_for:
            self.docking(r, "")
        edge = int(st["edge"][i])
        pos = min(float(st["pos"][i]) + 0.5, float(self.floor.length[edge]) - 0.1)
        self.simulation.sumo.vehicle.setStop(r.name, self.floor.edge_ids[edge], pos=pos,
                                             laneIndex=int(st["lane"][i]), duration=1e7, flags=tc.STOP_PARKING)
        r.phase = WAITING

    # ------------------------------------------------------------------ what others read
    def fleet_state(self, st: dict, time: float) -> dict:
        """What a fleet manager knows of every robot (indexed like possible_agents), for
        centralised controllers such as the reservation planner: where each robot is on the
        aisle graph (edge, pos, lane, internal: crossing the junction before `edge`), its
        speed, task phase, stations and order; `parked`: off the lane, waiting for an order or,
        with one, for a gap to drive on from its parking place (SUMO lets it on only where
        the lane has room for it, so until then it holds no place in any queue)."""
        robots = self.robots
        return {"time": time, "edge": st["edge"].copy(), "pos": st["pos"].copy(), "lane": st["lane"].copy(),
                "internal": st["internal"].copy(), "speed": st["speed"].copy(),
                "phase": [r.phase for r in robots], "pickup": [r.pickup for r in robots],
                "dropoff": [r.dropoff for r in robots], "task": [r.task_id for r in robots],
                "deadline": self.deadlines.copy(), "blocked": frozenset(self.routes.blocked),
                "parked": [r.phase == WAITING or bool(st["off_lane"][r.index]) for r in robots]}

    def task_records(self) -> list[dict]:
        """Every order of the episode: arrival, assignment, pick-up and delivery times (s)."""
        return [dict(t) for t in self.tasks]
