"""DQN and Double DQN with shared parameters for every robot (paper 3.2, eq. 15-18).

Double DQN: the online network picks the next action, the target network scores it,
    y = r + gamma * (1 - done) * Q_target(s', argmax_{a' in mask(s')} Q_online(s', a')),
which removes the max operator's overestimation. Plain DQN (`double=False`) uses
max_{a' in mask(s')} Q_target(s', a'). Both respect the action mask when acting and in the
target. Loss: Huber on the TD error, weighted by the prioritized-replay importance weights.
"""
from __future__ import annotations

import copy

import numpy as np
import torch
import torch.nn.functional as F

from agents.learners.networks import QNetwork, SharedPolicy


def make_optimizer(name: str, params, lr: float, eps: float = 1e-5) -> torch.optim.Optimizer:
    if name == "rmsprop":
        return torch.optim.RMSprop(params, lr=lr, alpha=0.95, eps=eps, centered=True, foreach=True)
    return torch.optim.Adam(params, lr=lr, eps=eps, foreach=True)


def soft_update(target: torch.nn.Module, source: torch.nn.Module, tau: float):
    with torch.no_grad():
        torch._foreach_lerp_(list(target.parameters()), list(source.parameters()), tau)


class DQNLearner(SharedPolicy):
    """Online and target Q networks, the update rule and the epsilon-greedy policy."""

    discrete = True

    def __init__(self, cfg, obs_size: int, n_actions: int, double: bool = True):
        self.cfg, self.double = cfg, double
        self.obs_size, self.n_actions = obs_size, n_actions
        self.q = QNetwork(obs_size, n_actions, cfg.hidden, cfg.encoder, cfg.occupancy_patch, head=cfg.q_head)
        self.acting = self.q
        self.q_target = copy.deepcopy(self.q).requires_grad_(False)
        self.optimizer = make_optimizer(cfg.optimizer, self.q.parameters(), cfg.lr, cfg.optimizer_eps)
        self.updates = 0

    # ------------------------------------------------------------------ acting
    def act(self, obs: np.ndarray, mask: np.ndarray, explore: float, rng: np.random.Generator) -> np.ndarray:
        """Epsilon-greedy over the allowed actions; `explore` is epsilon."""
        mask = mask.astype(bool)
        mask[~mask.any(axis=1)] = True
        with torch.no_grad():
            q = self.q(torch.as_tensor(obs, dtype=torch.float32)).numpy()
        greedy = np.argmax(np.where(mask, q, -np.inf), axis=1)
        if explore <= 0:
            return greedy
        random = np.argmax(rng.random(mask.shape) * mask, axis=1)  # uniform among the allowed
        return np.where(rng.random(len(obs)) < explore, random, greedy)

    def q_values(self, obs: np.ndarray, action: np.ndarray) -> np.ndarray:
        """Q(s, a) of the online network (fig. 10's fit)."""
        with torch.no_grad():
            q = self.q(torch.as_tensor(obs, dtype=torch.float32))
        return q.gather(1, torch.as_tensor(action, dtype=torch.int64)[:, None]).squeeze(1).numpy()

    # ------------------------------------------------------------------ learning
    def update(self, batch: dict) -> dict:
        obs = torch.as_tensor(batch["obs"])
        action = torch.as_tensor(batch["action"], dtype=torch.int64)
        reward = torch.as_tensor(batch["reward"])
        next_obs = torch.as_tensor(batch["next_obs"])
        next_mask = torch.as_tensor(batch["next_mask"], dtype=torch.bool)
        done = torch.as_tensor(batch["done"])
        discount = torch.as_tensor(batch["discount"])
        weight = torch.as_tensor(batch["weight"])

        q_sa = self.q(obs).gather(1, action[:, None]).squeeze(1)
        with torch.no_grad():  # (s' through the online net without autograd: cheaper than one joint pass)
            target_q = self.q_target(next_obs).masked_fill(~next_mask, -torch.inf)
            if self.double:
                best = self.q(next_obs).masked_fill(~next_mask, -torch.inf).argmax(dim=1, keepdim=True)
                next_v = target_q.gather(1, best).squeeze(1)
            else:
                next_v = target_q.max(dim=1).values
            next_v = torch.where(torch.isfinite(next_v), next_v, torch.zeros_like(next_v))
            y = reward + discount * (1.0 - done) * next_v
        td = y - q_sa
        loss = (weight * F.huber_loss(q_sa, y, reduction="none", delta=self.cfg.huber_delta)).mean()
        self.optimizer.zero_grad(set_to_none=True)
        loss.backward()
        if self.cfg.grad_clip > 0:
            torch.nn.utils.clip_grad_norm_(self.q.parameters(), self.cfg.grad_clip, foreach=True)
        self.optimizer.step()
        self.updates += 1
        if self.cfg.target_update == "soft":
            soft_update(self.q_target, self.q, self.cfg.tau)
        elif self.updates % self.cfg.target_period == 0:
            self.q_target.load_state_dict(self.q.state_dict())
        return {"loss": float(loss.detach()), "q": float(q_sa.detach().mean()), "td_error": td.detach().abs().numpy()}

    # ------------------------------------------------------------------ parameters
    def state_dict(self) -> dict:
        return {"q": self.q.state_dict(), "q_target": self.q_target.state_dict(),
                "optimizer": self.optimizer.state_dict(), "updates": self.updates}

    def load_state_dict(self, state: dict):
        self.q.load_state_dict(state["q"])
        self.q_target.load_state_dict(state["q_target"])
        self.optimizer.load_state_dict(state["optimizer"])
        self.updates = state["updates"]
