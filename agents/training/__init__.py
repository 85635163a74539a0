"""Training: from a config to a run folder with checkpoints, by one of two runners over
the same learner.

  config.py       every hyperparameter, read from YAML and flags, checked; the env it describes
  seeds.py        which seeds are for training, validation and test
  worker.py       a rollout worker: one environment, a copy of the policy, n-step transitions
  run.py          the run folder: metrics, evaluations, best policy, exploration schedules
  checkpoint.py   checkpoints written atomically and checked on loading
  evaluation.py   loading a policy, greedy evaluation on fixed seeds, episodes with paths
  local.py        the one-process runner (no Ray, the default)
  distributed.py  the Ray runner: rollout workers, replay shards, the learner as parameter server
  imitation.py    DAgger from the yielding rule: a Q network to start a Double-DQN from
"""
