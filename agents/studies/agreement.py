"""How often a policy acts as the yielding rule would, on the policy's own greedy episodes:
the check that a policy taught by the rule (teacher_margin) learned it, per speed command
the rule gives (a policy that cruises as the rule does but never brakes when it does shows
it here, and not in its success at small fleets)."""
from __future__ import annotations

import numpy as np
import pandas as pd

from agents.controllers.episode import run_episode
from agents.controllers.policy import PolicyController, stack
from agents.controllers.rules import YieldingController
from sumo_env.actions import SPEEDS, decode


def agreement(env, learner, seeds) -> pd.DataFrame:
    """Greedy episodes of `learner` in `env` (which needs the rule's observation options) on
    `seeds`; per speed command of the rule: the robot steps it gave that command, the share
    of them where the policy chose exactly the rule's action, and the share where the
    policy's speed command leaves the robot at the speed the rule's would (from a
    standstill, hold and stop both leave it standing), whatever its lane and route."""
    rule = YieldingController(env)
    given, agreed, same_speed = (np.zeros(len(SPEEDS), dtype=np.int64) for _ in range(3))

    def compare(observations, actions, *_):
        agents = list(observations)
        obs = stack(observations, agents, "observation")
        taught = rule.actions(obs, stack(observations, agents, "action_mask"))
        speed = decode(taught)[0]
        chosen = np.array([actions[a] for a in agents])
        after = rule.next_speeds(obs)
        rows = np.arange(len(agents))
        np.add.at(given, speed, 1)
        np.add.at(agreed, speed, chosen == taught)
        np.add.at(same_speed, speed, np.isclose(after[rows, decode(chosen)[0]], after[rows, speed]))

    for seed in seeds:
        run_episode(env, PolicyController(learner, "policy", env.safety), seed, on_step=compare)
    return pd.DataFrame({"rule's speed": SPEEDS, "robot_steps": given,
                         "agreed_share": np.where(given > 0, agreed / np.maximum(given, 1), np.nan),
                         "same_speed_share": np.where(given > 0, same_speed / np.maximum(given, 1), np.nan)})
