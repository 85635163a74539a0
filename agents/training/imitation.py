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

Each state is labelled as it is made, by the rule built for the floor it was made on: the
rule reads distances in that floor's aisle lengths, so `floors` random training floors
(each round one episode on each, of `floor_robots` robots) get labels of their own.
"""
from __future__ import annotations

import tempfile
from dataclasses import dataclass, replace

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
from agents.training.worker import training_floors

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


def imitate(cfg, fleets: list[int], rounds: int, updates: int, batch: int = 512, on_round=None,
            floors: int = 0, floor_robots: int = 20):
    """DAgger over `rounds` rounds after the rule's; each round drives one training episode
    per fleet size in `fleets` on the config's layout, and one of `floor_robots` robots on
    each of `floors` random training floors, and then makes `updates` margin updates on
    everything kept. Returns the learner (its last network), (success, state, round) of the
    best network by validation success on the layout (ties: the later round), the table of
    rounds and the observation size."""
    probe = make_env(cfg)
    try:
        YieldingController(probe)
    except ValueError as exc:
        raise ConfigError(f"imitation learns the yielding rule: {exc}") from None
    obs_size = probe.observation_space(probe.possible_agents[0])["observation"].shape[0]
    probe.close()
    with tempfile.TemporaryDirectory(prefix="imitation-floors-") as folder:
        floor_cfg = replace(cfg, robots=floor_robots, robots_max=0, random_floors=floors)
        drives = [(None, robots) for robots in fleets]
        drives += [(layout, floor_robots) for layout in (training_floors(floor_cfg, folder) if floors else [])]
        return _rounds(cfg, drives, rounds, updates, batch, on_round, obs_size)


def _rounds(cfg, drives, rounds, updates, batch, on_round, obs_size):
    """imitate's rounds over `drives`, (layout or None for the config's, robots) per episode."""
    torch.manual_seed(cfg.seed)
    learner = make_learner(cfg, obs_size, device=cfg.device)
    rng = np.random.default_rng(cfg.seed)
    kept, labels, table, best, episode = [], [], [], None, 0
    for k in range(rounds + 1):
        driver = "rule" if k == 0 else "network"
        for layout, robots in drives:
            env = make_env(cfg, num_robots=robots, **({"layout": layout} if layout else {}))
            rule = YieldingController(env)

            def keep(observations, *_, rule=rule):
                states = stack(observations, list(observations), "observation")
                kept.append(states)
                labels.append(rule.actions(states))   # by this floor's rule, on the moves the observation implies

            controller = rule if k == 0 else PolicyController(learner, "network", env.safety)
            run_episode(env, controller, train_seed(cfg.seed, IMITATION_WORKER, episode), on_step=keep)
            env.close()
            episode += 1
        states, told = np.concatenate(kept), np.concatenate(labels)
        kept, labels = [states], [told]
        for _ in range(updates):
            pick = rng.integers(0, len(states), batch)
            loss = learner.imitation_update(states[pick], told[pick])
        rows = evaluate(learner, cfg, validation_seeds(cfg), obs_size)
        row = Round(k, driver, len(states), round(loss, 5), float(rows["success"].mean()),
                    int(rows["collision"].sum()), int(rows["timed_out"].sum()))
        table.append(row)
        if best is None or row.success_rate >= best[0]:
            best = (row.success_rate, learner.policy_state(), k)
        if on_round is not None:
            on_round(row)
    return learner, best, pd.DataFrame([vars(r) for r in table]), obs_size
