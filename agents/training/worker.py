"""A rollout worker: one environment (one SUMO process), a copy of the policy, and its own
exploration level. The same class runs in the trainer's process (`--workers 0`) and inside
a Ray actor (`agents.training.distributed`).

Every robot's step is one transition (s, a, r, s', mask(s'), done) in the shared pool:
centralised training on everyone's experience, decentralised execution on each robot's own
observation. `done` is 1 only when a robot's task ended (delivered, collided, timed out);
an episode cut at max_time is a truncation, and its last transition still bootstraps.
With `n_step` > 1 the transitions are n-step ones (as in Ape-X): the reward is the
discounted sum of the next n rewards and `discount` is gamma^n (fewer steps at a task's end).
"""
from __future__ import annotations

import shutil
import tempfile
from collections import deque
from pathlib import Path

import numpy as np
import pandas as pd

from agents.controllers.policy import stack
from agents.learners import action_type, make_learner
from agents.learners.replay import FIELDS, UNLABELLED
from agents.training.config import ConfigError, make_env, validation_options
from agents.training.evaluation import greedy_episodes, random_floor_env
from agents.training.seeds import TRAIN_FLOOR_SEED_BASE, train_seed
from analysis.metrics import deliveries_per_hour
from sumo_env import ConfigError as EnvConfigError
from sumo_env import SimulationError


class RepeatedExploration:
    """Temporally extended epsilon-greedy ("ez-greedy", Dabney, Ostrovski and Barreto, ICLR
    2021): with probability epsilon a robot draws a random allowed action and keeps it for a
    duration drawn from a zeta distribution with mean about `mean_repeat` steps (while the
    mask allows it), else it acts greedily. One-step random actions almost never string
    together the few steps of braking that yielding at a junction takes; held ones do."""

    def __init__(self, mean_repeat: float, rng: np.random.Generator):
        # zeta(a) has mean zeta(a - 1) / zeta(a); solve for the exponent with that mean
        from scipy.optimize import brentq
        from scipy.special import zeta
        self.exponent = brentq(lambda a: zeta(a - 1) / zeta(a) - mean_repeat, 2.0 + 1e-9, 50.0)
        self.rng, self.held = rng, {}   # agent -> [action, steps left]

    def act(self, policy, agents: list, obs: np.ndarray, mask: np.ndarray, eps: float) -> np.ndarray:
        actions = policy.act(obs, mask, 0.0, self.rng)
        allowed = mask.astype(bool)
        start = self.rng.random(len(agents)) < eps
        for k, agent in enumerate(agents):
            held = self.held.get(agent)
            if held is not None and held[1] > 0 and allowed[k, held[0]]:
                actions[k] = held[0]
                held[1] -= 1
            elif start[k] and allowed[k].any():
                actions[k] = self.rng.choice(np.flatnonzero(allowed[k]))
                self.held[agent] = [int(actions[k]), min(int(self.rng.zipf(self.exponent)), 1000) - 1]
            else:
                self.held.pop(agent, None)
        return actions

    def clear(self):
        self.held.clear()


def episode_summary(records: pd.DataFrame, reward_sum: float, robot_steps: int, shift: float = 0.0) -> dict:
    """One row of the metrics CSV from the environment's per-robot episode records
    (`shift`: the length of a lifelong episode, for its deliveries an hour). `detours` is
    per robot: a policy that circles instead of delivering shows there first."""
    delivered = records[records["success"]]
    return {
        "robots": len(records),
        "success_rate": float(records["success"].mean()),
        "collisions": int(records["collision"].sum()),
        "timeouts": int(records["timed_out"].sum()),
        "completion_time": float(delivered["completion_time"].mean()) if len(delivered) else float("nan"),
        "fleet_completion_time": float(records["completion_time"].max()) if len(delivered) == len(records) else float("nan"),
        "idle_time": float(records["idle_time"].mean()),
        "reward_per_step": reward_sum / max(robot_steps, 1),
        "robot_steps": robot_steps,
        "stranded": int(records["stranded"].sum()) if "stranded" in records else 0,
        "deliveries_per_hour": deliveries_per_hour(records, shift),
        "detours": float(records["detours"].mean()),
    }


class NStepAccumulator:
    """Turns each robot's one-step experience into n-step transitions
    (s_t, a_t, sum_{k<m} gamma^k r_{t+k}, s_{t+m}, mask(s_{t+m}), done, gamma^m), m = n,
    or the steps left when the robot's task ends; each keeps the teacher's action on s_t
    (`told`, UNLABELLED if none)."""

    def __init__(self, n: int, gamma: float):
        self.n, self.gamma = n, gamma
        self.pending: dict[str, deque] = {}

    def clear(self):
        self.pending.clear()

    def step(self, agents, obs, actions, rewards, next_obs, next_mask, done, ended, out: dict, told=None):
        for k, agent in enumerate(agents):
            q = self.pending.setdefault(agent, deque())
            q.append((obs[k], actions[k], rewards[k], UNLABELLED if told is None else told[k]))
            if len(q) < self.n and not ended[k]:
                continue
            while q:
                ret = sum(r * self.gamma ** j for j, (_, _, r, _) in enumerate(q))
                o, a, _, t = q[0]
                for key, value in (("obs", o), ("action", a), ("reward", ret), ("next_obs", next_obs[k]),
                                   ("next_mask", next_mask[k]), ("done", done[k]),
                                   ("discount", self.gamma ** len(q)), ("told", t)):
                    out[key].append(value)
                q.popleft()
                if not ended[k]:
                    break
            if ended[k]:
                del self.pending[agent]


