"""Collection throughput of the training runners: python -m agents.throughput --workers 0 1 2

Trains the same config for a few episodes with each worker count (in a temporary folder)
and prints the steady-state rate: transitions stored per second of wall time between the
end of the `--warmup`-th episode and the last one, so Ray's start-up is not counted.
The learner trains meanwhile, as in a real run (`updates_per_step` as configured).
"""
from __future__ import annotations

import argparse
import sys
import tempfile
from pathlib import Path

import pandas as pd

from agents import train
from networks.cli import ArgumentParser


def steady_rate(metrics: pd.DataFrame, warmup: int) -> float:
    m = metrics.sort_values("wall_time")
    a, b = m.iloc[min(warmup, len(m) - 2)], m.iloc[-1]
    return float((b["transitions"] - a["transitions"]) / max(b["wall_time"] - a["wall_time"], 1e-9))


def measure(workers, episodes: int, warmup: int, robots: int, layout: str, algo: str, extra=()) -> pd.DataFrame:
    """One training per worker count (in a temporary folder); the steady-state rates."""
    rows = []
    with tempfile.TemporaryDirectory(prefix="throughput-") as tmp:
        for n in workers:
            out = Path(tmp) / f"w{n}"
            code = train.main(["--algo", algo, "--layout", layout, "--robots", str(robots),
                               "--episodes", str(episodes), "--workers", str(n), "--out", str(out),
                               "--quiet", "--set", "eval_every=0", *extra])
            if code != 0:
                raise SystemExit(code)
            m = pd.read_csv(out / "metrics.csv")
            rows.append({"workers": n, "episodes": len(m), "transitions": int(m["transitions"].iloc[-1]),
                         "updates": int(m["updates"].iloc[-1]), "transitions_per_s": steady_rate(m, warmup)})
    table = pd.DataFrame(rows)
    table["vs_first"] = table["transitions_per_s"] / table["transitions_per_s"].iloc[0]
    return table


def main(argv=None) -> int:
    p = ArgumentParser(prog="python -m agents.throughput", description=__doc__.split("\n")[0],
                       formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    p.add_argument("--workers", type=int, nargs="+", default=[0, 1, 2], help="worker counts to measure")
    p.add_argument("--episodes", type=int, default=12, help="episodes per measurement")
    p.add_argument("--warmup", type=int, default=2, help="episodes not counted")
    p.add_argument("--robots", type=int, default=8)
    p.add_argument("--layout", default="paper")
    p.add_argument("--algo", default="ddqn")
    p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                   help="config override for every measurement, e.g. --set updates_per_step=0")
    args = p.parse_args(argv)
    if args.episodes < args.warmup + 2:
        p.error(f"--episodes {args.episodes} must be at least --warmup + 2")
    extra = [x for item in args.set for x in ("--set", item)]
    table = measure(args.workers, args.episodes, args.warmup, args.robots, args.layout, args.algo, extra)
    print(f"\n{args.algo} on {args.layout}, {args.robots} robots, {args.episodes} episodes each "
          f"(first {args.warmup} not counted)")
    print(table.to_string(index=False, float_format=lambda v: f"{v:.2f}"))
    return 0


if __name__ == "__main__":
    sys.exit(main())
