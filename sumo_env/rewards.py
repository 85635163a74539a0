"""Reward terms of the paper, eq. (3)-(8), exactly as the SPEC transcribes them, and the
documented shaping of the "shaped" option. Vectorised: every function takes arrays.
`RewardLedger` assembles them each step and sums each robot's terms over the episode.

Distances are in metres, speeds in m/s, accelerations in m/s^2. A distance of +inf means
"nothing within sensor range".
"""
from __future__ import annotations

import numpy as np
from numba import njit, vectorize

TERMS = ("robot_robot", "robot_target", "robot_obstacle", "speed", "acceleration")


# Each term is a compiled scalar function, applied to arrays as a numba ufunc (one compiled
# pass over the robots' values instead of a chain of numpy where() calls: the same
# comparisons and arithmetic; values as floats, scalars too); `paper_matrix` applies all five
# in one pass.
@njit(cache=True)
def _robot_robot(d):
    return -1.0 if d < 1 else (2 * d - 3 if d <= 2 else 1.0)


@njit(cache=True)
def _robot_target(d):
    return 1.0 if d < 0.5 else (2 * d - 2 if d <= 1 else -1.0)


@njit(cache=True)
def _robot_obstacle(d):
    return -1.0 if d < 1 else (2 * d - 2 if d <= 1.5 else 1.0)


@njit(cache=True)
def _speed(v):
    return 5 * v - 4 if (v >= 0.2 and v <= 1) else -1.0


@njit(cache=True)
def _acceleration(a):
    return a / 0.2 if a >= 0.2 else -1.0


@vectorize(["float64(float64)"], cache=True)
def robot_robot(d):
    """Eq. (3): -1 closer than 1 m, 2d - 3 from 1 to 2 m, +1 beyond 2 m."""
    return _robot_robot(d)


@vectorize(["float64(float64)"], cache=True)
def robot_target(d):
    """Eq. (4): +1 within 0.5 m, 2d - 2 from 0.5 to 1 m, -1 beyond 1 m (as in the paper)."""
    return _robot_target(d)


@vectorize(["float64(float64)"], cache=True)
def robot_obstacle(d):
    """Eq. (5): -1 closer than 1 m, 2d - 2 from 1 to 1.5 m, +1 beyond 1.5 m."""
    return _robot_obstacle(d)


@vectorize(["float64(float64)"], cache=True)
def speed(v):
    """Eq. (6): 5v - 4 for 0.2 <= v <= 1 m/s, otherwise -1."""
    return _speed(v)


@vectorize(["float64(float64)"], cache=True)
def acceleration(a):
    """Eq. (7): a / 0.2 for a >= 0.2 m/s^2, otherwise -1."""
    return _acceleration(a)


def paper_terms(d_robot, d_target, d_obstacle, v, a) -> dict[str, np.ndarray]:
    """The five terms of eq. (8); R_all is their sum."""
    return {
        "robot_robot": robot_robot(d_robot),
        "robot_target": robot_target(d_target),
        "robot_obstacle": robot_obstacle(d_obstacle),
        "speed": speed(v),
        "acceleration": acceleration(a),
    }


@njit(cache=True)
def paper_matrix(d_robot, d_target, d_obstacle, v, a, idx):
    """paper_terms of robots `idx` as an (n, 5) matrix, columns in TERMS order, in one pass
    (`v` and `a` are per robot of the fleet, the distances per robot of `idx`)."""
    n = idx.shape[0]
    out = np.empty((n, 5))
    for k in range(n):
        i = idx[k]
        out[k, 0] = _robot_robot(d_robot[k])
        out[k, 1] = _robot_target(d_target[k])
        out[k, 2] = _robot_obstacle(d_obstacle[k])
        out[k, 3] = _speed(v[i])
        out[k, 4] = _acceleration(a[i])
    return out


# ------------------------------------------------------------------ the "shaped" option
# The paper's terms pay about +1 a step for merely driving on (robot_robot, robot_obstacle
# and speed are +1 when nothing is near at full speed), so a learner maximising them is
# paid to drive around rather than to deliver. The shaped reward keeps what they say about
# safety and pays for the task instead:
#   R_shaped = progress + events + near_robot + near_obstacle + time, where
#   progress      = phi(s) - phi(s'), phi = (remaining task distance) / (v_max * step_length):
#                   the network distance still to drive, to the pick-up and on to the drop-off.
#                   About +1 a step at full speed on the shortest way, 0 standing, negative
#                   driving away; over a task it sums to the task's length whatever the route,
#                   so loops earn nothing (potential-based with gamma = 1; the gamma < 1 form
#                   would pay (1 - gamma) * phi for standing still, which is large far away).
#   events        = +PICKUP_BONUS when loading ends, +DELIVERY_BONUS when unloading ends,
#                   FAILURE_PENALTY on a missed deadline, and on a collision unless the
#                   environment's collision_penalty sets another.
#   near_robot    = min(0, eq. 3) and near_obstacle = min(0, eq. 5): the paper's near-miss
#                   penalties without the +1 for being far; the environment's near_robot_weight
#                   scales near_robot (under the shield, which keeps the distance itself, 0 lets
#                   a learner close up in a queue unpunished).
#   time          = -TIME_COST a step, so standing still is never free.
SHAPED_TERMS = ("progress", "events", "near_robot", "near_obstacle", "time")
PICKUP_BONUS = 10.0
DELIVERY_BONUS = 20.0
FAILURE_PENALTY = -20.0
TIME_COST = 0.1


