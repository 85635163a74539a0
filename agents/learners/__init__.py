"""The learners, each readable on its own (CleanRL's single-file style), and the registry
that builds one from a training config.

  registry.py      which learner each `--algo` name builds and what its actions look like
  dqn.py           DQN and Double-DQN (the paper's learner), shared by every robot
  actor_critic.py  DDPG and TD3 on the continuous action variant
  networks.py      the Q, actor and critic networks (MLP or the occupancy-grid encoder)
  replay.py        uniform and prioritized replay in preallocated arrays
"""
from agents.learners.registry import action_spec, action_type, make_learner

__all__ = ["action_spec", "action_type", "make_learner"]
