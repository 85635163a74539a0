"""Robot commands: speed, lane and route, as one Discrete index or a continuous Box.

Discrete index = speed * 12 + lane * 4 + route, with
  speed: 0 accelerate, 1 hold, 2 decelerate, 3 stop (brake at full deceleration)
  lane:  0 keep, 1 left, 2 right
  route: the aisle to take at the coming junction. With route_actions="compass" (the
         default) 0 north, 1 east, 2 south, 3 west: on a grid the compass ways; on any
         floor the slot each exit took by its heading (sumo_env/slots.py), so one policy
         acts on every floor. With route_actions="ranked" the exits ranked by the way on
         to the target through them: 0 the shortest way, 1 the next, and so on (see
         ranked_exits), so that "keep to the shortest way" is one action in every state
         and a policy learns when to deviate from it, not the map's compass. With
         route_actions="shortest" the observation and the action layout are ranked's,
         but only rank 0 is allowed (and any route command takes the shortest way): the
         robots keep to their shortest ways, as tracking does, and a policy chooses only
         speeds and lanes. With route_actions="balanced" the exits are ranked as with
         "ranked", except that those whose way on is within BALANCE_TIE aisle lengths of
         the shortest count as equally short and come first, the least full first (see
         balanced_exits): rank 0 is then balanced tracking's choice, so a policy that
         keeps to rank 0 spreads equally short ways over the aisles as a fleet
         manager's load balancing does. route_actions="shortest-balanced" is to
         "balanced" what "shortest" is to "ranked": only rank 0 is allowed, so the robots
         keep to balanced tracking's ways and a policy chooses only speeds and lanes.
Continuous vector in [-1, 1]^6 (for DDPG and TD3), the same controls:
  [0] acceleration: +1 full acceleration, -1 full deceleration
  [1] lane: above +1/3 left, below -1/3 right, otherwise keep
  [2:6] a score per direction; the highest-scoring aisle that exists is taken.
"""
from __future__ import annotations

import numpy as np
from gymnasium import spaces

SPEEDS = ("accelerate", "hold", "decelerate", "stop")
LANES = ("keep", "left", "right")
ROUTES = ("north", "east", "south", "west")
N_ACTIONS = len(SPEEDS) * len(LANES) * len(ROUTES)
CONTINUOUS_SIZE = 6
# What an action index means, stored in checkpoints: a policy trained on another layout of
# actions would turn the wrong way, so loading it is refused (agents/training/checkpoint.py).
ACTION_LAYOUT = "speed4-lane3-route4:compass-slots"
ROUTE_ACTIONS = ("compass", "ranked", "shortest", "balanced", "shortest-balanced")
BALANCED_RANKS = ("balanced", "shortest-balanced")   # equally short ways ranked by traffic (balanced_exits)
RANK_0_ONLY = ("shortest", "shortest-balanced")      # only rank 0 allowed: the policy keeps to the way it ranks first
# balanced ranks by the way on too (ties within BALANCE_TIE by traffic): the same layout as ranked
ACTION_LAYOUTS = {"compass": ACTION_LAYOUT, **{r: "speed4-lane3-route4:ranked-by-way" for r in ROUTE_ACTIONS[1:]}}
BALANCE_TIE = 0.5   # aisle lengths: exits whose way on is within this of the shortest count as equally short
# tie order among exits with equally short ways, by the turn relative to the robot's aisle
# (slot minus heading slot, mod 4: 0 straight, 1 right, 2 back, 3 left): straight, right, left, back
_TURN_PREFERENCE = np.array([0, 1, 3, 2])


def encode(speed: int, lane: int, route: int) -> int:
    return speed * 12 + lane * 4 + route


def decode(index: np.ndarray):
    """(speed, lane, route) arrays from Discrete indices."""
    index = np.asarray(index, dtype=np.int64)
    return index // 12, (index // 4) % 3, index % 4


