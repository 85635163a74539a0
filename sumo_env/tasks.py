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


def task_stream(rng: np.random.Generator, rate_per_hour: float, until: float,
                pickups: list[str], dropoffs: list[str]) -> list[tuple[float, Task]]:
    """Lifelong operation's orders: a Poisson stream of `rate_per_hour` tasks over [0, until) s,
    each from a uniformly chosen pick-up to a uniformly chosen drop-off, as (arrival, task)."""
    mean_gap = 3600.0 / rate_per_hour
    times, t = [], float(rng.exponential(mean_gap))
    while t < until:
        times.append(t)
        t += float(rng.exponential(mean_gap))
    ks = rng.integers(0, len(pickups), size=len(times))
    ms = rng.integers(0, len(dropoffs), size=len(times))
    return [(at, Task(pickups[k], dropoffs[m])) for at, k, m in zip(times, ks, ms)]


def random_task(rng: np.random.Generator, pickups: list[str], dropoffs: list[str]) -> Task:
    """One order from a uniformly chosen pick-up to a uniformly chosen drop-off (saturated
    lifelong demand: the next order of a robot that has just delivered)."""
    return Task(pickups[int(rng.integers(0, len(pickups)))], dropoffs[int(rng.integers(0, len(dropoffs)))])
