"""Wall time of an environment step against SUMO's own cost, at several fleet sizes.

    python -m agents.bench --robots 4 20 160 --steps 200
    python -m agents.bench --layout large --robots 1000 --steps 50

For each fleet size the same episode (same seed, same robots, same start) is run twice:
  env   `env.step` with every robot driving on its shortest way with random lane changes
        (observations, rewards, masks and applying the actions included);
  bare  a plain libsumo loop over the same vehicles: setSpeed for each robot, one
        simulationStep, one read of the subscribed state. This is the floor: a step
        cannot cost less than what SUMO itself does with these robots.
The overhead figure is env / bare.
"""
from __future__ import annotations

import time

import numpy as np

import sumo_env
from agents.controllers.rules import shortest_direction
from sumo_env.actions import encode
from sumo_env.env import SHIELD_DEFAULTS


def _drive_actions(env, obs, rng) -> dict:
    return {a: encode(0, int(rng.integers(0, 3)), shortest_direction(o["observation"], o["action_mask"]))
            for a, o in obs.items() if a in env.agents}


def time_env(env, steps: int, seed: int) -> tuple[float, int, float]:
    """Seconds per env.step (actions computed outside the timing), steps run, and the mean
    number of robots acting per step (under "none" collisions take robots off the floor)."""
    obs, _ = env.reset(seed=seed)
    rng = np.random.default_rng(seed)
    elapsed, done, acting = 0.0, 0, 0
    for _ in range(steps):
        if not env.agents:
            break
        acts = _drive_actions(env, obs, rng)
        acting += len(acts)
        t = time.perf_counter()
        obs, *_ = env.step(acts)
        elapsed += time.perf_counter() - t
        done += 1
    return elapsed / max(done, 1), done, acting / max(done, 1)


def _round_trip(env, robot, edge: int, length: float) -> list[str]:
    """A route from `edge` to the robot's K, on to its M, back to K ..., at least `length`
    metres long: the bare loop's robots keep driving the floor (without stopping at the
    stations) instead of leaving SUMO at the end of their route."""
    routes, fl = env.routes, env.floor
    targets = [routes.station_index(robot.pickup), routes.station_index(robot.dropoff)]
    edges, k = [edge], 0
    while sum(fl.length[e] for e in edges) < length:
        leg = routes.path(targets[k % 2], edges[-1])
        edges += leg[1:] if len(leg) > 1 else []
        k += 1
        if k > 200:
            break
    return [fl.edge_ids[e] for e in edges]


def _start_bare(env, steps: int, seed: int):
    """The bare loop's start: the episode's robots from the same start, each on a round trip
    long enough for `steps` steps. Returns (the SUMO module, the robots' names, their speed)."""
    env.reset(seed=seed)
    sim = env._sumo
    speed = float(env.layout.robot.max_speed)
    distance = speed * env.step_length * steps + 100.0
    for r, s in zip(env.robots, env.starts):
        sim.vehicle.setRoute(r.name, _round_trip(env, r, s.edge, distance))
    return sim, [r.name for r in env.robots], speed


def time_bare(env, steps: int, seed: int) -> float:
    """Seconds per step of the bare libsumo loop over the same robots from the same start."""
    sim, names, speed = _start_bare(env, steps, seed)
    t = time.perf_counter()
    for _ in range(steps):
        for name in names:
            sim.vehicle.setSpeed(name, speed)
        sim.simulationStep()
        sim.vehicle.getAllSubscriptionResults()
    return (time.perf_counter() - t) / steps


def measure(layout: str, robots: int, steps: int, seed: int = 0, safety: str = "shield",
            backend: str = "auto", repeats: int = 1, zone_order: str | None = None) -> dict:
    """env and bare timed `repeats` times, alternating, in one environment (so one SUMO):
    on a noisy machine the figures are the medians over the pairs, and the ratio is the
    median of the pairs' own ratios (`ratios`). One untimed env run goes first: numba loads
    each compiled kernel from its cache at its first call in a process, a one-off cost of
    milliseconds that is not a step's. `zone_order` is the shield's queue order (its cost; None:
    the shield's default)."""
    env = sumo_env.parallel_env(layout=layout, num_robots=robots, seed=seed, safety=safety, backend=backend,
                                zone_order=zone_order)
    pairs, rules = [], {key: getattr(env, key) for key in SHIELD_DEFAULTS}
    try:
        t = time.perf_counter()
        env.reset(seed=seed)
        reset_s = time.perf_counter() - t
        time_env(env, steps, seed)   # the warm-up
        for _ in range(repeats):
            env_s, done, acting = time_env(env, steps, seed)
            pairs.append((env_s, time_bare(env, done, seed)))
    finally:
        env.close()
    env_s, bare_s = (float(np.median(x)) for x in zip(*pairs))
    ratios = [e / b for e, b in pairs]
    return {"layout": layout, "robots": robots, "safety": safety, **rules, "steps": done,
            "reset_s": reset_s,
            "env_step_ms": 1000 * env_s, "bare_step_ms": 1000 * bare_s, "overhead": float(np.median(ratios)),
            "ratios": [round(r, 3) for r in ratios], "mean_robots": acting,
            "us_per_robot_step": 1e6 * env_s / max(acting, 1e-9)}


