"""The AGV fleet as a native PettingZoo ParallelEnv, driving SUMO through libsumo.

One step of the environment is one SUMO step (``step_length`` seconds, 1 s by default).
Each robot has one handling task: drive to its pick-up station K, dock and load, drive
to its drop-off station M, dock and unload. Its task ends (and it leaves ``agents`` and
the floor) when it is delivered, collides, or misses its deadline:

    deadline = deadline_factor * free_time + deadline_slack,
    free_time = (network distance start -> K -> M) / max_speed + load_time + unload_time,

counted from the episode start. The episode truncates at ``max_time`` (by default the
latest deadline of the fleet). See README.md for the observation, actions and rewards.

With ``lifelong=True`` the floor runs like a shift instead: orders arrive as a seeded Poisson
stream (``arrival_rate`` per hour), a robot that delivers takes its next order from the
allocator at once (or parks beside the aisle until one arrives), and the episode runs for
``max_time`` (3600 s by default). Deadlines then only mark a task late; ``task_records()``
lists every order with its arrival, assignment, pick-up and delivery times.
"""
from __future__ import annotations

import math
import os
from dataclasses import dataclass, field

import numpy as np
from gymnasium import spaces
from libsumo import FatalTraCIError, TraCIException
from libsumo import constants as tc
from pettingzoo import ParallelEnv

from networks.build import build_network
from networks.layout import LayoutError, load_layout
from sumo_env import actions as act
from sumo_env import rewards as rw
from sumo_env.floor import Floor, Routes
from sumo_env.observation import headings, junction_foes, nearest_per_quadrant, occupancy_grid, to_frame
from sumo_env.simulation import Simulation, SimulationError, empty_state, simulation_error
from sumo_env.tasks import ALLOCATORS, allocate, make_tasks, task_stream

__all__ = ["AGVFleetEnv", "ConfigError", "SimulationError", "OBS_FEATURES", "OBS_SIZE"]

SAFETY = ("none", "shield")
REWARDS = ("paper", "shaped")
ACTION_TYPES = ("discrete", "continuous")
OBSTACLE_MODES = ("fixed", "random")
RENDER_MODES = ("rgb_array", "human")

OBS_FEATURES = (
    [f"robot_{q}_{f}" for q in ("q1", "q2", "q3", "q4") for f in ("distance", "bearing", "closing_speed", "heading")]
    + [f"obstacle_{q}_{f}" for q in ("q1", "q2", "q3", "q4") for f in ("distance", "bearing", "closing_speed")]
    + ["target_cos", "target_sin", "target_distance"]
    + [f"route_detour_{d}" for d in ("north", "east", "south", "west")] + ["route_distance"]
    + ["heading_east", "heading_north", "speed", "acceleration", "lane", "loaded", "docking",
       "dwelling", "edge_remaining", "time_left"]
    + ["junction_distance", "junction_foe_eta_gap", "junction_foe_distance", "junction_foe_side"]
)
OBS_SIZE = len(OBS_FEATURES)

# Phases of a robot's task
TO_PICKUP, LOADING, TO_DROPOFF, UNLOADING, DONE = "to_pickup", "loading", "to_dropoff", "unloading", "done"
WAITING = "waiting"  # lifelong operation: parked beside the aisle, no order to carry
LIFELONG_TIME = 3600.0       # s, the default length of a lifelong episode
LIFELONG_RATE_PER_ROBOT = 6.0  # orders per robot per hour when arrival_rate is not given
STATIONARY = 0.05   # m/s; slower than this counts as standing still (idle time)
FAR = 2.0           # normalised value for "nothing there" / "no way through"

class ConfigError(ValueError):
    """A wrong environment option; the message names the option and the fix."""


def _choice(name, value, allowed):
    if value not in allowed:
        raise ConfigError(f"{name}={value!r} is unknown; use one of {', '.join(map(repr, allowed))}")
    return value


@dataclass
class Robot:
    """Book-keeping for one robot's task during an episode."""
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


