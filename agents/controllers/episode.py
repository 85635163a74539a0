"""The one episode loop: any controller, any environment, one row per robot."""
from __future__ import annotations

import pandas as pd


def run_episode(env, controller, seed: int, on_step=None) -> pd.DataFrame:
    """Reset with `seed` and let `controller` act for the robots still on the floor until
    none is left. `on_step(observations, actions, rewards, terminations, truncations)`, if
    given, sees every step (fig. 10's value fit, animation frames).

    Returns the environment's episode records with the controller's name, the seed, the
    episode's reward per robot step, its safety and (under the shield) its zone order."""
    observations, _ = env.reset(seed=int(seed))
    reward_sum, robot_steps = 0.0, 0
    while env.agents:
        actions = controller.act(observations)
        stepped, rewards, terminations, truncations, _ = env.step(actions)
        if on_step is not None:
            on_step(observations, actions, rewards, terminations, truncations)
        reward_sum += sum(rewards.values())
        robot_steps += len(rewards)
        observations = {a: stepped[a] for a in env.agents}
    records = pd.DataFrame(env.episode_records())
    records.insert(0, "seed", int(seed))
    records.insert(0, "controller", controller.name)
    records["reward_per_step"] = reward_sum / max(robot_steps, 1)
    records["safety"] = env.safety   # and the shield's queue order: rows of differently run episodes stay apart
    records["zone_order"] = env.zone_order if env.safety == "shield" else ""
    return records


def run_episodes(env, controller, seeds) -> pd.DataFrame:
    """`run_episode` on each seed in turn, in one table."""
    return pd.concat([run_episode(env, controller, s) for s in seeds], ignore_index=True)
