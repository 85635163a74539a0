# Stage 2 of the bundled policy's recipe (`make pretrained`, agents/pretrained/ddqn-paper.pt):
# distributed Double-DQN (2 Ray rollout workers, the learner as parameter server) that
# starts from the network stage 1 taught (agents/configs/imitate-paper.yaml; the Makefile
# gives init_policy) and learns on its own from there, safety none. Each training episode
# draws its fleet from 40 to 160 robots. Exploration is light (0.1 falling to 0.02) and
# explores with the yielding rule's action; the rule's DQfD margin (teacher_margin) keeps
# the network near it where its own returns do not say otherwise.
algo: ddqn
layout: paper
robots: 40
robots_max: 160
safety: none
reward: shaped
obstacles: fixed
seed: 0
episodes: 100
workers: 2
junction_windows: true
lane_ahead: true
exit_room: true
junction_tie: true
lr: 0.0003
explore_teacher: yielding
teacher_margin: 1.0
explore_start: 0.1
explore_final: 0.02
explore_episodes: 50
eval_every: 20
eval_episodes: 5
