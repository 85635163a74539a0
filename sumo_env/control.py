"""Applying the robots' actions in SUMO: the commanded speed, lane change and turn at the
coming junction (see actions.py for how an action encodes them).

Vectorised over the robots that act; SUMO is called only for the robots whose command
changes something (a lane change, a new route), plus one setSpeed per driving robot.
"""
from __future__ import annotations

import numpy as np

from sumo_env import actions as act


def apply_actions(simulation, fleet, st: dict, live: np.ndarray, actions: dict, action_type: str, zones=None,
                  route_order=None):
    """Send `actions` (agent name -> action) of the live robots to SUMO, before the step.
    Robots dwelling at a station do nothing; those being docked keep SUMO's speed. Under
    the shield's `zones`, a speed is never above the robot's zone cap, and a robot whose
    turn is locked (it holds the junction ahead) keeps its route. With ranked route
    actions, `route_order` (robots, 4) gives the slot of each rank, as last observed."""
    sim, fl, robots, names = simulation.sumo, simulation.floor, fleet.robots, fleet.names
    rb, step_length = fleet.layout.robot, simulation.step_length
    agents = [names[i] for i in live.tolist() if names[i] in actions]
    idx = np.array([fleet.robot_index[a] for a in agents], dtype=np.int64)
    if len(idx) == 0:
        return
    raw = [actions[a] for a in agents]
    route_ok = fl.out[st["edge"][idx]] >= 0
    order = route_order[idx] if route_order is not None else None
    if action_type == "discrete":
        speed_cmd, lane_cmd, route_cmd = act.decode(np.array(raw))
        v = st["speed"][idx]
        # 0 accelerate, 1 hold, 2 decelerate, otherwise stop (brake at full deceleration)
        target = np.where(speed_cmd == 0, v + rb.accel * step_length,
                          np.where(speed_cmd == 1, v, np.where(speed_cmd == 2, v - rb.decel * step_length,
                                                               v - 2 * rb.decel * step_length)))
    else:
        frac, lane_cmd, route_cmd = act.decode_continuous(
            np.stack(raw), route_ok if order is None else np.take_along_axis(route_ok, order, axis=1))
        v = st["speed"][idx]
        target = v + np.where(frac >= 0, frac * rb.accel, frac * rb.decel) * step_length
    target = np.clip(target, 0.0, np.minimum(rb.max_speed, fl.speed[st["edge"][idx]]))
    view = fleet.phases(idx)
    docking, acting = view["docking"], ~view["dwelling"]
    set_speed = sim.vehicle.setSpeed
    if zones is not None:
        cap = zones.cap[idx]
        target = np.minimum(target, cap)
        zones.cap_docking(set_speed, agents, idx, docking & acting, cap)
    # speed: every acting robot but those SUMO is docking (see Fleet.docking)
    speeds = target.tolist()
    for k in np.flatnonzero(acting & ~docking).tolist():
        set_speed(agents[k], speeds[k])
    # lanes and routes only on an aisle, not while crossing a junction
    on_aisle = acting & ~st["internal"][idx]
    lane, lanes = st["lane"][idx], fl.lanes[st["edge"][idx]]
    left = on_aisle & ~docking & (lane_cmd == 1) & (lane < lanes - 1)
    right = on_aisle & ~docking & (lane_cmd == 2) & (lane > 0)
    if zones is not None:  # a robot holding the junction ahead keeps its lane, too
        keep = zones.locked(idx, st["edge"][idx])
        left, right = left & ~keep, right & ~keep
    for k in np.flatnonzero(left | right):
        sim.vehicle.changeLane(agents[k], int(lane[k] + (1 if left[k] else -1)), step_length)
    edge = st["edge"][idx]
    head, after = fleet.arrays.route_head[idx], fleet.arrays.route_next[idx]
    d = route_cmd.astype(np.int64)
    if order is not None:  # rank -> slot
        d = order[np.arange(len(idx)), d]
    chosen_ok = route_ok[np.arange(len(idx)), d]
    turn = on_aisle & chosen_ok & (after >= 0) & (head == edge) & (after != fl.out[edge, d])
    if zones is not None:
        turn &= ~zones.locked(idx, edge)
    moved_on = on_aisle & (head != edge)  # the robot is on the next aisle: re-plan from where it is
    for k in np.flatnonzero(turn | moved_on):
        r = robots[idx[k]]
        first = int(d[k]) if (turn[k] or chosen_ok[k]) else None
        simulation.set_route(r, fleet.routes.path(fleet.target_index(r), int(edge[k]), first_direction=first))
