"""Wall time of one environment step at several fleet sizes (random valid actions).

    python -m sumo_env.bench --robots 4 20 160 --steps 200
    python -m sumo_env.bench --layout large --robots 1000 --steps 50
"""
from __future__ import annotations

import time

import numpy as np

from networks.cli import ArgumentParser
import sumo_env


def time_steps(layout: str, robots: int, steps: int, seed: int, safety: str) -> dict:
    env = sumo_env.parallel_env(layout=layout, num_robots=robots, seed=seed, safety=safety)
    try:
        t = time.perf_counter()
        obs, _ = env.reset(seed=seed)
        reset_s = time.perf_counter() - t
        rng = np.random.default_rng(seed)
        # drive forward on the shortest way, with random lane changes: a busy floor
        from agents.controllers import shortest_direction
        from sumo_env.actions import encode
        elapsed, done = 0.0, 0
        for _ in range(steps):
            if not env.agents:
                break
            acts = {a: encode(0, int(rng.integers(0, 3)), shortest_direction(o["observation"], o["action_mask"]))
                    for a, o in obs.items() if a in env.agents}
            t = time.perf_counter()
            obs, *_ = env.step(acts)
            elapsed += time.perf_counter() - t
            done += 1
        return {"layout": layout, "robots": robots, "safety": safety, "steps": done,
                "reset_s": reset_s, "step_ms": 1000 * elapsed / max(done, 1)}
    finally:
        env.close()


def main(argv=None):
    p = ArgumentParser(prog="python -m sumo_env.bench", description=__doc__.split("\n")[0])
    p.add_argument("--layout", default="paper")
    p.add_argument("--robots", type=int, nargs="+", default=[4, 20, 160])
    p.add_argument("--steps", type=int, default=200)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--safety", default="shield", choices=["none", "shield"])
    args = p.parse_args(argv)
    print(f"{'layout':>8} {'robots':>7} {'safety':>7} {'steps':>6} {'reset (s)':>10} {'step (ms)':>10}")
    for n in args.robots:
        r = time_steps(args.layout, n, args.steps, args.seed, args.safety)
        print(f"{r['layout']:>8} {r['robots']:>7} {r['safety']:>7} {r['steps']:>6} {r['reset_s']:>10.2f} {r['step_ms']:>10.2f}")


if __name__ == "__main__":
    main()
