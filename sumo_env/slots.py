"""Which route slot each exit of a junction takes: the route action keeps four slots,
north, east, south and west, on every floor.

On a grid every exit points exactly one compass way, so the slots are those directions.
On any other floor the exits of a junction are given to the slots by their headings,
one exit per slot, minimising the summed angle between each exit and its slot (an
assignment problem, solved by scipy's linear_sum_assignment): a diagonal aisle takes the
nearer free compass slot, and "north" still means "the exit that heads most northwards".
A junction with more exits than slots cannot be expressed and is refused at load time.
"""
from __future__ import annotations

import math

import numpy as np
from scipy.optimize import linear_sum_assignment

SLOT_NAMES = ("north", "east", "south", "west")
SLOT_ANGLES = np.array([90.0, 0.0, 270.0, 180.0])   # degrees, counter-clockwise from east


def heading(shape) -> float:
    """Heading in degrees (counter-clockwise from east) of a polyline where it starts:
    from its first point to the first point at least 1 m away (or its last point)."""
    x0, y0 = shape[0]
    for x1, y1 in shape[1:]:
        if math.hypot(x1 - x0, y1 - y0) >= 1.0:
            break
    return math.degrees(math.atan2(y1 - y0, x1 - x0)) % 360.0


def angular_distance(a, b):
    """Smallest angle between headings a and b, in degrees (0 to 180)."""
    d = np.abs(np.asarray(a, dtype=float) - np.asarray(b, dtype=float)) % 360.0
    return np.minimum(d, 360.0 - d)


def assign(headings: list[float]) -> list[int]:
    """The slot of each exit (headings in degrees), one exit per slot; at most 4 exits."""
    if len(headings) > len(SLOT_NAMES):
        raise ValueError(f"{len(headings)} exits but only {len(SLOT_NAMES)} route slots")
    if not headings:
        return []
    cost = angular_distance(np.asarray(headings)[:, None], SLOT_ANGLES[None, :])
    rows, cols = linear_sum_assignment(cost)
    out = [0] * len(headings)
    for r, c in zip(rows, cols):
        out[r] = int(c)
    return out
