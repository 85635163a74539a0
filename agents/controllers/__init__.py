"""What decides the robots' actions. Every controller has a `name`, the `safety` it is
meant to run with, and `act(observations) -> actions`, so every comparison (rules,
planner, learners) runs through the one episode loop in `episode.py`.

  rules.py        the paper's tracking controller (and balanced tracking), the yielding rule
                  that drives without the shield, and Table 1's quadrant rules
  reservation.py  the planner's segment graph, reservation table and safe-interval A*
  planner.py      the reservation planner (a central fleet manager)
  policy.py       a trained learner acting greedily, as a controller
  episode.py      one episode of any controller: reset, act until the floor is empty, records
"""
