"""The step's loops compiled with numba: the observation's searches over pairs of robots
and its feature vector, the commands control.py sends, and the per-robot passes between
them (each robot's frame, its way to the target, the junction ahead, the action masks, the
phase view the layers read, and the copy of SUMO's state into the state arrays).

Every step each robot looks for its nearest neighbour in each quadrant and for the robots
heading for its junction from other aisles, and its observation and command are formed
from a few dozen per-robot quantities. In numpy each of these is one array pass or a
dozen (pairs, sorts, scatters, fancy indexing), whose fixed cost of microseconds a call is
most of a step at small fleets; compiled, one loop over the robots or pairs does it. The
kernels take the fleet-wide state arrays with the robots' indices, so that nothing is
gathered for them first.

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


@njit(cache=True, inline="always")
def _within_x(xs, px, radius):
    """The slice of the sorted `xs` within `radius` of px: the places a sweep in x looks at."""
    return np.searchsorted(xs, px - radius), np.searchsorted(xs, px + radius, side="right")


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
    xs, ys = other_pos[order, 0], other_pos[order, 1]   # the others' places in sweep order, contiguous
    r2 = radius * radius
    with_heading = other_heading.shape[0] == m
    for i in range(n):
        px, py = pos[i, 0], pos[i, 1]
        h0, h1 = heading[i, 0], heading[i, 1]
        for k in range(*_within_x(xs, px, radius)):
            rx, ry = xs[k] - px, ys[k] - py
            if rx * rx + ry * ry > r2:
                continue
            j = order[k]
            if same_set and j == i:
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
def lane_ahead(pos, heading, vel, radius, half_width):
    """For each robot (pos, heading, vel: (n, 2)), the nearest other robot ahead of it on
    its line of travel: centre less than `half_width` to either side of that line, at most
    `radius` ahead. Returns its distance ahead along the heading (inf if none) and the
    closing speed along it (positive when approaching). Swept in order of x, as
    quadrant_nearest does."""
    n = pos.shape[0]
    ahead, closing = np.full(n, np.inf), np.zeros(n)
    if n < 2:
        return ahead, closing
    order = np.argsort(pos[:, 0])
    xs = pos[order, 0]
    for i in range(n):
        px, py = pos[i, 0], pos[i, 1]
        h0, h1 = heading[i, 0], heading[i, 1]
        for k in range(*_within_x(xs, px, radius)):
            j = order[k]
            if j == i:
                continue
            rx, ry = pos[j, 0] - px, pos[j, 1] - py
            x = rx * h0 + ry * h1
            y = -rx * h1 + ry * h0
            if x <= 0 or x > radius or abs(y) >= half_width or x >= ahead[i]:
                continue
            ahead[i] = x
            closing[i] = (vel[i, 0] - vel[j, 0]) * h0 + (vel[i, 1] - vel[j, 1]) * h1
    return ahead, closing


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
def observation_features(out, idx, rd, rbear, rcl, rhd, od, obear, ocl, station_xy, targets, front, head,
                         through, direct, speed, accel, lane, lanes, edge, loaded, docking, dwelling, edge_left,
                         deadline, task_start, j_dist, gap, foe_d, side, time, sensor_range, max_speed, max_accel,
                         scale, spacing, far):
    """Write observation.OBS_FEATURES of robots `idx` into out[:, :len(OBS_FEATURES)]
    (float32) from the quantities Observer.observe gathers, scaled as observation.py
    documents them (`speed`, `accel`, `lane`, `deadline` and `task_start` are per robot of
    the fleet, `lanes` per aisle, `station_xy` per station; the rest per robot of `idx`).
    Returns each robot's distance to its target (m) and to its nearest robot and nearest
    obstacle (inf: none in range). One pass instead of a few hundred array calls."""
    n = out.shape[0]
    tdist, near_robot, near_obstacle = np.empty(n), np.empty(n), np.empty(n)
    for k in range(n):
        i = idx[k]
        near_robot[k] = min(min(rd[k, 0], rd[k, 1]), min(rd[k, 2], rd[k, 3]))
        near_obstacle[k] = min(min(od[k, 0], od[k, 1]), min(od[k, 2], od[k, 3]))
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
        vx, vy = station_xy[targets[k], 0] - front[k, 0], station_xy[targets[k], 1] - front[k, 1]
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
        out[k, c + 2] = speed[i] / max_speed
        out[k, c + 3] = _clip(accel[i] / max_accel, -2 * far, 2 * far)
        nl = lanes[edge[k]]
        out[k, c + 4] = lane[i] / max(nl - 1, 1) if nl > 1 else 0.0
        out[k, c + 5] = 1.0 if loaded[k] else 0.0
        out[k, c + 6] = 1.0 if docking[k] else 0.0
        out[k, c + 7] = 1.0 if dwelling[k] else 0.0
        out[k, c + 8] = _clip(edge_left[k] / spacing, 0.0, far)
        out[k, c + 9] = _clip((deadline[i] - time) / (deadline[i] - task_start[i]), -1.0, 1.0)
        c += 10
        # the junction ahead and its most pressing foe
        out[k, c] = _clip(j_dist[k] / spacing, 0.0, far)
        out[k, c + 1] = _clip(gap[k] / 10.0, -far, far) if np.isfinite(gap[k]) else far
        out[k, c + 2] = _clip(foe_d[k] / spacing, 0.0, far) if np.isfinite(foe_d[k]) else far
        out[k, c + 3] = side[k]
    return tdist, near_robot, near_obstacle


@njit(cache=True)
def discrete_targets(command, speed, idx, up, down, stop):
    """The speed each discrete `command` of robots `idx` asks for (0 accelerate: + `up`,
    1 hold, 2 decelerate: - `down`, 3 stop: - `stop`, all m/s in one step), with its lane
    and route parts (actions.decode)."""
    n = idx.shape[0]
    target = np.empty(n)
    lane_cmd, route_cmd = np.empty(n, dtype=np.int64), np.empty(n, dtype=np.int64)
    for k in range(n):
        c, v = command[k], speed[idx[k]]
        s = c // 12
        lane_cmd[k], route_cmd[k] = (c // 4) % 3, c % 4
        target[k] = v + up if s == 0 else (v if s == 1 else (v - down if s == 2 else v - stop))
    return target, lane_cmd, route_cmd


@njit(cache=True)
def drive_commands(target, lane_cmd, route_cmd, idx, edge, speed_limit, max_speed, cap, internal, lane, lanes,
                   exits, route_head, route_next, docking, acting, locked, order, kept_out, let_in):
    """What control.apply_actions sends SUMO for robots `idx` (on aisles `edge`): the speed
    (the command's `target` within 0 and the aisle's limit, under the zone `cap`), whether
    to send it (not while SUMO docks the robot or it dwells), the lane to change to (-1:
    none; only on an aisle, not docking, not `locked`), whether to re-route, and through
    which slot first (-1: the shortest way). `cap`, `internal`, `lane`, `route_head` and
    `route_next` are per robot of the fleet; `speed_limit`, `lanes` and `exits` (the four
    aisles out of its junction ahead) per aisle; the rest per robot of `idx`. `order`:
    (n, 4) slot of each rank for ranked route actions, or (0, 4) for compass ones. A robot
    re-routes when it is on the next aisle of its route already (it moved on), or chose a
    turn that exists and differs from its route's (unless `locked`). A robot `kept_out` of
    the station lane (per robot of the fleet, station_lanes.py) moves left from lane 0
    whatever it asked, and not right from lane 1; a robot `let_in` to it to leave a
    gridlock (the same) moves one lane right whatever it asked."""
    n = target.shape[0]
    speed = np.empty(n)
    send_speed = np.zeros(n, dtype=np.bool_)
    lane_to = np.full(n, -1, dtype=np.int64)
    reroute = np.zeros(n, dtype=np.bool_)
    first = np.full(n, -1, dtype=np.int64)
    ranked = order.shape[0] == n
    for k in range(n):
        i, e = idx[k], edge[k]
        t = target[k]
        hi = min(max_speed, speed_limit[e])
        t = 0.0 if t < 0.0 else (hi if t > hi else t)
        speed[k] = min(t, cap[i])
        send_speed[k] = acting[k] and not docking[k]
        on_aisle = acting[k] and not internal[i]
        if on_aisle and not docking[k] and not locked[k]:
            if kept_out[i] and lane[i] == 0 and lanes[e] > 1:
                lane_to[k] = 1
            elif let_in[i] and lane[i] > 0:
                lane_to[k] = lane[i] - 1
            elif lane_cmd[k] == 1 and lane[i] < lanes[e] - 1:
                lane_to[k] = lane[i] + 1
            elif lane_cmd[k] == 2 and lane[i] > 0 and not (kept_out[i] and lane[i] == 1):
                lane_to[k] = lane[i] - 1
        d = order[k, route_cmd[k]] if ranked else route_cmd[k]
        chosen_ok = exits[e, d] >= 0
        head, nxt = route_head[i], route_next[i]
        turn = on_aisle and chosen_ok and nxt >= 0 and head == e and nxt != exits[e, d] and not locked[k]
        moved_on = on_aisle and head != e
        if turn or moved_on:
            reroute[k] = True
            first[k] = d if (turn or chosen_ok) else -1
    return speed, send_speed, lane_to, reroute, first


@njit(cache=True)
def body_frames(x, y, speed, idx, head, length):
    """Front (SUMO's position), body centre and velocity, each (n, 2), of robots `idx`
    with headings `head` (n, 2); the centre lies half a robot `length` behind the front."""
    n = idx.shape[0]
    front, centre, vel = np.empty((n, 2)), np.empty((n, 2)), np.empty((n, 2))
    for k in range(n):
        i = idx[k]
        front[k, 0], front[k, 1] = x[i], y[i]
        for c in range(2):
            centre[k, c] = front[k, c] - head[k, c] * length / 2
            vel[k, c] = head[k, c] * speed[i]
    return front, centre, vel


@njit(cache=True)
def toward(cost, route_cost, station, edge, pos, out, blocked, length, via, station_edge, station_end):
    """floor.Routes.toward for n robots: the way to station[k] through each exit at the end
    of edge[k] by route_cost ((n, 4) m; inf where no aisle or blocked), and the distance to
    it by cost (straight on if it lies ahead on this aisle)."""
    n = edge.shape[0]
    through, direct = np.empty((n, 4)), np.empty(n)
    for k in range(n):
        s, e, p = station[k], edge[k], pos[k]
        best = np.inf
        for d in range(4):
            g = out[e, d]
            through[k, d] = np.inf
            if g >= 0 and not blocked[g]:
                rest = (length[e] - p) + via[e, d]
                through[k, d] = rest + route_cost[s, g]
                best = min(best, rest + cost[s, g])
        end = station_end[s]
        direct[k] = max(end - p, 0.0) if (e == station_edge[s] and p <= end + 0.5) else best
    return through, direct


@njit(cache=True)
def junction_ahead(idx, edge, pos, internal, speed, length, from_node, to_node):
    """The junction ahead of robots `idx` (on aisle edge[k] at pos[k]; `internal`, `speed`
    per robot of the fleet): the aisle left to it (m), the distance to it (0 when on it),
    the aisle it is approached by (-1 - i when robot i is on it already, so unique), the
    time to reach it at the present speed (at least 0.1 m/s, at most 600 s) and the junction."""
    n = idx.shape[0]
    edge_left, j_dist, eta = np.empty(n), np.empty(n), np.empty(n)
    approach, node = np.empty(n, dtype=np.int64), np.empty(n, dtype=np.int64)
    for k in range(n):
        i, e = idx[k], edge[k]
        edge_left[k] = length[e] - pos[k]
        on = internal[i]
        j_dist[k] = 0.0 if on else edge_left[k]
        approach[k] = -1 - i if on else e
        eta[k] = min(j_dist[k] / max(speed[i], 0.1), 600.0)
        node[k] = from_node[e] if on else to_node[e]
    return edge_left, j_dist, approach, eta, node


@njit(cache=True)
def discrete_masks(idx, edge, lane, internal, lanes, docking, dwelling, route_ok, kept_out):
    """actions.masks of robots `idx` (on aisles `edge`), compiled: (n, 48) int8, 1 where the
    speed command, the lane move and the route are allowed (speed index * 12 + lane * 4 +
    route). A lane move needs the robot on an aisle, not docking or dwelling, and a lane
    that way; only "accelerate" is allowed while docking or dwelling (SUMO brakes then). A
    robot `kept_out` of the station lane may not move right from lane 1 (in lane 0 the
    shield moves it left whatever it asks, like a speed cap: station_lanes.py). `lane`,
    `internal` and `kept_out` are per robot of the fleet, `lanes` per aisle."""
    n = idx.shape[0]
    m = np.zeros((n, 48), dtype=np.int8)
    for k in range(n):
        i = idx[k]
        free = not docking[k] and not dwelling[k]
        changeable = free and not internal[i]
        left_ok = changeable and lane[i] < lanes[edge[k]] - 1
        right_ok = changeable and lane[i] > 0 and not (kept_out[i] and lane[i] == 1)
        for s in range(4):
            if s > 0 and not free:
                break
            for ln in range(3):
                if (ln == 1 and not left_ok) or (ln == 2 and not right_ok):
                    continue
                for r in range(4):
                    if route_ok[k, r]:
                        m[k, s * 12 + ln * 4 + r] = 1
    return m


@njit(cache=True)
def store_state(rows, xy, numbers, x, y, angle, speed, accel, odometer, pos, lane):
    """Simulation.read_state's copy into the state arrays: robot rows[k] gets its position
    xy[k] and numbers[:, k] = (angle, speed, accel, odometer, lane position, lane index)."""
    for k in range(rows.shape[0]):
        i = rows[k]
        x[i], y[i] = xy[k, 0], xy[k, 1]
        angle[i], speed[i], accel[i] = numbers[0, k], numbers[1, k], numbers[2, k]
        odometer[i], pos[i], lane[i] = numbers[3, k], numbers[4, k], np.int64(numbers[5, k])


@njit(cache=True)
def phase_view(idx, phase, docking, stations_of, loaded_of, dwelling_of, finished_of, waiting_code):
    """Fleet.phases in one pass: per robot of `idx`, whether it is loaded, dwelling, being
    docked, done (off its task), waiting for an order, and its target station (the pick-up
    until it is loaded, then the drop-off); `*_of` are per phase code."""
    n = idx.shape[0]
    loaded, dwelling, docked = np.empty(n, np.bool_), np.empty(n, np.bool_), np.empty(n, np.bool_)
    done, waiting, target = np.empty(n, np.bool_), np.empty(n, np.bool_), np.empty(n, np.int64)
    for k in range(n):
        i = idx[k]
        p = phase[i]
        loaded[k], dwelling[k], docked[k] = loaded_of[p], dwelling_of[p], docking[i]
        done[k], waiting[k] = finished_of[p], p == waiting_code
        target[k] = stations_of[i, 1 if loaded[k] else 0]
    return loaded, dwelling, docked, done, waiting, target
