"""A trained learner acting greedily through the same `act(observations)` as every
controller, so demos, evaluations, animations and studies run it like the rules."""
from __future__ import annotations

import numpy as np


def stack(observations: dict, agents: list, key: str) -> np.ndarray:
    """One array of `key` ("observation" or a mask) for `agents`, in that order: the batch
    a shared network acts on."""
    return np.stack([observations[a][key] for a in agents])


class PolicyController:
    """Greedy actions of `learner` (no exploration) for every robot that observes."""

    def __init__(self, learner, name: str, safety: str):
        self.learner, self.name, self.safety = learner, name, safety
        self.mask_key = "action_mask" if learner.discrete else "route_mask"
        self.rng = np.random.default_rng(0)  # unused when greedy; learners take one

    def act(self, observations: dict) -> dict:
        agents = list(observations)
        actions = self.learner.act(stack(observations, agents, "observation"),
                                   stack(observations, agents, self.mask_key), 0.0, self.rng)
        return dict(zip(agents, actions))
