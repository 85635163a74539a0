"""The non-learning controllers. They act only on what the environment observes, so
every comparison (tracking, rules, learners) runs through one code path: `act(obs)`.
"""
from __future__ import annotations

import functools

import numpy as np

from sumo_env import OBS_FEATURES
from sumo_env.actions import BALANCE_TIE, encode
from sumo_env.observation import junction_tie

_F = {name: i for i, name in enumerate(OBS_FEATURES)}
ROUTE_DETOURS = [_F[f"route_detour_{d}"] for d in ("north", "east", "south", "west")]
ACCELERATE, HOLD, DECELERATE, STOP = range(4)
KEEP, LEFT, RIGHT = range(3)


def shortest_direction(vec: np.ndarray, mask: np.ndarray) -> int:
    """The direction whose aisle gives the shortest network distance to the target."""
    route_ok = mask.reshape(4, 3, 4)[0, 0].astype(bool)
    dist = np.where(route_ok, vec[ROUTE_DETOURS], np.inf)
    return int(np.argmin(dist))


class TrackingController:
    """The paper's "traditional tracking model": each robot follows its fixed shortest route
    at full speed and simply waits whenever the way ahead is occupied. Run it with the
    environment's safety="shield": SUMO's safe car-following and right of way do the
    waiting, like an AGV's safety scanner."""

    name = "tracking"
    safety = "shield"

    def act(self, observations: dict) -> dict:
        return {agent: encode(ACCELERATE, KEEP, shortest_direction(o["observation"], o["action_mask"]))
                for agent, o in observations.items()}


TIE = BALANCE_TIE   # aisle lengths: exits whose way on is within this of the shortest count as equally short


class BalancedTrackingController:
    """Tracking with a fleet manager's load balancing: each robot follows a shortest way at
    full speed and waits whenever the way ahead is occupied, but where several exits of the
    coming junction are equally short (within TIE aisle lengths) it takes the one whose aisle
    is least full (occupancy x (1 + share standing), the environment's exit_traffic
    features); ties of that, the shorter way, then tracking's order. It takes no way more
    than TIE longer than the shortest (a real detour on a grid is two aisles). On a grid most ways
    have equally short twins, and tracking's fixed order sends every robot of one station
    down the same aisles. Needs an environment with exit_traffic=True and compass route
    actions; run it under the shield."""

    name = "tracking-balanced"
    safety = "shield"
    env_options = {"exit_traffic": True, "route_actions": "compass"}   # what its environment needs

    def __init__(self, env):
        missing = [f"{key}={value!r}" for key, value in (("exit_traffic", True), ("route_actions", "compass"))
                   if getattr(env, key, None) != value]
        if missing:
            raise ValueError(f"tracking-balanced reads the exits' traffic by compass way: build its environment "
                             f"with {' and '.join(missing)} (BalancedTrackingController.env_options gives them)")
        names = {name: i for i, name in enumerate(env.feature_names)}
        self._occupancy = [names[f"exit_{k}_occupancy"] for k in range(4)]
        self._standing = [names[f"exit_{k}_standing"] for k in range(4)]

    def act(self, observations: dict) -> dict:
        """All robots at once: of the exits within TIE of the shortest way, the least full,
        then the shorter way, then the lower slot."""
        if not observations:
            return {}
        agents = list(observations)
        vec = np.stack([observations[a]["observation"] for a in agents])
        route_ok = np.stack([observations[a]["action_mask"] for a in agents]).reshape(-1, 4, 3, 4)[:, 0, 0].astype(bool)
        detour = np.where(route_ok, vec[:, ROUTE_DETOURS], np.inf)
        equal = route_ok & (detour <= detour.min(axis=1, keepdims=True) + TIE)
        load = np.where(equal, vec[:, self._occupancy] * (1.0 + vec[:, self._standing]), np.inf)
        least = equal & (load == load.min(axis=1, keepdims=True))
        shortest = np.where(least, detour, np.inf)
        pick = least & (shortest == shortest.min(axis=1, keepdims=True))
        route = np.argmax(pick, axis=1)   # the first slot left; 0 for a robot with no exit (as tracking)
        return {a: encode(ACCELERATE, KEEP, int(r)) for a, r in zip(agents, route)}


