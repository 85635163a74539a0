"""Fig. 10's fit: how well a learner's value estimates predict what it then collects.

The paper reports R^2 (eq. 19) per algorithm without saying what is fitted. Our
definition: on greedy test episodes, every robot step t is one point, with
    Y_hat_t = Q(s_t, a_t)   the learner's estimate (DDPG/TD3: the first critic),
    Y_t     = sum_{k>=0} gamma^k r_{t+k}   the discounted return the robot then collected
            until its task ended (eq. 19's Y).
R^2 = 1 - sum (Y - Y_hat)^2 / sum (Y - mean Y)^2 over all points of a run (pooled over
its episodes and robots). A robot cut off by the episode's time limit has its return
truncated there; its points are left out, since their Y is not what Q estimates.

`diagnosis` breaks the fit down by how many steps were left in the task, which tells a
value that is off everywhere (the target) from one that is off near a task's end or far
from it; `by_leg` by the leg a robot was on (to its pick-up, or loaded to its drop-off),
which tells whether Q knows how much of the task is left beyond the station it drives
to; `python -m agents.value_fit` prints both for one checkpoint.
"""
from __future__ import annotations

import numpy as np
import pandas as pd

from agents.controllers.episode import run_episode
from agents.controllers.policy import PolicyController, stack
from analysis.metrics import discounted_returns, r_squared

# rows of the diagnosis: steps left in the task, (low, high]
STEPS_LEFT_BINS = ((0, 5), (5, 20), (20, 60), (60, 150), (150, np.inf))


def fit_points(env, learner, seed: int, gamma: float) -> tuple[pd.DataFrame, int]:
    """Run one greedy episode; return its points (robot, t, steps_left, y, q, loaded: whether
    the robot carried its load at t) and how many robots were left out because the time
    limit cut their task."""
    values: dict[str, list] = {}
    rewards: dict[str, list] = {}
    loaded: dict[str, list] = {}
    cut: set = set()
    loaded_at = env.feature_names.index("loaded")

    def observe(observations, actions, reward, terminations, truncations):
        agents = list(observations)
        states = stack(observations, agents, "observation")
        q = learner.q_values(states, np.stack([actions[a] for a in agents]))
        for k, a in enumerate(agents):
            values.setdefault(a, []).append(float(q[k]))
            rewards.setdefault(a, []).append(float(reward[a]))
            loaded.setdefault(a, []).append(bool(states[k, loaded_at] > 0.5))
            if truncations[a]:
                cut.add(a)

    run_episode(env, PolicyController(learner, "policy", env.safety), seed, on_step=observe)
    parts = []
    for a in values:
        if a in cut:
            continue
        y = discounted_returns(rewards[a], gamma)
        parts.append(pd.DataFrame({"robot": a, "t": np.arange(len(y)), "steps_left": len(y) - np.arange(len(y)),
                                   "y": y, "q": np.asarray(values[a]), "loaded": loaded[a]}))
    columns = ["robot", "t", "steps_left", "y", "q", "loaded"]
    points = pd.concat(parts, ignore_index=True) if parts else pd.DataFrame(columns=columns)
    return points, len(cut)


def fit_statistics(env, learner, seed: int, gamma: float) -> dict:
    """Run one greedy episode; return the sums R^2 is pooled from: n, sum Y, sum Y^2,
    sum (Y - Y_hat)^2, sum Y_hat, and how many robots were left out (truncated)."""
    points, cut = fit_points(env, learner, seed, gamma)
    y, y_hat = points["y"].to_numpy(float), points["q"].to_numpy(float)
    return {"points": int(len(y)), "sum_y": float(y.sum()), "sum_y2": float((y ** 2).sum()),
            "sum_sq_error": float(((y - y_hat) ** 2).sum()), "sum_y_hat": float(y_hat.sum()),
            "truncated_robots": cut}


def steps_left_ceiling(points: pd.DataFrame) -> float:
    """R^2 of Y against the mean Y of the other points with the same steps left (left out
    one at a time, so the figure is not fitted to the point it scores; a point alone with
    its steps left gets the mean of all the others)."""
    y = points["y"].to_numpy(float)
    if len(y) < 3:
        return float("nan")
    groups = points.groupby("steps_left")["y"]
    total, count = groups.transform("sum").to_numpy(float), groups.transform("size").to_numpy(float)
    others = np.where(count > 1, (total - y) / np.maximum(count - 1, 1), (y.sum() - y) / (len(y) - 1))
    return r_squared(y, others)


def _fit_row(label_column: str, label, p: pd.DataFrame) -> dict:
    err = p["q"] - p["y"]
    return {label_column: label, "points": len(p), "mean_y": p["y"].mean(), "mean_q": p["q"].mean(),
            "bias": err.mean(), "rmse": float(np.sqrt((err ** 2).mean())),
            "r_squared": r_squared(p["y"], p["q"]) if len(p) > 1 else float("nan")}


def diagnosis(points: pd.DataFrame) -> pd.DataFrame:
    """R^2, mean Y, mean Q, bias (Q - Y) and RMSE, over all points and by steps left."""
    rows = [_fit_row("steps_left", "all", points)]
    for lo, hi in STEPS_LEFT_BINS:
        p = points[(points["steps_left"] > lo) & (points["steps_left"] <= hi)]
        if len(p):
            rows.append(_fit_row("steps_left", f"({lo}, {hi:g}]", p))
    return pd.DataFrame(rows)


def by_leg(points: pd.DataFrame) -> pd.DataFrame:
    """The same figures for the points on the way to the pick-up and those loaded, on the
    way to the drop-off. A Q that does not know the leg after the one it drives (fed
    only the way to the current station) shows as a bias of one sign on each leg."""
    rows, loaded = [], points["loaded"].astype(bool)
    for label, on_leg in (("to pick-up", ~loaded), ("to drop-off", loaded)):
        if on_leg.any():
            rows.append(_fit_row("leg", label, points[on_leg]))
    return pd.DataFrame(rows)
