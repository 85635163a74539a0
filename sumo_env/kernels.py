"""The step's loops compiled with numba: the observation's searches over pairs of robots
and its feature vector, and the commands control.py sends.

Every step each robot looks for its nearest neighbour in each quadrant and for the robots
heading for its junction from other aisles, and its observation and command are formed
from a few dozen per-robot quantities. In numpy each of these is one array pass or a
dozen (pairs, sorts, scatters), whose fixed cost of microseconds a call is most of a step
at small fleets; compiled, one loop over the robots or pairs does it.

They compute what the callers' numpy formulas computed, bit for bit: the same basic
arithmetic in the same order (numba does not reassociate or fuse without fastmath), and
the same choice among equals (the lowest index). Functions whose vectorised numpy
versions round differently from the C library's (sin, cos, arctan2 run as SIMD code on
this CPU) stay in numpy, in the callers. Each kernel is compiled on its first call and
cached beside this file (numba's cache=True), so later processes load it.
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit, vectorize


@vectorize(["int64(float64, float64)"], cache=True)
def quadrant_of(x, y):
    """Quadrant index 0..3 (q1..q4) of a point (x, y) in a robot frame: q1 front-left
    (x >= 0, y >= 0), q2 rear-left, q3 rear-right, q4 front-right."""
    return (0 if x >= 0 else 1) if y >= 0 else (2 if x < 0 else 3)


@njit(cache=True)
def quadrant_nearest(pos, heading, vel, other_pos, other_vel, other_heading, radius, same_set):
    """For each robot (pos, heading, vel: (n, 2)) and each quadrant of its frame, the
    nearest of `other_pos` (m, 2) within `radius` (as a k-d tree counts it: squared
    distance at most radius^2); of equally near ones the lowest index. `same_set`: the
    others are the robots themselves (a robot is not its own neighbour). `other_heading`
    is (m, 2), or (0, 2) for others without one.

    Returns (dist, x, y, closing, hx, hy, found), each (n, 4): the distance (inf where
    none), the neighbour's place in the robot's frame (x ahead, y to the left), the
    closing speed (positive when approaching), the neighbour's heading in the robot's
    frame, and whether there is one. Others are swept in order of x, so only those
    within radius in x are looked at."""
    n, m = pos.shape[0], other_pos.shape[0]
    dist = np.full((n, 4), np.inf)
    fx, fy = np.zeros((n, 4)), np.zeros((n, 4))
    closing, hx, hy = np.zeros((n, 4)), np.zeros((n, 4)), np.zeros((n, 4))
    best = np.full((n, 4), -1, dtype=np.int64)
    if n == 0 or m == 0:
        return dist, fx, fy, closing, hx, hy, best >= 0
    order = np.argsort(other_pos[:, 0])
    xs = other_pos[order, 0]
    r2 = radius * radius
    with_heading = other_heading.shape[0] == m
    for i in range(n):
        px, py = pos[i, 0], pos[i, 1]
        h0, h1 = heading[i, 0], heading[i, 1]
        for k in range(np.searchsorted(xs, px - radius), m):
            if xs[k] > px + radius:
                break
            j = order[k]
            if same_set and j == i:
                continue
            rx, ry = other_pos[j, 0] - px, other_pos[j, 1] - py
            if rx * rx + ry * ry > r2:
                continue
            d = math.hypot(rx, ry)
            x = rx * h0 + ry * h1
            y = -rx * h1 + ry * h0
            q = quadrant_of(x, y)
            if not (d < dist[i, q] or (d == dist[i, q] and j < best[i, q])):
                continue
            dist[i, q], best[i, q], fx[i, q], fy[i, q] = d, j, x, y
            if d > 0:
                dvx, dvy = other_vel[j, 0] - vel[i, 0], other_vel[j, 1] - vel[i, 1]
                closing[i, q] = -(rx * dvx + ry * dvy) / d
            else:
                closing[i, q] = 0.0
            if with_heading:
                o0, o1 = other_heading[j, 0], other_heading[j, 1]
                hx[i, q] = o0 * h0 + o1 * h1
                hy[i, q] = -o0 * h1 + o1 * h0
    return dist, fx, fy, closing, hx, hy, best >= 0


@njit(cache=True)
def _groups(junction):
    """Robots ordered by junction, lowest index first within each, and where each
    junction's group starts in that order (with len(junction) after the last)."""
    n = junction.shape[0]
    order = np.argsort(junction * n + np.arange(n))
    starts = [0]
    for k in range(1, n):
        if junction[order[k]] != junction[order[k - 1]]:
            starts.append(k)
    starts.append(n)
    return order, starts


