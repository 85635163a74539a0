"""Applying the robots' actions in SUMO: the commanded speed, lane change and turn at the
coming junction (see actions.py for how an action encodes them).

The commands are formed for all robots that act in one compiled pass
(kernels.drive_commands); SUMO is called only for the robots whose command changes
something (a lane change, a new route: not for a robot that drove on along its route
with two more aisles of it ahead, Simulation.move_on) and, since SUMO keeps a speed set
until another is, for the driving robots whose commanded speed changed (Simulation.sent_speed).
"""
from __future__ import annotations

import numpy as np

from sumo_env import actions as act
from sumo_env import kernels

_NO_ORDER = np.zeros((0, 4), dtype=np.int64)  # compass route actions: no rank order


def apply_actions(simulation, fleet, st: dict, live: np.ndarray, actions: dict, action_type: str, station_lanes,
                  zones=None, route_order=None, view=None):
    """Send `actions` (agent name -> action) of the live robots to SUMO, before the step.
    Robots dwelling at a station do nothing; those being docked keep SUMO's speed. Under
    the shield's `zones`, a speed is never above the robot's zone cap, and a robot whose
    turn is locked (it holds the junction ahead) keeps its route. With ranked route
    actions, `route_order` (robots, 4) gives the slot of each rank, as last observed.
    `view`: Fleet.phases(live), when the caller has it. `station_lanes`: the shield's
    StationLanes, who it keeps out of the station lane and who it lets in, as last observed."""
    sim, fl, robots, names = simulation.sumo, simulation.floor, fleet.robots, fleet.names
    rb, step_length = fleet.layout.robot, simulation.step_length
    agents = [names[i] for i in live.tolist() if names[i] in actions]
    if not agents:
        return
    raw = [actions[a] for a in agents]
    if len(agents) == len(live):   # every live robot acts: idx is live
        idx = live
        view = fleet.phases(idx) if view is None else view
    else:
        idx = np.array([fleet.robot_index[a] for a in agents], dtype=np.int64)
        view = fleet.phases(idx)
    order = route_order[idx] if route_order is not None else None
    edge = st["edge"][idx]
    if action_type == "discrete":
        target, lane_cmd, route_cmd = kernels.discrete_targets(
            np.array(raw, dtype=np.int64), st["speed"], idx, rb.accel * step_length, rb.decel * step_length,
            2 * rb.decel * step_length)
    else:
        route_ok = fl.out[edge] >= 0
        frac, lane_cmd, route_cmd = act.decode_continuous(
            np.stack(raw), route_ok if order is None else np.take_along_axis(route_ok, order, axis=1))
        v = st["speed"][idx]
        target = v + np.where(frac >= 0, frac * rb.accel, frac * rb.decel) * step_length
        route_cmd = route_cmd.astype(np.int64)
    docking, acting = view["docking"], ~view["dwelling"]
    if zones is not None:
        cap, locked = zones.cap, zones.locked(idx, edge)
    else:
        cap, locked = np.full(len(names), np.inf), np.zeros(len(idx), dtype=bool)
    speed, send_speed, lane_to, reroute, first = kernels.drive_commands(
        target, lane_cmd, route_cmd, idx, edge, fl.speed, float(rb.max_speed), cap, st["internal"], st["lane"],
        fl.lanes, fl.out, fleet.arrays.route_head, fleet.arrays.route_next, docking, acting, locked,
        order if order is not None else _NO_ORDER, station_lanes.kept_out, station_lanes.let_in)
    set_speed, sent = sim.vehicle.setSpeed, simulation.sent_speed
    if zones is not None:   # robots SUMO docks get the cap through setSpeed
        zones.cap_docking(set_speed, agents, idx, docking & acting, cap[idx])
        sent[idx[docking & acting]] = np.nan
    # speed: every acting robot but those SUMO is docking (see Fleet.docking); SUMO keeps a
    # speed set until another is, so only a new one is sent
    send_speed &= speed != sent[idx]
    sent[idx[send_speed]] = speed[send_speed]
    speeds = speed.tolist()
    for k in send_speed.nonzero()[0].tolist():
        set_speed(agents[k], speeds[k])
    # lanes and routes only on an aisle, not while crossing a junction
    for k in (lane_to >= 0).nonzero()[0].tolist():
        sim.vehicle.changeLane(agents[k], int(lane_to[k]), step_length)
    for k in reroute.nonzero()[0].tolist():
        r, d, e = robots[idx[k]], int(first[k]), int(edge[k])
        path = fleet.routes.path(fleet.target_index(r), e, first_direction=d if d >= 0 else None)
        route = r.route
        if len(route) >= 4 and route[1] == e and route[1:] == path[:len(route) - 1]:
            simulation.move_on(r)   # on the next aisle of its route, two more of it ahead: SUMO has the way
        else:
            simulation.set_route(r, path)
