"""Reward terms of the paper, eq. (3)-(8), exactly as the SPEC transcribes them, and the
documented shaping of the "shaped" option. Vectorised: every function takes arrays.

Distances are in metres, speeds in m/s, accelerations in m/s^2. A distance of +inf means
"nothing within sensor range".
"""
from __future__ import annotations

import numpy as np

TERMS = ("robot_robot", "robot_target", "robot_obstacle", "speed", "acceleration")


def robot_robot(d):
    """Eq. (3): -1 closer than 1 m, 2d - 3 from 1 to 2 m, +1 beyond 2 m."""
    d = np.asarray(d, dtype=float)
    return np.where(d < 1, -1.0, np.where(d <= 2, 2 * d - 3, 1.0))


def robot_target(d):
    """Eq. (4): +1 within 0.5 m, 2d - 2 from 0.5 to 1 m, -1 beyond 1 m (as in the paper)."""
    d = np.asarray(d, dtype=float)
    return np.where(d < 0.5, 1.0, np.where(d <= 1, 2 * d - 2, -1.0))


def robot_obstacle(d):
    """Eq. (5): -1 closer than 1 m, 2d - 2 from 1 to 1.5 m, +1 beyond 1.5 m."""
    d = np.asarray(d, dtype=float)
    return np.where(d < 1, -1.0, np.where(d <= 1.5, 2 * d - 2, 1.0))


def speed(v):
    """Eq. (6): 5v - 4 for 0.2 <= v <= 1 m/s, otherwise -1."""
    v = np.asarray(v, dtype=float)
    return np.where((v >= 0.2) & (v <= 1), 5 * v - 4, -1.0)


def acceleration(a):
    """Eq. (7): a / 0.2 for a >= 0.2 m/s^2, otherwise -1."""
    a = np.asarray(a, dtype=float)
    return np.where(a >= 0.2, a / 0.2, -1.0)


def paper_terms(d_robot, d_target, d_obstacle, v, a) -> dict[str, np.ndarray]:
    """The five terms of eq. (8); R_all is their sum."""
    return {
        "robot_robot": robot_robot(d_robot),
        "robot_target": robot_target(d_target),
        "robot_obstacle": robot_obstacle(d_obstacle),
        "speed": speed(v),
        "acceleration": acceleration(a),
    }


# ------------------------------------------------------------------ the "shaped" option
# R_shaped = R_all + progress + events, where
#   progress = PROGRESS_WEIGHT * (gamma * phi(s') - phi(s)),  phi(s) = -(remaining task
#              distance) / (v_max * step_length): the network distance still to drive, to the
#              pick-up and then on to the drop-off. Potential-based (Ng et al. 1999), so it
#              leaves the optimal policy unchanged; driving the shortest way at full speed
#              earns about +1 per step. phi is 0 once the task has ended.
#   events   = +PICKUP_BONUS when loading ends, +DELIVERY_BONUS when unloading ends,
#              FAILURE_PENALTY on a collision or a missed deadline.
PROGRESS_WEIGHT = 1.0
PICKUP_BONUS = 10.0
DELIVERY_BONUS = 20.0
FAILURE_PENALTY = -20.0


def progress(phi_before, phi_after, gamma):
    return PROGRESS_WEIGHT * (gamma * np.asarray(phi_after) - np.asarray(phi_before))
