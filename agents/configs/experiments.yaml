# The training recipe every experiment shares (`make experiments`); the size-dependent
# keys (episodes, eval_every, eval_episodes, checkpoint_every) come from agents/experiments.py
# and the learner, robot count and seed from each job. It is the demo policy's recipe
# (agents/configs/ddqn-paper.yaml) with one process per run instead of 2 Ray workers:
# on 2 cores two single-process runs side by side collect about twice as fast as one
# 2-worker run (agents.throughput measured 1.12x for 2 workers over 1). The learning rate
# falls linearly to a tenth of `lr` by each run's last episode (lr_decay): on the
# validation curves of fig7 and fig8 it ended higher and swung less than a constant rate
# (README, "Experiments").
layout: paper
safety: none
reward: shaped
obstacles: fixed
workers: 0
lr: 0.0003
lr_decay: 0.1
