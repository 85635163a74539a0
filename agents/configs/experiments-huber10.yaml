# The experiments' recipe as it was before lr_decay (agents/configs/experiments.yaml with a
# constant learning rate) with the Huber loss's delta at 10 instead of the learners'
# default 1. With rewards of +10, +20 and -20 a delta of 1 turns most TD errors into a
# push of constant size, and Q lags the returns. Its full run
# (python -m agents.experiments --recipe agents/configs/experiments-huber10.yaml
#  --runs runs/experiments-huber10 --reports reports/huber10) is committed in
# reports/huber10/: values that fit better and every 8-robot learner higher, but Double-DQN
# with 1 robot never learns to deliver (README, "Experiments").
layout: paper
safety: none
reward: shaped
obstacles: fixed
workers: 0
lr: 0.0003
huber_delta: 10.0
