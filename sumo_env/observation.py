"""Observations: the robot-centric four-quadrant features of the SPEC (paper 3.1, Figure 2),
vectorised, and `Observer`, which assembles each step's observation vector (OBS_FEATURES)
and action mask from the state arrays.

Each robot's frame has its origin at the robot and its x axis along its heading, y to its
left. Quadrant q1 is front-left (x >= 0, y >= 0), q2 rear-left, q3 rear-right, q4
front-right. For every quadrant we keep the nearest robot and the nearest obstacle within
sensor range. The nearest neighbours and the junction foes are searched by the compiled
loops of kernels.py, in a sweep along x and within each junction's group, so the cost grows
with the robots near each other, not with the square of the fleet; the occupancy patch
finds its pairs with a k-d tree (scipy's cKDTree).
"""
from __future__ import annotations

import functools

import numpy as np
from scipy.spatial import cKDTree

from sumo_env import actions as act
from sumo_env import kernels

OBS_FEATURES = (
    [f"robot_{q}_{f}" for q in ("q1", "q2", "q3", "q4") for f in ("distance", "bearing", "closing_speed", "heading")]
    + [f"obstacle_{q}_{f}" for q in ("q1", "q2", "q3", "q4") for f in ("distance", "bearing", "closing_speed")]
    + ["target_cos", "target_sin", "target_distance"]
    + [f"route_detour_{d}" for d in ("north", "east", "south", "west")] + ["route_distance"]
    + ["heading_east", "heading_north", "speed", "acceleration", "lane", "loaded", "docking",
       "dwelling", "edge_remaining", "time_left"]
    + ["junction_distance", "junction_foe_eta_gap", "junction_foe_distance", "junction_foe_side"]
)
OBS_SIZE = len(OBS_FEATURES)
FAR = 2.0           # normalised value for "nothing there" / "no way through"

QUADRANTS = ("q1_front_left", "q2_rear_left", "q3_rear_right", "q4_front_right")


quadrant_of = kernels.quadrant_of   # quadrant index 0..3 (q1..q4) of points (x, y) in a robot frame


def headings(angle_deg):
    """Unit heading vectors from SUMO angles (degrees, clockwise from north)."""
    rad = np.radians(angle_deg)
    out = np.empty(np.shape(rad) + (2,))
    out[..., 0], out[..., 1] = np.sin(rad), np.cos(rad)   # numpy's sin and cos, on the whole array
    return out


def to_frame(vec, heading):
    """Vectors in a robot frame: x along heading, y to its left."""
    hx, hy = heading[..., 0], heading[..., 1]
    return vec[..., 0] * hx + vec[..., 1] * hy, -vec[..., 0] * hy + vec[..., 1] * hx


def neighbour_pairs(pos, other_pos, radius: float, same_set: bool, trees=None):
    """Index pairs (i, j) with other_pos[j] within `radius` of pos[i], from k-d trees;
    `same_set` means the two sets are one (both orders of each pair, no self-pairs).
    `trees` are the k-d trees of pos and other_pos when the caller has them already."""
    tree, other_tree = trees or (cKDTree(pos), None)
    if same_set:
        pairs = tree.query_pairs(radius, output_type="ndarray")
        return np.concatenate([pairs[:, 0], pairs[:, 1]]), np.concatenate([pairs[:, 1], pairs[:, 0]])
    sparse = tree.sparse_distance_matrix(other_tree or cKDTree(other_pos), radius, output_type="ndarray")
    return sparse["i"].astype(np.int64), sparse["j"].astype(np.int64)


_NO_HEADING = np.zeros((0, 2))  # others without a heading (obstacles)


