"""Episode records as tables: per-robot rows to CSV, and the summary a person reads."""
from __future__ import annotations

import os
import tempfile
from pathlib import Path

import pandas as pd

SUMMARY_COLUMNS = ["robot", "pickup", "dropoff", "outcome", "completion_time", "idle_time", "distance"]


def write_csv_atomic(frame: pd.DataFrame, path: Path) -> None:
    """Write to a temporary file beside `path`, then rename: never a half-written CSV."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "w") as f:
            frame.to_csv(f, index=False)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def success_rate(records: pd.DataFrame) -> float:
    """Delivered without collision within the deadline, over all tasks."""
    return float(records["success"].mean()) if len(records) else float("nan")


def summary_table(records: pd.DataFrame) -> str:
    """A fixed-width per-robot table with a totals line."""
    t = records[SUMMARY_COLUMNS].copy()
    t["delivered"] = records["success"].map({True: "yes", False: "no"})
    t = t[["robot", "pickup", "dropoff", "delivered", "outcome", "completion_time", "idle_time", "distance"]]
    t = t.rename(columns={"completion_time": "completion (s)", "idle_time": "idle (s)", "distance": "distance (m)"})
    text = t.to_string(index=False, float_format=lambda v: f"{v:.1f}", na_rep="-")
    done = records["completion_time"].max()
    text += (f"\nsuccess rate {success_rate(records):.2f}; fleet completion time "
             f"{done:.1f} s; accumulated idle time {records['idle_time'].sum():.1f} s")
    return text
