"""Studies: what the project measures, each run by a command of the same name.

  jobs.py         resumable jobs in a pool of processes (one simulation each)
  experiments.py  the paper's figures 7-14 and Table 3: what is trained and evaluated
  compare.py      tracking, the reservation planner and Double-DQN, one task and lifelong
  value_fit.py    fig. 10: R^2 of a learner's Q against the returns it then collects, and by steps left
  agreement.py    how often a policy acts as the yielding rule would, per speed command of the rule
  bottlenecks.py  the junctions and stations that cap a floor under the shield
  standing.py     why robots stand without the shield, each standing step booked to one cause
  choose.py       one run among a recipe's seeds, picked on spare validation shifts, to bundle
  bench.py        the performance suite (step, learner, replay, collection, memory)
  env_bench.py    env.step against a bare libsumo loop over the same robots
  throughput.py   transitions a second of the training runners per worker count
  soak.py         a long training watched from outside for leaks and leftover processes
"""
