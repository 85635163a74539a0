"""The SUMO process and the vehicles in it: starting and reloading libsumo (or sumo-gui
through traci), adding the robots and the parked obstacles, setting routes, and reading the
robots' subscribed state into arrays once a step.

libsumo runs one simulation per process. The first environment of a process gets it; any
further one (backend "auto") runs its own SUMO through TraCI under a label of its own, a
little slower, with the same results for the same seed. sumo-gui always runs through TraCI.
"""
from __future__ import annotations

import contextlib
import io
import subprocess
from itertools import chain
from operator import itemgetter

import numpy as np
from libsumo import constants as tc

from networks.build import sumo_binary
from sumo_env import kernels
from sumo_env.gui import OBSTACLE_COLOUR, gui_args
from sumo_env.zones import SPEED_MODE as ZONE_SPEED_MODE

# What every robot reports each step, read in one call through a libsumo subscription
SUBSCRIBED = [tc.VAR_POSITION, tc.VAR_ANGLE, tc.VAR_SPEED, tc.VAR_ACCELERATION, tc.VAR_LANE_INDEX,
              tc.VAR_ROAD_ID, tc.VAR_LANEPOSITION, tc.VAR_ROUTE_INDEX, tc.VAR_DISTANCE]
# the order read_state takes them out of a robot's subscription result in
FIELDS = itemgetter(tc.VAR_ROAD_ID, tc.VAR_POSITION, tc.VAR_ANGLE, tc.VAR_SPEED, tc.VAR_ACCELERATION,
                    tc.VAR_DISTANCE, tc.VAR_LANEPOSITION, tc.VAR_LANE_INDEX, tc.VAR_ROUTE_INDEX)

INTERNAL = -2   # the road code of a junction's internal lane (RoadCodes)
BACKENDS = ("auto", "libsumo", "traci")
_libsumo_owner = None  # the Simulation that holds this process's libsumo (it runs one at a time)


class SimulationError(RuntimeError):
    """SUMO itself failed inside an episode (libsumo raised). The simulation is in an unknown
    state: close the environment and make a new one."""


def simulation_error(when: str, exc: Exception) -> SimulationError:
    """libsumo's error as one line saying when it happened."""
    detail = " ".join(str(exc).split()) or type(exc).__name__
    return SimulationError(f"SUMO failed {when}: {detail}")


def empty_state(n: int) -> dict[str, np.ndarray]:
    """The per-step state of n robots as arrays, the one thing every layer reads:
    front position x, y (m), angle (deg), speed, accel, lane, edge and pos on it, whether
    crossing a junction (`internal`; then `edge` is the aisle ahead, `pos` 0 and `into_lane`
    the lane of it the crossing leads into), whether off the lane (`off_lane`: parked beside
    the aisle, or waiting for a gap to drive on from there), and the odometer."""
    z = lambda: np.zeros(n)
    return {"x": z(), "y": z(), "angle": z(), "speed": z(), "accel": z(), "lane": np.zeros(n, dtype=np.int64),
            "edge": np.zeros(n, dtype=np.int64), "pos": z(), "internal": np.zeros(n, dtype=bool),
            "into_lane": -np.ones(n, dtype=np.int64), "off_lane": np.zeros(n, dtype=bool), "odometer": z()}


class RoadCodes(dict):
    """SUMO road id -> the floor's edge index, INTERNAL for a junction's internal lane
    (":..."), -1 for any other road; each id is worked out once, when first seen."""

    def __init__(self, index: dict[str, int]):
        super().__init__()
        self.index = index

    def __missing__(self, road: str) -> int:
        code = self[road] = INTERNAL if road.startswith(":") else self.index.get(road, -1)
        return code