def ranked_exits(through: np.ndarray, exists: np.ndarray, heading_slot: np.ndarray) -> np.ndarray:
    """(n, 4) route slots by rank for route_actions="ranked": the exits that exist, ordered
    by the length of the way on to the target through them (to the centimetre; an exit
    cut off by obstacles after those with a way), ties straight, right, left, back; the
    slots without an aisle last. `through`: (n, 4) m through each slot (inf: no way),
    `exists`: (n, 4) bool, `heading_slot`: (n,) the slot of the robot's own aisle."""
    heading_slot = np.asarray(heading_slot, dtype=np.int64)
    turn = (np.arange(4)[None, :] - heading_slot[:, None]) % 4
    centimetres = np.where(np.isfinite(through), np.round(np.minimum(through, 1e9) * 100.0), 1e12)
    key = np.where(exists, centimetres, 2e12) * 4 + _TURN_PREFERENCE[turn]
    return np.argsort(key, axis=1, kind="stable")


def balanced_exits(through: np.ndarray, exists: np.ndarray, heading_slot: np.ndarray, load: np.ndarray,
                   tie: float) -> np.ndarray:
    """(n, 4) route slots by rank for route_actions="balanced": first the exits whose way on
    is within `tie` m of the shortest, the least full first (`load`, (n, 4): the exit aisle's
    occupancy x (1 + the share of its robots standing)), ties by the way on; then the other
    exits as ranked_exits orders them. Ties left: straight, right, left, back."""
    heading_slot = np.asarray(heading_slot, dtype=np.int64)
    turn = _TURN_PREFERENCE[(np.arange(4)[None, :] - heading_slot[:, None]) % 4]
    way = exists & np.isfinite(through)
    best = np.min(np.where(way, through, np.inf), axis=1, keepdims=True)
    equal = way & (through <= best + tie)
    group = np.where(equal, 0, np.where(way, 1, np.where(exists, 2, 3)))
    centimetres = np.where(way, np.round(np.minimum(through, 1e9) * 100.0), 0.0)
    by_load = np.where(equal, load, 0.0)
    return np.lexsort((turn, centimetres, by_load, group), axis=-1)


def decode_continuous(vec: np.ndarray, route_ok: np.ndarray):
    """(acceleration fraction in [-1, 1], lane, route) from continuous actions, shape (n, 6)."""
    vec = np.clip(np.asarray(vec, dtype=float).reshape(-1, CONTINUOUS_SIZE), -1, 1)
    lane = np.where(vec[:, 1] > 1 / 3, 1, np.where(vec[:, 1] < -1 / 3, 2, 0))
    route = np.argmax(np.where(route_ok, vec[:, 2:], -np.inf), axis=1)
    return vec[:, 0], lane, route


def masks(lane_left_ok: np.ndarray, lane_right_ok: np.ndarray, route_ok: np.ndarray,
          speed_free: np.ndarray | None = None) -> np.ndarray:
    """Action masks (n, 48) int8: 1 where the lane move and the route exist. Where
    `speed_free` is False only "accelerate" is allowed (docking: SUMO's stop brakes)."""
    n = len(route_ok)
    lane_ok = np.stack([np.ones_like(lane_left_ok), lane_left_ok, lane_right_ok], axis=1)  # (n, 3)
    speed_ok = np.ones((n, len(SPEEDS)), dtype=bool)
    if speed_free is not None:
        speed_ok[:, 1:] = np.asarray(speed_free, dtype=bool)[:, None]
    m = speed_ok[:, :, None, None] & lane_ok[:, None, :, None] & route_ok[:, None, None, :]
    return m.reshape(len(route_ok), N_ACTIONS).astype(np.int8)


def discrete_space() -> spaces.Discrete:
    return spaces.Discrete(N_ACTIONS)


def continuous_space() -> spaces.Box:
    return spaces.Box(-1.0, 1.0, shape=(CONTINUOUS_SIZE,), dtype=np.float32)
