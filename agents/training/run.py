"""A training run's folder and book-keeping, shared by the in-process and the Ray runner.

runs/<name>/
  config.yaml      the full config the run used
  metrics.csv      one row per training episode (in the order episodes finished)
  eval.csv         one row per greedy evaluation on held-out validation seeds
  eval_episodes.csv  the same evaluations, one row per validation episode (the spread
                   the experiments' figures show)
  checkpoint.pt    the newest full checkpoint (resume from here)
  policy.pt        the newest acting weights alone (small; for agents.evaluate and demos)
  best_policy.pt   the acting weights of the best greedy evaluation so far (highest
                   validation success, or with lifelong=true or eval_shift, validated in
                   shifts, most deliveries an hour; then
                   reward): model selection on validation seeds, which agents.evaluate's
                   test seeds never overlap
"""
from __future__ import annotations

import csv
import math
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd

from agents.training import checkpoint
from agents.training.config import save_config, validates_shifts, validation_shift
from agents.training.seeds import VALIDATION_SEED_BASE
from analysis.episodes import write_csv_atomic
from analysis.metrics import deliveries_per_hour

METRIC_COLUMNS = ["episode", "worker", "seed", "explore", "sim_steps", "robots", "success_rate", "collisions",
                  "timeouts", "completion_time", "fleet_completion_time", "idle_time", "reward_per_step",
                  "robot_steps", "transitions", "updates", "loss", "q_mean", "wall_time", "transitions_per_s", "stranded", "error",
                  "replay_lost", "deliveries_per_hour", "detours", "floor"]
EVAL_COLUMNS = ["episode", "transitions", "updates", "wall_time", "eval_episodes", "success_rate", "collisions",
                "timeouts", "completion_time", "idle_time", "reward_per_step", "deliveries_per_hour", "detours"]
EVAL_EPISODE_COLUMNS = ["episode", "seed", "robots", "success_rate", "collisions", "timeouts", "completion_time",
                        "fleet_completion_time", "idle_time", "reward_per_step", "deliveries_per_hour", "detours"]


class WorkerFailure(RuntimeError):
    """A rollout worker kept dying; the message says which and what to check."""


@dataclass
class Progress:
    """How far a run has got; saved in every checkpoint."""
    episodes: int = 0
    env_steps: int = 0
    transitions: int = 0
    updates: int = 0
    wall_time: float = 0.0
    episodes_started: dict = field(default_factory=dict)   # per worker: next training seed index
    transitions_by_worker: dict = field(default_factory=dict)
    replay_by_worker: dict = field(default_factory=dict)     # Ray: transitions in the shards, per worker
    best_eval: list = field(default_factory=list)           # [score, reward, episode] of best_policy.pt
    worker_restarts: int = 0                                # Ray rollout workers replaced after dying
    replay_lost: int = 0                                    # Ray: transitions lost with dead replay shards


def exploration(cfg, worker: int, n_workers: int, episodes_done: int) -> float:
    """Epsilon (DQN family) or action-noise std (DDPG, TD3) for one worker.

    apex: eps_i = base^(1 + 7 i / (N - 1)), fixed for the run (Horgan et al. 2018);
    linear: from explore_start to explore_final over explore_episodes episodes."""
    mode = cfg.exploration if cfg.exploration != "auto" else ("apex" if n_workers > 1 else "linear")
    if mode == "apex":
        return cfg.apex_base ** (1 + 7 * worker / (n_workers - 1)) if n_workers > 1 else cfg.apex_base
    frac = min(1.0, episodes_done / cfg.explore_episodes)
    return cfg.explore_start + (cfg.explore_final - cfg.explore_start) * frac


def beta(cfg, episodes_done: int) -> float:
    """Importance-sampling exponent, annealed from beta_start to 1 over the run."""
    return cfg.beta_start + (1.0 - cfg.beta_start) * min(1.0, episodes_done / cfg.episodes)


def lr_scale(cfg, episodes_done: int) -> float:
    """The learning rate's factor: 1 at the start, falling linearly to lr_decay at the run's end."""
    return 1.0 + (cfg.lr_decay - 1.0) * min(1.0, episodes_done / cfg.episodes)


