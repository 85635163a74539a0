"""Handling tasks (a pick-up K, then a drop-off M) and their allocation to robots."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import linear_sum_assignment

ALLOCATORS = ("optimal", "nearest")


@dataclass(frozen=True)
class Task:
    pickup: str
    dropoff: str


def make_tasks(rng: np.random.Generator, count: int, pickups: list[str], dropoffs: list[str]) -> list[Task]:
    """`count` tasks with pick-ups and drop-offs spread evenly over the stations, shuffled."""
    ks = [pickups[i % len(pickups)] for i in range(count)]
    ms = [dropoffs[i % len(dropoffs)] for i in range(count)]
    rng.shuffle(ks)
    rng.shuffle(ms)
    return [Task(k, m) for k, m in zip(ks, ms)]


def allocate(cost: np.ndarray, method: str) -> np.ndarray:
    """Task index for each robot from a (robots x tasks) cost matrix.

    "optimal" minimises the summed cost (Hungarian method, scipy's linear_sum_assignment);
    "nearest" lets robots choose in turn, each taking its cheapest task still free.
    """
    if method == "optimal":
        rows, cols = linear_sum_assignment(cost)
        out = np.empty(cost.shape[0], dtype=np.int64)
        out[rows] = cols
        return out
    if method == "nearest":
        free = np.ones(cost.shape[1], dtype=bool)
        out = np.empty(cost.shape[0], dtype=np.int64)
        for i in range(cost.shape[0]):
            j = int(np.argmin(np.where(free, cost[i], np.inf)))
            out[i], free[j] = j, False
        return out
    raise ValueError(f"allocator {method!r} is unknown; use one of {', '.join(ALLOCATORS)}")
