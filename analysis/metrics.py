"""Metric functions for the experiments: confidence intervals over training seeds, the
paper's R^2 (eq. 19) and the discounted returns it is fitted against.

All take plain arrays or pandas objects and compute nothing from global state, so they
can be checked on hand-made records.
"""
from __future__ import annotations

import numpy as np
import pandas as pd
from scipy import stats


def mean_ci(values, confidence: float = 0.95) -> tuple[float, float, float]:
    """(mean, low, high): the mean and its Student-t confidence interval. With one value
    the interval is that value; NaNs are ignored."""
    x = np.asarray(values, dtype=float)
    x = x[np.isfinite(x)]
    if len(x) == 0:
        return float("nan"), float("nan"), float("nan")
    m = float(x.mean())
    if len(x) == 1:
        return m, m, m
    half = float(stats.t.ppf(0.5 + confidence / 2, df=len(x) - 1) * x.std(ddof=1) / np.sqrt(len(x)))
    return m, m - half, m + half


def aggregate(frame: pd.DataFrame, by: list[str], metric: str, confidence: float = 0.95) -> pd.DataFrame:
    """One row per group of `by`: n, mean, ci_low, ci_high of `metric` (for example one
    value per training seed, grouped by learner and robot count)."""
    rows = []
    for key, group in frame.groupby(by, sort=True):
        key = key if isinstance(key, tuple) else (key,)
        m, lo, hi = mean_ci(group[metric], confidence)
        rows.append({**dict(zip(by, key)), "n": int(group[metric].notna().sum()),
                     "mean": m, "ci_low": lo, "ci_high": hi})
    return pd.DataFrame(rows)


def r_squared(observed, predicted) -> float:
    """Eq. (19): R^2 = 1 - sum (Y - Y_hat)^2 / sum (Y - mean Y)^2. NaN when Y is constant."""
    y = np.asarray(observed, dtype=float)
    y_hat = np.asarray(predicted, dtype=float)
    if y.shape != y_hat.shape:
        raise ValueError(f"observed {y.shape} and predicted {y_hat.shape} differ in shape")
    total = float(((y - y.mean()) ** 2).sum())
    if total == 0:
        return float("nan")
    return 1.0 - float(((y - y_hat) ** 2).sum()) / total


def discounted_returns(rewards, gamma: float) -> np.ndarray:
    """G_t = r_t + gamma * G_{t+1} for one robot's rewards r_0..r_T-1 (the task ends at T):
    what a Q value at step t should predict, the Y of fig. 10's fit."""
    r = np.asarray(rewards, dtype=float)
    g = np.zeros_like(r)
    running = 0.0
    for t in range(len(r) - 1, -1, -1):
        running = r[t] + gamma * running
        g[t] = running
    return g


def r_squared_from_sums(points, sum_y, sum_y2, sum_sq_error) -> float:
    """Eq. (19) pooled over several episodes from per-episode sums: with n points,
    sum Y, sum Y^2 and sum (Y - Y_hat)^2 added up, SS_tot = sum Y^2 - (sum Y)^2 / n.
    Gives the same value as `r_squared` on the concatenated points."""
    n = float(np.sum(points))
    if n < 2:
        return float("nan")
    sy, sy2, sse = float(np.sum(sum_y)), float(np.sum(sum_y2)), float(np.sum(sum_sq_error))
    total = sy2 - sy * sy / n
    if total <= 1e-12 * max(sy2, 1.0):
        return float("nan")
    return 1.0 - sse / total


def deliveries_per_hour(robots: pd.DataFrame, duration_s: float) -> float:
    """Orders delivered an hour in lifelong episodes of `duration_s` seconds, from their
    robot records (all episodes' deliveries over one episode's length: pass one episode,
    or divide by their number); NaN for one-task records, which count no deliveries."""
    if "deliveries" not in robots:
        return float("nan")
    return 3600.0 * float(robots["deliveries"].sum()) / duration_s


def lifelong_summary(robots: pd.DataFrame, tasks: pd.DataFrame, duration_s: float) -> dict:
    """The figures of one lifelong episode (a shift of `duration_s` seconds), from the
    environment's robot records and task records:

    throughput_per_h: orders delivered per hour; task_time: mean seconds from an order's
    assignment to its delivery; queue_time: mean seconds an order waited for a robot
    (orders still waiting at the end count up to the end); idle_time: mean seconds a robot
    stood still while holding an order; waiting_time: mean seconds a robot had no order;
    collisions; stranded: robots the watchdog flagged (gridlock or blockage)."""
    delivered = tasks[tasks["delivered"].notna()]
    queued_until = tasks["assigned"].fillna(duration_s)
    return {
        "robots": len(robots),
        "orders": len(tasks),
        "delivered": len(delivered),
        "throughput_per_h": 3600.0 * len(delivered) / duration_s,
        "task_time": float((delivered["delivered"] - delivered["assigned"]).mean()) if len(delivered) else float("nan"),
        "queue_time": float((queued_until - tasks["arrival"]).clip(lower=0).mean()) if len(tasks) else float("nan"),
        "late": int((delivered["delivered"] > delivered["deadline"]).sum()),
        "idle_time": float(robots["idle_time"].mean()),
        "waiting_time": float(robots["waiting_time"].mean()),
        "collisions": int(robots["collision"].sum()),
        "stranded": int(robots["stranded"].astype(bool).sum()),
    }
