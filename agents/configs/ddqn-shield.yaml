# Double-DQN under the shield's zone control (safety: shield), where no robot can collide
# and the policy's job is efficiency (issue 15, item 6): 40 robots on the paper floor, under
# the shield's default rules (least slack first, station lanes, exit first, room by lane:
# sumo_env.env.SHIELD_DEFAULTS), the exit-traffic features (how full each aisle leaving
# the coming junction is) and balanced tracking's ways only (route_actions:
# shortest-balanced, ranked's observation and action layout with equally short ways least
# full first and only rank 0 allowed), so that the policy learns speeds and lanes while its
# robots spread over equally short ways; one process.
# python -m agents.train --config agents/configs/ddqn-shield.yaml [--seed N] [--out DIR]
# takes 13 to 20 min on this 2-core machine; the README ("The bundled shield policy") gives
# what its runs deliver in saturated shifts against tracking under the shield. compile
# makes it faster, but compiled runs do not always repeat exactly (README, `compile`).
# With route actions of its own (route_actions: ranked) under these rules it sent robots
# through other exits and fell behind tracking at 160 robots (README, "The shield policy
# and the shield's rules"); with the shortest ways only (route_actions: shortest) it came
# level with tracking (README, "The bundled shield policy").
algo: ddqn
layout: paper
robots: 40
safety: shield
reward: shaped
seed: 0
episodes: 200
workers: 0
lr: 0.0003
route_actions: shortest-balanced
exit_traffic: true
compile: true
eval_every: 20
eval_episodes: 10