def nearest_per_quadrant(pos, heading, vel, other_pos, other_vel, other_heading, sensor_range,
                         same_set: bool):
    """Nearest neighbour of each robot in each quadrant.

    Returns (dist, bearing, closing, rel_heading), each of shape (n, 4): distance in m
    (inf where none), bearing in the robot frame in rad, closing speed in m/s (positive
    when approaching), the neighbour's heading relative to the robot's in rad (0 for
    obstacles, which have none). `same_set` means others are the robots themselves, so a
    robot is not its own neighbour. Of equally near neighbours the one with the lowest
    index counts. All are (n, 2) or (m, 2) float arrays. The search is
    kernels.quadrant_nearest; the angles are taken here.
    """
    dist, x, y, closing, hx, hy, found = kernels.quadrant_nearest(
        pos, heading, vel, other_pos, other_vel, _NO_HEADING if other_heading is None else other_heading,
        float(sensor_range), bool(same_set))
    # where none was found the kernel leaves x = y = hx = hy = +0, and arctan2(+0, +0) = +0
    bearing = np.arctan2(y, x)
    rel_heading = np.zeros(dist.shape) if other_heading is None else np.arctan2(hy, hx)
    return dist, bearing, closing, rel_heading


def occupancy_grid(pos, heading, other_pos, patch: int, cell: float, same_set: bool, trees=None):
    """A patch x patch grid around each robot in its own frame (x ahead, y to the left):
    1 where a neighbour's centre lies in the cell. Row 0 is the far left, column 0 the
    far rear; the robot sits in the middle cell. Shape (n, patch, patch), float32.
    `trees`: see neighbour_pairs."""
    n = len(pos)
    grid = np.zeros((n, patch, patch), dtype=np.float32)
    if n == 0 or len(other_pos) == 0:
        return grid
    reach = patch * cell * 0.5 * np.sqrt(2.0)
    i, j = neighbour_pairs(pos, other_pos, reach, same_set, trees)
    if len(i) == 0:
        return grid
    x, y = to_frame(other_pos[j] - pos[i], heading[i])
    col = np.floor(x / cell + patch / 2).astype(np.int64)
    row = np.floor(-y / cell + patch / 2).astype(np.int64)
    inside = (col >= 0) & (col < patch) & (row >= 0) & (row < patch)
    grid[i[inside], row[inside], col[inside]] = 1.0
    return grid


JUNCTION_WINDOW_FEATURES = ("junction_clear_wait", "junction_next_foe_slack")  # with junction_windows=True
# with exit_traffic=True: per route action (compass way, or rank with ranked route actions)
EXIT_TRAFFIC_FEATURES = tuple(f"exit_{k}_{f}" for f in ("occupancy", "standing") for k in range(4))
# with leg_ahead=True: the way on from the current target to the task's last station (K -> M
# while the robot heads for K, 0 once loaded), / floor scale. The shaped reward's progress is
# paid over the whole task, so without it the return ahead of a robot bound for K is not a
# function of what it observes (its Q cannot tell a short K -> M from a long one).
LEG_AHEAD_FEATURES = ("leg_ahead_distance",)
# with lane_ahead=True: the nearest robot ahead on the robot's own line of travel (centres
# closer sideways than a robot's width, so that the two would touch), distance along the
# heading / sensor range (FAR if none in range) and closing speed / max speed. The nearest
# robot per quadrant can be one in the next lane, which hides the one this robot would run into.
LANE_AHEAD_FEATURES = ("lane_ahead_distance", "lane_ahead_closing")
# with exit_room=True: per route action, the free length at the start of the lane of that exit
# a robot crosses into (the rear of the rearmost robot on it, or the aisle's length if empty,
# less a robot and its gap per robot crossing into it) / sensor range, FAR where there is no exit. A robot that enters a junction whose exit lane is
# full stands in it, in the way of every crossing: a decentralised robot must see that room.
EXIT_ROOM_FEATURES = tuple(f"exit_{k}_room" for k in range(4))
# with junction_tie=True (needs junction_windows): who goes first on a tie at the coming junction.
# Two robots that would arrive at the same moment (both standing at their stop lines, say) and
# each wait for the other wait for good; a fixed convention lets one go: across, the one driving
# east or west; head on, the one driving north or east. +1: this robot goes, -1: it yields,
# 0: no tie. A learned policy that has to find the convention from its heading and an exact
# zero in the gap between arrivals does not (README, "Learning from the teacher").
JUNCTION_TIE_FEATURES = ("junction_tie",)
# with fleet_density=True: the robots on the floor after the step (not parked waiting for an order) per
# DENSITY_LANE_M metres of its lanes, the same for every robot (about 0.04 with 8 robots on
# `paper`, 0.8 with 160, 0.9 with 1000 on `large`). The return ahead of a
# robot depends on how full the floor is, which nothing else it observes says; trained over
# fleets of 40 to 160 with it, Q still did not fit the returns at 8 and 40 robots (README,
# "Values across fleet sizes").
FLEET_DENSITY_FEATURES = ("fleet_density",)
DENSITY_LANE_M = 100.0
TIE_GAP = 1e-3   # |junction_foe_eta_gap| at most this: the two arrive at the same moment
# junction_tie's arguments in the vector (junction_clear_wait is the first feature after OBS_FEATURES)
TIE_COLUMNS = [OBS_SIZE] + [OBS_FEATURES.index(name) for name in ("junction_foe_eta_gap", "junction_foe_distance",
                                                                  "heading_east", "heading_north", "junction_foe_side")]
