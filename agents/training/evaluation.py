"""Greedy evaluation of a trained policy (and of the rules beside it) on fixed seeds, and
loading a policy from its checkpoint: what validation during training, `agents.evaluate`,
the demo and every study share."""
from __future__ import annotations

import tempfile
from pathlib import Path

import numpy as np
import pandas as pd

from agents.controllers.episode import run_episode, run_episodes
from agents.controllers.planner import ReservationPlanner
from agents.controllers.policy import PolicyController
from agents.controllers.rules import BalancedTrackingController, TrackingController, YieldingController
from agents.learners import make_learner
from agents.training import checkpoint
from agents.training.config import make_config, make_env
from analysis.metrics import deliveries_per_hour
from networks.layout import LayoutError
from networks.random_floor import random_layout
from sumo_env import ConfigError as EnvConfigError
from sumo_env.fleet import free_time


def load_policy(path, **env_overrides):
    """The learner of a checkpoint, ready to act, the config it was trained with (with
    `env_overrides` such as layout or robots applied), and the checkpoint's payload."""
    payload = checkpoint.load(path)
    overrides = {k: v for k, v in env_overrides.items() if v is not None}
    if "robots" in overrides:  # evaluated on a fixed fleet, whatever range it was trained on
        overrides["robots_max"], overrides["fleet_draw"] = 0, "episodes"
    overrides["eval_shift"] = 0.0  # how the run validated does not bind how its policy is evaluated
    cfg = make_config(payload["config"], overrides)
    learner = make_learner(cfg, payload["obs_size"])
    state = payload["learner"]
    if payload.get("policy_only"):
        learner.load_policy_state(state)
    else:
        learner.load_state_dict(state)
    return learner, cfg, payload


def greedy_episodes(env, learner, seeds, name: str = "policy") -> pd.DataFrame:
    """Greedy episodes of `learner` on `seeds` in `env`: one row per robot and episode."""
    return run_episodes(env, PolicyController(learner, name, safety=env.safety), seeds)


def check_observation(env, cfg, obs_size: int) -> None:
    """Refuse an environment whose observation is not the size the policy was trained on."""
    got = env.observation_space(env.possible_agents[0])["observation"].shape[0]
    if got != obs_size:
        raise checkpoint.CheckpointError(f"the checkpoint expects {obs_size} observation values but this "
                                         f"environment gives {got}; evaluate with its own observation options "
                                         f"({checkpoint.observation_options(cfg.to_dict())})")


def evaluate(learner, cfg, seeds, obs_size: int) -> pd.DataFrame:
    """Greedy episodes of a policy in the environment its config describes."""
    env = make_env(cfg)
    try:
        check_observation(env, cfg, obs_size)
        return greedy_episodes(env, learner, seeds, name=cfg.algo)
    finally:
        env.close()


RANDOM_FLOOR_DRAWS = 20   # floors drawn from one seed before giving up on it


def random_floor_env(seed: int, folder, build):
    """The first floor drawn from `seed` (networks.random_floor) that builds and on which
    `build(layout, rng)` can make its environment (the fleet fits; `rng` is the floors'
    generator, for a build that draws its fleet too): (layout name, environment)."""
    rng = np.random.default_rng(seed)
    name = f"random{seed}"
    for _ in range(RANDOM_FLOOR_DRAWS):
        layout = random_layout(rng, name, Path(folder))
        try:
            return name, build(layout, rng)
        except (LayoutError, EnvConfigError):
            continue
    raise EnvConfigError(f"none of {RANDOM_FLOOR_DRAWS} floors drawn from seed {seed} builds and holds the fleet; "
                         f"use fewer robots")


def evaluate_rule(name: str, cfg, seeds, **env_options) -> pd.DataFrame:
    """A non-learning controller by name (see rule_controller) on `seeds`, beside a policy."""
    controller, env = rule_controller(name, cfg, **env_options)
    try:
        return run_episodes(env, controller, seeds)
    finally:
        env.close()


def evaluate_on_random_floors(learner, cfg, seeds, obs_size: int, baselines=()) -> pd.DataFrame:
    """Greedy episodes of a policy, each on a floor of its own drawn from the episode's seed
    (networks.random_floor), and with `baselines` (non-learning controllers by name) on the
    same floor and seed. Rows carry the floor's name in `floor`."""
    frames = []
    for seed in seeds:
        with tempfile.TemporaryDirectory(prefix="random-floor-") as folder:
            floor, env = random_floor_env(seed, folder, lambda layout, _: make_env(cfg, layout=layout))
            layout = str(Path(folder) / f"{floor}.yaml")
            try:
                check_observation(env, cfg, obs_size)
                frames.append(greedy_episodes(env, learner, [seed], name=cfg.algo).assign(floor=floor))
            finally:
                env.close()
            for name in dict.fromkeys(baselines):
                frames.append(evaluate_rule(name, cfg, [seed], layout=layout).assign(floor=floor))
    return pd.concat(frames, ignore_index=True)


