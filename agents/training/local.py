"""The one-process runner (`--workers 0`, no Ray): one rollout worker, the replay and the
learner share this process; the worker acts with the learner's own network."""
from __future__ import annotations

from agents.learners import action_spec
from agents.learners.replay import make_replay
from agents.training.run import Run, beta, exploration, lr_scale, validation_seeds
from agents.training.worker import RolloutWorker


def train_in_process(cfg, run: Run, learner, bar) -> None:
    """One rollout worker, the replay and the learner in this process: collect a few steps,
    store them, then do `updates_per_step` learner updates per environment step."""
    worker = RolloutWorker(cfg, index=0)
    worker.policy = learner  # same process: act with the learner's own network
    p = run.progress
    worker.episodes_started = p.episodes_started.get("0", 0)
    spec = action_spec(cfg.algo)
    replay = make_replay(cfg.replay == "prioritized", cfg.replay_capacity, worker.obs_size, spec["mask_size"],
                         spec["action_shape"], spec["action_dtype"], alpha=cfg.alpha, seed=cfg.seed)
    owed = 0.0
    try:
        while p.episodes < cfg.episodes:
            eps = exploration(cfg, 0, 1, p.episodes)
            batch, steps, finished = worker.collect(cfg.collect_steps, eps)
            replay.add(batch)
            n = len(batch["reward"])
            p.transitions += n
            p.transitions_by_worker["0"] = p.transitions_by_worker.get("0", 0) + n
            p.env_steps += steps
            if len(replay) >= max(cfg.learning_starts, cfg.batch_size):
                owed += steps * cfg.updates_per_step
                b = beta(cfg, p.episodes)
                learner.scale_lr(lr_scale(cfg, p.episodes))
                while owed >= 1:
                    sample = replay.sample(cfg.batch_size, b)
                    info = learner.update(sample)
                    replay.update_priorities(sample["index"], info["td_error"])
                    run.learner_step(info)
                    owed -= 1
            if finished is None:
                continue
            p.episodes_started["0"] = worker.episodes_started
            run.episode_finished(finished)
            bar.update(1)
            stop = False
            if run.evaluation_due():
                row = run.record_evaluation(worker.evaluate(validation_seeds(cfg)), learner, worker.obs_size)
                stop = run.target_reached(row)
            if run.checkpoint_due() or p.episodes >= cfg.episodes or stop:
                run.save(learner, worker.obs_size)
            bar.set_postfix(run.postfix())
            if stop:
                break
    finally:
        worker.close()
