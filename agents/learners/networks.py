"""The neural networks: a Q network (MLP, or a convolutional encoder over the local
occupancy grid beside the MLP), and the actor and critic of DDPG and TD3.

Observations arrive flat: the 50 features (52 under the shield, with its zone features),
followed (when the environment's `occupancy_patch` is on) by the occupancy grid of
2 channels x P x P cells.
"""
from __future__ import annotations

import numpy as np
import torch
from torch import nn

from sumo_env import OBS_SIZE


def mlp(sizes: list[int], out_act: nn.Module | None = None) -> nn.Sequential:
    layers: list[nn.Module] = []
    for i in range(len(sizes) - 1):
        layers.append(nn.Linear(sizes[i], sizes[i + 1]))
        if i < len(sizes) - 2:
            layers.append(nn.ReLU())
    if out_act is not None:
        layers.append(out_act)
    return nn.Sequential(*layers)


class Encoder(nn.Module):
    """Features -> a vector. `conv`: the occupancy grid goes through two small convolutions
    (the paper's "model capacity" quadrant) and is joined to the feature vector."""

    def __init__(self, obs_size: int, kind: str = "mlp", patch: int = 0):
        super().__init__()
        self.kind, self.patch = kind, patch
        if kind == "conv":
            self.features = obs_size - 2 * patch * patch   # the feature vector (zone features included)
            if self.features < OBS_SIZE:
                raise ValueError(f"observation of {obs_size} values does not hold a {patch}x{patch} grid")
            self.conv = nn.Sequential(
                nn.Conv2d(2, 16, 3, padding=1), nn.ReLU(),
                nn.Conv2d(16, 16, 3, stride=2, padding=1), nn.ReLU(), nn.Flatten())
            with torch.no_grad():
                conv_out = self.conv(torch.zeros(1, 2, patch, patch)).shape[1]
            self.size = self.features + conv_out
        else:
            self.size = obs_size

    def forward(self, obs: torch.Tensor) -> torch.Tensor:
        if self.kind != "conv":
            return obs
        grid = obs[:, self.features:].reshape(-1, 2, self.patch, self.patch)
        return torch.cat([obs[:, :self.features], self.conv(grid)], dim=1)


class QNetwork(nn.Module):
    """Q(s, .) for every discrete action.

    head="joint": one output per action (48). head="factored" (the default): a dueling head
    over the action's parts, Q(s, speed, lane, route) = V(s) + A_speed + A_lane + A_route,
    each advantage centred on its mean (Wang et al. 2016; Tavakoli et al. 2018). The 48
    joint values are still what acting and the Double-DQN target use; the factoring lets
    what is learned about a route choice hold for every speed and lane at once.
    """

    def __init__(self, obs_size: int, n_actions: int, hidden: list[int], encoder: str = "mlp", patch: int = 0,
                 head: str = "factored", branches: tuple[int, ...] = (4, 3, 4)):
        super().__init__()
        self.encoder = Encoder(obs_size, encoder, patch)
        self.kind = head
        if head == "factored":
            if int(np.prod(branches)) != n_actions:
                raise ValueError(f"action branches {branches} do not make {n_actions} actions")
            self.branches = tuple(branches)
            self.trunk = nn.Sequential(mlp([self.encoder.size, *hidden]), nn.ReLU())
            self.value = nn.Linear(hidden[-1], 1)
            self.advantages = nn.ModuleList(nn.Linear(hidden[-1], k) for k in branches)
            self.register_buffer("combine", dueling_matrix(self.branches), persistent=False)
        else:
            self.head = mlp([self.encoder.size, *hidden, n_actions])

    def joint_head(self) -> tuple[torch.Tensor, torch.Tensor] | None:
        """The factored head as the weight and bias of one linear layer onto the joint
        values: V and the centred advantages are linear in the heads' outputs. A learner
        update passes it to both passes of the online network instead of building it twice."""
        if self.kind != "factored":
            return None
        heads = [self.value, *self.advantages]
        weight = self.combine.T @ torch.cat([m.weight for m in heads])
        bias = torch.cat([m.bias for m in heads]) @ self.combine
        return weight, bias

    def forward(self, obs: torch.Tensor, head: tuple[torch.Tensor, torch.Tensor] | None = None) -> torch.Tensor:
        x = self.encoder(obs)
        if self.kind != "factored":
            return self.head(x)
        weight, bias = head if head is not None else self.joint_head()
        return nn.functional.linear(self.trunk(x), weight, bias)  # index = speed * 12 + lane * 4 + route


