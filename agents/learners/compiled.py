"""The (Double-)DQN gradient as one compiled graph (`compile: true`).

At batch 120 and two layers of 128 the eager update is mostly dispatch: some 60 small
kernels (three network passes, the target, the Huber loss, its backward, the clipping),
each a few microseconds of Python and ATen around very little arithmetic. Here the whole
gradient is one pure function of the flat parameters (torch.func), which torch.compile
turns into a few fused C++ kernels. The optimizer step and the target update stay the
eager ones, so checkpoints and their optimizer state are as before.

The numbers are those of `DQNLearner.update` up to the last bits of float32: the fused
kernels add in another order (the gradient's norm, for one, over the flat gradient at once
instead of as the norm of per-tensor norms). It costs some seconds of compiling before the
first update (less when torch's cache under /tmp already holds the graph) and needs a C++
compiler, so it is off by default.
"""
from __future__ import annotations

import os
import shutil

import torch
import torch.nn.functional as F
from torch.func import functional_call, grad_and_value


def cpp_compiler() -> str | None:
    """The C++ compiler torch.compile's CPU backend would use, or None."""
    return next((p for p in (os.environ.get("CXX"), "g++", "c++", "clang++") if p and shutil.which(p)), None)


def compiled_gradient(q: torch.nn.Module, sizes: list[int], double: bool, huber_delta: float, clip: float):
    """fn(flat, target_flat, obs, action, next_obs, next_mask, reward, done, discount, weight)
    -> (clipped gradient w.r.t. flat, loss, mean Q(s, a), |TD error|), compiled.

    `q` lends its structure only: its parameters are `flat` split by `sizes` (the online
    network) or `target_flat` (the target network); its buffers are its own."""
    named = [(name, p.shape) for name, p in q.named_parameters()]

    def params(flat: torch.Tensor) -> dict:
        return {name: part.view(shape) for (name, shape), part in zip(named, flat.split(sizes))}

    def loss_of(flat, target_flat, obs, action, next_obs, next_mask, reward, done, discount, weight):
        online = params(flat)
        q_sa = functional_call(q, online, (obs,)).gather(1, action[:, None]).squeeze(1)
        target_q = functional_call(q, params(target_flat), (next_obs,))
        if double:  # the online network picks, the target network scores
            picks = functional_call(q, {k: v.detach() for k, v in online.items()}, (next_obs,))
            picks = picks.masked_fill(~next_mask, -torch.inf)
            best = picks.argmax(dim=1, keepdim=True)
            none_allowed = picks.gather(1, best).squeeze(1) == -torch.inf
            next_v = target_q.gather(1, best).squeeze(1).masked_fill(none_allowed, -torch.inf)
        else:
            next_v = target_q.masked_fill(~next_mask, -torch.inf).max(dim=1).values
        next_v = torch.nan_to_num(next_v, nan=0.0, posinf=0.0, neginf=0.0)  # no allowed action: no bootstrap
        y = (reward + discount * (1.0 - done) * next_v).detach()
        loss = (weight * F.huber_loss(q_sa, y, reduction="none", delta=huber_delta)).mean()
        return loss, (q_sa.detach(), y)

    gradient = grad_and_value(loss_of, has_aux=True)

    def step(flat, target_flat, *batch):
        grad, (loss, (q_sa, y)) = gradient(flat, target_flat, *batch)
        if clip > 0:  # clip_grad_norm_'s scaling
            grad = grad * torch.clamp(clip / (torch.linalg.vector_norm(grad) + 1e-6), max=1.0)
        return grad, loss, q_sa.mean(), (y - q_sa).abs()

    return torch.compile(step, fullgraph=True)
