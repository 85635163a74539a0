"""The robot-centric four-quadrant features of the SPEC (paper 3.1, Figure 2), vectorised.

Each robot's frame has its origin at the robot and its x axis along its heading, y to its
left. Quadrant q1 is front-left (x >= 0, y >= 0), q2 rear-left, q3 rear-right, q4
front-right. For every quadrant we keep the nearest robot and the nearest obstacle within
sensor range. Neighbours are found with a k-d tree (scipy's cKDTree), so the cost grows
with the number of nearby pairs, not with the square of the fleet.
"""
from __future__ import annotations

import numpy as np
from scipy.spatial import cKDTree

QUADRANTS = ("q1_front_left", "q2_rear_left", "q3_rear_right", "q4_front_right")


def quadrant_of(x, y):
    """Quadrant index 0..3 (q1..q4) of points (x, y) in a robot frame."""
    x, y = np.asarray(x), np.asarray(y)
    return np.where(y >= 0, np.where(x >= 0, 0, 1), np.where(x < 0, 2, 3))


def headings(angle_deg):
    """Unit heading vectors from SUMO angles (degrees, clockwise from north)."""
    rad = np.radians(angle_deg)
    return np.stack([np.sin(rad), np.cos(rad)], axis=-1)


def to_frame(vec, heading):
    """Vectors in a robot frame: x along heading, y to its left."""
    hx, hy = heading[..., 0], heading[..., 1]
    return vec[..., 0] * hx + vec[..., 1] * hy, -vec[..., 0] * hy + vec[..., 1] * hx


def neighbour_pairs(pos, other_pos, radius: float, same_set: bool):
    """Index pairs (i, j) with other_pos[j] within `radius` of pos[i], from k-d trees;
    `same_set` means the two sets are one (both orders of each pair, no self-pairs)."""
    if same_set:
        pairs = cKDTree(pos).query_pairs(radius, output_type="ndarray")
        return np.concatenate([pairs[:, 0], pairs[:, 1]]), np.concatenate([pairs[:, 1], pairs[:, 0]])
    sparse = cKDTree(pos).sparse_distance_matrix(cKDTree(other_pos), radius, output_type="ndarray")
    return sparse["i"].astype(np.int64), sparse["j"].astype(np.int64)


def nearest_per_quadrant(pos, heading, vel, other_pos, other_vel, other_heading, sensor_range,
                         same_set: bool):
    """Nearest neighbour of each robot in each quadrant.

    Returns (dist, bearing, closing, rel_heading), each of shape (n, 4): distance in m
    (inf where none), bearing in the robot frame in rad, closing speed in m/s (positive
    when approaching), the neighbour's heading relative to the robot's in rad (0 for
    obstacles, which have none). `same_set` means others are the robots themselves, so a
    robot is not its own neighbour.
    """
    n = len(pos)
    dist = np.full((n, 4), np.inf)
    bearing = np.zeros((n, 4))
    closing = np.zeros((n, 4))
    rel_heading = np.zeros((n, 4))
    if n == 0 or len(other_pos) == 0:
        return dist, bearing, closing, rel_heading
    i, j = neighbour_pairs(pos, other_pos, sensor_range, same_set)
    if len(i) == 0:
        return dist, bearing, closing, rel_heading
    rel = other_pos[j] - pos[i]
    d = np.hypot(rel[:, 0], rel[:, 1])
    x, y = to_frame(rel, heading[i])
    q = quadrant_of(x, y)
    dv = other_vel[j] - vel[i]
    with np.errstate(invalid="ignore", divide="ignore"):
        cl = np.where(d > 0, -(rel[:, 0] * dv[:, 0] + rel[:, 1] * dv[:, 1]) / d, 0.0)
    # nearest first within each (robot, quadrant) cell
    order = np.lexsort((d, q, i))
    cell = i[order] * 4 + q[order]
    first = order[np.unique(cell, return_index=True)[1]]
    ri, rq = i[first], q[first]
    dist[ri, rq] = d[first]
    bearing[ri, rq] = np.arctan2(y[first], x[first])
    closing[ri, rq] = cl[first]
    if other_heading is not None:
        hx, hy = to_frame(other_heading[j[first]], heading[ri])
        rel_heading[ri, rq] = np.arctan2(hy, hx)
    return dist, bearing, closing, rel_heading


def occupancy_grid(pos, heading, other_pos, patch: int, cell: float, same_set: bool):
    """A patch x patch grid around each robot in its own frame (x ahead, y to the left):
    1 where a neighbour's centre lies in the cell. Row 0 is the far left, column 0 the
    far rear; the robot sits in the middle cell. Shape (n, patch, patch), float32."""
    n = len(pos)
    grid = np.zeros((n, patch, patch), dtype=np.float32)
    if n == 0 or len(other_pos) == 0:
        return grid
    reach = patch * cell * 0.5 * np.sqrt(2.0)
    i, j = neighbour_pairs(pos, other_pos, reach, same_set)
    if len(i) == 0:
        return grid
    x, y = to_frame(other_pos[j] - pos[i], heading[i])
    col = np.floor(x / cell + patch / 2).astype(np.int64)
    row = np.floor(-y / cell + patch / 2).astype(np.int64)
    inside = (col >= 0) & (col < patch) & (row >= 0) & (row < patch)
    grid[i[inside], row[inside], col[inside]] = 1.0
    return grid


def junction_foes(junction, approach, direction, eta, distance):
    """For each robot, the most pressing other robot heading for the same junction from
    another aisle (or already on it): the one whose arrival time is closest to its own.

    junction, approach, direction: (n,) int arrays: the next junction, the edge a robot
    arrives by (unique per robot when it is on the junction already) and its compass
    direction (0 N, 1 E, 2 S, 3 W); eta, distance: (n,) seconds and metres to the junction.
    Returns (eta_gap, foe_distance, side), each (n,): the foe's arrival minus our own in s
    (inf if no foe), its distance to the junction in m (inf if none), and +1 if it comes from
    our right, -1 from our left, 0 from ahead or none. Pairs are formed within each
    junction's group only, so the cost grows with the robots that meet, not with n^2.
    """
    n = len(junction)
    gap, foe_d, side = np.full(n, np.inf), np.full(n, np.inf), np.zeros(n)
    if n < 2:
        return gap, foe_d, side
    order = np.argsort(junction, kind="stable")
    sj = junction[order]
    starts = np.flatnonzero(np.r_[True, sj[1:] != sj[:-1]])
    sizes = np.diff(np.r_[starts, n])
    group = np.repeat(np.arange(len(starts)), sizes)
    reps = sizes[group]
    a = np.repeat(np.arange(n), reps)
    b = starts[group[a]] + np.arange(len(a)) - np.repeat(np.cumsum(reps) - reps, reps)
    i, j = order[a], order[b]
    keep = approach[i] != approach[j]
    i, j = i[keep], j[keep]
    if len(i) == 0:
        return gap, foe_d, side
    g = eta[j] - eta[i]
    first = np.lexsort((np.abs(g), i))
    first = first[np.unique(i[first], return_index=True)[1]]
    ri = i[first]
    gap[ri] = g[first]
    foe_d[ri] = distance[j[first]]
    rel = (direction[j[first]] - direction[ri]) % 4
    side[ri] = np.where(rel == 3, 1.0, np.where(rel == 1, -1.0, 0.0))
    return gap, foe_d, side
