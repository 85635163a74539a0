"""DAgger from the yielding rule (Ross, Gordon and Bagnell, AISTATS 2011): a Q network
taught to act as the rule on the states its own greedy driving reaches.

Round 0 lets the rule drive; every later round lets the network drive greedily. Every
state of every round is kept and labelled by the rule (a function of the observation
alone), and the network is fitted on all of them with the DQfD margin of teacher_margin
(dqn.DQNLearner.imitation_update). A network fitted on the rule's own episodes alone
errs in states the rule never reaches (two robots standing at a junction, each waiting
for the other), and there it waits for good; its own rounds put those states in the data.
The result is a policy file that `init_policy` starts a Double-DQN from, as DQfD's
pre-training on demonstrations does (README, "Learning from the teacher").
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd
import torch

from agents.controllers.episode import run_episode
from agents.controllers.policy import PolicyController, stack
from agents.controllers.rules import YieldingController
from agents.learners import make_learner
from agents.training.config import ConfigError, make_env
from agents.training.evaluation import evaluate
from agents.training.run import validation_seeds
from agents.training.seeds import train_seed

IMITATION_WORKER = 9   # its episodes draw training seeds of a worker slot no run of this project uses


@dataclass
class Round:
    round: int
    driver: str            # who drove the round's episodes: the rule, or the network
    states: int            # robot steps kept so far (all rounds)
    loss: float            # the margin loss of the round's last update
    success_rate: float    # validation, greedy, at the config's fleet size
    collisions: int
    timeouts: int


def imitate(cfg, fleets: list[int], rounds: int, updates: int, batch: int = 512, on_round=None):
    """DAgger over `rounds` rounds after the rule's; each round drives one training episode
    per fleet size in `fleets` and then makes `updates` margin updates on everything kept.
    Returns the learner (its last network), (success, state, round) of the best network by
    validation success (ties: the later round), the table of rounds and the observation size."""
    probe = make_env(cfg)
    try:
        rule = YieldingController(probe)
    except ValueError as exc:
        raise ConfigError(f"imitation learns the yielding rule: {exc}") from None
    obs_size = probe.observation_space(probe.possible_agents[0])["observation"].shape[0]
    probe.close()
    torch.manual_seed(cfg.seed)
    learner = make_learner(cfg, obs_size, device=cfg.device)
    learner.teacher = rule.actions
    rng = np.random.default_rng(cfg.seed)
    kept, table, best, episode = [], [], None, 0
    for k in range(rounds + 1):
        driver = "rule" if k == 0 else "network"
        for robots in fleets:
            env = make_env(cfg, num_robots=robots)
            controller = rule if k == 0 else PolicyController(learner, "network", env.safety)
            run_episode(env, controller, train_seed(cfg.seed, IMITATION_WORKER, episode),
                        on_step=lambda observations, *_: kept.append(
                            stack(observations, list(observations), "observation")))
            env.close()
            episode += 1
        states = np.concatenate(kept)
        kept = [states]
        for _ in range(updates):
            loss = learner.imitation_update(states[rng.integers(0, len(states), batch)])
        rows = evaluate(learner, cfg, validation_seeds(cfg), obs_size)
        row = Round(k, driver, len(states), round(loss, 5), float(rows["success"].mean()),
                    int(rows["collision"].sum()), int(rows["timed_out"].sum()))
        table.append(row)
        if best is None or row.success_rate >= best[0]:
            best = (row.success_rate, learner.policy_state(), k)
        if on_round is not None:
            on_round(row)
    return learner, best, pd.DataFrame([vars(r) for r in table]), obs_size
