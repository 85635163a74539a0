"""Controllers, learners and the machinery that trains and studies them.

The pipeline reads left to right: layout -> network (`networks/`) -> environment
(`sumo_env/`) -> controller -> runner -> records -> analysis (`analysis/`).

  controllers/  what decides the robots' actions: the tracking, yielding and quadrant rules, the
                reservation planner, a trained policy acting greedily, and the one
                episode loop that runs any of them
  learners/     Double-DQN/DQN, DDPG/TD3, their networks and replay, and the registry
                that builds one from a config
  training/     configs, rollout workers, the run folder and checkpoints, the two runners
                over the same learner (one process, or Ray), and DAgger from the rule
  studies/      experiments, the controller comparison, benchmarks, soak, throughput and
                the bottlenecks of a floor

The modules at this level are the commands (`python -m agents.<name>`): train, imitate,
evaluate, demo, animate, experiments, compare, bench, soak, throughput, value_fit,
agreement, standing, bottlenecks and choose. Each parses its flags,
calls into the packages and prints; none holds logic another module needs. Imports run
one way: commands -> studies -> training -> controllers, learners -> sumo_env.
"""