STANDING = 0.1   # m/s; a robot slower than this on an exit aisle counts as standing in it


def junction_tie(clear_wait, eta_gap, foe_distance, heading_east, heading_north, foe_side):
    """The junction_tie feature from observation columns (float64): +1 where the robot goes
    first on a tie with its junction foe (one from another aisle that still holds the
    junction for it, arrives at the same moment and is not on the junction yet), -1 where it
    yields, 0 where there is no tie. The yielding rule decides its ties by this too."""
    tie = (clear_wait > 0) & (np.abs(eta_gap) <= TIE_GAP) & (foe_distance > 0)
    east_west = np.abs(heading_east) > np.abs(heading_north)
    north_or_east = np.where(east_west, heading_east > 0, heading_north > 0)
    yields = np.where(foe_side != 0, ~east_west, ~north_or_east)   # of two opposite headings exactly one goes
    return np.where(tie, np.where(yields, -1.0, 1.0), 0.0)


def exit_traffic(edge, out, on_aisle_edge, on_aisle_speed, lanes, length, spacing, far=FAR):
    """How full the aisles leaving each robot's coming junction are, so that a route action
    can spread a crowd (the congestion-aware routing of Follower, Skrynnik et al. 2024).
    `edge`: (n,) the robots' aisles; `out`: the floor's (aisles, 4) exit per slot (-1 none);
    `on_aisle_edge`, `on_aisle_speed`: aisle and speed of every robot on an aisle (not inside a
    junction). Returns (occupancy, standing), each (n, 4): the robots on the exit over the
    robots it holds bumper to bumper (`lanes * length / spacing`, `spacing` a robot length
    plus its gap), and the share of them standing (0 on an empty aisle); `far` where there is
    no exit."""
    n_edges = len(length)
    count = np.bincount(on_aisle_edge, minlength=n_edges).astype(float)
    still = np.bincount(on_aisle_edge, weights=(on_aisle_speed < STANDING).astype(float), minlength=n_edges)
    holds = np.maximum(lanes * length / spacing, 1.0)
    occupancy_of = count / holds
    standing_of = np.divide(still, count, out=np.zeros(n_edges), where=count > 0)
    exits = out[edge]
    there = exits >= 0
    safe = np.where(there, exits, 0)
    return (np.where(there, occupancy_of[safe], far), np.where(there, standing_of[safe], far))


def exit_room(edge, lane, out, lane_to, lanes, rear_edge, rear_lane, rear_pos, crossing_edge, crossing_lane,
              length, spacing, far_metres, station_edge=None):
    """Per robot and exit slot, the free metres at the start of the lane it would cross into
    there: the rear of the rearmost robot on that lane (the aisle's length if none), less
    `spacing` (a robot length and its gap) for each robot crossing into it now, at least 0.
    `edge`, `lane`: (n,) the robots' aisles and lanes; `out`, `lane_to`: the floor's exits and
    the lane of each exit a lane crosses into (-1: no connection from this lane, then the
    fullest lane of the exit counts; lane 0 on `station_edge`, the aisle of each robot's
    target station, where it changes to the station lane to dock); `rear_*`: aisle, lane and
    rear position of every robot on an aisle; `crossing_*`: aisle and lane every robot inside
    a junction crosses into;
    `length`: the aisles' lengths. Returns (n, 4), at most `far_metres`, `far_metres` where
    there is no exit."""
    n_lanes = lane_to.shape[2]
    rear = np.where(np.arange(n_lanes)[None, :] < lanes[:, None], length[:, None].astype(float), np.inf)
    np.minimum.at(rear, (rear_edge, rear_lane), rear_pos)
    np.subtract.at(rear, (crossing_edge, crossing_lane), spacing)
    exits = out[edge]
    there = exits >= 0
    safe = np.where(there, exits, 0)
    into = lane_to[edge, :, np.clip(lane, 0, n_lanes - 1)]                    # (n, 4)
    if station_edge is not None:
        into = np.where(exits == station_edge[:, None], 0, into)
    room = np.where(into >= 0, rear[safe, np.maximum(into, 0)], rear[safe].min(axis=2))
    return np.where(there, np.clip(room, 0.0, far_metres), far_metres)


