"""Collection throughput of the training runners (`python -m agents.throughput --workers 0 1 2`).

Trains the same config for a few episodes with each worker count (in a temporary folder)
and prints the steady-state rate: transitions stored per second of wall time between the
end of the `--warmup`-th episode and the last one, so Ray's start-up is not counted.
The learner trains meanwhile, as in a real run (`updates_per_step` as configured).
"""
from __future__ import annotations

import tempfile
from pathlib import Path

import pandas as pd

from agents.training.config import make_config
from agents.training.trainer import train


def steady_rate(metrics: pd.DataFrame, warmup: int) -> float:
    m = metrics.sort_values("wall_time")
    a, b = m.iloc[min(warmup, len(m) - 2)], m.iloc[-1]
    return float((b["transitions"] - a["transitions"]) / max(b["wall_time"] - a["wall_time"], 1e-9))


def measure(workers, episodes: int, warmup: int, robots: int, layout: str, algo: str,
            overrides: dict | None = None) -> pd.DataFrame:
    """One training per worker count (in a temporary folder), with config `overrides` on
    top; the steady-state rates."""
    rows = []
    with tempfile.TemporaryDirectory(prefix="throughput-") as tmp:
        for n in workers:
            out = Path(tmp) / f"w{n}"
            cfg = make_config({}, {"algo": algo, "layout": layout, "robots": robots, "episodes": episodes,
                                   "workers": n, "eval_every": 0, **(overrides or {})})
            code = train(cfg, out, quiet=True)
            if code != 0:
                raise SystemExit(code)
            m = pd.read_csv(out / "metrics.csv")
            rows.append({"workers": n, "episodes": len(m), "transitions": int(m["transitions"].iloc[-1]),
                         "updates": int(m["updates"].iloc[-1]), "transitions_per_s": steady_rate(m, warmup)})
    table = pd.DataFrame(rows)
    table["vs_first"] = table["transitions_per_s"] / table["transitions_per_s"].iloc[0]
    return table
