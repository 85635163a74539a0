"""Where the time of a Double-DQN update goes, at batch 120 on one thread (the learner
rows of `make bench`; alone: python -m agents.bench --only learner).

The stages are timed round-robin, `repeats` times `n` calls each, and reported as the
median per call, so a noisy neighbour slows every stage alike instead of the one that
happened to run at the time. `torch_floor` is what torch itself needs for the network
passes and the optimizer at this size, with nothing of ours around it: the bound on
updates per second of an eager update. `compile: true` (agents/learners/compiled.py) fuses
torch's own kernels of the gradient too, and so passes that bound; its stages are timed
beside the eager ones.
"""
from __future__ import annotations

import time
from dataclasses import replace

import numpy as np
import torch

from agents.learners import action_spec, make_learner
from agents.learners.dqn import make_optimizer
from agents.learners.replay import make_replay
from agents.training.config import make_config
from sumo_env import OBS_SIZE


def synthetic(n: int, mask_size: int, seed: int = 0) -> dict:
    """`n` transitions of the training layout (random values, 70 % of actions allowed)."""
    rng = np.random.default_rng(seed)
    return {"obs": rng.normal(size=(n, OBS_SIZE)).astype(np.float32), "action": rng.integers(0, mask_size, n),
            "reward": rng.normal(size=n).astype(np.float32),
            "next_obs": rng.normal(size=(n, OBS_SIZE)).astype(np.float32),
            "next_mask": rng.random((n, mask_size)) < 0.7, "done": (rng.random(n) < 0.02).astype(np.float32),
            "discount": np.full(n, 0.99 ** 3, np.float32)}


