# Double-DQN under the shield's zone control (safety: shield), where no robot can collide
# and the policy's job is efficiency (issue 15, item 6): 40 robots on the paper floor,
# route actions ranked by the way on to the target (0 the shortest) and the exit-traffic
# features (how full each aisle leaving the coming junction is), one process.
# python -m agents.train --config agents/configs/ddqn-shield.yaml [--seed N] [--out DIR]
# takes 17 to 21 min on this 2-core machine; the README ("Learning under the shield") gives
# what its runs deliver in saturated shifts against tracking under the shield. compile
# makes it faster, but compiled runs do not always repeat exactly (README, `compile`).
# The bundled policy was trained before the shield's rules were its defaults, so the recipe
# turns them off; trained with them (on 93890ff, seeds 0-2) it fell behind tracking at 160
# robots (README, "The bundled shield policy").
algo: ddqn
layout: paper
robots: 40
safety: shield
zone_order: arrival
station_lanes: false
exit_first: false
lane_room: false
reward: shaped
seed: 0
episodes: 200
workers: 0
lr: 0.0003
route_actions: ranked
exit_traffic: true
compile: true
eval_every: 20
eval_episodes: 10