@njit(cache=True)
def junction_foes(junction, approach, direction, eta, distance):
    """For each robot, the robot heading for the same junction from another aisle whose
    arrival is closest to its own (of equally close ones the lowest index): the gap
    eta[foe] - eta[me] (inf if none), the foe's distance (inf if none) and its side
    (+1 from our right, -1 from our left, 0 ahead or none). See observation.junction_foes."""
    n = junction.shape[0]
    gap, foe_d, side = np.full(n, np.inf), np.full(n, np.inf), np.zeros(n)
    order, starts = _groups(junction)
    for g in range(len(starts) - 1):
        for a in range(starts[g], starts[g + 1]):
            i = order[a]
            best, foe = np.inf, -1
            for b in range(starts[g], starts[g + 1]):
                j = order[b]
                if approach[j] == approach[i]:
                    continue
                d = abs(eta[j] - eta[i])
                if d < best or foe < 0:
                    best, foe = d, j
            if foe >= 0:
                gap[i] = eta[foe] - eta[i]
                foe_d[i] = distance[foe]
                rel = (direction[foe] - direction[i]) % 4
                side[i] = 1.0 if rel == 3 else (-1.0 if rel == 1 else 0.0)
    return gap, foe_d, side


@njit(cache=True)
def junction_windows(junction, approach, arrive, leave):
    """For each robot, over the robots heading for the same junction from other aisles:
    how long after its arrival the junction stays held by those arriving no later (0 if
    none), and the time from its leaving to the next later arrival (inf if none). See
    observation.junction_windows."""
    n = junction.shape[0]
    wait, slack = np.zeros(n), np.full(n, np.inf)
    order, starts = _groups(junction)
    for g in range(len(starts) - 1):
        for a in range(starts[g], starts[g + 1]):
            i = order[a]
            for b in range(starts[g], starts[g + 1]):
                j = order[b]
                if approach[j] == approach[i]:
                    continue
                if arrive[j] <= arrive[i]:
                    wait[i] = max(wait[i], max(leave[j] - arrive[i], 0.0))
                else:
                    slack[i] = min(slack[i], arrive[j] - leave[i])
    return wait, slack


@njit(cache=True, inline="always")
def _clip(x, lo, hi):
    return lo if x < lo else (hi if x > hi else x)