def timed(stages: dict, n: int, repeats: int) -> dict:
    """Median ms per call of each stage, the stages run round-robin."""
    for fn in stages.values():
        for _ in range(max(5, n // 10)):
            fn()
    times: dict = {name: [] for name in stages}
    for _ in range(repeats):
        for name, fn in stages.items():
            start = time.perf_counter()
            for _ in range(n):
                fn()
            times[name].append(1000 * (time.perf_counter() - start) / n)
    return {name: float(np.median(t)) for name, t in times.items()}


def setup(batch_size: int = 120, stored: int = 50_000, capacity: int = 200_000, seed: int = 0):
    """A Double-DQN learner as `agents.train` builds it and a prioritized replay holding
    `stored` transitions."""
    torch.manual_seed(seed)
    cfg = make_config({"algo": "ddqn", "batch_size": batch_size, "replay_capacity": capacity})
    spec = action_spec("ddqn")
    replay = make_replay(True, capacity, OBS_SIZE, spec["mask_size"], spec["action_shape"], spec["action_dtype"],
                         alpha=cfg.alpha, seed=seed)
    replay.add(synthetic(stored, spec["mask_size"], seed))
    return cfg, make_learner(cfg, OBS_SIZE), replay


def profile(n: int = 200, repeats: int = 7, batch_size: int = 120) -> dict:
    """ms per update of the whole training step and of each of its stages."""
    torch.set_num_threads(1)
    cfg, learner, replay = setup(batch_size)
    sample = replay.sample(batch_size, 0.4)
    td = np.abs(np.random.default_rng(1).normal(size=batch_size))

    def step():  # what the runners do per update
        b = replay.sample(batch_size, 0.4)
        info = learner.update(b)
        replay.update_priorities(b["index"], info["td_error"])

    stages = {"training step (sample, update, priorities)": step,
              "replay sample (prioritized)": lambda: replay.sample(batch_size, 0.4),
              "learner update": lambda: learner.update(sample),
              **compiled_stages(cfg, learner, replay, sample),
              "priority update": lambda: replay.update_priorities(sample["index"], td),
              **torch_floor(learner, sample), **fused_alternative(learner, sample)}
    return timed(stages, n, repeats)


def compiled_stages(cfg, learner, replay, sample: dict) -> dict:
    """The same update and training step with `compile: true` (agents/learners/compiled.py),
    on a copy of the learner; nothing where torch.compile has no C++ compiler."""
    from agents.learners.compiled import cpp_compiler
    if cpp_compiler() is None:
        return {}
    compiled = make_learner(replace(cfg, compile=True), OBS_SIZE)
    compiled.load_state_dict(learner.state_dict())
    compiled.update(sample)  # compiles, outside the timing
    batch_size = len(sample["obs"])

    def step():
        b = replay.sample(batch_size, 0.4)
        info = compiled.update(b)
        replay.update_priorities(b["index"], info["td_error"])

    return {"training step, compile: true": step, "learner update, compile: true": lambda: compiled.update(sample)}


def fused_alternative(learner, sample: dict) -> dict:
    """Why s and s' take separate passes through the online network: one pass over both
    with autograd (one set of kernel launches) against Q(s) with autograd and Q(s')
    without. The joint pass makes the weight gradients twice as wide."""
    q, obs, next_obs = learner.q, torch.as_tensor(sample["obs"]), torch.as_tensor(sample["next_obs"])
    action = torch.as_tensor(sample["action"])[:, None]
    params, n = learner.online.params, len(obs)

    def separate():
        head = q.joint_head()
        q_sa = q(obs, head).gather(1, action)
        with torch.inference_mode():
            q(next_obs, head).argmax(dim=1)
        torch.autograd.grad(q_sa.sum(), params)

    def fused():
        both = q(torch.cat([obs, next_obs]))
        both[n:].detach().argmax(dim=1)
        torch.autograd.grad(both[:n].gather(1, action).sum(), params)

    return {"online passes over s and s', separate (as used)": separate,
            "online passes over s and s', one joint pass": fused}


def torch_floor(learner, sample: dict) -> dict:
    """The torch calls an update cannot do without, each alone: Q(s) with its backward, the
    two passes over s' without autograd, the optimizer step and the soft target update."""
    q, obs, next_obs = learner.q, torch.as_tensor(sample["obs"]), torch.as_tensor(sample["next_obs"])
    params = learner.online.params

    def forward_backward():
        torch.autograd.grad(q(obs, q.joint_head()).sum(), params)

    def next_passes():
        with torch.inference_mode():
            learner.q_target(next_obs), q(next_obs)

    # the optimizer and the soft update on copies, so the learner's own weights stay put
    flat = torch.nn.Parameter(learner.online.flat.detach().clone())
    flat.grad = torch.randn_like(flat) * 1e-3
    target = flat.detach().clone()
    optimizer = make_optimizer(learner.cfg.optimizer, [flat], learner.cfg.lr, learner.cfg.optimizer_eps).step

    def soft():
        with torch.no_grad():
            target.lerp_(flat, learner.cfg.tau)

    return {"floor: Q(s) forward + backward": forward_backward,
            "floor: Q_target(s') and Q(s') without autograd": next_passes,
            "floor: optimizer step (RMSprop, centred)": optimizer,
            "floor: soft target update": soft}


def floor_ms(r: dict) -> float:
    return sum(v for k, v in r.items() if k.startswith("floor"))


def main():
    r = profile()
    floor = floor_ms(r)
    for name, ms in r.items():
        print(f"{name:<52} {ms:7.3f} ms")
    step = r["training step (sample, update, priorities)"]
    print(f"{'torch floor, sum':<52} {floor:7.3f} ms  ({1000 / floor:.0f} updates/s at most)")
    print(f"{'ours: update - floor':<52} {r['learner update'] - floor:7.3f} ms")
    print(f"training step: {1000 / step:.0f} updates/s; learner update alone: {1000 / r['learner update']:.0f}/s")
    if "learner update, compile: true" in r:
        print(f"with compile: true: training step {1000 / r['training step, compile: true']:.0f} updates/s; "
              f"learner update alone {1000 / r['learner update, compile: true']:.0f}/s")


if __name__ == "__main__":
    main()
