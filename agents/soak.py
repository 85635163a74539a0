"""A long training watched from outside, for leaks: python -m agents.soak

Trains 300 episodes in one process while sampling its memory, then kills a 2-worker Ray
training and checks nothing it started outlives it (agents/studies/soak.py says how).
Writes runs/soak/soak.csv; exits 1 if memory grew or processes were left behind.
"""
from __future__ import annotations

import shutil
import sys
from pathlib import Path

import pandas as pd

from agents.studies.soak import crash, soak
from analysis.episodes import write_csv_atomic
from networks.cli import ArgumentParser


def main(argv=None) -> int:
    p = ArgumentParser(prog="python -m agents.soak", description=__doc__.split("\n")[0])
    # the small floor makes 300 episodes take minutes: a leak shows per episode (reset, a new
    # SUMO load, the replay) more than per step
    p.add_argument("--layout", default="tiny")
    p.add_argument("--robots", type=int, default=2)
    p.add_argument("--episodes", type=int, default=300)
    p.add_argument("--warmup", type=int, default=50, help="episodes before memory is expected to be flat")
    p.add_argument("--replay-capacity", type=int, default=20_000, help="small, so it fills during the warm-up")
    p.add_argument("--out", default="runs/soak")
    args = p.parse_args(argv)
    if not 0 < args.warmup < args.episodes:
        p.error(f"--warmup {args.warmup} must be between 1 and --episodes {args.episodes} - 1")
    out = Path(args.out)
    for sub in ("long", "crash"):
        if (out / sub).exists():
            shutil.rmtree(out / sub)
    rows = [soak(out / "long", args.layout, args.robots, args.episodes, args.warmup, args.replay_capacity),
            crash(out / "crash", args.layout, args.robots)]
    table = pd.DataFrame(rows)
    write_csv_atomic(table, out / "soak.csv")
    print(table.T.to_string(header=False))
    print(f"\nwrote {out / 'soak.csv'}")
    ok = rows[0]["growth_after_warmup_pct"] <= 10 and all(r["processes_left"] == "none" for r in rows)
    if not ok:
        print("error: the soak found growing memory or processes left behind (see the table)", file=sys.stderr)
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
