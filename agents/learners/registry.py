"""Which learner each `--algo` name builds, and what its actions look like."""
from __future__ import annotations

import numpy as np

from sumo_env.actions import CONTINUOUS_SIZE, N_ACTIONS, ROUTES


def action_type(algo: str) -> str:
    return "discrete" if algo in ("ddqn", "dqn") else "continuous"


def action_spec(algo: str) -> dict:
    """Replay layout of one action and of the mask that comes with an observation."""
    if action_type(algo) == "discrete":
        return {"action_shape": (), "action_dtype": np.int64, "mask_size": N_ACTIONS}
    return {"action_shape": (CONTINUOUS_SIZE,), "action_dtype": np.float32, "mask_size": len(ROUTES)}


def make_learner(cfg, obs_size: int, device: str = "cpu"):
    """The learner of `cfg.algo`. `device` is where its networks live: the training run's
    learner passes `cfg.device`; rollout workers and evaluation act on the CPU."""
    if cfg.algo in ("ddqn", "dqn"):
        from agents.learners.dqn import DQNLearner
        return DQNLearner(cfg, obs_size, N_ACTIONS, double=cfg.algo == "ddqn", device=device)
    from agents.learners.actor_critic import ActorCriticLearner
    return ActorCriticLearner(cfg, obs_size, CONTINUOUS_SIZE, twin=cfg.algo == "td3", device=device)
