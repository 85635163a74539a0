"""Applying the robots' actions in SUMO: the commanded speed, lane change and turn at the
coming junction (see actions.py for how an action encodes them).

The commands are formed for all robots that act in one compiled pass
(kernels.drive_commands); SUMO is called only for the robots whose command changes
something (a lane change, a new route), plus one setSpeed per driving robot.
"""
from __future__ import annotations

import numpy as np

from sumo_env import actions as act
from sumo_env import kernels

_NO_ORDER = np.zeros((0, 4), dtype=np.int64)  # compass route actions: no rank order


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
    order = route_order[idx] if route_order is not None else None
    if action_type == "discrete":
        speed_cmd, lane_cmd, route_cmd = act.decode(np.array(raw))
        v = st["speed"][idx]
        # 0 accelerate, 1 hold, 2 decelerate, otherwise stop (brake at full deceleration)
        target = np.where(speed_cmd == 0, v + rb.accel * step_length,
                          np.where(speed_cmd == 1, v, np.where(speed_cmd == 2, v - rb.decel * step_length,
                                                               v - 2 * rb.decel * step_length)))
    else:
        route_ok = fl.out[st["edge"][idx]] >= 0
        frac, lane_cmd, route_cmd = act.decode_continuous(
            np.stack(raw), route_ok if order is None else np.take_along_axis(route_ok, order, axis=1))
        v = st["speed"][idx]
        target = v + np.where(frac >= 0, frac * rb.accel, frac * rb.decel) * step_length
    edge = st["edge"][idx]
    view = fleet.phases(idx)
    docking, acting = view["docking"], ~view["dwelling"]
    cap = zones.cap[idx] if zones is not None else np.full(len(idx), np.inf)
    locked = zones.locked(idx, edge) if zones is not None else np.zeros(len(idx), dtype=bool)
    speed, send_speed, lane_to, reroute, first = kernels.drive_commands(
        target, lane_cmd, route_cmd.astype(np.int64), fl.speed[edge], float(rb.max_speed), cap, edge,
        st["internal"][idx], st["lane"][idx], fl.lanes[edge], fl.out[edge], fleet.arrays.route_head[idx],
        fleet.arrays.route_next[idx], docking, acting, locked, order if order is not None else _NO_ORDER)
    set_speed = sim.vehicle.setSpeed
    if zones is not None:   # robots SUMO docks get the cap through setSpeed
        zones.cap_docking(set_speed, agents, idx, docking & acting, cap)
    # speed: every acting robot but those SUMO is docking (see Fleet.docking)
    speeds = speed.tolist()
    for k in np.flatnonzero(send_speed).tolist():
        set_speed(agents[k], speeds[k])
    # lanes and routes only on an aisle, not while crossing a junction
    for k in np.flatnonzero(lane_to >= 0).tolist():
        sim.vehicle.changeLane(agents[k], int(lane_to[k]), step_length)
    for k in np.flatnonzero(reroute).tolist():
        r, d = robots[idx[k]], int(first[k])
        simulation.set_route(r, fleet.routes.path(fleet.target_index(r), int(edge[k]),
                                                  first_direction=d if d >= 0 else None))