def progress(remaining_before, remaining_after):
    """Metres of task distance covered, in units of one step at full speed."""
    return np.asarray(remaining_before, dtype=float) - np.asarray(remaining_after, dtype=float)


def shaped_terms(remaining_before, remaining_after, events, d_robot, d_obstacle,
                 near_robot_weight: float = 1.0) -> dict[str, np.ndarray]:
    return {
        "progress": progress(remaining_before, remaining_after),
        "events": np.asarray(events, dtype=float),
        "near_robot": near_robot_weight * np.minimum(0.0, robot_robot(d_robot)),
        "near_obstacle": np.minimum(0.0, robot_obstacle(d_obstacle)),
        "time": np.full(np.shape(events), -TIME_COST),
    }


# ------------------------------------------------------------------ per-step assembly
class RewardLedger:
    """Each step's rewards and reward terms of the robots that acted, their sums over the
    episode (`sums`, one column per term of `names`), and the shaped reward's potential
    (`remaining`, in steps at full speed) that the progress term differences."""

    def __init__(self, mode: str, num_robots: int, step_length: float, max_speed: float,
                 collision_penalty: float = FAILURE_PENALTY, near_robot_weight: float = 1.0):
        self.mode, self.step_length, self.max_speed = mode, step_length, max_speed
        self.collision_penalty, self.near_robot_weight = collision_penalty, near_robot_weight
        self.names = list(TERMS if mode == "paper" else SHAPED_TERMS)
        self.term_names = tuple(self.names)   # (a tuple zips faster than a list into the per-agent dicts)
        self.sums = np.zeros((num_robots, len(self.names)))
        self.remaining = np.zeros(num_robots)

    def remaining_steps(self, fleet, st: dict, idx) -> np.ndarray:
        """Network distance each robot still has to drive (to K, then K -> M), in steps at
        full speed: the potential of the shaped reward."""
        routes = fleet.routes
        remaining = np.zeros(len(fleet.robots))
        view = fleet.phases(idx)
        keep = ~view["done"]
        idx, targets, to_load = idx[keep], view["target"][keep], ~view["loaded"][keep]
        if len(idx) == 0:
            return remaining
        remaining[idx] = routes.distance(targets, st["edge"][idx], st["pos"][idx])
        # robots still to load have the K -> M leg ahead as well
        remaining[idx[to_load]] += fleet.leg_distances[idx[to_load]]
        return np.minimum(remaining, 1e6) / (self.max_speed * self.step_length)

    def new_tasks(self, fleet, st: dict, assigned, parked):
        """Lifelong operation: the potential starts from a robot's new task (no penalty for
        taking it) and is 0 while it is parked."""
        for i in assigned:
            self.remaining[i] = self.remaining_steps(fleet, st, np.array([i]))[i]
        for i in parked:
            self.remaining[i] = 0.0

    def step(self, fleet, st: dict, idx, ev, nearest, target_distance):
        """(rewards, infos) of robots `idx` for the step whose task events are `ev`;
        `nearest` and `target_distance` are what the observer measured after it."""
        robots = fleet.robots
        events = np.zeros(len(robots))
        for i in ev.picked_up:
            events[i] += PICKUP_BONUS
        for i in ev.delivered:
            events[i] += DELIVERY_BONUS
        for i, why in ev.ended.items():
            if why == "collision":
                events[i] += self.collision_penalty
            elif why != "delivered":
                events[i] += FAILURE_PENALTY
        d_robot, d_obst = nearest
        if self.mode == "paper":   # paper_terms, in one compiled pass
            matrix = paper_matrix(d_robot, target_distance, d_obst, st["speed"], st["accel"], idx)
        else:
            after = self.remaining_steps(fleet, st, idx)
            # a failed task keeps the distance it had (no progress is paid for ending it)
            failed = np.array([ev.ended.get(i) in ("collision", "timeout") for i in idx], dtype=bool)
            after_idx = np.where(failed, self.remaining[idx], after[idx])
            terms = shaped_terms(self.remaining[idx], after_idx, events[idx], d_robot, d_obst, self.near_robot_weight)
            self.remaining[idx] = after_idx
            matrix = np.empty((len(idx), len(terms)))   # every term is one per robot
            for c, t in enumerate(terms):
                matrix[:, c] = terms[t]
        names = self.term_names
        self.sums[idx] += matrix
        total = matrix.sum(axis=1).tolist()
        rows = matrix.tolist()
        agents = [fleet.names[i] for i in idx.tolist()]
        rewards = dict(zip(agents, total))
        infos = {a: {"reward_terms": dict(zip(names, row)), "phase": robots[i].phase}
                 for a, i, row in zip(agents, idx.tolist(), rows)}
        return rewards, infos