@njit(cache=True, error_model="numpy")
def observation_features(out, rd, rbear, rcl, rhd, od, obear, ocl, txy, front, head, through, direct,
                         speed, accel, lane, lanes, loaded, docking, dwelling, edge_left, deadline, task_start,
                         j_dist, gap, foe_d, side, time, sensor_range, max_speed, max_accel, scale, spacing, far):
    """Write observation.OBS_FEATURES of n robots into out[:, :len(OBS_FEATURES)] (float32)
    from the quantities Observer.observe gathers, scaled as observation.py documents them;
    returns each robot's distance to its target (m). One pass instead of a few hundred
    array calls."""
    n = out.shape[0]
    tdist = np.empty(n)
    for k in range(n):
        c = 0
        for q in range(4):   # the nearest robot per quadrant: distance, bearing, closing, heading
            out[k, c] = rd[k, q] / sensor_range if np.isfinite(rd[k, q]) else far
            out[k, c + 1] = rbear[k, q] / np.pi
            out[k, c + 2] = _clip(rcl[k, q] / max_speed, -far, far)
            out[k, c + 3] = rhd[k, q] / np.pi
            c += 4
        for q in range(4):   # the nearest obstacle per quadrant: distance, bearing, closing
            out[k, c] = od[k, q] / sensor_range if np.isfinite(od[k, q]) else far
            out[k, c + 1] = obear[k, q] / np.pi
            out[k, c + 2] = _clip(ocl[k, q] / max_speed, -far, far)
            c += 3
        # the target in the robot's frame
        vx, vy = txy[k, 0] - front[k, 0], txy[k, 1] - front[k, 1]
        h0, h1 = head[k, 0], head[k, 1]
        tx, ty = vx * h0 + vy * h1, -vx * h1 + vy * h0
        d = math.hypot(tx, ty)
        tdist[k] = d
        out[k, c] = tx / max(d, 1e-9) if d > 0 else 1.0
        out[k, c + 1] = ty / max(d, 1e-9) if d > 0 else 0.0
        out[k, c + 2] = _clip(d / scale, 0.0, far)
        c += 3
        for e in range(4):   # detour through each exit, in aisle lengths
            t = through[k, e]
            out[k, c + e] = _clip((t - direct[k]) / spacing, 0.0, far) if np.isfinite(t) else far
        c += 4
        out[k, c] = _clip(direct[k] / scale, 0.0, far) if np.isfinite(direct[k]) else far
        c += 1
        # the robot itself
        out[k, c] = h0
        out[k, c + 1] = h1
        out[k, c + 2] = speed[k] / max_speed
        out[k, c + 3] = _clip(accel[k] / max_accel, -2 * far, 2 * far)
        out[k, c + 4] = lane[k] / max(lanes[k] - 1, 1) if lanes[k] > 1 else 0.0
        out[k, c + 5] = 1.0 if loaded[k] else 0.0
        out[k, c + 6] = 1.0 if docking[k] else 0.0
        out[k, c + 7] = 1.0 if dwelling[k] else 0.0
        out[k, c + 8] = _clip(edge_left[k] / spacing, 0.0, far)
        out[k, c + 9] = _clip((deadline[k] - time) / (deadline[k] - task_start[k]), -1.0, 1.0)
        c += 10
        # the junction ahead and its most pressing foe
        out[k, c] = _clip(j_dist[k] / spacing, 0.0, far)
        out[k, c + 1] = _clip(gap[k] / 10.0, -far, far) if np.isfinite(gap[k]) else far
        out[k, c + 2] = _clip(foe_d[k] / spacing, 0.0, far) if np.isfinite(foe_d[k]) else far
        out[k, c + 3] = side[k]
    return tdist


@njit(cache=True)
def drive_commands(target, lane_cmd, route_cmd, speed_limit, max_speed, cap, edge, internal, lane, lanes,
                   exits, route_head, route_next, docking, acting, locked, order):
    """What control.apply_actions sends SUMO for n acting robots: the speed (the command's
    `target` within 0 and the aisle's limit, under the zone `cap`), whether to send it (not
    while SUMO docks the robot or it dwells), the lane to change to (-1: none; only on an
    aisle, not docking, not `locked`), whether to re-route, and through which slot first
    (-1: the shortest way). `exits`: (n, 4) the aisles out of each robot's junction ahead;
    `order`: (n, 4) slot of each rank for ranked route actions, or (0, 4) for compass ones.
    A robot re-routes when it is on the next aisle of its route already (it moved on), or
    chose a turn that exists and differs from its route's (unless `locked`)."""
    n = target.shape[0]
    speed = np.empty(n)
    send_speed = np.zeros(n, dtype=np.bool_)
    lane_to = np.full(n, -1, dtype=np.int64)
    reroute = np.zeros(n, dtype=np.bool_)
    first = np.full(n, -1, dtype=np.int64)
    ranked = order.shape[0] == n
    for k in range(n):
        t = target[k]
        hi = min(max_speed, speed_limit[k])
        t = 0.0 if t < 0.0 else (hi if t > hi else t)
        speed[k] = min(t, cap[k])
        send_speed[k] = acting[k] and not docking[k]
        on_aisle = acting[k] and not internal[k]
        if on_aisle and not docking[k] and not locked[k]:
            if lane_cmd[k] == 1 and lane[k] < lanes[k] - 1:
                lane_to[k] = lane[k] + 1
            elif lane_cmd[k] == 2 and lane[k] > 0:
                lane_to[k] = lane[k] - 1
        d = order[k, route_cmd[k]] if ranked else route_cmd[k]
        chosen_ok = exits[k, d] >= 0
        turn = (on_aisle and chosen_ok and route_next[k] >= 0 and route_head[k] == edge[k]
                and route_next[k] != exits[k, d] and not locked[k])
        moved_on = on_aisle and route_head[k] != edge[k]
        if turn or moved_on:
            reroute[k] = True
            first[k] = d if (turn or chosen_ok) else -1
    return speed, send_speed, lane_to, reroute, first
