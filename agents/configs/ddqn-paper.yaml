# The recipe of the policy bundled for `make demo` (agents/pretrained/ddqn-paper.pt):
# distributed Double-DQN (2 Ray rollout workers, 2 replay shards, the learner as parameter
# server) on the paper's floor, 8 robots, 5 fixed obstacles, safety none (the policy must
# avoid collisions itself). `make pretrained` retrains it from scratch with this file
# and copies best_policy.pt (the best greedy evaluation on the validation seeds).
algo: ddqn
layout: paper
robots: 8
safety: none
reward: shaped
seed: 0
episodes: 200
workers: 2
# Table 2's learning rate is 0.001; 0.0003 learned as fast and held its level better in
# our runs (see the closing note of issue 3), so the recipe uses it.
lr: 0.0003
eval_every: 20
eval_episodes: 10
