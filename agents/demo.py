"""`make demo`: robots A-D on the paper's floor under the tracking controller.

Prints a per-robot table and writes reports/demo/episode.csv and reports/demo/map.png.
"""
from __future__ import annotations

import argparse
import os
import sys
import tempfile
from pathlib import Path

import sumo_env
from agents.controllers import TrackingController
from agents.rollout import run_episode
from analysis.episodes import summary_table, write_csv_atomic
from networks.layout import LayoutError
from sumo_env.render import draw_paths


def main(argv=None) -> int:
    p = argparse.ArgumentParser(prog="python -m agents.demo", description=__doc__.split("\n")[0])
    p.add_argument("--layout", default="paper", help="bundled layout name or .yaml file (default paper)")
    p.add_argument("--robots", type=int, default=4, help="number of robots (default 4: A-D)")
    p.add_argument("--seed", type=int, default=0, help="episode seed (default 0)")
    p.add_argument("--out", default="reports/demo", help="output folder (default reports/demo)")
    args = p.parse_args(argv)
    controller = TrackingController()
    try:
        env = sumo_env.parallel_env(layout=args.layout, num_robots=args.robots, seed=args.seed,
                                    safety=controller.safety, record_paths=True)
    except (LayoutError, sumo_env.ConfigError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    try:
        records = run_episode(env, controller, seed=args.seed)
        starts = {r.name: tuple(env.floor.lane_point(s.edge, s.lane, s.pos)) for r, s in zip(env.robots, env.starts)}
        out = Path(args.out)
        out.mkdir(parents=True, exist_ok=True)
        print(f"{controller.name} controller, layout {env.layout.name}, {args.robots} robots, seed {args.seed}, "
              f"safety {env.safety}\n")
        print(summary_table(records))
        write_csv_atomic(records, out / "episode.csv")
        fd, tmp = tempfile.mkstemp(dir=out, prefix=".map.", suffix=".png")
        os.close(fd)
        draw_paths(env.floor, env.obstacles, env.paths(), starts, tmp,
                   title=f"{env.layout.name}: {controller.name} controller, paths of robots")
        os.replace(tmp, out / "map.png")
        print(f"\nwrote {out / 'episode.csv'} and {out / 'map.png'}")
    finally:
        env.close()
    return 0


if __name__ == "__main__":
    sys.exit(main())