class AGVFleetEnv(ParallelEnv):
    metadata = {"name": "agv_fleet_v0", "render_modes": list(RENDER_MODES), "is_parallelizable": True}

    def __init__(self, layout="paper", num_robots=4, seed=None, safety="none", reward="paper",
                 action_type="discrete", allocator="optimal", obstacles="fixed", step_length=1.0,
                 sensor_range=10.0, deadline_factor=2.0, deadline_slack=60.0, max_time=None,
                 record_paths=False, collision_output=None, render_mode=None,
                 occupancy_patch=0, patch_cell=1.0, stranded_after=60.0, lifelong=False, arrival_rate=None):
        self.safety = _choice("safety", safety, SAFETY)
        self.reward_mode = _choice("reward", reward, REWARDS)
        self.action_type = _choice("action_type", action_type, ACTION_TYPES)
        self.allocator = _choice("allocator", allocator, ALLOCATORS)
        self.obstacle_mode = _choice("obstacles", obstacles, OBSTACLE_MODES)
        if render_mode is not None:
            _choice("render_mode", render_mode, RENDER_MODES)
        if render_mode == "human" and not os.environ.get("DISPLAY"):
            raise ConfigError("render_mode='human' opens sumo-gui and needs a display, but DISPLAY "
                              "is not set; use render_mode='rgb_array' or run under a desktop/Xvfb")
        for name, value, low in (("step_length", step_length, 0.05), ("sensor_range", sensor_range, 1.0),
                                 ("deadline_factor", deadline_factor, 1.0), ("deadline_slack", deadline_slack, 0.0),
                                 ("stranded_after", stranded_after, 0.0)):
            if isinstance(value, bool) or not isinstance(value, (int, float)) or value < low:
                raise ConfigError(f"{name}={value!r} must be a number of at least {low}")
        if (isinstance(occupancy_patch, bool) or not isinstance(occupancy_patch, (int, np.integer))
                or occupancy_patch < 0 or (occupancy_patch and occupancy_patch % 2 == 0)):
            raise ConfigError(f"occupancy_patch={occupancy_patch!r} must be 0 (off) or an odd number of cells, e.g. 9")
        if isinstance(patch_cell, bool) or not isinstance(patch_cell, (int, float)) or not patch_cell > 0:
            raise ConfigError(f"patch_cell={patch_cell!r} must be a positive number of metres")
        if isinstance(num_robots, bool) or not isinstance(num_robots, (int, np.integer)) or num_robots < 1:
            raise ConfigError(f"num_robots={num_robots!r} must be a whole number of at least 1")
        if not isinstance(lifelong, bool):
            raise ConfigError(f"lifelong={lifelong!r} must be true or false")
        if arrival_rate is not None and (isinstance(arrival_rate, bool) or not isinstance(arrival_rate, (int, float))
                                         or not arrival_rate > 0):
            raise ConfigError(f"arrival_rate={arrival_rate!r} must be a positive number of orders per hour")
        if max_time is not None and (isinstance(max_time, bool) or not isinstance(max_time, (int, float))
                                     or not max_time > 0):
            raise ConfigError(f"max_time={max_time!r} must be a positive number of seconds")
        self.lifelong = lifelong
        self.arrival_rate = float(arrival_rate if arrival_rate is not None
                                  else LIFELONG_RATE_PER_ROBOT * num_robots)
        self.render_mode = render_mode
        self.step_length = float(step_length)
        self.sensor_range = float(sensor_range)
        self.deadline_factor, self.deadline_slack = float(deadline_factor), float(deadline_slack)
        self.max_time_option = max_time
        self.stranded_after = float(stranded_after)  # the watchdog; 0 = off
        self.record_paths = record_paths
        self.collision_output = collision_output
        self.occupancy_patch, self.patch_cell = int(occupancy_patch), float(patch_cell)

        self.layout = load_layout(layout) if not hasattr(layout, "pickups") else layout
        self.floor = Floor(build_network(self.layout))
        blocked = self._blocked_edges(self.layout.obstacles)
        capacity = len(self.floor.named_starts) + len(self.floor.extra_starts(blocked))
        if num_robots > capacity:
            fix = ("add extra_starts to the layout" if self.layout.extra_start_spacing is None
                   else "lower extra_starts.spacing in the layout")
            raise ConfigError(f"num_robots={num_robots} but layout {self.layout.name!r} has only "
                              f"{capacity} start places; lower num_robots or {fix}")
        self.num_robots = int(num_robots)
        extra = [f"R{i:04d}" for i in range(len(self.floor.named_starts), self.num_robots)]
        self.possible_agents = [s.name for s in self.floor.named_starts][: self.num_robots] + extra
        self.agent_index = {a: i for i, a in enumerate(self.possible_agents)}
        self.agents = []
        self._rng = np.random.default_rng(seed)
        # Discrete actions come with PettingZoo's usual "action_mask"; the continuous variant
        # gets "route_mask" (which of north, east, south, west has an aisle) instead.
        mask_key, mask_size = (("action_mask", act.N_ACTIONS) if action_type == "discrete"
                               else ("route_mask", len(act.ROUTES)))
        self._mask_key = mask_key
        self._obs_space = spaces.Dict({
            "observation": spaces.Box(-np.inf, np.inf, shape=(OBS_SIZE + 2 * self.occupancy_patch ** 2,),
                                      dtype=np.float32),
            mask_key: spaces.Box(0, 1, shape=(mask_size,), dtype=np.int8),
        })
        self._act_space = act.discrete_space() if action_type == "discrete" else act.continuous_space()
        self._simulation = Simulation(self.floor, self.step_length, self.safety, render_mode, collision_output)
        self._renderer = None

    @property
    def _sumo(self):
        """The libsumo (or traci) module of the running simulation, None before reset."""
        return self._simulation.sumo

    # ------------------------------------------------------------------ spaces
    def observation_space(self, agent):
        return self._obs_space

    def action_space(self, agent):
        return self._act_space

    # ------------------------------------------------------------------ episode set-up
    def _blocked_edges(self, obstacles) -> set[int]:
        return {e for a in obstacles.values() for e in self.floor.aisle_edges(a)}

    def _random_obstacles(self, rng):
        """As many obstacles as the layout has, on random free aisles, keeping every
        station reachable from every other (fig. 12's generalisation test)."""
        fl, lay = self.floor, self.layout
        reserved = {s.edge for s in fl.stations.values()} | {s.edge for s in fl.named_starts}
        candidates = [a for a in lay.aisles() if not (set(fl.aisle_edges(a)) & reserved)]
        for _ in range(200):
            picks = rng.choice(len(candidates), size=len(lay.obstacles), replace=False)
            obstacles = {name: candidates[k] for name, k in zip(lay.obstacles, picks)}
            routes = Routes(fl, self._blocked_edges(obstacles))
            edges = [s.edge for s in fl.stations.values()] + [s.edge for s in fl.named_starts]
            if np.isfinite(routes.cost[:, edges]).all():
                return obstacles
        raise LayoutError(f"{lay.source}: could not place {len(lay.obstacles)} random obstacles "
                          "without cutting a station off; use fewer obstacles")

    def reset(self, seed=None, options=None):
        try:
            return self._reset(seed, options)
        except (TraCIException, FatalTraCIError) as exc:
            raise simulation_error("while starting an episode", exc) from exc

    def _reset(self, seed, options):
        if seed is not None:
            self._rng = np.random.default_rng(seed)
        rng = self._rng
        fl, lay = self.floor, self.layout
        self.obstacles = self._random_obstacles(rng) if self.obstacle_mode == "random" else dict(lay.obstacles)
        blocked = self._blocked_edges(self.obstacles)
        self.routes = Routes(fl, blocked)

        n = self.num_robots
        named = fl.named_starts[: min(n, len(fl.named_starts))]
        extra = fl.extra_starts(blocked)
        picks = rng.choice(len(extra), size=n - len(named), replace=False) if n > len(named) else []
        self.starts = named + [extra[k] for k in sorted(picks)]
        tasks = make_tasks(rng, n, list(lay.pickups), list(lay.dropoffs))
        start_edge = np.array([s.edge for s in self.starts])
        start_pos = np.array([s.pos for s in self.starts])
        k_index = {k: self.routes.station_index(k) for k in lay.pickups}
        cost = np.stack([self.routes.distance(k_index[t.pickup], start_edge, start_pos) for t in tasks], axis=1)
        assignment = allocate(np.where(np.isfinite(cost), cost, 1e9), self.allocator)

        self.robots: list[Robot] = []
        vmax = lay.robot.max_speed
        for i, name in enumerate(self.possible_agents):
            task = tasks[assignment[i]]
            k = fl.stations[task.pickup]
            d_km = self.routes.distance(self.routes.station_index(task.dropoff), np.array([k.edge]), np.array([k.end]))[0]
            task_distance = cost[i, assignment[i]] + d_km
            free_time = task_distance / vmax + lay.load_time + lay.unload_time
            self.robots.append(Robot(name, i, task.pickup, task.dropoff,
                                     deadline=float(self.deadline_factor * free_time + self.deadline_slack),
                                     task_distance=float(task_distance), leg_distance=float(d_km)))
        self.max_time = (float(self.max_time_option) if self.max_time_option is not None
                         else LIFELONG_TIME if self.lifelong else max(r.deadline for r in self.robots))
        # each robot's K and M as station indices, and its summed reward terms, as arrays
        self._stations_of = np.array([[self.routes.station_index(r.pickup), self.routes.station_index(r.dropoff)]
                                      for r in self.robots], dtype=np.int64).reshape(-1, 2)
        self._reward_sums = np.zeros((n, len(self._term_names())))
        self._deadlines = np.array([r.deadline for r in self.robots])
        self._task_start = np.zeros(n)  # when each robot took its task (lifelong: a new one on delivery)
        self._tasks = [{"task": k, "pickup": r.pickup, "dropoff": r.dropoff, "arrival": 0.0, "assigned": 0.0,
                        "robot": r.name, "picked_up": math.nan, "delivered": math.nan, "deadline": r.deadline}
                       for k, r in enumerate(self.robots)]
        for k, r in enumerate(self.robots):
            r.task_id = k
        self._queue: list[int] = []  # lifelong: orders that arrived and wait for a robot
        self._waiting = np.zeros(n)
        if self.lifelong:
            stream_rng = np.random.default_rng(int(rng.integers(0, 2**31 - 1)))
            self._stream = task_stream(stream_rng, self.arrival_rate, self.max_time, list(lay.pickups), list(lay.dropoffs))
        else:
            self._stream = []
        self._stream_next = 0
        self._leg_distances = np.array([r.leg_distance for r in self.robots])
        self._station_edge = np.array([fl.stations[name].edge for name in fl.station_names], dtype=np.int64)
        self._steps, self._idle, self._distance = np.zeros(n, dtype=np.int64), np.zeros(n), np.zeros(n)
        self._still_for, self._longest_still = np.zeros(n), np.zeros(n)  # the stranded-robot watchdog
        self._station_xy = np.array([fl.stations[name].xy for name in fl.station_names], dtype=float)

        self._simulation.start(int(rng.integers(0, 2**31 - 1)))
        self._simulation.add_vehicles(self.robots, self.starts, self.obstacles,
                                      lambda r, edge: self.routes.path(self._target_index(r), edge))
        self._sumo.simulationStep()
        sim = self._sumo
        expected = n + len(fl.obstacle_places(self.obstacles))
        if sim.vehicle.getIDCount() != expected:
            raise RuntimeError(f"SUMO inserted {sim.vehicle.getIDCount()} of {expected} vehicles; "
                               "start places overlap, check the layout's start places")
        self.t0 = sim.simulation.getTime()
        self.time = 0.0
        self.agents = list(self.possible_agents)
        self._state = empty_state(n)
        self._simulation.read_state(self._state, self.robots, np.arange(n))
        self._dock(np.arange(n))
        obs = self._observations(np.arange(n))
        self._remaining = self._remaining_steps(np.arange(n))
        infos = {a: {"phase": self.robots[i].phase, "pickup": self.robots[i].pickup,
                     "dropoff": self.robots[i].dropoff, "deadline": self.robots[i].deadline}
                 for i, a in enumerate(self.agents)}
        return obs, infos

    def _term_names(self):
        return list(rw.TERMS if self.reward_mode == "paper" else rw.SHAPED_TERMS)

    def _set_route(self, robot: Robot, edges: list[int]):
        self._simulation.set_route(robot, edges)

    def _target_index(self, robot: Robot) -> int:
        return int(self._stations_of[robot.index, 0 if robot.phase in (TO_PICKUP, LOADING) else 1])

    def _phases(self, idx) -> dict[str, np.ndarray]:
        """What the per-step computations need to know of robots `idx`, read once: whether
        each is loaded, dwelling at a station, being docked, done, and its target station."""
        robots = self.robots
        phase = [robots[i].phase for i in idx]
        loaded = np.array([p in (TO_DROPOFF, UNLOADING) for p in phase], dtype=bool)
        return {"loaded": loaded,
                "dwelling": np.array([p in (LOADING, UNLOADING, WAITING) for p in phase], dtype=bool),
                "docking": np.array([robots[i].docked_for != "" for i in idx], dtype=bool),
                "done": np.array([p in (DONE, WAITING) for p in phase], dtype=bool),
                "target": self._stations_of[idx, loaded.astype(np.int64)] if len(idx) else np.zeros(0, np.int64)}

    # ------------------------------------------------------------------ stepping
    def step(self, actions):
        try:
            return self._step(actions)
        except (TraCIException, FatalTraCIError) as exc:
            raise simulation_error(f"at t={self.time:.1f} s", exc) from exc

    def _step(self, actions):
        sim = self._sumo
        live = np.array([self.agent_index[a] for a in self.agents], dtype=np.int64)
        self._apply_actions(live, actions)
        sim.simulationStep()
        self.time = sim.simulation.getTime() - self.t0
        self._simulation.read_state(self._state, self.robots, live)
        st = self._state

        ended: dict[int, str] = {}
        freed: list[int] = []  # lifelong: robots that delivered this step
        events = np.zeros(len(self.robots))
        for c in sim.simulation.getCollisions():
            for me, other in ((c.collider, c.victim), (c.victim, c.collider)):
                i = self.agent_index.get(me)
                if i is not None and self.robots[i].phase != DONE and i not in ended:
                    ended[i] = "collision"
                    self.robots[i].collided_with = other.split("/")[0]
        for vid in sim.simulation.getStopStartingVehiclesIDList():
            i = self.agent_index.get(vid)
            if i is not None and i not in ended:
                r = self.robots[i]
                r.phase = LOADING if r.phase == TO_PICKUP else UNLOADING if r.phase == TO_DROPOFF else r.phase
        for vid in sim.simulation.getStopEndingVehiclesIDList():
            i = self.agent_index.get(vid)
            if i is None or i in ended:
                continue
            r = self.robots[i]
            if r.phase == LOADING:
                r.phase = TO_DROPOFF
                events[i] += rw.PICKUP_BONUS
                self._tasks[r.task_id]["picked_up"] = self.time
                self._set_route(r, self.routes.path(self._target_index(r), int(st["edge"][i])))
            elif r.phase == UNLOADING:
                events[i] += rw.DELIVERY_BONUS
                self._tasks[r.task_id]["delivered"] = self.time
                if self.lifelong:
                    r.deliveries += 1
                    if math.isnan(r.completion_time):
                        r.completion_time = self.time
                    freed.append(i)
                else:
                    ended[i] = "delivered"
        if self.lifelong:
            for i in ended:  # a robot that collided leaves; its order goes back to the queue
                r = self.robots[i]
                if r.phase != WAITING and math.isnan(self._tasks[r.task_id]["delivered"]):
                    self._queue.insert(0, r.task_id)
            self._dispatch(freed, ended)
        else:
            for i in live[self._deadlines[live] <= self.time]:
                if i not in ended:
                    ended[i] = "timeout"

        # book-keeping for everyone who acted this step
        view = self._phases(live)
        still = (st["speed"][live] < STATIONARY) & ~view["dwelling"]
        self._steps[live] += 1
        self._idle[live] += np.where(still, self.step_length, 0.0)
        if self.lifelong:
            self._waiting[live] += np.where(np.array([self.robots[i].phase == WAITING for i in live], dtype=bool),
                                            self.step_length, 0.0)
        # watchdog: how long each robot has stood still without interruption while holding a
        # task (not counting its dwell at a station): openTCS's "stranded vehicles"
        self._still_for[live] = np.where(still, self._still_for[live] + self.step_length, 0.0)
        self._longest_still[live] = np.maximum(self._longest_still[live], self._still_for[live])
        self._distance[live] = st["odometer"][live]
        if self.record_paths:
            for i in live:
                r = self.robots[i]
                r.path.append((self.time, st["x"][i], st["y"][i], r.phase))
        self._dock(live, view)

        for i, why in ended.items():
            r = self.robots[i]
            r.outcome = why
            if why == "delivered":
                r.completion_time = self.time
            else:
                events[i] += rw.FAILURE_PENALTY
        truncate = self.time >= self.max_time - 1e-9

        obs = self._observations(live)
        rewards, infos = self._rewards(live, ended, events)
        terminations = {self.robots[i].name: i in ended for i in live}
        truncations = {self.robots[i].name: bool(truncate and i not in ended) for i in live}
        for i in live:
            r = self.robots[i]
            if i in ended or truncate:
                if i not in ended:
                    r.outcome = "truncated"
                r.phase = DONE
                infos[r.name]["metrics"] = self.record(r)
                # unsubscribe first: libsumo fails on the next step if a removed vehicle
                # still has a subscription
                sim.vehicle.unsubscribe(r.name)
                sim.vehicle.remove(r.name)
        self.agents = [a for a in self.agents if not (terminations[a] or truncations[a])]
        return obs, rewards, terminations, truncations, infos

    def _apply_actions(self, live: np.ndarray, actions: dict):
        sim, fl, st = self._sumo, self.floor, self._state
        rb = self.layout.robot
        idx = np.array([i for i in live if self.robots[i].name in actions], dtype=np.int64)
        if len(idx) == 0:
            return
        raw = [actions[self.robots[i].name] for i in idx]
        route_ok = fl.out[st["edge"][idx]] >= 0
        if self.action_type == "discrete":
            speed_cmd, lane_cmd, route_cmd = act.decode(np.array(raw))
            v = st["speed"][idx]
            target = np.select([speed_cmd == 0, speed_cmd == 1, speed_cmd == 2],
                               [v + rb.accel * self.step_length, v, v - rb.decel * self.step_length],
                               v - 2 * rb.decel * self.step_length)
        else:
            frac, lane_cmd, route_cmd = act.decode_continuous(np.stack(raw), route_ok)
            v = st["speed"][idx]
            target = v + np.where(frac >= 0, frac * rb.accel, frac * rb.decel) * self.step_length
        target = np.clip(target, 0.0, np.minimum(rb.max_speed, fl.speed[st["edge"][idx]]))
        robots = self.robots
        view = self._phases(idx)
        docking, acting = view["docking"], ~view["dwelling"]
        # speed: every acting robot but those SUMO is docking (see _docking)
        set_speed = sim.vehicle.setSpeed
        for k in np.flatnonzero(acting & ~docking):
            set_speed(robots[idx[k]].name, float(target[k]))
        # lanes and routes only on an aisle, not while crossing a junction
        on_aisle = acting & ~st["internal"][idx]
        lane, lanes = st["lane"][idx], fl.lanes[st["edge"][idx]]
        left = on_aisle & ~docking & (lane_cmd == 1) & (lane < lanes - 1)
        right = on_aisle & ~docking & (lane_cmd == 2) & (lane > 0)
        for k in np.flatnonzero(left | right):
            sim.vehicle.changeLane(robots[idx[k]].name, int(lane[k] + (1 if left[k] else -1)), self.step_length)
        edge = st["edge"][idx]
        head = np.array([robots[i].route[0] for i in idx], dtype=np.int64)
        after = np.array([robots[i].route[1] if len(robots[i].route) > 1 else -1 for i in idx], dtype=np.int64)
        d = route_cmd.astype(np.int64)
        chosen_ok = route_ok[np.arange(len(idx)), d]
        turn = on_aisle & chosen_ok & (after >= 0) & (head == edge) & (after != fl.out[edge, d])
        moved_on = on_aisle & (head != edge)  # the robot is on the next aisle: re-plan from where it is
        for k in np.flatnonzero(turn | moved_on):
            r = robots[idx[k]]
            first = int(d[k]) if (turn[k] or chosen_ok[k]) else None
            self._set_route(r, self.routes.path(self._target_index(r), int(edge[k]), first_direction=first))

    def _docking(self, r: Robot, station: str):
        """Docking is automatic, as on a real AGV: from the moment its stop is set until it
        leaves the station, SUMO's own safe driving takes the robot into the station and
        queues it behind others there; its speed and lane actions are masked meanwhile.
        (Under speedMode 0 a commanded speed overrides the stop, so a learner would have to
        hit the stop position to the decimetre.)"""
        r.docked_for = station
        mode = 31 if station else self._simulation.speed_mode
        if self.safety == "none":
            self._sumo.vehicle.setSpeedMode(r.name, mode)
        if station:
            self._sumo.vehicle.setSpeed(r.name, -1)  # hand the speed back to SUMO

    def _dock(self, idx: np.ndarray, view: dict | None = None):
        """Set the SUMO stop at the station when a robot is on the station's aisle ahead of it
        with room to brake; it then keeps to the station lane (lane actions masked)."""
        st, fl, rb = self._state, self.floor, self.layout.robot
        view = self._phases(idx) if view is None else view
        # only robots driving to a station, on an aisle, and on their station's aisle or docked
        driving = ~view["dwelling"] & ~view["done"] & ~st["internal"][idx]
        near = (st["edge"][idx] == self._station_edge[view["target"]]) | view["docking"]
        for i in idx[driving & near]:
            r = self.robots[i]
            name = r.pickup if r.phase == TO_PICKUP else r.dropoff
            station = fl.stations[name]
            if r.docked_for == name or st["edge"][i] != station.edge:
                if r.docked_for and st["edge"][i] != station.edge:
                    self._docking(r, "")  # left the station's aisle (done, or overshot: try again)
                continue
            braking = st["speed"][i] ** 2 / (2 * rb.decel) + 0.5
            if st["pos"][i] + braking > station.end:
                continue
            dwell = self.layout.load_time if r.phase == TO_PICKUP else self.layout.unload_time
            if r.route[0] != station.edge or len(r.route) < 2:
                self._set_route(r, self.routes.path(self._target_index(r), station.edge))
            self._sumo.vehicle.setStop(r.name, name, duration=max(dwell, self.step_length * 0.5),
                                       flags=tc.STOP_CONTAINER_STOP)
            if st["lane"][i] != 0:
                self._sumo.vehicle.changeLane(r.name, 0, 1e6)
            self._docking(r, name)

    # ------------------------------------------------------------------ lifelong operation
    def _dispatch(self, freed: list[int], ended: dict):
        """Queue the orders that have arrived, give them to free robots with the allocator
        (robots that just delivered, and parked ones), and park the robots left without one."""
        while self._stream_next < len(self._stream) and self._stream[self._stream_next][0] <= self.time:
            at, task = self._stream[self._stream_next]
            self._queue.append(len(self._tasks))
            self._tasks.append({"task": len(self._tasks), "pickup": task.pickup, "dropoff": task.dropoff,
                                "arrival": at, "assigned": math.nan, "robot": "", "picked_up": math.nan,
                                "delivered": math.nan, "deadline": math.nan})
            self._stream_next += 1
        free = list(freed) + [i for i, r in enumerate(self.robots) if r.phase == WAITING and i not in ended]
        if free and self._queue:
            st = self._state
            k_index = [self.routes.station_index(self._tasks[t]["pickup"]) for t in self._queue]
            edges, pos = st["edge"][free], st["pos"][free]
            cost = np.stack([self.routes.distance(k, edges, pos) for k in k_index], axis=1)
            cost = np.where(np.isfinite(cost), cost, 1e9)
            # the older order first among equally near ones
            cost = cost + 1e-3 * np.arange(len(self._queue))[None, :]
            if len(free) <= len(self._queue):
                pick = allocate(cost, self.allocator)
                pairs = list(zip(free, pick))
            else:  # more robots than orders: each order to a robot
                pick = allocate(cost.T, self.allocator)
                pairs = [(free[p], t) for t, p in enumerate(pick)]
            taken = {t for _, t in pairs}
            for i, t in pairs:
                self._assign(self.robots[i], self._queue[t])
            self._queue = [q for t, q in enumerate(self._queue) if t not in taken]
        for i in freed:
            if self.robots[i].phase == UNLOADING:
                self._park(self.robots[i])

    def _assign(self, r: Robot, task_id: int):
        """Robot r takes order `task_id` now: new K and M, deadline and route; off the parking."""
        task, i, lay, sim = self._tasks[task_id], r.index, self.layout, self._sumo
        st = self._state
        r.task_id, r.pickup, r.dropoff, r.phase = task_id, task["pickup"], task["dropoff"], TO_PICKUP
        task["assigned"], task["robot"] = self.time, r.name
        k_idx, m_idx = self.routes.station_index(r.pickup), self.routes.station_index(r.dropoff)
        k = self.floor.stations[r.pickup]
        edge, pos = np.array([st["edge"][i]]), np.array([st["pos"][i]])
        d_k = float(self.routes.distance(k_idx, edge, pos)[0])
        d_km = float(self.routes.distance(m_idx, np.array([k.edge]), np.array([k.end]))[0])
        free_time = (d_k + d_km) / lay.robot.max_speed + lay.load_time + lay.unload_time
        r.deadline = task["deadline"] = float(self.time + self.deadline_factor * free_time + self.deadline_slack)
        r.task_distance, r.leg_distance = d_k + d_km, d_km
        self._stations_of[i] = [k_idx, m_idx]
        self._deadlines[i], self._task_start[i], self._leg_distances[i] = r.deadline, self.time, d_km
        if r.docked_for:
            self._docking(r, "")
        if sim.vehicle.isStopped(r.name):
            sim.vehicle.resume(r.name)
        elif sim.vehicle.getStops(r.name):
            sim.vehicle.replaceStop(r.name, 0, "")  # the parking place not reached yet
        self._set_route(r, self.routes.path(k_idx, int(st["edge"][i])))
        # the shaped reward's potential starts from the new task (no penalty for taking it)
        self._remaining[i] = self._remaining_steps(np.array([i]))[i]

    def _park(self, r: Robot):
        """No order waits: the robot pulls off beside the aisle just past the station it
        served (a SUMO parking stop leaves the lane free) until the allocator calls it."""
        st, i = self._state, r.index
        if r.docked_for:
            self._docking(r, "")
        edge = int(st["edge"][i])
        pos = min(float(st["pos"][i]) + 0.5, float(self.floor.length[edge]) - 0.1)
        self._sumo.vehicle.setStop(r.name, self.floor.edge_ids[edge], pos=pos, laneIndex=int(st["lane"][i]),
                                   duration=1e7, flags=tc.STOP_PARKING)
        r.phase = WAITING
        self._remaining[i] = 0.0

    def fleet_state(self) -> dict:
        """What a fleet manager knows of every robot (indexed like possible_agents), for
        centralised controllers such as the reservation planner: where each robot is on the
        aisle graph (edge, pos, lane, internal: crossing the junction before `edge`), its
        speed, task phase, stations and order; `parked` is off the lane."""
        st = self._state
        return {"time": self.time, "edge": st["edge"].copy(), "pos": st["pos"].copy(), "lane": st["lane"].copy(),
                "internal": st["internal"].copy(), "speed": st["speed"].copy(),
                "phase": [r.phase for r in self.robots], "pickup": [r.pickup for r in self.robots],
                "dropoff": [r.dropoff for r in self.robots], "task": [r.task_id for r in self.robots],
                "deadline": self._deadlines.copy(), "blocked": frozenset(self.routes.blocked),
                "parked": [r.phase == WAITING for r in self.robots]}

    def task_records(self) -> list[dict]:
        """Every order of the episode: arrival, assignment, pick-up and delivery times (s)."""
        return [dict(t) for t in self._tasks]

    # ------------------------------------------------------------------ observations
    def _geometry(self, idx):
        st, rb = self._state, self.layout.robot
        head = headings(st["angle"][idx])
        front = np.stack([st["x"][idx], st["y"][idx]], axis=1)
        centre = front - head * rb.length / 2
        vel = head * st["speed"][idx][:, None]
        return head, front, centre, vel

    def _neighbours(self, idx):
        """Quadrant features of robots `idx` (every robot still on the floor) against each
        other and against the obstacles."""
        head, front, centre, vel = self._geometry(idx)
        rob = nearest_per_quadrant(centre, head, vel, centre, vel, head, self.sensor_range, same_set=True)
        obs_xy = self._obstacle_xy()
        obs = nearest_per_quadrant(centre, head, vel, obs_xy, np.zeros_like(obs_xy), None,
                                   self.sensor_range, same_set=False)
        return head, front, centre, vel, rob, obs

    def _obstacle_xy(self):
        if getattr(self, "_obstacle_cache", None) is None or self._obstacle_cache[0] is not self.obstacles:
            fl = self.floor
            pts = [fl.lane_point(e, lane, pos - 0.5) for _, e, lane, pos in fl.obstacle_places(self.obstacles)]
            self._obstacle_cache = (self.obstacles, np.array(pts).reshape(-1, 2))
        return self._obstacle_cache[1]

    def _observations(self, idx):
        fl, st, rb = self.floor, self._state, self.layout.robot
        if len(idx) == 0:
            return {}
        head, front, centre, _, (rd, rbear, rcl, rhd), (od, obear, ocl, _) = self._neighbours(idx)
        self._last_nearest = (rd.min(axis=1), od.min(axis=1))
        rng_ = self.sensor_range
        norm_d = lambda d: np.where(np.isfinite(d), d / rng_, FAR)
        robot_f = np.stack([norm_d(rd), rbear / np.pi, np.clip(rcl / rb.max_speed, -FAR, FAR), rhd / np.pi], axis=2)
        obst_f = np.stack([norm_d(od), obear / np.pi, np.clip(ocl / rb.max_speed, -FAR, FAR)], axis=2)

        view = self._phases(idx)
        targets = view["target"]
        txy = self._station_xy[targets]
        tx, ty = to_frame(txy - front, head)
        tdist = np.hypot(tx, ty)
        self._last_target_distance = tdist
        edge, pos = st["edge"][idx], st["pos"][idx]
        through = np.empty((len(idx), 4))
        direct = np.empty(len(idx))
        for s in np.unique(targets):
            sel = targets == s
            through[sel] = self.routes.via_directions(s, edge[sel], pos[sel])
            direct[sel] = self.routes.distance(s, edge[sel], pos[sel])
        scale = fl.scale
        norm_route = lambda d: np.where(np.isfinite(d), np.clip(d / scale, 0, FAR), FAR)
        # how much longer the way through each aisle is than the shortest, in aisle lengths:
        # 0 for the best turn(s), 2 for turning back one aisle; FAR if no way through
        with np.errstate(invalid="ignore"):
            detour = np.where(np.isfinite(through), np.clip((through - direct[:, None]) / self.layout.spacing, 0, FAR), FAR)
        loaded, dwelling, docking = (view[k].astype(float) for k in ("loaded", "dwelling", "docking"))
        lanes = fl.lanes[edge]
        deadline = self._deadlines[idx]
        own = np.stack([
            head[:, 0], head[:, 1], st["speed"][idx] / rb.max_speed,
            np.clip(st["accel"][idx] / rb.accel, -FAR * 2, FAR * 2),
            np.where(lanes > 1, st["lane"][idx] / np.maximum(lanes - 1, 1), 0.0),
            loaded, docking, dwelling,
            np.clip((fl.length[edge] - pos) / self.layout.spacing, 0, FAR),
            np.clip((deadline - self.time) / (deadline - self._task_start[idx]), -1, 1),
        ], axis=1)
        # who else is heading for the junction ahead, from another aisle (or is on it)
        internal = st["internal"][idx]
        j_dist = np.where(internal, 0.0, fl.length[edge] - pos)
        approach = np.where(internal, -1 - idx, edge)
        eta = np.minimum(j_dist / np.maximum(st["speed"][idx], 0.1), 600.0)
        gap, foe_d, side = junction_foes(np.where(internal, fl.from_node[edge], fl.to_node[edge]), approach,
                                         fl.direction[edge], eta, j_dist)
        sp = self.layout.spacing
        junction = np.stack([np.clip(j_dist / sp, 0, FAR),
                             np.where(np.isfinite(gap), np.clip(gap / 10.0, -FAR, FAR), FAR),
                             np.where(np.isfinite(foe_d), np.clip(foe_d / sp, 0, FAR), FAR), side], axis=1)
        vec = np.concatenate([
            robot_f.reshape(len(idx), -1), obst_f.reshape(len(idx), -1),
            np.stack([np.where(tdist > 0, tx / np.maximum(tdist, 1e-9), 1.0),
                      np.where(tdist > 0, ty / np.maximum(tdist, 1e-9), 0.0),
                      np.clip(tdist / scale, 0, FAR)], axis=1),
            detour, norm_route(direct)[:, None], own, junction,
        ], axis=1).astype(np.float32)
        if self.occupancy_patch:
            # the local occupancy grid (robots, obstacles), flattened after the features
            p, c = self.occupancy_patch, self.patch_cell
            grids = [occupancy_grid(centre, head, centre, p, c, same_set=True),
                     occupancy_grid(centre, head, self._obstacle_xy(), p, c, same_set=False)]
            vec = np.concatenate([vec, np.stack(grids, axis=1).reshape(len(idx), -1)], axis=1)

        lane = st["lane"][idx]
        changeable = (~st["internal"][idx]) & (docking == 0) & (dwelling == 0)
        route_ok = fl.out[edge] >= 0
        if self.action_type == "discrete":
            mask = act.masks(changeable & (lane < lanes - 1), changeable & (lane > 0), route_ok,
                             speed_free=(docking == 0) & (dwelling == 0))
        else:
            mask = route_ok.astype(np.int8)
        return {self.robots[i].name: {"observation": vec[k], self._mask_key: mask[k]} for k, i in enumerate(idx)}

    # ------------------------------------------------------------------ rewards
    def _remaining_steps(self, idx):
        """Network distance each robot still has to drive (to K, then K -> M), in steps at
        full speed: the potential of the shaped reward (see rewards.py)."""
        st, routes = self._state, self.routes
        remaining = np.zeros(len(self.robots))
        view = self._phases(idx)
        keep = ~view["done"]
        idx, targets, to_load = idx[keep], view["target"][keep], ~view["loaded"][keep]
        if len(idx) == 0:
            return remaining
        for s in np.unique(targets):
            sel = idx[targets == s]
            remaining[sel] = routes.distance(s, st["edge"][sel], st["pos"][sel])
        # robots still to load have the K -> M leg ahead as well
        remaining[idx[to_load]] += self._leg_distances[idx[to_load]]
        return np.minimum(remaining, 1e6) / (self.layout.robot.max_speed * self.step_length)

    def _rewards(self, idx, ended, events):
        st = self._state
        d_robot, d_obst = self._last_nearest
        if self.reward_mode == "paper":
            terms = rw.paper_terms(d_robot, self._last_target_distance, d_obst, st["speed"][idx], st["accel"][idx])
        else:
            after = self._remaining_steps(idx)
            # a failed task keeps the distance it had (no progress is paid for ending it)
            failed = np.array([ended.get(i) in ("collision", "timeout") for i in idx], dtype=bool)
            after_idx = np.where(failed, self._remaining[idx], after[idx])
            terms = rw.shaped_terms(self._remaining[idx], after_idx, events[idx], d_robot, d_obst)
            self._remaining[idx] = after_idx
        names = list(terms)
        matrix = np.stack([np.broadcast_to(np.asarray(terms[t], dtype=float), (len(idx),)) for t in names], axis=1)
        self._reward_sums[idx] += matrix
        total = matrix.sum(axis=1).tolist()
        rows = matrix.tolist()
        robots = self.robots
        rewards = {robots[i].name: total[k] for k, i in enumerate(idx)}
        infos = {robots[i].name: {"reward_terms": dict(zip(names, rows[k])), "phase": robots[i].phase}
                 for k, i in enumerate(idx)}
        return rewards, infos

    # ------------------------------------------------------------------ records
    def record(self, r: Robot) -> dict:
        """The episode record of one robot: its task, outcome and summed reward terms."""
        rec = {
            "robot": r.name, "pickup": r.pickup, "dropoff": r.dropoff,
            "outcome": r.outcome, "success": r.outcome == "delivered",
            "collision": r.outcome == "collision", "collided_with": r.collided_with,
            "timed_out": r.outcome == "timeout",
            "completion_time": r.completion_time, "idle_time": float(self._idle[r.index]),
            "distance": float(self._distance[r.index]),
            "task_distance": r.task_distance, "deadline": r.deadline, "steps": int(self._steps[r.index]),
            "longest_standstill": float(self._longest_still[r.index]),
            "stranded": bool(self.stranded_after > 0 and self._longest_still[r.index] >= self.stranded_after),
        }
        if self.lifelong:
            rec.update(deliveries=r.deliveries, waiting_time=float(self._waiting[r.index]))
        sums = self._reward_sums[r.index].tolist()
        rec.update({f"reward_{k}": v for k, v in zip(self._term_names(), sums)})
        rec["reward_total"] = sum(sums)
        return rec

    def episode_records(self) -> list[dict]:
        return [self.record(r) for r in self.robots]

    def paths(self) -> dict[str, list]:
        return {r.name: r.path for r in self.robots}

    # ------------------------------------------------------------------ rendering and closing
    def render(self):
        if self.render_mode is None:
            return None
        if self.render_mode == "human":
            return None  # sumo-gui draws itself
        from sumo_env.render import draw_frame
        live = np.array([i for i, r in enumerate(self.robots) if r.phase != DONE], dtype=np.int64)
        st = self._state
        return draw_frame(self.floor, self.obstacles, st["x"][live], st["y"][live],
                          [self.robots[i].phase for i in live], title=f"t = {self.time:.0f} s")

    def close(self):
        self._simulation.close()