class YieldingController:
    """Tracking without a shield (safety "none"): each robot keeps to tracking's shortest
    route and lane and picks its own speed from what it observes, as a decentralised AGV
    would. It takes the highest of accelerate, hold, decelerate and stop that

    - leaves GAP metres behind the robot ahead on its line of travel (lane_ahead), were that
      one to stop now: the 1 s step moves a robot by its new speed;
    - does not take it within COMMIT metres of the coming junction while the lane its route
      crosses into has no room for it beyond the junction (exit_room: a robot standing in a
      junction blocks every crossing), while a robot from another
      aisle that arrives no later still holds it (junction_clear_wait), or while a robot in
      the next lane of its own aisle is level with it or ahead, within BESIDE metres (the
      two may turn into one lane; on a tie the one in the right lane goes).

    Two robots that would arrive at the same moment (both stopped at the junction, say) would
    each wait for the other; a fixed convention lets one go (the junction_tie feature, which
    the rule computes itself where the environment does not give it): across, the one
    driving east or west; head on, the one driving north or east. It is the yardstick for what a policy that sees the
    same features can do without the shield (README, "A rule without the shield")."""

    name = "yielding"
    safety = "none"
    env_options = {"junction_windows": True, "lane_ahead": True, "exit_room": True}   # what its environment needs
    GAP, COMMIT, BESIDE = 0.5, 1.0, 2.5
    MOVING = 0.1   # m/s: a robot ahead this fast is driving, not standing

    def __init__(self, env):
        missing = [f"{key}=True" for key in self.env_options if getattr(env, key, None) is not True]
        if missing or env.route_actions != "compass":
            raise ValueError(f"yielding reads the junction's windows and the robot ahead by compass way: build its "
                             f"environment with {' and '.join(missing + ['route_actions=compass'])} "
                             "(YieldingController.env_options gives them)")
        self._f = {name: i for i, name in enumerate(env.feature_names)}
        self._room = [self._f[f"exit_{k}_room"] for k in range(4)]
        self._sensor, self._spacing = env.sensor_range, env.layout.spacing
        rb = env.layout.robot
        self._max_speed, self._up, self._down, self._length = rb.max_speed, rb.accel, rb.decel, rb.length

    def _column(self, obs: np.ndarray, name: str) -> np.ndarray:
        return obs[:, self._f[name]].astype(np.float64)

    def _must_wait(self, obs: np.ndarray) -> np.ndarray:
        """Per robot, whether it must not come within COMMIT of its junction now."""
        col = functools.partial(self._column, obs)
        held = col("junction_clear_wait") > 0
        # a tie (both would arrive at the same moment, the other not on the junction yet): the
        # fixed convention of the junction_tie feature says who goes
        tie = junction_tie(col("junction_clear_wait"), col("junction_foe_eta_gap"), col("junction_foe_distance"),
                           col("heading_east"), col("heading_north"), col("junction_foe_side"))
        wait = np.where(tie != 0, tie < 0, held)
        for q, level_counts in ((1, False), (4, True)):   # the next lane: front-left, front-right
            d = col(f"robot_q{q}_distance")
            bearing = col(f"robot_q{q}_bearing") * np.pi
            ahead, aside = d * self._sensor * np.cos(bearing), d * self._sensor * np.sin(bearing)
            same_way = np.abs(col(f"robot_q{q}_heading")) < 0.25
            level = ahead >= 0 if level_counts else ahead > 0.05
            beside = (d < 2) & same_way & (np.abs(aside) > 0.5) & (np.abs(aside) < 1.5) & (ahead < self.BESIDE) & level
            wait |= ~held & beside
        return wait

    def _implied_mask(self, obs: np.ndarray) -> np.ndarray:
        """The (robot, speed, route) moves an observation implies are allowed, for a batch
        that keeps no mask (the learner's replay keeps the mask of s' only): only accelerate
        while docking or dwelling, the routes that lead on to the target (detour under 2)."""
        docked = (self._column(obs, "docking") > 0) | (self._column(obs, "dwelling") > 0)
        speeds = np.ones((len(obs), 4), dtype=bool)
        speeds[docked, 1:] = False
        routes = obs[:, ROUTE_DETOURS] < 2
        routes[~routes.any(axis=1)] = True
        return speeds[:, :, None] & routes[:, None, :]

    def next_speeds(self, obs: np.ndarray) -> np.ndarray:
        """(n, 4) speeds each speed command leaves a robot at after the step, in m/s: from a
        standstill, hold, decelerate and stop all leave it standing."""
        v = self._column(obs, "speed") * self._max_speed
        return np.stack([np.minimum(v + self._up, self._max_speed), v, np.maximum(v - self._down, 0.0),
                         np.maximum(v - 2 * self._down, 0.0)], axis=1)   # ACCELERATE, HOLD, DECELERATE, STOP

    def actions(self, obs: np.ndarray, mask: np.ndarray | None = None) -> np.ndarray:
        """The rule's discrete action for each row of `obs` (n, features) with its `mask`
        (n, 48), or without one the moves the observation implies: a function of the
        observation alone."""
        col = functools.partial(self._column, obs)
        n = len(obs)
        allowed = (self._implied_mask(obs) if mask is None
                   else mask.reshape(n, 4, 3, 4)[:, :, 0, :].astype(bool))   # (robot, speed, route), keep lane
        route_ok = allowed[:, 0]
        detours = obs[:, ROUTE_DETOURS]
        route = np.argmin(np.where(route_ok, detours, np.inf), axis=1)   # shortest_direction
        v = col("speed") * self._max_speed
        to_junction = col("junction_distance") * self._spacing
        near = (to_junction > 0) & (to_junction < self.COMMIT + self.BESIDE)
        # standing before a junction whose exit on the shortest way is full: the shortest way on
        # through an exit with room (a ring of full aisles never clears while all wait for it)
        has_room = obs[:, self._room] * self._sensor >= self._length + self.GAP
        free_ok = route_ok & has_room
        stuck = near & (v < self.MOVING) & ~has_room[np.arange(n), route] & free_ok.any(axis=1)
        route = np.where(stuck, np.argmin(np.where(free_ok, detours, np.inf), axis=1), route)
        new_speed = self.next_speeds(obs)
        d = col("lane_ahead_distance")
        # inside a junction (0 to it) the line of travel cuts the curve: a robot standing on it
        # waits at another aisle's end (the room on the exit lane was checked on entry); one
        # that moves is one this robot follows through the junction
        ahead_moves = v - col("lane_ahead_closing") * self._max_speed >= self.MOVING
        room = np.where((d < 2) & ((to_junction > 0) | ahead_moves), d * self._sensor - self._length - self.GAP, np.inf)
        wait = near & (self._must_wait(obs) | ~has_room[np.arange(n), route])
        ok = (allowed[np.arange(n), :, route] & (new_speed <= room[:, None])
              & ~(wait[:, None] & (new_speed > (to_junction - self.COMMIT)[:, None])))
        speed = np.where(ok.any(axis=1), np.argmax(ok, axis=1), STOP)   # the fastest allowed; stop if none is
        return encode(speed, KEEP, route)

    def act(self, observations: dict) -> dict:
        if not observations:
            return {}
        agents = list(observations)
        obs = np.stack([observations[a]["observation"] for a in agents])
        mask = np.stack([observations[a]["action_mask"] for a in agents])
        return dict(zip(agents, self.actions(obs, mask).tolist()))


