"""Episode records as tables: per-robot rows to CSV, and the summary a person reads."""
from __future__ import annotations

import os
import tempfile
from pathlib import Path

import pandas as pd

SUMMARY_COLUMNS = ["robot", "pickup", "dropoff", "outcome", "completion_time", "idle_time", "distance"]


def replace_atomic(tmp, path) -> None:
    """Move a finished temporary file onto `path` in one step, with the permissions a newly
    created file would get (mkstemp makes it private, 0600)."""
    umask = os.umask(0)
    os.umask(umask)
    os.chmod(tmp, 0o666 & ~umask)
    os.replace(tmp, path)


def write_csv_atomic(frame: pd.DataFrame, path: Path) -> None:
    """Write to a temporary file beside `path`, then rename: never a half-written CSV."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "w") as f:
            frame.to_csv(f, index=False)
        replace_atomic(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def file_problem(path, flag: str) -> str | None:
    """Why a file could not be written at `path` (given as `flag`), found before any work
    runs; None when it can. The folders above it need not exist yet, only be makeable."""
    path = Path(path)
    if path.is_dir():
        return f"{flag} {path} is a folder; give a file name"
    parent = path.parent
    while not parent.exists():
        parent = parent.parent
    if not parent.is_dir():
        return f"{flag} {path}: {parent} is a file, not a folder; give another path"
    try:   # a file made and removed again: whether one can be made there
        fd, tmp = tempfile.mkstemp(prefix=".write-check-", dir=parent)
        os.close(fd)
        os.unlink(tmp)
    except OSError as exc:
        return f"{flag} {path} cannot be written in {parent} ({exc.strerror or exc}); give another path"
    return None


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


def per_episode(records: pd.DataFrame, keys: list[str]) -> pd.DataFrame:
    """One row per episode (per group of `keys`, which should include the seed) from
    per-robot records: the fleet's success rate, collisions, timeouts, mean completion time
    of the delivered, the fleet completion time (the last delivery, only if all delivered),
    the accumulated and the mean idle time, and the reward per robot step if recorded."""
    rows = []
    for key, r in records.groupby(keys, sort=False, dropna=False):
        key = key if isinstance(key, tuple) else (key,)
        delivered = r[r["success"].astype(bool)]
        row = {**dict(zip(keys, key)), "robots": len(r), "success_rate": float(r["success"].mean()),
               "collisions": int(r["collision"].sum()), "timeouts": int(r["timed_out"].sum()),
               "completion_time": float(delivered["completion_time"].mean()) if len(delivered) else float("nan"),
               "fleet_completion_time": float(r["completion_time"].max()) if len(delivered) == len(r) else float("nan"),
               "accumulated_idle_time": float(r["idle_time"].sum()), "idle_time": float(r["idle_time"].mean())}
        if "stranded" in r:
            row["stranded"] = int(r["stranded"].astype(bool).sum())
        if "reward_per_step" in r:
            row["reward_per_step"] = float(r["reward_per_step"].iloc[0])
        rows.append(row)
    return pd.DataFrame(rows)