def scaling_exponent(robots, step_ms) -> float:
    """The b of step time ~ robots^b, fitted in log-log."""
    return float(np.polyfit(np.log(robots), np.log(step_ms), 1)[0])


def profile(layout: str, robots: int, steps: int, seed: int, safety: str, top: int = 18, zone_order: str | None = None):
    """cProfile of env.step alone (actions are chosen outside it), by cumulative time."""
    import cProfile
    import pstats
    env = sumo_env.parallel_env(layout=layout, num_robots=robots, seed=seed, safety=safety, zone_order=zone_order)
    prof = cProfile.Profile()
    try:
        obs, _ = env.reset(seed=seed)
        rng = np.random.default_rng(seed)
        for _ in range(steps):
            if not env.agents:
                break
            acts = _drive_actions(env, obs, rng)
            prof.enable()
            obs, *_ = env.step(acts)
            prof.disable()
    finally:
        env.close()
    print(f"\nprofile of env.step, {layout}, {robots} robots, {steps} steps (cumulative seconds):")
    pstats.Stats(prof).sort_stats("cumulative").print_stats(top)


def split(layout: str, robots: int, steps: int, seed: int = 0, safety: str = "shield", repeats: int = 3,
          zone_order: str | None = None) -> dict:
    """Where an env.step's time goes, in CPU time of this process (less sensitive than wall
    time to other jobs): SUMO's own step and the subscription read inside env.step, the
    rest (ours), and the bare loop's SUMO step; medians of `repeats` alternating runs, in ms.
    `floor` is the ratio env / bare that would be left with nothing of ours."""
    env = sumo_env.parallel_env(layout=layout, num_robots=robots, seed=seed, safety=safety, zone_order=zone_order)
    runs = []
    try:
        env.reset(seed=seed)
        sim = env._sumo
        for _ in range(repeats):
            spent = {"step": 0.0, "read": 0.0}
            step, read = sim.simulationStep, sim.vehicle.getAllSubscriptionResults

            def timed(fn, key):
                def call(*args):
                    t = time.process_time()
                    out = fn(*args)
                    spent[key] += time.process_time() - t
                    return out
                return call
            obs, _ = env.reset(seed=seed)
            rng = np.random.default_rng(seed)
            sim.simulationStep, sim.vehicle.getAllSubscriptionResults = timed(step, "step"), timed(read, "read")
            total, done = 0.0, 0
            try:
                for _ in range(steps):
                    if not env.agents:
                        break
                    acts = _drive_actions(env, obs, rng)
                    t = time.process_time()
                    obs, *_ = env.step(acts)
                    total += time.process_time() - t
                    done += 1
            finally:
                sim.simulationStep, sim.vehicle.getAllSubscriptionResults = step, read
            bare_total, bare_step = _bare_cpu(env, done, seed)
            runs.append((total / done, spent["step"] / done, spent["read"] / done, bare_total, bare_step))
    finally:
        env.close()
    env_ms, sumo_ms, read_ms, bare_ms, bare_step_ms = (1000 * float(np.median(x)) for x in zip(*runs))
    return {"layout": layout, "robots": robots, "env_ms": env_ms, "sumo_step_ms": sumo_ms, "read_ms": read_ms,
            "ours_ms": env_ms - sumo_ms - read_ms, "bare_ms": bare_ms, "bare_step_ms": bare_step_ms,
            "ratio": env_ms / bare_ms, "floor": (sumo_ms + read_ms) / bare_ms}


def _bare_cpu(env, steps: int, seed: int) -> tuple[float, float]:
    """CPU seconds per step of the bare loop (as time_bare runs it), and of its simulationStep alone."""
    sim, names, speed = _start_bare(env, steps, seed)
    total = in_step = 0.0
    for _ in range(steps):
        t0 = time.process_time()
        for name in names:
            sim.vehicle.setSpeed(name, speed)
        t1 = time.process_time()
        sim.simulationStep()
        t2 = time.process_time()
        sim.vehicle.getAllSubscriptionResults()
        total += time.process_time() - t0
        in_step += t2 - t1
    return total / steps, in_step / steps
