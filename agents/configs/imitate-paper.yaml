# Stage 1 of the bundled policy's recipe (`make pretrained`): `python -m agents.imitate`
# teaches a Q network the yielding rule by DAgger on the paper's floor (fleets of 40, 80
# and 160 robots, safety none) and, with the Makefile's --floors 20, on 20 random training
# floors of 20 robots each round. The network sees what the rule reads (junction_windows,
# lane_ahead, exit_room) and who goes first on a tie (junction_tie). Adam with a small
# epsilon: the recipe's RMSprop floor of 0.01 all but stops the margin loss (docs/training-notes.md,
# "Who goes first, and the states a policy reaches itself").
algo: ddqn
layout: paper
robots: 40
safety: none
reward: shaped
obstacles: fixed
seed: 0
junction_windows: true
lane_ahead: true
exit_room: true
junction_tie: true
lr: 0.0003
optimizer: adam
optimizer_eps: 0.00000001
eval_episodes: 5