def earliest_arrival(distance, speed, accel, max_speed, step):
    """Seconds a robot `distance` metres from a point needs to reach it at the earliest:
    speeding up by `accel * step` each `step` up to `max_speed`, and moving each step by its
    new speed (SUMO's Euler update). A robot standing close to a junction reaches it within
    a step or two, where distance / speed says never."""
    distance, v = np.asarray(distance, dtype=float).copy(), np.asarray(speed, dtype=float).copy()
    t = np.zeros_like(distance)
    for _ in range(int(np.ceil(max_speed / max(accel * step, 1e-9)))):
        v = np.minimum(v + accel * step, max_speed)
        move = v * step
        there = (distance > 0) & (distance <= move)
        t = np.where(there, t + distance / np.maximum(v, 1e-9), np.where(distance > 0, t + step, t))
        distance = np.where(there, 0.0, distance - move)
    return t + np.maximum(distance, 0.0) / max_speed


def junction_windows(junction, approach, arrive, leave):
    """When each robot could cross the junction ahead without meeting a robot from another
    aisle: every robot holds the junction from its arrival to when its rear has left it
    (`arrive`, `leave`: (n,) s from now; 0 arrival while on it). Returns (wait, slack), each
    (n,): how long after our arrival the junction stays held by robots from other aisles
    that arrive no later than us (0: clear when we get there), and the time between our
    leaving and the next such robot's arrival after us (inf if none; negative: it arrives
    while we would still be on the junction). Pairs are formed within each junction's
    group only (kernels.junction_windows), so the cost grows with the robots that meet."""
    return kernels.junction_windows(np.asarray(junction, dtype=np.int64), np.asarray(approach, dtype=np.int64),
                                    np.asarray(arrive, dtype=float), np.asarray(leave, dtype=float))


def junction_foes(junction, approach, direction, eta, distance):
    """For each robot, the most pressing other robot heading for the same junction from
    another aisle (or already on it): the one whose arrival time is closest to its own
    (of equally close ones the lowest index).

    junction, approach, direction: (n,) int arrays: the next junction, the edge a robot
    arrives by (unique per robot when it is on the junction already) and its compass
    direction (0 N, 1 E, 2 S, 3 W); eta, distance: (n,) seconds and metres to the junction.
    Returns (eta_gap, foe_distance, side), each (n,): the foe's arrival minus our own in s
    (inf if no foe), its distance to the junction in m (inf if none), and +1 if it comes from
    our right, -1 from our left, 0 from ahead or none. Pairs are formed within each
    junction's group only (kernels.junction_foes), so the cost grows with the robots that
    meet, not with n^2.
    """
    return kernels.junction_foes(np.asarray(junction, dtype=np.int64), np.asarray(approach, dtype=np.int64),
                                 np.asarray(direction, dtype=np.int64), np.asarray(eta, dtype=float),
                                 np.asarray(distance, dtype=float))


