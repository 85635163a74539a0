"""`make demo`: the trained distributed Double-DQN beside the tracking controller.

Robots A-D on the paper's floor, one handling task each, the same seed for both: prints
the paper's Table 3 comparison (fleet completion time, accumulated idle time, success) and
per-robot tables, and writes reports/demo/episodes.csv, table3.csv and paths.png (both
runs' paths side by side). The Double-DQN runs with the safety it was trained with
(`none`: it must avoid collisions itself); the tracking controller relies on SUMO's shield.
The bundled policy is agents/pretrained/ddqn-paper.pt; `make pretrained` retrains it.
"""
from __future__ import annotations

import os
import sys
import tempfile
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402
import torch  # noqa: E402

from agents.controllers.policy import PolicyController  # noqa: E402
from agents.controllers.rules import TrackingController  # noqa: E402
from agents.training import checkpoint  # noqa: E402
from agents.training.config import ConfigError  # noqa: E402
from agents.training.evaluation import RULE_ENV_OPTIONS, episode_with_paths, load_policy  # noqa: E402
from analysis.episodes import replace_atomic, summary_table, write_csv_atomic  # noqa: E402
from networks.cli import ArgumentParser, DefaultsHelpFormatter  # noqa: E402
from networks.layout import LayoutError  # noqa: E402
from sumo_env import ConfigError as EnvConfigError  # noqa: E402
from sumo_env import SimulationError  # noqa: E402
from sumo_env.render import draw_floor, draw_path_lines  # noqa: E402

PRETRAINED = Path(__file__).parent / "pretrained" / "ddqn-paper.pt"


def table3(records: pd.DataFrame) -> pd.DataFrame:
    """The paper's Table 3: per controller, the time until the whole fleet has delivered
    (if it did), the idle time summed over robots, and the success rate."""
    rows = []
    for name, r in records.groupby("controller", sort=False):
        all_done = bool(r["success"].all())
        rows.append({"controller": name, "robots": len(r), "success_rate": r["success"].mean(),
                     "completion_time_s": r["completion_time"].max() if all_done else float("nan"),
                     "mean_completion_time_s": r.loc[r["success"], "completion_time"].mean(),
                     "accumulated_idle_time_s": r["idle_time"].sum(), "collisions": int(r["collision"].sum())})
    return pd.DataFrame(rows)


def draw_side_by_side(runs: list, out_file: Path, title: str):
    fig, axes = plt.subplots(1, len(runs), figsize=(7 * len(runs), 7), dpi=100)
    for ax, (name, paths, starts, floor, obstacles) in zip(np.atleast_1d(axes), runs):
        draw_floor(ax, floor, obstacles)
        draw_path_lines(ax, paths, starts)
        ax.set_title(name)
        ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.08), fontsize=8, ncol=4)
    fig.suptitle(title)
    fig.tight_layout()
    fd, tmp = tempfile.mkstemp(dir=out_file.parent, prefix=f".{out_file.name}.", suffix=".png")
    os.close(fd)
    try:
        fig.savefig(tmp)
        replace_atomic(tmp, out_file)
    finally:
        plt.close(fig)
        Path(tmp).unlink(missing_ok=True)


def main(argv=None) -> int:
    p = ArgumentParser(prog="python -m agents.demo", description=__doc__.split("\n")[0],
                                formatter_class=DefaultsHelpFormatter)
    p.add_argument("--checkpoint", default=str(PRETRAINED), help="trained policy to show")
    p.add_argument("--layout", default="paper", help="bundled layout name or .yaml file")
    p.add_argument("--robots", type=int, default=4, help="number of robots (4: A-D)")
    p.add_argument("--seed", type=int, default=0, help="episode seed, the same for both controllers")
    p.add_argument("--out", default="reports/demo", help="output folder")
    args = p.parse_args(argv)
    torch.set_num_threads(1)
    try:
        if not Path(args.checkpoint).is_file():
            raise checkpoint.CheckpointError(f"no trained policy at {args.checkpoint}; run `make pretrained` "
                                             "to train it, or give --checkpoint runs/<name>/policy.pt")
        learner, cfg, _ = load_policy(args.checkpoint)
        learned = PolicyController(learner, f"{cfg.algo} (trained)", safety=cfg.safety)
        tracking = TrackingController()
        results = [episode_with_paths(learned, cfg, args.layout, args.robots, args.seed),
                   episode_with_paths(tracking, cfg, args.layout, args.robots, args.seed, **RULE_ENV_OPTIONS)]
    except (LayoutError, EnvConfigError, ConfigError, SimulationError, checkpoint.CheckpointError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    records = pd.concat([r[0] for r in results], ignore_index=True)
    t3 = table3(records)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    print(f"layout {args.layout}, {args.robots} robots, seed {args.seed}\n")
    for (rec, *_), controller in zip(results, (learned, tracking)):
        print(f"{controller.name} controller, safety {controller.safety}")
        print(summary_table(rec) + "\n")
    print("Table 3 (paper: tracking 178 s / 98 s idle, proposed 56 s / 12 s)")
    print(t3.to_string(index=False, float_format=lambda v: f"{v:.1f}", na_rep="-"))
    write_csv_atomic(records, out / "episodes.csv")
    write_csv_atomic(t3, out / "table3.csv")
    draw_side_by_side([(c.name, paths, starts, floor, obstacles)
                       for c, (_, paths, starts, floor, obstacles) in zip((learned, tracking), results)],
                      out / "paths.png", f"{args.layout}: paths of robots, seed {args.seed}")
    print(f"\nwrote {out / 'episodes.csv'}, {out / 'table3.csv'} and {out / 'paths.png'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
