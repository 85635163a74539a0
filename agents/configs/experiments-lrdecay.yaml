# The experiments' recipe (agents/configs/experiments.yaml) with the learning rate falling
# linearly to a tenth of its start by each run's last episode (lr_decay: 0.1), against the
# swings of validation success late in training. Its full run:
# python -m agents.experiments --recipe agents/configs/experiments-lrdecay.yaml
#   --runs runs/experiments-lrdecay --reports reports/lrdecay
layout: paper
safety: none
reward: shaped
obstacles: fixed
workers: 0
lr: 0.0003
lr_decay: 0.1
