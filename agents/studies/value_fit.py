"""Fig. 10's fit: how well a learner's value estimates predict what it then collects.

The paper reports R^2 (eq. 19) per algorithm without saying what is fitted. Our
definition: on greedy test episodes, every robot step t is one point, with
    Y_hat_t = Q(s_t, a_t)   the learner's estimate (DDPG/TD3: the first critic),
    Y_t     = sum_{k>=0} gamma^k r_{t+k}   the discounted return the robot then collected
            until its task ended (eq. 19's Y).
R^2 = 1 - sum (Y - Y_hat)^2 / sum (Y - mean Y)^2 over all points of a run (pooled over
its episodes and robots). A robot cut off by the episode's time limit has its return
truncated there; its points are left out, since their Y is not what Q estimates.
"""
from __future__ import annotations

import numpy as np

from agents.controllers.episode import run_episode
from agents.controllers.policy import PolicyController, stack
from analysis.metrics import discounted_returns


def fit_statistics(env, learner, seed: int, gamma: float) -> dict:
    """Run one greedy episode; return the sums R^2 is pooled from: n, sum Y, sum Y^2,
    sum (Y - Y_hat)^2, sum Y_hat, and how many robots were left out (truncated)."""
    values: dict[str, list] = {}
    rewards: dict[str, list] = {}
    cut: set = set()

    def observe(observations, actions, reward, terminations, truncations):
        agents = list(observations)
        q = learner.q_values(stack(observations, agents, "observation"), np.stack([actions[a] for a in agents]))
        for k, a in enumerate(agents):
            values.setdefault(a, []).append(float(q[k]))
            rewards.setdefault(a, []).append(float(reward[a]))
            if truncations[a]:
                cut.add(a)

    run_episode(env, PolicyController(learner, "policy", env.safety), seed, on_step=observe)
    y, y_hat = [], []
    for a in values:
        if a in cut:
            continue
        y.append(discounted_returns(rewards[a], gamma))
        y_hat.append(np.asarray(values[a]))
    y = np.concatenate(y) if y else np.zeros(0)
    y_hat = np.concatenate(y_hat) if y_hat else np.zeros(0)
    return {"points": int(len(y)), "sum_y": float(y.sum()), "sum_y2": float((y ** 2).sum()),
            "sum_sq_error": float(((y - y_hat) ** 2).sum()), "sum_y_hat": float(y_hat.sum()),
            "truncated_robots": len(cut)}
