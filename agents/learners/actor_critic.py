"""DDPG and TD3 on the continuous action variant (the paper's comparison learners).

DDPG (Lillicrap et al. 2016): a deterministic actor mu(s) and a critic Q(s, a) trained on
y = r + gamma * (1 - done) * Q'(s', mu'(s')), soft target updates for both, Gaussian action
noise for exploration. TD3 (Fujimoto et al. 2018, `twin=True`) adds its three fixes: two
critics and the smaller of their targets, noise on the target action (policy smoothing),
and actor and target updates only every `policy_delay` critic updates.

Both share the DQN family's config (gamma, batch, tau, replay, network widths), and use the
same replay, workers and runners. The route part of the action is a score per direction;
the environment takes the best-scoring aisle that exists, so no mask is needed here.
"""
from __future__ import annotations

import copy

import numpy as np
import torch
import torch.nn.functional as F

from agents.learners.dqn import make_optimizer, resolve_device, soft_update
from agents.learners.networks import Actor, Critic, SharedPolicy


class ActorCriticLearner(SharedPolicy):
    discrete = False

    def __init__(self, cfg, obs_size: int, action_size: int, twin: bool = False, device: str = "cpu"):
        self.cfg, self.twin = cfg, twin
        self.obs_size, self.action_size = obs_size, action_size
        self.device = dev = resolve_device(device)
        net = dict(hidden=cfg.hidden, encoder=cfg.encoder, patch=cfg.occupancy_patch)
        self.actor = Actor(obs_size, action_size, **net).to(dev)
        self.acting = self.actor
        self.critics = torch.nn.ModuleList([Critic(obs_size, action_size, **net)
                                            for _ in range(2 if twin else 1)]).to(dev)
        self.actor_target = copy.deepcopy(self.actor).requires_grad_(False)
        self.critics_target = copy.deepcopy(self.critics).requires_grad_(False)
        self.actor_optimizer = make_optimizer(cfg.optimizer, self.actor.parameters(), cfg.actor_lr)
        self.critic_optimizer = make_optimizer(cfg.optimizer, self.critics.parameters(), cfg.lr)
        self.updates = 0
        self.last_actor_loss = float("nan")

    def scale_lr(self, scale: float):
        """Set both learning rates to their config's value x `scale` (the training's lr_decay schedule)."""
        for optimizer, lr in ((self.actor_optimizer, self.cfg.actor_lr), (self.critic_optimizer, self.cfg.lr)):
            for group in optimizer.param_groups:
                group["lr"] = lr * scale

    # ------------------------------------------------------------------ acting
    def act(self, obs: np.ndarray, mask: np.ndarray, explore: float, rng: np.random.Generator) -> np.ndarray:
        """mu(s) plus Gaussian noise of std `explore`, clipped to [-1, 1]."""
        with torch.no_grad():
            a = self.actor(torch.as_tensor(obs, dtype=torch.float32, device=self.device)).cpu().numpy()
        if explore > 0:
            a = a + rng.normal(0.0, explore, size=a.shape)
        return np.clip(a, -1.0, 1.0).astype(np.float32)

    def q_values(self, obs: np.ndarray, action: np.ndarray) -> np.ndarray:
        with torch.no_grad():
            return self.critics[0](torch.as_tensor(obs, dtype=torch.float32, device=self.device),
                                   torch.as_tensor(action, dtype=torch.float32, device=self.device)).cpu().numpy()

    # ------------------------------------------------------------------ learning
    def update(self, batch: dict) -> dict:
        cfg = self.cfg
        dev = self.device
        obs = torch.as_tensor(batch["obs"], device=dev)
        action = torch.as_tensor(batch["action"], dtype=torch.float32, device=dev)
        reward = torch.as_tensor(batch["reward"], device=dev)
        next_obs = torch.as_tensor(batch["next_obs"], device=dev)
        done = torch.as_tensor(batch["done"], device=dev)
        discount = torch.as_tensor(batch["discount"], device=dev)
        weight = torch.as_tensor(batch["weight"], device=dev)

        with torch.no_grad():
            next_a = self.actor_target(next_obs)
            if self.twin:  # target policy smoothing
                noise = (torch.randn_like(next_a) * cfg.target_noise).clamp(-cfg.noise_clip, cfg.noise_clip)
                next_a = (next_a + noise).clamp(-1.0, 1.0)
            next_q = torch.stack([c(next_obs, next_a) for c in self.critics_target]).min(dim=0).values
            y = reward + discount * (1.0 - done) * next_q
        qs = [c(obs, action) for c in self.critics]
        critic_loss = sum((weight * F.huber_loss(q, y, reduction="none", delta=cfg.huber_delta)).mean() for q in qs)
        self.critic_optimizer.zero_grad(set_to_none=True)
        critic_loss.backward()
        if cfg.grad_clip > 0:
            torch.nn.utils.clip_grad_norm_(self.critics.parameters(), cfg.grad_clip, foreach=True)
        self.critic_optimizer.step()
        self.updates += 1

        if not self.twin or self.updates % cfg.policy_delay == 0:
            actor_loss = -self.critics[0](obs, self.actor(obs)).mean()
            self.actor_optimizer.zero_grad(set_to_none=True)
            actor_loss.backward()
            if cfg.grad_clip > 0:
                torch.nn.utils.clip_grad_norm_(self.actor.parameters(), cfg.grad_clip, foreach=True)
            self.actor_optimizer.step()
            self.last_actor_loss = float(actor_loss.detach())
            soft_update(self.actor_target, self.actor, cfg.tau)
            soft_update(self.critics_target, self.critics, cfg.tau)
        td = (y - qs[0]).detach().abs().cpu().numpy()
        return {"loss": float(critic_loss.detach()), "q": float(qs[0].detach().mean()), "td_error": td,
                "actor_loss": self.last_actor_loss}

    # ------------------------------------------------------------------ parameters
    def state_dict(self) -> dict:
        return {"actor": self.actor.state_dict(), "critics": self.critics.state_dict(),
                "actor_target": self.actor_target.state_dict(), "critics_target": self.critics_target.state_dict(),
                "actor_optimizer": self.actor_optimizer.state_dict(),
                "critic_optimizer": self.critic_optimizer.state_dict(), "updates": self.updates}

    def load_state_dict(self, state: dict):
        self.actor.load_state_dict(state["actor"])
        self.critics.load_state_dict(state["critics"])
        self.actor_target.load_state_dict(state["actor_target"])
        self.critics_target.load_state_dict(state["critics_target"])
        self.actor_optimizer.load_state_dict(state["actor_optimizer"])
        self.critic_optimizer.load_state_dict(state["critic_optimizer"])
        self.updates = state["updates"]