def dueling_matrix(branches: tuple[int, ...]) -> torch.Tensor:
    """M with [V, A_1, ..., A_k] @ M = the joint Q values V + sum_k (A_k - mean A_k), in the
    order of the joint index (the first branch varies slowest)."""
    joint = int(np.prod(branches))
    m = torch.zeros(1 + sum(branches), joint)
    m[0] = 1.0
    parts = np.stack(np.unravel_index(np.arange(joint), branches), axis=1)
    start = 1
    for k, size in enumerate(branches):
        m[start:start + size] -= 1.0 / size
        m[start + parts[:, k], np.arange(joint)] += 1.0
        start += size
    return m


class Actor(nn.Module):
    """Deterministic policy mu(s) in [-1, 1]^action_size."""

    def __init__(self, obs_size: int, action_size: int, hidden: list[int], encoder: str = "mlp", patch: int = 0):
        super().__init__()
        self.encoder = Encoder(obs_size, encoder, patch)
        self.head = mlp([self.encoder.size, *hidden, action_size], nn.Tanh())

    def forward(self, obs: torch.Tensor) -> torch.Tensor:
        return self.head(self.encoder(obs))


class Critic(nn.Module):
    """Q(s, a) for a continuous action."""

    def __init__(self, obs_size: int, action_size: int, hidden: list[int], encoder: str = "mlp", patch: int = 0):
        super().__init__()
        self.encoder = Encoder(obs_size, encoder, patch)
        self.head = mlp([self.encoder.size + action_size, *hidden, 1])

    def forward(self, obs: torch.Tensor, action: torch.Tensor) -> torch.Tensor:
        return self.head(torch.cat([self.encoder(obs), action], dim=1)).squeeze(1)


class FlatParameters:
    """The parameters of `module` turned into views of one contiguous tensor, `flat`.

    An optimizer over `flat`, gradient clipping and the soft target update then run one
    kernel over all weights instead of one per parameter tensor (13 in the factored Q
    network), which at these sizes is mostly dispatch overhead. All three are elementwise,
    so the numbers are those of the per-tensor versions. Move the module to its device
    first: `.to()` would replace the views."""

    def __init__(self, module: nn.Module):
        self.params = list(module.parameters())
        self.sizes = [p.numel() for p in self.params]
        self.flat = nn.Parameter(torch.cat([p.detach().reshape(-1) for p in self.params]),
                                 requires_grad=self.params[0].requires_grad)
        for p, view in zip(self.params, self.flat.data.split(self.sizes)):
            p.data = view.view_as(p)

    def set_grad(self, grads, clip: float = 0.0):
        """Hand the gradients of `params` (as torch.autograd.grad returns them) to `flat`,
        scaled down to norm `clip` if above it (0: never), with clip_grad_norm_'s
        arithmetic: the norm of the per-tensor norms."""
        self.flat.grad = torch.cat([g.reshape(-1) for g in grads])
        if clip > 0:
            with torch.no_grad():
                total = torch.linalg.vector_norm(torch.stack(torch._foreach_norm(grads)))
                self.flat.grad.mul_(torch.clamp(clip / (total + 1e-6), max=1.0))

    def flatten_state(self, per_param: list[torch.Tensor]) -> torch.Tensor:
        """One optimizer state tensor per parameter (the layout of checkpoints written before
        the parameters were flat) as the one tensor of `flat`."""
        return torch.cat([t.reshape(-1) for t in per_param])


class SharedPolicy:
    """What every learner has in common: all robots act with one network, `self.acting`
    (the Q network, or DDPG/TD3's actor); its weights are all a rollout worker needs."""

    acting: nn.Module

    def policy_state(self) -> dict:
        return {k: v.detach().to("cpu", copy=True) for k, v in self.acting.state_dict().items()}

    def load_policy_state(self, state: dict):
        self.acting.load_state_dict(state)
