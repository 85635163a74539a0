# The recipe of the policy bundled for `make demo` (agents/pretrained/ddqn-paper.pt):
# Double-DQN on the paper's floor, 8 robots, 5 fixed obstacles, safety none (the policy
# must avoid collisions itself). `make pretrained` retrains it from scratch with this file.
algo: ddqn
layout: paper
robots: 8
safety: none
reward: shaped
seed: 0
episodes: 200
eval_every: 20
eval_episodes: 10