# What a non-learning controller reads and sends, whatever a policy beside it was trained
# with: discrete compass actions and the plain observation (no occupancy grid, no windows,
# no exit traffic).
RULE_ENV_OPTIONS = {"action_type": "discrete", "occupancy_patch": 0, "route_actions": "compass",
                    "junction_windows": False, "exit_traffic": False, "leg_ahead": False,
                    "lane_ahead": False, "exit_room": False, "junction_tie": False,
                    "fleet_density": False}


def rule_env(cfg, controller_safety: str, **options):
    """The environment a non-learning controller runs in beside a policy: the policy's
    floor and robots, the controller's own safety and RULE_ENV_OPTIONS (`options` may
    override them)."""
    return make_env(cfg, safety=controller_safety, **{**RULE_ENV_OPTIONS, **options})


RULE_CONTROLLERS = ("tracking", "tracking-balanced", "planner", "yielding")   # the names rule_controller knows


def rule_controller(name: str, cfg, **env_options):
    """A non-learning controller by name ("tracking", "tracking-balanced", "planner" or
    "yielding") and the environment it runs in, with the safety it is meant for: tracking
    under the shield (the balanced one seeing the exits' traffic), the planner on its own
    reservations and yielding on what it observes (both safety "none")."""
    if name == "tracking":
        return TrackingController(), rule_env(cfg, TrackingController.safety, **env_options)
    if name == "tracking-balanced":
        env = rule_env(cfg, BalancedTrackingController.safety, **{**env_options, **BalancedTrackingController.env_options})
        return BalancedTrackingController(env), env
    if name == "yielding":
        env = rule_env(cfg, YieldingController.safety, **{**env_options, **YieldingController.env_options})
        return YieldingController(env), env
    env = rule_env(cfg, ReservationPlanner.safety, **env_options)
    return ReservationPlanner(env), env


def policy_controller(learner, cfg, name: str | None = None, **env_options):
    """A trained policy as a controller, in the environment its config describes."""
    return PolicyController(learner, name or cfg.algo, cfg.safety), make_env(cfg, **env_options)


def episode_with_paths(controller, cfg, layout: str, robots: int, seed: int, **env_options):
    """One episode with every robot's driven path: (records, paths, start points, floor,
    obstacles), for the demo's and fig. 13-14's drawings."""
    env = make_env(cfg, layout=layout, num_robots=robots, safety=controller.safety, record_paths=True,
                   **env_options)
    try:
        records = run_episode(env, controller, seed=seed)
        starts = {r.name: tuple(env.floor.lane_point(s.edge, s.lane, s.pos)) for r, s in zip(env.robots, env.starts)}
        return records, env.paths(), starts, env.floor, env.obstacles
    finally:
        env.close()


def completion_over_bound(records: pd.DataFrame, layout) -> pd.Series:
    """Per controller, the mean over episodes of the fleet's completion (its last delivery)
    over the episode's free-flow bound: the slowest robot's task (start -> K -> M) at full
    speed plus both dwells (sumo_env.fleet.free_time, which the deadlines are reckoned
    from). Episodes in which a robot did not deliver have no fleet completion and are left
    out."""
    episodes = records.assign(free=[free_time(layout, d) for d in records["task_distance"]])
    fleet = episodes.groupby(["controller", "seed"], sort=False).agg(
        done=("success", "all"), completion=("completion_time", "max"), bound=("free", "max"))
    fleet = fleet[fleet["done"]]
    return (fleet["completion"] / fleet["bound"]).groupby(level="controller", sort=False).mean()


def comparison(records: pd.DataFrame, shift: float | None = None, layout=None) -> pd.DataFrame:
    """Success rate, collisions, mean completion and idle time and detours (junctions left by
    a longer way than the shortest) per robot, per controller; with `shift` (lifelong
    episodes of that many seconds) deliveries an hour instead of the task figures; with the
    episodes' `layout` (one task each) also the fleet's completion over the free-flow bound."""
    g = records.groupby("controller", sort=False)
    table = pd.DataFrame({
        "episodes": g["seed"].nunique(),
        "robots": g.size(),
        "success_rate": g["success"].mean(),
        "collisions": g["collision"].sum(),
        "timeouts": g["timed_out"].sum(),
        "completion_time_s": records[records["success"]].groupby("controller", sort=False)["completion_time"].mean(),
        "idle_time_s": g["idle_time"].mean(),
        "detours": g["detours"].mean(),
    })
    if layout is not None and shift is None:
        table["completion_over_bound"] = completion_over_bound(records, layout)
    if shift is not None:   # a shift's robots keep taking orders: no one task succeeds or times out
        table["deliveries_per_hour"] = pd.Series({c: deliveries_per_hour(r, shift) for c, r in g}) / table["episodes"]
        table = table[["episodes", "robots", "deliveries_per_hour", "collisions", "idle_time_s", "detours"]]
    return table