class Simulation:
    """One environment's SUMO: `sumo` is the libsumo (or traci) module once started.

    Under safety "none" the robots drive with SUMO's checks off (speed mode 0, lane-change
    mode 0): the learner's commands are applied as given. Under "shield" SUMO keeps the
    distance on aisles and makes lane changes only where they are safe (lane-change mode
    512), and the zones decide who enters a junction."""

    def __init__(self, floor, step_length: float, safety: str, render_mode=None, collision_output=None,
                 backend: str = "auto"):
        self.floor, self.step_length, self.backend = floor, step_length, backend
        self.render_mode, self.collision_output = render_mode, collision_output
        self.safety = safety
        # shield: SUMO's safe speed and its accel/decel limits; the right of way at junctions
        # is the zones' (sumo_env/zones.py), which let one robot at a time into a junction
        # ("sumo": SUMO's own right of way instead, speed mode 31, the shield before zones)
        self.speed_mode = {"none": 0, "sumo": 31}.get(safety, ZONE_SPEED_MODE)
        self.lane_mode = 0 if safety == "none" else 2 << 8
        self.sumo = None
        self._road_codes = RoadCodes(floor.index)
        self._into_lane = floor.into_lane
        self._names = []   # the robots' names by index, as add_vehicles added them (read_state)
        self.sent_speed = np.zeros(0)

    def args(self, seed: int) -> list[str]:
        b = self.floor.built
        args = ["-n", str(b.net_file), "-a", str(b.additional_file),
                "--step-length", str(self.step_length), "--seed", str(seed),
                "--no-step-log", "true", "--no-warnings", "true", "--duration-log.disable", "true",
                "--collision.action", "warn", "--collision.check-junctions", "true",
                "--collision.mingap-factor", "0", "--time-to-teleport", "-1",
                "--default.carfollowmodel", "Krauss"]
        if self.collision_output:
            args += ["--collision-output", str(self.collision_output)]
        return args

    def start(self, seed: int):
        """Start SUMO, or reload it with a new seed if this simulation already runs."""
        global _libsumo_owner
        human = self.render_mode == "human"
        extra = gui_args(self.floor) if human else []
        if self.sumo is not None:
            self.sumo.load(self.args(seed) + extra)
            return
        taken = _libsumo_owner is not None and _libsumo_owner is not self
        if human or self.backend == "traci" or (self.backend == "auto" and taken):
            import traci
            label = f"agv-fleet-{id(self)}"
            with contextlib.redirect_stdout(io.StringIO()):  # TraCI's "Retrying in 1 seconds" while SUMO starts
                traci.start([sumo_binary("sumo-gui" if human else "sumo")] + self.args(seed) + extra, label=label,
                            stdout=subprocess.DEVNULL)
            self.sumo = traci.getConnection(label)
            return
        if taken:
            raise RuntimeError("libsumo runs one simulation per process and another environment holds it: "
                               "use backend='auto' or 'traci' for this one, or close the other first")
        import libsumo
        libsumo.start([sumo_binary("sumo")] + self.args(seed))
        self.sumo, _libsumo_owner = libsumo, self

    def close(self):
        global _libsumo_owner
        if self.sumo is not None:
            try:
                self.sumo.close()
            except Exception:
                pass
            self.sumo = None
        if _libsumo_owner is self:
            _libsumo_owner = None

    # ------------------------------------------------------------------ vehicles and routes
    def add_vehicles(self, robots, starts, obstacles, first_path):
        """The parked obstacles, then each robot at its start on `first_path(robot, edge)`,
        subscribed to SUBSCRIBED."""
        sim, fl = self.sumo, self.floor
        self._names = [r.name for r in robots]
        # the speed last set by setSpeed per robot (NaN: none, or SUMO's own since)
        self.sent_speed = np.full(len(robots), np.nan)
        for vid, e, lane, pos in fl.obstacle_places(obstacles):
            rid = self.route_id(e)
            sim.vehicle.add(vid, rid, typeID="obstacle", departLane=str(lane), departPos=f"{pos:.2f}", departSpeed="0")
            sim.vehicle.setStop(vid, fl.edge_ids[e], pos=pos, laneIndex=lane, duration=1e7)
            if self.render_mode == "human":
                sim.vehicle.setColor(vid, OBSTACLE_COLOUR)
        for r, s in zip(robots, starts):
            sim.vehicle.add(r.name, self.route_id(s.edge), typeID="agv", departLane=str(s.lane),
                            departPos=f"{s.pos:.2f}", departSpeed="0")
            sim.vehicle.setSpeedMode(r.name, self.speed_mode)
            sim.vehicle.setLaneChangeMode(r.name, self.lane_mode)
            self.set_route(r, first_path(r, s.edge))
            sim.vehicle.subscribe(r.name, SUBSCRIBED)

    def route_id(self, edge: int) -> str:
        rid = f"route:{self.floor.edge_ids[edge]}"
        if rid not in self.sumo.route.getIDList():
            self.sumo.route.add(rid, [self.floor.edge_ids[edge]])
        return rid

    def set_route(self, robot, edges: list[int]):
        self.sumo.vehicle.setRoute(robot.name, [self.floor.edge_ids[e] for e in edges])
        robot.route = edges
        # SUMO keeps the edges already driven at the head of its route: remember where ours
        # starts (before the robot is inserted SUMO answers an invalid index: it starts at 0)
        robot.route_offset = max(self.sumo.vehicle.getRouteIndex(robot.name), 0)

    def move_on(self, robot):
        """The robot has driven onto the next aisle of its route: drop the aisle behind it from
        our copy of the route, and leave SUMO's as it is (no setRoute)."""
        robot.route = robot.route[1:]
        robot.route_offset += 1

    # ------------------------------------------------------------------ state from SUMO
    def read_state(self, st: dict, robots, idx: np.ndarray):
        """Copy the subscribed state of robots `idx` into the state arrays `st`: one C-level
        pass picks every variable of every robot (FIELDS) and transposes them, no per-robot
        Python loop over the fields."""
        results = self.sumo.vehicle.getAllSubscriptionResults()
        rows = np.asarray(idx, dtype=np.int64)
        names = self._names
        res = list(map(results.get, [names[i] for i in rows.tolist()]))
        if None in res:  # robots SUMO does not report (not on the floor)
            there = [k for k, r in enumerate(res) if r is not None]
            rows, res = rows[there], [res[k] for k in there]
        if not res:
            return
        roads, xy, *numbers = zip(*map(FIELDS, res))
        st["off_lane"][rows] = [not road for road in roads]
        if "" in roads:  # parked beside the aisle (lifelong): keep the aisle place it parked at
            on_road = [k for k, road in enumerate(roads) if road]
            rows, roads, xy = rows[on_road], [roads[k] for k in on_road], [xy[k] for k in on_road]
            numbers = [[v[k] for k in on_road] for v in numbers]
            if not on_road:
                return
        route_index, n = numbers[-1], len(rows)
        # positions, then angle, speed, accel, odometer, lane position and lane, as one float array
        flat = np.fromiter(chain(chain.from_iterable(xy), chain.from_iterable(numbers[:-1])), float, 8 * n)
        kernels.store_state(rows, flat[:2 * n].reshape(n, 2), flat[2 * n:].reshape(6, n), st["x"], st["y"],
                            st["angle"], st["speed"], st["accel"], st["odometer"], st["pos"], st["lane"])
        # parked beside the aisle with SUMO still giving the aisle as its road (a robot waiting in a
        # shift): no lane of it holds the robot
        st["off_lane"][rows] |= st["lane"][rows] < 0
        code = np.array(list(map(self._road_codes.__getitem__, roads)), dtype=np.int64)
        internal = code == INTERNAL
        st["internal"][rows] = internal
        st["edge"][rows] = np.maximum(code, -1)
        for k in internal.nonzero()[0].tolist():  # crossing a junction: plan for the aisle ahead
            i, r = rows[k], robots[rows[k]]
            st["edge"][i] = r.route[min(route_index[k] - r.route_offset + 1, len(r.route) - 1)]
            st["pos"][i] = 0.0
            st["into_lane"][i] = self._into_lane.get(f"{roads[k]}_{st['lane'][i]}", -1)
