"""Run one episode of any controller through the environment and collect its record."""
from __future__ import annotations

import pandas as pd


def run_episode(env, controller, seed: int | None = None) -> pd.DataFrame:
    """Reset with `seed`, act until every robot's task has ended; one row per robot."""
    observations, _ = env.reset(seed=seed)
    while env.agents:
        observations, *_ = env.step(controller.act(observations))
    records = pd.DataFrame(env.episode_records())
    records.insert(0, "seed", seed)
    records.insert(0, "controller", controller.name)
    return records
