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
``max_time`` (3600 s by default). With ``demand="saturated"`` an order is always waiting: a
robot that delivers gets a new random one that moment, so deliveries an hour measure what the
floor and its controller can carry, not what the stream asks for. Deadlines then only mark a task late; ``task_records()``
lists every order with its arrival, assignment, pick-up and delivery times.

With ``release_limit=N`` (one task per robot) at most N robots bound for each pick-up set off
at once; the others wait parked where they start and set off in the order their orders are
due (sumo_env/release.py).
"""
from __future__ import annotations

import os

import numpy as np
from gymnasium import spaces
from libsumo import FatalTraCIError, TraCIException
from traci.exceptions import FatalTraCIError as TraciFatalError
from traci.exceptions import TraCIException as TraciException
from pettingzoo import ParallelEnv

from networks.build import build_network
from networks.layout import LayoutError, load_layout
from sumo_env import actions as act
from sumo_env.admission import Admission
from sumo_env.control import apply_actions
from sumo_env.fleet import DONE, Fleet, Robot, free_time
from sumo_env.floor import Floor, Routes
from sumo_env.gui import PhaseColours
from sumo_env.observation import (EXIT_ROOM_FEATURES, EXIT_TRAFFIC_FEATURES, FLEET_DENSITY_FEATURES, JUNCTION_TIE_FEATURES,
                                  JUNCTION_WINDOW_FEATURES, LANE_AHEAD_FEATURES, LEG_AHEAD_FEATURES, OBS_FEATURES, OBS_SIZE, Observer)
from sumo_env.records import Records
from sumo_env.release import Release
from sumo_env.rewards import FAILURE_PENALTY, RewardLedger
from sumo_env.simulation import BACKENDS, Simulation, SimulationError, empty_state, simulation_error
from sumo_env.station_entry import StationEntries
from sumo_env.station_lanes import StationLanes
from sumo_env.tasks import ALLOCATORS
from sumo_env.zones import ZONE_FEATURES, Zones

__all__ = ["AGVFleetEnv", "ConfigError", "SimulationError", "OBS_FEATURES", "OBS_SIZE"]

SUMO_ERRORS = (TraCIException, FatalTraCIError, TraciException, TraciFatalError)  # libsumo's and TraCI's
SAFETY = ("none", "shield", "sumo")  # sumo: SUMO's own right of way, no zones (for comparison)
ZONE_ORDERS = ("arrival", "slack")  # the shield's queue at a junction (sumo_env/zones.py)
# The shield's rules when none is given: least slack first at the junctions, the stations'
# lanes kept for docking, robots leaving a station first and room counted on the lane a
# robot enters, the best of them on validation seeds (README, "Exit first", "Room by lane");
# station entries as zones stay off (they cost success there), and so for now do ways kept
# off the stations a robot is not bound for (keep_off_stations, floor.Routes: measured, not yet
# rerun through every report) and pick-ups reached by their entry (arrive_by_entry, the same).
# Without the shield there is no rule to keep (SHIELD_OFF), and a policy saved before a rule
# existed was trained without it (agents/training/checkpoint.py reads its missing keys so).
SHIELD_DEFAULTS = {"zone_order": "slack", "station_lanes": True, "exit_first": True, "station_entry": False,
                   "lane_room": True, "keep_off_stations": False, "arrive_by_entry": False}
SHIELD_OFF = {"zone_order": "arrival", "station_lanes": False, "exit_first": False, "station_entry": False,
              "lane_room": False, "keep_off_stations": False, "arrive_by_entry": False}


def shield_rules_text(rules: dict) -> str:
    """The shield's rules (a dict with SHIELD_DEFAULTS' keys) in words, each after a comma."""
    text = ", least slack first at junctions" if rules["zone_order"] == "slack" else ", first come first served"
    text += ", station lanes kept for docking" if rules["station_lanes"] else ""
    text += ", robots leaving a station first" if rules["exit_first"] else ""
    text += ", room on the lane entered" if rules["lane_room"] else ""
    text += ", ways kept off other stations' junctions" if rules["keep_off_stations"] else ""
    text += ", pick-ups reached by their entry" if rules["arrive_by_entry"] else ""
    return text + (", station entries as zones" if rules["station_entry"] else "")
REWARDS = ("paper", "shaped")
ACTION_TYPES = ("discrete", "continuous")
OBSTACLE_MODES = ("fixed", "random")
RENDER_MODES = ("rgb_array", "human")
LIFELONG_TIME = 3600.0       # s, the default length of a lifelong episode
LIFELONG_RATE_PER_ROBOT = 6.0  # orders per robot per hour when arrival_rate is not given
DEMANDS = ("stream", "saturated")  # lifelong orders: a Poisson stream, or one waiting for every free robot


class ConfigError(ValueError):
    """A wrong environment option; the message names the option and the fix."""


def _choice(name, value, allowed):
    if value not in allowed:
        raise ConfigError(f"{name}={value!r} is unknown; use one of {', '.join(map(repr, allowed))}")
    return value


class AGVFleetEnv(ParallelEnv):
    """The PettingZoo face of the fleet. Each episode composes one Simulation (SUMO), one
    Fleet (tasks, docking, dispatch), the Observer, a RewardLedger and Records; the shared
    per-step state is the dict of arrays `_state` that Simulation.read_state fills."""
    metadata = {"name": "agv_fleet_v0", "render_modes": list(RENDER_MODES), "is_parallelizable": True}

    def __init__(self, layout="paper", num_robots=4, seed=None, safety="none", reward="paper",
                 action_type="discrete", allocator="optimal", obstacles="fixed", step_length=1.0,
                 sensor_range=10.0, deadline_factor=2.0, deadline_slack=60.0, max_time=None,
                 record_paths=False, collision_output=None, render_mode=None,
                 occupancy_patch=0, patch_cell=1.0, stranded_after=60.0, lifelong=False, arrival_rate=None,
                 backend="auto", demand="stream", route_actions="compass",
                 junction_windows=False, collision_penalty=FAILURE_PENALTY, station_admission=0,
                 near_robot_weight=1.0, exit_traffic=False, leg_ahead=False, lane_ahead=False, exit_room=False,
                 junction_tie=False, fleet_density=False, zone_order=None,
                 station_lanes=None, exit_first=None, station_entry=None, lane_room=None,
                 keep_off_stations=None, arrive_by_entry=None, release_limit=0):
        self.safety = _choice("safety", safety, SAFETY)
        self.reward_mode = _choice("reward", reward, REWARDS)
        self.action_type = _choice("action_type", action_type, ACTION_TYPES)
        self.allocator = _choice("allocator", allocator, ALLOCATORS)
        self.obstacle_mode = _choice("obstacles", obstacles, OBSTACLE_MODES)
        self.backend = _choice("backend", backend, BACKENDS)
        self.route_actions = _choice("route_actions", route_actions, act.ROUTE_ACTIONS)
        # the observation's optional features, each on or off
        flags = {"junction_windows": junction_windows, "exit_traffic": exit_traffic, "leg_ahead": leg_ahead,
                 "lane_ahead": lane_ahead, "exit_room": exit_room, "junction_tie": junction_tie,
                 "fleet_density": fleet_density}
        for name, value in flags.items():
            if not isinstance(value, bool):
                raise ConfigError(f"{name}={value!r} must be true or false")
        if junction_tie and not junction_windows:
            raise ConfigError("junction_tie=true reads the junction's windows (who still holds it for the robot): "
                              "set junction_windows=true too")
        self.junction_windows, self.exit_traffic, self.leg_ahead = junction_windows, exit_traffic, leg_ahead
        self.lane_ahead, self.exit_room = lane_ahead, exit_room
        self.junction_tie, self.fleet_density = junction_tie, fleet_density
        if (isinstance(station_admission, bool) or not isinstance(station_admission, (int, np.integer))
                or station_admission < 0):
            raise ConfigError(f"station_admission={station_admission!r} must be a whole number of robots "
                              "(at most that many bound for a station near it), or 0 for none")
        if station_admission and self.safety != "shield":
            raise ConfigError(f"station_admission={station_admission!r} is a rule of the shield; "
                              "use safety='shield' or drop station_admission")
        self.station_admission = int(station_admission)
        # a rule not given (None) is the shield's default under the shield, and off without it
        rules = SHIELD_DEFAULTS if self.safety == "shield" else SHIELD_OFF
        zone_order = rules["zone_order"] if zone_order is None else zone_order
        station_lanes = rules["station_lanes"] if station_lanes is None else station_lanes
        exit_first = rules["exit_first"] if exit_first is None else exit_first
        station_entry = rules["station_entry"] if station_entry is None else station_entry
        lane_room = rules["lane_room"] if lane_room is None else lane_room
        keep_off_stations = rules["keep_off_stations"] if keep_off_stations is None else keep_off_stations
        arrive_by_entry = rules["arrive_by_entry"] if arrive_by_entry is None else arrive_by_entry
        self.station_lanes = self._shield_rule("station_lanes", station_lanes,
                                               "it keeps robots out of the stations' lane")
        self.exit_first = self._shield_rule("exit_first", exit_first,
                                            "robots leaving a station go first at its junctions")
        self.station_entry = self._shield_rule("station_entry", station_entry,
                                               "a robot docks only when it holds the station's entry")
        self.lane_room = self._shield_rule("lane_room", lane_room,
                                           "a junction is granted on room in the lane a robot enters")
        self.keep_off_stations = self._shield_rule("keep_off_stations", keep_off_stations,
                                                   "robots' ways keep off the junctions of stations they are "
                                                   "not bound for")
        self.arrive_by_entry = self._shield_rule("arrive_by_entry", arrive_by_entry,
                                                 "robots bound for a pick-up keep off its exit junction")
        self.zone_order = _choice("zone_order", zone_order, ZONE_ORDERS)
        if self.zone_order != "arrival" and self.safety != "shield":
            raise ConfigError(f"zone_order={zone_order!r} is a rule of the shield; "
                              "use safety='shield' or zone_order='arrival'")
        if isinstance(collision_penalty, bool) or not isinstance(collision_penalty, (int, float)) or collision_penalty > 0:
            raise ConfigError(f"collision_penalty={collision_penalty!r} must be a number of at most 0 "
                              f"(the shaped reward's event for a collision; default {FAILURE_PENALTY})")
        if reward == "paper" and collision_penalty != FAILURE_PENALTY:
            raise ConfigError(f"collision_penalty={collision_penalty!r} is a term of the shaped reward; "
                              "use reward='shaped' or drop collision_penalty")
        self.collision_penalty = float(collision_penalty)
        if (isinstance(near_robot_weight, bool) or not isinstance(near_robot_weight, (int, float))
                or not near_robot_weight >= 0):
            raise ConfigError(f"near_robot_weight={near_robot_weight!r} must be a number of at least 0 (the shaped "
                              "reward's weight on its near-robot penalty; 1 as the paper, 0 off)")
        if reward == "paper" and near_robot_weight != 1.0:
            raise ConfigError(f"near_robot_weight={near_robot_weight!r} weighs a term of the shaped reward; "
                              "use reward='shaped' or drop near_robot_weight")
        self.near_robot_weight = float(near_robot_weight)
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
        self.demand = _choice("demand", demand, DEMANDS)
        if demand == "saturated" and not lifelong:
            raise ConfigError("demand='saturated' is a lifelong setting; add lifelong=True or use demand='stream'")
        if demand == "saturated" and arrival_rate is not None:
            raise ConfigError(f"arrival_rate={arrival_rate!r} has no meaning with demand='saturated' (an order "
                              "always waits); drop arrival_rate or use demand='stream'")
        if (isinstance(release_limit, bool) or not isinstance(release_limit, (int, np.integer))
                or release_limit < 0):
            raise ConfigError(f"release_limit={release_limit!r} must be a whole number of robots (at most that "
                              "many bound for each pick-up set off at once), or 0 for all at once")
        if release_limit and lifelong:
            raise ConfigError(f"release_limit={release_limit!r} holds back robots with one task each; "
                              "drop it for a lifelong shift, or drop lifelong")
        self.release_limit = int(release_limit)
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
        # under the shield a robot also sees its claim on the junction ahead (zones.py)
        self.zone_features = ZONE_FEATURES if self.safety == "shield" else ()
        self._observer = Observer(self.floor, self.layout, self.sensor_range, self.occupancy_patch,
                                  self.patch_cell, action_type, mask_key, self.route_actions, junction_windows,
                                  exit_traffic, leg_ahead, lane_ahead, exit_room,
                                  self.step_length, junction_tie, fleet_density)
        # the observation vector's named features, in order (the occupancy patch, if any, follows)
        self.feature_names = (tuple(OBS_FEATURES) + (JUNCTION_WINDOW_FEATURES if junction_windows else ())
                              + self.zone_features + (EXIT_TRAFFIC_FEATURES if exit_traffic else ())
                              + (LEG_AHEAD_FEATURES if leg_ahead else ()) + (LANE_AHEAD_FEATURES if lane_ahead else ())
                              + (EXIT_ROOM_FEATURES if exit_room else ())
                              + (JUNCTION_TIE_FEATURES if junction_tie else ())
                              + (FLEET_DENSITY_FEATURES if fleet_density else ()))
        self._obs_space = spaces.Dict({
            "observation": spaces.Box(-np.inf, np.inf, shape=(len(self.feature_names) + 2 * self.occupancy_patch ** 2,),
                                      dtype=np.float32),
            mask_key: spaces.Box(0, 1, shape=(mask_size,), dtype=np.int8),
        })
        self._act_space = act.discrete_space() if action_type == "discrete" else act.continuous_space()
        self._simulation = Simulation(self.floor, self.step_length, self.safety, render_mode, collision_output,
                                      self.backend)
        self._renderer = None
        self.fleet = None
        self._zones = None
        self._lanes_kept = None   # station_lanes.StationLanes: who is kept out of the station lane, who let in
        self._colours = None

    # ------------------------------------------------------------------ spaces
    def observation_space(self, agent):
        return self._obs_space

    def action_space(self, agent):
        return self._act_space

    def _shield_rule(self, name: str, value, what: str) -> bool:
        """A true-or-false option that is a rule of the shield, checked in one line."""
        if not isinstance(value, bool):
            raise ConfigError(f"{name}={value!r} must be true or false")
        if value and self.safety != "shield":
            raise ConfigError(f"{name}=True is a rule of the shield ({what}); use safety='shield' or drop {name}")
        return value

    # ------------------------------------------------------------------ what other code reads
    @property
    def robots(self) -> list[Robot]:
        return self.fleet.robots

    @property
    def _sumo(self):
        """The libsumo (or traci) module of the running simulation, None before reset."""
        return self._simulation.sumo

    def fleet_state(self) -> dict:
        """What a fleet manager knows of every robot; see Fleet.fleet_state."""
        return self.fleet.fleet_state(self._state, self.time)

    def free_times(self) -> np.ndarray:
        """Per robot, its current task driven alone at full speed plus both dwells (s), the
        time its deadline is reckoned from; their maximum after reset is the free-flow bound
        on the fleet's completion (Table 3)."""
        return np.array([free_time(self.layout, r.task_distance) for r in self.robots])

    def task_records(self) -> list[dict]:
        """Every order of the episode: arrival, assignment, pick-up and delivery times (s)."""
        return self.fleet.task_records()

    def record(self, r: Robot) -> dict:
        """The episode record of one robot: its task, outcome and summed reward terms (and
        under the shield its waits for junctions and the grants it had; with release_limit when
        it set off)."""
        rec = self._records.record(r, self._ledger)
        if self._zones is not None:
            rec.update(self._zones.record(r.index))
        if self.fleet.release is not None:   # release_limit: when it set off (NaN: never)
            rec["set_off_time"] = float(self.fleet.release.set_off[r.index])
        return rec

    def episode_records(self) -> list[dict]:
        return [self.record(r) for r in self.robots]

    def junction_records(self) -> list[dict]:
        """Under safety="shield": per junction, its grants, the time it was held (and its
        share of the episode so far), the robot-seconds spent waiting for it and the longest
        wait (Zones.junction_records); empty under the other safety modes."""
        return self._zones.junction_records(self.time) if self._zones is not None else []

    def paths(self) -> dict[str, list]:
        return {r.name: r.path for r in self.robots}

    # ------------------------------------------------------------------ episode set-up
    def _blocked_edges(self, obstacles) -> set[int]:
        return {e for a in obstacles.values() for e in self.floor.aisle_edges(a)}

    def _random_obstacles(self, rng):
        """As many obstacles as the layout has, on random free aisles, keeping every
        station reachable from every other (fig. 12's generalisation test)."""
        fl, lay = self.floor, self.layout
        reserved = {s.edge for s in fl.stations.values()} | {s.edge for s in fl.named_starts}
        candidates = [a for a in fl.aisles() if not (set(fl.aisle_edges(a)) & reserved)]
        for _ in range(200):
            picks = rng.choice(len(candidates), size=len(lay.obstacles), replace=False)
            obstacles = {name: candidates[k] for name, k in zip(lay.obstacles, picks)}
            routes = Routes(fl, self._blocked_edges(obstacles))   # for its distances only
            edges = [s.edge for s in fl.stations.values()] + [s.edge for s in fl.named_starts]
            if np.isfinite(routes.cost[:, edges]).all():
                return obstacles
        raise LayoutError(f"{lay.source}: could not place {len(lay.obstacles)} random obstacles "
                          "without cutting a station off; use fewer obstacles")


    def reset(self, seed=None, options=None):
        try:
            return self._reset(seed, options)
        except SUMO_ERRORS as exc:
            raise simulation_error("while starting an episode", exc) from exc

    def _reset(self, seed, options):
        if seed is not None:
            self._rng = np.random.default_rng(seed)
        rng = self._rng
        fl, lay = self.floor, self.layout
        self.obstacles = self._random_obstacles(rng) if self.obstacle_mode == "random" else dict(lay.obstacles)
        blocked = self._blocked_edges(self.obstacles)
        self.routes = Routes(fl, blocked, self.keep_off_stations, self.arrive_by_entry)

        n = self.num_robots
        named = fl.named_starts[: min(n, len(fl.named_starts))]
        extra = fl.extra_starts(blocked)
        picks = rng.choice(len(extra), size=n - len(named), replace=False) if n > len(named) else []
        self.starts = named + [extra[k] for k in sorted(picks)]
        fleet = self.fleet = Fleet(rng, fl, lay, self.routes, self._simulation, self.possible_agents, self.starts,
                                   self.allocator, self.deadline_factor, self.deadline_slack, self.lifelong)
        self.max_time = (float(self.max_time_option) if self.max_time_option is not None
                         else LIFELONG_TIME if self.lifelong else max(r.deadline for r in fleet.robots))
        if self.lifelong:
            fleet.open_stream(rng, self.arrival_rate, self.max_time, saturated=self.demand == "saturated")
        self._ledger = RewardLedger(self.reward_mode, n, self.step_length, lay.robot.max_speed,
                                    self.collision_penalty, self.near_robot_weight)
        self._records = Records(n, self.step_length, self.lifelong, self.stranded_after, self.record_paths)
        self._lanes_kept = StationLanes(fl, fleet.station_edge, n, self.station_lanes)
        admission = Admission(self.routes, n, self.station_admission) if self.station_admission else None
        entries = (StationEntries(fl, fleet.station_edge, lay.robot, self.step_length, n)
                   if self.station_entry else None)
        self._zones = (Zones(fl, lay.robot, self.step_length, n, self.stranded_after, admission, self.zone_order,
                             self.exit_first, entries, self.lane_room) if self.safety == "shield" else None)
        self._colours = PhaseColours() if self.render_mode == "human" else None

        simulation = self._simulation
        simulation.start(int(rng.integers(0, 2**31 - 1)))
        simulation.add_vehicles(fleet.robots, self.starts, self.obstacles, fleet.first_path)
        sim = simulation.sumo
        sim.simulationStep()
        expected = n + len(fl.obstacle_places(self.obstacles))
        if sim.vehicle.getIDCount() != expected:
            raise RuntimeError(f"SUMO inserted {sim.vehicle.getIDCount()} of {expected} vehicles; "
                               "start places overlap, check the layout's start places")
        self.t0 = sim.simulation.getTime()
        self.time = 0.0
        self.agents = list(self.possible_agents)
        everyone = np.arange(n)
        self._state = empty_state(n)
        simulation.read_state(self._state, fleet.robots, everyone)
        if self.release_limit:
            fleet.release = Release(fleet, self.release_limit)
            fleet.release.start(self._state)
        fleet.dock(self._state, everyone, allowed=entries.allowed if entries is not None else None)
        obs = self._observer.observe(self._state, fleet, self.obstacles, self.time, everyone,
                                     self._kept_out(everyone), self._zones)
        self._ledger.remaining = self._ledger.remaining_steps(fleet, self._state, everyone)
        infos = {a: {"phase": r.phase, "pickup": r.pickup, "dropoff": r.dropoff, "deadline": r.deadline}
                 for a, r in zip(self.agents, fleet.robots)}
        return obs, infos

    # ------------------------------------------------------------------ stepping
    def step(self, actions):
        try:
            return self._step(actions)
        except SUMO_ERRORS as exc:
            raise simulation_error(f"at t={self.time:.1f} s", exc) from exc

    def _step(self, actions):
        simulation, fleet, st = self._simulation, self.fleet, self._state
        sim, robots = simulation.sumo, fleet.robots
        live = np.array([self.agent_index[a] for a in self.agents], dtype=np.int64)
        zones = self._zones
        before = fleet.phases(live)   # the phases as the actions were chosen
        if zones is not None:
            if self.zone_order == "slack":
                zones.slack[live] = fleet.slack(st, live, self.time)
            zones.update(st, fleet.arrays, live, before, self.time, self._detour)
        apply_actions(simulation, fleet, st, live, actions, self.action_type, self._lanes_kept, zones,
                      self._observer.route_order, before)
        sim.simulationStep()
        self.time = sim.simulation.getTime() - self.t0
        simulation.read_state(st, robots, live)

        ev = fleet.advance(sim, st, self.time, live, self.agent_index)
        ended = ev.ended
        if ev.assigned or ev.parked:
            self._ledger.new_tasks(fleet, st, ev.assigned, ev.parked)
        view = fleet.phases(live)
        self._records.update(st, robots, live, view, self.time)
        self._records.count_detours(st, live, view, self.routes)
        entries = zones.entries if zones is not None else None
        fleet.dock(st, live, view, entries.allowed if entries is not None else None)   # (and view's "docking")
        if self._colours is not None:  # sumo-gui: robots coloured by phase
            self._colours.update(sim, robots, live)
        truncate = self.time >= self.max_time - 1e-9

        observer = self._observer
        obs = observer.observe(st, fleet, self.obstacles, self.time, live, self._kept_out(live, view), zones, view,
                               ended)
        rewards, infos = self._ledger.step(fleet, st, live, ev, observer.last_nearest, observer.last_target_distance)
        # the live robots are self.agents, in the same order
        terminations = dict.fromkeys(self.agents, False)
        truncations = dict.fromkeys(self.agents, truncate)
        finished = live.tolist() if truncate else [i for i in live.tolist() if i in ended] if ended else []
        for i in finished:
            r = robots[i]
            if i in ended:
                terminations[r.name], truncations[r.name] = True, False
            else:
                r.outcome = "truncated"
            r.phase = DONE
            infos[r.name]["metrics"] = self.record(r)
            # unsubscribe first: libsumo fails on the next step if a removed vehicle
            # still has a subscription
            sim.vehicle.unsubscribe(r.name)
            sim.vehicle.remove(r.name)
        self.agents = [a for a in self.agents if not (terminations[a] or truncations[a])] if finished else list(self.agents)
        return obs, rewards, terminations, truncations, infos

    def _kept_out(self, live: np.ndarray, view: dict | None = None) -> np.ndarray:
        """Who the shield keeps out of the station lane from now until the next step, per
        robot of the fleet (station_lanes.py; nobody without station_lanes). Brings the
        robots let into it to leave a gridlock up to date too, for the next apply_actions."""
        kept, fleet = self._lanes_kept, self.fleet
        if kept.on:
            kept.update(self._state, live, fleet.phases(live) if view is None else view, fleet.arrays.route_head,
                        fleet.arrays.route_next, self._zones.gridlock.now)
        return kept.kept_out

    def _detour(self, i: int, direction: int) -> bool:
        """Send robot i through `direction` at the junction ahead and on to its target from
        there (the zones' way out of a gridlock); False if there is no aisle that way."""
        fl, r, edge = self.floor, self.robots[i], int(self._state["edge"][i])
        exit_edge = fl.out[edge, direction]
        if exit_edge < 0 or self.routes.is_blocked[exit_edge]:
            return False
        path = self.routes.path(self.fleet.target_index(r), edge, first_direction=direction)
        if len(path) < 2 or path[1] != fl.out[edge, direction]:
            return False
        self._simulation.set_route(r, path)
        return True

    # ------------------------------------------------------------------ rendering and closing
    def render(self):
        if self.render_mode is None:
            return None
        if self.render_mode == "human":
            return None  # sumo-gui draws itself
        from sumo_env.render import draw_frame
        robots = self.robots
        live = np.array([i for i, r in enumerate(robots) if r.phase != DONE], dtype=np.int64)
        st = self._state
        return draw_frame(self.floor, self.obstacles, st["x"][live], st["y"][live],
                          [robots[i].phase for i in live], title=f"t = {self.time:.0f} s")

    def close(self):
        self._simulation.close()