# The paper's Table 1: rows = quadrant of robot i (as seen from robot i-1), columns =
# quadrant of robot i-1 (as seen from robot i) -> where robot i should move.
TABLE_1 = {
    1: {1: "q4", 2: "q3->q4", 3: "q4", 4: "q4"},
    2: {1: "q1", 2: "q1", 3: "q4", 4: "q1"},
    3: {1: "q1", 2: "q1", 3: "q4", 4: "q3->q4"},
    4: {1: "q1", 2: "q1", 3: "q1", 4: "q1"},
}
# How "move towards quadrant q" maps onto the discrete controls (speed, lane):
#   q1 front-left  -> accelerate, change to the left lane
#   q2 rear-left   -> decelerate, change to the left lane
#   q3 rear-right  -> decelerate, change to the right lane
#   q4 front-right -> accelerate, change to the right lane
#   "q3 turns to q4" -> hold speed, change to the right lane (drop back and to the right,
#                       then on: the rear-right quadrant turning into the front-right one)
# A lane change that does not exist (no lane there, or docking) becomes "keep lane"; if the
# other robot is then ahead and closing, the robot decelerates instead of accelerating.
MOVES = {"q1": (ACCELERATE, LEFT), "q2": (DECELERATE, LEFT), "q3": (DECELERATE, RIGHT),
         "q4": (ACCELERATE, RIGHT), "q3->q4": (HOLD, RIGHT)}


def _quadrant(bearing_over_pi: float) -> int:
    """Quadrant 1-4 of a bearing in the robot frame (in units of pi)."""
    b = bearing_over_pi * np.pi
    x, y = np.cos(b), np.sin(b)
    return 1 if x >= 0 and y >= 0 else 2 if y >= 0 else 3 if x < 0 else 4


class QuadrantRuleController:
    """Applies Table 1 to the nearest other robot within `trigger` metres; otherwise drives
    like the tracking controller. Route: always the shortest way to the target."""

    name = "quadrant_rules"
    safety = "none"

    def __init__(self, trigger: float = 4.0, sensor_range: float = 10.0):
        self.trigger = trigger / sensor_range  # observation distances are divided by the range

    def act(self, observations: dict) -> dict:
        out = {}
        for agent, o in observations.items():
            vec, mask = o["observation"], o["action_mask"]
            route = shortest_direction(vec, mask)
            dists = vec[[_F[f"robot_q{q}_distance"] for q in range(1, 5)]]
            q_near = int(np.argmin(dists)) + 1
            if dists[q_near - 1] > self.trigger:
                out[agent] = encode(ACCELERATE, KEEP, route)
                continue
            bearing = vec[_F[f"robot_q{q_near}_bearing"]] * np.pi
            rel_heading = vec[_F[f"robot_q{q_near}_heading"]] * np.pi
            # where robot i stands in the other robot's frame
            back = np.array([-np.cos(bearing), -np.sin(bearing)])
            c, s = np.cos(-rel_heading), np.sin(-rel_heading)
            x, y = c * back[0] - s * back[1], s * back[0] + c * back[1]
            q_me = _quadrant(np.arctan2(y, x) / np.pi)
            speed, lane = MOVES[TABLE_1[q_me][q_near]]
            lane_ok = mask.reshape(4, 3, 4)[0, :, route].astype(bool)
            if not lane_ok[lane]:
                lane = KEEP
                closing = vec[_F[f"robot_q{q_near}_closing_speed"]]
                if q_near in (1, 4) and closing > 0 and speed == ACCELERATE:
                    speed = DECELERATE
            out[agent] = encode(speed, lane, route)
        return out