class Observer:
    """Each step's observations of the robots still on the floor: the OBS_FEATURES vector
    (plus the occupancy patch, if asked for) and the action mask, from the state arrays.
    Keeps what the paper reward reads from it: the nearest robot and obstacle distances
    and the distance to the target, of the robots last observed."""

    def __init__(self, floor, layout, sensor_range: float, occupancy_patch: int, patch_cell: float,
                 action_type: str, mask_key: str, route_actions: str = "compass", junction_windows: bool = False,
                 exit_traffic: bool = False, leg_ahead: bool = False, lane_ahead: bool = False,
                 exit_room: bool = False, step_length: float = 1.0, junction_tie: bool = False,
                 fleet_density: bool = False):
        self.exit_traffic, self.leg_ahead, self.lane_ahead, self.exit_room = exit_traffic, leg_ahead, lane_ahead, exit_room
        self.junction_tie, self.fleet_density = junction_tie, fleet_density
        # fleet_density's denominator: the floor's lanes, in DENSITY_LANE_M
        self.lane_units = max(float(np.sum(floor.lanes * floor.length)) / DENSITY_LANE_M, 1e-9)
        self.floor, self.layout, self.sensor_range = floor, layout, sensor_range
        self.step_length = step_length   # s a step: how far a robot can get before the next one
        self.occupancy_patch, self.patch_cell = occupancy_patch, patch_cell
        self.action_type, self.mask_key = action_type, mask_key
        self.route_actions = route_actions
        self.route_order = None  # ranked route actions: (robots, 4) slot of each rank, as last observed
        self.junction_windows = junction_windows
        # junction windows: the longest crossing of each junction, and each robot's odometer
        # when it entered the junction it is on (to tell how much of the crossing is left)
        self.junction_span = np.zeros(len(floor.node_ids))
        np.maximum.at(self.junction_span, floor.to_node, floor.via.max(axis=1))
        self._was_internal = self._entry_odometer = None
        self.station_xy = np.array([floor.stations[name].xy for name in floor.station_names], dtype=float)
        self._obstacle_cache = None
        self.last_nearest = self.last_target_distance = None

    def _geometry(self, st, idx):
        head = headings(st["angle"][idx])
        front, centre, vel = kernels.body_frames(st["x"], st["y"], st["speed"], idx, head,
                                                 float(self.layout.robot.length))
        return head, front, centre, vel

    def _neighbours(self, st, obstacles, idx):
        """Quadrant features of robots `idx` (every robot still on the floor) against each
        other and against the obstacles."""
        head, front, centre, vel = self._geometry(st, idx)
        rob = nearest_per_quadrant(centre, head, vel, centre, vel, head, self.sensor_range, same_set=True)
        obs_xy, _, still = self._obstacles(obstacles)
        obs = nearest_per_quadrant(centre, head, vel, obs_xy, still, None,
                                   self.sensor_range, same_set=False)
        return head, front, centre, vel, rob, obs

    def _obstacles(self, obstacles):
        """(centres, k-d tree or None if there are none, zero velocities) of the parked
        obstacles, computed once per obstacle placement."""
        if self._obstacle_cache is None or self._obstacle_cache[0] is not obstacles:
            fl = self.floor
            pts = [fl.lane_point(e, lane, pos - 0.5) for _, e, lane, pos in fl.obstacle_places(obstacles)]
            xy = np.array(pts).reshape(-1, 2)
            self._obstacle_cache = (obstacles, (xy, cKDTree(xy) if len(xy) else None, np.zeros_like(xy)))
        return self._obstacle_cache[1]

    def _windows(self, st, idx, node, approach, internal, distance):
        """junction_windows for robots `idx` (`distance`: m to the junction ahead): each
        holds its junction from its earliest arrival until, at its earliest, its rear has left
        (the junction's longest crossing plus a robot length, less what it has crossed
        already); one on the junction holds it until its rear has left at its speed (at least
        0.1 m/s; at most 60 s). At its speed a robot standing before a junction never
        arrives; it can be on it within a step or two."""
        n_all = len(st["speed"])
        if self._was_internal is None or len(self._was_internal) != n_all:
            self._was_internal, self._entry_odometer = np.zeros(n_all, dtype=bool), np.zeros(n_all)
        odometer = st["odometer"][idx]
        entered = internal & ~self._was_internal[idx]
        self._entry_odometer[idx[entered]] = odometer[entered]
        self._was_internal[idx] = internal
        crossed = np.where(internal, odometer - self._entry_odometer[idx], 0.0)
        left = np.maximum(self.junction_span[node] + self.layout.robot.length - crossed, 0.0)
        rb, v = self.layout.robot, st["speed"][idx]
        at_best = functools.partial(earliest_arrival, speed=v, accel=float(rb.accel), max_speed=float(rb.max_speed),
                                    step=self.step_length)
        to_go = np.where(internal, 0.0, distance)
        arrive = np.where(internal, 0.0, at_best(to_go))
        leave = np.where(internal, np.minimum(left / np.maximum(v, 0.1), 60.0), at_best(to_go + left))
        return junction_windows(node, approach, arrive, leave)

    def observe(self, st: dict, fleet, obstacles, time: float, idx, kept_out, zones=None, view=None,
                ended=()) -> dict:
        """{agent: {"observation": vector, mask key: mask}} for robots `idx`; with the
        shield's `zones`, their ZONE_FEATURES follow OBS_FEATURES. `view`: Fleet.phases(idx),
        when the caller has it; `ended`: the robots of `idx` whose task ended this step (they
        leave the floor with this observation). `kept_out` (per robot of the fleet): the robots the shield
        keeps out of the station lane, whose lane moves the masks restrict (station_lanes.py)."""
        fl, rb = self.floor, self.layout.robot
        if len(idx) == 0:
            return {}
        head, front, centre, vel, (rd, rbear, rcl, rhd), (od, obear, ocl, _) = self._neighbours(st, obstacles, idx)
        view = fleet.phases(idx) if view is None else view
        targets = view["target"]
        edge, pos = st["edge"][idx], st["pos"][idx]
        through, direct = fleet.routes.toward(targets, edge, pos)
        # who else is heading for the junction ahead, from another aisle (or is on it)
        internal = st["internal"][idx]
        edge_left, j_dist, approach, eta, node = kernels.junction_ahead(
            idx, edge, pos, st["internal"], st["speed"], fl.length, fl.from_node, fl.to_node)
        gap, foe_d, side = junction_foes(node, approach, fl.direction[edge], eta, j_dist)
        p = self.occupancy_patch
        extra = ((len(JUNCTION_WINDOW_FEATURES) if self.junction_windows else 0) + (2 if zones is not None else 0)
                 + (len(EXIT_TRAFFIC_FEATURES) if self.exit_traffic else 0)
                 + (len(LEG_AHEAD_FEATURES) if self.leg_ahead else 0)
                 + (len(LANE_AHEAD_FEATURES) if self.lane_ahead else 0)
                 + (len(EXIT_ROOM_FEATURES) if self.exit_room else 0)
                 + (len(JUNCTION_TIE_FEATURES) if self.junction_tie else 0)
                 + (len(FLEET_DENSITY_FEATURES) if self.fleet_density else 0))
        vec = np.empty((len(idx), OBS_SIZE + extra + 2 * p * p), dtype=np.float32)
        # OBS_FEATURES in one compiled pass: distances in sensor ranges, bearings and headings
        # in half-turns, speeds in max speeds, the target and the detour through each exit in
        # floor scales and aisle lengths (FAR where there is nothing or no way), the robot's
        # own state, and the junction ahead with its most pressing foe
        dwelling, docking = view["dwelling"], view["docking"]
        sp = self.layout.spacing
        self.last_target_distance, near_robot, near_obstacle = kernels.observation_features(
            vec, idx, rd, rbear, rcl, rhd, od, obear, ocl, self.station_xy, targets, front, head, through, direct,
            st["speed"], st["accel"], st["lane"], fl.lanes, edge, view["loaded"], docking, dwelling, edge_left,
            fleet.deadlines, fleet.task_start, j_dist, gap, foe_d, side, float(time), self.sensor_range,
            float(rb.max_speed), float(rb.accel), float(fl.scale), float(sp), FAR)
        self.last_nearest = (near_robot, near_obstacle)
        col = OBS_SIZE
        if self.junction_windows:
            wait, slack = self._windows(st, idx, node, approach, internal, j_dist)
            vec[:, col] = np.clip(wait / 10.0, 0, FAR)
            vec[:, col + 1] = np.where(np.isfinite(slack), np.clip(slack / 10.0, -FAR, FAR), FAR)
            col += 2
        if zones is not None:
            vec[:, col:col + 2] = zones.features(idx, time)
            col += 2
        route_ok = fl.out[edge] >= 0
        if self.exit_traffic or self.route_actions in act.BALANCED_RANKS:
            # on an aisle, not parked for want of an order (a SUMO parking stop leaves the lane free)
            counted = ~internal & ~view["waiting"]
            occupancy, standing = exit_traffic(edge, fl.out, edge[counted], st["speed"][idx[counted]], fl.lanes,
                                               fl.length, float(rb.length + rb.min_gap))
        if self.route_actions in act.BALANCED_RANKS:
            order = act.balanced_exits(through, route_ok, fl.direction[edge], occupancy * (1.0 + standing),
                                       act.BALANCE_TIE * sp)
        else:
            order = act.ranked_exits(through, route_ok, fl.direction[edge]) if self.route_actions != "compass" else None
        if self.exit_traffic:   # by route action: compass slot, or rank
            if order is not None:
                occupancy, standing = (np.take_along_axis(a, order, axis=1) for a in (occupancy, standing))
            vec[:, col:col + 4], vec[:, col + 4:col + 8] = occupancy, standing
            col += 8
        if self.leg_ahead:
            vec[:, col] = np.where(view["loaded"], 0.0, fleet.leg_distances[idx] / float(fl.scale))
            col += 1
        if self.lane_ahead:
            ahead, closing = kernels.lane_ahead(centre, head, vel, float(self.sensor_range), float(rb.width))
            vec[:, col] = np.where(np.isfinite(ahead), ahead / self.sensor_range, FAR)
            vec[:, col + 1] = np.clip(closing / float(rb.max_speed), -FAR, FAR)
            col += 2
        if self.exit_room:   # by route action: compass slot, or rank
            live = np.zeros(len(st["edge"]), dtype=bool)
            live[idx] = True   # robots on the floor after this step (not ended in it) and
            live[list(ended)] = False
            live &= (st["edge"] >= 0) & ~st["off_lane"]   # not parked off the aisle: on it, or crossing into one
            aisle, crossing = live & ~st["internal"], live & st["internal"] & (st["into_lane"] >= 0)
            room = exit_room(edge, st["lane"][idx], fl.out, fl.lane_to, fl.lanes, st["edge"][aisle], st["lane"][aisle],
                             st["pos"][aisle] - float(rb.length), st["edge"][crossing], st["into_lane"][crossing],
                             fl.length, float(rb.length + rb.min_gap), FAR * self.sensor_range,
                             fleet.station_edge[targets])
            if order is not None:
                room = np.take_along_axis(room, order, axis=1)
            vec[:, col:col + 4] = room / self.sensor_range
            col += 4
        if self.junction_tie:   # from the columns just written (clear_wait first of the windows), as the rule reads them
            vec[:, col] = junction_tie(*vec[:, TIE_COLUMNS].astype(np.float64).T)
            col += 1
        if self.fleet_density:
            leaving = np.isin(idx, np.fromiter(ended, dtype=np.int64, count=len(ended)))   # ended in this step
            on_floor = np.count_nonzero(~np.asarray(view["waiting"], dtype=bool) & ~leaving)
            vec[:, col] = on_floor / self.lane_units
            col += 1
        if p:
            # the local occupancy grid (robots, obstacles), flattened after the features
            c = self.patch_cell
            xy, obstacle_tree, _ = self._obstacles(obstacles)
            trees = (cKDTree(centre), obstacle_tree)
            grids = [occupancy_grid(centre, head, centre, p, c, same_set=True, trees=trees),
                     occupancy_grid(centre, head, xy, p, c, same_set=False, trees=trees)]
            vec[:, col:] = np.stack(grids, axis=1).reshape(len(idx), -1)

        if order is not None:  # the mask and the actions by rank (actions.ranked_exits)
            if self.route_order is None or len(self.route_order) < len(fleet.names):
                self.route_order = np.tile(np.arange(4), (len(fleet.names), 1))
            route_ok = np.take_along_axis(route_ok, order, axis=1)
            if self.route_actions in act.RANK_0_ONLY:   # only rank 0, and every rank means it
                route_ok[:, 1:] = False
                order = np.repeat(order[:, :1], 4, axis=1)
            self.route_order[idx] = order
        if self.action_type == "discrete":   # actions.masks, compiled
            mask = kernels.discrete_masks(idx, edge, st["lane"], st["internal"], fl.lanes, docking, dwelling, route_ok,
                                          kept_out)
        else:
            mask = route_ok.astype(np.int8)
        names, key = fleet.names, self.mask_key
        return {names[i]: {"observation": v, key: m} for i, v, m in zip(idx.tolist(), vec, mask)}
