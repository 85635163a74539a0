# The training recipe every experiment shares (`make experiments`); the size-dependent
# keys (episodes, eval_every, eval_episodes, checkpoint_every) come from agents/experiments.py
# and the learner, robot count and seed from each job. It is the demo policy's recipe
# (agents/configs/ddqn-paper.yaml) with one process per run instead of 2 Ray workers:
# on 2 cores two single-process runs side by side collect about twice as fast as one
# 2-worker run (agents.throughput measured 1.12x for 2 workers over 1).
layout: paper
safety: none
reward: shaped
obstacles: fixed
workers: 0
lr: 0.0003
# The Huber loss's delta: 10 instead of the learners' default 1. With rewards of +10, +20 and
# -20 a delta of 1 turns most TD errors into a constant-size push (an L1 loss), and the
# Q values lagged the returns by 17 on average (R^2 -0.44 for the bundled policy on 5
# validation episodes at 8 robots); the bundled recipe with delta 10 fit them with R^2
# 0.72 / 0.69 (best / last policy), with the same best validation success, 0.95 (README,
# "Observation", "Huber delta 10").
huber_delta: 10.0
