"""Why robots stand without the shield: each robot step spent standing (slower than
observation.STANDING), booked to the first cause its observation shows, for the yielding rule
or a policy that observes what the rule does (junction_windows, lane_ahead, exit_room).

Under safety="none" nothing holds a robot but its controller, so where a fleet loses time is
in what its robots wait for. The causes, in the order they are checked:

  dwelling      loading, unloading or being docked (SUMO drives it into the station)
  queued        a robot stands right ahead on its own line of travel (within a body and a
                gap, plus QUEUE_MARGIN)
  held_on       at its junction (within the rule's COMMIT + BESIDE of the stop line),
                which a robot from another aisle is crossing now
  held_coming   at its junction, which a robot from another aisle that arrives no later
                will hold when it gets there (junction_clear_wait; that robot may itself
                stand and wait)
  tie_yield     at its junction, yielding on a tie by the fixed convention (junction_tie)
  no_room       at its junction, the lane of the exit it asked for has no room for it
  beside        at its junction, waiting for the robot level with it in the next lane
                of its own aisle (the two may turn into one lane)
  free          none of these: starting up, or a choice of its own controller

A fleet whose standing is mostly queued behind robots held_coming loses its time in the
order robots take turns at junctions; one mostly no_room, in full aisles beyond them."""
from __future__ import annotations

import functools

import numpy as np
import pandas as pd

from agents.controllers.episode import run_episode
from agents.controllers.policy import stack
from agents.controllers.rules import YieldingController
from sumo_env.actions import decode
from sumo_env.observation import STANDING, junction_tie

CAUSES = ("dwelling", "queued", "held_on", "held_coming", "tie_yield", "no_room", "beside", "free")
QUEUE_MARGIN = 1.0   # m beyond a body and a gap within which the robot ahead counts as the one it queues behind


def observation_problem(env) -> str | None:
    """Why the standing of `env`'s robots cannot be told apart, or None: it must run
    without the shield and observe what the yielding rule does."""
    if env.safety != "none":
        return (f"runs under safety={env.safety!r}, where the shield holds its robots itself; "
                "python -m agents.bottlenecks says where")
    missing = [f"{key}=true" for key in YieldingController.env_options if getattr(env, key, None) is not True]
    if env.route_actions != "compass":
        missing.append("route_actions=compass")
    if missing:
        return (f"observes without {', '.join(missing)}, the yielding rule's features, so its standing "
                "cannot be told apart")
    return None


class StandingWatch:
    """Robot steps spent standing per cause (CAUSES), over the steps it is shown."""

    def __init__(self, env):
        self.rule = YieldingController(env)   # its feature columns and constants, not its actions
        self.steps = dict.fromkeys(CAUSES, 0)
        self.robot_steps = 0

    def step(self, observations, actions, *_):
        agents = list(observations)
        if not agents:
            return
        rule = self.rule
        obs = stack(observations, agents, "observation")
        col = functools.partial(rule._column, obs)
        self.robot_steps += len(agents)
        standing = col("speed") * rule._max_speed < STANDING
        to_junction = col("junction_distance") * rule._spacing
        near = (to_junction > 0) & (to_junction < rule.COMMIT + rule.BESIDE)
        route = decode(np.array([actions[a] for a in agents]))[2]
        room = obs[np.arange(len(agents)), np.array(rule._room)[route]] * rule._sensor
        clear_wait = col("junction_clear_wait")
        tie = junction_tie(clear_wait, col("junction_foe_eta_gap"), col("junction_foe_distance"),
                           col("heading_east"), col("heading_north"), col("junction_foe_side"))
        held = np.where(tie != 0, tie < 0, clear_wait > 0)
        ahead = col("lane_ahead_distance") * rule._sensor
        tests = {
            "dwelling": (col("dwelling") > 0) | (col("docking") > 0),
            "queued": ahead < rule._length + rule.GAP + QUEUE_MARGIN,
            "held_on": near & held & (tie == 0) & (col("junction_foe_distance") <= 0),
            "held_coming": near & held & (tie == 0),
            "tie_yield": near & (tie < 0),
            "no_room": near & (room < rule._length + rule.GAP),
            "beside": near & rule._must_wait(obs),
        }
        left = standing.copy()
        for cause in CAUSES[:-1]:
            booked = left & tests[cause]
            self.steps[cause] += int(booked.sum())
            left &= ~booked
        self.steps["free"] += int(left.sum())


def standing(env, controller, seeds) -> tuple[pd.DataFrame, pd.DataFrame]:
    """Episodes of `controller` in `env` (safety "none", the rule's observation options) on
    `seeds`: (per cause, the robot-seconds standing per episode and their share of all the
    standing; per episode, its success and the share of robot steps spent standing)."""
    step_s = env.step_length
    totals = dict.fromkeys(CAUSES, 0)
    rows = []
    for seed in seeds:
        watch = StandingWatch(env)
        records = run_episode(env, controller, seed, on_step=watch.step)
        stood = sum(watch.steps.values())
        rows.append({"seed": seed, "success": float(records["success"].mean()),
                     "standing_share": stood / max(watch.robot_steps, 1),
                     "standing_s_per_robot": stood * step_s / max(len(records), 1)})
        for cause, n in watch.steps.items():
            totals[cause] += n
    episodes = max(len(rows), 1)
    every = max(sum(totals.values()), 1)
    causes = pd.DataFrame({"cause": CAUSES,
                           "robot_s_per_episode": [totals[c] * step_s / episodes for c in CAUSES],
                           "share": [totals[c] / every for c in CAUSES]})
    return causes, pd.DataFrame(rows)
