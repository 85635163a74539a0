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

import os

import numpy as np
from gymnasium import spaces
from libsumo import FatalTraCIError, TraCIException
from pettingzoo import ParallelEnv

from networks.build import build_network
from networks.layout import LayoutError, load_layout
from sumo_env import actions as act
from sumo_env import rewards as rw
from sumo_env.control import apply_actions
from sumo_env.fleet import DONE, WAITING, Fleet, Robot
from sumo_env.floor import Floor, Routes
from sumo_env.observation import OBS_FEATURES, OBS_SIZE, Observer
from sumo_env.simulation import Simulation, SimulationError, empty_state, simulation_error
from sumo_env.tasks import ALLOCATORS

__all__ = ["AGVFleetEnv", "ConfigError", "SimulationError", "OBS_FEATURES", "OBS_SIZE"]

SAFETY = ("none", "shield")
REWARDS = ("paper", "shaped")
ACTION_TYPES = ("discrete", "continuous")
OBSTACLE_MODES = ("fixed", "random")
RENDER_MODES = ("rgb_array", "human")

LIFELONG_TIME = 3600.0       # s, the default length of a lifelong episode
LIFELONG_RATE_PER_ROBOT = 6.0  # orders per robot per hour when arrival_rate is not given
STATIONARY = 0.05   # m/s; slower than this counts as standing still (idle time)

class ConfigError(ValueError):
    """A wrong environment option; the message names the option and the fix."""


def _choice(name, value, allowed):
    if value not in allowed:
        raise ConfigError(f"{name}={value!r} is unknown; use one of {', '.join(map(repr, allowed))}")
    return value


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
        self._observer = Observer(self.floor, self.layout, self.sensor_range, self.occupancy_patch,
                                  self.patch_cell, action_type, mask_key)
        self._obs_space = spaces.Dict({
            "observation": spaces.Box(-np.inf, np.inf, shape=(OBS_SIZE + 2 * self.occupancy_patch ** 2,),
                                      dtype=np.float32),
            mask_key: spaces.Box(0, 1, shape=(mask_size,), dtype=np.int8),
        })
        self._act_space = act.discrete_space() if action_type == "discrete" else act.continuous_space()
        self._simulation = Simulation(self.floor, self.step_length, self.safety, render_mode, collision_output)
        self._renderer = None
        self.fleet = None

    @property
    def robots(self) -> list[Robot]:
        return self.fleet.robots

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
        fleet = self.fleet = Fleet(rng, fl, lay, self.routes, self._simulation, self.possible_agents, self.starts,
                                   self.allocator, self.deadline_factor, self.deadline_slack, self.lifelong)
        self.max_time = (float(self.max_time_option) if self.max_time_option is not None
                         else LIFELONG_TIME if self.lifelong else max(r.deadline for r in fleet.robots))
        if self.lifelong:
            fleet.open_stream(rng, self.arrival_rate, self.max_time)
        self._reward_sums = np.zeros((n, len(self._term_names())))
        self._waiting = np.zeros(n)
        self._steps, self._idle, self._distance = np.zeros(n, dtype=np.int64), np.zeros(n), np.zeros(n)
        self._still_for, self._longest_still = np.zeros(n), np.zeros(n)  # the stranded-robot watchdog

        self._simulation.start(int(rng.integers(0, 2**31 - 1)))
        self._simulation.add_vehicles(fleet.robots, self.starts, self.obstacles, fleet.first_path)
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
        fleet.dock(self._state, np.arange(n))
        obs = self._observer.observe(self._state, fleet, self.obstacles, self.time, np.arange(n))
        self._remaining = self._remaining_steps(np.arange(n))
        infos = {a: {"phase": self.robots[i].phase, "pickup": self.robots[i].pickup,
                     "dropoff": self.robots[i].dropoff, "deadline": self.robots[i].deadline}
                 for i, a in enumerate(self.agents)}
        return obs, infos

    def _term_names(self):
        return list(rw.TERMS if self.reward_mode == "paper" else rw.SHAPED_TERMS)

    # ------------------------------------------------------------------ stepping
    def step(self, actions):
        try:
            return self._step(actions)
        except (TraCIException, FatalTraCIError) as exc:
            raise simulation_error(f"at t={self.time:.1f} s", exc) from exc

    def _step(self, actions):
        sim = self._sumo
        live = np.array([self.agent_index[a] for a in self.agents], dtype=np.int64)
        apply_actions(self._simulation, self.fleet, self._state, live, actions, self.action_type)
        sim.simulationStep()
        self.time = sim.simulation.getTime() - self.t0
        self._simulation.read_state(self._state, self.robots, live)
        st = self._state

        fleet = self.fleet
        ev = fleet.advance(sim, st, self.time, live, self.agent_index)
        ended = ev.ended
        for i in ev.assigned:  # the shaped reward's potential starts from the new task
            self._remaining[i] = self._remaining_steps(np.array([i]))[i]
        for i in ev.parked:
            self._remaining[i] = 0.0
        events = np.zeros(len(self.robots))
        for i in ev.picked_up:
            events[i] += rw.PICKUP_BONUS
        for i in ev.delivered:
            events[i] += rw.DELIVERY_BONUS

        # book-keeping for everyone who acted this step
        view = fleet.phases(live)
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
        fleet.dock(st, live, view)

        for i, why in ended.items():
            if why != "delivered":
                events[i] += rw.FAILURE_PENALTY
        truncate = self.time >= self.max_time - 1e-9

        obs = self._observer.observe(st, fleet, self.obstacles, self.time, live)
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

    def fleet_state(self) -> dict:
        """What a fleet manager knows of every robot; see Fleet.fleet_state."""
        return self.fleet.fleet_state(self._state, self.time)

    def task_records(self) -> list[dict]:
        """Every order of the episode: arrival, assignment, pick-up and delivery times (s)."""
        return self.fleet.task_records()

    # ------------------------------------------------------------------ rewards
    def _remaining_steps(self, idx):
        """Network distance each robot still has to drive (to K, then K -> M), in steps at
        full speed: the potential of the shaped reward (see rewards.py)."""
        st, routes = self._state, self.routes
        remaining = np.zeros(len(self.robots))
        view = self.fleet.phases(idx)
        keep = ~view["done"]
        idx, targets, to_load = idx[keep], view["target"][keep], ~view["loaded"][keep]
        if len(idx) == 0:
            return remaining
        for s in np.unique(targets):
            sel = idx[targets == s]
            remaining[sel] = routes.distance(s, st["edge"][sel], st["pos"][sel])
        # robots still to load have the K -> M leg ahead as well
        remaining[idx[to_load]] += self.fleet.leg_distances[idx[to_load]]
        return np.minimum(remaining, 1e6) / (self.layout.robot.max_speed * self.step_length)

    def _rewards(self, idx, ended, events):
        st = self._state
        d_robot, d_obst = self._observer.last_nearest
        if self.reward_mode == "paper":
            terms = rw.paper_terms(d_robot, self._observer.last_target_distance, d_obst, st["speed"][idx], st["accel"][idx])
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