def validation_seeds(cfg) -> list[int]:
    return [VALIDATION_SEED_BASE + k for k in range(cfg.eval_episodes)]


def _append_row(path: Path, columns: list[str], row: dict):
    """Append one CSV row; a file started by an older version keeps its own columns."""
    new = not path.exists() or path.stat().st_size == 0
    if not new:
        with path.open(newline="") as f:
            columns = next(csv.reader(f), columns)
    with path.open("a", newline="") as f:
        w = csv.DictWriter(f, fieldnames=columns, extrasaction="ignore")
        if new:
            w.writeheader()
        w.writerow(row)


def _finite(values) -> float:
    values = [v for v in values if v is not None and math.isfinite(v)]
    return float(np.mean(values)) if values else float("nan")


class Run:
    def __init__(self, cfg, folder, progress: Progress | None = None, tensorboard=None):
        self.cfg = cfg
        self.folder = Path(folder)
        self.folder.mkdir(parents=True, exist_ok=True)
        self.metrics_path = self.folder / "metrics.csv"
        self.eval_path = self.folder / "eval.csv"
        self.eval_episodes_path = self.folder / "eval_episodes.csv"
        self.checkpoint_path = self.folder / "checkpoint.pt"
        self.policy_path = self.folder / "policy.pt"
        self.best_path = self.folder / "best_policy.pt"
        self.progress = progress or Progress()
        self.started = time.perf_counter()
        self.wall_before = self.progress.wall_time
        self.losses: list[float] = []
        self.qs: list[float] = []
        self.recent: list[dict] = []
        self.tensorboard = tensorboard
        if progress is not None:
            self._truncate_logs(progress.episodes)
            for stale in self.folder.glob(".*.tmp"):  # left by a write the last run was killed in
                stale.unlink(missing_ok=True)
        save_config(cfg, self.folder / "config.yaml")

    def _truncate_logs(self, episodes: int):
        """On resume: drop rows written after the checkpoint, so no episode appears twice."""
        for path in (self.metrics_path, self.eval_path, self.eval_episodes_path):
            if path.exists() and path.stat().st_size > 0:
                df = pd.read_csv(path)
                write_csv_atomic(df[df["episode"] <= episodes], path)

    @property
    def wall_time(self) -> float:
        return self.wall_before + time.perf_counter() - self.started

    def learner_step(self, info: dict):
        self.progress.updates += 1
        self.losses.append(info["loss"])
        self.qs.append(info["q"])

    def episode_finished(self, summary: dict) -> dict:
        p = self.progress
        p.episodes += 1
        wall = self.wall_time
        row = {"episode": p.episodes, **summary, "transitions": p.transitions, "updates": p.updates,
               "loss": _finite(self.losses), "q_mean": _finite(self.qs), "wall_time": round(wall, 3),
               "transitions_per_s": p.transitions / max(wall, 1e-9), "replay_lost": p.replay_lost}
        self.losses, self.qs = [], []
        _append_row(self.metrics_path, METRIC_COLUMNS, row)
        self.recent = (self.recent + [row])[-10:]
        if self.tensorboard is not None:
            for key in ("success_rate", "reward_per_step", "idle_time", "loss", "q_mean", "transitions_per_s"):
                if math.isfinite(row[key]):
                    self.tensorboard.add_scalar(f"train/{key}", row[key], p.episodes)
        return row

    def evaluation_due(self) -> bool:
        e = self.cfg.eval_every
        return e > 0 and self.progress.episodes % e == 0

    def target_reached(self, evaluation: dict) -> bool:
        """Whether an evaluation met `target_success` (the run then stops early)."""
        t = self.cfg.target_success
        return t > 0 and evaluation["success_rate"] >= t

    def checkpoint_due(self) -> bool:
        return self.progress.episodes % self.cfg.checkpoint_every == 0

    def record_evaluation(self, records: pd.DataFrame, learner=None, obs_size: int | None = None) -> dict:
        """Log a greedy evaluation; keep the policy as best_policy.pt if it is the best yet."""
        p = self.progress
        delivered = records[records["success"]]
        per_episode = records.groupby("seed")["reward_per_step"].first()
        row = {"episode": p.episodes, "transitions": p.transitions, "updates": p.updates,
               "wall_time": round(self.wall_time, 3), "eval_episodes": records["seed"].nunique(),
               "success_rate": float(records["success"].mean()), "collisions": int(records["collision"].sum()),
               "timeouts": int(records["timed_out"].sum()),
               "completion_time": float(delivered["completion_time"].mean()) if len(delivered) else float("nan"),
               "idle_time": float(records["idle_time"].mean()), "reward_per_step": float(per_episode.mean()),
               "deliveries_per_hour": deliveries_per_hour(records, validation_shift(self.cfg))
               / max(records["seed"].nunique(), 1), "detours": float(records["detours"].mean())}
        _append_row(self.eval_path, EVAL_COLUMNS, row)
        for seed, episode in records.groupby("seed", sort=True):
            delivered_here = episode[episode["success"]]
            _append_row(self.eval_episodes_path, EVAL_EPISODE_COLUMNS, {
                "episode": p.episodes, "seed": int(seed), "robots": len(episode),
                "success_rate": float(episode["success"].mean()), "collisions": int(episode["collision"].sum()),
                "timeouts": int(episode["timed_out"].sum()),
                "completion_time": float(delivered_here["completion_time"].mean()) if len(delivered_here) else float("nan"),
                "fleet_completion_time": (float(episode["completion_time"].max())
                                          if len(delivered_here) == len(episode) else float("nan")),
                "idle_time": float(episode["idle_time"].mean()),
                "reward_per_step": float(episode["reward_per_step"].iloc[0]),
                "deliveries_per_hour": deliveries_per_hour(episode, validation_shift(self.cfg)),
                "detours": float(episode["detours"].mean())})
        # the best policy: the highest success, in validation shifts the most deliveries an hour
        score = [row["deliveries_per_hour" if validates_shifts(self.cfg) else "success_rate"], row["reward_per_step"]]
        if learner is not None and (not p.best_eval or score > p.best_eval[:2]):
            p.best_eval = score + [p.episodes]
            checkpoint.save(self.best_path, cfg=self.cfg.to_dict(), obs_size=obs_size,
                            learner_state=learner.policy_state(), progress=asdict(p), policy_only=True)
        if self.tensorboard is not None:
            for key in ("deliveries_per_hour",) if validates_shifts(self.cfg) else ("success_rate",):
                self.tensorboard.add_scalar(f"eval/{key}", row[key], p.episodes)
            for key in ("idle_time", "reward_per_step"):
                self.tensorboard.add_scalar(f"eval/{key}", row[key], p.episodes)
        return row

    def save(self, learner, obs_size: int):
        self.progress.wall_time = self.wall_time
        cfg = self.cfg.to_dict()
        progress = asdict(self.progress)
        checkpoint.save(self.checkpoint_path, cfg=cfg, obs_size=obs_size, learner_state=learner.state_dict(),
                        progress=progress)
        checkpoint.save(self.policy_path, cfg=cfg, obs_size=obs_size, learner_state=learner.policy_state(),
                        progress=progress, policy_only=True)

    def postfix(self) -> dict:
        """What the progress bar shows: the last 10 episodes, and how often the learner has
        sampled each stored transition on average (updates x batch / transitions; the
        learner's fit follows it, and a learner that falls behind shows it here)."""
        if not self.recent:
            return {}
        p = self.progress
        score = ({"deliveries/h": f"{_finite([r['deliveries_per_hour'] for r in self.recent]):.1f}"} if self.cfg.lifelong
                 else {"success": f"{_finite([r['success_rate'] for r in self.recent]):.2f}"})
        return {**score,
                "reward": f"{_finite([r['reward_per_step'] for r in self.recent]):.2f}",
                "tps": f"{self.recent[-1]['transitions_per_s']:.0f}", "robots": self.recent[-1]["robots"],
                "replays": f"{p.updates * self.cfg.batch_size / max(p.transitions, 1):.1f}"}