def training_floors(cfg, folder: str) -> list[str]:
    """The layout files of the `random_floors` floors training also runs on, written to
    `folder`: floor k is the first drawn from seed TRAIN_FLOOR_SEED_BASE + k that builds
    and holds the largest fleet training draws (test floors are drawn from test seeds)."""
    robots = max(cfg.robots, cfg.robots_max)
    floors = []
    for k in range(cfg.random_floors):
        try:
            name, env = random_floor_env(TRAIN_FLOOR_SEED_BASE + k, folder, lambda layout, _: make_env(
                cfg, layout=layout, num_robots=robots))
        except EnvConfigError as exc:
            raise ConfigError(f"random_floors={cfg.random_floors}: {exc} (training draws up to {robots}: lower "
                              f"robots_max or robots, or set random_floors=0)") from None
        env.close()
        floors.append(str(Path(folder) / f"{name}.yaml"))
    return floors


class RolloutWorker:
    def __init__(self, cfg, index: int = 0, explore: float | None = None):
        self.cfg, self.index = cfg, index
        self.floor_folder = tempfile.mkdtemp(prefix="training-floors-") if cfg.random_floors else None
        self.floors = training_floors(cfg, self.floor_folder) if cfg.random_floors else []
        self.env = make_env(cfg)
        self.env_options = {"num_robots": cfg.robots}   # what self.env was built with beyond the config
        self.mask_key = "action_mask" if action_type(cfg.algo) == "discrete" else "route_mask"
        obs_size = self.env.observation_space(self.env.possible_agents[0])["observation"].shape[0]
        self.policy = make_learner(cfg, obs_size)
        self.obs_size = obs_size
        self.explore = explore          # None: the trainer sets it per call (linear schedule)
        self.rng = np.random.default_rng([cfg.seed, index, 7])
        self.episodes_started = 0
        self.observations = None
        self.weights_version = -1
        self.nstep = NStepAccumulator(cfg.n_step, cfg.gamma)
        self.repeated = RepeatedExploration(cfg.explore_repeat, self.rng) if cfg.explore_repeat > 1 else None
        self._teacher = None   # (environment, the explore_teacher controller built for it)

    # ------------------------------------------------------------------ parameters
    def set_weights(self, state: dict, version: int):
        self.policy.load_policy_state(state)
        self.weights_version = version

    # ------------------------------------------------------------------ collecting
    def fleet_size(self, seed: int) -> int:
        """The fleet of the training episode with this seed: `robots`, or with `robots_max`
        a size drawn from robots..robots_max. fleet_draw=episodes draws it log-uniformly (as
        many small fleets as large ones by ratio); but a fleet of n gives n transitions a
        step, so then most of the replay is the large fleets'. fleet_draw=transitions draws
        n with density 1/n^2, so that each size by ratio gives about as many transitions."""
        lo, hi = self.cfg.robots, self.cfg.robots_max
        if hi <= lo:
            return lo
        rng = np.random.default_rng([seed, 11])
        if self.cfg.fleet_draw == "transitions":
            draw = 1.0 / (1.0 / lo - rng.uniform() * (1.0 / lo - 1.0 / (hi + 1)))
        else:
            draw = np.exp(rng.uniform(np.log(lo), np.log(hi + 1)))
        return int(min(hi, np.floor(draw)))

    def floor(self, seed: int) -> str | None:
        """The floor of the training episode with this seed: None for the config's layout,
        or with `random_floors` one of those floors, for a `random_floor_share` of episodes."""
        if not self.floors:
            return None
        rng = np.random.default_rng([seed, 13])
        if rng.random() >= self.cfg.random_floor_share:
            return None
        return self.floors[int(rng.integers(len(self.floors)))]

    def _use_env(self, num_robots: int, validating: bool = False, layout: str | None = None):
        """Rebuild the environment when the fleet size or floor changes (its agents and
        network are fixed) or when validation runs in other episodes than training
        (eval_shift's shifts)."""
        options = {"num_robots": num_robots, **(validation_options(self.cfg) if validating else {})}
        if layout is not None:
            options["layout"] = layout
        if options != self.env_options:
            self.env.close()
            self.env = make_env(self.cfg, **options)
            self.env_options = options

    def _start_episode(self):
        self.seed = train_seed(self.cfg.seed, self.index, self.episodes_started)
        self.episodes_started += 1
        self.nstep.clear()
        if self.repeated is not None:
            self.repeated.clear()
        self._use_env(self.fleet_size(self.seed), layout=self.floor(self.seed))
        self.reward_sum, self.robot_steps, self.sim_steps = 0.0, 0, 0
        self.observations, _ = self.env.reset(seed=self.seed)

    def _failed_episode(self, error: Exception, eps: float) -> dict:
        """SUMO failed mid-episode: record the episode as failed, with the reason, and start
        a fresh simulation for the next one (the transitions already made are kept; the
        n-step ones still pending are dropped)."""
        robots = self.env.num_robots
        self.env.close()
        self.env = make_env(self.cfg, **self.env_options)
        self.observations = None
        self.nstep.clear()
        return {"worker": self.index, "seed": self.seed, "explore": eps, "sim_steps": self.sim_steps,
                "robots": robots, "success_rate": float("nan"), "collisions": 0, "timeouts": 0,
                "completion_time": float("nan"), "fleet_completion_time": float("nan"), "idle_time": float("nan"),
                "reward_per_step": self.reward_sum / max(self.robot_steps, 1), "robot_steps": self.robot_steps,
                "detours": float("nan"), "error": " ".join(str(error).split())}

    def _teacher_rule(self):
        """The yielding rule built for the environment in use: it reads distances in that
        floor's aisle lengths, so a worker that changes floors labels each with its own."""
        from agents.controllers.rules import YieldingController
        if self._teacher is None or self._teacher[0] is not self.env:
            self._teacher = (self.env, YieldingController(self.env))
        return self._teacher[1]

    def _taught(self, agents: list, obs: np.ndarray, mask: np.ndarray, eps: float, told=None) -> np.ndarray:
        """explore_teacher: with probability epsilon a robot takes the teacher's action (the
        yielding rule, on the same observation; `told`, where the step's labels are made
        already) instead of a random one, else the greedy one. Early on, when epsilon is
        near 1, the replay fills with a fleet that mostly gets through; the policy's own
        actions take over as epsilon falls."""
        actions = self.policy.act(obs, mask, 0.0, self.rng)
        taught = self.rng.random(len(agents)) < eps
        if taught.any():
            actions[taught] = (told[taught] if told is not None
                               else self._teacher_rule().actions(obs[taught], mask[taught]))
        return actions

    def collect(self, steps: int, explore: float | None = None):
        """Run up to `steps` environment steps, stopping early at the end of an episode.

        Returns (transitions as a dict of arrays, environment steps taken, summary of the
        finished episode or None).
        """
        eps = self.explore if explore is None else explore
        parts = {k: [] for k in FIELDS}
        finished = None
        taken = 0
        try:
            if self.observations is None:
                self._start_episode()
        except SimulationError as exc:
            return {k: np.asarray(v) for k, v in parts.items()}, taken, self._failed_episode(exc, eps)
        for _ in range(steps):
            taken += 1
            agents = list(self.observations)
            obs = stack(self.observations, agents, "observation")
            mask = stack(self.observations, agents, self.mask_key)
            # teacher_margin: every state labelled with the rule's action here, where its floor is known
            told = self._teacher_rule().actions(obs, mask) if self.cfg.teacher_margin > 0 else None
            if self.cfg.explore_teacher == "yielding":
                actions = self._taught(agents, obs, mask, eps, told)
            elif self.repeated is None:
                actions = self.policy.act(obs, mask, eps, self.rng)
            else:
                actions = self.repeated.act(self.policy, agents, obs, mask, eps)
            try:
                next_obs, rewards, terms, truncs, _ = self.env.step(dict(zip(agents, actions)))
            except SimulationError as exc:
                finished = self._failed_episode(exc, eps)
                break
            reward = np.array([rewards[a] for a in agents], dtype=np.float32)
            done = np.array([terms[a] for a in agents], dtype=np.float32)
            ended = [terms[a] or truncs[a] for a in agents]
            self.nstep.step(agents, obs, actions, reward, stack(next_obs, agents, "observation"),
                            stack(next_obs, agents, self.mask_key), done, ended, parts, told)
            self.reward_sum += float(reward.sum())
            self.robot_steps += len(agents)
            self.sim_steps += 1
            self.observations = {a: next_obs[a] for a in self.env.agents}
            if not self.env.agents:
                records = pd.DataFrame(self.env.episode_records())
                finished = {"worker": self.index, "seed": self.seed, "explore": eps, "sim_steps": self.sim_steps,
                            **episode_summary(records, self.reward_sum, self.robot_steps, self.cfg.shift),
                            "floor": self.env.layout.name}
                self.observations = None
                break
        batch = {k: np.asarray(v) for k, v in parts.items()}
        return batch, taken, finished

    # ------------------------------------------------------------------ evaluating
    def evaluate(self, seeds) -> pd.DataFrame:
        """Greedy episodes on `seeds`: one row per robot (the environment's episode record).
        Abandons any episode in progress (call it between episodes)."""
        self.observations = None
        self.nstep.clear()
        self._use_env(self.cfg.robots, validating=True)
        return greedy_episodes(self.env, self.policy, seeds)

    def close(self):
        self.env.close()
        if self.floor_folder is not None:
            shutil.rmtree(self.floor_folder, ignore_errors=True)
